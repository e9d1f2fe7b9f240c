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

use mps_model::rotation::align_hemisphere;
use mps_model::{DQuat, DVec3};

/// Smooths `rotations` / `translations` (frames × joints, frame-major) around each
/// junction in place. `height_joints` are the joints whose translation height is smoothed;
/// every joint's rotation is smoothed, so every local rotation must be in one frame on
/// both sides of a junction (the caller first puts a static root under the body).
pub fn smooth_junctions(
    rotations: &mut [DQuat],
    translations: &mut [DVec3],
    joints: usize,
    junctions: &[usize],
    half_width: usize,
    sigma_frames: f64,
    height_joints: &[usize],
) {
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
            weights.clear();
            weights.extend((lo..=hi).map(|j| p[(j as isize - i as isize + reach) as usize]));
            let total: f64 = weights.iter().sum();
            weights.iter_mut().for_each(|w| *w /= total);
            for joint in 0..joints {
                let reference = src_r[i * joints + joint];
                let mut acc = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
                for (w, j) in weights.iter().zip(lo..=hi) {
                    acc += align_hemisphere(reference, src_r[j * joints + joint]) * *w;
                }
                rotations[i * joints + joint] = acc.normalize();
            }
            for (k, &joint) in height_joints.iter().enumerate() {
                let y: f64 = weights.iter().zip(lo..=hi).map(|(w, j)| w * src_y[j * height_joints.len() + k]).sum();
                translations[i * joints + joint].y = y;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_becomes_a_ramp_and_constant_stays_constant() {
        let joints = 1;
        let mut r: Vec<DQuat> = (0..20).map(|f| DQuat::from_rotation_y(if f < 10 { 0.0 } else { 0.4 })).collect();
        let mut t = vec![DVec3::new(0.0, 1.0, 0.0); 20];
        smooth_junctions(&mut r, &mut t, joints, &[10], 3, 1.0, &[0]);
        let angles: Vec<f64> = r.iter().map(|q| mps_model::rotation::yaw_of(*q)).collect();
        assert!(angles.windows(2).all(|w| w[1] >= w[0] - 1e-12), "{angles:?}");
        assert!(angles[9] > 0.05 && angles[10] < 0.35, "{angles:?}");
        assert_eq!(angles[0], 0.0);
        assert!((angles[19] - 0.4).abs() < 1e-12);
        assert!(t.iter().all(|v| (v.y - 1.0).abs() < 1e-12));
    }
}
