//! The command line: every subcommand and flag, with a one-line help each (docs/CLI.md#commands).

use clap::{Args, Parser, Subcommand, ValueEnum};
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
    /// Measure a motion's quality: speed, route fit, foot skating, jumps (docs/CLI.md#metrics).
    Eval(EvalArgs),
    /// Show an artifact's header and a summary of its payload (also BVH/glTF clips).
    Inspect(InspectArgs),
}

pub use mps_model::units::Scale;

/// Parses `auto` or a positive number.
pub fn parse_scale(s: &str) -> Result<Scale, String> {
    s.parse()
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
    /// Up axis of the input: auto, y or z. A GLB is written y up (glTF's convention), a
    /// z-up input turned; a BVH keeps the input's axes.
    #[arg(long, value_enum, default_value = "auto")]
    pub up: UpArg,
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
    /// Up axis of the motion: auto, y or z (a z-up motion is turned to y up, with a note).
    #[arg(long, value_enum, default_value = "auto")]
    pub up: UpArg,
    /// Resample the motion to this frame rate before measuring (as extract does), so that a
    /// source clip's per-frame figures compare with a synthesized motion's.
    #[arg(long)]
    pub fps: Option<f64>,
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
    #[command(flatten)]
    pub preset: Preset,
}

/// The `--paper` switch of extract, graph, plan, assemble and run.
#[derive(Args, Debug, Clone, Copy, Default)]
pub struct Preset {
    /// The paper as written: segmentation threshold 0.35 (the paper's primitive length), every pair scored exactly, every successor kept, no pruning, no-precedent 0.5, loops of any length, −lg P transition costs, the paper's search, no sway, no foot lock. It overrides those flags (docs/DECISIONS.md, "The paper preset").
    #[arg(long)]
    pub paper: bool,
}

/// A stage configuration that has the paper preset (each stage crate's `paper_preset`).
pub trait PaperPreset: Sized {
    /// The configuration with the paper's items set.
    fn paper_preset(self) -> Self;
}

macro_rules! paper_preset {
    ($($config:ty),*) => {$(
        impl PaperPreset for $config {
            fn paper_preset(self) -> Self {
                <$config>::paper_preset(self)
            }
        }
    )*};
}
paper_preset!(mps_extract::Config, mps_graph_build::Config, mps_plan::Config, mps_assemble::Config);

impl Preset {
    /// A stage configuration under the preset: the paper's items set with `--paper`,
    /// unchanged without.
    pub fn apply<C: PaperPreset>(self, c: C) -> C {
        if self.paper {
            c.paper_preset()
        } else {
            c
        }
    }
}

/// The extract flags (shared with `mps run`).
#[derive(Args, Debug, Clone)]
pub struct ExtractKnobs {
    /// Metres per input unit, or `auto` (from the standing height).
    #[arg(long, value_parser = parse_scale, default_value = "auto")]
    pub scale: Scale,
    /// Up axis of the inputs: auto, y or z.
    #[arg(long, value_enum, default_value = "auto")]
    pub up: UpArg,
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
    #[arg(long, value_enum, default_value = "nalgebra")]
    pub svd: SvdArg,
    /// The left and right foot joints, `LEFT,RIGHT` (default: found by name).
    #[arg(long)]
    pub feet: Option<String>,
    /// Clip labels, a TSV file of `CLIP<TAB>label,label` lines (default: the words of each
    /// file name, split on `_`, `-` and digits, `dataset` dropped; see docs/DECISIONS.md).
    #[arg(long, value_name = "FILE")]
    pub labels: Option<std::path::PathBuf>,
}

/// `--up`: the inputs' up axis.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpArg {
    /// Found from the first frame's pose.
    Auto,
    /// +Y is up.
    Y,
    /// +Z is up.
    Z,
}

impl From<UpArg> for mps_extract::Up {
    fn from(u: UpArg) -> Self {
        match u {
            UpArg::Auto => mps_extract::Up::Auto,
            UpArg::Y => mps_extract::Up::Y,
            UpArg::Z => mps_extract::Up::Z,
        }
    }
}

/// `--svd`: the SVD backend.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum SvdArg {
    /// Pure Rust (nalgebra).
    Nalgebra,
    /// LAPACK through ndarray-linalg (a build with `--features lapack`).
    Lapack,
}

impl From<SvdArg> for mps_extract::Backend {
    fn from(s: SvdArg) -> Self {
        match s {
            SvdArg::Nalgebra => mps_extract::Backend::Nalgebra,
            SvdArg::Lapack => mps_extract::Backend::Lapack,
        }
    }
}

/// Reads a labels TSV (`mps extract --labels`) for the clips named `clips` (file stems);
/// errors name the file and line, a line naming no input clip included.
pub fn read_labels(path: &std::path::Path, clips: &[String]) -> Result<Vec<(String, Vec<String>)>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: cannot read the labels file: {e}", path.display()))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        format!("{}: the labels file is not UTF-8 text (byte {})", path.display(), e.utf8_error().valid_up_to())
    })?;
    let lines = mps_model::labels::parse_labels_tsv(&text)
        .map_err(|e| format!("{}:{}: {}", path.display(), e.line, e.message))?;
    if let Some(l) = lines.iter().find(|l| !clips.contains(&l.clip)) {
        return Err(format!(
            "{}:{}: no input clip is named {:?} (names are file stems)",
            path.display(),
            l.line,
            l.clip
        ));
    }
    Ok(lines.into_iter().map(|l| (l.clip, l.labels)).collect())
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

#[cfg(test)]
mod tests {
    use super::*;
    use mps_graph_build::{config::ALL_SUCCESSORS, CostModel, Prune, Search};

    fn run_args(extra: &[&str]) -> crate::cmd::run::RunArgs {
        let mut argv = vec!["mps", "run", "clips", "--route", "line:length=3", "-o", "x.bvh"];
        argv.extend_from_slice(extra);
        match Cli::try_parse_from(argv).unwrap_or_else(|e| panic!("{e}")).command {
            Command::Run(a) => *a,
            other => panic!("{other:?}"),
        }
    }

    /// `--paper` sets every item of the paper as written, in every stage, and nothing
    /// the paper leaves open.
    #[test]
    fn the_paper_preset_sets_every_item() {
        let a = run_args(&["--paper", "--top-k", "5", "--prune", "scc", "--search", "astar", "--tmin", "7"]);
        let extract = a.preset.apply(crate::cmd::extract::config(&a.extract, &[]).unwrap());
        let graph = a.preset.apply(crate::cmd::graph::config(&a.graph).unwrap());
        let plan = a.preset.apply(crate::cmd::plan::config(&a.plan).unwrap());
        let assemble = a.preset.apply(a.assemble.config());
        assert_eq!(extract.threshold, mps_extract::PAPER_THRESHOLD);
        assert_eq!(plan.cost_basis, mps_plan::view::CostBasis::PerPrimitive);
        assert_eq!(extract.t_min, 7, "T_min is left open by the paper: the flag stays");
        assert_eq!(graph.search, Search::Exact);
        assert_eq!(graph.top_k, ALL_SUCCESSORS);
        assert_eq!(graph.prune, Prune::None);
        assert_eq!(graph.no_precedent, 0.5);
        assert_eq!(graph.min_loop_s, 0.0);
        assert_eq!(graph.costs, CostModel::Paper);
        assert_eq!(graph.sigma_t, mps_graph_build::config::DEFAULT_SIGMA_T);
        assert!(graph.validate().is_ok());
        assert_eq!(plan.search, mps_plan::Search::Paper);
        assert!(!assemble.sway && !assemble.foot_lock && !assemble.finish && assemble.paper_smoothing);
        assert_eq!(assemble.smooth_frames, mps_assemble::Config::default().smooth_frames);

        let plain = run_args(&[]);
        assert_eq!(
            plain.preset.apply(crate::cmd::graph::config(&plain.graph).unwrap()),
            mps_graph_build::Config::default()
        );
        assert_eq!(plain.preset.apply(crate::cmd::plan::config(&plain.plan).unwrap()), mps_plan::Config::default());
        assert_eq!(
            plain.preset.apply(crate::cmd::extract::config(&plain.extract, &[]).unwrap()),
            mps_extract::Config::default()
        );
        assert_eq!(plain.preset.apply(plain.assemble.config()), mps_assemble::Config::default());
    }

    #[test]
    fn every_stage_takes_the_preset() {
        for argv in [
            vec!["mps", "extract", "a.bvh", "-o", "l", "--paper"],
            vec!["mps", "graph", "l", "-o", "g", "--paper"],
            vec!["mps", "plan", "g", "--route", "line:length=3", "-o", "p", "--paper"],
            vec!["mps", "assemble", "p", "--graph", "g", "-o", "x.bvh", "--paper"],
        ] {
            Cli::try_parse_from(&argv).unwrap_or_else(|e| panic!("{argv:?}: {e}"));
        }
    }
}
