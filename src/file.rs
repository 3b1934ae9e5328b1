//! Reading and parsing outside files. Every module that reads a file wraps this one error
//! type, so a message always names the file and what went wrong with it.

use serde::de::DeserializeOwned;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// A file could not be read, written or parsed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FileError {
    /// An operating-system call on the file failed.
    #[error("{path}: cannot {action}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done ("read", "write", "create", ...).
        action: &'static str,
        /// Why it failed.
        source: std::io::Error,
    },
    /// The text is not valid YAML, JSON or TOML, or misses or mistypes a field.
    #[error("{origin}: {message}")]
    Parse {
        /// The file (or other source) of the text.
        origin: String,
        /// The parser's message, with line and column where it gives them.
        message: String,
    },
}

impl FileError {
    /// Wraps an I/O error on `path`.
    pub fn io(path: &Path, action: &'static str, source: std::io::Error) -> Self {
        FileError::Io {
            path: path.to_owned(),
            action,
            source,
        }
    }
}

/// Reads a text file.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(|e| FileError::io(path, "read", e))
}

/// Reads a binary file.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, FileError> {
    std::fs::read(path).map_err(|e| FileError::io(path, "read", e))
}

/// Writes a whole file.
pub fn write(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), FileError> {
    std::fs::write(path, bytes).map_err(|e| FileError::io(path, "write", e))
}

/// Creates a folder and its parents.
pub fn create_dir(path: &Path) -> Result<(), FileError> {
    std::fs::create_dir_all(path).map_err(|e| FileError::io(path, "create", e))
}

fn parse_error(origin: &str, message: impl std::fmt::Display) -> FileError {
    FileError::Parse {
        origin: origin.to_owned(),
        message: message.to_string(),
    }
}

/// Parses YAML text; `origin` names its file in errors.
pub fn parse_yaml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, FileError> {
    serde_yaml::from_str(text).map_err(|e| parse_error(origin, e))
}

/// Parses JSON text; `origin` names its file in errors. Text that is not JSON at all is
/// said to be so (serde's own words, "expected ident", do not say it).
pub fn parse_json<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, FileError> {
    serde_json::from_str(text).map_err(|e| match e.classify() {
        serde_json::error::Category::Syntax | serde_json::error::Category::Eof => {
            parse_error(origin, format_args!("not valid JSON: {e}"))
        }
        _ => parse_error(origin, e),
    })
}

/// Parses TOML text; `origin` names its file in errors.
pub fn parse_toml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, FileError> {
    toml::from_str(text).map_err(|e| parse_error(origin, e.to_string().trim_end()))
}

/// Lowercase hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_file_and_the_place() {
        let e = read_text(Path::new("/nonexistent/x.yaml")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("/nonexistent/x.yaml: cannot read: "),
            "{e}"
        );
        let e = parse_yaml::<Vec<u32>>("[1, x]", "a.yaml").unwrap_err();
        assert!(e.to_string().starts_with("a.yaml: "), "{e}");
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = parse_toml::<std::collections::BTreeMap<String, u32>>("a = 'b'", "s.toml");
        assert!(e.unwrap_err().to_string().contains("s.toml"));
    }
}
