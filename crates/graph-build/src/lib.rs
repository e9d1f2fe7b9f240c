//! graph-build: the motion graph over a library's primitives (paper §3.2).
//!
//! Each primitive is a vertex. The edge i → j carries the paper's transition probability
//! P(MP_j | MP_i): the similarity of the last L frames of MP_i (its *out-window*) to the
//! L frames that precede MP_j in its own clip (its *in-window*),
//!
//! ```text
//! sim = β·sim_t + (1 − β)·sim_p
//! sim_t = exp(−d_t / σ_t²)   d_t = min over R_y, T of (1/L) Σ_t α|R p_it + T − p_kt|² + (1 − α) Δheading²
//! sim_p = exp(−d_p / σ_p²)   d_p = (1/L) Σ_t Σ_j ω_j θ_j(t)²
//! ```
//!
//! with the root trajectory aligned in closed form (the optimal rotation about the
//! vertical axis and ground translation, [`similarity`]) and θ_j the geodesic angle
//! between the two rotations of joint j. A primitive that starts its clip has no
//! precedent and gets the paper's 0.5. The natural successor (the next primitive of the
//! same clip) has an in-window equal to the out-window, hence similarity 1.
//!
//! Beyond the paper (docs/DECISIONS.md), the graph is sparse and has no dead ends:
//!
//! 1. [`windows`]: the windows and the frames they read.
//! 2. [`search`]: for each vertex, candidates from a kd-tree over compact window
//!    descriptors ([`descriptor`]: root motion in the window's own frame and the pose,
//!    PCA-reduced to 8 dimensions), ranked by the exact similarity; the best `top_k` are
//!    kept, plus the natural successor. `Search::Exact` compares all pairs instead (for
//!    small libraries and for checking the search). Nothing quadratic is ever stored.
//! 3. [`prune`]: the largest strongly connected component is kept, vertices are
//!    renumbered, rows are normalised to sum 1.
//!
//! The result is a self-contained [`GraphFile`]: it carries the library's clips, its
//! skeleton and feet, and records the library's fingerprint. Its own fingerprint covers
//! the library's fingerprint, every parameter and the format version ([`fingerprint`]).
//! The build is deterministic: rows are computed in parallel but collected in order, and
//! every sort breaks ties by index.
//!
//! # Definitions
//!
//! - **Windows** ([`windows::Window`]): the out-window of vertex i is frames
//!   `max(0, end − L)..end` of its clip (reaching back before the primitive's start when
//!   it is shorter than L); the in-window of vertex j is frames `max(0, start − L)..start`
//!   (as many as exist; none when j starts its clip, and then P = 0.5 as in the paper).
//!   Two windows of different lengths are compared on their last `min` frames.
//! - **Root trajectory**: the hips' ground position (x, z), continuous heading and
//!   height from the library's per-frame `GroundFrame`; the optimal rotation about y and
//!   ground translation are found in closed form (2-D Procrustes with the heading vectors
//!   as extra weighted points), see [`similarity`].
//! - **Pose**: the hips' tilt (world rotation with the heading removed) and the local
//!   rotation of every joint below the hips, compared by geodesic angle, weighted by
//!   [`JointWeights`] (default: the bone length each joint moves), normalised to sum 1.
//! - **Rows**: the `top_k` best successors by similarity (ties to the lower index), plus
//!   the natural successor; a jump back within the same clip that replays less than
//!   `min_loop_s` (1 s, about a gait cycle) is no candidate, self-loops included, because
//!   the planner used quarter-step self-loops to cover distance (a planted foot dragged
//!   through six repeats of one stance primitive: foot skate 0.19 m/s on the paper
//!   library's sine against 0.046 without them); after
//!   pruning each row is normalised to sum 1. Similarities below 10⁻¹² are no edge.
//!
//! # Defaults, and how they were chosen
//!
//! Measured with `examples/distances.rs` over every (out-window, in-window) pair of the
//! 35 Bandai Namco walks and runs (633 primitives, 598 with an in-window, 30 fps, L = 10,
//! α = 0.5, natural successors left out):
//!
//! | quantile over all pairs | 1 % | 10 % | 25 % | 50 % | 75 % | 90 % | 99 % |
//! | --- | --- | --- | --- | --- | --- | --- | --- |
//! | √d_t | 0.018 | 0.033 | 0.046 | 0.064 | 0.086 | 0.114 | 0.222 |
//! | √d_p (rad) | 0.141 | 0.255 | 0.307 | 0.366 | 0.434 | 0.497 | 0.657 |
//! | sim_t (σ_t = 0.1) | 0.007 | 0.27 | 0.48 | 0.67 | 0.81 | 0.89 | 0.97 |
//! | sim_p (σ_p = 0.25) | 0.001 | 0.02 | 0.05 | 0.12 | 0.22 | 0.35 | 0.73 |
//! | sim (β = 0.5) | 0.011 | 0.18 | 0.29 | 0.40 | 0.49 | 0.58 | 0.81 |
//! | a row's best (natural left out) | 0.40 | 0.75 | 0.89 | 0.94 | 0.97 | 0.98 | 0.99 |
//! | a row's 5th best | 0.25 | 0.57 | 0.71 | 0.81 | 0.89 | 0.95 | 0.99 |
//! | a row's 20th best | 0.13 | 0.47 | 0.58 | 0.67 | 0.73 | 0.79 | 0.82 |
//!
//! On the 13 CMU clips (142 primitives, more varied motion) the same defaults give sim
//! quantiles 0.02 / 0.06 / 0.14 / 0.28 / 0.45 / 0.62 / 0.84 and a 20th best of 0.52 at
//! the median.
//!
//! - σ_p = 0.25 rad: a weighted RMS joint difference of 8° (the closest 1 % of pairs,
//!   e.g. the same gait phase in another style) scores 0.73, 15° (a poor match) 0.35, and
//!   21° (the median pair, typically the other foot forward) 0.12, so the pose term
//!   separates good, poor and wrong transitions instead of saturating at either end
//!   (σ_p = 0.2 put the median at 0.035 and the best 10 % below 0.2).
//! - σ_t = 0.1: d_t mixes m² and rad² (α = 0.5 weighs them alike: 10 cm of aligned
//!   position error counts as 0.1 rad, 6°, of heading). A straight window against one
//!   turning at 90°/s differs by √d_t ≈ 0.1 and scores e⁻¹ = 0.37; a 30 % change of
//!   walking speed (√d_t ≈ 0.03) scores 0.9. Most walking windows are compatible in
//!   trajectory, so sim_t's median sits at 0.67 and its tail marks turns, runs and
//!   starts.
//! - β = 0.5: trajectory and pose count alike, as the paper writes the sum.
//! - L = ⅓ s (10 frames at 30 fps, about one primitive's length): with L = 5 the
//!   trajectory term hardly discriminates (sim_t median 0.87), with L = 20 the window
//!   reaches two primitives back and the median sim falls to 0.25.
//! - `top_k` = 20: the kept edges then span about 0.6–0.95 before normalisation,
//!   well above the median pair, and a 20th best rarely falls below the paper's 0.5 for
//!   clip starts. With 4 × 20 nearest-neighbour candidates the search keeps 99.6 % of the
//!   exact top-20 edges on the Bandai library.
//!
//! //! # What pruning drops, and why
//!
//! The paper's 0.5 for a successor without precedent is a middling similarity on this
//! scale, so it enters a row only when the row's real candidates are poor; of the clip
//! starts, the lowest-indexed k are the ones offered (ties go to the lower index). Clip
//! starts that no row offers and clips that nothing else resembles have no way in and
//! are pruned: on the Bandai library the first primitive of 14 later clips and the one
//! short dataset-2 run (11 primitives), 96.1 % surviving; `--top-k 40` keeps all.
//!
//! # Scale
//!
//! Time and memory grow linearly: no pair table is ever built, each row keeps k + 1
//! entries, and the work per row is one kd-tree query and about `per_k·k` window
//! comparisons, many of them cut short by the bound of [`similarity::bounded_similarity`].
//! The measured growth (time and peak memory from 1k to 100k primitives, synthetic and
//! tiled real-clip libraries) is in docs/BENCHMARKS.md.
//!
//! # Example
//!
//! ```no_run
//! use mps_graph_build::{build, Config};
//! use mps_model::formats::library::LibraryFile;
//! let (header, library) = LibraryFile::load(std::path::Path::new("walks.mpslib")).unwrap();
//! let built = build(library, &header.fingerprint, &Config::default(), &mps_model::progress::Silent).unwrap();
//! println!("{} vertices, {} edges", built.graph.vertices.len(), built.graph.targets.len());
//! built.graph.save(std::path::Path::new("walks.mpsgraph"), &built.fingerprint).unwrap();
//! ```
#![deny(missing_docs)]

pub mod config;
pub mod cost;
pub mod descriptor;
pub mod prune;
pub mod search;
pub mod similarity;
pub mod stats;
#[cfg(test)]
mod testlib;
pub mod weights;
pub mod windows;

pub use config::{Config, JointWeights, Prune, Search};
pub use cost::{CostModel, JunctionCosts};
pub use stats::GraphStats;

use mps_model::fingerprint::{Fingerprint, FingerprintBuilder};
use mps_model::formats::graph::{self, GraphFile, PruningFile, VertexFile, VertexSteps, NO_VERTEX};
use mps_model::formats::library::LibraryFile;
use mps_model::progress::Progress;

/// Why a graph could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// A bad parameter (the message names the flag).
    #[error("{0}")]
    Config(String),
    /// A library without primitives.
    #[error("the library has no primitives: re-extract it from clips long enough to cut (at least T_min frames)")]
    Empty,
    /// The library does not suit the parameters (e.g. an unknown joint name).
    #[error("{0}")]
    Library(String),
    /// Pruning left nothing.
    #[error("no vertex survives pruning: none of the {primitives} primitives lies on a cycle of the graph; raise --top-k or use --prune none")]
    NothingSurvives {
        /// Primitives in the library.
        primitives: usize,
    },
}

/// A built graph and its artifact fingerprint.
#[derive(Debug, Clone, PartialEq)]
pub struct Built {
    /// The graph.
    pub graph: GraphFile,
    /// Its fingerprint.
    pub fingerprint: Fingerprint,
}

/// The graph parameters as (name, value) text, as resolved for this library: they go
/// into the graph file and its fingerprint.
pub fn params(cfg: &Config, fps: f64) -> Vec<(String, String)> {
    let kv = |k: &str, v: String| (k.to_string(), v);
    let search = match cfg.search {
        Search::Nearest { per_k } => {
            format!(
                "nearest, {per_k} candidates per successor, descriptor: {} frames reduced to {} dimensions",
                descriptor::SAMPLES,
                descriptor::DIMS
            )
        }
        Search::Exact => "exact".into(),
    };
    vec![
        kv("window", cfg.window_frames(fps).to_string()),
        kv("alpha", cfg.alpha.to_string()),
        kv("beta", cfg.beta.to_string()),
        kv("joint_weights", cfg.joint_weights.text()),
        kv("sigma_t", cfg.sigma_t.to_string()),
        kv("sigma_p", cfg.sigma_p.to_string()),
        kv("top_k", if cfg.top_k == config::ALL_SUCCESSORS { "all".into() } else { cfg.top_k.to_string() }),
        kv("search", search),
        kv("prune", format!("{:?}", cfg.prune).to_lowercase()),
        kv("costs", cfg.costs.text()),
        kv("no_precedent", cfg.no_precedent.to_string()),
        kv("min_loop_frames", cfg.min_loop_frames(fps).to_string()),
    ]
}

/// The graph's fingerprint: blake3 over the format version, the library's fingerprint
/// and every parameter (never paths or times).
pub fn fingerprint(library: &Fingerprint, params: &[(String, String)]) -> Fingerprint {
    let mut fp = FingerprintBuilder::new();
    fp.str("artifact", "mps graph").u64("version", graph::VERSION as u64);
    fp.str("code", &mps_model::build::code_id());
    fp.fingerprint("library", library);
    for (k, v) in params {
        fp.str(k, v);
    }
    fp.finish()
}

/// Builds the graph of a library (as read by [`LibraryFile::load`], with the fingerprint
/// of its header).
pub fn build(
    library: LibraryFile,
    library_fingerprint: &Fingerprint,
    cfg: &Config,
    progress: &dyn Progress,
) -> Result<Built, GraphError> {
    cfg.validate()?;
    if library.primitives.is_empty() {
        return Err(GraphError::Empty);
    }
    let skeleton = library.reference_skeleton().map_err(GraphError::Library)?;
    let weights = weights::PoseWeights::new(&skeleton, library.body.hips as usize, &cfg.joint_weights)?;
    let l = cfg.window_frames(library.body.fps);
    let motion = windows::Motion::new(&library, weights);
    let rows = search::Rows {
        motion: &motion,
        primitives: &library.primitives,
        window: l,
        params: similarity::SimParams { alpha: cfg.alpha, beta: cfg.beta, sigma_t: cfg.sigma_t, sigma_p: cfg.sigma_p },
        top_k: cfg.top_k,
        no_precedent: cfg.no_precedent,
        min_loop_frames: cfg.min_loop_frames(library.body.fps),
    };
    let natural = rows.natural();
    let (mut scored, describer) = rows.all_and_describer(cfg.search, progress)?;
    if cfg.prune == Prune::Connect {
        rows.connect(&mut scored, describer.as_ref(), progress)?;
    }
    drop(describer);
    let pruned = prune::prune(&scored, cfg.prune)?;
    let costs = edge_costs(&rows, &pruned, &natural, cfg);
    drop(motion);
    let params = params(cfg, library.body.fps);
    let fingerprint = fingerprint(library_fingerprint, &params);
    let graph = graph_file(library, library_fingerprint, params, &pruned, &natural, costs);
    graph.validate().map_err(|e| GraphError::Library(format!("internal error, the graph is inconsistent: {e}")))?;
    Ok(Built { graph, fingerprint })
}

/// The graph file from the pruned rows; the library's clips move into it.
fn graph_file(
    library: LibraryFile,
    library_fingerprint: &Fingerprint,
    params: Vec<(String, String)>,
    pruned: &prune::Pruned,
    natural: &[Option<u32>],
    costs: Vec<f32>,
) -> GraphFile {
    let vertices: Vec<VertexFile> = pruned
        .kept
        .iter()
        .map(|&old| {
            let p = library.primitives[old as usize];
            VertexFile { clip: p.clip, start: p.start, end: p.end, primitive: old }
        })
        .collect();
    let mut offsets = Vec::with_capacity(vertices.len() + 1);
    let (mut targets, mut weights) = (Vec::new(), Vec::new());
    offsets.push(0u32);
    for row in &pruned.rows {
        for &(t, w) in row {
            targets.push(t);
            weights.push(w);
        }
        offsets.push(targets.len() as u32);
    }
    let natural = pruned
        .kept
        .iter()
        .map(|&old| natural[old as usize].and_then(|n| pruned.new_index[n as usize]).unwrap_or(NO_VERTEX))
        .collect();
    let pruning = pruning_file(&library, pruned);
    let steps = VertexSteps::derive(&library.clips, &vertices, library.body.fps);
    GraphFile {
        steps,
        library_fingerprint: library_fingerprint.0,
        body: library.body,
        params,
        clips: library.clips,
        vertices,
        offsets,
        targets,
        weights,
        costs,
        natural,
        pruning,
        // The planner adds its straight-route heuristic (`mps graph` does).
        straight: None,
        ladder: None,
    }
}

/// The planner's cost of every kept edge, in row order (see [`cost`]).
fn edge_costs(rows: &search::Rows, pruned: &prune::Pruned, natural: &[Option<u32>], cfg: &Config) -> Vec<f32> {
    use rayon::prelude::*;
    let model = match cfg.costs {
        CostModel::Paper => {
            return pruned.rows.iter().flatten().map(|&(_, w)| (-(w as f64).log10()).max(0.0) as f32).collect();
        }
        CostModel::Junction(c) => c,
    };
    let (p, l) = (rows.primitives, rows.window);
    let cal = cost::calibrate(rows.motion, p, l, cfg.alpha);
    let styles: Vec<String> = rows.motion.clip_names().map(mps_model::style::style_of).collect();
    pruned
        .rows
        .par_iter()
        .zip(&pruned.kept)
        .flat_map_iter(|(row, &i)| {
            let (cal, styles) = (&cal, &styles);
            row.iter().map(move |&(t, _)| {
                let j = pruned.kept[t as usize];
                if natural[i as usize] == Some(j) {
                    return 0.0;
                }
                let (pi, pj) = (&p[i as usize], &p[j as usize]);
                let measured = windows::Window::in_of(pj, l)
                    .map(|b| cost::junction(rows.motion, windows::Window::out_of(pi, l), b, cfg.alpha));
                let d = JunctionCosts::distance(cal, measured.as_ref());
                model.cost(d, styles[pi.clip as usize] != styles[pj.clip as usize]) as f32
            })
        })
        .collect()
}

/// Per clip, how many of its primitives pruning dropped.
fn pruning_file(library: &LibraryFile, pruned: &prune::Pruned) -> PruningFile {
    let mut dropped = vec![0u32; library.clips.len()];
    for (old, p) in library.primitives.iter().enumerate() {
        if pruned.new_index[old].is_none() {
            dropped[p.clip as usize] += 1;
        }
    }
    PruningFile {
        primitives_before: library.primitives.len() as u32,
        dropped_by_clip: dropped
            .iter()
            .enumerate()
            .filter(|(_, &d)| d > 0)
            .map(|(c, &d)| (library.clips[c].name.clone(), d))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::progress::Silent;

    fn built(cfg: &Config) -> Built {
        let lib = testlib::library(6);
        assert!(lib.validate().is_ok());
        build(lib, &Fingerprint([3; 32]), cfg, &Silent).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_graph_is_valid_and_follows_its_clips() {
        let b = built(&Config { top_k: 5, ..Config::default() });
        let g = &b.graph;
        assert!(g.validate().is_ok());
        assert_eq!(g.library_fingerprint, [3; 32]);
        let s = GraphStats::of(g);
        assert!(s.vertices > 40 && s.cross_clip_edges > 0, "{s:?}");
        assert_eq!(s.natural_is_top_fraction, 1.0);
        for i in 0..g.vertices.len() {
            let (t, _) = g.successors(i);
            assert!(t.len() <= 6);
            if g.natural[i] != NO_VERTEX {
                let (v, n) = (g.vertices[i], g.vertices[g.natural[i] as usize]);
                assert_eq!((n.clip, n.start), (v.clip, v.end));
            }
        }
    }

    #[test]
    fn same_input_same_graph_other_params_other_fingerprint() {
        let cfg = Config { top_k: 5, ..Config::default() };
        assert_eq!(built(&cfg), built(&cfg));
        let other = built(&Config { top_k: 5, sigma_p: 0.3, ..Config::default() });
        assert_ne!(built(&cfg).fingerprint, other.fingerprint);
    }

    /// The bounded, ordered search keeps exactly what scoring every pair in full and
    /// sorting keeps.
    #[test]
    fn bounded_search_equals_brute_force() {
        let lib = testlib::library(6);
        let sk = lib.reference_skeleton().unwrap();
        let weights = weights::PoseWeights::new(&sk, 0, &JointWeights::Length).unwrap();
        let motion = windows::Motion::new(&lib, weights);
        for (k, beta) in [(3, 0.5), (8, 0.2), (4, 1.0)] {
            let rows = search::Rows {
                motion: &motion,
                primitives: &lib.primitives,
                window: 10,
                params: similarity::SimParams { alpha: 0.5, beta, sigma_t: 0.1, sigma_p: 0.25 },
                top_k: k,
                no_precedent: 0.5,
                min_loop_frames: 0,
            };
            let fast = rows.all(Search::Exact, &Silent).unwrap();
            let natural = rows.natural();
            let n = lib.primitives.len();
            for (i, row) in fast.iter().enumerate() {
                let mut all: Vec<search::Scored> =
                    (0..n).map(|j| search::Scored { target: j as u32, sim: rows.similarity(i, j) }).collect();
                all.sort_by(|a, b| b.sim.total_cmp(&a.sim).then(a.target.cmp(&b.target)));
                let mut want: Vec<search::Scored> = all[..k].to_vec();
                if let Some(nat) = natural[i].filter(|t| want.iter().all(|s| s.target != *t)) {
                    want.push(all.iter().find(|s| s.target == nat).copied().unwrap());
                }
                assert_eq!(row, &want, "row {i}, k {k}, beta {beta}");
            }
        }
    }

    /// Repeated takes fill each other's rows: the largest strongly connected component
    /// alone keeps one family of takes, connecting keeps every clip.
    #[test]
    fn connecting_keeps_families_of_near_identical_takes() {
        let lib = testlib::tiled(4, 6);
        let n = lib.primitives.len();
        let starts = lib.primitives.iter().filter(|p| p.start == 0).count();
        let cfg = Config { top_k: 4, min_loop_s: 0.0, ..Config::default() };
        let scc =
            build(lib.clone(), &Fingerprint::default(), &Config { prune: Prune::Scc, ..cfg.clone() }, &Silent).unwrap();
        let connected = build(lib, &Fingerprint::default(), &cfg, &Silent).unwrap();
        let clips_kept = |g: &GraphFile| {
            let mut c: Vec<u32> = g.vertices.iter().map(|v| v.clip).collect();
            c.dedup();
            c.len()
        };
        assert!(scc.graph.vertices.len() <= n / 2, "{} of {n}", scc.graph.vertices.len());
        assert_eq!(clips_kept(&connected.graph), 24);
        // Every primitive but the clip starts (they have no in-window to be joined by).
        assert!(connected.graph.vertices.len() >= n - starts, "{} of {n}", connected.graph.vertices.len());
    }

    /// Natural continuations are free, jumps cost at least the jump cost, jumps between
    /// styles cost the style cost more; the paper's costs are −lg of the weights.
    #[test]
    fn junction_costs_price_jumps_and_styles() {
        let b = built(&Config { top_k: 5, ..Config::default() });
        let g = &b.graph;
        let c = JunctionCosts::default();
        for i in 0..g.vertices.len() {
            let (a, z) = (g.offsets[i] as usize, g.offsets[i + 1] as usize);
            for e in a..z {
                let t = g.targets[e];
                match t == g.natural[i] {
                    true => assert_eq!(g.costs[e], 0.0),
                    false => assert!(g.costs[e] as f64 >= c.jump - 1e-6, "{}", g.costs[e]),
                }
            }
        }
        let paper = built(&Config { top_k: 5, costs: CostModel::Paper, ..Config::default() });
        for (w, cost) in paper.graph.weights.iter().zip(&paper.graph.costs) {
            assert!((cost - (-w.log10()).max(0.0)).abs() < 1e-5);
        }
        assert_ne!(paper.fingerprint, b.fingerprint);
        // The test clips are named clipN: each its own style, so every cross-clip jump
        // pays the style cost.
        let cross_min = (0..g.vertices.len())
            .flat_map(|i| (g.offsets[i]..g.offsets[i + 1]).map(move |e| (i, e as usize)))
            .filter(|&(i, e)| g.vertices[i].clip != g.vertices[g.targets[e] as usize].clip)
            .map(|(_, e)| g.costs[e] as f64)
            .fold(f64::INFINITY, f64::min);
        assert!(cross_min >= c.jump + c.style - 1e-6, "{cross_min}");
    }

    #[test]
    fn empty_libraries_and_bad_weights_are_refused() {
        let mut lib = testlib::library(2);
        lib.primitives.clear();
        assert_eq!(build(lib, &Fingerprint::default(), &Config::default(), &Silent), Err(GraphError::Empty));
        let cfg = Config { joint_weights: JointWeights::parse("Tail=1").unwrap(), ..Config::default() };
        let err = build(testlib::library(2), &Fingerprint::default(), &cfg, &Silent).unwrap_err();
        assert!(err.to_string().contains("\"Tail\", which the skeleton lacks"), "{err}");
    }
}
