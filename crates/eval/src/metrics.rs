//! The metrics of docs/CLI.md#metrics, each a plain function over trajectories in metres.
//!
//! Frames are `0..n`; a *step* is a pair of consecutive frames `(f, f + 1)`,
//! `f in 0..n − 1`, and every per-frame rate (speed, displacement, rotation change) is
//! measured over a step. "Per frame" figures reported with a frame index name the later
//! frame of the step, the one that jumps.

use mps_model::rotation::{angle_between, wrap_angle, yaw_of};
use mps_model::route::{DVec2, Route};
use mps_model::{Clip, DQuat, DVec3};

pub use mps_model::contact::percentile;

/// The ground point (x, z) of a world position.
pub fn ground(p: DVec3) -> DVec2 {
    DVec2::new(p.x, p.z)
}

/// How the root travels.
#[derive(Debug, Clone, PartialEq)]
pub struct RootMetrics {
    /// Sum of the root's ground steps.
    pub path_m: f64,
    /// Ground distance from the first frame's root to the last's.
    pub displacement_m: f64,
    /// Largest 3-D root displacement over one step.
    pub max_step_m: f64,
    /// The later frame of that step.
    pub max_step_frame: usize,
    /// Total signed change of heading (left turns positive).
    pub heading_change_rad: f64,
}

/// Root metrics from the root's world positions and rotations.
///
/// The heading change is measured on the rotation relative to the first frame,
/// `q_f · q_0⁻¹`, whose yaw ([`yaw_of`]) does not depend on how the joint's own axes
/// are set up; the total is the sum of the wrapped yaw changes of the steps, so turning
/// twice around counts 4π.
pub fn root_metrics(root_m: &[DVec3], root_rot: &[DQuat]) -> RootMetrics {
    let (max_step_m, max_step_frame) = max_step(root_m);
    let mut m = RootMetrics {
        path_m: 0.0,
        displacement_m: ground(root_m[root_m.len() - 1]).distance(ground(root_m[0])),
        max_step_m,
        max_step_frame,
        heading_change_rad: 0.0,
    };
    let q0_inv = root_rot[0].inverse();
    let yaw = |q: DQuat| yaw_of(q * q0_inv);
    for f in 0..root_m.len() - 1 {
        m.path_m += ground(root_m[f + 1]).distance(ground(root_m[f]));
        m.heading_change_rad += wrap_angle(yaw(root_rot[f + 1]) - yaw(root_rot[f]));
    }
    m
}

/// The largest 3-D displacement over one step of a track, and the later frame of it.
pub fn max_step(track: &[DVec3]) -> (f64, usize) {
    track.windows(2).enumerate().fold((0.0, 1), |best, (f, w)| {
        let d = w[1].distance(w[0]);
        if d > best.0 {
            (d, f + 1)
        } else {
            best
        }
    })
}

/// The largest change of any joint's local rotation over one step.
#[derive(Debug, Clone, PartialEq)]
pub struct JointJump {
    /// The geodesic angle ([`angle_between`]), radians.
    pub rad: f64,
    /// The joint.
    pub joint: usize,
    /// The later frame of the step.
    pub frame: usize,
}

/// The largest per-step geodesic change of a local rotation, over all joints (root
/// included) and steps.
pub fn max_joint_jump(clip: &Clip) -> JointJump {
    let mut best = JointJump { rad: 0.0, joint: 0, frame: 1 };
    for f in 0..clip.frames() - 1 {
        let (a, b) = (clip.rotations(f), clip.rotations(f + 1));
        for (j, (qa, qb)) in a.iter().zip(b).enumerate() {
            let rad = angle_between(*qa, *qb);
            if rad > best.rad {
                best = JointJump { rad, joint: j, frame: f + 1 };
            }
        }
    }
    best
}

/// Foot contact and skating, over both feet.
#[derive(Debug, Clone, PartialEq)]
pub struct FootMetrics {
    /// Contact steps of both feet over 2 · (n − 1).
    pub contact_fraction: f64,
    /// Mean horizontal foot speed over all contact steps of both feet; `None` without
    /// any contact.
    pub skate_m_per_s: Option<f64>,
    /// Fraction of the n − 1 steps in which at least one foot in contact moves faster
    /// than the threshold.
    pub skate_ratio: f64,
}

/// Foot skate as docs/CLI.md#metrics defines it, for feet given as world positions (metres).
///
/// Each foot's ground level is the 5th percentile of its height y over the motion. A
/// foot is *low* in frame f while y_f < level + `contact_height_m`, and *in contact* over
/// the step (f, f + 1) when it is low in both frames. The step's horizontal speed is
/// |(x, z)_{f+1} − (x, z)_f| / `dt_s`. `skate_m_per_s` is the mean of that speed over
/// every contact step of either foot (a step where both feet are in contact counts
/// twice, once per foot); `skate_ratio` counts the steps in which some foot in contact
/// moves faster than `threshold_m_per_s`, over all n − 1 steps.
pub fn foot_metrics(feet_m: &[Vec<DVec3>; 2], dt_s: f64, contact_height_m: f64, threshold_m_per_s: f64) -> FootMetrics {
    let steps = feet_m[0].len() - 1;
    let mut skating = vec![false; steps];
    let (mut contacts, mut speed_sum) = (0usize, 0.0);
    for foot in feet_m {
        let heights: Vec<f64> = foot.iter().map(|p| p.y).collect();
        let low_below = percentile(&heights, 5.0) + contact_height_m;
        for f in 0..steps {
            if heights[f] >= low_below || heights[f + 1] >= low_below {
                continue;
            }
            let speed = ground(foot[f + 1]).distance(ground(foot[f])) / dt_s;
            contacts += 1;
            speed_sum += speed;
            skating[f] |= speed > threshold_m_per_s;
        }
    }
    FootMetrics {
        contact_fraction: contacts as f64 / (2 * steps) as f64,
        skate_m_per_s: (contacts > 0).then(|| speed_sum / contacts as f64),
        skate_ratio: skating.iter().filter(|&&s| s).count() as f64 / steps as f64,
    }
}

/// How well the root follows a route.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteMetrics {
    /// Mean distance from the root's ground point to the route.
    pub mean_m: f64,
    /// Its 95th percentile.
    pub p95_m: f64,
    /// Its maximum.
    pub max_m: f64,
    /// Distance from the last frame's root ground point to the route's end point.
    pub end_m: f64,
    /// Share of the route's length covered, in [0, 1].
    pub coverage: f64,
}

/// Route metrics for the root's ground points.
///
/// Each frame's ground point is projected on the route ([`Route::project`]): the first
/// frame over the whole route, every later frame near the previous frame's position
/// `s_{f−1}`, so the tracked position `s_f` moves continuously and stays on its own lap
/// of a multi-turn circle and its own branch of a crossing. The distances give mean,
/// 95th percentile and maximum.
///
/// Coverage is the longest forward progress along the route made between two frames
/// that are both *near* the route (within `near_m`): max over near frames g ≤ f of
/// s_f − s_g, over the route's length, clamped to [0, 1]. Walking half of a line gives
/// 0.5; a full lap of a circle gives 1, because s is tracked past the start, not read
/// from a position that is equally the start and the end; walking the route backwards
/// gives 0.
pub fn route_metrics(ground_m: &[DVec2], route: &Route, near_m: f64) -> RouteMetrics {
    let mut dist = Vec::with_capacity(ground_m.len());
    let mut hint = None;
    let (mut lowest_s, mut progress_m) = (f64::INFINITY, 0.0f64);
    for &p in ground_m {
        let (s, d) = route.project(p, hint);
        hint = Some(s);
        dist.push(d);
        if d <= near_m {
            lowest_s = lowest_s.min(s);
            progress_m = progress_m.max(s - lowest_s);
        }
    }
    let last = ground_m[ground_m.len() - 1];
    RouteMetrics {
        mean_m: dist.iter().sum::<f64>() / dist.len() as f64,
        p95_m: percentile(&dist, 95.0),
        max_m: dist.iter().copied().fold(0.0, f64::max),
        end_m: last.distance(route.end()),
        coverage: (progress_m / route.length_m()).clamp(0.0, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate() {
        let v = [3.0, 1.0, 2.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 50.0), 3.0);
        assert_eq!(percentile(&v, 100.0), 5.0);
        assert!((percentile(&v, 95.0) - 4.8).abs() < 1e-12);
        assert_eq!(percentile(&[7.0], 5.0), 7.0);
    }

    #[test]
    fn foot_contact_needs_two_low_frames() {
        // Low, high, low, low: only the step (2, 3) is a contact.
        let foot: Vec<DVec3> =
            [0.0, 0.5, 0.0, 0.0].iter().enumerate().map(|(f, &y)| DVec3::new(0.0, y, f as f64 * 0.01)).collect();
        let m = foot_metrics(&[foot.clone(), foot], 0.1, 0.02, 0.5);
        assert_eq!(m.contact_fraction, 2.0 / 6.0);
        assert!((m.skate_m_per_s.unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(m.skate_ratio, 0.0);
    }

    #[test]
    fn coverage_ignores_far_frames_and_backward_walks() {
        let route = Route::parse("line:length=10").unwrap();
        let forward: Vec<DVec2> = (0..=50).map(|i| DVec2::new(0.0, i as f64 * 0.1)).collect();
        assert!((route_metrics(&forward, &route, 1.0).coverage - 0.5).abs() < 1e-9);
        let backward: Vec<DVec2> = forward.iter().rev().copied().collect();
        assert_eq!(route_metrics(&backward, &route, 1.0).coverage, 0.0);
        let far: Vec<DVec2> = forward.iter().map(|p| *p + DVec2::new(3.0, 0.0)).collect();
        let m = route_metrics(&far, &route, 1.0);
        assert_eq!(m.coverage, 0.0);
        assert!((m.mean_m - 3.0).abs() < 1e-9 && (m.end_m - (9.0f64 + 25.0).sqrt()).abs() < 1e-9);
    }
}
