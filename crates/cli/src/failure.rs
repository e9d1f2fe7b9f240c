//! How a command fails: the exit code and the one-line message.

use std::fmt::Display;

/// A command's failure.
#[derive(Debug)]
pub enum Failure {
    /// Bad input or usage: exit 2.
    BadInput(String),
    /// Ran correctly, found no result (e.g. no plan reaches the route's end): exit 1.
    NoResult(String),
    /// stdout was closed by the reader (`mps inspect x | head`): not a failure.
    BrokenPipe,
}

/// Shorthand for a command's result.
pub type Result<T> = std::result::Result<T, Failure>;

/// Turns any displayable error into a bad-input failure.
pub fn bad<E: Display>(e: E) -> Failure {
    Failure::BadInput(e.to_string())
}

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Failure {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            Failure::BrokenPipe
        } else {
            Failure::BadInput(e.to_string())
        }
    }
}
