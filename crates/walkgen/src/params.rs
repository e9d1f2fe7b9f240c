//! What to generate: the gait, its speed and path, the body language, the sampling.
//!
//! Angles are radians, lengths metres, times seconds. "Amplitude" means half of the
//! peak-to-peak excursion unless a field says otherwise.

use std::fmt;

/// Walking (always a foot on the ground) or running (a flight phase between steps).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Gait {
    /// Walking: each foot is on the ground about 60% of the cycle, with double support.
    Walk,
    /// Running: each foot is on the ground under 40% of the cycle, with flight phases.
    Run,
}

/// The body language of a gait. [`Style::walk`], [`Style::feminine`] and [`Style::run`]
/// are presets; any field can be changed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Sideways distance between the left and right foot (ankle) lines, metres; negative
    /// values cross over, as on a catwalk.
    pub step_width_m: f64,
    /// How far each foot points outward from the heading, radians.
    pub toe_out_rad: f64,
    /// Amplitude of each upper arm's fore-and-aft swing at the shoulder, radians.
    pub arm_swing_rad: f64,
    /// Mean elbow flexion, radians (it grows as the arm swings forward).
    pub elbow_flex_rad: f64,
    /// Amplitude of the pelvis' side-to-side shift over the stance foot, metres.
    pub hip_sway_m: f64,
    /// Amplitude of pelvic list (the swing side's hip drops), radians.
    pub hip_roll_rad: f64,
    /// Amplitude of pelvic rotation about the vertical (the swing side's hip leads), radians.
    pub hip_yaw_rad: f64,
    /// Peak-to-peak vertical excursion of the pelvis, metres.
    pub bounce_m: f64,
    /// Forward lean of the trunk, radians.
    pub torso_lean_rad: f64,
    /// Peak lift of the swing ankle above the straight line from lift-off to landing,
    /// metres; it sets the foot's clearance and the swing knee's flexion.
    pub foot_lift_m: f64,
    /// Pitch of the foot, toes up, when the heel lands, radians.
    pub heel_strike_rad: f64,
    /// Pitch of the foot, heel up, when the toes leave the ground, radians.
    pub toe_off_rad: f64,
    /// Relative amplitude of the speed's rise and fall within each step (slowest at
    /// mid-stance), e.g. 0.05 for ±5%.
    pub speed_wobble: f64,
}

impl Style {
    /// An ordinary adult walk.
    pub fn walk() -> Style {
        Style {
            step_width_m: 0.10,
            toe_out_rad: 0.10,
            arm_swing_rad: 0.30,
            elbow_flex_rad: 0.30,
            hip_sway_m: 0.022,
            hip_roll_rad: 0.06,
            hip_yaw_rad: 0.07,
            bounce_m: 0.05,
            torso_lean_rad: 0.05,
            foot_lift_m: 0.07,
            heel_strike_rad: 0.30,
            toe_off_rad: 0.60,
            speed_wobble: 0.05,
        }
    }

    /// A "feminine" or catwalk walk: feet placed on one line, more hip roll and sway,
    /// less arm swing, an upright trunk.
    pub fn feminine() -> Style {
        Style {
            step_width_m: -0.01,
            toe_out_rad: 0.05,
            arm_swing_rad: 0.22,
            elbow_flex_rad: 0.35,
            hip_sway_m: 0.035,
            hip_roll_rad: 0.11,
            hip_yaw_rad: 0.12,
            bounce_m: 0.03,
            torso_lean_rad: 0.0,
            foot_lift_m: 0.06,
            heel_strike_rad: 0.25,
            toe_off_rad: 0.60,
            speed_wobble: 0.04,
        }
    }

    /// A jog or run: bent elbows, more lean, high knees, little sway.
    pub fn run() -> Style {
        Style {
            step_width_m: 0.06,
            toe_out_rad: 0.05,
            arm_swing_rad: 0.45,
            elbow_flex_rad: 1.40,
            hip_sway_m: 0.008,
            hip_roll_rad: 0.05,
            hip_yaw_rad: 0.08,
            bounce_m: 0.07,
            torso_lean_rad: 0.12,
            foot_lift_m: 0.22,
            heel_strike_rad: 0.12,
            toe_off_rad: 1.0,
            speed_wobble: 0.05,
        }
    }

    /// `self` + `t`·(`other` − `self`), field by field.
    pub fn lerp(&self, other: &Style, t: f64) -> Style {
        let l = |a: f64, b: f64| a + (b - a) * t;
        Style {
            step_width_m: l(self.step_width_m, other.step_width_m),
            toe_out_rad: l(self.toe_out_rad, other.toe_out_rad),
            arm_swing_rad: l(self.arm_swing_rad, other.arm_swing_rad),
            elbow_flex_rad: l(self.elbow_flex_rad, other.elbow_flex_rad),
            hip_sway_m: l(self.hip_sway_m, other.hip_sway_m),
            hip_roll_rad: l(self.hip_roll_rad, other.hip_roll_rad),
            hip_yaw_rad: l(self.hip_yaw_rad, other.hip_yaw_rad),
            bounce_m: l(self.bounce_m, other.bounce_m),
            torso_lean_rad: l(self.torso_lean_rad, other.torso_lean_rad),
            foot_lift_m: l(self.foot_lift_m, other.foot_lift_m),
            heel_strike_rad: l(self.heel_strike_rad, other.heel_strike_rad),
            toe_off_rad: l(self.toe_off_rad, other.toe_off_rad),
            speed_wobble: l(self.speed_wobble, other.speed_wobble),
        }
    }

    /// The fields with their names, for validation and summaries.
    fn fields(&self) -> [(&'static str, f64); 13] {
        // `[("name", s.name), …]`, each field written once.
        macro_rules! named {
            ($s:ident: $($f:ident),*) => {
                [$((stringify!($f), $s.$f)),*]
            };
        }
        named! { self: step_width_m, toe_out_rad, arm_swing_rad, elbow_flex_rad, hip_sway_m, hip_roll_rad,
        hip_yaw_rad, bounce_m, torso_lean_rad, foot_lift_m, heel_strike_rad, toe_off_rad, speed_wobble }
    }
}

/// Everything [`crate::generate`] needs. `Default` is a normal adult walk: 1.3 m/s
/// straight ahead for 6 s at 30 fps.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitParams {
    /// Walk or run.
    pub gait: Gait,
    /// Mean speed along the path, m/s.
    pub speed_m_per_s: f64,
    /// Rate of change of the heading, rad/s. Positive turns left: counter-clockwise seen
    /// from above (+y), the heading moving from +z towards +x, as
    /// [`mps_model::rotation::yaw_of`] measures it and as a `direction=ccw` circle route
    /// runs. Zero walks straight along +z. The path is an arc of radius speed / |turn rate|.
    pub turn_rate_rad_per_s: f64,
    /// Step length (heel strike of one foot to heel strike of the other), metres; `None`
    /// takes the typical length for the speed ([`GaitParams::step_length`]).
    pub step_length_m: Option<f64>,
    /// Body language.
    pub style: Style,
    /// Frames per second of the clip.
    pub fps: f64,
    /// Length of the clip, seconds (rounded to whole frames).
    pub duration_s: f64,
    /// Seed of the per-step variation.
    pub seed: u64,
    /// Scale of the per-step variation (step lengths, foot placement, arm swing): 0 gives
    /// a perfectly periodic gait, 1 a natural one.
    pub variation: f64,
    /// Where in the gait cycle the clip starts, in cycles: 0 is the left heel strike,
    /// 0.5 the right one.
    pub start_phase: f64,
}

impl Default for GaitParams {
    fn default() -> GaitParams {
        GaitParams::walk(1.3)
    }
}

impl GaitParams {
    /// A normal straight walk at `speed_m_per_s`, 6 s at 30 fps.
    pub fn walk(speed_m_per_s: f64) -> GaitParams {
        GaitParams {
            gait: Gait::Walk,
            speed_m_per_s,
            turn_rate_rad_per_s: 0.0,
            step_length_m: None,
            style: Style::walk(),
            fps: 30.0,
            duration_s: 6.0,
            seed: 0,
            variation: 1.0,
            start_phase: 0.0,
        }
    }

    /// A straight run at `speed_m_per_s`, 6 s at 30 fps.
    pub fn run(speed_m_per_s: f64) -> GaitParams {
        GaitParams { gait: Gait::Run, style: Style::run(), ..GaitParams::walk(speed_m_per_s) }
    }

    /// The step length in use: the given one, or the typical one for the speed, which
    /// grows with speed (0.36 m + 0.25 s·v when walking: 0.69 m at 1.3 m/s, a cadence
    /// of 114 steps a minute; 0.35 m + 0.25 s·v when running: 1.1 m at 3 m/s).
    pub fn step_length(&self) -> f64 {
        let v = self.speed_m_per_s;
        self.step_length_m.unwrap_or(match self.gait {
            Gait::Walk => 0.36 + 0.25 * v,
            Gait::Run => 0.35 + 0.25 * v,
        })
    }

    /// Steps per second (both feet counted).
    pub fn cadence_steps_per_s(&self) -> f64 {
        self.speed_m_per_s / self.step_length()
    }

    /// Duration of one gait cycle (two steps), seconds.
    pub fn cycle_s(&self) -> f64 {
        2.0 / self.cadence_steps_per_s()
    }

    /// Fraction of the cycle each foot spends on the ground: about 0.6 for a walk (a little
    /// more when slow, less when fast), under 0.4 for a run.
    pub fn duty_factor(&self) -> f64 {
        let v = self.speed_m_per_s;
        match self.gait {
            Gait::Walk => (0.68 - 0.06 * v).clamp(0.55, 0.66),
            Gait::Run => (0.45 - 0.025 * v).clamp(0.28, 0.45),
        }
    }

    /// Number of frames: the duration at the frame rate, rounded, at least 1.
    pub fn frames(&self) -> usize {
        ((self.duration_s * self.fps).round() as usize).max(1)
    }

    /// A short name for the clip, e.g. `walk_1.30mps_turn+0.00`.
    pub fn describe(&self) -> String {
        let kind = match self.gait {
            Gait::Walk => "walk",
            Gait::Run => "run",
        };
        format!("{kind}_{:.2}mps_turn{:+.2}", self.speed_m_per_s, self.turn_rate_rad_per_s)
    }

    /// Checks that the numbers describe a gait the generator can make: finite, positive
    /// where they must be, within human ranges.
    pub fn validate(&self) -> Result<(), GaitError> {
        let bad = |what: &str, v: f64, range: &str| Err(GaitError::Invalid(format!("{what} = {v} must be {range}")));
        let v = self.speed_m_per_s;
        if !(v.is_finite() && v > 0.05 && v <= 8.0) {
            return bad("speed_m_per_s", v, "in (0.05, 8]");
        }
        let w = self.turn_rate_rad_per_s;
        if !(w.is_finite() && w.abs() <= v / 0.5) {
            return bad("turn_rate_rad_per_s", w, "at most speed / 0.5 m (a 0.5 m radius)");
        }
        let l = self.step_length();
        if !(l.is_finite() && (0.15..=2.0).contains(&l)) {
            return bad("step length", l, "in [0.15, 2] m");
        }
        if !(self.fps.is_finite() && self.fps >= 1.0 && self.fps <= 1000.0) {
            return bad("fps", self.fps, "in [1, 1000]");
        }
        let n = self.duration_s * self.fps;
        if !(self.duration_s.is_finite() && self.duration_s > 0.0 && n <= 1e7) {
            return bad("duration_s", self.duration_s, "positive, at most 10⁷ frames");
        }
        if !(self.variation.is_finite() && (0.0..=3.0).contains(&self.variation)) {
            return bad("variation", self.variation, "in [0, 3]");
        }
        if !self.start_phase.is_finite() {
            return bad("start_phase", self.start_phase, "finite");
        }
        for (name, x) in self.style.fields() {
            if !x.is_finite() || x.abs() > 2.0 {
                return bad(name, x, "finite and at most 2 in size");
            }
        }
        let s = &self.style;
        if !(0.0..0.5).contains(&s.speed_wobble) {
            return bad("speed_wobble", s.speed_wobble, "in [0, 0.5)");
        }
        if !(-0.1..=0.4).contains(&s.step_width_m) {
            return bad("step_width_m", s.step_width_m, "in [-0.1, 0.4]");
        }
        Ok(())
    }
}

/// Why a clip cannot be generated.
#[derive(Debug, Clone, PartialEq)]
pub enum GaitError {
    /// A parameter out of range; the text names it.
    Invalid(String),
    /// The footholds are farther apart than the legs reach (a step too long for the
    /// skeleton, or a turn too sharp for the speed).
    Unreachable {
        /// The first frame where a foot cannot be reached.
        frame: usize,
    },
}

impl fmt::Display for GaitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GaitError::Invalid(why) => write!(f, "invalid gait parameters: {why}"),
            GaitError::Unreachable { frame } => write!(
                f,
                "at frame {frame} a foothold is out of the legs' reach: \
                 shorten the step or slow down"
            ),
        }
    }
}

impl std::error::Error for GaitError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_a_normal_walk() {
        let p = GaitParams::default();
        assert_eq!(p.frames(), 180);
        let spm = p.cadence_steps_per_s() * 60.0;
        assert!((105.0..125.0).contains(&spm), "{spm} steps/min");
        assert!((p.duty_factor() - 0.6).abs() < 0.01);
        assert!(p.validate().is_ok());
        assert!(GaitParams::run(3.0).duty_factor() < 0.4);
    }

    #[test]
    fn rejects_nonsense() {
        let mut p = GaitParams::walk(f64::NAN);
        assert!(p.validate().unwrap_err().to_string().contains("speed"));
        p.speed_m_per_s = 1.0;
        p.turn_rate_rad_per_s = 5.0;
        assert!(p.validate().unwrap_err().to_string().contains("turn_rate"));
        p.turn_rate_rad_per_s = 0.0;
        p.style.bounce_m = f64::INFINITY;
        assert!(p.validate().unwrap_err().to_string().contains("bounce_m"));
    }
}
