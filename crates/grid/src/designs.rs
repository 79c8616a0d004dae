//! Designs from a table: each row one design, its columns parameter names (any subset; the rest
//! from `[base]` and the model defaults), variables the sweep declares, or text columns naming the
//! rows (`[designs] text = ["motor"]`), in a sweep file's `[designs] file = "…"` or given as
//! `csea sweep --designs FILE`.
//!
//! The table is read elsewhere (a CSV or parquet file: `csea_results::designs`); here its cells
//! are checked and become the grid's [`Sampled`] rows, each error naming the file, the row (and
//! its line in a CSV), the column, the value and what is allowed.

use csea_dynamics::{ParamName, ParamValue};
use serde::Serialize;

use crate::error::SpecError;
use crate::grid::{Labels, Sampled};
use crate::variables::{Name, Variable};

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

/// A designs table as read: its reference, its columns (checked against a sweep's parameters,
/// variables and text columns by [`DesignsTable::resolve`]) and where each row is in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignsTable {
    pub reference: DesignsRef,
    pub columns: Vec<DesignsColumn>,
    /// The line in the file of each row (a CSV's; none for parquet).
    pub lines: Option<Vec<u64>>,
}

/// The earliest cell of a designs table that is not a value of its column's kind: its row and
/// the error that names it (None: every cell is one).
pub type Unparsed = Option<(usize, SpecError)>;

impl DesignsTable {
    /// The table of `columns` (named by `names`) read from `file`, whose bytes hash to `sha256`:
    /// every name once, and at least one row.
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
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(err(Some(n.clone()), format!("column `{n}` appears twice")));
            }
        }
        let rows = columns.first().map_or(0, DesignsColumn::len);
        if names.is_empty() || rows == 0 {
            return Err(err(
                None,
                "no designs: the table needs a header of parameter names and at least one row"
                    .into(),
            ));
        }
        let reference = DesignsRef {
            file: file.to_string(),
            sha256: sha256.to_string(),
            rows: rows as u64,
            columns: names.to_vec(),
        };
        Ok(DesignsTable { reference, columns, lines })
    }

    /// The table's rows as a grid's sampled rows and its text columns: every column a
    /// parameter, a declared variable (`variables`) or one of the text columns the sweep names
    /// (`texts`); every cell a value of its column's kind.
    ///
    /// A cell that is not a value of its kind does not stop the rows: the earliest in file order
    /// (its row and error) comes back beside them, its cell the column's default (a number NaN),
    /// so that the caller reports whichever of it and the first design the model refuses comes
    /// first in the file.
    pub fn resolve(
        &self,
        variables: &[&'static Variable],
        texts: &[String],
    ) -> Result<(Sampled, Option<Labels>, Unparsed), SpecError> {
        let file = &self.reference.file;
        let names = &self.reference.columns;
        let err = |key: Option<String>, message: String| SpecError {
            file: file.to_string(),
            line: None,
            key,
            message,
        };
        let mut params: Vec<(Name, &DesignsColumn)> = Vec::with_capacity(names.len());
        let mut labels: Vec<(&str, &DesignsColumn)> = Vec::new();
        for (n, column) in names.iter().zip(&self.columns) {
            if texts.contains(n) {
                labels.push((n, column));
                continue;
            }
            let name = ParamName::parse(n)
                .map(Name::Param)
                .ok()
                .or_else(|| variables.iter().find(|v| v.name == *n).map(|&v| Name::Var(v)))
                .ok_or_else(|| {
                    err(
                        Some(n.clone()),
                        format!(
                            "column `{n}` is not a parameter, a variable the sweep declares nor \
                             one of its text columns ([designs] text = [...]); the parameters \
                             are: {}",
                            ParamName::known_list()
                        ),
                    )
                })?;
            params.push((name, column));
        }
        for t in texts {
            if !names.contains(t) {
                return Err(err(
                    Some(t.clone()),
                    format!(
                        "[designs] text names `{t}`, which is not a column of the table (its \
                         columns: {})",
                        names.join(", ")
                    ),
                ));
            }
        }
        if params.is_empty() {
            return Err(err(None, "no designs: the table has no parameter column".into()));
        }
        let rows = self.reference.rows as usize;
        let (values, unparsed) = self.cells(&params);
        let names = params.iter().map(|(n, _)| *n).collect();
        let sampled = Sampled::new(names, values).expect("distinct names, whole rows");
        let labels = (!labels.is_empty()).then(|| label_rows(&labels, rows));
        Ok((sampled, labels, unparsed))
    }

    /// The cells of the columns `params`, row-major, each a value of its column's kind, and the
    /// earliest cell (in file order) that is not one: its row and error (the cell is then the
    /// column's default, NaN for a number).
    fn cells(
        &self,
        params: &[(Name, &DesignsColumn)],
    ) -> (Vec<ParamValue>, Option<(usize, SpecError)>) {
        let file = &self.reference.file;
        let err = |key: Option<String>, message: String| SpecError {
            file: file.to_string(),
            line: None,
            key,
            message,
        };
        let rows = self.reference.rows as usize;
        let lines = &self.lines;
        let at = |row: usize| match lines {
            Some(l) => format!("row {row} (line {})", l[row]),
            None => format!("row {row}"),
        };
        let mut values = vec![ParamValue::Number(0.0); rows * params.len()];
        let mut first: Option<(usize, SpecError)> = None;
        for (k, &(p, column)) in params.iter().enumerate() {
            let bad = |row: usize, shown: String| {
                let allowed = match p.param() {
                    Some(q) if !q.is_numeric() => q
                        .choices()
                        .iter()
                        .map(|c| format!("\"{c}\""))
                        .collect::<Vec<_>>()
                        .join(" or "),
                    _ => format!("a number in {}", p.unit()),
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
            // Only rows before the earliest bad cell so far can hold an earlier one.
            let end = first.as_ref().map_or(rows, |(row, _)| *row);
            for row in 0..end {
                let v = match (column, p.is_numeric()) {
                    (DesignsColumn::Numbers(xs), true) if xs[row].is_finite() => {
                        Ok(ParamValue::Number(xs[row]))
                    }
                    (DesignsColumn::Numbers(xs), _) => Err(bad(row, xs[row].to_string())),
                    (DesignsColumn::Texts(ts), numeric) => {
                        let t = ts[row].as_deref().unwrap_or("").trim();
                        let parsed = match (numeric, p.param()) {
                            (false, Some(q)) => q.parse_value(t).ok(),
                            _ => t
                                .parse::<f64>()
                                .ok()
                                .filter(|x| x.is_finite())
                                .map(ParamValue::Number),
                        };
                        parsed.ok_or_else(|| bad(row, format!("{t:?}")))
                    }
                };
                match v {
                    Ok(v) => values[row * params.len() + k] = v,
                    Err(e) => {
                        let placeholder =
                            p.param().map_or(ParamValue::Number(f64::NAN), |q| {
                                match q.is_numeric() {
                                    true => ParamValue::Number(f64::NAN),
                                    false => csea_dynamics::Params::default().get(q),
                                }
                            });
                        values[row * params.len() + k] = placeholder;
                        first = Some((row, e));
                        break;
                    }
                }
            }
        }
        (values, first)
    }

    /// Where design row `row` is in the file, for messages: `row 3 (line 5)`.
    pub fn at(&self, row: u64) -> String {
        match &self.lines {
            Some(l) => format!("row {row} (line {})", l[row as usize]),
            None => format!("row {row}"),
        }
    }
}

/// A designs table's text columns `labels` over its `rows` rows (a number as written).
fn label_rows(labels: &[(&str, &DesignsColumn)], rows: usize) -> Labels {
    let mut texts = Vec::with_capacity(rows * labels.len());
    for row in 0..rows {
        for (_, column) in labels {
            texts.push(match column {
                DesignsColumn::Texts(ts) => ts[row].clone().unwrap_or_default(),
                DesignsColumn::Numbers(xs) => xs[row].to_string(),
            });
        }
    }
    Labels {
        names: labels.iter().map(|(n, _)| n.to_string()).collect(),
        texts: std::sync::Arc::new(texts),
    }
}
