//! Designs from a table: each row one design, its columns parameter names (any subset; the rest
//! from `[base]` and the model defaults), in a sweep file's `[designs] file = "…"` or given as
//! `csea sweep --designs FILE`.
//!
//! The table is read elsewhere (a CSV or parquet file: `csea_results::designs`); here its cells
//! are checked and become the grid's [`Sampled`] rows, each error naming the file, the row (and
//! its line in a CSV), the column, the value and what is allowed.

use csea_dynamics::{ParamName, ParamValue};
use serde::Serialize;

use crate::error::SpecError;
use crate::grid::Sampled;

/// One column of a designs table as read: numbers (null as NaN) or texts (null as `None`).
#[derive(Debug, Clone, PartialEq)]
pub enum DesignsColumn {
    Numbers(Vec<f64>),
    Texts(Vec<Option<String>>),
}

impl DesignsColumn {
    fn len(&self) -> usize {
        match self {
            DesignsColumn::Numbers(v) => v.len(),
            DesignsColumn::Texts(v) => v.len(),
        }
    }
}

/// What a results file records of its designs table: the file as named, its SHA-256, its rows and
/// its columns (`csea.designs` in the metadata).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct DesignsRef {
    pub file: String,
    pub sha256: String,
    pub rows: u64,
    pub columns: Vec<String>,
}

/// A designs table, checked: its reference and its rows.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignsTable {
    pub reference: DesignsRef,
    pub rows: Sampled,
    /// The line in the file of each row (a CSV's; none for parquet).
    pub lines: Option<Vec<u64>>,
}

impl DesignsTable {
    /// The table of `columns` (named by `names`) read from `file`, whose bytes hash to `sha256`:
    /// every name a parameter, once; every cell a value of its parameter's kind.
    pub fn new(
        file: &str,
        sha256: &str,
        names: &[String],
        columns: Vec<DesignsColumn>,
        lines: Option<Vec<u64>>,
    ) -> Result<DesignsTable, SpecError> {
        let err = |key: Option<String>, message: String| SpecError {
            file: file.to_string(),
            line: None,
            key,
            message,
        };
        let mut params = Vec::with_capacity(names.len());
        for (i, n) in names.iter().enumerate() {
            let p = ParamName::parse(n).map_err(|_| {
                err(
                    Some(n.clone()),
                    format!(
                        "column `{n}` is not a parameter; a designs table's columns are parameter \
                         names: {}",
                        ParamName::known_list()
                    ),
                )
            })?;
            if names[..i].contains(n) {
                return Err(err(Some(n.clone()), format!("column `{n}` appears twice")));
            }
            params.push(p);
        }
        let rows = columns.first().map_or(0, DesignsColumn::len);
        if params.is_empty() || rows == 0 {
            return Err(err(
                None,
                "no designs: the table needs a header of parameter names and at least one row"
                    .into(),
            ));
        }
        let at = |row: usize| match &lines {
            Some(l) => format!("row {row} (line {})", l[row]),
            None => format!("row {row}"),
        };
        let mut values = vec![ParamValue::Number(0.0); rows * params.len()];
        for (k, (p, column)) in params.iter().zip(&columns).enumerate() {
            let bad = |row: usize, shown: String| {
                let allowed = match p.is_numeric() {
                    true => format!("a number in {}", p.unit()),
                    false => p
                        .choices()
                        .iter()
                        .map(|c| format!("\"{c}\""))
                        .collect::<Vec<_>>()
                        .join(" or "),
                };
                let mut e = err(
                    Some(p.as_str().to_string()),
                    format!(
                        "{}, column `{p}`: {shown} is not allowed: expected {allowed}",
                        at(row)
                    ),
                );
                e.line = lines.as_ref().map(|l| l[row] as usize);
                e
            };
            for row in 0..rows {
                let v = match (column, p.is_numeric()) {
                    (DesignsColumn::Numbers(xs), true) if xs[row].is_finite() => {
                        ParamValue::Number(xs[row])
                    }
                    (DesignsColumn::Numbers(xs), _) => return Err(bad(row, xs[row].to_string())),
                    (DesignsColumn::Texts(ts), numeric) => {
                        let t = ts[row].as_deref().unwrap_or("").trim();
                        let parsed = match numeric {
                            true => t
                                .parse::<f64>()
                                .ok()
                                .filter(|x| x.is_finite())
                                .map(ParamValue::Number),
                            false => p.parse_value(t).ok(),
                        };
                        parsed.ok_or_else(|| bad(row, format!("{t:?}")))?
                    }
                };
                values[row * params.len() + k] = v;
            }
        }
        let reference = DesignsRef {
            file: file.to_string(),
            sha256: sha256.to_string(),
            rows: rows as u64,
            columns: names.to_vec(),
        };
        let rows = Sampled::new(params, values).expect("distinct names, whole rows");
        Ok(DesignsTable { reference, rows, lines })
    }

    /// Where design row `row` is in the file, for messages: `row 3 (line 5)`.
    pub fn at(&self, row: u64) -> String {
        match &self.lines {
            Some(l) => format!("row {row} (line {})", l[row as usize]),
            None => format!("row {row}"),
        }
    }
}
