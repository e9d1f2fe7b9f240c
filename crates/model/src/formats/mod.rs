//! The artifact payload types: plain serde structs that exist only for the file format.
//!
//! These are a compatibility boundary (STYLE.md): they are converted to and from the
//! working types, never the working types dumped as they are, and a change to any of them
//! bumps that kind's format version in the same change. No serde attribute that bincode
//! cannot honour (`skip_serializing_if`, `flatten`, `untagged`, internal tagging) appears
//! here. The previous versions' types are frozen in [`compat`].

pub mod clips;
pub mod compat;
pub mod graph;
pub mod library;
pub mod plan;
pub mod skeleton;
