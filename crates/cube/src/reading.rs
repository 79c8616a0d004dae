//! Reading a results file's columns after their pages pass the CRC-32 check, the check run on a
//! thread of its own while the reader goes through the footer's metadata (provenance, schema,
//! units), which it needs before it decodes anything. No page is decoded before it has passed.
//! What the check adds to a reader's time is then the part of it that outlasts that metadata
//! work (`csea bench` measures it against [`PageCheck::Skip`]).

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::thread::JoinHandle;

use csea_parquet::Pages;
use csea_results::ResultsError;
use csea_results::checked::{self, Columns};
use polars::prelude::*;

/// Whether a reader checks the pages it reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PageCheck {
    /// Every page read is checked against its CRC-32 first (what every reader does).
    Crc,
    /// The footer is read on the same thread as under [`PageCheck::Crc`], but no page is checked:
    /// only to measure what the check costs (`csea bench`), never for an analysis.
    Skip,
}

/// The footer of a file and the pages of the columns a reader asked for, checked.
pub struct Checked {
    path: PathBuf,
    meta: FileMetadataRef,
    /// The pages checked (of the columns asked for), and those without a CRC.
    pub pages: Pages,
}

/// The check of a file's pages under way: first the columns a reader decodes ([`Checking::first`]),
/// then, if asked, every other page ([`Checking::rest`]).
pub struct Checking {
    path: PathBuf,
    first: mpsc::Receiver<Result<Checked, ResultsError>>,
    rest: JoinHandle<Result<Pages, ResultsError>>,
}

impl Checking {
    /// Starts reading the footer of `path` and checking the pages of `columns` (names the file
    /// lacks are left to the reader to refuse); with `rest`, every other page after them.
    pub fn start(path: &Path, columns: &[&str], rest: bool, check: PageCheck) -> Checking {
        let columns = columns.iter().map(|c| c.to_string()).collect();
        let (tx, first) = mpsc::sync_channel(1);
        let path = path.to_path_buf();
        let at = path.clone();
        let rest = std::thread::spawn(move || -> Result<Pages, ResultsError> {
            let columns: Vec<String> = columns;
            let names: Vec<&str> = columns.iter().map(String::as_str).collect();
            let checked = footer_and_pages(&path, &names, check);
            let meta = checked.as_ref().ok().map(|c| c.meta.clone());
            // The reader may have given up (an error of its own): nothing more to check.
            if tx.send(checked).is_err() || !rest || check == PageCheck::Skip {
                return Ok(Pages::default());
            }
            let Some(meta) = meta else { return Ok(Pages::default()) };
            checked::pages_here(&path, &meta, Columns::Except(&names))
        });
        Checking { path: at, first, rest }
    }

    /// Waits for the check of the columns asked for: the footer and their pages, or the refusal
    /// of the file.
    pub fn first(&self) -> Result<Checked, ResultsError> {
        self.first.recv().unwrap_or_else(|_| Err(lost(&self.path)))
    }

    /// Waits for the check of every other page (nothing if not asked for).
    pub fn rest(self) -> Result<Pages, ResultsError> {
        let path = self.path;
        self.rest.join().unwrap_or_else(|_| Err(lost(&path)))
    }
}

fn lost(path: &Path) -> ResultsError {
    ResultsError::NotResults {
        path: path.to_path_buf(),
        reason: "the check of its pages stopped before it finished".into(),
    }
}

fn footer_and_pages(
    path: &Path,
    columns: &[&str],
    check: PageCheck,
) -> Result<Checked, ResultsError> {
    let file = std::fs::File::open(path).map_err(ResultsError::io("opening", path))?;
    let meta = ParquetReader::new(file)
        .get_metadata()
        .map_err(csea_results::checked::unreadable("reading the metadata of", path))?
        .clone();
    let pages = match check {
        PageCheck::Crc => checked::pages_here(path, &meta, Columns::Only(columns))?,
        PageCheck::Skip => Pages::default(),
    };
    Ok(Checked { path: path.to_path_buf(), meta, pages })
}

impl Checked {
    /// The file's footer.
    pub fn metadata(&self) -> &FileMetadataRef {
        &self.meta
    }

    fn reader(&self) -> Result<ParquetReader<std::fs::File>, ResultsError> {
        let file =
            std::fs::File::open(&self.path).map_err(ResultsError::io("opening", &self.path))?;
        let mut reader = ParquetReader::new(file);
        reader.set_metadata(self.meta.clone());
        Ok(reader)
    }

    /// The named columns (of those checked), every row.
    pub fn read(&self, columns: &[&str]) -> Result<DataFrame, ResultsError> {
        self.reader()?
            .with_columns(Some(columns.iter().map(|c| c.to_string()).collect()))
            .finish()
            .map_err(ResultsError::parquet("reading", &self.path))
    }

    /// The named columns (of those checked), one data frame per row group, read as they are asked
    /// for: what a summary of a file of any size reads, in the memory of one row group.
    pub fn row_groups<'a>(
        &'a self,
        columns: &'a [&'a str],
    ) -> impl Iterator<Item = Result<DataFrame, ResultsError>> + 'a {
        let mut offset = 0;
        self.meta.row_groups.iter().map(move |g| {
            let rows = g.num_rows();
            let df = self
                .reader()?
                .with_columns(Some(columns.iter().map(|c| c.to_string()).collect()))
                .with_slice(Some((offset, rows)))
                .finish()
                .map_err(ResultsError::parquet("reading", &self.path))?;
            offset += rows;
            Ok(df)
        })
    }
}
