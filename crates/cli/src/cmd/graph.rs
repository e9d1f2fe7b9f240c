//! `mps graph`: primitive library → motion graph (paper §3.2).

use crate::cmd::Output;
use crate::failure::{bad, Result};
use crate::progress::Bar;
use clap::{Args, ValueEnum};
use mps_graph_build::{Config, CostModel, GraphError, GraphStats, JointWeights, JunctionCosts, Prune, Search};
use mps_model::fingerprint::Fingerprint;
use mps_model::formats::graph::GraphFile;
use mps_model::formats::library::LibraryFile;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `mps graph`.
#[derive(Args, Debug)]
pub struct GraphArgs {
    /// The primitive library (.mpslib).
    pub library: PathBuf,
    /// The graph to write (.mpsgraph).
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub knobs: GraphKnobs,
    #[command(flatten)]
    pub preset: crate::args::Preset,
}

/// The graph-build flags (shared with `mps run`).
#[derive(Args, Debug, Clone)]
pub struct GraphKnobs {
    /// Window L, frames: a primitive's last L frames are compared with the L before a successor [default: ⅓ s, 10 at 30 fps].
    #[arg(long, value_name = "FRAMES")]
    pub window: Option<usize>,
    /// α: weight of root position against heading in the trajectory similarity, in [0, 1].
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub alpha: f64,
    /// β: weight of the trajectory similarity against the pose similarity, in [0, 1].
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub beta: f64,
    /// Pose weight per joint: uniform, length (the bone length the joint moves) or NAME=W,... (others 0).
    #[arg(long, default_value = "length")]
    pub joint_weights: String,
    /// σ_t: trajectory similarity exp(−d_t/σ_t²), d_t the aligned mean of α·metres² + (1−α)·radians².
    #[arg(long, default_value_t = mps_graph_build::config::DEFAULT_SIGMA_T, allow_hyphen_values = true)]
    pub sigma_t: f64,
    /// σ_p, radians: pose similarity exp(−d_p/σ_p²), d_p the weighted mean squared joint angle.
    #[arg(long, default_value_t = mps_graph_build::config::DEFAULT_SIGMA_P, allow_hyphen_values = true)]
    pub sigma_p: f64,
    /// Successors kept per vertex, besides its natural successor in the clip.
    #[arg(long, default_value_t = 20)]
    pub top_k: usize,
    /// Nearest-neighbour candidates scored exactly per kept successor.
    #[arg(long, default_value_t = 4)]
    pub candidates: usize,
    /// Score all pairs exactly instead of searching nearest neighbours (quadratic: small libraries).
    #[arg(long)]
    pub exact: bool,
    /// Connectivity to a primitive that starts its clip (it has no precedent), before normalisation.
    #[arg(long, default_value_t = mps_graph_build::config::DEFAULT_NO_PRECEDENT, allow_hyphen_values = true)]
    pub no_precedent: f64,
    /// Shortest loop back within one clip, seconds (0 allows any, self-loops included).
    #[arg(long, default_value_t = mps_graph_build::config::DEFAULT_MIN_LOOP_S, allow_hyphen_values = true)]
    pub min_loop: f64,
    /// Dead-end pruning: connect joins every other component to the largest strongly connected one by each vertex's best edge out and in, then keeps it; scc keeps the largest strongly connected component as found; none keeps all.
    #[arg(long, value_enum, default_value = "connect")]
    pub prune: PruneArg,
    /// Transition costs: junction prices each jump by how visible its junction is (natural continuations free); paper is −lg of the normalised similarity.
    #[arg(long, value_enum, default_value = "junction")]
    pub costs: CostsArg,
    /// Junction costs: what any jump costs (decimal-log units, like the fitness).
    #[arg(long, default_value_t = mps_graph_build::JunctionCosts::default().jump, allow_hyphen_values = true)]
    pub jump_cost: f64,
    /// Junction costs: weight of the junction distance (pose, velocity, contacts; 1 = the library's median pair).
    #[arg(long, default_value_t = mps_graph_build::JunctionCosts::default().junction, allow_hyphen_values = true)]
    pub junction_cost: f64,
    /// Junction costs: added to a jump between clips of different styles (the style is a word of the clip's name).
    #[arg(long, default_value_t = mps_graph_build::JunctionCosts::default().style, allow_hyphen_values = true)]
    pub style_cost: f64,
}

/// The graph-build configuration from the flags.
pub fn config(a: &GraphKnobs) -> Result<Config> {
    let joint_weights = JointWeights::parse(&a.joint_weights).map_err(|e| bad(format!("--joint-weights: {e}")))?;
    Ok(Config {
        window: a.window,
        alpha: a.alpha,
        beta: a.beta,
        joint_weights,
        sigma_t: a.sigma_t,
        sigma_p: a.sigma_p,
        top_k: a.top_k,
        search: if a.exact { Search::Exact } else { Search::Nearest { per_k: a.candidates } },
        prune: match a.prune {
            PruneArg::None => Prune::None,
            PruneArg::Scc => Prune::Scc,
            PruneArg::Connect => Prune::Connect,
        },
        costs: match a.costs {
            CostsArg::Paper => CostModel::Paper,
            CostsArg::Junction => {
                CostModel::Junction(JunctionCosts { jump: a.jump_cost, junction: a.junction_cost, style: a.style_cost })
            }
        },
        no_precedent: a.no_precedent,
        min_loop_s: a.min_loop,
    })
}

/// `--prune`: what dead-end pruning keeps.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum PruneArg {
    /// Join the other components to the largest strongly connected one, then keep it.
    Connect,
    /// Keep the largest strongly connected component as found.
    Scc,
    /// Keep every vertex.
    None,
}

/// `--costs`: the transition cost model.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum CostsArg {
    /// Each jump priced by how visible its junction is.
    Junction,
    /// −lg of the normalised similarity (the paper's).
    Paper,
}

/// Runs `mps graph`.
pub fn run(a: &GraphArgs, out: &Output) -> Result<()> {
    let started = Instant::now();
    let cfg = a.preset.apply(config(&a.knobs)?);
    cfg.validate().map_err(bad)?;
    let (header, library) = LibraryFile::load(&a.library).map_err(bad)?;
    let bar = Bar::new(out.quiet || out.json);
    let mut built = mps_graph_build::build(library, &header.fingerprint, &cfg, &bar).map_err(|e| match e {
        GraphError::Config(m) => bad(m),
        other => bad(format!("{}: {other}", a.library.display())),
    })?;
    built.graph.straight = mps_plan::straight_table(&built.graph);
    built.graph.ladder = mps_plan::ratio_ladder(&built.graph);
    built
        .graph
        .save(&a.output, &built.fingerprint)
        .map_err(|e| bad(format!("{}: cannot write: {e}", a.output.display())))?;
    let seconds = started.elapsed().as_secs_f64();
    let s = GraphStats::of(&built.graph);
    let mut summary = stats_json(&s, &built.graph);
    if let Some(obj) = summary.as_object_mut() {
        obj.insert("output".into(), json!(a.output.display().to_string()));
        obj.insert("fingerprint".into(), json!(built.fingerprint.to_hex()));
        obj.insert("seconds".into(), json!(seconds));
    }
    let human = format!(
        "{}: {} vertices, {} edges ({} cross-clip), kept {:.1}% of {} primitives, {:.2} s",
        a.output.display(),
        s.vertices,
        s.edges,
        s.cross_clip_edges,
        100.0 * s.scc_kept_fraction,
        s.primitives_before,
        seconds
    );
    out.emit(&summary, &human)
}

/// The figures of a graph as JSON.
pub fn stats_json(s: &GraphStats, g: &GraphFile) -> Value {
    let dropped: Vec<Value> =
        g.pruning.dropped_by_clip.iter().map(|(clip, n)| json!({"clip": clip, "dropped": n})).collect();
    let params: serde_json::Map<String, Value> =
        g.params.iter().map(|(k, v)| (k.clone(), Value::String(v.clone()))).collect();
    json!({
        "vertices": s.vertices,
        "edges": s.edges,
        "cross_clip_edges": s.cross_clip_edges,
        "self_loops": s.self_loops,
        "primitives_before": s.primitives_before,
        "scc_kept_fraction": s.scc_kept_fraction,
        "mean_out_degree": s.mean_out_degree,
        "min_out_degree": s.out_degree_range.0,
        "max_out_degree": s.out_degree_range.1,
        "natural_successors": s.with_natural,
        "natural_is_top_fraction": s.natural_is_top_fraction,
        "clips": s.clips,
        "frames": s.frames,
        "fps": g.body.fps,
        "library_fingerprint": Fingerprint(g.library_fingerprint).to_hex(),
        "dropped_by_clip": dropped,
        "clips_without_cross_clip_edges": s.clips_without_cross_edges,
        "params": params,
    })
}

/// The payload summary of a graph for `mps inspect`.
pub fn summary(path: &Path) -> Result<Value> {
    let (_, g) = GraphFile::load_with(path, mps_model::formats::graph::Frames::None).map_err(bad)?;
    let mut v = stats_json(&GraphStats::of(&g), &g);
    if let Some(o) = v.as_object_mut() {
        o.insert("labels".into(), super::inspect::label_counts(&g.clips));
        let clips = g.clips.iter().map(|c| json!({"name": c.name, "labels": c.labels}));
        o.insert("clip_labels".into(), Value::Array(clips.collect()));
        // The stored straight-route heuristic, if any (graphs written before it have none).
        let straight = g.straight.as_ref().map(|t| {
            let m = &t.meta;
            json!({"levels": m.levels, "step_m": m.step_m, "length_m": m.levels as f64 * m.step_m,
                   "fitness_scale_rad": m.fitness_scale_rad, "lambda_per_m": m.lambda,
                   "this_build": m.code == mps_model::build::code_id()})
        });
        o.insert("straight_table".into(), straight.unwrap_or(Value::Null));
        // The stored cost-per-metre ladder, if any.
        let ladder = g.ladder.as_ref().map(|l| {
            let m = &l.meta;
            json!({"kappas_per_m": m.kappas, "lambdas_per_m": m.lambdas, "fitness_scale_rad": m.fitness_scale_rad,
                   "this_build": m.code == mps_model::build::code_id()})
        });
        o.insert("ratio_ladder".into(), ladder.unwrap_or(Value::Null));
    }
    Ok(v)
}
