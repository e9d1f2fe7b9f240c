//! Lists the frames where a foot moves faster than a threshold (a debugging aid).
//! `cargo run -p mps-eval --example foot_speeds MOTION.bvh [M_PER_S]`
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let clip = mps_io::read_clip(a[1].as_ref()).expect("read");
    let limit: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(3.0);
    let feet = mps_eval::feet::find_feet(&clip.skeleton);
    for (side, j) in [("L", feet.left), ("R", feet.right)] {
        let Some(j) = j else { continue };
        let pts: Vec<_> = (0..clip.frames()).map(|f| clip.world_points(f)[j]).collect();
        for f in 1..pts.len() {
            let v = (pts[f] - pts[f - 1]).length() * clip.fps();
            if v > limit {
                println!("{side} frame {f}: {v:.2} m/s, height {:.3}", pts[f].y);
            }
        }
    }
}
