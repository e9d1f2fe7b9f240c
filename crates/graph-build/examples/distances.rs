//! The distributions behind the similarity defaults: over all (out-window, in-window)
//! pairs of a library, the quantiles of d_t and d_p, and of sim_t, sim_p and sim under
//! the given scales, plus the quantiles of the best-2nd and best-k similarity per row.
//!
//! ```text
//! cargo run --release -p mps-graph-build --example distances -- LIB.mpslib [SIGMA_T SIGMA_P ALPHA WINDOW]
//! ```

use mps_graph_build::similarity::{distances, SimParams};
use mps_graph_build::weights::PoseWeights;
use mps_graph_build::windows::{Motion, Window};
use mps_graph_build::Config;
use mps_model::formats::library::LibraryFile;
use rayon::prelude::*;

fn quantiles(label: &str, mut v: Vec<f64>) {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    println!(
        "{label:>14}: 1% {:.4}  10% {:.4}  25% {:.4}  50% {:.4}  75% {:.4}  90% {:.4}  99% {:.4}",
        q(0.01),
        q(0.1),
        q(0.25),
        q(0.5),
        q(0.75),
        q(0.9),
        q(0.99)
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args.first().ok_or("usage: distances LIB.mpslib [SIGMA_T SIGMA_P ALPHA WINDOW]")?;
    let num = |i: usize, d: f64| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let d = Config::default();
    let (sigma_t, sigma_p, alpha) = (num(1, d.sigma_t), num(2, d.sigma_p), num(3, d.alpha));
    let (_, lib) = LibraryFile::load(std::path::Path::new(path))?;
    let l = num(4, d.window_frames(lib.body.fps) as f64) as usize;
    let sk = lib.reference_skeleton()?;
    let motion = Motion::new(&lib, PoseWeights::new(&sk, lib.body.hips as usize, &d.joint_weights)?);
    let p = SimParams { alpha, beta: d.beta, sigma_t, sigma_p };
    let prims = &lib.primitives;
    let ins: Vec<Window> = prims.iter().filter_map(|q| Window::in_of(q, l)).collect();
    println!("{path}: {} primitives, {} with an in-window, L = {l}, α = {alpha}", prims.len(), ins.len());
    println!("σ_t = {sigma_t}, σ_p = {sigma_p}, β = {}", p.beta);
    let rows: Vec<Vec<(f64, f64)>> = prims
        .par_iter()
        .map(|q| {
            let a = Window::out_of(q, l);
            ins.iter()
                .filter(|b| **b != a)
                .map(|b| distances(&motion, a, *b, alpha))
                .map(|d| (d.trajectory, d.pose))
                .collect()
        })
        .collect();
    let all: Vec<(f64, f64)> = rows.iter().flatten().copied().collect();
    quantiles("d_t", all.iter().map(|d| d.0).collect());
    quantiles("d_p (rad²)", all.iter().map(|d| d.1).collect());
    quantiles("sqrt d_t", all.iter().map(|d| d.0.sqrt()).collect());
    quantiles("sqrt d_p (rad)", all.iter().map(|d| d.1.sqrt()).collect());
    let sim = |d: &(f64, f64)| p.similarity(mps_graph_build::similarity::Distances { trajectory: d.0, pose: d.1 });
    quantiles("sim_t", all.iter().map(|d| (-d.0 / (sigma_t * sigma_t)).exp()).collect());
    quantiles("sim_p", all.iter().map(|d| (-d.1 / (sigma_p * sigma_p)).exp()).collect());
    quantiles("sim", all.iter().map(sim).collect());
    let ranked: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            let mut s: Vec<f64> = r.iter().map(sim).collect();
            s.sort_by(|a, b| b.total_cmp(a));
            s
        })
        .collect();
    for k in [1usize, 5, 20] {
        quantiles(&format!("row's best #{k}"), ranked.iter().filter_map(|r| r.get(k - 1).copied()).collect());
    }
    Ok(())
}
