//! The metrics on hand-built motions whose answers are known.

use mps_eval::{evaluate, EvalConfig, EvalError, Report, Route, Scale};
use mps_model::skeleton::{Joint, Skeleton};
use mps_model::{Clip, DQuat, DVec3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

const FPS: f64 = 30.0;

fn joint(name: &str, parent: Option<usize>, offset: [f64; 3]) -> Joint {
    Joint { name: name.into(), parent, offset: DVec3::from_array(offset), channels: vec![], end_site: None }
}

/// A 1.7 m biped in metres: hips (joint 0) 0.9 m up, two legs ending in toes at the
/// ground, a head.
fn biped() -> Skeleton {
    Skeleton::new(vec![
        joint("Hips", None, [0.0, 0.0, 0.0]),
        joint("LeftUpLeg", Some(0), [0.1, 0.0, 0.0]),
        joint("LeftFoot", Some(1), [0.0, -0.85, 0.0]),
        joint("LeftToeBase", Some(2), [0.0, -0.05, 0.1]),
        joint("RightUpLeg", Some(0), [-0.1, 0.0, 0.0]),
        joint("RightFoot", Some(4), [0.0, -0.85, 0.0]),
        joint("RightToeBase", Some(5), [0.0, -0.05, 0.1]),
        joint("Head", Some(0), [0.0, 0.8, 0.0]),
    ])
    .unwrap()
}

const LEFT_FOOT: usize = 2;
const RIGHT_FOOT: usize = 5;

/// A clip of `skeleton` with identity rotations, every joint at its offset, the root at
/// `root[f]` in frame `f`, then `edit` applied to each frame's translations and
/// rotations.
fn clip_with(skeleton: Skeleton, root: &[DVec3], mut edit: impl FnMut(usize, &mut [DVec3], &mut [DQuat])) -> Clip {
    let joints = skeleton.len();
    let offsets: Vec<DVec3> = skeleton.joints().iter().map(|j| j.offset).collect();
    let (mut t, mut r) = (Vec::new(), Vec::new());
    for (f, p) in root.iter().enumerate() {
        let mut tf = offsets.clone();
        tf[0] = *p;
        let mut rf = vec![DQuat::IDENTITY; joints];
        edit(f, &mut tf, &mut rf);
        t.extend(tf);
        r.extend(rf);
    }
    Clip::new("test", skeleton, 1.0 / FPS, t, r).unwrap()
}

fn clip(root: &[DVec3]) -> Clip {
    clip_with(biped(), root, |_, _, _| {})
}

/// The root 0.9 m up, moving along +z at `speed` for `frames` frames.
fn straight(speed: f64, frames: usize) -> Vec<DVec3> {
    (0..frames).map(|f| DVec3::new(0.0, 0.9, speed * f as f64 / FPS)).collect()
}

fn eval(clip: &Clip, route: Option<&str>) -> Report {
    let route = route.map(|r| Route::parse(r).unwrap());
    evaluate(clip, route.as_ref(), &EvalConfig::default()).unwrap()
}

fn near(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn dragged_feet_skate_at_the_drag_speed() {
    let r = eval(&clip(&straight(0.3, 61)), None);
    assert_eq!(r.feet, Some(["LeftToeBase".to_string(), "RightToeBase".to_string()]));
    assert!(near(r.foot_skate_m_per_s.unwrap(), 0.3, 0.003), "{r:?}");
    assert_eq!(r.foot_skate_ratio, Some(0.0));
    assert_eq!(r.contact_fraction, Some(1.0));
    let fast = eval(&clip(&straight(0.6, 61)), None);
    assert!(near(fast.foot_skate_m_per_s.unwrap(), 0.6, 1e-9));
    assert_eq!(fast.foot_skate_ratio, Some(1.0));
}

/// Feet that are planted while in stance and lifted up to 20 cm while swinging,
/// alternating every 15 frames, under a root moving at 1.2 m/s.
#[test]
fn planted_feet_do_not_skate() {
    let speed = 1.2;
    let root = straight(speed, 91);
    let half_cycle = 15;
    let stride_m = speed * 2.0 * half_cycle as f64 / FPS;
    let c = clip_with(biped(), &root, |f, t, _| {
        for (side, foot) in [(0usize, LEFT_FOOT), (1, RIGHT_FOOT)] {
            let k = f / half_cycle + side;
            let planted_z = (k / 2) as f64 * stride_m;
            let u = (f % half_cycle) as f64 / half_cycle as f64;
            let (y, z) = match k % 2 {
                0 => (0.0, planted_z),
                _ => (0.2 * (PI * u).sin(), planted_z + stride_m * u),
            };
            // No rotations: toe = hips + (±0.1, 0, 0) + t[foot] + (0, −0.05, 0.1), and the
            // toe should be at (±0.1, y, z).
            t[foot] = DVec3::new(0.0, y - 0.85, z - 0.1 - root[f].z);
        }
    });
    let r = eval(&c, None);
    let skate = r.foot_skate_m_per_s.unwrap();
    assert!(skate < 1e-9, "{skate}");
    assert_eq!(r.foot_skate_ratio, Some(0.0));
    // Each foot is low during its stance (about half the steps).
    let contact = r.contact_fraction.unwrap();
    assert!((0.4..0.6).contains(&contact), "{contact}");
    assert!(near(r.mean_speed_m_per_s, speed, 1e-9));
}

#[test]
fn a_teleport_is_the_largest_root_step() {
    let mut root = straight(0.0, 30);
    for p in &mut root[10..] {
        p.x += 1.0;
    }
    let r = eval(&clip(&root), None);
    assert!(near(r.max_root_step_m, 1.0, 1e-12));
    assert_eq!(r.max_root_step_frame, 10);
    assert!(near(r.root_path_m, 1.0, 1e-12));
}

#[test]
fn constant_speed_gives_that_mean_speed() {
    let r = eval(&clip(&straight(1.4, 46)), None);
    assert!(near(r.mean_speed_m_per_s, 1.4, 1e-12));
    assert!(near(r.root_path_m, 1.4 * 1.5, 1e-12));
    assert!(near(r.root_displacement_m, 1.4 * 1.5, 1e-12));
    assert!(near(r.max_root_step_m, 1.4 / FPS, 1e-12));
    assert_eq!(r.frames, 46);
    assert!(near(r.duration_s, 46.0 / FPS, 1e-12));
    assert!(near(r.height_m, 1.7, 1e-9));
    assert_eq!((r.scale, r.unit.as_str()), (1.0, "m"));
    assert_eq!(r.root_joint, "Hips");
    assert_eq!(r.route_mean_m, None);
    assert_eq!(r.route_coverage, None);
}

/// The root on p(θ) = (R − R cos θ, R sin θ), θ from 0 to 2π·laps over `frames` frames.
fn on_circle(radius: f64, laps: f64, frames: usize) -> Vec<DVec3> {
    (0..frames)
        .map(|f| {
            let th = TAU * laps * f as f64 / (frames - 1) as f64;
            DVec3::new(radius - radius * th.cos(), 0.9, radius * th.sin())
        })
        .collect()
}

#[test]
fn walking_the_circle_follows_it_all_the_way() {
    let r = eval(&clip(&on_circle(3.0, 1.0, 400)), Some("circle:radius=3"));
    assert!(r.route_mean_m.unwrap() < 1e-4, "{r:?}");
    assert!(r.route_max_m.unwrap() < 1e-4);
    assert!(r.route_end_m.unwrap() < 1e-9);
    assert!(r.route_coverage.unwrap() > 0.999, "{:?}", r.route_coverage);
    assert!(near(r.route_length_m.unwrap(), TAU * 3.0, 1e-9));
    assert!(near(r.heading_change_rad, 0.0, 1e-12), "the root does not rotate");
}

#[test]
fn laps_of_a_multi_turn_circle_are_told_apart() {
    let one_lap = clip(&on_circle(3.0, 1.0, 400));
    let r = eval(&one_lap, Some("circle:radius=3,turns=2"));
    assert!(near(r.route_coverage.unwrap(), 0.5, 1e-3), "{:?}", r.route_coverage);
    let two_laps = clip(&on_circle(3.0, 2.0, 800));
    let r = eval(&two_laps, Some("circle:radius=3,turns=2"));
    assert!(r.route_coverage.unwrap() > 0.999);
    assert!(r.route_mean_m.unwrap() < 1e-4);
}

#[test]
fn half_a_line_covers_half() {
    let r = eval(&clip(&straight(1.0, 151)), Some("line:length=10"));
    assert!(near(r.route_coverage.unwrap(), 0.5, 1e-9), "{:?}", r.route_coverage);
    assert!(r.route_max_m.unwrap() < 1e-12);
    assert!(near(r.route_end_m.unwrap(), 5.0, 1e-9));
}

#[test]
fn offset_paths_measure_their_offset() {
    let root: Vec<DVec3> = straight(1.0, 31)
        .iter()
        .enumerate()
        .map(|(f, p)| *p + DVec3::new(if f % 2 == 0 { 0.1 } else { 0.3 }, 0.0, 0.0))
        .collect();
    let r = eval(&clip(&root), Some("line:length=1"));
    assert!(near(r.route_mean_m.unwrap(), (16.0 * 0.1 + 15.0 * 0.3) / 31.0, 1e-9));
    assert!(near(r.route_max_m.unwrap(), 0.3, 1e-12));
    assert!(near(r.route_p95_m.unwrap(), 0.3, 1e-12));
}

#[test]
fn a_root_on_the_route_with_swaying_hips_reports_both() {
    // A ground-level trajectory joint above the biped, on the line; the hips 0.1 m and
    // 0.3 m to its side on alternate frames.
    let mut joints = vec![joint("Trajectory", None, [0.0, 0.0, 0.0])];
    for j in biped().joints() {
        joints.push(Joint { parent: Some(j.parent.map_or(0, |p| p + 1)), ..j.clone() });
    }
    let sk = Skeleton::new(joints).unwrap();
    let root: Vec<DVec3> = straight(1.0, 31).iter().map(|p| DVec3::new(0.0, 0.0, p.z)).collect();
    let c = clip_with(sk, &root, |f, t, _| t[1] = DVec3::new(if f % 2 == 0 { 0.1 } else { 0.3 }, 0.9, 0.0));
    let r = eval(&c, Some("line:length=1"));
    assert_eq!(r.root_joint, "Trajectory");
    assert!(r.route_mean_m.unwrap() < 1e-12, "{r:?}");
    assert!(near(r.pelvis_route_mean_m.unwrap(), (16.0 * 0.1 + 15.0 * 0.3) / 31.0, 1e-9), "{r:?}");
    // Where the root is the pelvis, the two are one figure.
    let plain = eval(&clip(&straight(1.0, 31)), Some("line:length=1"));
    assert_eq!(plain.pelvis_route_mean_m, plain.route_mean_m);
}

#[test]
fn rotation_changes() {
    // The root turns left a quarter turn over 31 frames; one frame the head snaps 0.5 rad.
    let c = clip_with(biped(), &straight(1.0, 31), |f, _, r| {
        r[0] = DQuat::from_rotation_y(FRAC_PI_2 * f as f64 / 30.0);
        if f == 12 {
            r[7] = DQuat::from_rotation_x(0.5);
        }
    });
    let r = eval(&c, None);
    assert!(near(r.heading_change_rad, FRAC_PI_2, 1e-9), "{}", r.heading_change_rad);
    assert!(near(r.max_joint_jump_rad, 0.5, 1e-9));
    assert_eq!(r.max_joint_jump_joint, "Head");
    assert_eq!(r.max_joint_jump_frame, 12);
}

#[test]
fn centimetres_give_the_same_metres() {
    let m = clip(&on_circle(3.0, 1.0, 120));
    let cm = m.scaled(100.0);
    let (a, b) = (eval(&m, Some("circle:radius=3")), eval(&cm, Some("circle:radius=3")));
    assert_eq!((b.scale, b.unit.as_str()), (0.01, "cm"));
    let figures = |r: &Report| {
        [
            r.height_m,
            r.root_path_m,
            r.mean_speed_m_per_s,
            r.max_root_step_m,
            r.foot_skate_m_per_s.unwrap(),
            r.foot_skate_ratio.unwrap(),
            r.contact_fraction.unwrap(),
            r.route_mean_m.unwrap(),
            r.route_max_m.unwrap(),
            r.route_coverage.unwrap(),
        ]
    };
    for (x, y) in figures(&a).iter().zip(figures(&b)) {
        assert!(near(*x, y, 1e-9 * (1.0 + x.abs())), "{x} vs {y}");
    }
    // An explicit scale overrides detection.
    let cfg = EvalConfig { scale: Scale::MetresPerUnit(0.01), ..EvalConfig::default() };
    let r = evaluate(&cm, None, &cfg).unwrap();
    assert!(near(r.height_m, 1.7, 1e-9) && r.unit == "cm");
}

#[test]
fn a_static_joint_zero_hands_the_root_to_the_pelvis() {
    // Bandai Namco style: joint_Root stays at the origin, Hips below it travels.
    let mut joints = vec![joint("joint_Root", None, [0.0; 3])];
    for j in biped().joints() {
        joints.push(Joint { parent: Some(j.parent.map_or(0, |p| p + 1)), ..j.clone() });
    }
    let skeleton = Skeleton::new(joints).unwrap();
    let hips = straight(1.0, 31);
    let c = clip_with(skeleton, &vec![DVec3::ZERO; 31], |f, t, _| t[1] = hips[f]);
    let r = eval(&c, Some("line:length=2"));
    assert_eq!(r.root_joint, "Hips");
    assert!(near(r.mean_speed_m_per_s, 1.0, 1e-12));
    assert!(near(r.route_coverage.unwrap(), 0.5, 1e-9));
    assert!(r.notes.iter().any(|n| n.contains("joint_Root")), "{:?}", r.notes);
}

#[test]
fn one_frame_is_an_error() {
    let e = evaluate(&clip(&straight(1.0, 1)), None, &EvalConfig::default()).unwrap_err();
    assert_eq!(e, EvalError::TooFewFrames { name: "test".into(), frames: 1 });
    assert!(e.to_string().contains("needs at least 2 frames"), "{e}");
}

#[test]
fn no_feet_gives_nulls_and_says_why() {
    let skeleton = Skeleton::new(vec![
        joint("pelvis", None, [0.0; 3]),
        joint("leg_a", Some(0), [0.1, -0.9, 0.0]),
        joint("leg_b", Some(0), [-0.1, -0.9, 0.0]),
        joint("head", Some(0), [0.0, 0.8, 0.0]),
    ])
    .unwrap();
    let c = clip_with(skeleton, &straight(1.0, 20), |_, _, _| {});
    let r = eval(&c, None);
    assert_eq!(r.feet, None);
    assert_eq!(r.foot_skate_m_per_s, None);
    assert_eq!(r.foot_skate_ratio, None);
    assert_eq!(r.contact_fraction, None);
    assert!(r.notes.iter().any(|n| n.contains("no left or right foot")), "{:?}", r.notes);
    let json: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
    assert!(json["foot_skate_m_per_s"].is_null() && json["feet"].is_null());
}

#[test]
fn named_feet_override_and_unknown_names_fail() {
    let cfg = |l: &str, r: &str| EvalConfig { feet: Some((l.into(), r.into())), ..EvalConfig::default() };
    let c = clip(&straight(0.3, 31));
    let r = evaluate(&c, None, &cfg("LeftFoot", "rightfoot")).unwrap();
    assert_eq!(r.feet, Some(["LeftFoot".to_string(), "RightFoot".to_string()]));
    // The foot joints are 5 cm above the ground: still in contact (below 2 cm of their
    // own level) and dragged at 0.3 m/s.
    assert!(near(r.foot_skate_m_per_s.unwrap(), 0.3, 1e-9));
    let e = evaluate(&c, None, &cfg("LeftFoot", "RightPaw")).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("\"RightPaw\"") && msg.contains("right foot"), "{msg}");
    assert!(msg.contains("LeftToeBase"), "suggests the foot joints: {msg}");
}

#[test]
fn bad_settings_are_refused() {
    let c = clip(&straight(1.0, 5));
    for s in [0.0, -1.0, f64::NAN] {
        let cfg = EvalConfig { scale: Scale::MetresPerUnit(s), ..EvalConfig::default() };
        let e = evaluate(&c, None, &cfg).unwrap_err();
        assert!(e.to_string().contains("scale must be a positive"), "{e}");
    }
    let cfg = EvalConfig { contact_height_m: -0.01, ..EvalConfig::default() };
    let e = evaluate(&c, None, &cfg).unwrap_err().to_string();
    assert!(e.contains("contact_height_m"), "{e}");
}

#[test]
fn json_has_every_spec_key_and_the_table_reads() {
    let r = eval(&clip(&straight(1.0, 31)), Some("line:length=2"));
    let json: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
    for key in [
        "frames",
        "fps",
        "duration_s",
        "route_mean_m",
        "route_p95_m",
        "route_max_m",
        "route_end_m",
        "route_coverage",
        "foot_skate_m_per_s",
        "foot_skate_ratio",
        "max_root_step_m",
        "max_joint_jump_rad",
        "scale",
        "unit",
        "height_m",
        "root_path_m",
        "contact_fraction",
        "feet",
        "mean_speed_m_per_s",
        "root_joint",
        "heading_change_rad",
        "notes",
    ] {
        assert!(json.get(key).is_some(), "missing {key}");
        assert!(!json[key].is_null(), "{key} is null");
    }
    let no_route = eval(&clip(&straight(1.0, 31)), None);
    let json: serde_json::Value = serde_json::from_str(&no_route.to_json()).unwrap();
    assert!(json["route_mean_m"].is_null() && json["route_coverage"].is_null());
    let table = r.to_table();
    assert!(table.lines().any(|l| l.starts_with("mean speed") && l.contains("1.000") && l.ends_with("m/s")), "{table}");
    assert!(table.contains("route coverage"));
    assert!(!no_route.to_table().contains("route coverage"));
}

proptest! {
    /// A rigid figure sliding over the ground at a constant velocity: its mean speed and
    /// its feet's skate are that speed, whatever the direction, unit and frame rate.
    #[test]
    fn sliding_figure(vx in -2.0f64..2.0, vz in -2.0f64..2.0, unit in prop::sample::select(vec![1.0, 100.0, 1000.0, 1.0 / 0.0254])) {
        let v = DVec3::new(vx, 0.0, vz);
        let root: Vec<DVec3> = (0..40).map(|f| DVec3::new(0.0, 0.9, 0.0) + v * (f as f64 / FPS)).collect();
        let c = clip(&root).scaled(unit);
        let r = eval(&c, None);
        let speed = v.length();
        prop_assert!(near(r.mean_speed_m_per_s, speed, 1e-9 * (1.0 + speed)));
        prop_assert!(near(r.foot_skate_m_per_s.unwrap(), speed, 1e-9 * (1.0 + speed)));
        prop_assert!(near(r.height_m, 1.7, 1e-9));
    }
}

#[test]
fn a_leading_t_pose_is_left_out() {
    // Frame 0: every joint at rest, at the origin (as CMU's converter writes it); then a
    // walk with every joint bent a little.
    let mut root = straight(1.0, 31);
    root[0] = DVec3::ZERO;
    let c = clip_with(biped(), &root, |f, _, r| {
        if f > 0 {
            r.iter_mut().for_each(|q| *q = DQuat::from_rotation_x(0.05));
        }
    });
    let r = eval(&c, None);
    assert_eq!(r.skipped_frames, 1);
    assert_eq!(r.frames, 30, "the frames measured, beside the one skipped");
    assert!(near(r.duration_s, 30.0 / FPS, 1e-12));
    assert!(r.max_root_step_m < 0.05, "{r:?}");
    assert!(r.max_joint_jump_rad < 1e-12);
    assert!(r.notes.iter().any(|n| n.contains("rest pose")), "{:?}", r.notes);
    let keep = EvalConfig { skip_rest_pose_frames: false, ..EvalConfig::default() };
    let r = evaluate(&c, None, &keep).unwrap();
    assert_eq!((r.skipped_frames, r.frames), (0, 31));
    assert!(near(r.max_root_step_m, (0.81f64 + 1.0 / 900.0).sqrt(), 1e-9) && r.max_root_step_frame == 1);
}
