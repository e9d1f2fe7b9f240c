//! One module per subcommand; [`run`] dispatches.

pub mod assemble;
mod assemble_batch;
mod convert;
mod eval;
pub mod extract;
pub mod graph;
mod inspect;
pub mod plan;
mod plan_batch;
pub mod run;

use crate::args::{Cli, Command};
use crate::failure::Result;
use std::io::Write;

/// Runs the chosen subcommand.
pub fn run(cli: Cli) -> Result<()> {
    let out = Output { quiet: cli.quiet, json: cli.json };
    match cli.command {
        Command::Convert(a) => convert::run(&a, &out),
        Command::Extract(a) => extract::run(&a, &out),
        Command::Graph(a) => graph::run(&a, &out),
        Command::Plan(a) => plan::run(&a, &out),
        Command::Assemble(a) => assemble::run(&a, &out),
        Command::Run(a) => run::run(&a, &out),
        Command::Eval(a) => eval::run(&a, &out),
        Command::Inspect(a) => inspect::run(&a, &out),
    }
}

/// How a command should print.
pub struct Output {
    /// Only errors.
    pub quiet: bool,
    /// One JSON object on stdout.
    pub json: bool,
}

impl Output {
    /// Prints `warning: MESSAGE` on stderr, unless quiet.
    pub fn warn(&self, message: &str) {
        if !self.quiet {
            eprintln!("warning: {message}");
        }
    }

    /// Warns when a library's skeleton has no feet (none found by name, no `--feet`): its
    /// motion is made without foot locking or contact phases.
    pub fn warn_if_footless(&self, body: &mps_model::formats::skeleton::BodyFile) {
        if body.feet.is_none() {
            self.warn(
                "no foot joints found by name (Foot, Toe, Ankle, …) in the clips' skeleton: foot \
                 locking and contact costs are off; give them with --feet LEFT,RIGHT",
            );
        }
    }

    /// Warns when `--up` forces an axis that the first clip's body contradicts (it stands
    /// clearly taller along the other one): its motion would be made lying down.
    pub fn warn_if_up_contradicts(&self, files: &[std::path::PathBuf], up: mps_model::units::Up) {
        use mps_model::units::{is_z_up, Up};
        let Some(first) = files.first().filter(|_| up != Up::Auto) else {
            return;
        };
        let Ok(clip) = mps_io::read_clip(first) else {
            return;
        };
        let forced_z = up == Up::Z;
        if is_z_up(&clip, Up::Auto) != forced_z {
            let (forced, looks) = if forced_z { ("z", "y") } else { ("y", "z") };
            self.warn(&format!(
                "--up {forced}, but {}'s body stands along {looks}: the motion will lie on its side (--up auto detects it)",
                first.display()
            ));
        }
    }

    /// Prints the JSON object (when `--json`), else the human text (unless quiet).
    pub fn emit(&self, json: &serde_json::Value, human: &str) -> Result<()> {
        let mut out = std::io::stdout().lock();
        if self.json {
            writeln!(out, "{json}")?;
        } else if !self.quiet {
            write!(out, "{human}")?;
            if !human.ends_with('\n') {
                writeln!(out)?;
            }
        }
        Ok(())
    }
}

/// A route's spec for a line of text: in full up to 60 characters, else its start and
/// its length (a route drawn as points is thousands of characters).
pub(crate) fn short_spec(route: &mps_model::route::Route) -> String {
    let spec = route.spec();
    match spec.char_indices().nth(48) {
        Some((cut, _)) if spec.chars().count() > 60 => format!("{}… ({:.2} m)", &spec[..cut], route.length_m()),
        _ => spec.to_string(),
    }
}
