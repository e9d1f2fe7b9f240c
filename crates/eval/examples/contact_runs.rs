//! Lists each foot's contact runs as `mps eval` detects them (low in two consecutive
//! frames), with their length and mean horizontal speed: where a motion's foot skate
//! comes from (a debugging aid).
//! `cargo run -p mps-eval --example contact_runs MOTION.bvh [MIN_M_PER_S [METRES_PER_UNIT]]`
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let clip = mps_io::read_clip(a[1].as_ref()).expect("read");
    let min: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.0);
    let feet = mps_eval::feet::find_feet(&clip.skeleton);
    let scale: f64 = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(1.0); // metres per unit
    let (mut total, mut n) = (0.0, 0usize);
    for (side, j) in [("L", feet.left), ("R", feet.right)] {
        let Some(j) = j else { continue };
        let pts: Vec<_> = (0..clip.frames()).map(|f| clip.world_points(f)[j] * scale).collect();
        let mut h: Vec<f64> = pts.iter().map(|p| p.y).collect();
        let heights = h.clone();
        h.sort_by(f64::total_cmp);
        let low = h[(h.len() as f64 * 0.05) as usize] + 0.02;
        let mut f = 0;
        while f + 1 < pts.len() {
            if heights[f] >= low || heights[f + 1] >= low {
                f += 1;
                continue;
            }
            let start = f;
            let mut sum = 0.0;
            while f + 1 < pts.len() && heights[f] < low && heights[f + 1] < low {
                let d = (pts[f + 1] - pts[f]) * clip.fps();
                sum += (d.x * d.x + d.z * d.z).sqrt();
                f += 1;
            }
            let steps = f - start;
            total += sum;
            n += steps;
            if sum / steps as f64 >= min {
                println!("{side} {start:5}..{f:5} steps {steps:3} mean {:.3} m/s sum {:.2}", sum / steps as f64, sum);
            }
        }
    }
    println!("mean over {n} contact steps: {:.4} m/s", total / n as f64);
}
