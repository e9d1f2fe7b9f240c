//! A compact descriptor of each window, for the nearest-neighbour candidate search.
//!
//! The exact similarity is too costly to evaluate for all pairs of a large library, so
//! each window gets a point in a low-dimensional space whose squared Euclidean distances
//! approximate `β·d_t/σ_t² + (1 − β)·d_p/σ_p²`, the exponents of the two similarity terms;
//! the nearest points are then the likely best successors, and the exact similarity ranks
//! them.
//!
//! The raw feature vector samples the window at [`SAMPLES`] frames, evenly spaced from the
//! last frame back over L frames (clamped to the window). At each sample:
//!
//! - the root in the window's own frame: the ground position minus the window's centroid,
//!   turned by minus the window's mean heading, the heading minus that mean, and the hips
//!   height — the canonical pose of the trajectory, standing in for the optimal alignment;
//!   positions and height scaled by √α, the heading by √(1 − α);
//! - for each compared joint, the rotation vector of `r_j⁻¹ q_j`, with `r_j` the joint's
//!   mean rotation over the library (so Euclidean distances approximate geodesic angles),
//!   scaled by √ω_j.
//!
//! The root part is then scaled by √(β/S)/σ_t and the pose part by √((1 − β)/S)/σ_p, and a
//! principal component analysis, fitted on a deterministic sample of at most
//! [`PCA_SAMPLE`] windows, reduces the vector to [`DIMS`] dimensions, where a kd-tree
//! still prunes well.

use crate::windows::{Motion, Window};
use mps_model::rotation::{align_hemisphere, quat_to_rotvec};
use mps_model::DQuat;
use nalgebra::{DMatrix, SymmetricEigen};

/// Dimensions of the reduced descriptor.
pub const DIMS: usize = 8;
/// Frames sampled per window.
pub const SAMPLES: usize = 4;
/// Windows used to fit the principal components.
pub const PCA_SAMPLE: usize = 4096;

/// Builds descriptors: the feature layout and the fitted reduction.
pub struct Describer<'a> {
    motion: &'a Motion<'a>,
    window: usize,
    alpha: f64,
    root_scale: f64,
    pose_scale: f64,
    reference: Vec<DQuat>,
    mean: Vec<f64>,
    basis: Vec<[f64; DIMS]>,
}

/// The window's sample frames, last first.
fn samples(w: Window, l: usize) -> [usize; SAMPLES] {
    let mut out = [0; SAMPLES];
    for (s, slot) in out.iter_mut().enumerate() {
        let back = (s * (l.max(1) - 1) + (SAMPLES - 1) / 2) / (SAMPLES - 1);
        *slot = w.end as usize - 1 - back.min(w.len as usize - 1);
    }
    out
}

/// Windows spread evenly over `all`, at most `max` of them.
fn spread(all: &[Window], max: usize) -> Vec<Window> {
    let n = all.len();
    if n <= max {
        return all.to_vec();
    }
    (0..max).map(|k| all[k * n / max]).collect()
}

impl<'a> Describer<'a> {
    /// Fits the reduction on (a sample of) `windows`.
    pub fn fit(motion: &'a Motion<'a>, windows: &[Window], l: usize, p: crate::similarity::SimParams) -> Self {
        let s = SAMPLES as f64;
        let mut d = Describer {
            motion,
            window: l,
            alpha: p.alpha,
            root_scale: (p.beta / s).sqrt() / p.sigma_t,
            pose_scale: ((1.0 - p.beta) / s).sqrt() / p.sigma_p,
            reference: Vec::new(),
            mean: Vec::new(),
            basis: Vec::new(),
        };
        let sample = spread(windows, PCA_SAMPLE);
        d.reference = d.mean_rotations(&sample);
        let raw: Vec<Vec<f64>> = sample.iter().map(|w| d.raw(*w)).collect();
        let (mean, basis) = principal_axes(&raw);
        d.mean = mean;
        d.basis = basis;
        d
    }

    /// Each compared joint's mean rotation over the sample windows' frames.
    fn mean_rotations(&self, sample: &[Window]) -> Vec<DQuat> {
        let m = self.motion;
        m.weights
            .joints
            .iter()
            .map(|&(j, _)| {
                let mut first: Option<DQuat> = None;
                let mut sum = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
                for w in sample {
                    for f in w.last(w.len as usize) {
                        let q = m.rotation(w.clip, f, j);
                        let q = align_hemisphere(*first.get_or_insert(q), q);
                        sum += q;
                    }
                }
                if sum.length() > 1e-9 {
                    sum.normalize()
                } else {
                    DQuat::IDENTITY
                }
            })
            .collect()
    }

    /// The raw feature vector of a window (see the module docs).
    fn raw(&self, w: Window) -> Vec<f64> {
        let m = self.motion;
        let root = m.root(w.clip, w.last(w.len as usize));
        let n = root.len() as f64;
        let (cx, cz, ch) = root.iter().fold((0.0, 0.0, 0.0), |(x, z, h), f| (x + f.x, z + f.z, h + f.heading));
        let (cx, cz, ch) = (cx / n, cz / n, ch / n);
        let (sin, cos) = (-ch).sin_cos();
        let (sa, sh) = (self.alpha.sqrt() * self.root_scale, (1.0 - self.alpha).sqrt() * self.root_scale);
        let mut out = Vec::with_capacity(SAMPLES * (4 + 3 * m.weights.joints.len()));
        for f in samples(w, self.window) {
            let r = m.root(w.clip, f..f + 1)[0];
            let (x, z) = (r.x - cx, r.z - cz);
            out.extend([(x * cos + z * sin) * sa, (-x * sin + z * cos) * sa, (r.heading - ch) * sh, r.height * sa]);
            for (&(j, wj), reference) in m.weights.joints.iter().zip(&self.reference) {
                let v = quat_to_rotvec(reference.conjugate() * m.rotation(w.clip, f, j));
                let k = wj.sqrt() * self.pose_scale;
                out.extend([v.x * k, v.y * k, v.z * k]);
            }
        }
        out
    }

    /// The reduced descriptor of a window.
    pub fn describe(&self, w: Window) -> [f32; DIMS] {
        let raw = self.raw(w);
        let mut out = [0.0f32; DIMS];
        for (k, slot) in out.iter_mut().enumerate() {
            let dot: f64 = raw.iter().zip(&self.mean).zip(&self.basis).map(|((x, m), b)| (x - m) * b[k]).sum();
            *slot = dot as f32;
        }
        out
    }
}

/// The mean and the first [`DIMS`] principal axes (one `[f64; DIMS]` per raw feature) of
/// the rows; axes past the rank are zero.
fn principal_axes(rows: &[Vec<f64>]) -> (Vec<f64>, Vec<[f64; DIMS]>) {
    let dims = rows.first().map_or(0, Vec::len);
    let n = rows.len().max(1) as f64;
    let mut mean = vec![0.0; dims];
    for r in rows {
        for (m, x) in mean.iter_mut().zip(r) {
            *m += x / n;
        }
    }
    let mut cov = DMatrix::<f64>::zeros(dims, dims);
    for r in rows {
        let c: Vec<f64> = r.iter().zip(&mean).map(|(x, m)| x - m).collect();
        for a in 0..dims {
            for b in a..dims {
                cov[(a, b)] += c[a] * c[b];
            }
        }
    }
    for a in 0..dims {
        for b in 0..a {
            cov[(a, b)] = cov[(b, a)];
        }
    }
    let eig = SymmetricEigen::new(cov);
    let mut order: Vec<usize> = (0..dims).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]).then(a.cmp(&b)));
    let mut basis = vec![[0.0; DIMS]; dims];
    for (k, &col) in order.iter().take(DIMS).enumerate() {
        for (row, axis) in basis.iter_mut().enumerate() {
            axis[k] = eig.eigenvectors[(row, col)];
        }
    }
    (mean, basis)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_run_back_from_the_last_frame() {
        let w = Window { clip: 0, end: 30, len: 10 };
        assert_eq!(samples(w, 10), [29, 26, 23, 20]);
        let short = Window { clip: 0, end: 5, len: 5 };
        assert_eq!(samples(short, 10), [4, 1, 0, 0]);
    }

    #[test]
    fn principal_axes_find_the_main_direction() {
        let rows: Vec<Vec<f64>> = (0..50).map(|i| vec![i as f64, 2.0 * i as f64, 0.01 * (i % 3) as f64]).collect();
        let (mean, basis) = principal_axes(&rows);
        assert!((mean[0] - 24.5).abs() < 1e-9);
        let axis = [basis[0][0], basis[1][0], basis[2][0]];
        let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        assert!((norm - 1.0).abs() < 1e-9);
        assert!((axis[1] / axis[0] - 2.0).abs() < 1e-6);
    }
}
