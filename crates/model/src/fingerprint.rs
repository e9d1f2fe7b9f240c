//! Fingerprints: blake3 digests of exactly what determines an artifact.
//!
//! Like cargo's fingerprints, they cover contents and parameters, never file paths or
//! modification times: the same inputs give the same fingerprint on any machine, in any
//! folder.

use std::fmt;

/// A 32-byte blake3 digest.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Fingerprint(pub [u8; 32]);

impl Fingerprint {
    /// Lower-case hexadecimal, 64 characters.
    pub fn to_hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The first 16 hex characters, for file names and messages.
    pub fn short(&self) -> String {
        self.to_hex()[..16].to_string()
    }
}

impl fmt::Debug for Fingerprint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Fingerprint({})", self.short())
    }
}

impl fmt::Display for Fingerprint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_hex())
    }
}

/// Builds a fingerprint from labelled parts. Each part is written as its label, its
/// length and its bytes, so that no two different sequences of parts hash alike.
pub struct FingerprintBuilder(blake3::Hasher);

impl Default for FingerprintBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl FingerprintBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        FingerprintBuilder(blake3::Hasher::new())
    }

    /// Adds a labelled byte string.
    pub fn bytes(&mut self, label: &str, data: &[u8]) -> &mut Self {
        for part in [label.as_bytes(), data] {
            self.0.update(&(part.len() as u64).to_le_bytes());
            self.0.update(part);
        }
        self
    }

    /// Adds a labelled string.
    pub fn str(&mut self, label: &str, s: &str) -> &mut Self {
        self.bytes(label, s.as_bytes())
    }

    /// Adds a labelled number (its exact bits).
    pub fn f64(&mut self, label: &str, x: f64) -> &mut Self {
        self.bytes(label, &x.to_bits().to_le_bytes())
    }

    /// Adds a labelled integer.
    pub fn u64(&mut self, label: &str, x: u64) -> &mut Self {
        self.bytes(label, &x.to_le_bytes())
    }

    /// Adds another fingerprint.
    pub fn fingerprint(&mut self, label: &str, f: &Fingerprint) -> &mut Self {
        self.bytes(label, &f.0)
    }

    /// The digest.
    pub fn finish(&self) -> Fingerprint {
        Fingerprint(*self.0.finalize().as_bytes())
    }
}

/// The fingerprint of a byte string alone.
pub fn of_bytes(data: &[u8]) -> Fingerprint {
    Fingerprint(*blake3::hash(data).as_bytes())
}
