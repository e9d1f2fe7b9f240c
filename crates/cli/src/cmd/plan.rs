//! `mps plan`: motion graph + route → plan.

use crate::cmd::Output;
use crate::failure::{bad, Failure, Result};
use clap::{ArgGroup, Args, ValueEnum};
use mps_model::formats::graph::GraphFile;
use mps_model::formats::plan::PlanFile;
use mps_model::route::Route;
use mps_plan::batch::Shard;
use mps_plan::{Config, PlanError, Search, Start};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `mps plan`.
#[derive(Args, Debug)]
#[command(group(ArgGroup::new("routes_input").required(true).args(["route", "routes"])))]
pub struct PlanArgs {
    /// The motion graph (.mpsgraph).
    pub graph: PathBuf,
    /// The route: line:…, circle:…, sine:…, polyline:… or a JSON file.
    #[arg(long)]
    pub route: Option<String>,
    /// Many routes: a file of lines `NAME ROUTE` (`#` comments); writes OUTPUT/NAME.mpsplan.
    #[arg(long)]
    pub routes: Option<PathBuf>,
    /// The plan to write (.mpsplan); with --routes, the folder for the plans.
    #[arg(short, long)]
    pub output: PathBuf,
    /// With --routes: only the route lines whose index (0-based) is K modulo N.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// With --routes: plan this many routes at once (default: one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
    #[command(flatten)]
    pub knobs: PlanKnobs,
    #[command(flatten)]
    pub preset: crate::args::Preset,
}

/// `--search`: the planner's search.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchArg {
    /// Weighted A*: cost ≤ (1 + ε) × optimal.
    Bounded,
    /// Exact A* (`astar` is its old name).
    #[value(alias = "astar")]
    Optimal,
    /// The paper's adapted Dijkstra.
    Paper,
}

impl From<SearchArg> for Search {
    fn from(s: SearchArg) -> Self {
        match s {
            SearchArg::Bounded => Search::Bounded,
            SearchArg::Optimal => Search::Optimal,
            SearchArg::Paper => Search::Paper,
        }
    }
}

/// The planner flags (shared with `mps run`).
#[derive(Args, Debug, Clone)]
pub struct PlanKnobs {
    /// The search: bounded (A* with the heuristic weighted by 1 + ε: cost ≤ (1 + ε) × optimal), optimal (exact A*; `astar` is the old name) or paper (the paper's adapted Dijkstra).
    #[arg(long, value_enum, default_value = "bounded")]
    pub search: SearchArg,
    /// The bounded search's ε: its plan costs at most (1 + ε) × the optimal plan's.
    #[arg(long, default_value_t = Config::default().epsilon)]
    pub epsilon: f64,
    /// The first primitive: a graph vertex number, or auto.
    #[arg(long, default_value = "auto")]
    pub start: String,
    /// How close to the route's end the motion must end, metres.
    #[arg(long, default_value_t = Config::default().end_tolerance_m)]
    pub end_tolerance: f64,
    /// Fitness scale: radians of yaw forced on a primitive per factor e of probability.
    #[arg(long, default_value_t = Config::default().fitness_scale_rad)]
    pub fitness_scale: f64,
    /// A*'s route-position resolution, metres.
    #[arg(long, default_value_t = Config::default().position_step_m)]
    pub position_step: f64,
    /// Most search states to expand before giving up (exit 1).
    #[arg(long, default_value_t = Config::default().max_expansions)]
    pub max_expansions: u64,
    /// Only clips with this label (labels: the words of the clip's file name, or `mps
    /// extract --labels`; `mps inspect GRAPH` lists them).
    #[arg(long, value_name = "LABEL")]
    pub style: Option<String>,
    /// The motion's mean speed, m/s (a cost on each primitive's measured speed; exit 1
    /// naming the range if the clips cannot do it).
    #[arg(long, value_name = "M_PER_S")]
    pub speed: Option<f64>,
    /// Cost per metre per unit of |ln(primitive speed / target)| (with --speed or segments).
    #[arg(long, default_value_t = Config::default().control.speed_per_m)]
    pub speed_cost: f64,
    /// Cost per metre placed in a route segment of another style.
    #[arg(long, default_value_t = Config::default().control.off_style_per_m)]
    pub off_style_cost: f64,
    /// Metres either side of a segment boundary where the style may change freely.
    #[arg(long, default_value_t = Config::default().control.style_window_m)]
    pub style_window: f64,
    /// Receding horizon: on a large graph the bounded search plans a route longer than
    /// two horizons in overlapping windows of this many metres (shorter where a window's
    /// search passes 100k states), keeping the first 90 % of each (no whole-route cost
    /// bound then); 0 searches the whole route at once.
    #[arg(long, value_name = "METRES", default_value_t = Config::default().horizon_m)]
    pub horizon: f64,
}

/// The planner configuration from the flags.
pub fn config(a: &PlanKnobs) -> Result<Config> {
    let start = match a.start.as_str() {
        "auto" => Start::Auto,
        s => Start::Vertex(
            s.parse().map_err(|_| bad(format!("--start: expected a vertex number or `auto`, got {s:?}")))?,
        ),
    };
    Ok(Config {
        search: a.search.into(),
        start,
        end_tolerance_m: a.end_tolerance,
        fitness_scale_rad: a.fitness_scale,
        epsilon: a.epsilon,
        position_step_m: a.position_step,
        max_expansions: a.max_expansions,
        style: a.style.as_deref().map(|s| s.trim().to_lowercase()),
        speed_m_per_s: a.speed,
        control: mps_plan::control::Weights {
            off_style_per_m: a.off_style_cost,
            style_window_m: a.style_window,
            speed_per_m: a.speed_cost,
        },
        cost_basis: mps_plan::view::CostBasis::PerMetre,
        horizon_m: a.horizon,
    })
}

/// The failure of planning `route` (given as `route_arg`) on `graph`: bad parameters and
/// unknown styles exit 2 naming the file at fault (the route file for a segment's style,
/// else the graph), no plan and unreachable speeds exit 1.
pub fn plan_failure(e: PlanError, graph: &Path, route_arg: &str, route: &Route) -> Failure {
    use mps_plan::control::ControlError;
    match e {
        PlanError::Config(m) => bad(m),
        PlanError::Control(c @ ControlError::UnknownStyle { .. }) => {
            let segment = matches!(&c, ControlError::UnknownStyle { origin, .. } if origin.starts_with("route"));
            bad(format!("{}: {c}", if segment { route_arg.to_string() } else { graph.display().to_string() }))
        }
        PlanError::Control(c @ ControlError::TooManyStyles { .. }) => bad(format!("{route_arg}: {c}")),
        PlanError::Control(c) => Failure::NoResult(format!("{}: {c}", graph.display())),
        PlanError::NoPlan(why) => {
            Failure::NoResult(format!("{}: no plan for route {}: {why}", graph.display(), super::short_spec(route)))
        }
    }
}

/// Runs `mps plan`.
pub fn run(a: &PlanArgs, out: &Output) -> Result<()> {
    let cfg = a.preset.apply(config(&a.knobs)?);
    if let Some(file) = &a.routes {
        return super::plan_batch::run(a, file, cfg, out);
    }
    if a.shard.is_some() || a.jobs.is_some() {
        return Err(bad("--shard and --jobs go with --routes FILE (many routes), not --route"));
    }
    let spec = a.route.as_deref().ok_or_else(|| bad("give --route ROUTE or --routes FILE"))?;
    let route = Route::parse(spec).map_err(|e| bad(format!("--route: {e}")))?;
    let (header, graph) = GraphFile::load_for_plan(&a.graph, mps_plan::straight_rows(&route, &cfg)).map_err(bad)?;
    let t0 = Instant::now();
    let bar = crate::progress::Bar::new(out.quiet || out.json);
    let planned = mps_plan::plan_with(&graph, &header.fingerprint, &route, &cfg, &bar)
        .map_err(|e| plan_failure(e, &a.graph, spec, &route))?;
    let secs = t0.elapsed().as_secs_f64();
    let p = &planned.plan;
    p.save(&a.output, &planned.fingerprint).map_err(|e| bad(format!("{}: cannot write: {e}", a.output.display())))?;
    let mut summary = plan_json(p);
    if let Some(o) = summary.as_object_mut() {
        o.insert("output".into(), json!(a.output.display().to_string()));
        o.insert("search_time_s".into(), json!(secs));
        o.insert("fingerprint".into(), json!(planned.fingerprint.to_hex()));
    }
    let speed = p.mean_speed_m_per_s().map_or("n/a".into(), |v| format!("{v:.2} m/s"));
    let human = format!(
        "{}: {} primitives, {} frames, mean speed {speed}, cost {:.3} (transition {:.3}, fitness {:.3}), {}, {} search{}: {} states in {:.3} s",
        a.output.display(),
        p.steps.len(),
        p.frames,
        p.cost,
        p.cost_transition,
        p.cost_fitness,
        clip_use(p),
        p.search,
        search_bound(p).map_or(String::new(), |w| format!(" (cost ≤ {w} × optimal)")),
        p.expanded,
        secs
    );
    let done = out.emit(&summary, &human);
    // The process ends here: the kernel takes the graph's memory back at exit faster than
    // freeing its arrays one by one (about 10 ms of a 100k-primitive graph's 0.3 s plan).
    std::mem::forget(graph);
    done
}

pub(crate) fn plan_json(p: &PlanFile) -> Value {
    json!({
        "primitives": p.steps.len(),
        "frames": p.frames,
        "cost": p.cost,
        "cost_transition": p.cost_transition,
        "cost_fitness": p.cost_fitness,
        "search": p.search,
        "search_bound": search_bound(p),
        "expanded": p.expanded,
        "route": p.route,
        "route_length_m": p.route_length_m,
        "end_s_m": p.end_s_m,
        "graph_fingerprint": mps_model::fingerprint::Fingerprint(p.graph_fingerprint).to_hex(),
        "natural_share": p.natural_share(),
        "clip_switches": p.clip_switches(),
        "clips_used": p.clips_used(),
        "mean_speed_m_per_s": p.mean_speed_m_per_s(),
    })
}

/// The factor w of the plan's recorded cost bound (cost ≤ w × the optimal search's), if
/// its search has one (parameter `bound`; plans made before it have none).
pub fn search_bound(p: &PlanFile) -> Option<f64> {
    p.params.iter().find(|(k, _)| k == "bound").and_then(|(_, v)| v.parse().ok())
}

/// How the plan uses its clips, for the human summaries: `natural 83.3% (30/36), 4 clip
/// switches, 3 clips`.
pub fn clip_use(p: &PlanFile) -> String {
    let share = match p.natural_share() {
        Some(f) => format!("{:.1}%", 100.0 * f),
        None => "n/a".into(),
    };
    let (switches, clips) = (p.clip_switches(), p.clips_used());
    format!(
        "natural {share} ({}/{}), {switches} clip switch{}, {clips} clip{}",
        p.natural_transitions(),
        p.transitions(),
        if switches == 1 { "" } else { "es" },
        if clips == 1 { "" } else { "s" }
    )
}

/// Each step for `mps inspect`: vertex, clip name, frames, route position, whether it
/// continues the previous step's clip in order, and its two costs.
fn steps_json(p: &PlanFile) -> Value {
    let steps = p.steps.iter().enumerate().map(|(i, s)| {
        json!({
            "vertex": s.vertex,
            "clip": p.clips[s.clip as usize],
            "frames": [s.start, s.end],
            "s_m": s.s_m,
            "natural": p.is_natural(i),
            "cost_transition": s.cost_transition,
            "cost_fitness": s.cost_fitness,
        })
    });
    Value::Array(steps.collect())
}

/// The payload summary of a plan for `mps inspect`: the JSON, and what the human form
/// shows (the same without the per-step records, the natural share as a percentage).
pub fn summary(path: &Path) -> Result<(Value, Value)> {
    let (_, p) = PlanFile::load(path).map_err(bad)?;
    let mut v = plan_json(&p);
    if let Some(o) = v.as_object_mut() {
        o.insert("vertices".into(), json!(p.steps.iter().map(|s| s.vertex).collect::<Vec<_>>()));
        o.insert("params".into(), p.params.iter().map(|(k, v)| (k.clone(), Value::String(v.clone()))).collect());
    }
    let mut human = v.clone();
    if let Some(o) = human.as_object_mut() {
        let share = p.natural_share().map_or("n/a".into(), |f| format!("{:.1}%", 100.0 * f));
        let text = format!("{share} ({} of {} transitions)", p.natural_transitions(), p.transitions());
        o.insert("natural_share".into(), Value::String(text));
    }
    if let Some(o) = v.as_object_mut() {
        o.insert("steps".into(), steps_json(&p));
    }
    Ok((v, human))
}
