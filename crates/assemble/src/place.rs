//! Joining and adapting, frame by frame (paper §4.2).
//!
//! For each primitive of the plan, in order, each of its frames is appended: the first
//! frame of a primitive replaces the last frame of the motion so far; every later frame
//! advances the route position PS by the frame's own forward progress
//! ([`mps_model::locomotion`]), exactly as the planner counted it. Each frame is then moved
//! rigidly on the ground (a yaw about the vertical and a ground translation, applied to
//! the root joint so the whole body moves with it):
//!
//! - the paper's method (`sway = false`): the hips' ground point goes to the route point
//!   P(PS) and the body's facing to the route's tangent there;
//! - with `sway = true`: the body's smoothed travel heading goes to the tangent and its
//!   smoothed track to P(PS), so the pelvis keeps its natural side-to-side swing and yaw
//!   about the route instead of being pinned to it.
//!
//! Past the route's end (a plan may end up to its tolerance beyond it) the route is
//! continued straight along its final tangent.

use mps_model::formats::graph::GraphFile;
use mps_model::formats::plan::PlanFile;
use mps_model::locomotion::{locomotion, Locomotion};
use mps_model::route::{DVec2, Route};
use mps_model::{DQuat, DVec3};

/// Where each output frame comes from and where it goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSource {
    /// Clip index in the graph.
    pub clip: usize,
    /// Frame in that clip.
    pub frame: usize,
    /// Index of the plan step (primitive) it belongs to.
    pub step: usize,
    /// Route position PS of the frame, metres.
    pub s_m: f64,
}

/// The output frames of a plan, with their route positions.
pub fn frame_sources(plan: &PlanFile, graph: &GraphFile, locos: &[Locomotion]) -> Vec<FrameSource> {
    let mut out: Vec<FrameSource> = Vec::with_capacity(plan.frames as usize);
    for (k, step) in plan.steps.iter().enumerate() {
        let v = graph.vertices[step.vertex as usize];
        let (c, loco) = (v.clip as usize, &locos[v.clip as usize]);
        let mut s = step.s_m;
        for f in v.start as usize..v.end as usize {
            if f > v.start as usize {
                s += loco.forward_m[f];
            }
            let src = FrameSource { clip: c, frame: f, step: k, s_m: s };
            if f == v.start as usize && !out.is_empty() {
                // The first frame of the next primitive replaces the last frame so far.
                let last = out.len() - 1;
                out[last] = src;
            } else {
                out.push(src);
            }
        }
    }
    out
}

/// The route point and heading at `s`, continued straight beyond the ends.
pub fn route_pose(route: &Route, s_m: f64) -> (DVec2, f64) {
    let len = route.length_m();
    let s = s_m.clamp(0.0, len);
    let (p, h) = (route.point_at(s), route.heading_unwrapped_at(s));
    let beyond = s_m - s;
    (p + DVec2::new(h.sin(), h.cos()) * beyond, h)
}

/// The rigid ground move (yaw `yaw_rad` about y, then `shift` on the ground) that places
/// source frame `frame` of a clip at route position `s_m`.
pub fn ground_move(
    route: &Route,
    loco: &Locomotion,
    g: &mps_model::formats::library::GroundFrame,
    frame: usize,
    s_m: f64,
    sway: bool,
) -> (f64, DVec3) {
    let (p, theta) = route_pose(route, s_m);
    let (src_heading, target) = if sway {
        // Keep the sway: align the travel heading, put the smoothed track on the route.
        let left = DVec2::new(theta.cos(), -theta.sin());
        (loco.heading_rad[frame], p + left * loco.sway_m[frame])
    } else {
        (g.heading_rad as f64, p)
    };
    let yaw = theta - src_heading;
    let rotated = DQuat::from_rotation_y(yaw) * DVec3::new(g.x as f64, 0.0, g.z as f64);
    (yaw, DVec3::new(target.x - rotated.x, 0.0, target.y - rotated.z))
}

/// The locomotion of every clip of a graph.
pub fn clip_locomotion(graph: &GraphFile) -> Vec<Locomotion> {
    graph.clips.iter().map(|c| locomotion(&c.ground, graph.fps)).collect()
}
