//! Errors of model loading and editing. Each names the source (file), the element and the
//! problem, so a user can fix the input from one line.

use thiserror::Error;

/// What went wrong, for callers that branch on it; the message is in [`ModelError`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    Io,
    Xml,
    NoRobot,
    MissingLink,
    TwoRoots,
    Cycle,
    Duplicate,
    UnsupportedJoint,
    ZeroAxis,
    BadInertial,
    UnknownBody,
    BadVector,
}

#[derive(Clone, Debug, Error, PartialEq)]
#[error("{source_name}: {element}: {message}")]
pub struct ModelError {
    pub kind: ErrorKind,
    /// The file (or `builtin:NAME`) the model came from.
    pub source_name: String,
    /// The element at fault, e.g. `joint "right_j3"`.
    pub element: String,
    pub message: String,
}

impl ModelError {
    pub fn new(
        kind: ErrorKind,
        source_name: impl Into<String>,
        element: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self {
            kind,
            source_name: source_name.into(),
            element: element.into(),
            message: message.into(),
        }
    }
}
