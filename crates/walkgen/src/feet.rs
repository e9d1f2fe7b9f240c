//! Footholds and the feet's trajectories: what keeps the feet planted.
//!
//! **Footholds.** Foot k of a side (its k-th stance) is put where the hip will pass over
//! it: at the path point reached at that stance's mid-stance time, moved sideways by half
//! the step width (plus a centimetre or so of per-step jitter), turned to the path's
//! heading there plus the toe-out angle. A foothold is the flat foot's ankle position and
//! yaw; the ball of the foot and the heel follow from the foot's shape.
//!
//! **Stance** (the first β of the foot's cycle, stance fraction u from 0 to 1) is a
//! roll over three rockers, each a rotation about a point that stays still:
//!
//! 1. heel rocker, u < u_load: the foot lands pitched toes-up by the heel-strike angle and
//!    rotates down about the heel to flat (smoothstep in u);
//! 2. flat, until u_heel_off: the foot does not move at all;
//! 3. forefoot rocker, u ≥ u_heel_off: the heel rises, the foot rotating about the ball
//!    of the foot (the `ToeBase` joint) up to the toe-off angle, while the toes bend back
//!    to stay flat on the ground. The rise accelerates (x² in the rocker's fraction x),
//!    so that the ankle is still climbing at toe-off and the stance leg does not snap
//!    straight as the hip moves away from the foot.
//!
//! So the ball of the foot is exactly still from the moment the foot is flat to toe-off,
//! and the heel is still while the foot rolls down onto the ground.
//!
//! **Swing** (the rest of the cycle, swing fraction w from 0 to 1) carries the foot from
//! its toe-off pose on foothold k to its heel-strike pose on foothold k + 1.
//!
//! - The ankle's ground position follows a cubic ease that starts at rest and ends at the
//!   walking speed: as in captured walks, the foot keeps pace with the hip until the heel
//!   strikes, so that the leg is straightest at the strike itself rather than a few
//!   frames before it (which would make the knee snap straight and bend again). When
//!   walking, the ease is taken at w^0.9, which brings the foot forward a little sooner,
//!   while the knee is still well bent, and so straightens the knee less abruptly.
//! - The foot's yaw and pitch follow the minimum-jerk ease (zero speed and acceleration
//!   at both ends).
//! - The ankle is lifted, up to 6 cm of the lift, by `(27/4)·w·(1 − w)²`, a profile that
//!   rises fast (the toes clear the floor within a frame or two of toe-off, before the
//!   foot has moved forward much), peaks a third of the way through, while the foot is
//!   still behind the body, and settles slowly onto the heel. Any lift beyond that (a
//!   run's high heel kick) follows `w²·(1 − w)³`, scaled to peak at 1, which starts and
//!   ends at rest and peaks at w = 0.4, so that a high lift does not jerk the knee at
//!   toe-off.
//! - When the step width is small the swing foot also swings out sideways, `sin(πw)`
//!   shaped, to pass the stance ankle.

use crate::params::GaitParams;
use crate::path::{left, Path, Timing};
use crate::rng::{minimum_jerk, noise_at, smoothstep, Stream};
use crate::skeleton::{ANKLE_HEIGHT_M, ANKLE_TO_HEEL, ANKLE_TO_TOE};
use glam::{DQuat, DVec3};
use std::f64::consts::PI;

/// Sideways jitter of a foothold at variation 1, metres.
const LATERAL_JITTER_M: f64 = 0.012;
/// Yaw jitter of a foothold at variation 1, radians.
const YAW_JITTER_RAD: f64 = 0.04;
/// The part of the swing lift that rises quickly, to clear the toes, metres.
const QUICK_LIFT_M: f64 = 0.06;
/// The swing foot's forward speed when it lands, as a fraction of the walking speed (the
/// ease's end slope is kept under 0.6, so a run lands a little slower).
const LANDING_SPEED: f64 = 1.0;
/// The swing ankle passes at least this far (half of it each side) from the other foot's line.
const SWING_CLEARANCE_M: f64 = 0.14;

/// Left or right.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// The walker's left, +x in the rest pose.
    Left,
    /// The walker's right.
    Right,
}

impl Side {
    /// Both sides, left first (the order of [`crate::skeleton::idx::LEG`]).
    pub(crate) const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// 0 for the left, 1 for the right.
    pub(crate) fn index(self) -> usize {
        self as usize
    }

    /// +1 for the left, −1 for the right: the sign of the side along the left vector.
    pub(crate) fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// The phase of this foot's heel strike within the cycle.
    pub(crate) fn phase_offset(self) -> f64 {
        match self {
            Side::Left => 0.0,
            Side::Right => 0.5,
        }
    }
}

/// A foot's world pose: ankle position, yaw about +y, pitch about the foot's x axis
/// (positive = toes down, heel up) and the toes' bend relative to the foot (same sign).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FootPose {
    /// World position of the ankle (the `Foot` joint).
    pub ankle: DVec3,
    /// Heading of the foot, radians.
    pub yaw: f64,
    /// Pitch of the foot, radians; positive lifts the heel.
    pub pitch: f64,
    /// Local pitch of the toes relative to the foot, radians.
    pub toe_bend: f64,
}

impl FootPose {
    /// The foot's world rotation: yaw, then pitch.
    pub(crate) fn rotation(&self) -> DQuat {
        DQuat::from_rotation_y(self.yaw) * DQuat::from_rotation_x(self.pitch)
    }
}

/// Where one stance puts the foot: the flat foot's ankle and its yaw.
#[derive(Debug, Clone, Copy)]
struct Foothold {
    ankle: DVec3,
    yaw: f64,
}

/// Plans one foot's footholds and poses.
pub(crate) struct FootPlanner<'a> {
    side: Side,
    params: &'a GaitParams,
    timing: &'a Timing,
    path: &'a Path,
}

impl<'a> FootPlanner<'a> {
    /// The planner of one side's foot.
    pub(crate) fn new(side: Side, params: &'a GaitParams, timing: &'a Timing, path: &'a Path) -> Self {
        FootPlanner { side, params, timing, path }
    }

    /// The foot's pose at gait phase `phase`.
    pub(crate) fn pose(&self, phase: f64) -> FootPose {
        let own = phase - self.side.phase_offset();
        let k = own.floor();
        let p = own - k;
        let beta = self.timing.duty;
        if p < beta {
            self.stance(&self.foothold(k as i64), p / beta)
        } else {
            self.swing(k as i64, (p - beta) / (1.0 - beta))
        }
    }

    /// The k-th foothold of this foot (see the module docs).
    fn foothold(&self, k: i64) -> Foothold {
        let (p, side) = (self.params, self.side);
        let phase = k as f64 + side.phase_offset() + self.timing.midstance;
        let s = self.path.progress_m(self.path.time_of(phase));
        let heading = self.path.heading(s);
        let salt = side.index() as u64;
        let jitter = |stream, scale: f64| p.variation * scale * noise_at(p.seed, stream, salt, k);
        let lateral = side.sign() * 0.5 * p.style.step_width_m + jitter(Stream::FootLateral, LATERAL_JITTER_M);
        let ground = self.path.point(s) + left(heading) * lateral;
        Foothold {
            ankle: ground + DVec3::Y * ANKLE_HEIGHT_M,
            yaw: heading + side.sign() * p.style.toe_out_rad + jitter(Stream::FootYaw, YAW_JITTER_RAD),
        }
    }

    /// The pose at stance fraction `u` on `hold`: the three rockers of the module docs.
    fn stance(&self, hold: &Foothold, u: f64) -> FootPose {
        let (t, st) = (self.timing, &self.params.style);
        let flat = FootPose { ankle: hold.ankle, yaw: hold.yaw, pitch: 0.0, toe_bend: 0.0 };
        if u < t.load_end {
            let pitch = -st.heel_strike_rad * (1.0 - smoothstep(u / t.load_end));
            rocker(flat, pitch, ANKLE_TO_HEEL, 0.0)
        } else if u < t.heel_off {
            flat
        } else {
            let x = (u - t.heel_off) / (1.0 - t.heel_off);
            let pitch = st.toe_off_rad * x * x;
            rocker(flat, pitch, ANKLE_TO_TOE, -pitch)
        }
    }

    /// The ease's end slope that lands the foot at [`LANDING_SPEED`] of the walking speed.
    fn landing_speed(&self, from: &FootPose, to: &FootPose) -> f64 {
        let p = self.params;
        let distance = (to.ankle - from.ankle).with_y(0.0).length();
        let swing_s = (1.0 - self.timing.duty) * p.cycle_s();
        (LANDING_SPEED * p.speed_m_per_s * swing_s / distance.max(1e-3)).clamp(0.0, 0.6)
    }

    /// The pose at swing fraction `w` between footholds `k` and `k + 1`.
    fn swing(&self, k: i64, w: f64) -> FootPose {
        let st = &self.params.style;
        let from = self.stance(&self.foothold(k), 1.0);
        let to = self.stance(&self.foothold(k + 1), 0.0);
        let h = landing_ease(w, self.landing_speed(&from, &to), self.timing.swing_warp);
        let turn = minimum_jerk(w);
        let lerp = |a: f64, b: f64| a + (b - a) * turn;
        let yaw = lerp(from.yaw, to.yaw);
        let lift = swing_lift(st.foot_lift_m, w);
        let bulge = 0.5 * (SWING_CLEARANCE_M - st.step_width_m).max(0.0) * (PI * w).sin();
        FootPose {
            ankle: from.ankle.lerp(to.ankle, h) + DVec3::Y * lift + left(yaw) * (self.side.sign() * bulge),
            yaw,
            pitch: lerp(from.pitch, to.pitch),
            toe_bend: from.toe_bend * (1.0 - smoothstep(w / 0.6)),
        }
    }
}

/// The swing ankle's lift above the line from lift-off to landing at swing fraction `w`
/// (see the module docs): up to [`QUICK_LIFT_M`] on the quick profile, the rest on the
/// slow one.
fn swing_lift(lift_m: f64, w: f64) -> f64 {
    let quick = lift_m.min(QUICK_LIFT_M);
    let (w, v) = (w.clamp(0.0, 1.0), 1.0 - w.clamp(0.0, 1.0));
    quick * 6.75 * w * v * v + (lift_m - quick) * w * w * v * v * v / 0.03456
}

/// A cubic ease from 0 to 1 on `[0, 1]` that starts at rest and ends with slope
/// `end_slope`: `h(x) = (3 − e)·x² + (e − 2)·x³`, monotone for e in [0, 3].
///
/// The ease is taken at `w^warp`: a warp under 1 moves the foot forward a little sooner,
/// while the knee is still well bent, so that it straightens less abruptly at the end.
fn landing_ease(w: f64, end_slope: f64, warp: f64) -> f64 {
    let e = end_slope / warp;
    let x = w.clamp(0.0, 1.0).powf(warp);
    x * x * ((3.0 - e) + (e - 2.0) * x)
}

/// `flat` rotated by `pitch` about the point `pivot` (in the foot's frame) that stays still.
fn rocker(flat: FootPose, pitch: f64, pivot: DVec3, toe_bend: f64) -> FootPose {
    let heading = DQuat::from_rotation_y(flat.yaw);
    let fixed = flat.ankle + heading * pivot;
    let pose = FootPose { pitch, toe_bend, ..flat };
    FootPose { ankle: fixed - pose.rotation() * pivot, ..pose }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default walk's parameters, timing and path.
    fn default_walk() -> (GaitParams, Timing, Path) {
        let p = GaitParams::default();
        let timing = Timing::of(&p);
        let path = Path::new(&p, &timing);
        (p, timing, path)
    }

    fn toe(pose: &FootPose) -> DVec3 {
        pose.ankle + pose.rotation() * ANKLE_TO_TOE
    }

    #[test]
    fn the_ball_of_the_foot_stays_put_from_flat_to_toe_off() {
        let (p, timing, path) = default_walk();
        let foot = FootPlanner::new(Side::Left, &p, &timing, &path);
        let beta = timing.duty;
        let start = toe(&foot.pose(2.0 + timing.load_end * beta));
        for i in 0..=100 {
            let u = timing.load_end + (1.0 - timing.load_end) * i as f64 / 100.0;
            let pose = foot.pose(2.0 + u * beta * 0.99999);
            assert!((toe(&pose) - start).length() < 1e-9, "moved at u = {u}");
        }
        assert!((start.y - crate::skeleton::TOE_HEIGHT_M).abs() < 1e-12);
    }

    #[test]
    fn swing_joins_the_stances() {
        let (p, timing, path) = default_walk();
        let foot = FootPlanner::new(Side::Right, &p, &timing, &path);
        let (beta, eps) = (timing.duty, 1e-9);
        let end_of_stance = foot.pose(1.5 + beta - eps);
        let start_of_swing = foot.pose(1.5 + beta + eps);
        assert!((end_of_stance.ankle - start_of_swing.ankle).length() < 1e-6);
        let end_of_swing = foot.pose(2.5 - eps);
        let landing = foot.pose(2.5 + eps);
        assert!((end_of_swing.ankle - landing.ankle).length() < 1e-6);
        assert!((end_of_swing.pitch - landing.pitch).abs() < 1e-6);
    }
}
