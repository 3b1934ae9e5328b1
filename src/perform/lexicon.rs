//! The signs a performer can play, compiled and with their policies loaded before the first
//! request, so that no sign is compiled and no network is loaded on the control thread.
//!
//! Everything [`crate::motion::library::list`] finds (a folder's signs and the built-in set) is
//! loaded at start-up; a sign that fails to compile, or whose policy fails its contract, is
//! kept with the reason, so a request for it is refused with that reason while every other
//! sign plays. A file changed later is read when the lexicon is loaded again (the node does
//! so when it starts, like any ROS node reading its parameters).

use crate::model::Model;
use crate::motion::library;
use crate::motion::Clip;
use crate::policy::{self, Policy};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One sign: its clip and, if it has one, its policy; or why it cannot be played.
#[derive(Clone, Debug)]
pub struct Entry {
    /// Where the sign came from.
    pub origin: String,
    /// The reference clip, or why the sign does not compile.
    pub clip: Result<Arc<Clip>, String>,
    /// The policy (`None`: retargeting plays it), or why it does not load.
    pub policy: Result<Option<Arc<Policy>>, String>,
}

/// Every sign available, loaded.
#[derive(Clone, Debug)]
pub struct Lexicon {
    dir: PathBuf,
    entries: BTreeMap<String, Entry>,
    /// What names each sign (entry IDs and translations of compiled ones).
    index: library::Index,
}

impl Lexicon {
    /// Loads every sign of `dir` and the built-in set for `model`, with their policies when
    /// `use_policies` (checked against the physics rate `physics_hz`).
    pub fn load(dir: &Path, model: &Arc<Model>, physics_hz: f64, use_policies: bool) -> Self {
        let mut entries = BTreeMap::new();
        let mut sources = Vec::new();
        for (name, origin) in library::list(dir) {
            let source = library::source(dir, &name);
            let clip = source
                .as_ref()
                .map_err(|e| e.to_string())
                .and_then(|s| s.clip(model).map_err(|e| e.to_string()))
                .map(|(c, _)| Arc::new(c));
            let folder = policy::folder(&dir.join(&name), model);
            let policy = match (&source, use_policies && policy::exists(&folder)) {
                (Ok(s), true) => Policy::load(&folder, model, physics_hz, &s.text)
                    .map(|p| Some(Arc::new(p)))
                    .map_err(|e| e.to_string()),
                _ => Ok(None),
            };
            entries.insert(
                name.clone(),
                Entry {
                    origin,
                    clip,
                    policy,
                },
            );
            sources.push((name, source.ok()));
        }
        // The words of each sign, from the files just read.
        let index = library::Index::from_sources(
            dir,
            sources.iter().map(|(n, s)| (n.as_str(), s.as_ref())),
        );
        Lexicon {
            dir: dir.to_owned(),
            entries,
            index,
        }
    }

    /// The sign a word names (a name, `THANK-YOU`, `thank you`, an ASL-LEX entry ID or
    /// translation: [`library::Index::resolve`]), or why none or several do.
    pub fn resolve(&self, word: &str) -> Result<String, String> {
        if self.entries.contains_key(word) {
            return Ok(word.to_owned());
        }
        self.index.resolve(word).map_err(|e| e.to_string())
    }

    /// The sign `name`: its clip and policy, or why it cannot be played (an unknown or bad
    /// name, a sign that does not compile, a policy that does not load).
    pub fn get(&self, name: &str) -> Result<(Arc<Clip>, Option<Arc<Policy>>), String> {
        match self.entries.get(name) {
            Some(e) => {
                let clip = e.clip.clone()?;
                let policy = e.policy.clone()?;
                Ok((clip, policy))
            }
            // Not a sign here: the library says why (bad name, unknown, known list).
            None => Err(library::source(&self.dir, name)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_else(|| format!("sign `{name}` appeared after start-up"))),
        }
    }

    /// Every sign and where it comes from, sorted by name.
    pub fn list(&self) -> Vec<(String, String)> {
        self.entries
            .iter()
            .map(|(n, e)| (n.clone(), e.origin.clone()))
            .collect()
    }

    /// The entries, for reporting what was loaded.
    pub fn entries(&self) -> &BTreeMap<String, Entry> {
        &self.entries
    }
}
