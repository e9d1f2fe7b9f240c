//! Skeletons unlike the fixtures', made from them: the hips below two static roots (six
//! channels each) or below a root without channels, and a z-up clip. The whole pipeline,
//! `mps eval` and `mps convert` give what they give on the plain clips.

mod common;
use common::*;
use mps_model::clip::forward_kinematics;
use serde_json::Value;
use std::path::Path;

const WALKS: [&str; 3] = ["walk_normal.bvh", "walk_arc_left.bvh", "walk_turn_right_sharp.bvh"];
const SIX: &str = "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";

/// A variant: its folder, the roots put above the walks' own (name, channel line), and
/// what every frame line starts with.
type Variant = (&'static str, Vec<(&'static str, &'static str)>, &'static str);

fn json_of(o: &std::process::Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("no {key} in {v}"))
}

/// `mps run` on the clips in folder `clips` along `route`; eval's JSON of the BVH, and the
/// BVH's text.
fn run(dir: &Path, clips: &str, route: &str) -> (Value, String) {
    let out = format!("{clips}-out.bvh");
    json_of(&mps(dir, &["run", clips, "--route", route, "-o", &out, "-o", &format!("{clips}-out.glb"), "--json"]));
    (json_of(&mps(dir, &["eval", &out, "--route", route, "--json"])), std::fs::read_to_string(dir.join(&out)).unwrap())
}

/// The largest distance any joint moves between two frames of the clip at `path`.
fn largest_world_step(path: &Path) -> f64 {
    let clip = mps_io::read_clip(path).unwrap();
    let (mut before, mut world, mut largest) = (Vec::new(), Vec::new(), 0.0f64);
    for f in 0..clip.frames() {
        forward_kinematics(&clip.skeleton, clip.translations(f), clip.rotations(f), &mut world);
        for (a, b) in before.iter().zip(&world) {
            let (_, pa): &(mps_model::DQuat, mps_model::DVec3) = a;
            largest = largest.max(pa.distance(b.1));
        }
        std::mem::swap(&mut before, &mut world);
    }
    largest
}

#[test]
fn roots_above_the_hips_walk_as_the_plain_skeleton_does() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let variants: [Variant; 3] = [
        ("plain", vec![], ""),
        ("two-roots", vec![("Reference", SIX), ("Middle", SIX)], "0 0 0 0 0 0 0 0 0 0 0 0 "),
        ("bare-root", vec![("Reference", "CHANNELS 0")], ""),
    ];
    for (name, roots, prefix) in &variants {
        std::fs::create_dir(dir.join(name)).unwrap();
        for w in WALKS {
            std::fs::write(dir.join(name).join(w), wrapped(w, roots, prefix)).unwrap();
        }
    }
    for route in ["circle:radius=2,direction=cw", "polyline:0,0;2,3;0,6;2,9"] {
        let (plain, _) = run(dir, "plain", route);
        for (name, ..) in &variants[1..] {
            let (e, bvh) = run(dir, name, route);
            // The plain skeleton's root is its pelvis; a root above it that can move is
            // put on the route, and the pelvis sways about it as the plain one does.
            let mut keys = vec!["pelvis_route_mean_m", "route_coverage", "foot_skate_m_per_s", "max_root_step_m"];
            if *name == "two-roots" {
                assert!(num(&e, "route_mean_m") < 1e-3, "{name}, {route}: the root is off the route: {e}");
            } else {
                keys.extend(["route_mean_m", "route_end_m"]);
            }
            for key in keys {
                assert!((num(&e, key) - num(&plain, key)).abs() < 2e-3, "{name}, {route}, {key}: {e} against {plain}");
            }
            assert!(num(&e, "max_joint_jump_rad") <= num(&plain, "max_joint_jump_rad") + 0.02, "{name}, {route}");
            // No joint jumps between frames: the largest world step is a swinging foot's.
            let (step, plain_step) = (
                largest_world_step(&dir.join(format!("{name}-out.bvh"))),
                largest_world_step(&dir.join("plain-out.bvh")),
            );
            assert!(
                step < plain_step + 0.01,
                "{name}, {route}: a joint moves {step} m in a frame ({plain_step} plain)"
            );
            let glb_step = largest_world_step(&dir.join(format!("{name}-out.glb")));
            assert!(glb_step < plain_step + 0.01, "{name}, {route}: GLB {glb_step} m in a frame");
            if *name == "bare-root" {
                assert!(bvh.contains("ROOT Reference\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n"), "{}", &bvh[..200]);
            }
        }
    }
}

#[test]
fn a_z_up_clip_is_measured_and_converted_as_the_y_up_one() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // A root turned +90° about x carries +y to +z.
    let zup = wrapped("walk_normal.bvh", &[("ZUp", "CHANNELS 3 Xrotation Yrotation Zrotation")], "90 0 0 ");
    std::fs::write(dir.join("zup.bvh"), zup).unwrap();
    let plain = fixture("walks/walk_normal.bvh");
    let eval = |clip: &str, extra: &[&str]| {
        let mut args = vec!["eval", clip, "--json"];
        args.extend(extra);
        json_of(&mps(dir, &args))
    };
    let (y, z) = (eval(&plain, &[]), eval("zup.bvh", &[]));
    for key in ["mean_speed_m_per_s", "root_displacement_m", "foot_skate_m_per_s", "contact_fraction"] {
        assert!((num(&y, key) - num(&z, key)).abs() < 1e-6, "{key}: {z} against {y}");
    }
    assert!(z["notes"].to_string().contains("z-up"), "{z}");
    let kept = eval("zup.bvh", &["--up", "y"]);
    assert!(num(&kept, "root_displacement_m") < 0.5 * num(&y, "root_displacement_m"), "--up y keeps z up: {kept}");
    // Extract turns it; forced to y up, it warns that the motion would lie on its side.
    let auto = mps(dir, &["extract", "zup.bvh", "-o", "z.mpslib"]);
    assert_eq!((auto.status.code(), stderr(&auto)), (Some(0), String::new()));
    let forced = mps(dir, &["extract", "zup.bvh", "--up", "y", "-o", "z.mpslib"]);
    assert_eq!(forced.status.code(), Some(0));
    assert!(stderr(&forced).starts_with("warning: --up y, but zup.bvh's body stands along z"), "{}", stderr(&forced));
    // A GLB is y up whatever the input's axes.
    json_of(&mps(dir, &["convert", &plain, "-o", "y.glb", "--json"]));
    json_of(&mps(dir, &["convert", "zup.bvh", "-o", "z.glb", "--json"]));
    let hips = |p: &str| {
        let clip = mps_io::read_clip(&dir.join(p)).unwrap();
        let h = clip.skeleton.joints().iter().position(|j| j.name == "Hips").unwrap();
        let mut world = Vec::new();
        (0..clip.frames())
            .step_by(20)
            .map(|f| {
                forward_kinematics(&clip.skeleton, clip.translations(f), clip.rotations(f), &mut world);
                world[h].1
            })
            .collect::<Vec<_>>()
    };
    for (a, b) in hips("y.glb").iter().zip(hips("z.glb")) {
        assert!(a.distance(b) < 1e-4, "{a} against {b}");
    }
}

#[test]
fn a_skeleton_without_feet_by_name_gets_a_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // Every joint renamed j0, j1, …: nothing says which are the feet.
    let text = std::fs::read_to_string(fixture("walks/walk_normal.bvh")).unwrap();
    let mut k = 0;
    let renamed: Vec<String> = text
        .lines()
        .map(|l| match l.trim_start().split_once(' ') {
            Some((kw @ ("ROOT" | "JOINT"), _)) => {
                k += 1;
                format!("{}{kw} j{}", &l[..l.len() - l.trim_start().len()], k - 1)
            }
            _ => l.to_string(),
        })
        .collect();
    std::fs::write(dir.join("generic.bvh"), renamed.join("\n") + "\n").unwrap();
    let o = mps(dir, &["extract", "generic.bvh", "-o", "l.mpslib"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("warning: no foot joints found by name"), "{}", stderr(&o));
    let quiet = mps(dir, &["extract", "generic.bvh", "-o", "l.mpslib", "-q"]);
    assert_eq!((quiet.status.code(), stderr(&quiet)), (Some(0), String::new()));
    let named = mps(dir, &["extract", "generic.bvh", "-o", "l.mpslib", "--feet", "j16,j20"]);
    assert_eq!((named.status.code(), stderr(&named)), (Some(0), String::new()));
}
