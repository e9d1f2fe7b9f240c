//! BVH parse throughput over a folder (default: the shared mocap folder).
//!
//! `cargo run --release -p mps-io --example bvh_throughput [DIR] [ROUNDS]`
//! prints MB/s and frames/s, median over rounds, parsing from memory.

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = match args.get(1) {
        Some(d) => std::path::PathBuf::from(d),
        None => mps_io::mocap_dir().expect("no mocap folder"),
    };
    let rounds: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(15);
    let files: Vec<(std::path::PathBuf, Vec<u8>)> = mps_io::bvh_files_in(&dir)
        .into_iter()
        .map(|p| {
            let b = std::fs::read(&p).expect("read");
            (p, b)
        })
        .collect();
    let bytes: usize = files.iter().map(|(_, b)| b.len()).sum();
    let mut frames = 0usize;
    let mut times = Vec::new();
    for _ in 0..rounds {
        let t = Instant::now();
        frames = 0;
        for (p, b) in &files {
            frames += mps_io::bvh::parse_bvh(p, b).expect("parse").frames();
        }
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let med = times[times.len() / 2];
    println!(
        "{} files, {:.1} MB, {} frames: median {:.1} ms = {:.0} MB/s, {:.0} frames/s",
        files.len(),
        bytes as f64 / 1e6,
        frames,
        med * 1e3,
        bytes as f64 / 1e6 / med,
        frames as f64 / med
    );
}
