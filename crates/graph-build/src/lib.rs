//! graph-build: the motion graph over primitives (paper §3.2). Built in issue 5.
#![deny(missing_docs)]
