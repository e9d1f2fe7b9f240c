//! The similarity of two windows, paper §3.2:
//! `sim(M_i, M_k) = β·sim_t(M_i, M_k) + (1 − β)·sim_p(M_i, M_k)`.
//!
//! Two windows of different lengths (one clamped at a clip start) are compared on their
//! last `n = min(len_i, len_k)` frames, aligned at the end: the frames right before the
//! transition are the ones that must match.
//!
//! **Root trajectory, sim_t.** The paper minimises, over a rotation R about the vertical
//! axis and a ground translation T,
//! `Σ_t α·|R·p_it + T − p_kt|² + (1 − α)·(R·o_it − o_kt)²`, divided by the frame count.
//! Here `p` is the hips' ground position (x, z) and `o` the heading. The minimiser has a
//! closed form (2-D Procrustes/Kabsch without scaling, the paper's reference \[15\]): with
//! the orientation written as the unit vector `u = (sin h, cos h)` its term becomes the
//! chord `|R·u_i − u_k|² = 2 − 2 cos Δh ≈ Δh²`, the translation is `T = p̄_k − R·p̄_i`,
//! and for the centred positions `p̃` the rotation by φ maximises
//! `Σ w·(R_φ a)·b = C cos φ + S sin φ` over the pairs `(a, b)` — `(p̃_i, p̃_k)` with
//! weight α and `(u_i, u_k)` with weight 1 − α — where `C = Σ w (a_x b_x + a_z b_z)` and
//! `S = Σ w (a_z b_x − a_x b_z)`; so `φ = atan2(S, C)`. With R and T fixed, the distance is
//! `d_t = (1/n) Σ_t [α·(|R p̃_it − p̃_kt|² + (y_it − y_kt)²) + (1 − α)·wrap(h_it + φ − h_kt)²]`,
//! the hips height `y` counting with the ground position (no vertical shift is allowed:
//! a crouch does not continue an upright walk), and `sim_t = exp(−d_t / σ_t²)`.
//!
//! **Pose, sim_p.** `d_p = (1/n) Σ_t Σ_j ω_j·θ_j(t)²` with θ_j the geodesic angle between
//! the two rotations of joint j (the angle of `q_i⁻¹ q_k`, on the rotation group, not a
//! difference of Euler angles; [`mps_model::rotation::angle_between`]) and Σ ω_j = 1,
//! so d_p is a weighted mean squared angle; `sim_p = exp(−d_p / σ_p²)`. The angle is
//! computed without forming the relative rotation ([`angle`]): for quaternions a and b its
//! scalar part is `w = a·b` and, by Lagrange's identity, its vector part has
//! `|v|² = |a|²|b|² − (a·b)²`, so `θ = 2·atan2(|v|, |w|)` — the same value as
//! `angle_between`, exact for the f32-stored (nearly unit) quaternions since products of
//! f32 numbers are exact in f64. The arctangent is Cephes' rational approximation on
//! [0, 1] ([`atan_unit`], within 1.2·10⁻¹⁶ of `f64::atan`): this angle is the inner loop of
//! the whole build, and the library `atan2` took a third of it.

use crate::windows::{Motion, RootFrame, Window};
use mps_model::rotation::wrap_angle;

/// The knobs of the similarity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimParams {
    /// α: position against orientation in sim_t.
    pub alpha: f64,
    /// β: sim_t against sim_p.
    pub beta: f64,
    /// σ_t.
    pub sigma_t: f64,
    /// σ_p, radians.
    pub sigma_p: f64,
}

/// The two distances of a pair of windows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distances {
    /// d_t (m² and rad², weighted by α).
    pub trajectory: f64,
    /// d_p, rad².
    pub pose: f64,
}

impl SimParams {
    /// β·exp(−d_t/σ_t²): the trajectory part of the similarity.
    pub fn trajectory_term(&self, d_t: f64) -> f64 {
        self.beta * (-d_t / (self.sigma_t * self.sigma_t)).exp()
    }

    /// (1 − β)·exp(−d_p/σ_p²): the pose part of the similarity.
    pub fn pose_term(&self, d_p: f64) -> f64 {
        (1.0 - self.beta) * (-d_p / (self.sigma_p * self.sigma_p)).exp()
    }

    /// sim = β·exp(−d_t/σ_t²) + (1 − β)·exp(−d_p/σ_p²).
    pub fn similarity(&self, d: Distances) -> f64 {
        self.trajectory_term(d.trajectory) + self.pose_term(d.pose)
    }
}

/// d_t of two equally long root trajectories, under the optimal rotation about y and
/// ground translation of `a` onto `b` (see the module docs).
pub fn trajectory_distance(a: &[RootFrame], b: &[RootFrame], alpha: f64) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let (a, b) = (&a[..n], &b[..n]);
    let mean = |r: &[RootFrame]| {
        let (sx, sz) = r.iter().fold((0.0, 0.0), |(x, z), f| (x + f.x, z + f.z));
        (sx / n as f64, sz / n as f64)
    };
    let ((ax, az), (bx, bz)) = (mean(a), mean(b));
    let (mut c, mut s) = (0.0, 0.0);
    for (p, q) in a.iter().zip(b) {
        let (px, pz, qx, qz) = (p.x - ax, p.z - az, q.x - bx, q.z - bz);
        c += alpha * (px * qx + pz * qz);
        s += alpha * (pz * qx - px * qz);
        let (ux, uz, vx, vz) = (p.sin, p.cos, q.sin, q.cos);
        c += (1.0 - alpha) * (ux * vx + uz * vz);
        s += (1.0 - alpha) * (uz * vx - ux * vz);
    }
    let phi = s.atan2(c);
    let (sin, cos) = phi.sin_cos();
    let mut sum = 0.0;
    for (p, q) in a.iter().zip(b) {
        let (px, pz) = (p.x - ax, p.z - az);
        // R_φ maps (x, z) to (x cos φ + z sin φ, −x sin φ + z cos φ): heading h → h + φ.
        let (rx, rz) = (px * cos + pz * sin, -px * sin + pz * cos);
        let (dx, dz, dy) = (rx - (q.x - bx), rz - (q.z - bz), p.height - q.height);
        let dh = wrap_angle(p.heading + phi - q.heading);
        sum += alpha * (dx * dx + dz * dz + dy * dy) + (1.0 - alpha) * dh * dh;
    }
    sum / n as f64
}

/// The geodesic angle (radians, in [0, π]) between two stored rotations (see the module
/// docs): the angle of `a⁻¹·b`, whatever the quaternions' lengths and signs.
pub fn angle(a: &[f32; 4], b: &[f32; 4]) -> f64 {
    let (mut dot, mut na, mut nb) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..4 {
        let (x, y) = (a[k] as f64, b[k] as f64);
        dot += x * y;
        na += x * x;
        nb += y * y;
    }
    let (v, w) = ((na * nb - dot * dot).max(0.0).sqrt(), dot.abs());
    let half = if v <= w {
        if w > 0.0 {
            atan_unit(v / w)
        } else {
            0.0
        }
    } else {
        std::f64::consts::FRAC_PI_2 - atan_unit(w / v)
    };
    2.0 * half
}

/// atan(x) for x in [0, 1]: Cephes' `atan` (S. L. Moshier), a rational approximation of
/// degree 4/5 in x² on [0, 0.66], and π/4 + atan((x − 1)/(x + 1)) above. The
/// coefficients are kept as Cephes prints them.
#[allow(clippy::excessive_precision)]
pub fn atan_unit(x: f64) -> f64 {
    const P: [f64; 5] = [
        -8.750608600031904122785e-1,
        -1.615753718733365076637e1,
        -7.500855792314704667340e1,
        -1.228866684490136173410e2,
        -6.485021904942025371773e1,
    ];
    const Q: [f64; 5] = [
        2.485846490142306297962e1,
        1.650270098316988542046e2,
        4.328810604912902668951e2,
        4.853903996359136964868e2,
        1.945506571482613964425e2,
    ];
    const MORE_BITS: f64 = 6.123233995736765886130e-17;
    let (base, x, extra) = match x <= 0.66 {
        true => (0.0, x, 0.0),
        false => (std::f64::consts::FRAC_PI_4, (x - 1.0) / (x + 1.0), 0.5 * MORE_BITS),
    };
    let z = x * x;
    let p = P.iter().fold(0.0, |acc, c| acc * z + c);
    let q = Q.iter().fold(1.0, |acc, c| acc * z + c);
    base + (x * (z * p / q) + x + extra)
}

/// `Σ_t Σ_j ω_j θ_j(t)²` over the last `n` frames of two windows (frame by frame, each
/// frame joint by joint, in [`crate::weights::PoseWeights`] order: heaviest first), and the
/// number of frames; `None` as soon as the running sum exceeds `budget` at the end of a
/// frame (checking after every joint would stop sooner but stalls the pipeline).
fn pose_sum(motion: &Motion, a: Window, b: Window, n: usize, budget: f64) -> Option<(f64, f64)> {
    let (ra, rb) = (a.last(n), b.last(n));
    let frames = ra.len().max(1) as f64;
    let mut sum = 0.0;
    for (fa, fb) in ra.zip(rb) {
        let (qa, qb) = (motion.frame(a.clip, fa), motion.frame(b.clip, fb));
        for &(j, w) in &motion.weights.joints {
            let theta = angle(qa.get(j), qb.get(j));
            sum += w * theta * theta;
        }
        if sum > budget {
            return None;
        }
    }
    Some((sum, frames))
}

/// d_p of the last `n` frames of two windows.
pub fn pose_distance(motion: &Motion, a: Window, b: Window, n: usize) -> f64 {
    pose_sum(motion, a, b, n, f64::INFINITY).map_or(f64::INFINITY, |(sum, frames)| sum / frames)
}

/// The similarity of windows `a` and `b` given the trajectory part `st` (from
/// [`SimParams::trajectory_term`]), or `None` once it is certain to fall below `floor`
/// (the k-th best similarity found so far).
///
/// `st + (1 − β)·exp(−d_p/σ_p²) < floor` exactly when `d_p > −σ_p²·ln((floor − st)/(1 − β))`,
/// and the running sum behind d_p only grows, so the comparison with that budget can be
/// made after every frame: a hopeless pair stops after its first frames.
/// The budget carries a relative margin of 10⁻⁹, so a pair is dropped only when its
/// similarity is below `floor` beyond any rounding; a pair kept gets the value
/// `st + pose_term(pose_distance(..))`, bit for bit.
pub fn bounded_similarity(motion: &Motion, a: Window, b: Window, p: &SimParams, st: f64, floor: f64) -> Option<f64> {
    let n = a.len.min(b.len) as usize;
    let room = (floor - st) / (1.0 - p.beta);
    let budget = match room {
        r if r.is_nan() || r <= 0.0 => f64::INFINITY,
        r if r >= 1.0 => return None,
        r => -(p.sigma_p * p.sigma_p) * r.ln() * n as f64 * (1.0 + 1e-9) + 1e-12,
    };
    let (sum, frames) = pose_sum(motion, a, b, n, budget)?;
    Some(st + p.pose_term(sum / frames))
}

/// d_t of the last `min(len)` frames of windows `a` and `b`.
pub fn window_trajectory(motion: &Motion, a: Window, b: Window, alpha: f64) -> f64 {
    let n = a.len.min(b.len) as usize;
    trajectory_distance(motion.root(a.clip, a.last(n)), motion.root(b.clip, b.last(n)), alpha)
}

/// Both distances of an out-window `a` and an in-window `b`.
pub fn distances(motion: &Motion, a: Window, b: Window, alpha: f64) -> Distances {
    if a == b {
        return Distances { trajectory: 0.0, pose: 0.0 };
    }
    let n = a.len.min(b.len) as usize;
    Distances { trajectory: window_trajectory(motion, a, b, alpha), pose: pose_distance(motion, a, b, n) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn walk(n: usize, speed: f64, turn: f64) -> Vec<RootFrame> {
        let mut out = Vec::new();
        let (mut x, mut z, mut h) = (0.0, 0.0, 0.0f64);
        for t in 0..n {
            out.push(RootFrame::new(x, z, h, 0.9 + 0.02 * (t as f64).sin()));
            x += speed * h.sin();
            z += speed * h.cos();
            h += turn;
        }
        out
    }

    /// `r` turned by `phi` about y and moved by (tx, tz).
    fn moved(r: &[RootFrame], phi: f64, tx: f64, tz: f64) -> Vec<RootFrame> {
        let (s, c) = phi.sin_cos();
        r.iter()
            .map(|f| {
                RootFrame::new(
                    f.x * c + f.z * s + tx,
                    -f.x * s + f.z * c + tz,
                    f.heading + phi + 2.0 * std::f64::consts::PI,
                    f.height,
                )
            })
            .collect()
    }

    #[test]
    fn different_walks_are_apart() {
        let a = walk(10, 0.04, 0.0);
        assert!(trajectory_distance(&a, &walk(10, 0.08, 0.0), 0.5) > 1e-3);
        assert!(trajectory_distance(&a, &walk(10, 0.04, 0.05), 0.5) > 1e-4);
        assert_eq!(trajectory_distance(&a, &a, 0.5), 0.0);
    }

    #[test]
    fn atan_unit_is_atan() {
        let worst =
            (0..=100_000).map(|i| i as f64 / 100_000.0).map(|x| (atan_unit(x) - x.atan()).abs()).fold(0.0, f64::max);
        assert!(worst < 2e-16, "{worst}");
    }

    #[test]
    fn similarity_mixes_both_terms() {
        let p = SimParams { alpha: 0.5, beta: 0.25, sigma_t: 0.1, sigma_p: 0.2 };
        assert_eq!(p.similarity(Distances { trajectory: 0.0, pose: 0.0 }), 1.0);
        let s = p.similarity(Distances { trajectory: 0.01, pose: 0.04 });
        assert!((s - (0.25 * (-1.0f64).exp() + 0.75 * (-1.0f64).exp())).abs() < 1e-12);
    }

    proptest! {
        /// [`angle`] is the rotation group's geodesic distance, as `angle_between` has it.
        #[test]
        fn angle_is_the_geodesic_angle(x in -3.0f64..3.0, y in -3.0f64..3.0, z in -3.0f64..3.0,
                                       u in -3.0f64..3.0, v in -3.0f64..3.0, w in -3.0f64..3.0, flip: bool) {
            use mps_model::rotation::{angle_between, rotvec_to_quat};
            let (qa, qb) = (rotvec_to_quat(mps_model::DVec3::new(x, y, z)), rotvec_to_quat(mps_model::DVec3::new(u, v, w)));
            let f = |q: mps_model::DQuat, s: f64| [(s * q.x) as f32, (s * q.y) as f32, (s * q.z) as f32, (s * q.w) as f32];
            let (a, b) = (f(qa, 1.0), f(qb, if flip { -1.0 } else { 1.0 }));
            let back = |q: [f32; 4]| mps_model::DQuat::from_xyzw(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64).normalize();
            prop_assert!((angle(&a, &b) - angle_between(back(a), back(b))).abs() < 1e-6);
            prop_assert!(angle(&a, &a) < 1e-7);
        }

        /// The closed form finds the rotation and translation: a moved copy of a
        /// trajectory is at distance 0 from it.
        #[test]
        fn invariant_under_yaw_and_ground_shift(phi in -3.1f64..3.1, tx in -50.0f64..50.0, tz in -50.0f64..50.0,
                                                 turn in -0.1f64..0.1, alpha in 0.0f64..1.0) {
            let a = walk(12, 0.05, turn);
            let d = trajectory_distance(&a, &moved(&a, phi, tx, tz), alpha);
            prop_assert!(d < 1e-12, "d = {d}");
        }

        /// No other rotation does better than the closed form (checked on a grid).
        #[test]
        fn the_closed_form_is_optimal(turn in -0.1f64..0.1, speed in 0.0f64..0.1, phi in -3.1f64..3.1) {
            let a = walk(10, 0.05, 0.02);
            let b = moved(&walk(10, speed, turn), phi, 1.0, 2.0);
            let alpha = 0.5;
            let best = trajectory_distance(&a, &b, alpha);
            for k in 0..360 {
                let r = moved(&a, k as f64 * std::f64::consts::PI / 180.0, 0.0, 0.0);
                // Translation-optimal for this rotation, heading term in chord form like
                // the minimiser; the reported distance uses Δh², which agrees for small Δh.
                prop_assert!(best <= trajectory_distance_fixed(&r, &b, alpha) + 1e-4);
            }
        }
    }

    /// d_t with the rotation fixed to identity (translation still optimal).
    fn trajectory_distance_fixed(a: &[RootFrame], b: &[RootFrame], alpha: f64) -> f64 {
        let n = a.len() as f64;
        let m = |r: &[RootFrame]| r.iter().fold((0.0, 0.0), |(x, z), f| (x + f.x / n, z + f.z / n));
        let ((ax, az), (bx, bz)) = (m(a), m(b));
        a.iter()
            .zip(b)
            .map(|(p, q)| {
                let (dx, dz, dy) = (p.x - ax - q.x + bx, p.z - az - q.z + bz, p.height - q.height);
                let dh = wrap_angle(p.heading - q.heading);
                alpha * (dx * dx + dz * dz + dy * dy) + (1.0 - alpha) * dh * dh
            })
            .sum::<f64>()
            / n
    }
}
