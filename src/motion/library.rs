//! Finding signs by name: `<dir>/<name>/sign.toml`, else the copies built into the binary
//! (the five signs of the paper, from `policies/`).

use super::sign::{Sign, SignError};
use std::path::Path;

/// The signs shipped in `policies/`, built in so the binary runs from any directory.
pub const BUILTIN: [(&str, &str); 5] = [
    ("above", include_str!("../../policies/above/sign.toml")),
    ("father", include_str!("../../policies/father/sign.toml")),
    ("mother", include_str!("../../policies/mother/sign.toml")),
    ("snow", include_str!("../../policies/snow/sign.toml")),
    ("yes", include_str!("../../policies/yes/sign.toml")),
];

/// Errors finding a sign.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// The name could reach outside the sign folder or is otherwise not a sign name.
    #[error("`{0}` is not a sign name: use 1 to 64 lowercase letters, digits, `-` or `_`")]
    BadName(String),
    /// No such sign.
    #[error("no sign `{name}` in {dir} or built in; known: {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The folder searched.
        dir: String,
        /// Signs available.
        known: String,
    },
    /// The sign file is broken.
    #[error(transparent)]
    Sign(#[from] SignError),
}

/// True for names made only of lowercase letters, digits, `-` and `_` (so a name is never a
/// path).
pub fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-' || b == b'_')
}

/// The sign called `name` and where it came from.
pub fn find(dir: &Path, name: &str) -> Result<(Sign, String), LibraryError> {
    let (text, origin) = source(dir, name)?;
    Ok((Sign::from_toml(&text, &origin)?, origin))
}

/// The text of the sign file called `name` and where it came from: `<dir>/<name>/sign.toml`,
/// else the built-in copy.
pub fn source(dir: &Path, name: &str) -> Result<(String, String), LibraryError> {
    if !valid_name(name) {
        return Err(LibraryError::BadName(name.into()));
    }
    let path = dir.join(name).join("sign.toml");
    if path.is_file() {
        let text = std::fs::read_to_string(&path).map_err(|source| SignError::Io {
            path: path.clone(),
            source,
        })?;
        return Ok((text, path.display().to_string()));
    }
    if let Some((_, text)) = BUILTIN.iter().find(|(n, _)| *n == name) {
        return Ok((
            text.to_string(),
            format!("built-in policies/{name}/sign.toml"),
        ));
    }
    Err(LibraryError::Unknown {
        name: name.into(),
        dir: dir.display().to_string(),
        known: list(dir)
            .into_iter()
            .map(|(n, _)| n)
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// Every sign available: (name, where from), sorted by name; a folder's copy wins.
pub fn list(dir: &Path) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let file = e.path().join("sign.toml");
            if valid_name(&name) && file.is_file() {
                out.push((name, file.display().to_string()));
            }
        }
    }
    for (name, _) in BUILTIN {
        if !out.iter().any(|(n, _)| n == name) {
            out.push((name.into(), "built in".into()));
        }
    }
    out.sort();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_never_paths() {
        for bad in [
            "../etc/passwd",
            "/etc",
            "a/b",
            "",
            "Father",
            "x.toml",
            &"a".repeat(65),
            "father\n",
        ] {
            assert!(!valid_name(bad), "{bad:?}");
            assert!(matches!(
                find(Path::new("policies"), bad),
                Err(LibraryError::BadName(_))
            ));
        }
        assert!(valid_name("father") && valid_name("thank-you_2"));
    }

    #[test]
    fn built_in_signs_are_found_anywhere() {
        let nowhere = Path::new("/nonexistent");
        for (name, _) in BUILTIN {
            let (sign, origin) = find(nowhere, name).unwrap();
            assert_eq!(sign.gloss.to_lowercase(), name);
            assert!(origin.contains("built-in"));
        }
        let e = find(nowhere, "hello").unwrap_err().to_string();
        assert!(e.contains("no sign `hello`") && e.contains("father"), "{e}");
    }
}
