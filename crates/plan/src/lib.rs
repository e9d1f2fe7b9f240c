//! plan: the primitive sequence along a route (paper §4.1). Built in issue 6.
#![deny(missing_docs)]
