//! Where an assembly's time goes: `assemble` and each output's bytes, timed apart, the
//! fastest of `REPEAT` runs (a profiling aid).
//! `cargo run --release -p mps-assemble --example assemble_profile GRAPH PLAN...`
use mps_assemble::{assemble, Config};
use mps_model::formats::{graph::GraphFile, plan::PlanFile};
use std::time::Instant;

/// The least time of `repeat` runs of `f`, in milliseconds, and its last result.
fn timed<T>(repeat: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeat {
        let t = Instant::now();
        last = Some(f());
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
    }
    (best, last.expect("at least one run"))
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let repeat: usize = std::env::var("REPEAT").ok().and_then(|r| r.parse().ok()).unwrap_or(5);
    let (gh, g) = GraphFile::load(a[1].as_ref()).expect("graph");
    for path in &a[2..] {
        let (_, plan) = PlanFile::load(path.as_ref()).expect("plan");
        let cfg = Config::default();
        let (t_asm, out) = timed(repeat, || assemble(&g, &gh.fingerprint, &plan, &cfg).expect("assembled"));
        let (t_bvh, bvh) = timed(repeat, || mps_io::bvh::write_bvh_string(&out.clip));
        let (t_glb, glb) = timed(repeat, || mps_io::gltf::write_glb(&out.clip, 1.0));
        let frames = out.clip.frames();
        println!(
            "{path}: {frames} frames; assemble {t_asm:.1} ms, BVH {t_bvh:.1} ms ({:.1} MB), GLB {t_glb:.1} ms ({:.1} MB)",
            bvh.len() as f64 / 1e6,
            glb.len() as f64 / 1e6
        );
    }
}
