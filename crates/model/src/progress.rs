//! Progress reporting without printing: library code calls a [`Progress`], the command
//! line decides whether that draws a bar.

/// Receives progress from long-running library code.
pub trait Progress: Sync {
    /// A new phase of `total` steps begins (e.g. "clips", 12).
    fn start(&self, _phase: &str, _total: u64) {}
    /// `n` more steps of the current phase are done.
    fn advance(&self, _n: u64) {}
    /// The current phase is over.
    fn finish(&self) {}
}

/// A [`Progress`] that ignores everything.
pub struct Silent;

impl Progress for Silent {}
