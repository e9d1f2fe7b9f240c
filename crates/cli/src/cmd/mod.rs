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

    /// Warns when a GLB output holds a motion far enough from the origin that its 32-bit
    /// positions step by more than a millimetre (at 10⁵ m a GLB's foot skate read 0.11 m/s
    /// where the BVH's, in full precision, read 0.04).
    pub fn warn_if_glb_imprecise(&self, clip: &mps_model::Clip, kinds: &[assemble::OutKind]) {
        if !kinds.iter().any(|k| matches!(k, assemble::OutKind::Glb | assemble::OutKind::Html)) {
            return;
        }
        let far = (0..clip.frames())
            .map(|f| clip.root_translation(f))
            .map(|t| t.x.abs().max(t.y.abs()).max(t.z.abs()))
            .fold(0.0, f64::max);
        // A 32-bit float's spacing in [2ᵏ, 2ᵏ⁺¹) is 2ᵏ⁻²³.
        let step_mm = if far >= 1.0 { 2f64.powi(far.log2().floor() as i32 - 23) * 1000.0 } else { 0.0 };
        if step_mm > 1.0 {
            self.warn(&format!(
                "the motion lies up to {far:.0} m from the origin, where a GLB's 32-bit positions step by \
                 {step_mm:.1} mm (the feet visibly slide); draw the route nearer the origin, or use the BVH output"
            ));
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
