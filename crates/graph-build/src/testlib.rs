//! A small synthetic library for the unit tests: a hips with two three-joint legs, clips
//! of walking at different speeds, turn rates and gait phases, cut every 7–11 frames.

use mps_model::formats::library::{ClipFile, GroundFrame, LibraryFile, PrimitiveFile};
use mps_model::formats::skeleton::{BodyFile, SkeletonFile};
use mps_model::{DQuat, DVec3, Joint, Skeleton};

fn skeleton() -> Skeleton {
    let j = Joint::rotating_zxy;
    let down = |y: f64| DVec3::new(0.0, -y, 0.0);
    Skeleton::new(vec![
        j("Hips", None, DVec3::ZERO, None),
        j("LeftUpLeg", Some(0), DVec3::new(0.1, 0.0, 0.0), None),
        j("LeftLeg", Some(1), down(0.45), None),
        j("LeftFoot", Some(2), down(0.45), Some(DVec3::new(0.0, -0.05, 0.15))),
        j("RightUpLeg", Some(0), DVec3::new(-0.1, 0.0, 0.0), None),
        j("RightLeg", Some(4), down(0.45), None),
        j("RightFoot", Some(5), down(0.45), Some(DVec3::new(0.0, -0.05, 0.15))),
        j("Spine", Some(0), DVec3::new(0.0, 0.2, 0.0), Some(DVec3::new(0.0, 0.5, 0.0))),
    ])
    .unwrap_or_else(|e| panic!("test skeleton: {e}"))
}

/// One clip: `frames` frames walking at `speed` m/frame, turning `turn` rad/frame, gait
/// phase advancing `rate` rad/frame from `phase`.
fn clip(name: &str, frames: usize, speed: f64, turn: f64, rate: f64, phase: f64) -> ClipFile {
    let nj = 8;
    let (mut x, mut z, mut h) = (0.0, 0.0, 0.0f64);
    let (mut t, mut r, mut ground) = (Vec::new(), Vec::new(), Vec::new());
    for f in 0..frames {
        let ph = phase + rate * f as f64;
        let swing = 0.5 * ph.sin();
        let rots = [
            DQuat::from_rotation_y(h) * DQuat::from_rotation_z(0.05 * ph.cos()),
            DQuat::from_rotation_x(swing),
            DQuat::from_rotation_x(0.4 + 0.4 * (ph + 1.0).sin()),
            DQuat::from_rotation_x(0.1 * ph.cos()),
            DQuat::from_rotation_x(-swing),
            DQuat::from_rotation_x(0.4 - 0.4 * (ph + 1.0).sin()),
            DQuat::from_rotation_x(-0.1 * ph.cos()),
            DQuat::from_rotation_y(0.1 * ph.sin()),
        ];
        for (k, q) in rots.iter().enumerate() {
            r.push([q.x as f32, q.y as f32, q.z as f32, q.w as f32]);
            let p = if k == 0 { DVec3::new(x, 0.95, z) } else { DVec3::ZERO };
            t.push([p.x as f32, p.y as f32, p.z as f32]);
        }
        let height = 0.95 + 0.02 * (2.0 * ph).cos();
        ground.push(GroundFrame { x: x as f32, z: z as f32, heading_rad: h as f32, height_m: height as f32 });
        x += speed * h.sin();
        z += speed * h.cos();
        h += turn;
    }
    debug_assert_eq!(r.len(), frames * nj);
    ClipFile {
        name: name.into(),
        source_fingerprint: [0; 32],
        source_frames: frames as u32,
        skipped_frames: 0,
        source_fps: 30.0,
        metres_per_unit: 1.0,
        frames: frames as u32,
        translations: t,
        rotations: r,
        ground,
        contacts: vec![0; frames],
        facts: Default::default(),
        labels: mps_model::labels::labels_of(name),
    }
}

/// The test library: `clips` clips of 60–90 frames.
pub fn library(clips: usize) -> LibraryFile {
    tiled(clips, 1)
}

/// `copies` near-identical takes of each of `clips` clips (gait phase and speed varied by
/// a hair), named `clipC_K`, as a studio's repeated takes.
pub fn tiled(clips: usize, copies: usize) -> LibraryFile {
    let mut out = Vec::new();
    let mut primitives = Vec::new();
    for c in 0..clips {
        let k = c as f64;
        let frames = 60 + (c * 13) % 31;
        for copy in 0..copies {
            let (e, name) = (copy as f64, if copies == 1 { format!("clip{c}") } else { format!("clip{c}_{copy}") });
            let clip_index = out.len() as u32;
            out.push(clip(
                &name,
                frames,
                0.03 + 0.005 * k + 1e-4 * e,
                0.01 * (k - 2.0),
                0.35 + 0.02 * k,
                0.7 * k + 0.003 * e,
            ));
            let mut start = 0;
            let mut step = 7 + c % 5;
            while start < frames {
                let end = (start + step).min(frames);
                let end = if frames - end < 4 { frames } else { end };
                primitives.push(PrimitiveFile {
                    clip: clip_index,
                    start: start as u32,
                    end: end as u32,
                    fit_error: 0.0,
                });
                start = end;
                step = 7 + (step + 3) % 5;
            }
        }
    }
    LibraryFile {
        body: BodyFile {
            skeleton: SkeletonFile::from_skeleton(&skeleton()),
            fps: 30.0,
            hips: 0,
            hip_joints: Some([1, 4]),
            feet: Some([3, 6]),
        },
        params: Vec::new(),
        clips: out,
        primitives,
    }
}
