//! Finding signs by name. A sign is a folder `<dir>/<name>/` holding either a sign file
//! (`sign.toml`, compiled from its phonology) or a recorded clip (`clip.json`, for example
//! made by an importer), never both; else the copy built into the binary: the paper's five
//! signs and the fingerspelled alphabet from `policies/`, then the 300 most frequent signs of
//! ASL-LEX from `lexicon/asl-lex/` (a hand-written sign overrides a compiled one of its name).
//!
//! A request may also name a sign by a word ([`Index::resolve`]): `THANK-YOU`, `thank you`,
//! ASL-LEX's entry ID (`this/it`) or an English translation of a compiled sign (`thanks`);
//! a word that names several signs is refused with the candidates.

use super::sign::{CompileReport, Sign, SignError};
use super::{Clip, MotionError};
use crate::model::Model;
use std::path::Path;

/// The file a sign is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignKind {
    /// `sign.toml`: keyframes in ASL phonology, compiled by [`Sign::compile`].
    Toml,
    /// `clip.json`: a recorded [`Clip`], played as it is.
    Clip,
}

impl SignKind {
    /// The file name in a sign's folder.
    pub fn file_name(self) -> &'static str {
        match self {
            SignKind::Toml => "sign.toml",
            SignKind::Clip => "clip.json",
        }
    }
}

/// The paper's five signs, in the paper's order.
pub const PAPER_SIGNS: [&str; 5] = ["above", "snow", "father", "mother", "yes"];

/// The signs shipped in `policies/`, built in so the binary runs from any directory.
pub const BUILTIN: &[(&str, SignKind, &str)] = &[
    (
        "above",
        SignKind::Toml,
        include_str!("../../policies/above/sign.toml"),
    ),
    (
        "father",
        SignKind::Toml,
        include_str!("../../policies/father/sign.toml"),
    ),
    (
        "mother",
        SignKind::Toml,
        include_str!("../../policies/mother/sign.toml"),
    ),
    (
        "snow",
        SignKind::Toml,
        include_str!("../../policies/snow/sign.toml"),
    ),
    (
        "yes",
        SignKind::Toml,
        include_str!("../../policies/yes/sign.toml"),
    ),
    (
        "fs-a",
        SignKind::Clip,
        include_str!("../../policies/fs-a/clip.json"),
    ),
    (
        "fs-b",
        SignKind::Clip,
        include_str!("../../policies/fs-b/clip.json"),
    ),
    (
        "fs-c",
        SignKind::Clip,
        include_str!("../../policies/fs-c/clip.json"),
    ),
    (
        "fs-d",
        SignKind::Clip,
        include_str!("../../policies/fs-d/clip.json"),
    ),
    (
        "fs-e",
        SignKind::Clip,
        include_str!("../../policies/fs-e/clip.json"),
    ),
    (
        "fs-f",
        SignKind::Clip,
        include_str!("../../policies/fs-f/clip.json"),
    ),
    (
        "fs-g",
        SignKind::Clip,
        include_str!("../../policies/fs-g/clip.json"),
    ),
    (
        "fs-h",
        SignKind::Clip,
        include_str!("../../policies/fs-h/clip.json"),
    ),
    (
        "fs-i",
        SignKind::Clip,
        include_str!("../../policies/fs-i/clip.json"),
    ),
    (
        "fs-j",
        SignKind::Clip,
        include_str!("../../policies/fs-j/clip.json"),
    ),
    (
        "fs-k",
        SignKind::Clip,
        include_str!("../../policies/fs-k/clip.json"),
    ),
    (
        "fs-l",
        SignKind::Clip,
        include_str!("../../policies/fs-l/clip.json"),
    ),
    (
        "fs-m",
        SignKind::Clip,
        include_str!("../../policies/fs-m/clip.json"),
    ),
    (
        "fs-n",
        SignKind::Clip,
        include_str!("../../policies/fs-n/clip.json"),
    ),
    (
        "fs-o",
        SignKind::Clip,
        include_str!("../../policies/fs-o/clip.json"),
    ),
    (
        "fs-p",
        SignKind::Clip,
        include_str!("../../policies/fs-p/clip.json"),
    ),
    (
        "fs-q",
        SignKind::Clip,
        include_str!("../../policies/fs-q/clip.json"),
    ),
    (
        "fs-r",
        SignKind::Clip,
        include_str!("../../policies/fs-r/clip.json"),
    ),
    (
        "fs-s",
        SignKind::Clip,
        include_str!("../../policies/fs-s/clip.json"),
    ),
    (
        "fs-t",
        SignKind::Clip,
        include_str!("../../policies/fs-t/clip.json"),
    ),
    (
        "fs-u",
        SignKind::Clip,
        include_str!("../../policies/fs-u/clip.json"),
    ),
    (
        "fs-v",
        SignKind::Clip,
        include_str!("../../policies/fs-v/clip.json"),
    ),
    (
        "fs-w",
        SignKind::Clip,
        include_str!("../../policies/fs-w/clip.json"),
    ),
    (
        "fs-x",
        SignKind::Clip,
        include_str!("../../policies/fs-x/clip.json"),
    ),
    (
        "fs-y",
        SignKind::Clip,
        include_str!("../../policies/fs-y/clip.json"),
    ),
    (
        "fs-z",
        SignKind::Clip,
        include_str!("../../policies/fs-z/clip.json"),
    ),
];

/// The ASL-LEX lexicon built in: (name, sign file), from `lexicon/asl-lex/` (CC BY-NC 4.0,
/// see its NOTICE.md; made by `scripts/lexicon`).
pub const LEXICON: &[(&str, &str)] = include!(concat!(env!("OUT_DIR"), "/lexicon.rs"));

/// Errors finding a sign.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// The name could reach outside the sign folder or is otherwise not a sign name.
    #[error("`{0}` is not a sign name: use 1 to 64 lowercase letters, digits, `-` or `_`")]
    BadName(String),
    /// No such sign.
    #[error("no sign `{name}` in {dir} or built in ({count} signs: `signbot sign list`){}", near_list(.near))]
    Unknown {
        /// The name asked for.
        name: String,
        /// The folder searched.
        dir: String,
        /// How many signs there are.
        count: usize,
        /// Signs with a name or translation like it.
        near: Vec<String>,
    },
    /// A word names more than one sign.
    #[error("`{word}` could be {}: name one", candidates.join(", "))]
    AmbiguousWord {
        /// The word asked for.
        word: String,
        /// Each sign it names, with its translations.
        candidates: Vec<String>,
    },
    /// A folder holds both kinds of sign file, so which one is meant is unclear.
    #[error("{dir}: holds both sign.toml and clip.json; a sign folder holds one of them")]
    Ambiguous {
        /// The sign's folder.
        dir: String,
    },
    /// The sign file is broken.
    #[error(transparent)]
    Sign(#[from] SignError),
    /// The clip file is broken or does not fit the body.
    #[error(transparent)]
    Motion(#[from] MotionError),
}

/// A sign's file: its kind, text and where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct SignSource {
    /// The sign's name.
    pub name: String,
    /// Sign file or clip.
    pub kind: SignKind,
    /// The file's text (hashed into a policy's contract).
    pub text: String,
    /// Path, or `built-in policies/<name>/<file>`.
    pub origin: String,
}

/// How a built-in lexicon sign's origin begins (then `<name>/sign.toml`).
const LEXICON_ORIGIN: &str = "built-in lexicon/asl-lex/";

impl SignSource {
    /// Whether the sign is the built-in lexicon's (compiled from ASL-LEX and carried by the
    /// binary): its policy's folder holds no copy of it.
    pub fn in_lexicon(&self) -> bool {
        self.origin.starts_with(LEXICON_ORIGIN)
    }

    /// The reference clip for `model`: a sign file compiled (with its report), or a clip
    /// checked and put into the model's joint order; a clip on signbot's body asked for on
    /// another body is carried onto it ([`super::transfer`], with its report).
    pub fn clip(&self, model: &Model) -> Result<(Clip, Option<CompileReport>), LibraryError> {
        match self.kind {
            SignKind::Toml => {
                let sign = Sign::from_toml(&self.text, &self.origin)?;
                let (clip, report) = sign.compile(model, &self.origin)?;
                Ok((clip, Some(report)))
            }
            SignKind::Clip => {
                let clip = Clip::from_json(&self.text, &self.origin)?;
                match clip.conform(model, &self.origin) {
                    Ok(clip) => Ok((clip, None)),
                    // A clip recorded on signbot's body, asked for on another body.
                    Err(e) => {
                        let signbot = Model::signbot_shared();
                        let Ok(on_signbot) = clip.conform(signbot, &self.origin) else {
                            return Err(e.into());
                        };
                        let (clip, report) = super::transfer::onto(&on_signbot, signbot, model);
                        Ok((clip, Some(report)))
                    }
                }
            }
        }
    }
}

impl SignSource {
    /// The ASL-LEX codes of a sign file compiled from ASL-LEX (its `[asl_lex]` table); `None`
    /// for a clip, a hand-written sign or a file that does not parse.
    pub fn own_asl_lex(&self) -> Option<super::sign::AslLexSource> {
        (self.kind == SignKind::Toml)
            .then(|| Sign::from_toml(&self.text, &self.origin).ok())
            .flatten()
            .and_then(|s| s.asl_lex)
    }

    /// Its ASL-LEX codes: its own, or for a sign that overrides a lexicon sign of its name
    /// (a hand-written MOTHER), the lexicon sign's.
    pub fn asl_lex(&self) -> Option<super::sign::AslLexSource> {
        self.own_asl_lex().or_else(|| {
            let (_, text) = LEXICON.iter().find(|(n, _)| *n == self.name)?;
            Sign::from_toml(text, &self.name).ok()?.asl_lex
        })
    }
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

/// The sign file of `name`: `<dir>/<name>/sign.toml` or `<dir>/<name>/clip.json`, else the
/// built-in copy.
pub fn source(dir: &Path, name: &str) -> Result<SignSource, LibraryError> {
    if !valid_name(name) {
        return Err(LibraryError::BadName(name.into()));
    }
    let folder = dir.join(name);
    let present: Vec<SignKind> = [SignKind::Toml, SignKind::Clip]
        .into_iter()
        .filter(|k| folder.join(k.file_name()).is_file())
        .collect();
    match present.as_slice() {
        [kind] => {
            let path = folder.join(kind.file_name());
            let text = crate::file::read_text(&path).map_err(MotionError::from)?;
            return Ok(SignSource {
                name: name.into(),
                kind: *kind,
                text,
                origin: path.display().to_string(),
            });
        }
        [_, _] => {
            return Err(LibraryError::Ambiguous {
                dir: folder.display().to_string(),
            })
        }
        _ => {}
    }
    if let Some((_, kind, text)) = BUILTIN.iter().find(|(n, _, _)| *n == name) {
        return Ok(SignSource {
            name: name.into(),
            kind: *kind,
            text: text.to_string(),
            origin: format!("built-in policies/{name}/{}", kind.file_name()),
        });
    }
    if let Some((_, text)) = LEXICON.iter().find(|(n, _)| *n == name) {
        return Ok(SignSource {
            name: name.into(),
            kind: SignKind::Toml,
            text: text.to_string(),
            origin: format!("{LEXICON_ORIGIN}{name}/sign.toml"),
        });
    }
    let names = list(dir);
    Err(LibraryError::Unknown {
        name: name.into(),
        dir: dir.display().to_string(),
        count: names.len(),
        near: near(name, names.iter().map(|(n, _)| n.as_str())),
    })
}

fn near_list(near: &[String]) -> String {
    if near.is_empty() {
        String::new()
    } else {
        format!("; did you mean {}?", near.join(", "))
    }
}

/// Up to 8 of `names` that look like `word`: sharing its first three letters, or holding it.
fn near<'a>(word: &str, names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let w = normal(word).replace(' ', "_");
    let head: String = w.chars().take(3).collect();
    let mut out: Vec<String> = names
        .filter(|n| !head.is_empty() && (n.starts_with(&head) || (w.len() >= 3 && n.contains(&w))))
        .map(str::to_owned)
        .collect();
    out.sort();
    out.dedup();
    out.truncate(8);
    out
}

/// A word as compared with translations: lowercase, `_`, `-` and runs of spaces as one space.
fn normal(word: &str) -> String {
    word.to_lowercase()
        .replace(['_', '-'], " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// What names each sign: its name, and for a sign compiled from ASL-LEX (or a hand-written
/// one overriding it, MOTHER) its entry ID and English translations.
#[derive(Clone, Debug, Default)]
pub struct Index {
    dir: std::path::PathBuf,
    /// Sorted by name.
    signs: Vec<Named>,
}

/// The words for one sign.
#[derive(Clone, Debug)]
struct Named {
    name: String,
    entry: Option<String>,
    words: Vec<String>,
    translations: Vec<String>,
}

impl Index {
    /// The index of every sign [`list`] finds. Sign files that do not parse are indexed by
    /// name only (loading them reports why).
    pub fn of(dir: &Path) -> Self {
        let sources: Vec<_> = list(dir)
            .into_iter()
            .map(|(name, _)| (name.clone(), source(dir, &name).ok()))
            .collect();
        Self::from_sources(dir, sources.iter().map(|(n, s)| (n.as_str(), s.as_ref())))
    }

    /// The index of the signs `sources` (name, its file if it was found) of folder `dir`,
    /// for a caller that has read them already.
    pub fn from_sources<'a>(
        dir: &Path,
        sources: impl Iterator<Item = (&'a str, Option<&'a SignSource>)>,
    ) -> Self {
        let signs = sources
            .map(|(name, source)| {
                // A hand-written sign that overrides a lexicon sign answers to its words.
                let codes = source.and_then(SignSource::asl_lex);
                Named {
                    name: name.to_owned(),
                    entry: codes.as_ref().map(|a| a.entry.clone()),
                    words: codes.as_ref().map(|a| a.words.clone()).unwrap_or_default(),
                    translations: codes.map(|a| a.translations).unwrap_or_default(),
                }
            })
            .collect();
        Index {
            dir: dir.to_owned(),
            signs,
        }
    }

    /// The sign a word names: a sign name as it is; else, compared in lowercase with `-`, `_`
    /// and spaces alike, and in this order, a sign name (`THANK-YOU` → `thank_you`), an
    /// ASL-LEX entry ID, an entry's own words (its ID's and dominant translation: `eat` for
    /// `eat_1` and `eat_2`), or one of its other translations. The first of these that names
    /// any sign decides; several signs: an error listing them.
    pub fn resolve(&self, word: &str) -> Result<String, LibraryError> {
        if self.signs.iter().any(|s| s.name == word) {
            return Ok(word.to_owned());
        }
        let w = normal(word);
        // Rules in order of precedence: the first that names any sign decides.
        let rules: [fn(&Named, &str) -> bool; 4] = [
            |s, w| normal(&s.name) == w,
            |s, w| s.entry.as_deref().is_some_and(|e| normal(e) == w),
            |s, w| s.words.iter().any(|t| normal(t) == w),
            |s, w| s.translations.iter().any(|t| normal(t) == w),
        ];
        for rule in rules {
            let found: Vec<&str> = self
                .signs
                .iter()
                .filter(|s| rule(s, &w))
                .map(|s| s.name.as_str())
                .collect();
            match found.as_slice() {
                [] => continue,
                [one] => return Ok((*one).to_owned()),
                many => {
                    return Err(LibraryError::AmbiguousWord {
                        word: word.to_owned(),
                        candidates: many.iter().map(|n| self.describe(n)).collect(),
                    })
                }
            }
        }
        // Words are letters, digits, spaces, `-` and `_`: anything else (a path) is refused
        // as a name.
        if !word
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        {
            return Err(LibraryError::BadName(word.into()));
        }
        Err(LibraryError::Unknown {
            name: word.into(),
            dir: self.dir.display().to_string(),
            count: self.signs.len(),
            near: near(word, self.signs.iter().map(|s| s.name.as_str())),
        })
    }

    /// `name ("translation", ...)`.
    fn describe(&self, name: &str) -> String {
        match self.signs.iter().find(|s| s.name == name) {
            Some(s) if !(s.words.is_empty() && s.translations.is_empty()) => {
                let all: Vec<&str> = s
                    .words
                    .iter()
                    .chain(&s.translations)
                    .map(String::as_str)
                    .take(4)
                    .collect();
                format!("`{name}` ({})", all.join(", "))
            }
            _ => format!("`{name}`"),
        }
    }
}

/// The reference clip of the sign `name` for `model`, and the compile report of a sign file.
pub fn clip(
    dir: &Path,
    name: &str,
    model: &Model,
) -> Result<(Clip, Option<CompileReport>), LibraryError> {
    source(dir, name)?.clip(model)
}

/// Every sign available: (name, where from), sorted by name; a folder's copy wins.
pub fn list(dir: &Path) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if !valid_name(&name) {
                continue;
            }
            let files: Vec<_> = [SignKind::Toml, SignKind::Clip]
                .into_iter()
                .map(|k| e.path().join(k.file_name()))
                .filter(|p| p.is_file())
                .collect();
            if let Some(first) = files.first() {
                out.push((name, first.display().to_string()));
            }
        }
    }
    for &(name, _, _) in BUILTIN {
        if !out.iter().any(|(n, _)| n == name) {
            out.push((name.into(), "built in".into()));
        }
    }
    for &(name, _) in LEXICON {
        if !out.iter().any(|(n, _)| n == name) {
            out.push((name.into(), "built in (ASL-LEX)".into()));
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
                source(Path::new("policies"), bad),
                Err(LibraryError::BadName(_))
            ));
        }
        assert!(valid_name("father") && valid_name("thank-you_2"));
    }

    #[test]
    fn built_in_signs_are_found_anywhere() {
        let nowhere = Path::new("/nonexistent");
        let m = std::sync::Arc::new(Model::signbot());
        for &(name, kind, _) in BUILTIN {
            let s = source(nowhere, name).unwrap();
            assert_eq!(s.kind, kind);
            assert!(s.origin.contains("built-in"), "{}", s.origin);
            let (clip, report) = s.clip(&m).unwrap();
            assert!(clip.matches(&m), "{name}");
            assert_eq!(report.is_some(), kind == SignKind::Toml);
        }
        let e = source(nowhere, "fathr").unwrap_err().to_string();
        assert!(
            e.contains("no sign `fathr`") && e.contains("did you mean father"),
            "{e}"
        );
    }

    #[test]
    fn a_folder_with_a_clip_is_a_sign_and_one_with_both_files_is_refused() {
        let dir = std::env::temp_dir().join(format!("signbot-library-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let m = std::sync::Arc::new(Model::signbot());
        let wave = crate::motion::demo::wave(&m);
        std::fs::create_dir_all(dir.join("wave")).unwrap();
        wave.save(&dir.join("wave/clip.json")).unwrap();
        let s = source(&dir, "wave").unwrap();
        assert_eq!(s.kind, SignKind::Clip);
        assert!(s.origin.ends_with("wave/clip.json"), "{}", s.origin);
        let (loaded, report) = s.clip(&m).unwrap();
        assert!(report.is_none());
        let worst = loaded
            .frames
            .iter()
            .flatten()
            .zip(wave.frames.iter().flatten())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-12,
            "clip changed by {worst} on the way through the file"
        );
        assert!(list(&dir)
            .iter()
            .any(|(n, from)| n == "wave" && from.ends_with("clip.json")));
        std::fs::write(dir.join("wave/sign.toml"), BUILTIN[0].2).unwrap();
        let e = source(&dir, "wave").unwrap_err().to_string();
        assert!(
            e.contains("both sign.toml and clip.json") && e.contains("wave"),
            "{e}"
        );
        // A broken clip names its file.
        std::fs::remove_file(dir.join("wave/sign.toml")).unwrap();
        std::fs::write(dir.join("wave/clip.json"), "{\"format\": 1").unwrap();
        let e = clip(&dir, "wave", &m).unwrap_err().to_string();
        assert!(e.contains("wave/clip.json"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
