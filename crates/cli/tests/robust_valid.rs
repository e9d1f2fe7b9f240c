//! Unusual but valid input works end to end through the real binary: a single-clip
//! library, a clip that is one primitive, a clip shorter than T_min, 120 fps input, a
//! library with a standing-still clip, a 1 km route, tiny and huge circles.

mod common;
use common::*;
use serde_json::Value;
use std::path::Path;

fn json_of(o: &std::process::Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

fn walk(name: &str) -> String {
    repo().join("fixtures/walks").join(name).to_string_lossy().into_owned()
}

/// A copy of `walk_normal.bvh` keeping only the frame lines that `pick` chooses.
fn edited_walk(dir: &Path, name: &str, pick: impl Fn(&[&str]) -> Vec<String>) -> String {
    let text = std::fs::read_to_string(walk("walk_normal.bvh")).unwrap();
    let at = text.find("MOTION").unwrap();
    let lines: Vec<&str> = text[at..].lines().collect();
    let body: Vec<&str> = lines[3..].iter().copied().filter(|l| !l.trim().is_empty()).collect();
    let frames = pick(&body);
    let out = format!("{}MOTION\nFrames: {}\n{}\n{}\n", &text[..at], frames.len(), lines[2], frames.join("\n"));
    std::fs::write(dir.join(name), out).unwrap();
    name.to_string()
}

/// extract → graph → plan → assemble → eval on `clips` along `route`; returns eval's JSON.
fn pipeline(dir: &Path, clips: &[&str], extract_flags: &[&str], route: &str, plan_flags: &[&str]) -> Value {
    let mut args = vec!["extract"];
    args.extend(clips);
    args.extend(extract_flags);
    args.extend(["-o", "l.mpslib", "--json"]);
    json_of(&mps(dir, &args));
    json_of(&mps(dir, &["graph", "l.mpslib", "-o", "g.mpsgraph", "--json"]));
    let mut plan = vec!["plan", "g.mpsgraph", "--route", route, "-o", "p.mpsplan", "--json"];
    plan.extend(plan_flags);
    json_of(&mps(dir, &plan));
    json_of(&mps(
        dir,
        &["assemble", "p.mpsplan", "--graph", "g.mpsgraph", "-o", "m.bvh", "-o", "m.glb", "-o", "m.svg", "--json"],
    ));
    json_of(&mps(dir, &["eval", "m.bvh", "--route", route, "--json"]))
}

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("no {key} in {v}"))
}

#[test]
fn a_single_clip_library() {
    let tmp = tempfile::tempdir().unwrap();
    let e = pipeline(tmp.path(), &[&walk("walk_normal.bvh")], &[], "circle:radius=3", &[]);
    assert!(num(&e, "route_coverage") > 0.9, "{e}");
}

#[test]
fn a_one_primitive_clip_and_a_clip_shorter_than_t_min() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let eight = edited_walk(d, "eight.bvh", |b| b[..8].iter().map(|s| s.to_string()).collect());
    let four = edited_walk(d, "four.bvh", |b| b[..4].iter().map(|s| s.to_string()).collect());
    for clip in [&eight, &four] {
        let lib = json_of(&mps(d, &["extract", clip, "-o", "x.mpslib", "--json"]));
        assert_eq!(lib["primitives"], 1, "{clip}: {lib}");
    }
    // Alone, each is one primitive that could only loop on itself: one pose slid along the
    // route. The graph is refused (no vertex lies on a cycle), not planned.
    json_of(&mps(d, &["extract", &four, "-o", "four.mpslib", "--json"]));
    assert_refused_leaving_nothing(
        &["graph", &repo_rel(d, "four.mpslib"), "-o", &repo_rel(d, "four.mpsgraph")],
        "no vertex survives pruning",
    );
    assert!(!d.join("four.mpsgraph").exists());
    // Beside a walk, in one library.
    let e = pipeline(d, &[&walk("walk_normal.bvh"), &eight, &four], &[], "line:length=4", &[]);
    assert!(num(&e, "route_coverage") > 0.9, "{e}");
    // A single frame is too short to be a clip: refused, not a crash.
    let one = edited_walk(d, "one.bvh", |b| vec![b[0].to_string()]);
    assert_refused_leaving_nothing(&["extract", &repo_rel(d, &one), "-o", "x.mpslib"], "one.bvh: has 1 frames");
}

/// The absolute path of `name` in `dir` (for commands run in another folder).
fn repo_rel(dir: &Path, name: &str) -> String {
    dir.join(name).to_string_lossy().into_owned()
}

#[test]
fn a_library_with_a_standing_still_clip() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let still = edited_walk(d, "still.bvh", |b| vec![b[0].to_string(); 60]);
    let e = pipeline(d, &[&walk("walk_normal.bvh"), &still], &[], "line:length=5", &[]);
    assert!(num(&e, "route_coverage") > 0.9, "{e}");
    // Alone, a clip that never moves cannot follow a route: no result (exit 1), no crash.
    json_of(&mps(d, &["extract", &still, "-o", "s.mpslib", "--json"]));
    json_of(&mps(d, &["graph", "s.mpslib", "-o", "s.mpsgraph", "--json"]));
    let o = mps(d, &["plan", "s.mpsgraph", "--route", "line:length=3", "-o", "s.mpsplan"]);
    assert!(matches!(o.status.code(), Some(0) | Some(1)), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
}

#[test]
fn input_at_120_fps() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let params = mps_walkgen::GaitParams { fps: 120.0, duration_s: 4.0, ..Default::default() };
    let clip = mps_walkgen::generate(&params);
    std::fs::write(d.join("fast.bvh"), mps_io::bvh::write_bvh_string(&clip)).unwrap();
    // Resampled to the default 30 fps, and kept at 120 fps.
    let e = pipeline(d, &["fast.bvh"], &[], "line:length=4", &[]);
    assert_eq!(num(&e, "fps").round(), 30.0, "{e}");
    let e = pipeline(d, &["fast.bvh"], &["--fps", "120"], "line:length=4", &[]);
    assert_eq!(num(&e, "fps").round(), 120.0, "{e}");
    assert!(num(&e, "route_coverage") > 0.9, "{e}");
    // eval measures a source at another rate when asked (as extract resamples it): the
    // same walk, a quarter of the frames, each frame's rotation change three to four times.
    let own = json_of(&mps(d, &["eval", "fast.bvh", "--json"]));
    let at30 = json_of(&mps(d, &["eval", "fast.bvh", "--fps", "30", "--json"]));
    assert_eq!((num(&at30, "fps").round(), num(&at30, "frames")), (30.0, (num(&own, "frames") / 4.0).ceil()), "{at30}");
    assert!((num(&at30, "mean_speed_m_per_s") - num(&own, "mean_speed_m_per_s")).abs() < 0.02, "{at30} {own}");
    let ratio = num(&at30, "max_joint_jump_rad") / num(&own, "max_joint_jump_rad");
    assert!((2.5..5.0).contains(&ratio), "joint jump at 30 fps {ratio}× that at 120");
    assert_bad_input(&mps(d, &["eval", "fast.bvh", "--fps", "0"]), "--fps must be in (0, 1000]");
    // A real 120 fps CMU clip, when the shared mocap folder is there.
    if let Some(m) = mps_io::mocap_dir() {
        let cmu = m.join("cmu_cgspeed_max/131_01.bvh");
        let lib = json_of(&mps(d, &["extract", cmu.to_str().unwrap(), "-o", "cmu.mpslib", "--json"]));
        assert!(lib["primitives"].as_u64().unwrap() > 5, "{lib}");
    }
}

#[test]
fn a_route_of_one_kilometre() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // A coarser A* position step keeps this to a few seconds in a debug build.
    let e = pipeline(d, &[&walk("")], &[], "line:length=1000", &["--position-step", "1"]);
    assert!(num(&e, "route_coverage") > 0.99, "{e}");
    assert!(num(&e, "route_end_m") < 1.0, "{e}");
    assert!(num(&e, "frames") > 15_000.0, "{e}");
}

#[test]
fn tiny_and_huge_circles() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    json_of(&mps(d, &["extract", &walk(""), "-o", "l.mpslib", "--json"]));
    json_of(&mps(d, &["graph", "l.mpslib", "-o", "g.mpsgraph", "--json"]));
    // A 1 cm circle is far shorter than one primitive (which then overshoots it by its own
    // length, about half a metre); a 100 km one is walked for 10 m.
    for (route, max_off_m) in [("circle:radius=0.01", 1.0), ("circle:radius=1e5,turns=0.000016", 0.3)] {
        json_of(&mps(d, &["plan", "g.mpsgraph", "--route", route, "-o", "c.mpsplan", "--json"]));
        json_of(&mps(d, &["assemble", "c.mpsplan", "--graph", "g.mpsgraph", "-o", "c.bvh", "-o", "c.svg", "--json"]));
        let e = json_of(&mps(d, &["eval", "c.bvh", "--route", route, "--json"]));
        assert!(num(&e, "route_max_m") < max_off_m, "{route}: {e}");
        let svg = std::fs::read_to_string(d.join("c.svg")).unwrap();
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{route}: the preview has non-finite numbers");
    }
}

#[test]
fn a_glb_far_from_the_origin_is_written_with_a_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let far = ["run", &walk("walk_normal.bvh"), "--route", "polyline:300000,300000;300000,300006"];
    let o = mps(d, &[&far[..], &["-o", "far.glb"]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "warning: the motion lies up to 300006 m from the origin, where a GLB's 32-bit positions step by 31.2 mm"
        ),
        "{}",
        stderr(&o)
    );
    // The BVH keeps full precision; -q silences warnings; near the origin there is none.
    for extra in [&["-o", "far.bvh"][..], &["-o", "far.glb", "-q"]] {
        let o = mps(d, &[&far[..], extra].concat());
        assert!(!stderr(&o).contains("warning"), "{extra:?}: {}", stderr(&o));
    }
    let o = mps(d, &["run", &walk("walk_normal.bvh"), "--route", "line:length=6", "-o", "near.glb"]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}
