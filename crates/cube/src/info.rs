//! A summary of a results file: its provenance and what its rows hold.

use std::collections::BTreeMap;
use std::path::Path;

use csea_parquet::Pages;
use csea_results::{Provenance, ResultsError};
use csea_results::{checked, table};

/// Per-status counts and v_max range of one transmission (or of all rows).
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub rows: u64,
    pub status: BTreeMap<String, u64>,
    /// Smallest and largest v_max \[m/s\] among the rows that lifted off.
    pub v_max: Option<(f64, f64)>,
}

/// What `csea info` prints.
#[derive(Debug, Clone, PartialEq)]
pub struct Info {
    /// The file's provenance, typed.
    pub provenance: Provenance,
    pub rows: u64,
    pub columns: Vec<String>,
    /// Each column's unit, from the file's field metadata (empty for files before layout 4).
    pub units: BTreeMap<String, String>,
    /// Keyed by transmission (`cvt`, `sea`); one group (`best cvt`) for an optimised grid.
    pub groups: BTreeMap<String, Group>,
    /// The file's pages checked against their CRC-32 (every page of every column), and those
    /// without one (a file another tool wrote).
    pub pages: Pages,
    /// The design ids whose status is `no_lift_off` (a sweep's results; empty for an optimised
    /// grid), for the horizon check (`csea_sweep::horizon`).
    pub no_lift_off: Vec<u64>,
}

/// Reads the metadata and summarises the rows of a results file, every page checked against its
/// CRC-32: the pages of the columns the summary reads before they are decoded, and every other
/// page meanwhile, on another thread ([`checked::other_pages`] beside [`summary`]'s reading), so
/// that a corrupted page anywhere in the file refuses it.
pub fn info(path: &Path) -> Result<Info, ResultsError> {
    let head = head(path)?;
    let (others, info) =
        rayon::join(|| checked::other_pages(path, head.wanted), || summarise(path, head.clone()));
    let mut info = info?;
    info.pages += others?;
    Ok(info)
}

/// [`info`] without the check of the pages it does not read (its `pages` counts those it
/// reads). The footer gives the metadata, the row count and the columns; the rows are read one
/// row group at a time, four columns of it (their pages checked first), so memory stays that of
/// one row group whatever the file's size.
pub fn summary(path: &Path) -> Result<Info, ResultsError> {
    summarise(path, head(path)?)
}

/// What the footer says of a results file, and the columns its summary reads.
#[derive(Clone)]
struct Head {
    provenance: Provenance,
    rows: u64,
    columns: Vec<String>,
    units: BTreeMap<String, String>,
    wanted: &'static [&'static str],
}

fn head(path: &Path) -> Result<Head, ResultsError> {
    let (provenance, rows) = table::read_provenance(path)?;
    if !provenance.is_results() {
        return Err(ResultsError::NotResults {
            path: path.to_path_buf(),
            reason: "not a csea results file (no csea.spec_sha256 metadata)".into(),
        });
    }
    let columns = table::read_schema_names(path)?;
    let units = table::read_units(path)?;
    // An optimised grid (`csea optimize --sweep`) has no transmission column: one group.
    let by_transmission = columns.iter().any(|c| c == "transmission");
    let wanted: &[&str] = match (by_transmission, provenance.optimize.is_some()) {
        (true, _) => &["design", "status", "transmission", "v_max"],
        (false, false) => &["design", "status", "v_max"],
        (false, true) => &["status", "v_max"],
    };
    Ok(Head { provenance, rows, columns, units, wanted })
}

fn summarise(path: &Path, head: Head) -> Result<Info, ResultsError> {
    let Head { provenance, rows, columns, units, wanted } = head;
    let by_transmission = columns.iter().any(|c| c == "transmission");
    let optimised = provenance.optimize.is_some();
    let single = if optimised { "best cvt" } else { "all" };
    let mut no_lift_off = Vec::new();
    let mut groups: BTreeMap<String, Group> = BTreeMap::new();
    let (pages, frames) = table::row_groups(path, wanted)?;
    for df in frames {
        let df = df?;
        let not = |what: &str| ResultsError::NotResults {
            path: path.to_path_buf(),
            reason: format!("column {what}"),
        };
        let status = df
            .column("status")
            .and_then(|c| c.str().cloned())
            .map_err(|_| not("status (string) missing"))?;
        let trans = match by_transmission {
            true => Some(
                df.column("transmission")
                    .and_then(|c| c.str().cloned())
                    .map_err(|_| not("transmission (string) missing"))?,
            ),
            false => None,
        };
        let vmax = df
            .column("v_max")
            .and_then(|c| c.f64().cloned())
            .map_err(|_| not("v_max (f64) missing"))?;
        if !optimised {
            let ids = df
                .column("design")
                .and_then(|c| c.u64().cloned())
                .map_err(|_| not("design (u64) missing"))?;
            let failed = status.iter().zip(ids.iter()).filter(|(s, _)| *s == Some("no_lift_off"));
            no_lift_off.extend(failed.filter_map(|(_, id)| id));
        }
        for (i, (s, v)) in status.iter().zip(vmax.iter()).enumerate() {
            let key = match &trans {
                Some(t) => t.get(i).unwrap_or("?"),
                None => single,
            };
            if !groups.contains_key(key) {
                groups.insert(
                    key.to_string(),
                    Group { rows: 0, status: BTreeMap::new(), v_max: None },
                );
            }
            let g = groups.get_mut(key).expect("inserted above");
            g.rows += 1;
            match g.status.get_mut(s.unwrap_or("?")) {
                Some(n) => *n += 1,
                None => {
                    g.status.insert(s.unwrap_or("?").to_string(), 1);
                }
            }
            if let Some(v) = v {
                g.v_max = Some(g.v_max.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))));
            }
        }
    }
    Ok(Info { provenance, rows, columns, units, groups, pages, no_lift_off })
}
