//! A content-addressed artifact cache (`mps run --cache DIR`).
//!
//! Each artifact is stored as `DIR/<kind>-<fingerprint>.<ext>`, the fingerprint computed
//! *before* the stage runs from exactly what determines its output (like cargo's
//! fingerprints; each stage crate's `fingerprint`), never paths or times. An entry is
//! reused only if it reads back whole (every header and checksum check) with the expected
//! fingerprint; anything else is rebuilt and replaced ([`Cache::lookup`] says why). Writes
//! are atomic ([`crate::artifact`]), so two runs filling one cache at once each leave a
//! complete artifact (the same bytes), never a torn one.

use crate::artifact::{decode_header, producer, read_head};
use crate::fingerprint::Fingerprint;
use std::path::{Path, PathBuf};

/// A cache folder (made when the first entry is stored).
#[derive(Debug, Clone, Copy)]
pub struct Cache<'a> {
    dir: &'a Path,
}

/// Why an entry could not be stored.
#[derive(Debug, thiserror::Error)]
pub enum CacheError {
    /// The cache folder could not be made.
    #[error("{}: cannot create the cache folder: {source}", dir.display())]
    Folder {
        /// The folder.
        dir: PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// The entry could not be written.
    #[error("{}: cannot write the cache: {source}", path.display())]
    Write {
        /// The entry.
        path: PathBuf,
        /// What the writer said.
        source: std::io::Error,
    },
}

impl<'a> Cache<'a> {
    /// The cache in `dir`.
    pub fn new(dir: &'a Path) -> Cache<'a> {
        Cache { dir }
    }

    /// The entry of an artifact of `kind` (`library`, `graph`, `plan`) with this
    /// fingerprint and file extension.
    pub fn path(&self, kind: &str, fp: &Fingerprint, ext: &str) -> PathBuf {
        self.dir.join(format!("{kind}-{}.{ext}", fp.to_hex()))
    }

    /// The artifact at `entry` (a [`Cache::path`]) if it reads back with fingerprint
    /// `want`; else why it cannot be reused, in words for a user. `load` reads an entry
    /// and returns its fingerprint, or why it does not read.
    pub fn lookup<T>(
        &self,
        entry: &Path,
        want: &Fingerprint,
        load: impl FnOnce(&Path) -> Result<(Fingerprint, T), String>,
    ) -> Result<T, String> {
        if !entry.is_file() {
            return Err(self.why_missing(entry));
        }
        match load(entry) {
            Ok((fp, v)) if fp == *want => Ok(v),
            Ok((fp, _)) => {
                Err(format!("{} holds fingerprint {}, not {}; replacing it", entry.display(), fp.short(), want.short()))
            }
            Err(e) => Err(format!("{} does not read back ({e}); replacing it", entry.display())),
        }
    }

    /// Why the cache has no entry at `entry`: entries of that kind made by other code
    /// (another version or build: fingerprints cover the code), or none for these inputs
    /// and parameters.
    fn why_missing(&self, entry: &Path) -> String {
        let name = entry.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let kind = name.split('-').next().unwrap_or_default().to_string();
        let ext = entry.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
        let here = producer();
        let mut others: Vec<String> = Vec::new();
        for e in std::fs::read_dir(self.dir).into_iter().flatten().flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if !(n.starts_with(&format!("{kind}-")) && n.ends_with(&format!(".{ext}"))) {
                continue;
            }
            let head = read_head(&e.path()).ok();
            let made_by = head.and_then(|h| decode_header(&e.path(), &h).ok()).map(|h| h.producer);
            if let Some(p) = made_by.filter(|p| *p != here) {
                if !others.contains(&p) {
                    others.push(p);
                }
            }
        }
        if others.is_empty() {
            format!("no cached {kind} for these inputs and parameters ({name})")
        } else {
            format!(
                "the cached {kind} entries were made by other code ({}; this is {here}), and fingerprints cover the code",
                others.join(", ")
            )
        }
    }

    /// Stores an entry with `save`, making the cache folder first (so that a run refused
    /// for bad input leaves nothing behind, not even the folder).
    pub fn store(&self, entry: &Path, save: impl FnOnce(&Path) -> std::io::Result<()>) -> Result<(), CacheError> {
        std::fs::create_dir_all(self.dir)
            .map_err(|source| CacheError::Folder { dir: self.dir.to_path_buf(), source })?;
        save(entry).map_err(|source| CacheError::Write { path: entry.to_path_buf(), source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::artifact::{encode_artifact, ArtifactKind};

    fn fp(b: u8) -> Fingerprint {
        Fingerprint([b; 32])
    }

    #[test]
    fn an_entry_is_reused_only_with_the_expected_fingerprint() {
        let tmp = tempfile::tempdir().unwrap();
        let cache = Cache::new(tmp.path());
        let entry = cache.path("plan", &fp(1), "mpsplan");
        assert!(entry.file_name().unwrap().to_string_lossy().starts_with("plan-0101"));
        let miss = cache.lookup(&entry, &fp(1), |_| Ok((fp(1), ()))).unwrap_err();
        assert!(miss.starts_with("no cached plan for these inputs and parameters"), "{miss}");
        cache.store(&entry, |p| std::fs::write(p, b"x")).unwrap();
        assert_eq!(cache.lookup(&entry, &fp(1), |_| Ok((fp(1), 7))), Ok(7));
        let other = cache.lookup(&entry, &fp(1), |_| Ok((fp(2), 7))).unwrap_err();
        assert!(other.contains("holds fingerprint") && other.ends_with("replacing it"), "{other}");
        let torn = cache.lookup::<()>(&entry, &fp(1), |_| Err("truncated".into())).unwrap_err();
        assert!(torn.contains("does not read back (truncated)"), "{torn}");
    }

    #[test]
    fn a_miss_names_entries_made_by_other_code() {
        let tmp = tempfile::tempdir().unwrap();
        let cache = Cache::new(tmp.path());
        let mut bytes = encode_artifact(ArtifactKind::Plan, 1, &fp(3), b"payload");
        // The producer field of the header (see artifact::encode_header) says "mps 0.0.0".
        let at = bytes.windows(4).position(|w| w == b"mps ").expect("the header names its producer");
        bytes[at + 4..at + 9].copy_from_slice(b"0.0.0");
        let sum = blake3::hash(&bytes[..120]);
        bytes[120..128].copy_from_slice(&sum.as_bytes()[..8]);
        std::fs::write(cache.path("plan", &fp(3), "mpsplan"), bytes).unwrap();
        let why = cache.lookup(&cache.path("plan", &fp(4), "mpsplan"), &fp(4), |_| Ok((fp(4), ()))).unwrap_err();
        assert!(why.starts_with("the cached plan entries were made by other code (mps 0.0.0"), "{why}");
    }

    #[test]
    fn storing_into_a_folder_that_cannot_be_made_says_so() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("a-file");
        std::fs::write(&file, b"").unwrap();
        let dir = file.join("cache");
        let cache = Cache::new(&dir);
        let e = cache.store(&cache.path("graph", &fp(1), "mpsgraph"), |_| Ok(())).unwrap_err();
        assert!(e.to_string().contains("cannot create the cache folder"), "{e}");
    }
}
