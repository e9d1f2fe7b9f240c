//! extract: canonical clips and motion primitives (paper §3.1). Built in issue 4.
#![deny(missing_docs)]
