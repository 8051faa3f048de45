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
        let first = e.to_string().lines().next().unwrap_or("invalid YAML").to_string();
        // And drop its own "error: line L column C: ", which the file:line:column says already.
        let message = strip_place(&first).to_string();
        FormatError { file: file.into(), line, column, message }
    })
}

/// `msg` without a leading `error: ` and `line L column C: ` (serde-saphyr's own place).
fn strip_place(msg: &str) -> &str {
    let m = msg.strip_prefix("error: ").unwrap_or(msg);
    let Some(rest) = m.strip_prefix("line ") else { return m };
    let digits = |s: &str| s.find(|c: char| !c.is_ascii_digit()).filter(|&i| i > 0);
    let Some(i) = digits(rest) else { return m };
    let Some(rest) = rest[i..].strip_prefix(" column ") else { return m };
    let Some(j) = digits(rest) else { return m };
    rest[j..].strip_prefix(": ").unwrap_or(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_place_is_said_once() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct M {
            resolution: f64,
        }
        let e = from_yaml::<M>("image: m.pgm\n", "nores.yaml").unwrap_err();
        let text = e.to_string();
        assert!(text.contains("resolution"), "{text}");
        assert!(!text.contains("line 1 column"), "{text}");
        assert_eq!(strip_place("error: line 3 column 7: bad"), "bad");
        assert_eq!(strip_place("line x column 7: bad"), "line x column 7: bad");
    }
}
