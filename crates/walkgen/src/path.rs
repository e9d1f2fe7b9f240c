//! The gait clock and the root's path on the ground.
//!
//! **Clock.** The gait phase φ counts gait cycles: φ = φ₀ + f·t with the cycle rate
//! f = v / 2L (speed over stride length). At integer φ the left heel strikes, at
//! φ + ½ the right one. Each foot is on the ground for the first β (the duty factor) of
//! its own cycle; its mid-stance, when the hip passes over the ankle, is at c ≈ 0.45β
//! after its heel strike (0.35β when running: a runner lands nearer under the body).
//! The clock runs at a constant rate: the per-step variation is in the distance covered,
//! not in the timing.
//!
//! **Path.** The root travels along an arc of constant curvature κ = ω / v (turn rate
//! over speed; a straight line when ω = 0) that starts at the origin heading +z. The
//! heading after arc length s is ψ(s) = κs, measured from +z towards +x like
//! [`mps_model::rotation::yaw_of`]; positive κ bends towards +x, the walker's left. The
//! point is the chord of the arc, `P(s) = (2/κ)·sin(κs/2)·forward(κs/2)`, which tends
//! to `s·forward(0)` as κ → 0 without dividing by zero.
//!
//! **Progress.** The distance covered by time t is
//! `s(t) = v·t − (m·v / 4πf)·sin 4π(φ − c) + J·n(2φ)`, less its value at t = 0. The
//! second term makes the speed `v·(1 − m·cos 4π(φ − c))` dip to its lowest at each
//! mid-stance, twice a cycle, as the body vaults over the stance leg and trades speed for
//! height; the third adds smooth random noise n (one value per step) of a couple of
//! centimetres, so steps differ slightly in length and speed. Both average out: the mean
//! speed is v.

use crate::params::{Gait, GaitParams};
use crate::rng::{value_noise, Stream};
use glam::DVec3;
use std::f64::consts::TAU;

/// When, within one foot's cycle, the events of the gait happen.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Timing {
    /// Duty factor β: fraction of the cycle the foot is on the ground.
    pub duty: f64,
    /// Phase after heel strike at which the hip passes over the ankle, cycles.
    pub midstance: f64,
    /// Fraction of the stance at which the foot is flat after the heel strike.
    pub load_end: f64,
    /// Fraction of the stance at which the heel starts to rise.
    pub heel_off: f64,
    /// True for a run (the pelvis is lowest, not highest, at mid-stance).
    pub running: bool,
    /// Fraction of the leg's full length the IK may use for a planted foot: 0.997 when
    /// walking (about 9° of knee flexion at full reach, as at a walk's heel strike),
    /// 0.985 when running (about 20°, as at a run's touchdown). A knee much straighter
    /// than that turns fast for a small change in the hip–ankle distance.
    pub reach: f64,
    /// Time warp of the swing foot's forward ease (see `crate::feet`): 0.9 when walking,
    /// 1 (none) when running.
    pub swing_warp: f64,
}

impl Timing {
    /// The timing of a gait (see the module docs).
    pub(crate) fn of(p: &GaitParams) -> Timing {
        let duty = p.duty_factor();
        match p.gait {
            Gait::Walk => Timing {
                duty,
                midstance: 0.45 * duty,
                load_end: 0.13,
                heel_off: 0.5,
                running: false,
                reach: 0.997,
                swing_warp: 0.9,
            },
            Gait::Run => Timing {
                duty,
                midstance: 0.35 * duty,
                load_end: 0.08,
                heel_off: 0.25,
                running: true,
                reach: 0.985,
                swing_warp: 1.0,
            },
        }
    }
}

/// The unit vector of heading `yaw` on the ground.
pub(crate) fn forward(yaw: f64) -> DVec3 {
    DVec3::new(yaw.sin(), 0.0, yaw.cos())
}

/// The unit vector to the walker's left when heading `yaw`.
pub(crate) fn left(yaw: f64) -> DVec3 {
    DVec3::new(yaw.cos(), 0.0, -yaw.sin())
}

/// The clock and the path of one clip.
#[derive(Debug, Clone)]
pub(crate) struct Path {
    speed: f64,
    curvature: f64,
    cycle_hz: f64,
    start_phase: f64,
    midstance: f64,
    wobble_m: f64,
    jitter_m: f64,
    seed: u64,
    s_at_zero: f64,
}

impl Path {
    /// The path of a clip with these parameters.
    pub(crate) fn new(p: &GaitParams, timing: &Timing) -> Path {
        let cycle_hz = 1.0 / p.cycle_s();
        let v = p.speed_m_per_s;
        let mut path = Path {
            speed: v,
            curvature: p.turn_rate_rad_per_s / v,
            cycle_hz,
            start_phase: p.start_phase,
            midstance: timing.midstance,
            wobble_m: p.style.speed_wobble * v / (2.0 * TAU * cycle_hz),
            jitter_m: p.variation * 0.02 * p.step_length(),
            seed: p.seed,
            s_at_zero: 0.0,
        };
        path.s_at_zero = path.raw_progress(0.0);
        path
    }

    /// The gait phase at time `t`, cycles.
    pub(crate) fn phase(&self, t: f64) -> f64 {
        self.start_phase + self.cycle_hz * t
    }

    /// The time at which the phase is `phase`.
    pub(crate) fn time_of(&self, phase: f64) -> f64 {
        (phase - self.start_phase) / self.cycle_hz
    }

    fn raw_progress(&self, t: f64) -> f64 {
        let phi = self.phase(t);
        self.speed * t - self.wobble_m * (2.0 * TAU * (phi - self.midstance)).sin()
            + self.jitter_m * value_noise(self.seed, Stream::Progress, 0, 2.0 * phi)
    }

    /// Distance along the path covered by time `t`, metres (zero at t = 0).
    pub(crate) fn progress_m(&self, t: f64) -> f64 {
        self.raw_progress(t) - self.s_at_zero
    }

    /// The heading after `s` metres, radians.
    pub(crate) fn heading(&self, s: f64) -> f64 {
        self.curvature * s
    }

    /// The point on the ground after `s` metres.
    pub(crate) fn point(&self, s: f64) -> DVec3 {
        let half = 0.5 * self.curvature * s;
        let chord = if half.abs() < 1e-4 { s * (1.0 - half * half / 6.0) } else { 2.0 * half.sin() / self.curvature };
        chord * forward(half)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_has_the_right_radius_and_heading() {
        let p = GaitParams { turn_rate_rad_per_s: 0.5, ..GaitParams::walk(1.0) };
        let path = Path::new(&p, &Timing::of(&p));
        // Radius 2 m, centre on the left at (2, 0).
        for i in 0..100 {
            let s = i as f64 * 0.2;
            let q = path.point(s);
            assert!(((q - DVec3::new(2.0, 0.0, 0.0)).length() - 2.0).abs() < 1e-9);
            let ahead = path.point(s + 1e-6) - q;
            let yaw = ahead.x.atan2(ahead.z);
            assert!(mps_model::rotation::wrap_angle(yaw - path.heading(s)).abs() < 1e-5);
        }
    }

    #[test]
    fn progress_is_monotone_with_the_mean_speed() {
        let p = GaitParams::default();
        let path = Path::new(&p, &Timing::of(&p));
        assert_eq!(path.progress_m(0.0), 0.0);
        let mut prev = 0.0;
        for i in 1..=600 {
            let s = path.progress_m(i as f64 / 60.0);
            assert!(s > prev);
            prev = s;
        }
        assert!((prev / 10.0 - 1.3).abs() < 0.01, "mean speed {}", prev / 10.0);
    }
}
