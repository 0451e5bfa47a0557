//! Errors of model loading and editing. Each names the source (file), the element and the
//! problem, so a user can fix the input from one line.

use thiserror::Error;

/// What went wrong, for callers that branch on it; the message is in [`ModelError`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The file could not be read (the `std::io::Error` is the error's `source`).
    Io,
    /// `builtin:NAME` names no embedded robot.
    NoBuiltin,
    /// The path is a directory, a device, a FIFO or a socket, not a regular file.
    NotAFile,
    /// Over one of the loader's caps (file size, XML nesting depth, element count).
    TooLarge,
    Xml,
    NoRobot,
    MissingLink,
    TwoRoots,
    Cycle,
    Duplicate,
    /// A link or joint without a name.
    NoName,
    UnsupportedJoint,
    ZeroAxis,
    /// A joint's `<limit>` or `<dynamics>`: not finite, negative, or lower above upper.
    BadLimit,
    /// A number in the file that is not one (or not finite where it must be).
    BadNumber,
    BadInertial,
    UnknownBody,
    BadVector,
}

/// One line: `SOURCE: ELEMENT: MESSAGE`. For [`ErrorKind::Io`] the message already ends
/// with the I/O error's text (so that `to_string()` alone says why) and `source()` returns
/// the `std::io::Error` itself for callers that branch on its kind; printers that walk the
/// source chain should print this error's `Display` only, or the reason appears twice.
#[derive(Debug, Error)]
#[error("{source_name}: {element}: {message}")]
pub struct ModelError {
    pub kind: ErrorKind,
    /// The file (or `builtin:NAME`) the model came from.
    pub source_name: String,
    /// The element at fault, e.g. `joint "right_j3"`.
    pub element: String,
    pub message: String,
    /// The underlying I/O error, for [`ErrorKind::Io`].
    #[source]
    pub io: Option<std::io::Error>,
}

impl Clone for ModelError {
    /// `std::io::Error` is not `Clone`: the copy keeps its OS error code (or its kind and
    /// text), which is all a caller can branch on.
    fn clone(&self) -> Self {
        let io = self.io.as_ref().map(|e| match e.raw_os_error() {
            Some(code) => std::io::Error::from_raw_os_error(code),
            None => std::io::Error::new(e.kind(), e.to_string()),
        });
        Self {
            kind: self.kind,
            source_name: self.source_name.clone(),
            element: self.element.clone(),
            message: self.message.clone(),
            io,
        }
    }
}

impl PartialEq for ModelError {
    /// Same kind and text; two I/O errors also need the same `std::io::ErrorKind`.
    fn eq(&self, other: &Self) -> bool {
        self.kind == other.kind
            && self.source_name == other.source_name
            && self.element == other.element
            && self.message == other.message
            && self.io.as_ref().map(|e| e.kind()) == other.io.as_ref().map(|e| e.kind())
    }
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
            io: None,
        }
    }

    /// An [`ErrorKind::Io`] error: `what` failed (e.g. "cannot read it") because of `err`.
    pub fn io(source_name: impl Into<String>, what: &str, err: std::io::Error) -> Self {
        let mut e = Self::new(
            ErrorKind::Io,
            source_name,
            "file",
            format!("{what}: {}", one_line(&err.to_string())),
        );
        e.io = Some(err);
        e
    }
}

/// Longest quoted value (in characters) that messages repeat before cutting it.
pub(crate) const QUOTE_MAX_CHARS: usize = 40;

/// `text` cut to [`QUOTE_MAX_CHARS`] characters with an ellipsis, control characters
/// (newlines included) shown as `\u{..}` escapes, so that a message quoting user input stays
/// one short line whatever the input.
pub(crate) fn clip(text: &str) -> String {
    let mut out = String::new();
    for (n, c) in text.chars().enumerate() {
        if n == QUOTE_MAX_CHARS {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// Joins a message's lines with spaces: the Display of every error here is one line.
pub(crate) fn one_line(text: &str) -> String {
    text.split(['\n', '\r'])
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// `message` (from another library) with every `[...]`, `` `...` `` or `"..."` part
/// longer than [`QUOTE_MAX_CHARS`] cut by [`clip`], then the whole cut to 240 characters:
/// urdf-rs and quick-xml quote the offending value in full.
pub(crate) fn clip_quotes(message: &str) -> String {
    let message = one_line(message);
    let mut out = String::new();
    let mut rest = message.as_str();
    while let Some(i) = rest.find(['[', '`', '"']) {
        let open = rest.as_bytes()[i] as char;
        let close = if open == '[' { ']' } else { open };
        out.push_str(&rest[..=i]);
        rest = &rest[i + 1..];
        match rest.find(close) {
            Some(j) => {
                out.push_str(&clip(&rest[..j]));
                out.push(close);
                rest = &rest[j + 1..];
            }
            None => {
                out.push_str(&clip(rest));
                rest = "";
            }
        }
    }
    out.push_str(rest);
    if out.chars().count() > 240 {
        out = out.chars().take(240).collect::<String>() + "…";
    }
    out
}

/// Names for a message: each cut by [`clip`], at most 12 of them, then how many more.
pub(crate) fn name_list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    const SHOWN: usize = 12;
    let mut out = Vec::new();
    let mut more = 0usize;
    for n in names {
        if out.len() < SHOWN {
            out.push(clip(n));
        } else {
            more += 1;
        }
    }
    let mut text = out.join(", ");
    if more > 0 {
        text.push_str(&format!(" and {more} more"));
    }
    text
}
