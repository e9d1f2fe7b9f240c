//! Reading and writing motion files: BVH ([`bvh`]) and glTF 2.0 / GLB ([`gltf`]).
//!
//! Readers return a [`mps_model::Clip`] in the file's own units and axes; bringing clips
//! to the canonical form (metres, y up, one frame rate) is the extract stage's job.
//! Errors carry the file and, for text formats, the line ([`Error`]).
#![deny(missing_docs)]

pub mod bvh;
pub mod gltf;

use mps_model::Clip;
use std::fmt;
use std::path::{Path, PathBuf};

/// A reading or writing failure, with the file and (for text) the 1-based line.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    /// The file.
    pub path: PathBuf,
    /// The line, for text formats.
    pub line: Option<usize>,
    /// What is wrong, in words.
    pub message: String,
}

impl Error {
    /// An error about a whole file.
    pub fn file(path: &Path, message: impl Into<String>) -> Error {
        Error { path: path.to_path_buf(), line: None, message: message.into() }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}: {}", self.path.display(), l, self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

impl std::error::Error for Error {}

/// The motion formats, told apart by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Biovision hierarchy text.
    Bvh,
    /// glTF 2.0 JSON (with external or embedded buffers).
    Gltf,
    /// glTF 2.0 binary container.
    Glb,
}

impl Format {
    /// The format of a path, by its extension (case-insensitive).
    pub fn of_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "bvh" => Some(Format::Bvh),
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            _ => None,
        }
    }
}

/// Reads a BVH, glTF or GLB file, chosen by extension.
pub fn read_clip(path: &Path) -> Result<Clip, Error> {
    match Format::of_path(path) {
        Some(Format::Bvh) => bvh::read_bvh(path),
        Some(Format::Gltf) | Some(Format::Glb) => gltf::read_gltf(path),
        None => Err(Error::file(path, "unknown motion format: expected a .bvh, .gltf or .glb file")),
    }
}

/// Reads a file whole, with an error that names it (and says so for a directory).
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, Error> {
    if path.is_dir() {
        return Err(Error::file(path, "is a directory, not a file"));
    }
    std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read: {e}")))
}

/// Where the shared real motion capture lives, for tests and benchmarks:
/// `$MPS_MOCAP_DIR` if set, else `../shared/mocap` beside the repository root.
///
/// Returns `None` (after printing a notice) when the folder is absent, unless
/// `MPS_REQUIRE_DATA=1` is set (as CI does), in which case a missing folder panics so the
/// data-dependent tests cannot silently pass.
pub fn mocap_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("MPS_MOCAP_DIR") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap"),
    };
    if dir.join("MANIFEST.tsv").is_file() {
        return Some(dir);
    }
    if std::env::var("MPS_REQUIRE_DATA").is_ok_and(|v| v == "1") {
        panic!("MPS_REQUIRE_DATA=1 but no mocap folder at {}", dir.display());
    }
    eprintln!("note: no mocap folder at {}; skipping the real-data checks", dir.display());
    None
}

/// Every motion file (by [`Format::of_path`]) below `dir`, sorted by path.
///
/// Links are followed, but a link back up the tree is entered once only (walkdir's loop
/// detection), so such a tree cannot make the walk endless; a folder that cannot be read
/// is an error naming it.
pub fn motion_files_in(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let mut out = Vec::new();
    for entry in walkdir::WalkDir::new(dir).follow_links(true) {
        let entry = match entry {
            Ok(e) => e,
            Err(e) if e.loop_ancestor().is_some() => continue,
            Err(e) => {
                let at = e.path().unwrap_or(dir).to_path_buf();
                let why = e.io_error().map_or_else(|| e.to_string(), ToString::to_string);
                return Err(Error::file(&at, format!("cannot read folder: {why}")));
            }
        };
        if entry.file_type().is_file() && Format::of_path(entry.path()).is_some() {
            out.push(entry.into_path());
        }
    }
    out.sort();
    Ok(out)
}

/// The motion files that `inputs` name: each folder expanded ([`motion_files_in`]), each
/// file kept as given; a folder without motion files, a file of another format or a
/// missing path is an error naming it.
pub fn motion_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, Error> {
    let mut files = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let found = motion_files_in(p)?;
            if found.is_empty() {
                return Err(Error::file(p, "folder holds no .bvh, .gltf or .glb files"));
            }
            files.extend(found);
        } else if p.exists() {
            if Format::of_path(p).is_none() {
                return Err(Error::file(p, "unknown motion format: expected a .bvh, .gltf or .glb file"));
            }
            files.push(p.clone());
        } else {
            return Err(Error::file(p, "no such file or folder"));
        }
    }
    Ok(files)
}

/// Every `.bvh` file below `dir`, sorted by path (none if it cannot be read).
pub fn bvh_files_in(dir: &Path) -> Vec<PathBuf> {
    let all = motion_files_in(dir).unwrap_or_default();
    all.into_iter().filter(|p| Format::of_path(p) == Some(Format::Bvh)).collect()
}

/// The BVH clips of the shared mocap folder ([`mocap_dir`], `None` as it is), for tests:
/// panics unless they are the 50 expected.
pub fn shared_bvh_clips() -> Option<Vec<PathBuf>> {
    let files = bvh_files_in(&mocap_dir()?);
    assert_eq!(files.len(), 50, "expected the 50 shared clips");
    Some(files)
}
