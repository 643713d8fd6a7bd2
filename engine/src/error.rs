//! Errors of the files the engine reads besides point files (models,
//! materials), in the same `PATH:LINE: message` form.

use crate::skeleton::PointFileError;

/// An error in a file, displayed `PATH:LINE: message`. Line 0 means the
/// file as a whole.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}:{line}: {message}")]
pub struct FileError {
    /// The file, as named when loading.
    pub path: String,
    /// 1-based line, or 0 for the whole file.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl FileError {
    /// An error at `line` of `path`.
    #[must_use]
    pub fn new(path: impl Into<String>, line: usize, message: impl Into<String>) -> FileError {
        FileError {
            path: path.into(),
            line,
            message: message.into(),
        }
    }
}

impl From<PointFileError> for FileError {
    fn from(e: PointFileError) -> FileError {
        FileError::new(e.path, e.line, e.kind.to_string())
    }
}

/// The 1-based line of byte `offset` in `text`.
#[must_use]
pub fn line_of(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
}

/// Reads a text file, refusing files over `max_bytes` and invalid UTF-8
/// (naming the line of the first bad byte).
pub fn read_text(path: &std::path::Path, max_bytes: u64) -> Result<String, FileError> {
    let shown = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| FileError::new(&shown, 0, format!("cannot read: {e}")))?;
    if meta.len() > max_bytes {
        return Err(FileError::new(
            &shown,
            0,
            format!(
                "file too large: {} bytes, at most {max_bytes} allowed",
                meta.len()
            ),
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| FileError::new(&shown, 0, format!("cannot read: {e}")))?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..valid].iter().filter(|&&b| b == b'\n').count() + 1;
        FileError::new(&shown, line, "not valid UTF-8 text")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_count_from_one() {
        assert_eq!(line_of("a\nb\nc", 0), 1);
        assert_eq!(line_of("a\nb\nc", 2), 2);
        assert_eq!(line_of("a\nb\nc", 99), 3);
    }
}
