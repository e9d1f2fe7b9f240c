//! The metrics on every real clip of the shared mocap folder (`$MPS_MOCAP_DIR`, else
//! `../shared/mocap` beside the repository). Without the folder the checks print a notice
//! and pass, unless `MPS_REQUIRE_DATA=1`.

use mps_eval::{evaluate, EvalConfig, Report, Route};
use mps_io::bvh::read_bvh;
use std::path::Path;

/// Every clip of the manifest with its description, evaluated without a route.
fn reports(dir: &Path) -> Vec<(String, String, Report)> {
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.tsv")).unwrap();
    let mut out = Vec::new();
    for line in manifest.lines().skip(1) {
        let cols: Vec<&str> = line.split('\t').collect();
        let path = dir.join(cols[0]).join(cols[1]);
        let clip = read_bvh(&path).unwrap_or_else(|e| panic!("{e}"));
        let report =
            evaluate(&clip, None, &EvalConfig::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        out.push((format!("{}/{}", cols[0], cols[1]), cols[16].to_string(), report));
    }
    out
}

#[test]
fn every_clip_has_plausible_figures() {
    let Some(dir) = mps_io::mocap_dir() else { return };
    let all = reports(&dir);
    assert_eq!(all.len(), 50);
    let t_posed = all.iter().filter(|(_, _, r)| r.skipped_frames > 0).count();
    assert!(t_posed >= 10, "only {t_posed} clips start with a T-pose");
    for (file, description, r) in &all {
        let ctx = format!("{file} ({description}): {r:?}");
        assert!((1.2..2.1).contains(&r.height_m), "standing height: {ctx}");
        assert!(r.feet.is_some() && r.foot_skate_m_per_s.is_some(), "feet: {ctx}");
        assert!(r.max_root_step_m < 0.2, "a teleport: {ctx}");
        let walk = description.contains("walk") && !description.to_lowercase().contains("stop");
        if walk {
            assert!((0.5..2.0).contains(&r.mean_speed_m_per_s), "walking speed: {ctx}");
        }
        // CMU's cgspeed "mb" clips (most of them) begin with a converter's T-pose.
        let mb = file.starts_with("cmu_cgspeed_mb/");
        assert!(r.skipped_frames <= usize::from(mb) * 2, "rest-pose frames: {ctx}");
        for (key, value) in [
            ("foot_skate_m_per_s", r.foot_skate_m_per_s.unwrap()),
            ("max_joint_jump_rad", r.max_joint_jump_rad),
            ("root_path_m", r.root_path_m),
        ] {
            assert!(value.is_finite() && value >= 0.0, "{key}: {ctx}");
        }
    }
}

#[test]
fn turns_turn_the_way_their_names_say() {
    let Some(dir) = mps_io::mocap_dir() else { return };
    let mut seen = 0;
    for (file, _, r) in reports(&dir) {
        let sign = if file.contains("turn-left") {
            1.0
        } else if file.contains("turn-right") {
            -1.0
        } else {
            continue;
        };
        // About 90°, left positive.
        let turn = sign * r.heading_change_rad;
        assert!((1.2..2.0).contains(&turn), "{file}: heading change {}", r.heading_change_rad);
        seen += 1;
    }
    assert_eq!(seen, 6);
}

#[test]
fn straight_walks_follow_the_line_from_their_start_to_their_end() {
    let Some(dir) = mps_io::mocap_dir() else { return };
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.tsv")).unwrap();
    let mut seen = 0;
    for line in manifest.lines().skip(1).filter(|l| l.contains("straight walk")) {
        let cols: Vec<&str> = line.split('\t').collect();
        let clip = read_bvh(&dir.join(cols[0]).join(cols[1])).unwrap();
        // The root joint eval follows (in centimetres) at the first and last frames.
        let root = evaluate(&clip, None, &EvalConfig::default()).unwrap().root_joint;
        let root = clip.skeleton.find(&root).unwrap();
        let at = |f: usize| clip.world_points(f)[root] * 0.01;
        let (a, b) = (at(0), at(clip.frames() - 1));
        let route = Route::parse(&format!("polyline:{},{};{},{}", a.x, a.z, b.x, b.z)).unwrap();
        let r = evaluate(&clip, Some(&route), &EvalConfig::default()).unwrap();
        let ctx = format!("{}: {r:?}", cols[1]);
        assert!(r.route_mean_m.unwrap() < 0.15, "{ctx}");
        assert!(r.route_max_m.unwrap() < 0.4, "{ctx}");
        assert!(r.route_end_m.unwrap() < 1e-6, "{ctx}");
        assert!(r.route_coverage.unwrap() > 0.99, "{ctx}");
        seen += 1;
    }
    assert!(seen >= 20, "{seen}");
}
