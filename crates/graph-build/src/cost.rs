//! What a transition costs the planner: how visible its junction will be.
//!
//! The paper's transition probability P(MP_j | MP_i) is a normalised similarity, and its
//! cost −lg P is nearly flat: with 21 successors per row every probability is near 1/21,
//! so a natural continuation costs 1.15 and the worst jump kept 1.39 (paper-analogue
//! library), and a planner jumps freely. [`CostModel::Junction`], the default, prices
//! what a viewer sees instead:
//!
//! ```text
//! natural successor (the next primitive of the same clip):   0
//! any other successor j of i:   J + W·D(i, j) + S·[style(i) ≠ style(j)]
//! D(i, j) = (d_t/q_t + d_p/q_p + d_e/q_e) / 3 + m
//! ```
//!
//! - d_t and d_p are the paper's trajectory and pose distances of i's out-window and j's
//!   in-window ([`crate::similarity`]): the discontinuity of pose and velocity that
//!   smoothing must hide over the window; d_e is the pose distance at the junction frame
//!   alone (the jump the smoothing starts from).
//! - m is the foot-contact mismatch: the fraction of (frame, foot) pairs over the compared
//!   frames whose contact bits differ (a planted foot that the next clip has in the air).
//! - q_t, q_p, q_e calibrate per library: the medians of d_t, d_p, d_e over a fixed sample
//!   of [`CALIBRATION_PAIRS`] (out-window, in-window) pairs of the library. A median pair
//!   is a clearly visible junction (typically the other foot forward), so D ≈ 1 is "a
//!   typical bad junction" whatever the skeleton, the units or the library's size, and a
//!   good jump has D of 0.1–0.3. Tiling a library with near-identical takes leaves the
//!   medians where they were.
//! - J (`--jump-cost`) is what any jump costs, W (`--junction-cost`) weighs D, S
//!   (`--style-cost`) is added when the two clips' styles ([`mps_model::style`]) differ.
//! - A successor that starts its clip has no in-window to compare: its D is 1, a typical
//!   junction.
//!
//! Units: the planner's costs are decimal logarithms of probability (the fitness is
//! −lg P(MP | R, s)), so J = 1 prices a jump like a tenfold drop in fitness, about 0.12 rad
//! of forced yaw at the default fitness scale. The defaults and the measurements that
//! chose them are in docs/DECISIONS.md.
//!
//! [`CostModel::Paper`] is the paper's −lg P of the normalised rows, unchanged.

use crate::similarity::{pose_distance, window_trajectory};
use crate::windows::{Motion, Window};
use mps_model::formats::library::{PrimitiveFile, CONTACT_LEFT, CONTACT_RIGHT};

/// (Out-window, in-window) pairs sampled to calibrate the junction distances.
pub const CALIBRATION_PAIRS: usize = 4096;

/// How edges are priced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CostModel {
    /// −lg of the paper's normalised transition probability.
    Paper,
    /// The visible junction (see the module docs).
    Junction(JunctionCosts),
}

/// The knobs of [`CostModel::Junction`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JunctionCosts {
    /// J: the cost of any jump.
    pub jump: f64,
    /// W: the weight of the junction distance D.
    pub junction: f64,
    /// S: added when the clips' styles differ.
    pub style: f64,
}

impl Default for JunctionCosts {
    fn default() -> Self {
        JunctionCosts { jump: 1.0, junction: 4.0, style: 2.0 }
    }
}

impl CostModel {
    /// The text form that goes into the graph's parameters.
    pub fn text(&self) -> String {
        match self {
            CostModel::Paper => "paper (-lg P)".into(),
            CostModel::Junction(c) => format!("junction (jump {}, junction {}, style {})", c.jump, c.junction, c.style),
        }
    }
}

/// The library's scales of the three junction distances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Median d_t of the sampled pairs.
    pub trajectory: f64,
    /// Median d_p.
    pub pose: f64,
    /// Median d_e (the pose at the junction frame).
    pub junction_pose: f64,
}

/// The three distances of a pair of windows and the contact mismatch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Junction {
    /// d_t.
    pub trajectory: f64,
    /// d_p.
    pub pose: f64,
    /// d_e.
    pub junction_pose: f64,
    /// m, in [0, 1].
    pub contact_mismatch: f64,
}

/// Measures the junction of out-window `a` into in-window `b`.
pub fn junction(motion: &Motion, a: Window, b: Window, alpha: f64) -> Junction {
    if a == b {
        return Junction { trajectory: 0.0, pose: 0.0, junction_pose: 0.0, contact_mismatch: 0.0 };
    }
    let n = a.len.min(b.len) as usize;
    let (ca, cb) = (motion.contacts(a.clip, a.last(n)), motion.contacts(b.clip, b.last(n)));
    let differ: u32 = ca
        .iter()
        .zip(cb)
        .map(|(x, y)| ((x ^ y) & CONTACT_LEFT != 0) as u32 + ((x ^ y) & CONTACT_RIGHT != 0) as u32)
        .sum();
    Junction {
        trajectory: window_trajectory(motion, a, b, alpha),
        pose: pose_distance(motion, a, b, n),
        junction_pose: pose_distance(motion, a, b, 1),
        contact_mismatch: differ as f64 / (2 * n.max(1)) as f64,
    }
}

/// splitmix64: the sample's deterministic pseudo-random numbers.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 1.0;
    }
    v.sort_by(f64::total_cmp);
    let m = v[v.len() / 2];
    // A library whose windows are all alike (one repeated pose) has nothing to scale by.
    if m > 1e-12 {
        m
    } else {
        1.0
    }
}

/// Calibrates the junction distances on a fixed sample of the library's pairs: out-window
/// of one primitive, in-window of another that is not its natural successor.
pub fn calibrate(motion: &Motion, primitives: &[PrimitiveFile], window: usize, alpha: f64) -> Calibration {
    let with_in: Vec<usize> = (0..primitives.len()).filter(|&j| primitives[j].start > 0).collect();
    let (mut t, mut p, mut e) = (Vec::new(), Vec::new(), Vec::new());
    if !with_in.is_empty() {
        let mut state = 0x6D70_735F_636F_7374; // "mps_cost"
        let attempts = CALIBRATION_PAIRS * 4;
        for _ in 0..attempts {
            if t.len() >= CALIBRATION_PAIRS {
                break;
            }
            let i = (splitmix(&mut state) % primitives.len() as u64) as usize;
            let j = with_in[(splitmix(&mut state) % with_in.len() as u64) as usize];
            let (pi, pj) = (&primitives[i], &primitives[j]);
            if pi.clip == pj.clip && pj.start == pi.end {
                continue;
            }
            let (Some(b), a) = (Window::in_of(pj, window), Window::out_of(pi, window)) else { continue };
            let d = junction(motion, a, b, alpha);
            t.push(d.trajectory);
            p.push(d.pose);
            e.push(d.junction_pose);
        }
    }
    Calibration { trajectory: median(t), pose: median(p), junction_pose: median(e) }
}

impl JunctionCosts {
    /// D(i, j) of a measured junction, or 1 (a typical junction) without one.
    pub fn distance(cal: &Calibration, j: Option<&Junction>) -> f64 {
        match j {
            None => 1.0,
            Some(j) => {
                (j.trajectory / cal.trajectory + j.pose / cal.pose + j.junction_pose / cal.junction_pose) / 3.0
                    + j.contact_mismatch
            }
        }
    }

    /// The cost of a jump with junction distance `d` between styles that differ or not.
    pub fn cost(&self, d: f64, other_style: bool) -> f64 {
        self.jump + self.junction * d + if other_style { self.style } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jumps_cost_more_when_they_show_and_between_styles() {
        let c = JunctionCosts::default();
        let cal = Calibration { trajectory: 0.01, pose: 0.1, junction_pose: 0.1 };
        let good = Junction { trajectory: 0.001, pose: 0.01, junction_pose: 0.01, contact_mismatch: 0.0 };
        let bad = Junction { trajectory: 0.01, pose: 0.1, junction_pose: 0.1, contact_mismatch: 0.5 };
        let (dg, db) = (JunctionCosts::distance(&cal, Some(&good)), JunctionCosts::distance(&cal, Some(&bad)));
        assert!((dg - 0.1).abs() < 1e-12 && (db - 1.5).abs() < 1e-12, "{dg} {db}");
        assert!(c.cost(dg, false) < c.cost(db, false));
        assert_eq!(c.cost(dg, true) - c.cost(dg, false), c.style);
        assert_eq!(JunctionCosts::distance(&cal, None), 1.0);
        assert_eq!(median(vec![]), 1.0);
        assert_eq!(median(vec![0.0, 0.0]), 1.0);
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
    }
}
