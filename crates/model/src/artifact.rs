//! The artifact container: a fixed header, then the payload.
//!
//! Every artifact file (primitive library, motion graph, plan) is laid out as follows,
//! all integers little-endian:
//!
//! | bytes    | field                                                        |
//! | -------- | ------------------------------------------------------------ |
//! | 0..8     | magic `\x89MPS\r\n\x1a\n` (PNG-style: catches text-mode damage) |
//! | 8..12    | kind tag: `LIB\0`, `GRPH` or `PLAN`                           |
//! | 12..16   | format version of that kind (u32)                            |
//! | 16..48   | producer, e.g. `mps 0.1.0`, UTF-8, NUL-padded                 |
//! | 48..80   | fingerprint of the inputs and parameters (blake3)            |
//! | 80..88   | payload length in bytes (u64)                                |
//! | 88..120  | blake3 of the payload                                        |
//! | 120..128 | first 8 bytes of blake3 of bytes 0..120 (header checksum)    |
//! | 128..    | payload (see [`crate::codec`])                               |
//!
//! A reader checks, in this order and each with its own message: the magic, the header
//! checksum, the kind, the version, the length, the payload checksum; only then does it
//! decode. Writes go to a temporary file in the target's folder, are flushed to disk and
//! renamed over the target, so a crash never leaves a partial artifact under its name.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use crate::fingerprint::Fingerprint;
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The magic bytes that open every artifact.
pub const MAGIC: [u8; 8] = *b"\x89MPS\r\n\x1a\n";
/// Size of the fixed header.
pub const HEADER_LEN: usize = 128;
/// The producer string written by this build: `mps <version> <build id>` (at most 32 bytes,
/// see `build.rs`).
pub const PRODUCER: &str = env!("MPS_PRODUCER");

/// The producer string a writer puts in the header: [`PRODUCER`], or with the build id in
/// effect ([`crate::build::build_id`]) when `MPS_BUILD_ID` stands in for it; at most 32
/// bytes (cut at a character boundary).
pub fn producer() -> String {
    let mut p = format!("mps {} {}", env!("CARGO_PKG_VERSION"), crate::build::build_id());
    while p.len() > 32 {
        p.pop();
    }
    p
}

/// The kinds of artifact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArtifactKind {
    /// A primitive library (`.mpslib`), written by `mps extract`.
    Library,
    /// A motion graph (`.mpsgraph`), written by `mps graph`.
    Graph,
    /// A plan (`.mpsplan`), written by `mps plan`.
    Plan,
}

impl ArtifactKind {
    /// All kinds.
    pub const ALL: [ArtifactKind; 3] = [ArtifactKind::Library, ArtifactKind::Graph, ArtifactKind::Plan];

    /// The 4-byte tag in the header.
    pub fn tag(self) -> [u8; 4] {
        match self {
            ArtifactKind::Library => *b"LIB\0",
            ArtifactKind::Graph => *b"GRPH",
            ArtifactKind::Plan => *b"PLAN",
        }
    }

    /// The kind with this tag.
    pub fn from_tag(tag: [u8; 4]) -> Option<ArtifactKind> {
        ArtifactKind::ALL.into_iter().find(|k| k.tag() == tag)
    }

    /// A plain name: `library`, `graph`, `plan`.
    pub fn name(self) -> &'static str {
        match self {
            ArtifactKind::Library => "library",
            ArtifactKind::Graph => "graph",
            ArtifactKind::Plan => "plan",
        }
    }

    /// The usual file extension.
    pub fn extension(self) -> &'static str {
        match self {
            ArtifactKind::Library => "mpslib",
            ArtifactKind::Graph => "mpsgraph",
            ArtifactKind::Plan => "mpsplan",
        }
    }

    /// The command that makes this kind.
    pub fn command(self) -> &'static str {
        match self {
            ArtifactKind::Library => "mps extract",
            ArtifactKind::Graph => "mps graph",
            ArtifactKind::Plan => "mps plan",
        }
    }
}

impl fmt::Display for ArtifactKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The decoded fixed header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// What the artifact holds.
    pub kind: ArtifactKind,
    /// Format version of that kind.
    pub format_version: u32,
    /// The program that wrote it.
    pub producer: String,
    /// Fingerprint of its inputs and parameters.
    pub fingerprint: Fingerprint,
    /// Payload length in bytes.
    pub payload_len: u64,
    /// blake3 of the payload.
    pub payload_checksum: [u8; 32],
}

/// Why an artifact could not be read. Every variant names the file and says what to do.
#[derive(Debug, thiserror::Error)]
pub enum ArtifactError {
    /// The file could not be opened or read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Does not start with the magic bytes.
    #[error("{}: not an mps artifact (no mps header); give a file written by `mps extract`, `mps graph` or `mps plan`", path.display())]
    NotAnArtifact {
        /// The file.
        path: PathBuf,
    },
    /// Shorter than the header.
    #[error("{}: truncated: {len} bytes is shorter than the {HEADER_LEN}-byte header; rebuild it", path.display())]
    TruncatedHeader {
        /// The file.
        path: PathBuf,
        /// Its length.
        len: usize,
    },
    /// Header bytes that don't match their checksum.
    #[error("{}: the header is damaged (checksum mismatch); rebuild the file", path.display())]
    HeaderDamaged {
        /// The file.
        path: PathBuf,
    },
    /// A kind tag no build knows.
    #[error("{}: unknown artifact kind {tag:?}; it was written by a newer or foreign program", path.display())]
    UnknownKind {
        /// The file.
        path: PathBuf,
        /// The tag as text.
        tag: String,
    },
    /// Another kind than expected.
    #[error("{}: is a {found} artifact, but a {expected} is needed here; make one with `{}`", path.display(), expected.command())]
    WrongKind {
        /// The file.
        path: PathBuf,
        /// What was found.
        found: ArtifactKind,
        /// What was expected.
        expected: ArtifactKind,
    },
    /// Another format version than this build reads.
    #[error("{}: is {kind} format v{found}, this build reads {}: rebuild it with `{}`", path.display(), versions(*oldest, *newest), kind.command())]
    Version {
        /// The file.
        path: PathBuf,
        /// Its kind.
        kind: ArtifactKind,
        /// Its version.
        found: u32,
        /// The oldest version this build reads.
        oldest: u32,
        /// The newest version this build reads (and the one it writes).
        newest: u32,
    },
    /// One section of a sectioned (v2 container) artifact does not match its checksum.
    #[error("{}: the {section} section is damaged (checksum mismatch); rebuild it with `{}`", path.display(), kind.command())]
    SectionDamaged {
        /// The file.
        path: PathBuf,
        /// Its kind.
        kind: ArtifactKind,
        /// The section, in words.
        section: String,
    },
    /// Payload shorter than the header says.
    #[error("{}: truncated: the header promises {expected} payload bytes, the file holds {found}; rebuild it with `{}`", path.display(), kind.command())]
    TruncatedPayload {
        /// The file.
        path: PathBuf,
        /// Its kind.
        kind: ArtifactKind,
        /// Bytes promised.
        expected: u64,
        /// Bytes found.
        found: u64,
    },
    /// Bytes after the payload.
    #[error("{}: {extra} unexpected bytes after the payload; the file is damaged, rebuild it with `{}`", path.display(), kind.command())]
    TrailingBytes {
        /// The file.
        path: PathBuf,
        /// Its kind.
        kind: ArtifactKind,
        /// How many.
        extra: u64,
    },
    /// Payload that doesn't match its checksum.
    #[error("{}: the payload is damaged (checksum mismatch); rebuild it with `{}`", path.display(), kind.command())]
    PayloadDamaged {
        /// The file.
        path: PathBuf,
        /// Its kind.
        kind: ArtifactKind,
    },
    /// A payload with a good checksum that still doesn't decode: a bug or a forged file.
    #[error("{}: the {kind} payload does not decode ({reason}); rebuild it with `{}`", path.display(), kind.command())]
    Decode {
        /// The file.
        path: PathBuf,
        /// Its kind.
        kind: ArtifactKind,
        /// The decoder's words.
        reason: String,
    },
    /// Decoded, but violates an invariant of its kind.
    #[error("{}: the {kind} is inconsistent ({reason}); rebuild it with `{}`", path.display(), kind.command())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Its kind.
        kind: ArtifactKind,
        /// The broken rule.
        reason: String,
    },
}

/// `v3`, or `v2 to v3`.
fn versions(oldest: u32, newest: u32) -> String {
    if oldest == newest {
        format!("v{newest}")
    } else {
        format!("v{oldest} to v{newest}")
    }
}

fn header_checksum(bytes: &[u8]) -> [u8; 8] {
    let [a, b, c, d, e, f, g, h, ..] = *blake3::hash(bytes).as_bytes();
    [a, b, c, d, e, f, g, h]
}

/// Lays out the full artifact bytes (header and payload).
pub fn encode_artifact(kind: ArtifactKind, version: u32, fingerprint: &Fingerprint, payload: &[u8]) -> Vec<u8> {
    let mut out = encode_header(kind, version, fingerprint, payload.len() as u64, blake3::hash(payload).as_bytes());
    out.extend_from_slice(payload);
    out
}

/// The [`HEADER_LEN`] header bytes of an artifact whose payload has this length and
/// blake3 checksum (a sectioned file's "payload checksum" is its section table's).
pub(crate) fn encode_header(
    kind: ArtifactKind,
    version: u32,
    fingerprint: &Fingerprint,
    payload_len: u64,
    payload_sum: &[u8; 32],
) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&kind.tag());
    out.extend_from_slice(&version.to_le_bytes());
    let mut producer = [0u8; 32];
    for (d, s) in producer.iter_mut().zip(self::producer().as_bytes()) {
        *d = *s;
    }
    out.extend_from_slice(&producer);
    out.extend_from_slice(&fingerprint.0);
    out.extend_from_slice(&payload_len.to_le_bytes());
    out.extend_from_slice(payload_sum);
    // `out` now holds exactly the 120 checksummed header bytes.
    let sum = header_checksum(&out);
    out.extend_from_slice(&sum);
    out
}

/// The checks of a decoded header that every reader of a whole artifact makes: the
/// expected kind, exactly format version `version`, and `found` payload bytes where the
/// header says `payload_len`.
pub(crate) fn check_header(
    path: &Path,
    header: &Header,
    kind: ArtifactKind,
    version: u32,
    found: u64,
) -> Result<(), ArtifactError> {
    let path_buf = || path.to_path_buf();
    if header.kind != kind {
        return Err(ArtifactError::WrongKind { path: path_buf(), found: header.kind, expected: kind });
    }
    if header.format_version != version {
        return Err(ArtifactError::Version {
            path: path_buf(),
            kind,
            found: header.format_version,
            oldest: version,
            newest: version,
        });
    }
    if found < header.payload_len {
        return Err(ArtifactError::TruncatedPayload { path: path_buf(), kind, expected: header.payload_len, found });
    }
    if found > header.payload_len {
        return Err(ArtifactError::TrailingBytes { path: path_buf(), kind, extra: found - header.payload_len });
    }
    Ok(())
}

/// The header's fields in order, each taken off the front of the remaining bytes.
struct Fields<'a>(&'a [u8]);

impl Fields<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (field, rest) = self.0.split_first_chunk::<N>()?;
        self.0 = rest;
        Some(*field)
    }
}

/// Decodes and checks the header at the start of `bytes` (magic, header checksum, kind),
/// whatever the kind and version.
pub fn decode_header(path: &Path, bytes: &[u8]) -> Result<Header, ArtifactError> {
    let path_buf = || path.to_path_buf();
    // A file shorter than the magic must at least start like it.
    if bytes.is_empty() || bytes.iter().zip(MAGIC).any(|(a, b)| *a != b) {
        return Err(ArtifactError::NotAnArtifact { path: path_buf() });
    }
    let Some(h) = bytes.first_chunk::<HEADER_LEN>() else {
        return Err(ArtifactError::TruncatedHeader { path: path_buf(), len: bytes.len() });
    };
    let damaged = || ArtifactError::HeaderDamaged { path: path_buf() };
    let (checked, sum) = h.split_last_chunk::<8>().ok_or_else(damaged)?;
    if header_checksum(checked) != *sum {
        return Err(damaged());
    }
    let mut f = Fields(checked);
    let _magic = f.take::<8>().ok_or_else(damaged)?;
    let tag = f.take::<4>().ok_or_else(damaged)?;
    let version = f.take::<4>().ok_or_else(damaged)?;
    let producer = f.take::<32>().ok_or_else(damaged)?;
    let fingerprint = f.take::<32>().ok_or_else(damaged)?;
    let payload_len = f.take::<8>().ok_or_else(damaged)?;
    let payload_checksum = f.take::<32>().ok_or_else(damaged)?;
    let kind = ArtifactKind::from_tag(tag).ok_or_else(|| ArtifactError::UnknownKind {
        path: path_buf(),
        tag: String::from_utf8_lossy(&tag).into_owned(),
    })?;
    let producer: Vec<u8> = producer.into_iter().take_while(|&b| b != 0).collect();
    Ok(Header {
        kind,
        format_version: u32::from_le_bytes(version),
        producer: String::from_utf8_lossy(&producer).into_owned(),
        fingerprint: Fingerprint(fingerprint),
        payload_len: u64::from_le_bytes(payload_len),
        payload_checksum,
    })
}

/// Checks a whole artifact in memory (header, then kind, version, length, checksum) and
/// returns its header and payload bytes.
pub fn check_artifact<'a>(
    path: &Path,
    bytes: &'a [u8],
    kind: ArtifactKind,
    version: u32,
) -> Result<(Header, &'a [u8]), ArtifactError> {
    check_artifact_versions(path, bytes, kind, version..=version)
}

/// [`check_artifact`] accepting any format version in `versions` (a reader that still
/// decodes older versions); a version outside it is refused naming the newest.
pub fn check_artifact_versions<'a>(
    path: &Path,
    bytes: &'a [u8],
    kind: ArtifactKind,
    versions: std::ops::RangeInclusive<u32>,
) -> Result<(Header, &'a [u8]), ArtifactError> {
    let version = *versions.end();
    let header = decode_header(path, bytes)?;
    let payload = bytes.get(HEADER_LEN..).unwrap_or_default();
    check_header(path, &header, kind, version, payload.len() as u64)?;
    if blake3::hash(payload).as_bytes() != &header.payload_checksum {
        return Err(ArtifactError::PayloadDamaged { path: path.to_path_buf(), kind });
    }
    Ok((header, payload))
}

/// Reads the first [`HEADER_LEN`] bytes of a file (fewer if it is shorter), to branch on
/// its header before reading the rest.
pub fn read_head(path: &Path) -> Result<Vec<u8>, ArtifactError> {
    use std::io::Read;
    let io = |source| ArtifactError::Io { path: path.to_path_buf(), source };
    let mut head = Vec::with_capacity(HEADER_LEN);
    std::fs::File::open(path).map_err(io)?.take(HEADER_LEN as u64).read_to_end(&mut head).map_err(io)?;
    Ok(head)
}

impl ArtifactError {
    /// A version error that names the range of versions a reader accepts (`oldest` up
    /// to the one it was raised with); any other error unchanged.
    pub fn readable(self, oldest: u32) -> ArtifactError {
        match self {
            ArtifactError::Version { path, kind, found, newest, .. } => {
                ArtifactError::Version { path, kind, found, oldest, newest }
            }
            e => e,
        }
    }

    /// [`ArtifactError::Invalid`] for the file at `path` of `kind`, given the broken rule
    /// (for `map_err` on a validation).
    pub fn invalid(path: &Path, kind: ArtifactKind) -> impl FnOnce(String) -> ArtifactError + '_ {
        move |reason| ArtifactError::Invalid { path: path.to_path_buf(), kind, reason }
    }
}

/// Reads a file whole, mapping failures to [`ArtifactError::Io`].
pub fn read_file(path: &Path) -> Result<Vec<u8>, ArtifactError> {
    std::fs::read(path).map_err(|source| ArtifactError::Io { path: path.to_path_buf(), source })
}

/// Reads and checks an artifact file, then decodes its payload as `T`.
pub fn load<T: serde::de::DeserializeOwned>(
    path: &Path,
    kind: ArtifactKind,
    version: u32,
) -> Result<(Header, T), ArtifactError> {
    let bytes = read_file(path)?;
    let (header, payload) = check_artifact(path, &bytes, kind, version)?;
    let value = crate::codec::decode(payload).map_err(|e| ArtifactError::Decode {
        path: path.to_path_buf(),
        kind,
        reason: e.to_string(),
    })?;
    Ok((header, value))
}

/// Reads and checks an artifact file of any version in `versions`, then decodes its
/// payload with `decode(format_version, payload)`: the form of [`load`] for a reader that
/// still reads older versions of its payload.
pub fn load_versions<T>(
    path: &Path,
    kind: ArtifactKind,
    versions: std::ops::RangeInclusive<u32>,
    decode: impl FnOnce(u32, &[u8]) -> Result<T, crate::codec::CodecError>,
) -> Result<(Header, T), ArtifactError> {
    let bytes = read_file(path)?;
    let (header, payload) = check_artifact_versions(path, &bytes, kind, versions)?;
    let value = decode(header.format_version, payload).map_err(|e| ArtifactError::Decode {
        path: path.to_path_buf(),
        kind,
        reason: e.to_string(),
    })?;
    Ok((header, value))
}

/// Encodes `value` and writes it atomically as an artifact.
pub fn save<T: serde::Serialize>(
    path: &Path,
    kind: ArtifactKind,
    version: u32,
    fingerprint: &Fingerprint,
    value: &T,
) -> std::io::Result<()> {
    let payload = crate::codec::encode(value);
    write_atomic(path, &encode_artifact(kind, version, fingerprint, &payload))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed to
/// disk, then renamed over `path`. On any failure the temporary file is removed and
/// `path` is untouched. A `path` that exists and is not a regular file (a device, a
/// pipe, `/dev/stdout`) is refused: the rename would replace it (as root, `-o /dev/null`
/// would have replaced the device node).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, &mut |w| w.write_all(bytes))
}

/// [`write_atomic`] for content that `write` produces as it goes (so it need not be held
/// in memory whole); if `write` fails, nothing is left behind.
pub fn write_atomic_with(
    path: &Path,
    write: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    write_atomic_file(path, &mut |f| write(f))
}

/// The prefix of every temporary file a writer makes; the writer's process id follows
/// (`.mps-tmp-<pid>-<random>`), so that a later writer can tell a dead writer's leftover
/// from a live writer's file.
pub const TMP_PREFIX: &str = ".mps-tmp-";

/// [`write_atomic`] for a writer that needs the file itself (to seek back and fill in a
/// header once the sections after it are written, see [`crate::sections`]).
///
/// Before it starts, the writer removes the temporary files of writers that are gone
/// from the target's folder ([`remove_stale_temporaries`]).
pub fn write_atomic_file(
    path: &Path,
    write: &mut dyn FnMut(&mut std::fs::File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() && !meta.is_dir() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a regular file (a device or a pipe): outputs are written to a file, atomically",
            ));
        }
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    remove_stale_temporaries(dir);
    let prefix = format!("{TMP_PREFIX}{}-", std::process::id());
    if !dir.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("the folder {} does not exist", dir.display()),
        ));
    }
    // The error names the output (the caller does), not the temporary beside it.
    let mut tmp = tempfile::Builder::new().prefix(&prefix).tempfile_in(dir).map_err(|e| match e.raw_os_error() {
        Some(code) => std::io::Error::from_raw_os_error(code),
        None => e,
    })?;
    write(tmp.as_file_mut())?;
    // Temporary files are private (0600); a finished output is an ordinary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// How old a temporary file without a process id in its name (written by a build before
/// the id was added) must be before it counts as a dead writer's.
const UNNAMED_TMP_AGE: std::time::Duration = std::time::Duration::from_secs(24 * 3600);

/// Removes from `dir` the temporary files (`.mps-tmp-<pid>-…`) whose writer process is no
/// longer running, and those without a process id that are over a day old. Best effort:
/// a file that cannot be removed, or a folder that cannot be listed, is left as it is.
/// A live writer's file is never touched (on a system where liveness cannot be asked, no
/// file with a process id is removed).
pub fn remove_stale_temporaries(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else { return 0 };
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(rest) = name.to_str().and_then(|n| n.strip_prefix(TMP_PREFIX)) else { continue };
        let stale = match rest.split_once('-').and_then(|(pid, _)| pid.parse::<u32>().ok()) {
            Some(pid) => pid != std::process::id() && process_is_gone(pid),
            None => e
                .metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age > UNNAMED_TMP_AGE),
        };
        if stale && e.file_type().is_ok_and(|t| t.is_file()) && std::fs::remove_file(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// True if no process `pid` runs (signal 0 reports "no such process").
#[cfg(unix)]
fn process_is_gone(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else { return false };
    if pid <= 0 {
        return false;
    }
    // SAFETY: kill with signal 0 sends nothing; it only checks that the process exists.
    let r = unsafe { libc::kill(pid, 0) };
    r != 0 && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
}

/// Elsewhere liveness is not asked: no file with a process id is removed.
#[cfg(not(unix))]
fn process_is_gone(_pid: u32) -> bool {
    false
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
pub(crate) mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        encode_artifact(ArtifactKind::Graph, 3, &Fingerprint([7; 32]), b"payload bytes here")
    }

    fn check(bytes: &[u8]) -> Result<(Header, &[u8]), ArtifactError> {
        check_artifact(Path::new("g.mpsgraph"), bytes, ArtifactKind::Graph, 3)
    }

    #[test]
    fn good_file_reads() {
        let b = sample();
        let (h, p) = check(&b).unwrap();
        assert_eq!(p, b"payload bytes here");
        assert_eq!(h.producer, producer());
        assert_eq!(h.fingerprint, Fingerprint([7; 32]));
    }

    /// Asserts that `refused` holds for every truncation of `bytes` and for every single
    /// bit flipped in it.
    pub(crate) fn assert_all_damage_refused(bytes: &[u8], refused: impl Fn(&[u8]) -> bool) {
        for cut in 0..bytes.len() {
            assert!(refused(&bytes[..cut]), "truncation at {cut} passed");
        }
        for byte in 0..bytes.len() {
            for bit in 0..8 {
                let mut d = bytes.to_vec();
                d[byte] ^= 1 << bit;
                assert!(refused(&d), "flip at {byte}.{bit} passed");
            }
        }
    }

    #[test]
    fn every_truncation_and_bit_flip_is_caught() {
        assert_all_damage_refused(&sample(), |d| check(d).is_err());
    }

    #[test]
    fn messages_are_distinct_and_advise() {
        let b = sample();
        let msg = |r: Result<(Header, &[u8]), ArtifactError>| r.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(msg(check(b"hello")).contains("not an mps artifact"));
        assert!(msg(check(&b[..60])).contains("shorter than the 128-byte header"));
        assert!(msg(check(&b[..b.len() - 2])).contains("truncated"));
        let mut flip = b.clone();
        flip[HEADER_LEN + 1] ^= 4;
        assert!(msg(check(&flip)).contains("payload is damaged"));
        let mut flip = b.clone();
        flip[50] ^= 4;
        assert!(msg(check(&flip)).contains("header is damaged"));
        let plan = encode_artifact(ArtifactKind::Plan, 3, &Fingerprint::default(), b"x");
        assert!(msg(check(&plan)).contains("is a plan artifact, but a graph is needed here; make one with `mps graph`"));
        let old = encode_artifact(ArtifactKind::Graph, 1, &Fingerprint::default(), b"x");
        assert!(msg(check(&old)).contains("is graph format v1, this build reads v3: rebuild it with `mps graph`"));
        assert_eq!(versions(2, 3), "v2 to v3");
    }

    #[test]
    fn atomic_write_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.bin");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_dead_writers_temporary_is_removed_and_a_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        // A child that has exited (and been reaped) is a dead writer.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let dead_file = dir.path().join(format!("{TMP_PREFIX}{dead}-abc"));
        let live_file = dir.path().join(format!("{TMP_PREFIX}{}-def", std::process::id()));
        let other = dir.path().join("keep.txt");
        for f in [&dead_file, &live_file, &other] {
            std::fs::write(f, b"x").unwrap();
        }
        write_atomic(&dir.path().join("a.bin"), b"one").unwrap();
        assert!(!dead_file.exists(), "the dead writer's file stays");
        assert!(live_file.exists() && other.exists());
        assert_eq!(remove_stale_temporaries(dir.path()), 0);
    }
}
