//! A sweep file that cannot be run ([`SpecError`]).

use std::ops::Range;

use thiserror::Error;

/// A sweep file that cannot be run. Found before any design is computed or any output touched.
/// The message names the file, the line (where known), the key, the value and what is allowed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{file}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct SpecError {
    /// The spec file.
    pub file: String,
    /// 1-based line of the offending key, where known.
    pub line: Option<usize>,
    /// The key, as a dotted path (e.g. `axes.m2.points`), where known.
    pub key: Option<String>,
    /// What is wrong: the value given and what is allowed.
    pub message: String,
}

impl SpecError {
    /// A bad sweep file is always the user's input (exit code 2).
    pub fn is_input(&self) -> bool {
        true
    }
}

/// A sweep file being read: its name and text, for errors that name a line.
pub(crate) struct Ctx<'a> {
    pub(crate) file: &'a str,
    pub(crate) text: &'a str,
}

impl Ctx<'_> {
    pub(crate) fn line(&self, span: &Range<usize>) -> usize {
        let end = span.start.min(self.text.len());
        self.text[..end].matches('\n').count() + 1
    }

    pub(crate) fn err(&self, span: Option<&Range<usize>>, key: &str, message: String) -> SpecError {
        SpecError {
            file: self.file.to_string(),
            line: span.map(|s| self.line(s)),
            key: Some(key.to_string()),
            message: format!("`{key}`: {message}"),
        }
    }
}
