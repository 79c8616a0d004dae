//! `verify`: whether a results file (or a shard directory) holds what its own provenance says —
//! the footer's row count and every design id against the grid of the sweep file stored in it,
//! the layout version and the shard ranges, every page against its CRC-32 — and whether the
//! engine computes, bit for bit, the outcomes it stores for a sample of its designs (or all of
//! them).

use std::path::{Path, PathBuf};

use csea_cube::reading::{Checking, PageCheck};
use csea_dynamics::{Integrated, OutcomeColumn};
use csea_results::provenance::{NOT_RESULTS, SCHEMA_VERSION};
use csea_results::{ResultsError, table};
use csea_sweep::Kernel;
use polars::prelude::DataFrame;
use serde::Serialize;

use crate::Error;

/// How many designs are simulated again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resimulate {
    /// At most this many per file, evenly spread over it, its first and last design included.
    Count(u64),
    All,
}

impl Resimulate {
    /// `N` (a whole number) or `all`.
    pub fn parse(text: &str) -> Result<Resimulate, Error> {
        match text {
            "all" => Ok(Resimulate::All),
            n => n.parse().map(Resimulate::Count).map_err(|_| {
                Error::input(format!("resimulate = {n:?}"), "a whole number of designs, or all")
            }),
        }
    }
}

/// `verify` of a results file or shard directory.
#[derive(Debug, Clone)]
pub struct VerifyRequest {
    pub path: PathBuf,
    pub resimulate: Resimulate,
}

/// What `verify` checked, per file, and whether all of it holds.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyReport {
    pub path: String,
    pub ok: bool,
    pub files: Vec<FileCheck>,
}

/// One file's checks.
#[derive(Debug, Clone, Serialize)]
pub struct FileCheck {
    pub path: String,
    pub schema_version: String,
    /// The engine that wrote the file, and the one that verifies it.
    pub written_by: String,
    pub verified_by: String,
    /// Rows in the footer, and the designs the provenance says the file holds (from `first`).
    pub rows: u64,
    pub expected_rows: u64,
    pub first: u64,
    pub row_groups: usize,
    /// The first row whose design id is not its place in the grid: (row, id found).
    pub id_out_of_place: Option<(u64, u64)>,
    /// Designs simulated again, and every outcome that differs from the stored one.
    pub resimulated: u64,
    pub differences: Vec<Difference>,
    /// Pages checked against their CRC-32, and pages without one (a file another tool wrote).
    pub pages_checked: u64,
    pub pages_unchecked: u64,
    /// The first page that fails its CRC-32 (the rows are then not compared: their values
    /// cannot be trusted).
    pub corrupt: Option<CorruptPage>,
    /// A footer (or page indexes) that fails its digest, or a stored sweep file that fails its
    /// hash: what is wrong (nothing else is then checked).
    pub damaged: Option<String>,
    /// Whether the footer stores its digest (`csea.footer_sha256`), checked (else a file of
    /// another tool: unchecked).
    pub footer_checked: bool,
    /// Column chunks whose footer statistics (min, max, null count, value count) were recomputed
    /// from their rows, and the first that differs.
    pub statistics_checked: u64,
    pub statistics_differ: Option<csea_results::statistics::StatisticDiffers>,
}

/// A page whose bytes fail its CRC-32.
#[derive(Debug, Clone, Serialize)]
pub struct CorruptPage {
    pub row_group: usize,
    pub column: String,
    /// The designs of its row group.
    pub designs: String,
    pub fault: String,
}

/// A stored outcome that is not what the engine computes for its design.
#[derive(Debug, Clone, Serialize)]
pub struct Difference {
    pub design: u64,
    pub column: String,
    pub stored: String,
    pub computed: String,
}

impl FileCheck {
    fn ok(&self) -> bool {
        self.rows == self.expected_rows
            && self.corrupt.is_none()
            && self.damaged.is_none()
            && self.statistics_differ.is_none()
            && self.id_out_of_place.is_none()
            && self.differences.is_empty()
    }
}

impl VerifyRequest {
    /// Checks every file; an unreadable file (or one that is not csea's) is an error.
    pub fn run(&self, engine: &csea_results::Engine) -> Result<VerifyReport, Error> {
        let files = match self.path.is_dir() {
            true => csea_results::shard_paths(&self.path)?.0,
            false => vec![self.path.clone()],
        };
        let files = files
            .iter()
            .map(|f| check_file(f, self.resimulate, engine))
            .collect::<Result<Vec<_>, Error>>()?;
        Ok(VerifyReport {
            path: self.path.display().to_string(),
            ok: files.iter().all(FileCheck::ok),
            files,
        })
    }
}

/// The designs of `first..first + rows` simulated again: all, or `n` evenly spread, both ends in.
fn sample(first: u64, rows: u64, how: Resimulate) -> Vec<u64> {
    let n = match how {
        Resimulate::All => rows,
        Resimulate::Count(n) => n.min(rows),
    };
    match n {
        0 => Vec::new(),
        1 => vec![first],
        _ if n == rows => (first..first + rows).collect(),
        _ => (0..n)
            .map(|k| first + (k as u128 * (rows - 1) as u128 / (n - 1) as u128) as u64)
            .collect(),
    }
}

/// The check of a file before anything is checked (what a damaged file's check stays).
fn unchecked(path: &Path, engine: &csea_results::Engine) -> FileCheck {
    FileCheck {
        path: path.display().to_string(),
        schema_version: "unknown (damaged)".into(),
        written_by: "unknown (damaged)".into(),
        verified_by: describe(engine),
        rows: 0,
        expected_rows: 0,
        first: 0,
        row_groups: 0,
        id_out_of_place: None,
        resimulated: 0,
        differences: Vec::new(),
        pages_checked: 0,
        pages_unchecked: 0,
        corrupt: None,
        damaged: None,
        footer_checked: false,
        statistics_checked: 0,
        statistics_differ: None,
    }
}

fn check_file(
    path: &Path,
    how: Resimulate,
    engine: &csea_results::Engine,
) -> Result<FileCheck, Error> {
    match check_pages_and_rows(path, how, engine) {
        // A damaged footer or stored sweep file: that, and nothing more.
        Err(Error::Results(e)) if e.is_corrupt() => {
            Ok(FileCheck { damaged: Some(e.to_string()), ..unchecked(path, engine) })
        }
        other => other,
    }
}

fn check_pages_and_rows(
    path: &Path,
    how: Resimulate,
    engine: &csea_results::Engine,
) -> Result<FileCheck, Error> {
    let (p, rows) = table::read_provenance(path)?;
    if !p.is_results() {
        return Err(Error::Results(ResultsError::NotResults {
            path: path.to_path_buf(),
            reason: NOT_RESULTS.into(),
        }));
    }
    let version = p.schema_version.clone().unwrap_or_else(|| "none".into());
    if version != SCHEMA_VERSION {
        return Err(Error::input(
            format!("{}: csea.schema_version {version}", path.display()),
            format!(
                "this engine verifies files of layout {SCHEMA_VERSION} (re-run the sweep with it)"
            ),
        ));
    }
    if let Some(search) = &p.optimize {
        return Err(Error::input(
            format!("{}: csea.optimize {search:?}", path.display()),
            "verify re-simulates a sweep's designs; this is an optimised table (each row a search, \
             not a stroke of its design): re-run `csea optimize` on the row's design to check one",
        ));
    }
    // A designs sweep's table is in its rows: all of them, for a shard its directory's.
    let spec = match (&p.designs_table, &p.shard) {
        (Some(_), Some(_)) => csea_results::spec_of(path.parent().unwrap_or(Path::new(".")))?,
        _ => csea_results::spec_in(&p, &[path.to_path_buf()])?,
    };
    let grid = spec.grid();
    let (first, expected_rows) = match p.shard {
        Some(_) => {
            let (_, range) = p.shard()?;
            (range.first, range.rows)
        }
        None => (0, grid.len()),
    };
    let wanted = sample(first, expected_rows.min(rows), how);
    let designs: Vec<csea_dynamics::Design> =
        wanted.iter().map(|&id| grid.params(id).validate()).collect::<Result<_, _>>()?;
    let computed = csea_sweep::execute::compute_block(&designs, Kernel::Batched);
    let mut check = FileCheck {
        schema_version: version,
        written_by: describe(&p.engine()),
        rows,
        expected_rows,
        first,
        resimulated: wanted.len() as u64,
        ..unchecked(path, engine)
    };
    let mut columns: Vec<&str> = vec!["design", "status", "steps", "rhs_evals"];
    // The outcomes the sweep stores (`outcomes = [...]`; all by default).
    let stored = grid.outcomes();
    columns.extend(stored.iter().map(|c| c.name));
    // The pages of the columns compared, then every other page, before any row is compared.
    let checking = Checking::start(path, &columns, true, PageCheck::Crc);
    let read = checking.first().and_then(|c| Ok((checking.rest()?, c)));
    let checked = match read {
        Ok((rest, checked)) => {
            check.pages_checked = checked.pages.checked + rest.checked;
            check.pages_unchecked = checked.pages.unchecked + rest.unchecked;
            check.footer_checked = checked.pages.footers_unchecked + rest.footers_unchecked == 0;
            checked
        }
        Err(ResultsError::Corrupt { row_group, column, designs, fault, .. }) => {
            check.corrupt = Some(CorruptPage { row_group, column, designs, fault });
            check.resimulated = 0;
            return Ok(check);
        }
        Err(e) => return Err(e.into()),
    };
    let mut at = 0u64; // rows before this row group
    let mut next = 0usize; // the next sampled design
    // Every column of each row group: its footer statistics are recomputed from its rows.
    let meta = checked.metadata();
    let all: Vec<String> =
        meta.schema_descr.columns().iter().map(|c| c.path_in_schema.join(".")).collect();
    let all: Vec<&str> = all.iter().map(String::as_str).collect();
    for (g, df) in checked.row_groups(&all).enumerate() {
        let df = df?;
        check.row_groups += 1;
        match csea_results::statistics::check_row_group(meta, g, &df) {
            Ok(n) => check.statistics_checked += n,
            Err(d) => {
                check.statistics_differ.get_or_insert(d);
            }
        }
        let n = df.height() as u64;
        let (done, rows) = (&computed, (wanted.as_slice(), &mut next));
        compare_group(path, &df, first + at, &stored, rows, done, &mut check)?;
        at += n;
    }
    Ok(check)
}

fn describe(e: &csea_results::Engine) -> String {
    format!("csea {} (git {})", e.version, e.git_commit.as_deref().unwrap_or("unknown"))
}

/// The checks of one row group holding the designs from `start`: its ids in place, and the stored
/// outcomes of the sampled designs in it against the computed ones.
fn compare_group(
    path: &Path,
    df: &DataFrame,
    start: u64,
    stored: &[&'static OutcomeColumn],
    (wanted, next): (&[u64], &mut usize),
    computed: &[Integrated],
    check: &mut FileCheck,
) -> Result<(), Error> {
    let bad = |what: &str| {
        Error::Results(ResultsError::NotResults {
            path: path.to_path_buf(),
            reason: format!("column {what}"),
        })
    };
    let ids = df
        .column("design")
        .and_then(|c| c.u64().cloned())
        .map_err(|_| bad("design (u64) missing"))?;
    for (row, id) in ids.iter().enumerate() {
        let place = start + row as u64;
        if check.id_out_of_place.is_none() && id != Some(place) {
            check.id_out_of_place = Some((place - check.first, id.unwrap_or(u64::MAX)));
        }
    }
    let end = start + df.height() as u64;
    let status = df
        .column("status")
        .and_then(|c| c.str().cloned())
        .map_err(|_| bad("status (string) missing"))?;
    let counts = |name: &str| df.column(name).and_then(|c| c.u64().cloned()).map_err(|_| bad(name));
    let (steps, evals) = (counts("steps")?, counts("rhs_evals")?);
    let floats: Vec<_> = stored
        .iter()
        .map(|c| df.column(c.name).and_then(|s| s.f64().cloned()).map_err(|_| bad(c.name)))
        .collect::<Result<_, _>>()?;
    while *next < wanted.len() && wanted[*next] < end {
        let (id, r) = (wanted[*next], &computed[*next]);
        let row = (id - start) as usize;
        let mut differ = |column: &str, stored: String, computed: String| {
            if stored != computed {
                check.differences.push(Difference {
                    design: id,
                    column: column.into(),
                    stored,
                    computed,
                });
            }
        };
        differ(
            "status",
            status.get(row).unwrap_or("null").into(),
            r.outcome.status.as_str().into(),
        );
        differ("steps", format!("{:?}", steps.get(row)), format!("{:?}", Some(r.outcome.steps)));
        differ("rhs_evals", format!("{:?}", evals.get(row)), format!("{:?}", Some(r.rhs_evals)));
        for (c, col) in stored.iter().zip(&floats) {
            // Bit for bit: the text of a float is its shortest exact form.
            let stored = col.get(row).map_or("null".to_string(), |v| format!("{v:?}"));
            let value = r.outcome.lift_off.and_then(|l| (c.get)(&l));
            differ(c.name, stored, value.map_or("null".to_string(), |v| format!("{v:?}")));
        }
        *next += 1;
    }
    Ok(())
}

/// The report as the command line prints it.
pub fn text(r: &VerifyReport) -> String {
    let mut s = String::new();
    for f in &r.files {
        s += &format!("results      {}\n", f.path);
        if let Some(d) = &f.damaged {
            s += &format!("DAMAGED      {d}\n");
            continue;
        }
        s += &format!("layout       {} (csea.schema_version)\n", f.schema_version);
        s += "sweep file   its stored text gives its csea.spec_sha256: intact\n";
        s += &format!("written by   {}; verified by {}\n", f.written_by, f.verified_by);
        let rows_ok = if f.rows == f.expected_rows { "as the provenance says" } else { "DIFFERS" };
        s += &match (&f.corrupt, f.pages_unchecked) {
            (Some(c), _) => format!(
                "pages        CORRUPTED: row group {}, column `{}` ({}): {}; the rows were not \
                 compared\n",
                c.row_group, c.column, c.designs, c.fault
            ),
            (None, 0) => format!(
                "pages        all {} checked against their CRC-32: intact\n",
                f.pages_checked
            ),
            (None, u) => format!(
                "pages        {} checked against their CRC-32: intact; {u} without one (written by \
                 another tool?): unchecked\n",
                f.pages_checked
            ),
        };
        s += &format!(
            "rows         {} in the footer, {} expected from design {}: {rows_ok}\n",
            f.rows, f.expected_rows, f.first
        );
        if f.corrupt.is_some() {
            continue;
        }
        s += match f.footer_checked {
            true => "footer       checked against its SHA-256 (csea.footer_sha256): intact\n",
            false => {
                "footer       unchecked: it stores no csea.footer_sha256 (written by another tool?)\n"
            }
        };
        s += &match &f.statistics_differ {
            None => format!(
                "statistics   {} column chunks' min, max, null and value counts recomputed from \
                 their rows: all equal\n",
                f.statistics_checked
            ),
            Some(d) => format!(
                "statistics   DIFFER: row group {}, column {}: the footer's {} is {}, its rows give \
                 {}\n",
                d.row_group, d.column, d.statistic, d.footer, d.rows
            ),
        };
        s += &match f.id_out_of_place {
            None => "design ids   every row's id is its place in the grid\n".to_string(),
            Some((row, id)) => format!("design ids   DIFFER: row {row} holds design {id}\n"),
        };
        s += &format!(
            "resimulated  {} designs, every outcome compared bit for bit: {}\n",
            f.resimulated,
            if f.differences.is_empty() {
                "all equal".to_string()
            } else {
                format!("{} DIFFER", f.differences.len())
            }
        );
        for d in f.differences.iter().take(20) {
            s += &format!(
                "  design {} {}: stored {}, computed {}\n",
                d.design, d.column, d.stored, d.computed
            );
        }
        if f.differences.len() > 20 {
            s += &format!("  … and {} more\n", f.differences.len() - 20);
        }
    }
    s += if r.ok {
        "verified\n"
    } else {
        "NOT verified: the file is not what its provenance says\n"
    };
    s
}
