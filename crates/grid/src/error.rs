//! A sweep file that cannot be run ([`SpecError`]).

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
