//! BVH and glTF I/O.
#![deny(missing_docs)]
