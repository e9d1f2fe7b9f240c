//! Rotations: Euler angles in any axis order, quaternions, rotation vectors, matrices.
//!
//! Conventions (the BVH ones, used everywhere in mps):
//!
//! - Angles are in radians here; readers and writers of degree-based formats convert.
//! - An Euler order lists the axes in the order the channels appear, `ZXY` meaning
//!   `R = Rz(a) · Rx(b) · Ry(c)`: the rotation matrices multiply left to right in the
//!   listed order, and a point in the child frame is mapped to the parent frame by `R·p`.
//!   This is the intrinsic reading of the channel list, and the one BVH tools use.
//! - Quaternions are `glam::DQuat` (x, y, z, w), unit length.
//! - A rotation vector is `θ·n` (axis `n`, angle `θ` in radians). A time series of
//!   rotation vectors is kept continuous with [`rotvec_continuous`]: of all vectors that
//!   describe the same rotation (`θ·n + 2πk·n`, and the same for `−q`), it picks the one
//!   nearest to the previous frame's, so that there is no jump at ±π.

use glam::{DMat3, DQuat, DVec3};
use std::f64::consts::PI;

/// One of the three coordinate axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis (up, in mps' canonical frame).
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The axis with index 0, 1 or 2.
    pub fn from_index(i: usize) -> Axis {
        match i % 3 {
            0 => Axis::X,
            1 => Axis::Y,
            _ => Axis::Z,
        }
    }

    /// The unit vector along this axis.
    pub fn unit(self) -> DVec3 {
        match self {
            Axis::X => DVec3::X,
            Axis::Y => DVec3::Y,
            Axis::Z => DVec3::Z,
        }
    }

    /// The upper-case letter of this axis.
    pub fn letter(self) -> char {
        match self {
            Axis::X => 'X',
            Axis::Y => 'Y',
            Axis::Z => 'Z',
        }
    }
}

/// The order of up to three distinct rotation axes, as listed by a joint's channels.
///
/// Orders with fewer than three axes (a joint with one or two rotation channels) are
/// allowed; the missing angles are zero. Repeated axes (proper Euler angles such as
/// `ZXZ`) are not: no motion-capture format we read produces them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct EulerOrder {
    axes: [Axis; 3],
    len: u8,
}

impl EulerOrder {
    /// The most common BVH order.
    pub const ZXY: EulerOrder = EulerOrder { axes: [Axis::Z, Axis::X, Axis::Y], len: 3 };
    /// Also common (CMU's cgspeed conversion).
    pub const ZYX: EulerOrder = EulerOrder { axes: [Axis::Z, Axis::Y, Axis::X], len: 3 };

    /// An order from a list of distinct axes (0 to 3 of them); `None` if an axis repeats.
    pub fn new(axes: &[Axis]) -> Option<EulerOrder> {
        if axes.len() > 3 {
            return None;
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].contains(a) {
                return None;
            }
        }
        let mut full = [Axis::X; 3];
        full[..axes.len()].copy_from_slice(axes);
        Some(EulerOrder { axes: full, len: axes.len() as u8 })
    }

    /// Parses letters such as `"ZXY"` (case-insensitive).
    pub fn parse(s: &str) -> Option<EulerOrder> {
        let mut axes = Vec::with_capacity(3);
        for c in s.chars() {
            axes.push(match c.to_ascii_uppercase() {
                'X' => Axis::X,
                'Y' => Axis::Y,
                'Z' => Axis::Z,
                _ => return None,
            });
        }
        EulerOrder::new(&axes)
    }

    /// The axes, in channel order.
    pub fn axes(&self) -> &[Axis] {
        &self.axes[..self.len as usize]
    }

    /// The axes as letters, e.g. `"ZXY"`.
    pub fn letters(&self) -> String {
        self.axes().iter().map(|a| a.letter()).collect()
    }

    /// These axes completed to three distinct ones (missing axes appended in x, y, z order).
    fn completed(&self) -> [Axis; 3] {
        let mut out = self.axes;
        let mut n = self.len as usize;
        for a in [Axis::X, Axis::Y, Axis::Z] {
            if n < 3 && !out[..n].contains(&a) {
                out[n] = a;
                n += 1;
            }
        }
        out
    }
}

/// The rotation `R = R_a1(angles[0]) · R_a2(angles[1]) · R_a3(angles[2])` for the axes of
/// `order`; angles past the order's length are ignored.
pub fn euler_to_quat(order: EulerOrder, angles_rad: [f64; 3]) -> DQuat {
    let mut q = DQuat::IDENTITY;
    for (axis, angle) in order.axes().iter().zip(angles_rad) {
        q *= DQuat::from_axis_angle(axis.unit(), angle);
    }
    q
}

/// Euler angles (radians) of `q` in the given order, such that
/// [`euler_to_quat`]`(order, angles)` is the same rotation as `q`.
///
/// For a three-axis order `i, j, k` with `R = Ri(α) Rj(β) Rk(γ)` and `s = +1` when
/// `(i, j, k)` is a cyclic permutation of `(x, y, z)`, `s = −1` otherwise:
/// `β = asin(s·R[i][k])`, `α = atan2(−s·R[j][k], R[k][k])`, `γ = atan2(−s·R[i][j], R[i][i])`.
/// At gimbal lock (`cos β ≈ 0`) `γ` is set to 0 and `α` read from `R·Rj(β)ᵀ`.
/// Orders with fewer axes are completed with the missing axes; the angles of those come
/// out as zero for a rotation that the short order can express, and are dropped.
pub fn quat_to_euler(order: EulerOrder, q: DQuat) -> [f64; 3] {
    let axes = order.completed();
    let (i, j, k) = (axes[0].index(), axes[1].index(), axes[2].index());
    let m = DMat3::from_quat(q.normalize());
    // glam is column-major: element (row r, column c) is m.col(c)[r].
    let r = |row: usize, col: usize| m.col(col)[row];
    let s = if (j + 3 - i) % 3 == 1 { 1.0 } else { -1.0 };
    let sin_b = (s * r(i, k)).clamp(-1.0, 1.0);
    let cos_b = (r(i, i) * r(i, i) + r(i, j) * r(i, j)).sqrt();
    let beta = sin_b.atan2(cos_b);
    let (alpha, gamma) = if cos_b > 1e-9 {
        ((-s * r(j, k)).atan2(r(k, k)), (-s * r(i, j)).atan2(r(i, i)))
    } else {
        // Gimbal lock: R = Ri(α)·Rj(β) with γ = 0, so Ri(α) = R·Rj(β)ᵀ.
        let rj = DMat3::from_axis_angle(axes[1].unit(), beta);
        let mi = m * rj.transpose();
        let (jj, kk) = ((i + 1) % 3, (i + 2) % 3);
        let alpha = mi.col(jj)[kk].atan2(mi.col(jj)[jj]);
        (alpha, 0.0)
    };
    // Every rotation has a second Tait-Bryan solution (α + π, π − β, γ + π). A short
    // order needs the one whose dropped angle is zero, which is the second one when the
    // middle angle lies outside (−π/2, π/2).
    let (alpha, beta) = if order.axes().len() < 3 && gamma.abs() > PI / 2.0 {
        (wrap_angle(alpha + PI), wrap_angle(PI - beta))
    } else {
        (alpha, beta)
    };
    let mut out = [alpha, beta, gamma];
    for v in out.iter_mut().skip(order.axes().len()) {
        *v = 0.0;
    }
    out
}

/// The rotation vector `θ·n` of `q`, with `θ` in `[0, π]`.
pub fn quat_to_rotvec(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-12 {
        // θ ≈ 2·s, n ≈ v/s: the vector is ≈ 2·v.
        return 2.0 * v;
    }
    let theta = 2.0 * s.atan2(q.w);
    v * (theta / s)
}

/// The quaternion of the rotation vector `v` (any length: angles past π wrap).
pub fn rotvec_to_quat(v: DVec3) -> DQuat {
    let theta = v.length();
    if theta < 1e-12 {
        return DQuat::from_xyzw(v.x * 0.5, v.y * 0.5, v.z * 0.5, 1.0).normalize();
    }
    DQuat::from_axis_angle(v / theta, theta)
}

/// The rotation vector of `q` nearest to `prev`: among `θ·n + 2πk·n` (all the vectors of
/// the same rotation), the one closest to the previous frame's vector. Applied frame by
/// frame this gives a series without ±π flips.
pub fn rotvec_continuous(prev: DVec3, q: DQuat) -> DVec3 {
    let v = quat_to_rotvec(q);
    let theta = v.length();
    if theta < 1e-12 {
        // The identity: its other representatives are 2πk·m for any unit m; the one
        // along prev's direction is nearest.
        let p = prev.length();
        if p < PI {
            return v;
        }
        let k = (p / (2.0 * PI)).round();
        return prev / p * (2.0 * PI * k) + v;
    }
    let n = v / theta;
    // Project prev on the axis and choose k so that θ + 2πk is nearest to it.
    let along = prev.dot(n);
    let k = ((along - theta) / (2.0 * PI)).round();
    n * (theta + 2.0 * PI * k)
}

/// Makes a series of rotation vectors continuous in place (see [`rotvec_continuous`]).
pub fn make_rotvecs_continuous(series: &mut [DVec3]) {
    for t in 1..series.len() {
        let q = rotvec_to_quat(series[t]);
        series[t] = rotvec_continuous(series[t - 1], q);
    }
}

/// The angle (radians, in `[0, π]`) of the rotation taking `a` to `b`: the geodesic
/// distance on the rotation group.
pub fn angle_between(a: DQuat, b: DQuat) -> f64 {
    // 2·atan2(|v|, |w|) of the relative rotation: accurate near zero, where 2·acos(w)
    // loses half the digits.
    let d = a.conjugate() * b;
    let v = DVec3::new(d.x, d.y, d.z).length();
    2.0 * v.atan2(d.w.abs())
}

/// `b` or `−b`, whichever lies in the same hemisphere as `a` (their dot product ≥ 0), so
/// that averaging and interpolating quaternions take the short way.
pub fn align_hemisphere(a: DQuat, b: DQuat) -> DQuat {
    if a.dot(b) < 0.0 {
        -b
    } else {
        b
    }
}

/// The heading (yaw, radians) of a rotation about the vertical y axis: the angle of the
/// rotated +z axis on the ground plane, measured from +z towards +x.
pub fn yaw_of(q: DQuat) -> f64 {
    let f = q * DVec3::Z;
    f.x.atan2(f.z)
}

/// Splits `q` into a rotation about y (`twist`, the heading) and the rest (`swing`), with
/// `q = twist · swing`.
pub fn split_yaw(q: DQuat) -> (DQuat, DQuat) {
    let twist = DQuat::from_rotation_y(yaw_of(q));
    (twist, twist.inverse() * q)
}

/// Wraps an angle to `(−π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    let mut x = (a + PI).rem_euclid(2.0 * PI) - PI;
    if x <= -PI {
        x += 2.0 * PI;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn all_orders() -> Vec<EulerOrder> {
        ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"].iter().map(|s| EulerOrder::parse(s).unwrap()).collect()
    }

    fn same_rotation(a: DQuat, b: DQuat) -> bool {
        angle_between(a, b) < 1e-9
    }

    #[test]
    fn zxy_is_rz_rx_ry() {
        let q = euler_to_quat(EulerOrder::ZXY, [0.1, 0.2, 0.3]);
        let m = DMat3::from_rotation_z(0.1) * DMat3::from_rotation_x(0.2) * DMat3::from_rotation_y(0.3);
        assert!(same_rotation(q, DQuat::from_mat3(&m)));
    }

    #[test]
    fn repeated_axes_are_refused() {
        assert!(EulerOrder::parse("ZXZ").is_none());
        assert!(EulerOrder::parse("ZXYX").is_none());
        assert!(EulerOrder::parse("ZQY").is_none());
    }

    #[test]
    fn gimbal_lock_round_trips() {
        for order in all_orders() {
            for b in [PI / 2.0, -PI / 2.0] {
                let q = euler_to_quat(order, [0.7, b, -0.4]);
                let e = quat_to_euler(order, q);
                assert!(same_rotation(q, euler_to_quat(order, e)), "{}", order.letters());
            }
        }
    }

    #[test]
    fn short_orders_round_trip() {
        let order = EulerOrder::parse("Y").unwrap();
        let q = euler_to_quat(order, [1.3, 0.0, 0.0]);
        let e = quat_to_euler(order, q);
        assert!((e[0] - 1.3).abs() < 1e-12 && e[1].abs() < 1e-12 && e[2] == 0.0);
        let order = EulerOrder::parse("XZ").unwrap();
        let q = euler_to_quat(order, [0.4, -2.0, 0.0]);
        assert!(same_rotation(q, euler_to_quat(order, quat_to_euler(order, q))));
    }

    #[test]
    fn continuity_across_pi() {
        // A rotation about y sweeping through π: the raw vectors flip sign, the
        // continuous ones keep growing.
        let mut prev = DVec3::ZERO;
        let mut last_angle: f64 = 0.0;
        for i in 0..200 {
            let a = i as f64 * 0.05;
            let v = rotvec_continuous(prev, DQuat::from_rotation_y(a));
            assert!((v - prev).length() < 0.051 + 1e-9, "jump at {a}");
            assert!(same_rotation(rotvec_to_quat(v), DQuat::from_rotation_y(a)));
            last_angle = v.y;
            prev = v;
        }
        assert!((last_angle - 199.0 * 0.05).abs() < 1e-9);
    }

    #[test]
    fn yaw_split() {
        let q = DQuat::from_rotation_y(0.8) * DQuat::from_rotation_x(0.3);
        assert!((yaw_of(q) - 0.8).abs() < 1e-12);
        let (t, s) = split_yaw(q);
        assert!(same_rotation(t * s, q));
        assert!(yaw_of(s).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
    }

    fn angle() -> impl Strategy<Value = f64> {
        -PI..PI
    }

    proptest! {
        #[test]
        fn euler_round_trip(a in angle(), b in angle(), c in angle(), o in 0usize..6) {
            let order = all_orders()[o];
            let q = euler_to_quat(order, [a, b, c]);
            let e = quat_to_euler(order, q);
            prop_assert!(same_rotation(q, euler_to_quat(order, e)));
            // Away from gimbal lock, and with the middle angle in (−π/2, π/2), the angles
            // themselves come back.
            if b.abs() < PI / 2.0 - 1e-3 {
                prop_assert!((wrap_angle(e[0] - a)).abs() < 1e-9);
                prop_assert!((e[1] - b).abs() < 1e-9);
                prop_assert!((wrap_angle(e[2] - c)).abs() < 1e-9);
            }
        }

        #[test]
        fn rotvec_round_trip(x in -3.0f64..3.0, y in -3.0f64..3.0, z in -3.0f64..3.0) {
            let v = DVec3::new(x, y, z);
            let q = rotvec_to_quat(v);
            prop_assert!(same_rotation(q, rotvec_to_quat(quat_to_rotvec(q))));
            prop_assert!(quat_to_rotvec(q).length() <= PI + 1e-12);
            if v.length() < PI - 1e-6 {
                prop_assert!((quat_to_rotvec(q) - v).length() < 1e-9);
            }
        }

        #[test]
        fn matrix_round_trip(a in angle(), b in angle(), c in angle()) {
            let q = euler_to_quat(EulerOrder::ZYX, [a, b, c]);
            let m = DMat3::from_quat(q);
            prop_assert!(same_rotation(q, DQuat::from_mat3(&m)));
            let p = DVec3::new(0.3, -1.2, 2.0);
            prop_assert!(((q * p) - (m * p)).length() < 1e-12);
        }

        #[test]
        fn continuous_stays_same_rotation(x in -3.0f64..3.0, y in -3.0f64..3.0, z in -3.0f64..3.0,
                                          px in -9.0f64..9.0, py in -9.0f64..9.0, pz in -9.0f64..9.0) {
            let q = rotvec_to_quat(DVec3::new(x, y, z));
            let prev = DVec3::new(px, py, pz);
            let v = rotvec_continuous(prev, q);
            prop_assert!(same_rotation(rotvec_to_quat(v), q));
            // Never farther from prev than the principal vector is.
            prop_assert!((v - prev).length() <= (quat_to_rotvec(q) - prev).length() + 1e-9);
        }
    }
}
