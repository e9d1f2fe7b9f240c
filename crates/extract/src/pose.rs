//! The pose matrix of paper §3.1 and the body's ground trajectory.
//!
//! The paper writes a frame as `F_t = (T_root, Q_root, Q_1 … Q_n)` and stacks frames into
//! a `T × D` matrix. Taken literally, the root's absolute ground position and heading
//! grow without bound over a clip and swamp every joint rotation in the SVD. So the root
//! part is expressed relative to the clip's own progress (docs/DECISIONS.md):
//!
//! - the hips' ground velocity in the body's heading frame (forward and lateral), and
//!   its yaw rate, in body heights per second and radians per second;
//! - the hips' height above its clip mean, in body heights;
//! - the hips' world rotation with the heading taken out (tilt and roll), as a rotation
//!   vector;
//! - every joint below the hips: its local rotation as a rotation vector, continuous over
//!   time ([`mps_model::rotation::rotvec_continuous`]).
//!
//! Joints above the hips (a static `joint_Root` above Bandai's `Hips`) carry no pose.
//! All columns are centred on their clip mean before the SVD; no other scaling is
//! applied, so radians weigh as radians.

use mps_model::rotation::{quat_to_rotvec, rotvec_continuous};
use mps_model::{Clip, DQuat, DVec3};

/// The body's position and facing on the ground at each frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// Hips ground position x, metres.
    pub x: f64,
    /// Hips ground position z, metres.
    pub z: f64,
    /// Facing (yaw from +z towards +x), radians, continuous.
    pub heading_rad: f64,
    /// Hips height, metres.
    pub height_m: f64,
}

/// What defines the body's facing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Facing {
    /// From the two hip joints: forward = (left − right) × up.
    HipJoints {
        /// Left hip joint.
        left: usize,
        /// Right hip joint.
        right: usize,
    },
    /// The hips' world yaw plus a fixed offset (used when no legs are known).
    HipsYaw {
        /// Added to the hips' yaw.
        offset_rad: f64,
    },
}

/// The ground trajectory of `hips` under `facing`, with continuous heading.
pub fn ground_track(clip: &Clip, hips: usize, facing: Facing) -> Vec<Ground> {
    let mut out: Vec<Ground> = Vec::with_capacity(clip.frames());
    let mut prev_heading: Option<f64> = None;
    for f in 0..clip.frames() {
        let xf = clip.world_transforms(f);
        let (q, p) = xf[hips];
        let raw = match facing {
            Facing::HipJoints { left, right } => {
                mps_model::body::facing_from_hips(xf[left].1, xf[right].1).unwrap_or(0.0)
            }
            Facing::HipsYaw { offset_rad } => mps_model::rotation::yaw_of(q) + offset_rad,
        };
        let heading = match prev_heading {
            None => mps_model::rotation::wrap_angle(raw),
            Some(h) => h + mps_model::rotation::wrap_angle(raw - h),
        };
        prev_heading = Some(heading);
        out.push(Ground { x: p.x, z: p.z, heading_rad: heading, height_m: p.y });
    }
    out
}

/// The joints whose rotations enter the pose matrix: the hips' descendants.
pub fn pose_joints(clip: &Clip, hips: usize) -> Vec<usize> {
    let sk = &clip.skeleton;
    (0..sk.len())
        .filter(|&j| {
            let mut k = j;
            while let Some(p) = sk.joints()[k].parent {
                if p == hips {
                    return true;
                }
                k = p;
            }
            false
        })
        .collect()
}

/// The centred pose matrix, row-major `frames × dims`, and `dims`.
pub fn pose_matrix(clip: &Clip, hips: usize, ground: &[Ground], height_m: f64) -> (Vec<f64>, usize) {
    let joints = pose_joints(clip, hips);
    let n = clip.frames();
    let dims = 4 + 3 + 3 * joints.len();
    let fps = clip.fps();
    let h = height_m.max(1e-6);
    let mut m = vec![0.0; n * dims];
    let mut prev = vec![DVec3::ZERO; 1 + joints.len()];
    for f in 0..n {
        let row = &mut m[f * dims..(f + 1) * dims];
        // Ground velocity by central differences (one-sided at the ends), in the heading
        // frame of this frame.
        let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
        let span = (b - a).max(1) as f64 / fps;
        let (g, ga, gb) = (ground[f], ground[a], ground[b]);
        let (dx, dz) = ((gb.x - ga.x) / span, (gb.z - ga.z) / span);
        let (s, c) = g.heading_rad.sin_cos();
        row[0] = (dx * s + dz * c) / h; // forward
        row[1] = (dx * c - dz * s) / h; // lateral, towards the body's left
        row[2] = (gb.heading_rad - ga.heading_rad) / span;
        row[3] = g.height_m / h;
        let hips_world = clip.world_transforms(f)[hips].0;
        let tilt = DQuat::from_rotation_y(-g.heading_rad) * hips_world;
        let v = if f == 0 { quat_to_rotvec(tilt) } else { rotvec_continuous(prev[0], tilt) };
        prev[0] = v;
        row[4..7].copy_from_slice(&v.to_array());
        let rots = clip.rotations(f);
        for (k, &j) in joints.iter().enumerate() {
            let v = if f == 0 { quat_to_rotvec(rots[j]) } else { rotvec_continuous(prev[k + 1], rots[j]) };
            prev[k + 1] = v;
            row[7 + 3 * k..10 + 3 * k].copy_from_slice(&v.to_array());
        }
    }
    centre_columns(&mut m, dims);
    (m, dims)
}

fn centre_columns(m: &mut [f64], dims: usize) {
    let n = m.len() / dims;
    for c in 0..dims {
        let mean = (0..n).map(|f| m[f * dims + c]).sum::<f64>() / n as f64;
        for f in 0..n {
            m[f * dims + c] -= mean;
        }
    }
}
