//! The sectioned container (library v2, graph v3): the fixed header, a table of
//! sections, then the sections, each with its own checksum, laid out to be memory-mapped.
//!
//! | bytes                 | content                                                     |
//! | --------------------- | ----------------------------------------------------------- |
//! | 0..128                | the header of [`crate::artifact`]; its payload length counts everything after it, its payload checksum is the blake3 of the table |
//! | 128..136              | number of sections `n` (u64)                                |
//! | 136..136 + 56·n       | the table: per section its tag (8 bytes: 4-byte name, u32 index), offset from the file's start (u64), length (u64), blake3 of its bytes (32) |
//! | …                     | the sections in table order, each starting at a multiple of 8, zero bytes between them |
//!
//! All integers are little-endian. A reader ([`SectionedFile::open`]) maps the file and
//! checks, before anything else, the header, the kind and version, the file's length
//! against the header, the table against its checksum, and that the table's sections
//! tile the file in order; all of this reads just the first bytes of the file. A
//! section's own checksum, and that the padding after it is zero, are verified on its
//! first use ([`SectionedFile::section`]), so a reader touches only the pages of the
//! sections it needs (touching each section's padding at opening would map a page, and
//! the kernel's fault-around its neighbours, for every clip), and every truncation and
//! every flipped bit is still caught: in the header or the table when the file is opened,
//! in a section or its padding before its first byte is used.
//!
//! Sections hold either bincode (small records decoded whole, [`crate::codec`]) or plain
//! little-endian arrays ([`le_u32s`], [`le_f32s`], [`le_f64s`]); the 8-byte alignment
//! lets a reader take arrays in place.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use crate::artifact::{self, decode_header, ArtifactError, ArtifactKind, Header, HEADER_LEN};
use crate::fingerprint::Fingerprint;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Bytes of one table entry.
pub const ENTRY_LEN: usize = 56;
/// Sections start at multiples of this.
pub const ALIGN: u64 = 8;

/// A section's tag: a 4-byte name and an index (a clip's number for per-clip sections).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Tag {
    /// The name, e.g. `*b"clip"`.
    pub name: [u8; 4],
    /// The index (0 for sections of which there is one).
    pub index: u32,
}

impl Tag {
    /// The one section named `name`.
    pub const fn one(name: [u8; 4]) -> Tag {
        Tag { name, index: 0 }
    }

    /// Section `index` of the sections named `name`.
    pub const fn nth(name: [u8; 4], index: u32) -> Tag {
        Tag { name, index }
    }

    fn to_bytes(self) -> [u8; 8] {
        let [a, b, c, d] = self.name;
        let [e, f, g, h] = self.index.to_le_bytes();
        [a, b, c, d, e, f, g, h]
    }

    fn from_bytes(b: [u8; 8]) -> Tag {
        let [a, b, c, d, e, f, g, h] = b;
        Tag { name: [a, b, c, d], index: u32::from_le_bytes([e, f, g, h]) }
    }
}

impl std::fmt::Display for Tag {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = String::from_utf8_lossy(&self.name);
        let name = name.trim_end_matches('\0');
        if self.index == 0 {
            write!(f, "`{name}`")
        } else {
            write!(f, "`{name}` #{}", self.index)
        }
    }
}

/// One entry of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry {
    /// The section's tag.
    pub tag: Tag,
    /// Offset from the start of the file.
    pub offset: u64,
    /// Length in bytes.
    pub len: u64,
    /// blake3 of its bytes.
    pub checksum: [u8; 32],
}

/// Writes a sectioned artifact: `write_sections` is handed a [`SectionSink`] and adds
/// every section in order. The file is written atomically ([`artifact::write_atomic_file`]):
/// placeholders for the header and the table first, then the sections streamed through
/// their checksums (never held whole in memory), then the header and the table.
pub fn save(
    path: &Path,
    kind: ArtifactKind,
    version: u32,
    fingerprint: &Fingerprint,
    sections: usize,
    write_sections: &mut dyn FnMut(&mut SectionSink) -> std::io::Result<()>,
) -> std::io::Result<()> {
    artifact::write_atomic_file(path, &mut |file| {
        let table_end = (HEADER_LEN + 8 + ENTRY_LEN * sections) as u64;
        file.write_all(&vec![0u8; table_end as usize])?;
        let mut sink = SectionSink {
            out: std::io::BufWriter::with_capacity(1 << 20, &mut *file),
            pos: table_end,
            entries: Vec::with_capacity(sections),
        };
        write_sections(&mut sink)?;
        let SectionSink { out, pos, entries } = sink;
        let file = out.into_inner().map_err(|e| e.into_error())?;
        if entries.len() != sections {
            return Err(std::io::Error::other(format!(
                "internal error: {} sections announced, {} written",
                sections,
                entries.len()
            )));
        }
        let mut table = Vec::with_capacity(8 + ENTRY_LEN * sections);
        table.extend_from_slice(&(sections as u64).to_le_bytes());
        for e in &entries {
            table.extend_from_slice(&e.tag.to_bytes());
            table.extend_from_slice(&e.offset.to_le_bytes());
            table.extend_from_slice(&e.len.to_le_bytes());
            table.extend_from_slice(&e.checksum);
        }
        let header = artifact::encode_header(
            kind,
            version,
            fingerprint,
            pos - HEADER_LEN as u64,
            blake3::hash(&table).as_bytes(),
        );
        file.seek(SeekFrom::Start(0))?;
        file.write_all(&header)?;
        file.write_all(&table)?;
        Ok(())
    })
}

/// Where a writer puts its sections, one after the other.
pub struct SectionSink<'a> {
    out: std::io::BufWriter<&'a mut File>,
    pos: u64,
    entries: Vec<Entry>,
}

impl SectionSink<'_> {
    /// Adds a section whose bytes `write` produces (streamed; its length and checksum are
    /// taken as it goes).
    pub fn section(
        &mut self,
        tag: Tag,
        write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let pad = (ALIGN - self.pos % ALIGN) % ALIGN;
        self.out.write_all([0u8; ALIGN as usize].get(..pad as usize).unwrap_or_default())?;
        self.pos += pad;
        let mut w = Hashing { out: &mut self.out, hasher: blake3::Hasher::new(), len: 0 };
        write(&mut w)?;
        let (len, checksum) = (w.len, *w.hasher.finalize().as_bytes());
        self.entries.push(Entry { tag, offset: self.pos, len, checksum });
        self.pos += len;
        Ok(())
    }

    /// Adds a section of these bytes.
    pub fn bytes(&mut self, tag: Tag, bytes: &[u8]) -> std::io::Result<()> {
        self.section(tag, |w| w.write_all(bytes))
    }

    /// Adds a bincode section ([`crate::codec`]).
    pub fn bincode<T: serde::Serialize>(&mut self, tag: Tag, value: &T) -> std::io::Result<()> {
        self.bytes(tag, &crate::codec::encode(value))
    }
}

/// A writer that counts and hashes what passes through it.
struct Hashing<'a, W: Write> {
    out: &'a mut W,
    hasher: blake3::Hasher,
    len: u64,
}

impl<W: Write> Write for Hashing<'_, W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.out.write(buf)?;
        let done = buf.get(..n).unwrap_or_default();
        self.hasher.update(done);
        self.len += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Writes values as a little-endian array in 64 kB pieces (for [`SectionSink::section`]).
pub fn write_le<T: Copy, const N: usize>(
    w: &mut dyn Write,
    values: impl IntoIterator<Item = T>,
    to_le: impl Fn(T) -> [u8; N],
) -> std::io::Result<()> {
    let mut buf = Vec::with_capacity(1 << 16);
    for v in values {
        buf.extend_from_slice(&to_le(v));
        if buf.len() >= (1 << 16) - N {
            w.write_all(&buf)?;
            buf.clear();
        }
    }
    w.write_all(&buf)
}

/// The bytes of the file: a memory map, or (for a file that cannot be mapped, such as an
/// empty one) the bytes read.
enum Bytes {
    Map(memmap2::Mmap),
    Read(Vec<u8>),
}

impl std::ops::Deref for Bytes {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            Bytes::Map(m) => m,
            Bytes::Read(v) => v,
        }
    }
}

/// A sectioned artifact opened for reading: its header and table checked, its sections
/// verified on first use.
pub struct SectionedFile {
    path: PathBuf,
    kind: ArtifactKind,
    bytes: Bytes,
    header: Header,
    entries: Vec<Entry>,
    verified: Vec<OnceLock<bool>>,
}

impl SectionedFile {
    /// Maps `path` and checks its header (kind `kind`, format version `version`), its
    /// length, its table and the padding between its sections.
    ///
    /// Many readers may map one file at once; writers never change a file in place (they
    /// rename a new one over it), so a mapped file never changes under its reader.
    pub fn open(path: &Path, kind: ArtifactKind, version: u32) -> Result<SectionedFile, ArtifactError> {
        let io = |source| ArtifactError::Io { path: path.to_path_buf(), source };
        let file = File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        let bytes = if len == 0 {
            Bytes::Read(Vec::new())
        } else {
            // SAFETY: the map is read-only and artifacts are replaced by rename, never
            // written in place (see above); a file truncated under a reader by another
            // program is outside what any reader can defend against.
            Bytes::Map(unsafe { memmap2::Mmap::map(&file) }.map_err(io)?)
        };
        let header = decode_header(path, &bytes)?;
        Self::check(path, kind, version, bytes, header)
    }

    /// A sectioned artifact from bytes in memory (for tests and tools).
    pub fn from_bytes(
        path: &Path,
        kind: ArtifactKind,
        version: u32,
        bytes: Vec<u8>,
    ) -> Result<SectionedFile, ArtifactError> {
        let header = decode_header(path, &bytes)?;
        Self::check(path, kind, version, Bytes::Read(bytes), header)
    }

    fn check(
        path: &Path,
        kind: ArtifactKind,
        version: u32,
        bytes: Bytes,
        header: Header,
    ) -> Result<SectionedFile, ArtifactError> {
        let path_buf = || path.to_path_buf();
        artifact::check_header(path, &header, kind, version, (bytes.len() - HEADER_LEN) as u64)?;
        let damaged = || ArtifactError::PayloadDamaged { path: path_buf(), kind };
        let count = bytes
            .get(HEADER_LEN..HEADER_LEN + 8)
            .and_then(|b| b.try_into().ok())
            .map(u64::from_le_bytes)
            .ok_or_else(damaged)?;
        let table_len = usize::try_from(count)
            .ok()
            .and_then(|n| n.checked_mul(ENTRY_LEN))
            .and_then(|n| n.checked_add(8))
            .ok_or_else(damaged)?;
        let table = bytes.get(HEADER_LEN..HEADER_LEN.saturating_add(table_len)).ok_or_else(damaged)?;
        if blake3::hash(table).as_bytes() != &header.payload_checksum {
            return Err(damaged());
        }
        let mut entries = Vec::with_capacity(count as usize);
        let mut pos = (HEADER_LEN + table_len) as u64;
        for raw in table.get(8..).unwrap_or_default().chunks_exact(ENTRY_LEN) {
            let field = |a: usize, b: usize| raw.get(a..b).unwrap_or_default();
            let u64_at = |a: usize| field(a, a + 8).try_into().map(u64::from_le_bytes).unwrap_or(u64::MAX);
            let tag = Tag::from_bytes(field(0, 8).try_into().unwrap_or_default());
            let (offset, len) = (u64_at(8), u64_at(16));
            let checksum: [u8; 32] = field(24, 56).try_into().unwrap_or_default();
            // Sections follow one another at the next multiple of ALIGN, with zero bytes
            // between them (checked here: the padding has no checksum of its own).
            // The padding after the table is checked here, that after a section with it.
            let start = pos.div_ceil(ALIGN) * ALIGN;
            let end = start.checked_add(len).ok_or_else(damaged)?;
            if offset != start || end > bytes.len() as u64 {
                return Err(damaged());
            }
            if entries.is_empty() {
                let pad = bytes.get(pos as usize..start as usize).ok_or_else(damaged)?;
                if pad.iter().any(|&b| b != 0) {
                    return Err(damaged());
                }
            }
            entries.push(Entry { tag, offset, len, checksum });
            pos = end;
        }
        if pos != bytes.len() as u64 {
            return Err(damaged());
        }
        let verified = entries.iter().map(|_| OnceLock::new()).collect();
        Ok(SectionedFile { path: path.to_path_buf(), kind, bytes, header, entries, verified })
    }

    /// The header.
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// The table.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the file has a section `tag` (an optional section's presence; nothing is
    /// verified).
    pub fn has(&self, tag: Tag) -> bool {
        self.entries.iter().any(|e| e.tag == tag)
    }

    /// The bytes of section `tag`, its checksum verified (on the first call only).
    pub fn section(&self, tag: Tag) -> Result<&[u8], ArtifactError> {
        let i = self.entries.iter().position(|e| e.tag == tag).ok_or_else(|| ArtifactError::Invalid {
            path: self.path.clone(),
            kind: self.kind,
            reason: format!("no {tag} section"),
        })?;
        self.section_at(i)
    }

    /// The bytes of the section at table position `i`, verified on first use.
    pub fn section_at(&self, i: usize) -> Result<&[u8], ArtifactError> {
        let (Some(e), Some(ok)) = (self.entries.get(i), self.verified.get(i)) else {
            return Err(self.invalid(format!("no section {i}")));
        };
        let end = (e.offset + e.len) as usize;
        let bytes = self.bytes.get(e.offset as usize..end).unwrap_or_default();
        // The padding up to the next section (open checked that the sections tile the file).
        let next = self.entries.get(i + 1).map_or(end, |n| n.offset as usize);
        let padding = self.bytes.get(end..next).unwrap_or_default();
        let check = || hash(bytes).as_bytes() == &e.checksum && padding.iter().all(|&b| b == 0);
        if *ok.get_or_init(check) {
            Ok(bytes)
        } else {
            Err(ArtifactError::SectionDamaged { path: self.path.clone(), kind: self.kind, section: e.tag.to_string() })
        }
    }

    /// Decodes section `tag` as bincode.
    pub fn decode<T: serde::de::DeserializeOwned>(&self, tag: Tag) -> Result<T, ArtifactError> {
        let bytes = self.section(tag)?;
        crate::codec::decode(bytes).map_err(|e| ArtifactError::Decode {
            path: self.path.clone(),
            kind: self.kind,
            reason: format!("section {tag}: {e}"),
        })
    }

    /// An [`ArtifactError::Invalid`] about this file.
    pub fn invalid(&self, reason: String) -> ArtifactError {
        ArtifactError::Invalid { path: self.path.clone(), kind: self.kind, reason }
    }

    /// Section `tag` as `n` little-endian values of `N` bytes each (an error naming the
    /// section if it holds another number of bytes).
    pub fn array<T, const N: usize>(
        &self,
        tag: Tag,
        n: usize,
        from_le: impl Fn([u8; N]) -> T,
    ) -> Result<Vec<T>, ArtifactError> {
        let bytes = self.section(tag)?;
        if Some(bytes.len()) != n.checked_mul(N) {
            return Err(self.invalid(format!("section {tag} holds {} bytes, not {n} values of {N} bytes", bytes.len())));
        }
        Ok(le_values(bytes, from_le))
    }
}

/// Sections from this size on are hashed on all cores (blake3's tree hash gives the same
/// checksum either way): a plan's load verifies some 100 MB of a 100k-primitive graph.
const PARALLEL_HASH_BYTES: usize = 1 << 20;

/// blake3 of `bytes`.
fn hash(bytes: &[u8]) -> blake3::Hash {
    if bytes.len() >= PARALLEL_HASH_BYTES {
        blake3::Hasher::new().update_rayon(bytes).finalize()
    } else {
        blake3::hash(bytes)
    }
}

/// Little-endian values of `N` bytes each (a trailing partial value is ignored).
/// (`from_le` is a generic, not a function pointer, so that it is inlined into the loop:
/// loading a 100k-primitive graph's steps and edges converts some 17M values.)
pub fn le_values<T, const N: usize>(bytes: &[u8], from_le: impl Fn([u8; N]) -> T) -> Vec<T> {
    bytes.chunks_exact(N).map(|c| from_le(c.try_into().unwrap_or([0; N]))).collect()
}

/// Little-endian u32s.
pub fn le_u32s(bytes: &[u8]) -> Vec<u32> {
    le_values(bytes, u32::from_le_bytes)
}

/// Little-endian f32s.
pub fn le_f32s(bytes: &[u8]) -> Vec<f32> {
    le_values(bytes, f32::from_le_bytes)
}

/// Little-endian f64s.
pub fn le_f64s(bytes: &[u8]) -> Vec<f64> {
    le_values(bytes, f64::from_le_bytes)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    const A: Tag = Tag::one(*b"aaaa");
    const B: Tag = Tag::nth(*b"bbbb", 7);

    fn sample(dir: &Path) -> Vec<u8> {
        let p = dir.join("s.mpsgraph");
        save(&p, ArtifactKind::Graph, 9, &Fingerprint([3; 32]), 2, &mut |s| {
            s.bytes(A, b"first section")?;
            s.section(B, |w| write_le(w, [1.5f64, -2.0, 7.25], f64::to_le_bytes))
        })
        .unwrap();
        std::fs::read(&p).unwrap()
    }

    fn open(bytes: &[u8]) -> Result<SectionedFile, ArtifactError> {
        SectionedFile::from_bytes(Path::new("s.mpsgraph"), ArtifactKind::Graph, 9, bytes.to_vec())
    }

    /// Opens and reads every section: what a reader that needs them all does.
    fn read_all(bytes: &[u8]) -> Result<(), ArtifactError> {
        let f = open(bytes)?;
        f.section(A)?;
        f.array(B, 3, f64::from_le_bytes)?;
        Ok(())
    }

    #[test]
    fn sections_round_trip_aligned() {
        let dir = tempfile::tempdir().unwrap();
        let b = sample(dir.path());
        let f = SectionedFile::open(&dir.path().join("s.mpsgraph"), ArtifactKind::Graph, 9).unwrap();
        assert_eq!(f.section(A).unwrap(), b"first section");
        assert_eq!(f.array(B, 3, f64::from_le_bytes).unwrap(), [1.5, -2.0, 7.25]);
        assert!(f.entries().iter().all(|e| e.offset % ALIGN == 0));
        assert_eq!(f.header().producer, artifact::producer());
        assert!(f.section(Tag::one(*b"none")).unwrap_err().to_string().contains("no `none` section"));
        assert!(f.array(B, 4, f64::from_le_bytes).is_err());
        assert_eq!(b.len() as u64, HEADER_LEN as u64 + f.header().payload_len);
    }

    #[test]
    fn every_truncation_and_bit_flip_is_caught_by_a_reader_of_every_section() {
        let dir = tempfile::tempdir().unwrap();
        let b = sample(dir.path());
        crate::artifact::tests::assert_all_damage_refused(&b, |d| read_all(d).is_err());
    }

    #[test]
    fn a_flip_in_one_section_is_caught_at_that_section_only() {
        let dir = tempfile::tempdir().unwrap();
        let b = sample(dir.path());
        let f = open(&b).unwrap();
        let (ea, eb) = (f.entries()[0], f.entries()[1]);
        for byte in ea.offset..ea.offset + ea.len {
            let mut d = b.clone();
            d[byte as usize] ^= 0x10;
            let f = open(&d).unwrap();
            assert!(f.section(B).is_ok(), "section B is intact");
            let e = f.section(A).unwrap_err().to_string();
            assert!(e.contains("the `aaaa` section is damaged"), "{e}");
        }
        for byte in eb.offset..eb.offset + eb.len {
            let mut d = b.clone();
            d[byte as usize] ^= 0x01;
            let f = open(&d).unwrap();
            assert!(f.section(A).is_ok());
            assert!(f.section(B).unwrap_err().to_string().contains("the `bbbb` #7 section is damaged"));
        }
    }
}
