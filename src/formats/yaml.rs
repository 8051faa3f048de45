//! YAML through serde-saphyr, with errors that name the file, the line and the column.

use serde::de::DeserializeOwned;

/// An error in a file of a known format, with its place where the parser knows it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}{}: {message}", place(*line, *column))]
pub struct FormatError {
    /// The file.
    pub file: String,
    /// 1-based line, 0 when unknown.
    pub line: usize,
    /// 1-based column, 0 when unknown.
    pub column: usize,
    /// What was wrong and what was expected.
    pub message: String,
}

fn place(line: usize, column: usize) -> String {
    match (line, column) {
        (0, _) => String::new(),
        (l, 0) => format!(":{l}"),
        (l, c) => format!(":{l}:{c}"),
    }
}

impl FormatError {
    /// An error with no known place.
    pub fn new(file: impl Into<String>, message: impl Into<String>) -> Self {
        Self { file: file.into(), line: 0, column: 0, message: message.into() }
    }
}

/// Parses YAML text into `T`; `file` names it in errors.
pub fn from_yaml<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, FormatError> {
    serde_saphyr::from_str::<T>(text).map_err(|e| {
        let (line, column) = e.location().map_or((0, 0), |l| (l.line() as usize, l.column() as usize));
        // The library's message may carry its own snippet; keep the first line.
        let message = e.to_string().lines().next().unwrap_or("invalid YAML").to_string();
        FormatError { file: file.into(), line, column, message }
    })
}
