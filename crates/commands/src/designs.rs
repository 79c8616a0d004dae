//! Designs tables read from their files: a CSV (a header of parameter names, one design per row)
//! or a parquet file (one column per parameter), and the sweeps that run them (`[designs] file =
//! "…"` in a sweep file, or a designs file alone).

use std::path::{Path, PathBuf};

use csea_grid::spec::sha256_hex;
use csea_grid::{DesignsColumn, DesignsTable, Spec, SpecError};
use polars::prelude::{DataFrame, DataType, ParquetReader, SerReader};

fn error(file: &str, message: String) -> SpecError {
    SpecError { file: file.to_string(), line: None, key: None, message }
}

/// The designs table at `path` (named `file` in messages and the provenance): a `.csv` or a
/// `.parquet` file.
pub fn read_table(path: &Path, file: &str) -> Result<DesignsTable, SpecError> {
    let bytes = std::fs::read(path)
        .map_err(|e| error(file, format!("cannot read the designs table: {e}")))?;
    let sha = sha256_hex(&bytes);
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "csv" => csv_table(&bytes, file, &sha),
        "parquet" => parquet_table(bytes, file, &sha),
        other => Err(error(
            file,
            format!("\"{other}\" is not allowed as its extension: expected .csv or .parquet"),
        )),
    }
}

fn csv_table(bytes: &[u8], file: &str, sha: &str) -> Result<DesignsTable, SpecError> {
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(bytes);
    let names: Vec<String> = reader
        .headers()
        .map_err(|e| error(file, format!("its header: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut columns: Vec<Vec<Option<String>>> = vec![Vec::new(); names.len()];
    let mut lines = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            SpecError { line, ..error(file, format!("not a CSV row: {e}")) }
        })?;
        lines.push(record.position().map_or(0, |p| p.line()));
        for (k, cell) in record.iter().enumerate() {
            columns[k].push(Some(cell.to_string()));
        }
    }
    let columns = columns.into_iter().map(DesignsColumn::Texts).collect();
    DesignsTable::new(file, sha, &names, columns, Some(lines))
}

fn parquet_table(bytes: Vec<u8>, file: &str, sha: &str) -> Result<DesignsTable, SpecError> {
    let df = ParquetReader::new(std::io::Cursor::new(bytes))
        .finish()
        .map_err(|e| error(file, format!("not a parquet file: {e}")))?;
    frame_columns(&df, file, sha)
}

/// A data frame (e.g. handed over from Python) as a designs table named `file`; its SHA-256 is
/// of its contents (each column's name, then its values: a number's 8 bytes, a text's bytes).
pub fn frame_table(df: &DataFrame, file: &str) -> Result<DesignsTable, SpecError> {
    let mut bytes = Vec::new();
    for c in df.columns() {
        bytes.extend(c.name().as_bytes());
        bytes.push(0);
        let bad =
            |e: polars::prelude::PolarsError| error(file, format!("column `{}`: {e}", c.name()));
        match c.dtype() {
            DataType::String => {
                for t in c.str().map_err(bad)?.iter() {
                    bytes.extend(t.map_or(&[0xff][..], str::as_bytes));
                    bytes.push(0);
                }
            }
            _ => {
                let f = c.cast(&DataType::Float64).map_err(bad)?;
                for x in f.f64().map_err(bad)?.iter() {
                    bytes.extend(x.unwrap_or(f64::NAN).to_le_bytes());
                }
            }
        }
    }
    frame_columns(df, file, &sha256_hex(&bytes))
}

fn frame_columns(df: &DataFrame, file: &str, sha: &str) -> Result<DesignsTable, SpecError> {
    let mut names = Vec::new();
    let mut columns = Vec::new();
    for c in df.columns() {
        names.push(c.name().to_string());
        let bad =
            |e: polars::prelude::PolarsError| error(file, format!("column `{}`: {e}", c.name()));
        columns.push(match c.dtype() {
            DataType::String => DesignsColumn::Texts(
                c.str().map_err(bad)?.iter().map(|t| t.map(str::to_string)).collect(),
            ),
            _ => {
                let f = c.cast(&DataType::Float64).map_err(bad)?;
                DesignsColumn::Numbers(
                    f.f64().map_err(bad)?.iter().map(|x| x.unwrap_or(f64::NAN)).collect(),
                )
            }
        });
    }
    DesignsTable::new(file, sha, &names, columns, None)
}

/// Reads and parses a sweep file, with the designs table its `[designs]` names (relative to the
/// sweep file's directory).
pub fn read_spec(path: &Path) -> Result<Spec, SpecError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| error(&file, format!("cannot read the sweep file: {e}")))?;
    parse_spec(&file, &text, path.parent().unwrap_or(Path::new("")))
}

/// Parses a sweep file's text, reading the designs table it names relative to `dir`.
pub fn parse_spec(file: &str, text: &str, dir: &Path) -> Result<Spec, SpecError> {
    let table = match Spec::designs_file(text) {
        None => None,
        Some(name) => {
            let at: PathBuf = dir.join(&name);
            Some(read_table(&at, &name)?)
        }
    };
    Spec::parse_with(file, text, table)
}

/// The sweep of the designs file `designs` alone (its stem names it), or with the sweep file
/// `spec` (its `[base]`, `[axes]`, `[derived]`): the text run and stored is the sweep file's
/// with `[designs] file = "…"` added, the table's absolute path.
pub fn designs_sweep(spec: Option<&Path>, designs: &Path) -> Result<Spec, SpecError> {
    let shown = designs.display().to_string();
    let absolute = std::path::absolute(designs)
        .map_err(|e| error(&shown, format!("cannot resolve the designs table's path: {e}")))?;
    let spec = match spec {
        None => None,
        Some(p) => {
            let file = p.display().to_string();
            let text = std::fs::read_to_string(p)
                .map_err(|e| error(&file, format!("cannot read the sweep file: {e}")))?;
            Some((file, text))
        }
    };
    let stem = designs.file_stem().and_then(|s| s.to_str()).unwrap_or("designs");
    let table = read_table(&absolute, &shown)?;
    with_table(spec, &absolute.display().to_string(), stem, &shown, table)
}

/// The sweep of a designs table `table` (from a frame, named `<frame>`), alone or with the sweep
/// file `spec` (its name and text).
pub fn frame_sweep(spec: Option<(String, String)>, table: DesignsTable) -> Result<Spec, SpecError> {
    with_table(spec, "<frame>", "designs", "<frame>", table)
}

/// `spec` (name and text; or a sweep named `stem` alone) with `[designs] file = "entry"` added,
/// parsed with `table` (`shown` in messages).
fn with_table(
    spec: Option<(String, String)>,
    entry: &str,
    stem: &str,
    shown: &str,
    table: DesignsTable,
) -> Result<Spec, SpecError> {
    let entry = format!("\n[designs]\nfile = {}\n", toml::Value::String(entry.to_string()));
    let (file, text) = match spec {
        Some((file, text)) => {
            if Spec::designs_file(&text).is_some() {
                return Err(SpecError {
                    key: Some("designs".into()),
                    ..error(&file, format!("has its own [designs]; it cannot also take {shown}"))
                });
            }
            (file, text + &entry)
        }
        None => {
            let name: String = stem
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') { c } else { '_' }
                })
                .collect();
            let name = name.trim_start_matches('.').to_string();
            let name = if name.is_empty() { "designs".to_string() } else { name };
            (shown.to_string(), format!("name = {}\n{entry}", toml::Value::String(name)))
        }
    };
    Spec::parse_with(&file, &text, Some(table))
}
