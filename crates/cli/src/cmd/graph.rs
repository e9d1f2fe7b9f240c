//! `mps graph`: primitive library → motion graph.

use crate::cmd::Output;
use crate::failure::{bad, Result};
use clap::Args;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// `mps graph`.
#[derive(Args, Debug)]
pub struct GraphArgs {
    /// The primitive library (.mpslib).
    pub library: PathBuf,
    /// The graph to write (.mpsgraph).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Runs `mps graph`.
pub fn run(a: &GraphArgs, _out: &Output) -> Result<()> {
    Err(bad(format!("{}: graph building is being written", a.library.display())))
}

/// The payload summary of a graph for `mps inspect`.
pub fn summary(_path: &Path) -> Result<Value> {
    Ok(Value::Object(Default::default()))
}
