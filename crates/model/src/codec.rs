//! The one module that knows bincode.
//!
//! Artifact payloads are bincode 2 (serde mode, standard configuration: little-endian,
//! variable-length integers) over plain file-format types. bincode is no longer
//! maintained; keeping it behind these two functions makes a later switch (postcard, say)
//! a change of this file alone. Decoding is bounded: a length field claiming more than the
//! payload holds fails at the end of the input instead of allocating (serde pre-allocates
//! at most about a megabyte per collection, whatever the claimed length; strings are
//! bounded by a decode limit proportional to the payload, see [`decode`]).
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use serde::{de::DeserializeOwned, Serialize};

/// A payload that does not decode as the expected type.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CodecError(String);

/// Encodes a value.
// The writer's side: no file input reaches this panic (see below).
#[allow(clippy::panic)]
pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    // Encoding plain data into a Vec cannot fail for the types we use (no maps with
    // non-serializable keys, no custom errors); an error here is a bug in a format type.
    bincode::serde::encode_to_vec(value, bincode::config::standard())
        .unwrap_or_else(|e| panic!("encoding an artifact payload failed: {e}"))
}

/// Decodes a value from exactly these bytes (trailing bytes are an error).
///
/// bincode allocates a string or byte buffer at the length the input claims before it
/// reads the bytes, up to the configured limit: with a fixed limit of 2⁴⁰ a 166-byte
/// payload claiming a 1 GB string allocated 1 GB (found by `fuzz_readers`). The limit
/// counts what each decoded value occupies in memory (a one-byte varint `u64` counts 8),
/// so a whole payload never claims more than 8 bytes per byte. The limit therefore
/// follows the payload: the smallest of a ladder of limits (a const parameter in
/// bincode 2, hence the ladder) that is at least 8 times the payload plus 1 MiB.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CodecError> {
    let need = (bytes.len() as u64).saturating_mul(8).saturating_add(1 << 20);
    match need {
        n if n <= 1 << 21 => decode_within::<T, { 1 << 21 }>(bytes),
        n if n <= 1 << 24 => decode_within::<T, { 1 << 24 }>(bytes),
        n if n <= 1 << 27 => decode_within::<T, { 1 << 27 }>(bytes),
        n if n <= 1 << 30 => decode_within::<T, { 1 << 30 }>(bytes),
        n if n <= 1 << 33 => decode_within::<T, { 1 << 33 }>(bytes),
        n if n <= 1 << 36 => decode_within::<T, { 1 << 36 }>(bytes),
        _ => decode_within::<T, { 1 << 40 }>(bytes),
    }
}

/// [`decode`] with bincode's allocation limit set to `LIMIT` bytes.
fn decode_within<T: DeserializeOwned, const LIMIT: usize>(bytes: &[u8]) -> Result<T, CodecError> {
    let config = bincode::config::standard().with_limit::<LIMIT>();
    let (value, used) = bincode::serde::decode_from_slice(bytes, config).map_err(|e| CodecError(e.to_string()))?;
    if used != bytes.len() {
        return Err(CodecError(format!("{} bytes left over after the payload", bytes.len() - used)));
    }
    Ok(value)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Sample {
        a: u32,
        b: Vec<f64>,
        c: String,
    }

    #[test]
    fn round_trip_and_damage() {
        let s = Sample { a: 7, b: vec![1.5, -2.0], c: "x".into() };
        let bytes = encode(&s);
        assert_eq!(decode::<Sample>(&bytes).unwrap(), s);
        assert!(decode::<Sample>(&bytes[..bytes.len() - 1]).is_err());
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(decode::<Sample>(&longer).is_err());
        // A vector claiming 2^60 elements must fail, not allocate.
        let huge = [7u8, 0xff, 0, 0, 0, 0, 0, 0, 0, 0x10];
        assert!(decode::<Sample>(&huge).is_err());
        // A string claiming 2^39 bytes must fail, not allocate them (regression: this
        // aborted on a failed 512 GB allocation).
        let mut long_string = vec![7u8, 0, 0xfd];
        long_string.extend_from_slice(&(1u64 << 39).to_le_bytes());
        long_string.extend_from_slice(b"abc");
        assert!(decode::<Sample>(&long_string).is_err());
    }
}
