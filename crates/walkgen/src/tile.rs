//! Tiled libraries: slightly varied copies of real clips, the way repeated takes look.
//!
//! Copy `k` of a clip (every copy, copy 0 included: the original itself is never among
//! them) gets two variations, both drawn from a generator seeded by the library's seed,
//! the clip's stem and `k` alone, so a copy does not depend on the other clips or on the
//! number of copies:
//!
//! - a **time warp**: a speed factor drawn uniformly from `[1 − warp, 1 + warp]` (±10% by
//!   default). The clip is resampled at its own frame rate into
//!   `round((n − 1) / speed) + 1` frames that span the whole source, so it plays that much
//!   faster or slower; rotations are slerped (short way round), translations (the root
//!   motion, and any other position channels) interpolated linearly;
//! - a **per-joint rotation offset**: for every joint with three rotation channels, a
//!   fixed rotation about a uniformly random axis by `angle · u`, `u` uniform in
//!   `[0.5, 1.5]` (1.5° on average by default), composed onto the joint's local rotation
//!   in every frame (`q' = q · offset`, applied in the joint's own frame, like a marker
//!   or calibration difference between takes). Joints with one or two rotation channels
//!   get the offset added to their Euler angles instead, so that it survives being
//!   written back in their channel order; joints without rotation channels get none.
//!   Translations are never offset.
//!
//! [`copy_name`] appends the copy number as its own `_`-separated numeric token,
//! zero-padded to the width of the number of copies (`walk_001` copy 7 of 20 →
//! `walk_001_07`), so a style rule that drops trailing numeric tokens groups the copies
//! with their source.

use crate::rng::{splitmix64, SplitMix64};
use glam::{DQuat, DVec3};
use mps_model::rotation::{align_hemisphere, euler_to_quat, quat_to_euler};
use mps_model::skeleton::Channel;
use mps_model::Clip;

/// How the copies vary.
#[derive(Debug, Clone, PartialEq)]
pub struct TileSpec {
    /// Seed of the whole tiled library.
    pub seed: u64,
    /// Mean per-joint rotation offset, degrees (each is 0.5–1.5 times this).
    pub angle_deg: f64,
    /// Largest relative change of speed: speeds are uniform in `[1 − warp, 1 + warp]`.
    pub warp: f64,
}

impl Default for TileSpec {
    fn default() -> TileSpec {
        TileSpec { seed: 1, angle_deg: 1.5, warp: 0.1 }
    }
}

impl TileSpec {
    /// Checks the parameters: an angle in `[0, 45]` degrees and a warp in `[0, 0.5]`.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.angle_deg.is_finite() && (0.0..=45.0).contains(&self.angle_deg)) {
            return Err(format!("angle = {} degrees must be in [0, 45]", self.angle_deg));
        }
        if !(self.warp.is_finite() && (0.0..=0.5).contains(&self.warp)) {
            return Err(format!("warp = {} must be in [0, 0.5]", self.warp));
        }
        Ok(())
    }
}

/// The variation of one copy.
#[derive(Debug, Clone, PartialEq)]
pub struct Variation {
    /// Playback speed relative to the source (1.1 = 10% faster, fewer frames).
    pub speed: f64,
    /// Per joint, the rotation offset composed onto its local rotation (identity for a
    /// joint without three rotation channels).
    pub offsets: Vec<DQuat>,
    /// Per joint, Euler-angle offsets (radians, in channel order) for a joint with one or
    /// two rotation channels; zeros otherwise.
    pub euler_offsets: Vec<[f64; 3]>,
}

/// The name of copy `copy` of `stem` among `copies`: `stem_KK`, `KK` zero-padded to the
/// number of digits of `copies`.
pub fn copy_name(stem: &str, copy: usize, copies: usize) -> String {
    let width = copies.max(1).to_string().len();
    format!("{stem}_{copy:0width$}")
}

/// FNV-1a of a name: a stable 64-bit key (std's hasher may change between releases).
fn name_key(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The variation of copy `copy` of the clip named `stem` (on `clip`'s skeleton).
pub fn variation(clip: &Clip, stem: &str, copy: usize, spec: &TileSpec) -> Variation {
    let key = splitmix64(spec.seed ^ splitmix64(name_key(stem))) ^ splitmix64(0x7117_0000 ^ copy as u64);
    let mut rng = SplitMix64::new(splitmix64(key));
    let speed = rng.range(1.0 - spec.warp, 1.0 + spec.warp);
    let angle = spec.angle_deg.to_radians();
    let mut offsets = Vec::with_capacity(clip.joints());
    let mut euler_offsets = Vec::with_capacity(clip.joints());
    for joint in clip.skeleton.joints() {
        let n_rot = joint.channels.iter().filter(|c| matches!(c, Channel::Rotation(_))).count();
        // Every joint draws the same numbers whatever its channels, so the draws of the
        // later joints don't depend on them.
        let z = rng.range(-1.0, 1.0);
        let phi = rng.range(0.0, std::f64::consts::TAU);
        let size = angle * rng.range(0.5, 1.5);
        let signs = [rng.chance(0.5), rng.chance(0.5)];
        let r = (1.0 - z * z).max(0.0).sqrt();
        let axis = DVec3::new(r * phi.cos(), r * phi.sin(), z);
        match n_rot {
            3 => {
                offsets.push(DQuat::from_axis_angle(axis.normalize(), size));
                euler_offsets.push([0.0; 3]);
            }
            1 | 2 => {
                // Split the size over the present axes, with random signs.
                let each = size / (n_rot as f64).sqrt();
                let mut e = [0.0; 3];
                for (v, s) in e.iter_mut().zip(signs).take(n_rot) {
                    *v = if s { each } else { -each };
                }
                offsets.push(DQuat::IDENTITY);
                euler_offsets.push(e);
            }
            _ => {
                offsets.push(DQuat::IDENTITY);
                euler_offsets.push([0.0; 3]);
            }
        }
    }
    Variation { speed, offsets, euler_offsets }
}

/// Frames of a copy of an `n`-frame clip played at `speed`.
pub fn warped_frames(n: usize, speed: f64) -> usize {
    if n <= 1 {
        return n;
    }
    ((n - 1) as f64 / speed).round().max(1.0) as usize + 1
}

/// `clip` played at `variation.speed` with its joints offset: see the module notes.
pub fn apply(clip: &Clip, name: &str, variation: &Variation) -> Clip {
    let n = clip.frames();
    let joints = clip.joints();
    let m = warped_frames(n, variation.speed);
    let orders: Vec<_> = clip.skeleton.joints().iter().map(|j| j.rotation_order()).collect();
    let mut translations = Vec::with_capacity(m * joints);
    let mut rotations = Vec::with_capacity(m * joints);
    for i in 0..m {
        // Source position of frame i: the copy spans the source exactly, first to last.
        let p = if m > 1 { i as f64 * (n - 1) as f64 / (m - 1) as f64 } else { 0.0 };
        let f = (p.floor() as usize).min(n.saturating_sub(1));
        let g = (f + 1).min(n - 1);
        let t = p - f as f64;
        let (ta, tb) = (clip.translations(f), clip.translations(g));
        let (qa, qb) = (clip.rotations(f), clip.rotations(g));
        for j in 0..joints {
            translations.push(ta[j].lerp(tb[j], t));
            let q = if t == 0.0 { qa[j] } else { qa[j].slerp(align_hemisphere(qa[j], qb[j]), t).normalize() };
            let e = variation.euler_offsets[j];
            let q = if e == [0.0; 3] {
                q * variation.offsets[j]
            } else {
                let mut angles = quat_to_euler(orders[j], q);
                for (a, d) in angles.iter_mut().zip(e) {
                    *a += d;
                }
                euler_to_quat(orders[j], angles)
            };
            rotations.push(q);
        }
    }
    // The inputs came from a valid clip and every operation keeps values finite.
    Clip::new(name, clip.skeleton.clone(), clip.frame_time_s, translations, rotations)
        .unwrap_or_else(|e| unreachable!("a tiled copy of a valid clip is valid: {e}"))
}

/// Copy `copy` of `clip` (named `stem`) among `copies`, named by [`copy_name`].
pub fn tile_copy(clip: &Clip, stem: &str, copy: usize, copies: usize, spec: &TileSpec) -> (Clip, Variation) {
    let v = variation(clip, stem, copy, spec);
    (apply(clip, &copy_name(stem, copy, copies), &v), v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::rotation::angle_between;

    fn walk() -> Clip {
        crate::generate(&crate::GaitParams { duration_s: 2.0, ..crate::GaitParams::default() })
    }

    #[test]
    fn names_keep_the_stem_and_pad_the_copy() {
        assert_eq!(copy_name("dataset-1_walk_normal_001", 7, 20), "dataset-1_walk_normal_001_07");
        assert_eq!(copy_name("a", 0, 3), "a_0");
        assert_eq!(copy_name("a", 42, 165), "a_042");
        assert_eq!(copy_name("a", 9, 10), "a_09");
    }

    #[test]
    fn without_warp_every_frame_is_offset_by_the_same_rotation() {
        let clip = walk();
        let spec = TileSpec { warp: 0.0, ..TileSpec::default() };
        let (copy, v) = tile_copy(&clip, "walk", 3, 5, &spec);
        assert_eq!(v.speed, 1.0);
        assert_eq!(copy.frames(), clip.frames());
        assert_eq!(copy.all_translations(), clip.all_translations());
        for j in 0..clip.joints() {
            let first = angle_between(clip.rotations(0)[j], copy.rotations(0)[j]).to_degrees();
            assert!((0.75 - 1e-9..=2.25 + 1e-9).contains(&first), "joint {j}: {first}°");
            for f in 0..clip.frames() {
                let d = angle_between(clip.rotations(f)[j], copy.rotations(f)[j]).to_degrees();
                assert!((d - first).abs() < 1e-6, "joint {j} frame {f}: {d}° vs {first}°");
            }
        }
    }

    #[test]
    fn warp_resamples_within_ten_percent() {
        let clip = walk();
        let spec = TileSpec { angle_deg: 0.0, ..TileSpec::default() };
        for copy in 0..20 {
            let (c, v) = tile_copy(&clip, "walk", copy, 20, &spec);
            assert!((0.9..1.1).contains(&v.speed));
            assert_eq!(c.frames(), warped_frames(clip.frames(), v.speed));
            let n = clip.frames() - 1;
            let intervals = (n as f64 / 1.1).floor() as usize..=(n as f64 / 0.9).ceil() as usize;
            assert!(intervals.contains(&(c.frames() - 1)), "copy {copy}: {} frames", c.frames());
            // First and last frames are the source's; the root moves continuously.
            assert_eq!(c.root_translation(0), clip.root_translation(0));
            assert!((c.root_translation(c.frames() - 1) - clip.root_translation(n)).length() < 1e-9);
            for f in 1..c.frames() {
                let step = (c.root_translation(f) - c.root_translation(f - 1)).length();
                assert!(step < 0.1, "copy {copy} frame {f}: root jumps {step} m");
            }
        }
    }

    #[test]
    fn copies_are_deterministic_and_distinct() {
        let clip = walk();
        let spec = TileSpec::default();
        assert_eq!(tile_copy(&clip, "w", 1, 3, &spec), tile_copy(&clip, "w", 1, 3, &spec));
        assert_ne!(tile_copy(&clip, "w", 1, 3, &spec).1, tile_copy(&clip, "w", 2, 3, &spec).1);
        assert_ne!(tile_copy(&clip, "w", 1, 3, &spec).1, tile_copy(&clip, "v", 1, 3, &spec).1);
        let other = TileSpec { seed: 2, ..spec };
        assert_ne!(tile_copy(&clip, "w", 1, 3, &TileSpec::default()).1, tile_copy(&clip, "w", 1, 3, &other).1);
    }
}
