//! Tests of whole clips against the project's quality measures (docs/CLI.md#metrics).

use crate::*;
use mps_model::rotation::{angle_between, wrap_angle, yaw_of};
use mps_model::Clip;

/// Contact statistics of one foot point, as docs/CLI.md#metrics defines `foot_skate_m_per_s`.
#[derive(Debug, Clone, Copy)]
struct Contact {
    /// Sum of horizontal speeds over contact frames, m/s.
    speed_sum: f64,
    /// Contact frames.
    frames: usize,
    /// Frames measured (all but the last).
    of: usize,
}

impl Contact {
    fn fraction(&self) -> f64 {
        self.frames as f64 / self.of as f64
    }
}

/// A joint's world positions over the clip.
fn track(clip: &Clip, joint: usize) -> Vec<glam::DVec3> {
    (0..clip.frames()).map(|f| clip.world_points(f)[joint]).collect()
}

/// The foot point's contacts: its ground level is the 5th percentile of its height; it
/// is in contact from frame f to f + 1 when it is under 2 cm above that level in both.
fn contact(clip: &Clip, joint: usize) -> Contact {
    let points = track(clip, joint);
    let mut heights: Vec<f64> = points.iter().map(|p| p.y).collect();
    heights.sort_by(f64::total_cmp);
    let level = heights[((heights.len() - 1) as f64 * 0.05).round() as usize] + 0.02;
    let mut c = Contact { speed_sum: 0.0, frames: 0, of: points.len() - 1 };
    for w in points.windows(2) {
        if w[0].y < level && w[1].y < level {
            c.speed_sum += (w[1] - w[0]).with_y(0.0).length() * clip.fps();
            c.frames += 1;
        }
    }
    c
}

/// Mean skate of both toes (pooled over their contact frames) and each toe's contact fraction.
fn skate(clip: &Clip) -> (f64, [f64; 2]) {
    let toes = ["LeftToeBase", "RightToeBase"].map(|n| clip.skeleton.find(n).unwrap());
    let c = toes.map(|j| contact(clip, j));
    let mean = (c[0].speed_sum + c[1].speed_sum) / (c[0].frames + c[1].frames) as f64;
    (mean, [c[0].fraction(), c[1].fraction()])
}

fn mean_root_speed(clip: &Clip) -> f64 {
    let n = clip.frames();
    let path: f64 =
        (1..n).map(|f| (clip.root_translation(f) - clip.root_translation(f - 1)).with_y(0.0).length()).sum();
    path / ((n - 1) as f64 * clip.frame_time_s)
}

fn max_joint_jump(clip: &Clip) -> f64 {
    let mut worst: f64 = 0.0;
    for f in 1..clip.frames() {
        for (a, b) in clip.rotations(f - 1).iter().zip(clip.rotations(f)) {
            worst = worst.max(angle_between(*a, *b));
        }
    }
    worst
}

fn clip(speed: f64, turn: f64, seconds: f64) -> Clip {
    generate(&GaitParams { turn_rate_rad_per_s: turn, duration_s: seconds, seed: 11, ..GaitParams::walk(speed) })
}

#[test]
fn same_params_same_clip() {
    let p = GaitParams { turn_rate_rad_per_s: -0.3, seed: 5, ..GaitParams::default() };
    assert_eq!(generate(&p), generate(&p));
    let other = GaitParams { seed: 6, ..p.clone() };
    assert_ne!(generate(&p), generate(&other), "the seed matters");
}

#[test]
fn feet_are_planted() {
    let cases = [
        ("straight", clip(1.3, 0.0, 8.0)),
        ("arc", clip(1.3, 0.4, 8.0)),
        ("sharp arc", clip(1.1, -0.7, 8.0)),
        ("slow", clip(0.9, 0.0, 8.0)),
        ("brisk", clip(1.8, 0.0, 8.0)),
        ("feminine", generate(&GaitParams { style: Style::feminine(), duration_s: 8.0, ..GaitParams::walk(1.15) })),
    ];
    for (what, c) in &cases {
        let (skate, fractions) = skate(c);
        eprintln!("{what}: foot skate {skate:.4} m/s, contact {fractions:.3?}");
        assert!(skate < 0.05, "{what}: foot skate {skate} m/s");
        for f in fractions {
            assert!((0.3..=0.7).contains(&f), "{what}: contact fraction {f}");
        }
    }
}

#[test]
fn root_moves_at_the_asked_speed() {
    for (speed, turn) in [(0.9, 0.0), (1.3, 0.0), (1.8, 0.0), (1.3, 0.4), (1.1, -0.7)] {
        let c = clip(speed, turn, 8.0);
        let mean = mean_root_speed(&c);
        eprintln!("speed {speed} turn {turn}: mean root speed {mean:.3} m/s");
        assert!((mean / speed - 1.0).abs() < 0.1, "{mean} m/s for {speed}");
        if turn == 0.0 {
            let n = c.frames() - 1;
            let net = (c.root_translation(n) - c.root_translation(0)).with_y(0.0).length();
            let net_speed = net / (n as f64 * c.frame_time_s);
            assert!((net_speed / speed - 1.0).abs() < 0.05, "net {net_speed} m/s");
        }
    }
}

#[test]
fn standing_height_is_adult() {
    let h = mps_model::units::standing_height(&generate(&GaitParams::default()));
    eprintln!("default walk: standing height {h:.3} m");
    assert!((h - 1.75).abs() < 0.02, "height {h}");
    // Longer steps lower the pelvis a little, as they do in people.
    for c in demo_library() {
        let h = mps_model::units::standing_height(&c);
        eprintln!("{}: standing height {h:.3} m", c.name);
        assert!((h - 1.75).abs() < 0.05, "height {h}");
        assert_eq!(mps_model::units::detect_unit(h).1, "m");
    }
}

#[test]
fn an_arc_turns_by_rate_times_duration() {
    for turn in [0.4, -0.7, 0.25] {
        let c = clip(1.2, turn, 8.0);
        let head = c.skeleton.find("Head").unwrap();
        let (mut total, mut prev) = (0.0, yaw_of(c.world_transforms(0)[head].0));
        for f in 1..c.frames() {
            let yaw = yaw_of(c.world_transforms(f)[head].0);
            total += wrap_angle(yaw - prev);
            prev = yaw;
        }
        let expected = turn * (c.frames() - 1) as f64 * c.frame_time_s;
        eprintln!("turn {turn}: heading change {total:.3} rad, expected {expected:.3}");
        assert!((total / expected - 1.0).abs() < 0.1);
        // The root stays near the circle of radius v / ω centred on the walker's side.
        let radius = 1.2 / turn;
        let centre = glam::DVec3::new(radius, 0.0, 0.0);
        for f in 0..c.frames() {
            let off = (c.root_translation(f) - centre).with_y(0.0).length() - radius.abs();
            assert!(off.abs() < 0.06, "frame {f} is {off} m off the circle");
        }
    }
}

#[test]
fn rotations_are_smooth_and_bones_rigid() {
    let clips = demo_library();
    for c in &clips {
        let jump = max_joint_jump(c);
        eprintln!("{}: max joint jump {jump:.3} rad/frame", c.name);
        assert!(jump < 0.3, "{}: {jump} rad", c.name);
    }
    // A 3 m/s run moves 10 cm a frame at 30 fps; captured runs jump about 0.34 rad.
    let run = generate(&GaitParams::run(3.0));
    let jump = max_joint_jump(&run);
    eprintln!("run: max joint jump {jump:.3} rad/frame");
    assert!(jump < 0.4, "run: {jump} rad");
    let c = &clips[4];
    for f in 0..c.frames() {
        let pts = c.world_points(f);
        for (i, j) in c.skeleton.joints().iter().enumerate().skip(1) {
            let d = (pts[i] - pts[j.parent.unwrap()]).length();
            assert!((d - j.offset.length()).abs() < 1e-9);
        }
    }
}

#[test]
fn feet_stay_above_the_ground() {
    for c in [clip(1.3, 0.0, 4.0), generate(&GaitParams::run(3.0))] {
        let lowest = (0..c.frames()).flat_map(|f| c.world_points(f)).map(|p| p.y).fold(f64::INFINITY, f64::min);
        assert!(lowest > -0.005 && lowest < 0.03, "{}: lowest point {lowest}", c.name);
    }
}

#[test]
fn a_run_has_flight_phases() {
    let c = generate(&GaitParams::run(3.0));
    let toes = ["LeftToeBase", "RightToeBase"].map(|n| c.skeleton.find(n).unwrap());
    let tracks = toes.map(|j| track(&c, j));
    let flight = (0..c.frames()).filter(|&f| tracks.iter().all(|t| t[f].y > crate::TOE_HEIGHT_M + 0.02)).count();
    let (skate, fractions) = skate(&c);
    eprintln!("run: flight {flight}/{} frames, skate {skate:.3}, contact {fractions:.3?}", c.frames());
    assert!(flight as f64 > 0.1 * c.frames() as f64);
    assert!((mean_root_speed(&c) / 3.0 - 1.0).abs() < 0.1);
}

#[test]
fn demo_clips_differ() {
    let clips = demo_library();
    assert!((6..=8).contains(&clips.len()));
    let frames: usize = clips.iter().map(Clip::frames).sum();
    eprintln!("demo library: {} clips, {frames} frames", clips.len());
    for (i, a) in clips.iter().enumerate() {
        for b in &clips[i + 1..] {
            assert_ne!(a.name, b.name);
            let n = a.frames().min(b.frames());
            let differ = (0..n)
                .map(|f| {
                    let pose: f64 =
                        a.rotations(f)[1..].iter().zip(&b.rotations(f)[1..]).map(|(x, y)| angle_between(*x, *y)).sum();
                    let root = (a.root_translation(f) - b.root_translation(f)).length();
                    pose + root
                })
                .sum::<f64>()
                / n as f64;
            assert!(differ > 0.05, "{} and {} differ by {differ}", a.name, b.name);
        }
    }
}

#[test]
fn libraries_are_prefix_stable_and_generate() {
    let spec = LibrarySpec { clips: 60, seconds_per_clip: 3.0, seed: 9, include_runs: true, fps: 30.0 };
    let all = library(&spec);
    let few = library(&LibrarySpec { clips: 5, ..spec.clone() });
    assert_eq!(&all[..5], &few[..]);
    assert!(all.iter().any(|c| c.name.starts_with("run")));
    let mut worst: f64 = 0.0;
    for c in &all {
        let (s, _) = skate(c);
        worst = worst.max(s);
        // Brisk walks (up to 1.8 m/s) straighten the knee before the heel strike about
        // as fast as captured ones do (0.3–0.37 rad a frame at 30 fps).
        let limit = if c.name.starts_with("run") { 0.4 } else { 0.35 };
        let jump = max_joint_jump(c);
        assert!(jump < limit, "{}: {jump} rad", c.name);
    }
    eprintln!("library of {}: worst foot skate {worst:.4} m/s", all.len());
    assert!(worst < 0.08);
}
