//! Prints the pose-matrix statistics and segmentation of one clip (a debugging aid).
//! `cargo run --release -p mps-extract --example probe_clip FILE.bvh`
use mps_extract::*;
fn main() {
    let path = std::path::PathBuf::from(std::env::args().nth(1).expect("FILE"));
    let clip = mps_io::read_clip(&path).expect("read");
    let cfg = Config::default();
    let c = canon::canonicalize(&clip, &cfg.canon).expect("canon").clip;
    let sk = &c.skeleton;
    let hips = sk.hips();
    let ground = pose::ground_track(&c, hips, pose::Facing::HipsYaw { offset_rad: 0.0 });
    for f in (0..c.frames()).step_by(c.frames() / 12 + 1) {
        let g = ground[f];
        println!(
            "frame {f:4}: hips ground ({:.2}, {:.2}) height {:.3} heading {:.2}",
            g.x, g.z, g.height_m, g.heading_rad
        );
    }
    let h = mps_model::units::standing_height(&c);
    let (m, dims) = pose::pose_matrix(&c, hips, &ground, h);
    let n = c.frames();
    let mut colvar: Vec<(f64, usize)> =
        (0..dims).map(|k| ((0..n).map(|f| m[f * dims + k].powi(2)).sum::<f64>() / n as f64, k)).collect();
    colvar.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!("height {h:.3} m, {n} frames, {dims} dims; largest column variances:");
    let joints = pose::pose_joints(&c, hips);
    for (v, k) in colvar.iter().take(8) {
        let what = if *k < 7 { format!("root feature {k}") } else { sk.joints()[joints[(k - 7) / 3]].name.clone() };
        println!("  {what:20} var {v:.4}");
    }
    let mat = ndarray::Array2::from_shape_vec((n, dims), m).unwrap();
    let p = svd::principal(mat.view(), cfg.components, cfg.backend).unwrap();
    let q = p.scores.ncols();
    let scores: Vec<f64> = p.scores.iter().copied().collect();
    let scale = segment::score_scale(&scores, q);
    let segs = segment::segment(&scores, q, cfg.t_min, cfg.threshold * scale);
    println!("q = {q} ({:.1}% variance), score scale {scale:.4}", 100.0 * p.explained);
    println!("segments: {:?}", segs.iter().map(|s| s.end - s.start).collect::<Vec<_>>());
}
