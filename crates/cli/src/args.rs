//! The command line: every subcommand and flag, with a one-line help each (SPEC §3).

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Motion path synthesis: cut motion capture into primitives, build a motion graph, and
/// synthesize new motion that walks a route.
#[derive(Parser, Debug)]
#[command(name = "mps", version, about, propagate_version = true)]
pub struct Cli {
    /// Print nothing but errors.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Print one JSON object on stdout instead of a human summary.
    #[arg(long, global = true)]
    pub json: bool,
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Re-export one clip in another format (BVH ↔ GLB), same skeleton and frames.
    Convert(ConvertArgs),
    /// Measure a motion's quality: speed, route fit, foot skating, jumps (SPEC §5).
    Eval(EvalArgs),
    /// Show an artifact's header and a summary of its payload (also BVH/glTF clips).
    Inspect(InspectArgs),
}

/// A length unit: `auto` (detected from the standing height) or metres per file unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// Detect from the skeleton's standing height.
    Auto,
    /// This many metres per file unit.
    MetresPerUnit(f64),
}

/// Parses `auto` or a positive number.
pub fn parse_scale(s: &str) -> Result<Scale, String> {
    if s.eq_ignore_ascii_case("auto") {
        return Ok(Scale::Auto);
    }
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(Scale::MetresPerUnit(x)),
        _ => Err(format!("expected `auto` or a positive number of metres per unit, got {s:?}")),
    }
}

/// `mps convert`.
#[derive(Args, Debug)]
pub struct ConvertArgs {
    /// The clip to convert (.bvh, .gltf or .glb).
    pub input: PathBuf,
    /// The output file (.bvh or .glb).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Metres per input unit (or `auto`); given, a BVH output is written in metres.
    #[arg(long, value_parser = parse_scale)]
    pub scale: Option<Scale>,
}

/// `mps eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// The motion to measure (.bvh, .gltf or .glb).
    pub motion: PathBuf,
    /// A route to measure against (line:…, circle:…, sine:…, polyline:… or a JSON file).
    #[arg(long)]
    pub route: Option<String>,
    /// Metres per file unit, or `auto` to detect it from the standing height.
    #[arg(long, value_parser = parse_scale, default_value = "auto")]
    pub scale: Scale,
    /// The left and right foot joints, `LEFT,RIGHT` (default: found by name).
    #[arg(long)]
    pub feet: Option<String>,
}

/// `mps inspect`.
#[derive(Args, Debug)]
pub struct InspectArgs {
    /// An artifact (.mpslib, .mpsgraph, .mpsplan) or a clip (.bvh, .gltf, .glb).
    pub file: PathBuf,
}
