//! Smoothing the junctions between primitives with the paper's Gaussian template
//! (paper §4.2, step 5).
//!
//! With m the output index of a junction (the first frame of a primitive, which replaced
//! the last frame before it), the frames `m − T_b … m + T_b` are replaced by
//!
//! `M'(m − T_b + i) = Σ_{j=0}^{2T_b} G_i(j − i) · M(m − T_b + j)`,
//! `G_i(t) = p(t) / Σ_{k=−i}^{2T_b−i} p(k)`,
//!
//! with p the normal density (the paper's standard normal: σ = 1 frame; `--smooth-sigma`
//! changes it): each frame of the window becomes the Gaussian-weighted mean of the
//! window's frames around it, the weights renormalised over the window. Rotations are
//! averaged as quaternions, each first brought into the hemisphere of the frame being
//! replaced, then normalised (not as Euler angles); of the translations only the heights
//! of the joints from the root down to the hips are smoothed — ground positions are set
//! by the route. The window is clipped at the motion's ends; all junctions are smoothed
//! from the unsmoothed motion, so overlapping windows do not compound.
//!
//! That is the paper's template (`centred = false`, the `--paper` preset). Its weights are
//! cut off at the window's ends, so the window's last frame is a mean of frames before it
//! only: a joint turning fast there lags, and catches up on the next, unsmoothed frame
//! (a 0.23 rad knee step of a fixture walk became 0.46 rad). By default (`centred`) each
//! frame of the window is instead the Gaussian mean of the `T_b` frames either side of it,
//! inside the window or not: a symmetric mean keeps a joint turning at a steady rate as it
//! is, so only the junction's own step is spread out, and the window's ends meet the
//! frames outside it.

use mps_model::rotation::align_hemisphere;
use mps_model::{DQuat, DVec3};

/// The smoothing window at a junction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Half-width T_b, frames.
    pub half_width: usize,
    /// σ of the Gaussian, frames.
    pub sigma_frames: f64,
    /// Each frame the mean of the frames around it (true), or of the window's only (the
    /// paper's template).
    pub centred: bool,
}

/// Smooths `rotations` / `translations` (frames × joints, frame-major) around each
/// junction in place. `height_joints` are the joints whose translation height is smoothed;
/// every joint's rotation is smoothed, so every local rotation must be in one frame on
/// both sides of a junction (the caller first puts a static root under the body).
pub fn smooth_junctions(
    rotations: &mut [DQuat],
    translations: &mut [DVec3],
    joints: usize,
    junctions: &[usize],
    window: Window,
    height_joints: &[usize],
) {
    let Window { half_width, sigma_frames, centred } = window;
    if half_width == 0 || joints == 0 {
        return;
    }
    let frames = rotations.len() / joints;
    let src_r = rotations.to_vec();
    // Of the translations only the smoothed heights are read.
    let src_y: Vec<f64> = {
        let t = &*translations;
        (0..frames).flat_map(|f| height_joints.iter().map(move |&j| t[f * joints + j].y)).collect()
    };
    // p(t) for t = −2T_b … 2T_b, the offsets a window can hold.
    let reach = 2 * half_width as isize;
    let p: Vec<f64> = (-reach..=reach).map(|t| (-0.5 * (t as f64 / sigma_frames).powi(2)).exp()).collect();
    let mut weights: Vec<f64> = Vec::with_capacity(2 * half_width + 1);
    for &m in junctions {
        let lo = m.saturating_sub(half_width);
        let hi = (m + half_width).min(frames.saturating_sub(1));
        for i in lo..=hi {
            // The frames this one is a mean of: the window's, or those around it.
            let (from, to) =
                if centred { (i.saturating_sub(half_width), (i + half_width).min(frames - 1)) } else { (lo, hi) };
            weights.clear();
            weights.extend((from..=to).map(|j| p[(j as isize - i as isize + reach) as usize]));
            let total: f64 = weights.iter().sum();
            weights.iter_mut().for_each(|w| *w /= total);
            for joint in 0..joints {
                let reference = src_r[i * joints + joint];
                let mut acc = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
                for (w, j) in weights.iter().zip(from..=to) {
                    acc += align_hemisphere(reference, src_r[j * joints + joint]) * *w;
                }
                rotations[i * joints + joint] = acc.normalize();
            }
            for (k, &joint) in height_joints.iter().enumerate() {
                let y: f64 = weights.iter().zip(from..=to).map(|(w, j)| w * src_y[j * height_joints.len() + k]).sum();
                translations[i * joints + joint].y = y;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default window (T_b = 3, σ = 1), centred or the paper's.
    fn window(centred: bool) -> Window {
        Window { half_width: 3, sigma_frames: 1.0, centred }
    }

    #[test]
    fn a_step_becomes_a_ramp_and_constant_stays_constant() {
        let joints = 1;
        let mut r: Vec<DQuat> = (0..20).map(|f| DQuat::from_rotation_y(if f < 10 { 0.0 } else { 0.4 })).collect();
        let mut t = vec![DVec3::new(0.0, 1.0, 0.0); 20];
        smooth_junctions(&mut r, &mut t, joints, &[10], window(false), &[0]);
        let angles: Vec<f64> = r.iter().map(|q| mps_model::rotation::yaw_of(*q)).collect();
        assert!(angles.windows(2).all(|w| w[1] >= w[0] - 1e-12), "{angles:?}");
        assert!(angles[9] > 0.05 && angles[10] < 0.35, "{angles:?}");
        assert_eq!(angles[0], 0.0);
        assert!((angles[19] - 0.4).abs() < 1e-12);
        assert!(t.iter().all(|v| (v.y - 1.0).abs() < 1e-12));
    }

    /// A joint turning at a steady 0.2 rad a frame through a junction's window: the
    /// centred mean leaves it as it is; the paper's template, cut off at the window's
    /// ends, lags at the window's last frame and jumps on the next.
    #[test]
    fn the_centred_mean_keeps_a_steady_turn_and_the_cut_off_template_does_not() {
        let ramp = || -> Vec<DQuat> { (0..30).map(|f| DQuat::from_rotation_y(0.2 * f as f64 - 3.0)).collect() };
        let steps = |r: &[DQuat]| -> Vec<f64> { r.windows(2).map(|w| w[0].angle_between(w[1])).collect() };
        let mut t = vec![DVec3::new(0.0, 1.0, 0.0); 30];
        let mut centred = ramp();
        smooth_junctions(&mut centred, &mut t, 1, &[15], window(true), &[0]);
        for (f, (a, b)) in centred.iter().zip(ramp()).enumerate() {
            assert!(a.angle_between(b) < 1e-6, "frame {f}: {} rad off", a.angle_between(b));
        }
        let mut cut = ramp();
        smooth_junctions(&mut cut, &mut t, 1, &[15], window(false), &[0]);
        let largest = steps(&cut).into_iter().fold(0.0, f64::max);
        assert!(largest > 0.3, "the cut-off template's largest step is {largest} rad");
    }
}
