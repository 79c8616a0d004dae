//! Errors of the physics crate: invalid input, found before any step is taken.

use thiserror::Error;

/// An input the model cannot take. Every variant names what was given and what is allowed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ParamError {
    /// A name that is not a parameter.
    #[error("unknown parameter `{name}`; the parameters are: {known}")]
    Unknown { name: String, known: String },
    /// A value outside the parameter's allowed range.
    #[error("parameter `{name}` = {value} is not allowed: it must be {allowed}")]
    Invalid { name: &'static str, value: String, allowed: String },
    /// Text that is not of the expected form.
    #[error("`{text}` is not of the form {expected}")]
    Syntax { text: String, expected: String },
}

impl ParamError {
    /// A parameter the model cannot take is always the user's input (exit code 2).
    pub fn is_input(&self) -> bool {
        true
    }

    /// The parameter the error is about, where it is about one.
    pub fn parameter(&self) -> Option<&str> {
        match self {
            ParamError::Unknown { name, .. } => Some(name),
            ParamError::Invalid { name, .. } => Some(name),
            ParamError::Syntax { .. } => None,
        }
    }
}
