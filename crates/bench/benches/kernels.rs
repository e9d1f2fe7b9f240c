//! Criterion benchmarks of the kernels under each stage (docs/BENCHMARKS.md):
//!
//! - `bvh_parse/walk_normal`: parse one paper clip from memory (MB/s);
//! - `graph/window_distances`: the closed-form trajectory + geodesic pose distance of
//!   one out-window against one in-window, over every pair of the paper library
//!   (pairs/s);
//! - `plan/<search>_circle`: a whole search for `circle:radius=3` on the paper graph, its
//!   throughput in expanded states/s (the cost of one expansion with its heuristic);
//! - `assemble/smooth_junctions`: the Gaussian junction smoothing on quaternions over
//!   1,000 frames of 22 joints with a junction every 10 frames (frames/s);
//! - `synthesis/<search>_circle`: plan + assemble + BVH text for `circle:radius=3` on the
//!   paper graph in process, with no process start-up or artifact I/O (output frames/s;
//!   divided by 30 fps it is the multiple of real time).
//!
//! They use only the crates' public entry points, so they keep compiling while the
//! internals change. `cargo bench -p mps-bench --bench kernels`; needs `../shared/mocap`
//! (or `MPS_MOCAP_DIR`) for the real clips.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use mps_graph_build::similarity::distances;
use mps_graph_build::weights::PoseWeights;
use mps_graph_build::windows::{Motion, Window};
use mps_model::fingerprint::Fingerprint;
use mps_model::formats::graph::GraphFile;
use mps_model::formats::library::LibraryFile;
use mps_model::progress::Silent;
use mps_model::{DQuat, DVec3};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

const PAPER_CLIPS: [&str; 2] =
    ["bandai_namco_1/dataset-1_walk_normal_001.bvh", "bandai_namco_1/dataset-1_walk_feminine_001.bvh"];

fn paper_clips() -> Vec<PathBuf> {
    let dir = mps_io::mocap_dir().expect("the kernel benchmarks need ../shared/mocap (or MPS_MOCAP_DIR)");
    PAPER_CLIPS.iter().map(|c| dir.join(c)).collect()
}

fn paper_library() -> (LibraryFile, Fingerprint) {
    mps_extract::extract(&paper_clips(), &mps_extract::Config::default(), &Silent).expect("extract the paper clips")
}

fn paper_graph() -> (GraphFile, Fingerprint) {
    let (lib, fp) = paper_library();
    let built = mps_graph_build::build(lib, &fp, &mps_graph_build::Config::default(), &Silent).expect("build");
    (built.graph, built.fingerprint)
}

fn bvh_parse(c: &mut Criterion) {
    let path = paper_clips().remove(0);
    let bytes = std::fs::read(&path).expect("read the clip");
    let mut g = c.benchmark_group("bvh_parse");
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    g.bench_function("walk_normal", |b| b.iter(|| mps_io::bvh::parse_bvh(&path, black_box(&bytes)).unwrap()));
    g.finish();
}

fn window_distances(c: &mut Criterion) {
    let (lib, _) = paper_library();
    let cfg = mps_graph_build::Config::default();
    let l = cfg.window_frames(lib.body.fps);
    let sk = lib.reference_skeleton().unwrap();
    let motion = Motion::new(&lib, PoseWeights::new(&sk, lib.body.hips as usize, &cfg.joint_weights).unwrap());
    let outs: Vec<Window> = lib.primitives.iter().map(|p| Window::out_of(p, l)).collect();
    let ins: Vec<Window> = lib.primitives.iter().filter_map(|p| Window::in_of(p, l)).collect();
    let mut g = c.benchmark_group("graph");
    g.throughput(Throughput::Elements((outs.len() * ins.len()) as u64));
    g.bench_function("window_distances", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for a in &outs {
                for i in &ins {
                    let d = distances(&motion, *a, *i, cfg.alpha);
                    sum += d.trajectory + d.pose;
                }
            }
            black_box(sum)
        })
    });
    g.finish();
}

/// The planner's configuration for each search, by name.
fn search_configs() -> [(&'static str, mps_plan::Config); 3] {
    [mps_plan::Search::Bounded, mps_plan::Search::Optimal, mps_plan::Search::Paper]
        .map(|search| (search.name(), mps_plan::Config { search, ..mps_plan::Config::default() }))
}

fn plan_searches(c: &mut Criterion) {
    let (graph, fp) = paper_graph();
    let route = mps_model::route::Route::parse("circle:radius=3").unwrap();
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    for (name, cfg) in search_configs() {
        let expanded = mps_plan::plan(&graph, &fp, &route, &cfg).expect("a plan").plan.expanded;
        g.throughput(Throughput::Elements(expanded.max(1)));
        g.bench_function(format!("{name}_circle"), |b| b.iter(|| mps_plan::plan(&graph, &fp, &route, &cfg).unwrap()));
    }
    g.finish();
}

fn smoothing(c: &mut Criterion) {
    let (frames, joints) = (1000usize, 22usize);
    // A varied but deterministic pose stream.
    let rotations: Vec<DQuat> = (0..frames * joints)
        .map(|i| DQuat::from_euler(glam::EulerRot::YXZ, (i % 97) as f64 * 0.01, (i % 31) as f64 * 0.02, 0.1))
        .collect();
    let translations: Vec<DVec3> =
        (0..frames * joints).map(|i| DVec3::new(0.0, 1.0 + (i % 7) as f64 * 0.01, 0.0)).collect();
    let junctions: Vec<usize> = (10..frames).step_by(10).collect();
    let cfg = mps_assemble::Config::default();
    let mut g = c.benchmark_group("assemble");
    g.throughput(Throughput::Elements(frames as u64));
    g.bench_function("smooth_junctions", |b| {
        b.iter_batched(
            || (rotations.clone(), translations.clone()),
            |(mut r, mut t)| {
                mps_assemble::smooth::smooth_junctions(
                    &mut r,
                    &mut t,
                    joints,
                    &junctions,
                    mps_assemble::smooth::Window {
                        half_width: cfg.smooth_frames,
                        sigma_frames: cfg.smooth_sigma,
                        centred: !cfg.paper_smoothing,
                    },
                    &[0],
                );
                (r, t)
            },
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

fn synthesis(c: &mut Criterion) {
    let (graph, fp) = paper_graph();
    let route = mps_model::route::Route::parse("circle:radius=3").unwrap();
    let assemble_cfg = mps_assemble::Config::default();
    let mut g = c.benchmark_group("synthesis");
    g.sample_size(10);
    for (name, cfg) in search_configs() {
        let synthesize = || {
            let planned = mps_plan::plan(&graph, &fp, &route, &cfg).unwrap();
            let out = mps_assemble::assemble(&graph, &fp, &planned.plan, &assemble_cfg).unwrap();
            let bvh = mps_io::bvh::write_bvh_string(&out.clip);
            (out.clip.frames(), bvh.len())
        };
        g.throughput(Throughput::Elements(synthesize().0 as u64));
        g.bench_function(format!("{name}_circle"), |b| b.iter(synthesize));
    }
    g.finish();
}

fn config() -> Criterion {
    Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2))
}

criterion_group! { name = kernels; config = config(); targets = bvh_parse, window_distances, plan_searches, smoothing, synthesis }
criterion_main!(kernels);
