//! Where a results file comes from: its layout version, the key-value metadata every results file
//! carries (the sweep file, its hash, the engine and commit, the grid's size and axes, the shard),
//! and the shards of a sweep split across processes.

use std::collections::BTreeMap;
use std::path::Path;

use csea_grid::{DesignsTable, Grid, Spec};

use crate::error::ResultsError;

/// Designs per chunk: the unit of checkpointing and one row group of a results file.
pub const CHUNK_DESIGNS: u64 = 8192;

/// Version of the table layout; bumped when columns or metadata keys change meaning. Version 3
/// added the `contact` parameter and the outcomes `v_liftoff`, `height_liftoff` and `x_liftoff`;
/// version 4 writes the CVT-only parameters null on SEA rows (unless they are axes) and each
/// column's unit in its field metadata; version 5 added the real actuator's parameters
/// (`force_limit`, `cvt_efficiency`) and the outcomes `apex_height`, the energy budget and its
/// residual; version 6 protects what the page checksums do not cover (the footer's SHA-256 under
/// `csea.footer_sha256`, each column chunk's page-header CRC-32, `csea_parquet::footer`), stores
/// the units also as one JSON object (`csea.units`) and names text columns `large_string` in the
/// arrow schema. Files of versions 2 to 5 are still read (version 2 holds strokes of the `bilateral`
/// rule); a column they predate is refused by name ([`older_schema`]).
pub const SCHEMA_VERSION: &str = "6";

/// The oldest layout this engine reads.
pub const OLDEST_SCHEMA_VERSION: u32 = 2;

/// The columns each layout version added, for the message that names a column an older file
/// lacks.
const ADDED_IN: [(&str, u32); 15] = [
    ("v_liftoff", 3),
    ("height_liftoff", 3),
    ("x_liftoff", 3),
    ("contact", 3),
    ("force_limit", 5),
    ("cvt_efficiency", 5),
    ("apex_height", 5),
    ("motor_work", 5),
    ("joule_heat", 5),
    ("electrical_energy", 5),
    ("cvt_loss", 5),
    ("hard_stop_loss", 5),
    ("spring_energy_liftoff", 5),
    ("jump_efficiency", 5),
    ("energy_residual", 5),
];

/// The layout version of a results file's metadata (files without one are not csea's and are
/// judged by their columns elsewhere); a version newer than this engine's is refused.
pub fn schema_version(path: &Path, meta: &BTreeMap<String, String>) -> Result<u32, ResultsError> {
    let supported: u32 = SCHEMA_VERSION.parse().expect("a whole number");
    let Some(text) = meta.get(keys::SCHEMA_VERSION) else { return Ok(supported) };
    match text.trim().parse::<u32>() {
        Ok(v) if v <= supported => Ok(v),
        _ => Err(ResultsError::NewerSchema {
            path: path.to_path_buf(),
            found: text.clone(),
            supported: SCHEMA_VERSION,
        }),
    }
}

/// The error for a column `column` that a file of layout `version` lacks, if a later layout
/// added it.
pub fn older_schema(path: &Path, version: u32, column: &str) -> Option<ResultsError> {
    let since = ADDED_IN.iter().find(|(c, v)| *c == column && version < *v)?.1;
    Some(ResultsError::OlderSchema {
        path: path.to_path_buf(),
        column: column.to_string(),
        found: version,
        since,
    })
}

/// Why a parquet file is not a results file: what it lacks, and the usual cause.
pub const NOT_RESULTS: &str = "not a csea results file: it has none of csea's provenance (csea.spec, \
     csea.spec_sha256, the engine) nor its units (csea.units); a file written again by another tool \
     (polars' write_parquet, say) keeps the columns but drops them (docs/formats.md)";

/// Metadata keys written into every results file (parquet key-value metadata).
pub mod keys {
    /// The sweep file's text.
    pub const SPEC: &str = "csea.spec";
    /// SHA-256 (hex) of the sweep file's text.
    pub const SPEC_SHA256: &str = "csea.spec_sha256";
    /// The engine version that computed the rows.
    pub const ENGINE_VERSION: &str = "csea.engine_version";
    /// The git commit of the engine's source, or `unknown`.
    pub const GIT_COMMIT: &str = "csea.git_commit";
    /// Table layout version.
    pub const SCHEMA_VERSION: &str = "csea.schema_version";
    /// Designs in the whole grid.
    pub const DESIGNS: &str = "csea.designs";
    /// Rows per row group (a checkpoint unit).
    pub const CHUNK_DESIGNS: &str = "csea.chunk_designs";
    /// JSON list of the axis names, in order.
    pub const AXES: &str = "csea.axes";
    /// Only in shard files: `I/N`.
    pub const SHARD: &str = "csea.shard";
    /// Only in shard files: the first design id and the number of rows, `FIRST+ROWS`.
    pub const SHARD_RANGE: &str = "csea.shard_range";
    /// An optimised grid (`csea optimize --sweep`): the search, objective and constraints.
    pub const OPTIMIZE: &str = "csea.optimize";
    /// A designs sweep (`[designs]`): its table's file, SHA-256, rows and columns (JSON).
    pub const DESIGNS_TABLE: &str = "csea.designs_table";
}

/// Who computed a table: the engine version and, where known, its git commit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Engine {
    pub version: String,
    pub git_commit: Option<String>,
}

impl Engine {
    /// This engine, built from the commit `git_commit` (which the binaries' build scripts record
    /// as `CSEA_GIT_COMMIT`): the workspace's version.
    pub fn of_build(git_commit: Option<&str>) -> Engine {
        Engine {
            version: env!("CARGO_PKG_VERSION").into(),
            git_commit: git_commit.map(str::to_string),
        }
    }
}

/// The file-level metadata of a results file, as written.
pub fn provenance(
    spec_text: &str,
    spec_sha256: &str,
    grid: &Grid,
    engine: &Engine,
    chunk: u64,
) -> Vec<(String, String)> {
    let axes: Vec<String> = grid.axes().iter().map(|a| format!("\"{}\"", a.name)).collect();
    vec![
        (keys::SPEC.into(), spec_text.into()),
        (keys::SPEC_SHA256.into(), spec_sha256.into()),
        (keys::ENGINE_VERSION.into(), engine.version.clone()),
        (keys::GIT_COMMIT.into(), engine.git_commit.clone().unwrap_or_else(|| "unknown".into())),
        (keys::SCHEMA_VERSION.into(), SCHEMA_VERSION.into()),
        (keys::DESIGNS.into(), grid.len().to_string()),
        (keys::CHUNK_DESIGNS.into(), chunk.to_string()),
        (keys::AXES.into(), format!("[{}]", axes.join(","))),
    ]
}

/// The metadata of an optimised grid (`csea optimize --sweep`): the grid's provenance, with no
/// chunking, and `what` was searched.
pub fn of_optimized(
    spec: &Spec,
    grid: &Grid,
    engine: &Engine,
    what: String,
) -> Vec<(String, String)> {
    let mut kv = provenance(&spec.text, &spec.sha256, grid, engine, 0);
    kv.extend(designs_table(spec));
    kv.push((keys::OPTIMIZE.into(), what));
    kv
}

/// The metadata of the results of `spec` computed by `engine`, of one shard (with the designs it
/// holds) or of the whole grid.
pub fn of_run(
    spec: &Spec,
    engine: &Engine,
    shard: Option<(Shard, ShardRange)>,
) -> Vec<(String, String)> {
    let mut kv = provenance(&spec.text, &spec.sha256, spec.grid(), engine, CHUNK_DESIGNS);
    kv.extend(designs_table(spec));
    if let Some((s, range)) = shard {
        kv.push((keys::SHARD.into(), s.to_string()));
        kv.push((keys::SHARD_RANGE.into(), range.to_string()));
    }
    kv
}

/// The designs table's entry of a designs sweep's metadata.
fn designs_table(spec: &Spec) -> Option<(String, String)> {
    let d = spec.designs.as_ref()?;
    Some((keys::DESIGNS_TABLE.into(), serde_json::to_string(d).expect("strings and numbers")))
}

/// A results file's provenance read back from its key-value metadata: what [`of_run`] writes,
/// typed. A key the file lacks is `None` (a file of another tool, or of an older layout).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Provenance {
    /// The file it was read from, for messages.
    pub path: std::path::PathBuf,
    /// The sweep file's text and its SHA-256.
    pub spec_text: Option<String>,
    pub spec_sha256: Option<String>,
    /// The engine version and the git commit (`unknown` where the build knew none).
    pub engine_version: Option<String>,
    pub git_commit: Option<String>,
    /// The layout version, as written.
    pub schema_version: Option<String>,
    /// Designs in the whole grid, and the axis names (a JSON list), as written.
    pub designs: Option<String>,
    pub axes: Option<String>,
    /// Only in shard files: `I/N` and `FIRST+ROWS`, as written.
    pub shard: Option<String>,
    pub shard_range: Option<String>,
    /// Only in an optimised grid: what was searched.
    pub optimize: Option<String>,
    /// Only in a designs sweep: its table (JSON of a `DesignsRef`).
    pub designs_table: Option<String>,
}

impl Provenance {
    /// The provenance in the metadata `meta` of the file `path`.
    pub fn of_metadata(path: &Path, meta: &BTreeMap<String, String>) -> Provenance {
        let get = |k: &str| meta.get(k).cloned();
        Provenance {
            path: path.to_path_buf(),
            spec_text: get(keys::SPEC),
            spec_sha256: get(keys::SPEC_SHA256),
            engine_version: get(keys::ENGINE_VERSION),
            git_commit: get(keys::GIT_COMMIT),
            schema_version: get(keys::SCHEMA_VERSION),
            designs: get(keys::DESIGNS),
            axes: get(keys::AXES),
            shard: get(keys::SHARD),
            shard_range: get(keys::SHARD_RANGE),
            optimize: get(keys::OPTIMIZE),
            designs_table: get(keys::DESIGNS_TABLE),
        }
    }

    fn not(&self, reason: impl Into<String>) -> ResultsError {
        ResultsError::NotResults { path: self.path.clone(), reason: reason.into() }
    }

    /// Whether the file is a csea results file (it names its sweep file's hash).
    pub fn is_results(&self) -> bool {
        self.spec_sha256.is_some()
    }

    /// The sweep the file holds, parsed from its stored sweep file; `designs` is a designs
    /// sweep's table, read back from its rows (`csea_results::spec_in` reads it).
    pub fn spec_with(&self, designs: Option<DesignsTable>) -> Result<Spec, ResultsError> {
        let text = self.spec_text.as_deref().ok_or_else(|| self.not("no csea.spec metadata"))?;
        let spec = Spec::parse_with(&self.path.display().to_string(), text, designs);
        let spec = spec.map_err(|e| {
            self.check_text()
                .err()
                .unwrap_or_else(|| self.not(format!("its stored sweep file: {e}")))
        })?;
        match &self.spec_sha256 {
            Some(stored) if *stored != spec.sha256 => Err(self.altered(stored, &spec.sha256)),
            _ => Ok(spec),
        }
    }

    fn altered(&self, stored: &str, computed: &str) -> ResultsError {
        let short = |h: &str| h.chars().take(16).collect::<String>();
        ResultsError::SpecAltered {
            path: self.path.clone(),
            stored: short(stored),
            computed: short(computed),
        }
    }

    /// Checks the stored sweep file's text against its hash (the hash of a designs sweep also
    /// covers its table, so only a parse of it with its rows checks it: [`Provenance::spec_with`]).
    pub fn check_text(&self) -> Result<(), ResultsError> {
        let (Some(text), Some(stored)) = (&self.spec_text, &self.spec_sha256) else {
            return Ok(());
        };
        if self.designs_table.is_some() {
            return Ok(());
        }
        let computed = csea_grid::spec::sha256_hex(text.as_bytes());
        match computed == *stored {
            true => Ok(()),
            false => Err(self.altered(stored, &computed)),
        }
    }

    /// The sweep the file holds, parsed from its stored sweep file (of a designs sweep, whose
    /// table is in its rows: `csea_results::spec_in`).
    pub fn spec(&self) -> Result<Spec, ResultsError> {
        if self.designs_table.is_some() {
            return Err(self.not("a designs sweep: its table is read back from its rows (spec_in)"));
        }
        self.spec_with(None)
    }

    pub(crate) fn not_results(&self, reason: impl Into<String>) -> ResultsError {
        self.not(reason)
    }

    /// The engine that computed the rows (`unknown` commit as none).
    pub fn engine(&self) -> Engine {
        Engine {
            version: self.engine_version.clone().unwrap_or_default(),
            git_commit: self.git_commit.clone().filter(|c| c != "unknown"),
        }
    }

    /// The shard and the designs it holds, of a shard file.
    pub fn shard(&self) -> Result<(Shard, ShardRange), ResultsError> {
        let shard = self.shard.as_deref();
        let shard = shard.ok_or_else(|| self.not("not a csea shard file (no csea.shard metadata)"));
        let shard: Shard = shard?.parse().map_err(|_| self.not("malformed csea.shard metadata"))?;
        let range = self.shard_range.as_deref();
        let range: ShardRange = range
            .ok_or_else(|| self.not("no csea.shard_range metadata"))?
            .parse()
            .map_err(|()| self.not("malformed csea.shard_range metadata"))?;
        Ok((shard, range))
    }

    /// The first of the keys that must agree between the files of one run (the layout, the
    /// sweep file's hash, the engine and its commit) where `other` differs: (key, this file's
    /// value, the other's; `none` where absent).
    pub fn differs(&self, other: &Provenance) -> Option<(&'static str, String, String)> {
        let fields = |p: &Provenance| {
            [
                (keys::SCHEMA_VERSION, p.schema_version.clone()),
                (keys::SPEC_SHA256, p.spec_sha256.clone()),
                (keys::ENGINE_VERSION, p.engine_version.clone()),
                (keys::GIT_COMMIT, p.git_commit.clone()),
            ]
        };
        let none = |v: Option<String>| v.unwrap_or_else(|| "none".into());
        fields(self)
            .into_iter()
            .zip(fields(other))
            .find(|((_, a), (_, b))| a != b)
            .map(|((key, a), (_, b))| (key, none(a), none(b)))
    }
}

/// Shard `index` of `count` (0-based): a contiguous run of whole chunks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// Parses `I/N` with 0 ≤ I < N.
    pub fn parse(text: &str) -> Result<Shard, ResultsError> {
        text.parse()
    }

    /// The file name of this shard's results for sweep `name`.
    pub fn file_name(&self, name: &str) -> String {
        format!("{name}.shard-{:05}-of-{:05}.parquet", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = ResultsError;

    /// `I/N` with whole numbers 0 ≤ I < N: the form of `--shard` and of the `csea.shard` metadata.
    fn from_str(text: &str) -> Result<Shard, ResultsError> {
        let bad = || ResultsError::BadShard { text: text.to_string() };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<u64>().map_err(|_| bad())?,
            n.trim().parse::<u64>().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The designs a shard file holds: `FIRST+ROWS`, the form of the `csea.shard_range` metadata.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardRange {
    /// The first design id.
    pub first: u64,
    /// The number of rows.
    pub rows: u64,
}

impl std::str::FromStr for ShardRange {
    type Err = ();

    fn from_str(text: &str) -> Result<ShardRange, ()> {
        let (first, rows) = text.split_once('+').ok_or(())?;
        Ok(ShardRange {
            first: first.parse().map_err(|_| ())?,
            rows: rows.parse().map_err(|_| ())?,
        })
    }
}

impl std::fmt::Display for ShardRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}+{}", self.first, self.rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a run writes reads back typed; two runs' files differ by their first key; a file
    /// without provenance is named as not csea's.
    #[test]
    fn what_a_run_writes_reads_back_typed() {
        let read_back = |kv: Vec<(String, String)>| {
            Provenance::of_metadata(Path::new("p.parquet"), &kv.into_iter().collect())
        };
        let spec =
            Spec::parse("p.toml", "name = \"p\"\n[axes]\nkm = { values = [1.0, 2.0, 3.0] }\n");
        let spec = spec.unwrap();
        let engine = Engine { version: "9.9.9".into(), git_commit: Some("abc".into()) };
        let shard = (Shard { index: 1, count: 3 }, ShardRange { first: 8192, rows: 1 });
        let p = read_back(of_run(&spec, &engine, Some(shard)));
        assert!(p.is_results() && p.spec().unwrap().sha256 == spec.sha256);
        assert_eq!((p.engine(), p.shard().unwrap()), (engine.clone(), shard));
        assert_eq!((p.designs.as_deref(), p.axes.as_deref()), (Some("3"), Some("[\"km\"]")));
        assert_eq!(p.schema_version.as_deref(), Some(SCHEMA_VERSION));
        // An unknown commit reads back as none; a whole-grid file has no shard.
        let whole = read_back(of_run(&spec, &Engine { git_commit: None, ..engine }, None));
        assert!(whole.engine().git_commit.is_none() && whole.shard().is_err());
        assert_eq!(whole.differs(&p), Some(("csea.git_commit", "unknown".into(), "abc".into())));
        assert_eq!(p.differs(&p), None);
        let none = read_back(Vec::new());
        let e = none.spec().unwrap_err().to_string();
        assert!(!none.is_results() && e.contains("p.parquet") && e.contains("no csea.spec"), "{e}");
    }
}
