//! Reading a results file's pages only after checking them: every page a reader reads is checked
//! against its CRC-32 first ([`pages`]), and a file with a page that fails is refused
//! ([`ResultsError::Corrupt`], naming the row group, the column and the designs it holds), never
//! read into a silently wrong number. Row groups are copied page by page ([`FileRowGroups`], what
//! `csea merge` reads) after the same check.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use csea_parquet::{
    CheckError, Checked, Corrupt, FooterFault, Layout, Pages, RowGroup, check_file, check_footer,
};
use polars_buffer::Buffer;
use polars_parquet::parquet::compression::Compression;
use polars_parquet::parquet::metadata::FileMetadata;
use polars_parquet::parquet::read::read_metadata;

use crate::error::ResultsError;
use crate::provenance::Provenance;

/// The footer of `path`.
pub fn read_footer(path: &Path) -> Result<FileMetadata, ResultsError> {
    let mut file = File::open(path).map_err(ResultsError::io("opening", path))?;
    footer(path, &mut file)
}

fn footer(path: &Path, file: &mut File) -> Result<FileMetadata, ResultsError> {
    read_metadata(file).map_err(|e| {
        damaged_footer(path).unwrap_or_else(|| ResultsError::NotResults {
            path: path.to_path_buf(),
            reason: format!("not a readable parquet file: {e}"),
        })
    })
}

/// The error of a footer a parquet reader could not read: corrupted where the footer's own check
/// fails (a file cut short, a damaged footer), else the reader's error.
pub fn unreadable(
    action: &'static str,
    path: &Path,
) -> impl FnOnce(polars::error::PolarsError) -> ResultsError {
    let path = path.to_path_buf();
    move |e| damaged_footer(&path).unwrap_or_else(|| ResultsError::parquet(action, &path)(e))
}

/// The footer check's refusal of `path`, if it refuses it.
fn damaged_footer(path: &Path) -> Option<ResultsError> {
    let file = File::open(path).ok()?;
    check_footer(&file).err().map(|fault| footer_fault(path, fault))
}

/// The file-level key-value metadata of a footer.
fn key_values(meta: &FileMetadata) -> BTreeMap<String, String> {
    (meta.key_value_metadata.iter().flatten())
        .filter_map(|kv| kv.value.clone().map(|v| (kv.key.clone(), v)))
        .collect()
}

/// The error of a failed check of `path`: the designs of the row group named by the file's own
/// shard range (its first design; rows are designs in order), else its rows.
fn refused(path: &Path, meta: &FileMetadata, e: CheckError) -> ResultsError {
    match e {
        CheckError::Io(e) => ResultsError::io("reading", path)(e),
        CheckError::Footer(fault) => footer_fault(path, fault),
        CheckError::Corrupt(Corrupt { row_group, column, first_row, rows, fault }) => {
            let provenance = Provenance::of_metadata(path, &key_values(meta));
            let first = provenance.shard().map_or(0, |(_, range)| range.first);
            let designs = match provenance.is_results() {
                true => format!(
                    "designs {}..={}",
                    first + first_row,
                    first + first_row + rows.saturating_sub(1)
                ),
                false => format!("rows {first_row}..={}", first_row + rows.saturating_sub(1)),
            };
            ResultsError::Corrupt {
                path: path.to_path_buf(),
                row_group,
                column,
                designs,
                fault: fault.to_string(),
            }
        }
    }
}

/// The error of a footer that fails its check.
fn footer_fault(path: &Path, fault: FooterFault) -> ResultsError {
    match fault {
        FooterFault::Io(e) => ResultsError::io("reading", path)(e),
        fault => ResultsError::CorruptFooter { path: path.to_path_buf(), fault: fault.to_string() },
    }
}

/// The leaf indices of the named columns in a footer's schema (unknown names are left to the
/// reader to refuse).
fn leaves(meta: &FileMetadata, names: &[&str]) -> Vec<usize> {
    let columns = meta.schema_descr.columns();
    (columns.iter().enumerate())
        .filter(|(_, c)| names.contains(&c.path_in_schema.join(".").as_str()))
        .map(|(i, _)| i)
        .collect()
}

/// Checks every page of the named columns of `path` (every column if `None`) against its CRC-32:
/// how many were checked and how many had no CRC; an error naming the first page that fails.
pub fn pages(path: &Path, columns: Option<&[&str]>) -> Result<Pages, ResultsError> {
    let mut file = File::open(path).map_err(ResultsError::io("opening", path))?;
    let meta = footer(path, &mut file)?;
    pages_of(path, &meta, columns)
}

/// The columns of a file whose pages [`pages_here`] checks.
#[derive(Debug, Clone, Copy)]
pub enum Columns<'a> {
    /// The named ones (names the file lacks are left to the reader to refuse).
    Only(&'a [&'a str]),
    /// Every column but the named ones.
    Except(&'a [&'a str]),
}

/// [`pages_of`] on the calling thread alone: a check beside a reader's own work, which has the
/// other cores.
pub fn pages_here(
    path: &Path,
    meta: &FileMetadata,
    columns: Columns,
) -> Result<Pages, ResultsError> {
    let file = File::open(path).map_err(ResultsError::io("opening", path))?;
    let leaves = match columns {
        Columns::Only(names) => leaves(meta, names),
        Columns::Except(names) => {
            let read = leaves(meta, names);
            (0..meta.schema_descr.columns().len()).filter(|c| !read.contains(c)).collect()
        }
    };
    csea_parquet::check_file_sequential(&file, meta, Some(&leaves))
        .map_err(|e| refused(path, meta, e))
}

/// [`pages`] of `path` whose footer `meta` a reader has already read.
pub fn pages_of(
    path: &Path,
    meta: &FileMetadata,
    columns: Option<&[&str]>,
) -> Result<Pages, ResultsError> {
    let file = File::open(path).map_err(ResultsError::io("opening", path))?;
    let leaves = columns.map(|names| leaves(meta, names));
    check_file(&file, meta, leaves.as_deref()).map_err(|e| refused(path, meta, e))
}

/// A parquet file opened for its row groups: the footer is read once, each row group on demand,
/// its pages checked.
pub struct FileRowGroups {
    path: PathBuf,
    file: File,
    meta: FileMetadata,
    checked: Checked,
}

impl FileRowGroups {
    pub fn open(path: &Path) -> Result<FileRowGroups, ResultsError> {
        let mut file = File::open(path).map_err(ResultsError::io("opening", path))?;
        let meta = footer(path, &mut file)?;
        let checked = check_footer(&file).map_err(|f| footer_fault(path, f))?;
        Ok(FileRowGroups { path: path.to_path_buf(), file, meta, checked })
    }

    /// The file's footer.
    pub fn metadata(&self) -> &FileMetadata {
        &self.meta
    }

    /// Row group `i`, its pages checked and copied from the file, in the columns of `layout` (an
    /// error naming the file if its columns are not those or a page fails its CRC).
    pub fn read(&mut self, i: usize, layout: &Layout) -> Result<RowGroup, ResultsError> {
        let bad = |reason: String| ResultsError::NotResults { path: self.path.clone(), reason };
        let ours: Vec<_> = layout.schema().columns().iter().map(|c| &c.descriptor).collect();
        let theirs: Vec<_> =
            self.meta.schema_descr.columns().iter().map(|c| &c.descriptor).collect();
        let group = &self.meta.row_groups[i];
        let codecs: Vec<Compression> =
            group.parquet_columns().iter().map(|c| c.compression()).collect();
        if ours != theirs || codecs != layout.codecs() {
            return Err(bad("its columns are not those of its spec's results table in this csea \
                            version (written by another one? csea info shows its engine)"
                .into()));
        }
        let chunks = group.parquet_columns();
        let first = chunks.iter().map(|c| c.byte_range().start).min().unwrap_or(0);
        let end = chunks.iter().map(|c| c.byte_range().end).max().unwrap_or(0);
        let spans: Vec<(u64, u64)> = chunks
            .iter()
            .map(|c| (c.byte_range().start - first, c.byte_range().end - c.byte_range().start))
            .collect();
        let mut bytes = vec![0; (end - first) as usize];
        self.file
            .seek(SeekFrom::Start(first))
            .and_then(|_| self.file.read_exact(&mut bytes))
            .map_err(ResultsError::io("reading", &self.path))?;
        let first_row: u64 = self.meta.row_groups[..i].iter().map(|g| g.num_rows() as u64).sum();
        for (c, &(start, len)) in spans.iter().enumerate() {
            let chunk = &bytes[start as usize..(start + len) as usize];
            let headers = self.checked.headers(i, c);
            csea_parquet::check_chunk(chunk, first + start, headers).map_err(|fault| {
                let column = chunks[c].descriptor().path_in_schema.join(".");
                let rows = group.num_rows() as u64;
                let corrupt = Corrupt { row_group: i, column, first_row, rows, fault };
                refused(&self.path, &self.meta, CheckError::Corrupt(corrupt))
            })?;
        }
        layout
            .row_group(Buffer::from(bytes), &spans, group.num_rows() as u64)
            .map_err(|e| bad(format!("row group {i}: {e}")))
    }
}
