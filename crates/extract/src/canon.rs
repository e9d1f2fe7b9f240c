//! Canonical clips (docs/CLI.md#mps-extract): metres, y up, one frame rate, no synthetic
//! first frame.
//!
//! The order of operations: drop leading frames (a detected synthetic T-pose, or
//! `--skip-frames N`), rotate a z-up clip to y up, scale to metres, resample to the
//! library's frame rate. Each step changes the root joint (and lengths) only, so the
//! skeleton's hierarchy and channel layout stay as they were.

use mps_model::rotation::angle_between;
use mps_model::units;
use mps_model::Clip;

pub use mps_model::units::{Scale, Up};

/// How to canonicalise.
#[derive(Debug, Clone, PartialEq)]
pub struct CanonConfig {
    /// Metres per unit.
    pub scale: Scale,
    /// Up axis.
    pub up: Up,
    /// Target frame rate.
    pub fps: f64,
    /// Leading frames to drop; `None` detects a synthetic first frame.
    pub skip_frames: Option<usize>,
}

impl Default for CanonConfig {
    fn default() -> Self {
        CanonConfig { scale: Scale::Auto, up: Up::Auto, fps: 30.0, skip_frames: None }
    }
}

/// A canonical clip and what was done to make it.
#[derive(Debug, Clone)]
pub struct Canonical {
    /// The clip: metres, y up, `fps`.
    pub clip: Clip,
    /// Source frames dropped at the start.
    pub skipped: usize,
    /// Metres per source unit.
    pub metres_per_unit: f64,
    /// Whether the source was z-up.
    pub z_up: bool,
}

/// The largest change of any joint's local rotation between frames `a` and `b`.
fn pose_jump(clip: &Clip, a: usize, b: usize) -> f64 {
    clip.rotations(a).iter().zip(clip.rotations(b)).map(|(p, q)| angle_between(*p, *q)).fold(0.0, f64::max)
}

/// The number of leading synthetic frames: the T-pose (and, in some CMU files, an
/// all-zero frame after it) that converters put before the capture.
///
/// A jump from frame k to k + 1 is an outlier when the pose jump (the largest change of
/// any joint's local rotation) exceeds both 0.3 rad and 8× the median pose jump of frames
/// 5 to 65, or the root's step exceeds both 2 % of the body's height and 8× the median
/// root step. The frames up to the last outlier jump among the first five are synthetic;
/// a real capture continues smoothly from its first frame.
pub fn synthetic_leading_frames(clip: &Clip) -> usize {
    let n = clip.frames();
    if n < 12 {
        return 0;
    }
    let root_step = |a: usize| (clip.root_translation(a + 1) - clip.root_translation(a)).length();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let tail = 5..(n - 1).min(66);
    let pose_med = median(tail.clone().map(|f| pose_jump(clip, f, f + 1)).collect());
    let root_med = median(tail.map(root_step).collect());
    let height = units::standing_height(clip);
    let outlier = |k: usize| {
        let pose = pose_jump(clip, k, k + 1);
        let step = root_step(k);
        (pose > 0.3 && pose > 8.0 * pose_med) || (step > 0.02 * height && step > 8.0 * root_med)
    };
    (0..5).rev().find(|&k| outlier(k)).map_or(0, |k| k + 1)
}

/// Brings a clip to canonical form.
pub fn canonicalize(clip: &Clip, cfg: &CanonConfig) -> Result<Canonical, String> {
    let skipped = match cfg.skip_frames {
        Some(n) => n,
        // The jump outlier finds a T-pose whose jump stands out from the capture's; the
        // rest-pose rule one whose rotations are exactly at rest, which a CMU clip's own
        // frame-to-frame motion at 30 fps can hide from the first (07_01 every fourth
        // frame: 74° into the capture on one channel, 9–25° between its next frames).
        None => synthetic_leading_frames(clip).max(mps_model::clip::leading_rest_frames(clip)),
    };
    if clip.frames() < skipped + 2 {
        return Err(format!("has {} frames; after skipping {skipped} fewer than 2 remain", clip.frames()));
    }
    let mut c = clip.sub_clip(skipped, clip.frames());
    let z_up = units::is_z_up(&c, cfg.up);
    if z_up {
        units::turn_z_up_to_y_up(&mut c);
    }
    let metres_per_unit = match cfg.scale {
        Scale::MetresPerUnit(s) => s,
        Scale::Auto => units::detect_unit(units::standing_height(&c)).0,
    };
    let c = c.scaled(metres_per_unit);
    let c = resample(&c, cfg.fps);
    Ok(Canonical { clip: c, skipped, metres_per_unit, z_up })
}

/// Frame times within this relative difference count as the same rate: BVH writes frame
/// times rounded to about 7 digits (`0.0333333` for 1/30 s), a difference of 10⁻⁶.
const SAME_RATE: f64 = 1e-5;

/// Resamples to `fps`: frame k is at time k/fps; rotations are slerped (shorter arc),
/// translations interpolated linearly. Times that fall on a source frame (within 10⁻⁶
/// frame) copy it exactly, so 120 → 30 fps takes every fourth frame, and a rate within
/// [`SAME_RATE`] of the target is kept frame for frame.
pub fn resample(clip: &Clip, fps: f64) -> Clip {
    let src_dt = clip.frame_time_s;
    let dt = 1.0 / fps;
    if (src_dt - dt).abs() < SAME_RATE * dt {
        let mut same = clip.clone();
        same.frame_time_s = dt;
        return same;
    }
    let n = clip.frames();
    let span = (n - 1) as f64 * src_dt;
    let out_frames = (span / dt + 1e-6).floor() as usize + 1;
    let nj = clip.joints();
    let mut t = Vec::with_capacity(out_frames * nj);
    let mut r = Vec::with_capacity(out_frames * nj);
    for k in 0..out_frames {
        let u = k as f64 * dt / src_dt;
        let mut i = u.floor() as usize;
        let mut w = u - i as f64;
        if w > 1.0 - 1e-6 {
            i += 1;
            w = 0.0;
        }
        if i >= n - 1 {
            i = n - 1;
            w = 0.0;
        }
        if w < 1e-6 {
            t.extend_from_slice(clip.translations(i));
            r.extend_from_slice(clip.rotations(i));
            continue;
        }
        let (t0, t1) = (clip.translations(i), clip.translations(i + 1));
        let (r0, r1) = (clip.rotations(i), clip.rotations(i + 1));
        for j in 0..nj {
            t.push(t0[j].lerp(t1[j], w));
            let b = mps_model::rotation::align_hemisphere(r0[j], r1[j]);
            r.push(r0[j].slerp(b, w).normalize());
        }
    }
    // The arrays are built frame by frame with the clip's own joint count.
    Clip::new(clip.name.clone(), clip.skeleton.clone(), dt, t, r).unwrap_or_else(|_| clip.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::rotation::Axis;
    use mps_model::skeleton::{Channel, Joint, Skeleton};
    use mps_model::{DQuat, DVec3};

    fn clip_with(angles: &[f64], frame_time_s: f64) -> Clip {
        let sk = Skeleton::new(vec![
            Joint {
                name: "Hips".into(),
                parent: None,
                offset: DVec3::ZERO,
                channels: vec![Channel::Rotation(Axis::Y)],
                end_site: None,
            },
            Joint {
                name: "Leg".into(),
                parent: Some(0),
                offset: DVec3::new(0.0, -90.0, 0.0),
                channels: vec![Channel::Rotation(Axis::X)],
                end_site: Some(DVec3::new(0.0, -80.0, 0.0)),
            },
        ])
        .unwrap();
        let t = angles.iter().flat_map(|_| [DVec3::new(0.0, 90.0, 0.0), DVec3::new(0.0, -90.0, 0.0)]).collect();
        let r = angles.iter().flat_map(|a| [DQuat::from_rotation_y(*a), DQuat::from_rotation_x(a * 0.5)]).collect();
        Clip::new("c", sk, frame_time_s, t, r).unwrap()
    }

    #[test]
    fn detects_a_synthetic_first_frame() {
        let mut a: Vec<f64> = (0..40).map(|f| 0.4 + 0.01 * f as f64).collect();
        assert_eq!(synthetic_leading_frames(&clip_with(&a, 1.0 / 30.0)), 0);
        a[0] = -0.8;
        assert_eq!(synthetic_leading_frames(&clip_with(&a, 1.0 / 30.0)), 1);
        a[1] = -0.8;
        assert_eq!(synthetic_leading_frames(&clip_with(&a, 1.0 / 30.0)), 2);
        a[1] = 0.41;
        let c = canonicalize(&clip_with(&a, 1.0 / 30.0), &CanonConfig::default()).unwrap();
        assert_eq!((c.skipped, c.clip.frames()), (1, 39));
        assert_eq!(c.metres_per_unit, 0.01);
    }

    #[test]
    fn resampling_120_to_30_takes_every_fourth_frame() {
        let a: Vec<f64> = (0..41).map(|f| 0.01 * f as f64).collect();
        let c = clip_with(&a, 1.0 / 120.0);
        let r = resample(&c, 30.0);
        assert_eq!(r.frames(), 11);
        for k in 0..11 {
            assert_eq!(r.rotations(k), c.rotations(4 * k));
        }
        // 30 → 45 fps interpolates halfway values.
        let r = resample(&clip_with(&a, 1.0 / 30.0), 45.0);
        assert_eq!(r.frames(), 61);
        let want = DQuat::from_rotation_y(0.01 * 2.0 / 3.0);
        assert!(angle_between(r.rotations(1)[0], want) < 1e-9);
    }
}
