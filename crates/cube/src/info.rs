//! A summary of a results file: its provenance and what its rows hold.

use std::collections::BTreeMap;
use std::path::Path;

use csea_parquet::Pages;
use csea_results::provenance::NOT_RESULTS;
use csea_results::table;
use csea_results::{Provenance, ResultsError};

use crate::reading::{Checked, Checking, PageCheck};

/// Per-status counts and the range of the summarised outcome ([`Info::summary`]) of one
/// transmission (or of all rows).
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub rows: u64,
    pub status: BTreeMap<String, u64>,
    /// Smallest and largest value of the summarised outcome among the rows that lifted off.
    pub range: Option<(f64, f64)>,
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
    /// The outcome whose range each group gives: `apex_height`, or `v_max` in a file without it
    /// (a layout before 5, or a sweep that did not store it); none if the file has neither.
    pub summary: Option<&'static str>,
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
/// CRC-32 ([`crate::reading`]): the pages of the columns the summary reads while it reads the
/// footer's metadata, and before it decodes them; every other page meanwhile, on the same other
/// thread, so that a corrupted page anywhere in the file refuses it.
pub fn info(path: &Path) -> Result<Info, ResultsError> {
    info_with(path, PageCheck::Crc)
}

/// [`info`] with its pages checked or not ([`PageCheck::Skip`] only to measure the check). The
/// footer gives the metadata, the row count and the columns; the rows are read one row group at
/// a time, four columns of it, so memory stays that of one row group whatever the file's size.
pub fn info_with(path: &Path, check: PageCheck) -> Result<Info, ResultsError> {
    let checking = Checking::start(path, SUMMARY_COLUMNS, true, check);
    let head = head(path)?;
    let mut info = summarise(path, head, &checking.first()?)?;
    info.pages += checking.rest()?;
    Ok(info)
}

/// The columns a summary may read (those a file has, see [`Head::wanted`]).
const SUMMARY_COLUMNS: &[&str] = &["design", "status", "transmission", "apex_height", "v_max"];

/// What the footer says of a results file, and the columns its summary reads.
struct Head {
    provenance: Provenance,
    rows: u64,
    columns: Vec<String>,
    units: BTreeMap<String, String>,
    wanted: Vec<&'static str>,
    summary: Option<&'static str>,
}

fn head(path: &Path) -> Result<Head, ResultsError> {
    let (provenance, rows) = table::read_provenance(path)?;
    if !provenance.is_results() {
        return Err(ResultsError::NotResults {
            path: path.to_path_buf(),
            reason: NOT_RESULTS.into(),
        });
    }
    let columns = table::read_schema_names(path)?;
    let units = table::read_units(path)?;
    // An optimised grid (`csea optimize --sweep`) has no transmission column: one group.
    let by_transmission = columns.iter().any(|c| c == "transmission");
    let mut wanted: Vec<&'static str> = match (by_transmission, provenance.optimize.is_some()) {
        (true, _) => vec!["design", "status", "transmission"],
        (false, false) => vec!["design", "status"],
        (false, true) => vec!["status"],
    };
    let summary = ["apex_height", "v_max"].into_iter().find(|c| columns.iter().any(|n| n == c));
    wanted.extend(summary);
    Ok(Head { provenance, rows, columns, units, wanted, summary })
}

fn summarise(path: &Path, head: Head, checked: &Checked) -> Result<Info, ResultsError> {
    let Head { provenance, rows, columns, units, wanted, summary } = head;
    let by_transmission = columns.iter().any(|c| c == "transmission");
    let optimised = provenance.optimize.is_some();
    let single = if optimised { "best cvt" } else { "all" };
    let mut no_lift_off = Vec::new();
    let mut groups: BTreeMap<String, Group> = BTreeMap::new();
    let pages = checked.pages;
    for df in checked.row_groups(&wanted) {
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
        let values: Vec<Option<f64>> = match summary {
            Some(c) => df
                .column(c)
                .and_then(|c| c.f64().cloned())
                .map_err(|_| not(&format!("{c} (f64) missing")))?
                .iter()
                .collect(),
            None => vec![None; df.height()],
        };
        if !optimised {
            let ids = df
                .column("design")
                .and_then(|c| c.u64().cloned())
                .map_err(|_| not("design (u64) missing"))?;
            let failed = status.iter().zip(ids.iter()).filter(|(s, _)| *s == Some("no_lift_off"));
            no_lift_off.extend(failed.filter_map(|(_, id)| id));
        }
        for (i, (s, &v)) in status.iter().zip(&values).enumerate() {
            let key = match &trans {
                Some(t) => t.get(i).unwrap_or("?"),
                None => single,
            };
            if !groups.contains_key(key) {
                groups.insert(
                    key.to_string(),
                    Group { rows: 0, status: BTreeMap::new(), range: None },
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
                g.range = Some(g.range.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))));
            }
        }
    }
    Ok(Info { provenance, rows, columns, units, summary, groups, pages, no_lift_off })
}
