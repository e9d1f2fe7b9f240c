//! assemble: joining a plan onto its route (paper §4.2). Built in issue 7.
#![deny(missing_docs)]
