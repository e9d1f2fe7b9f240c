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
    /// Cut clips into motion primitives (paper §3.1) and write a primitive library.
    Extract(ExtractArgs),
    /// Build the motion graph over a library's primitives (paper §3.2).
    Graph(crate::cmd::graph::GraphArgs),
    /// Find the primitive sequence that walks a route (paper §4.1) and write a plan.
    Plan(crate::cmd::plan::PlanArgs),
    /// Join a plan's primitives onto its route (paper §4.2) and write BVH, GLB or SVG.
    Assemble(crate::cmd::assemble::AssembleArgs),
    /// All stages at once: clips + route → motion, reusing cached artifacts by fingerprint.
    Run(Box<crate::cmd::run::RunArgs>),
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

/// `mps extract`.
#[derive(Args, Debug)]
pub struct ExtractArgs {
    /// Clips (.bvh, .gltf, .glb) or folders searched recursively for them.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The library to write (.mpslib).
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub knobs: ExtractKnobs,
}

/// The extract flags (shared with `mps run`).
#[derive(Args, Debug, Clone)]
pub struct ExtractKnobs {
    /// Metres per input unit, or `auto` (from the standing height).
    #[arg(long, value_parser = parse_scale, default_value = "auto")]
    pub scale: Scale,
    /// Up axis of the inputs: auto, y or z.
    #[arg(long, default_value = "auto", value_parser = ["auto", "y", "z"])]
    pub up: String,
    /// Frame rate of the library; clips are resampled (slerp) to it.
    #[arg(long, default_value_t = mps_extract::Config::default().canon.fps)]
    pub fps: f64,
    /// Drop this many leading frames of every clip (default: detect a synthetic T-pose frame).
    #[arg(long)]
    pub skip_frames: Option<usize>,
    /// Principal components to keep (paper's q); overrides --variance.
    #[arg(long)]
    pub components: Option<usize>,
    /// Keep the fewest components explaining this fraction of the pose variance.
    #[arg(long, default_value_t = 0.9)]
    pub variance: f64,
    /// Shortest primitive in frames at the library's rate (paper's T_min).
    #[arg(long, default_value_t = mps_extract::Config::default().t_min)]
    pub tmin: usize,
    /// Fitting-error threshold, relative to each clip's RMS pose-component norm.
    #[arg(long, default_value_t = mps_extract::Config::default().threshold)]
    pub threshold: f64,
    /// SVD backend: nalgebra (pure Rust) or lapack (needs a build with --features lapack).
    #[arg(long, default_value = "nalgebra", value_parser = ["nalgebra", "lapack"])]
    pub svd: String,
    /// The left and right foot joints, `LEFT,RIGHT` (default: found by name).
    #[arg(long)]
    pub feet: Option<String>,
}

/// Splits `LEFT,RIGHT` foot names.
pub fn parse_feet(s: &str) -> Result<(String, String), String> {
    match s.split_once(',') {
        Some((l, r)) if !l.trim().is_empty() && !r.trim().is_empty() => {
            Ok((l.trim().to_string(), r.trim().to_string()))
        }
        _ => Err(format!("--feet: expected LEFT,RIGHT joint names, got {s:?}")),
    }
}
