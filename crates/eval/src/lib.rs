//! eval: motion quality metrics (SPEC §5).
#![deny(missing_docs)]
