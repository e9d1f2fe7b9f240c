//! Joining and adapting, frame by frame (paper §4.2).
//!
//! For each primitive of the plan, in order, each of its frames
//! ([`mps_model::formats::graph::VertexFile::play_range`]) is appended: the first frame
//! of a primitive replaces the last frame of the motion so far; every later frame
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

use mps_model::ease::smoothstep;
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

/// The output frames of a plan, with their route positions, and for each output frame the
/// source frame it replaced (at junctions).
pub fn frame_sources(
    plan: &PlanFile,
    graph: &GraphFile,
    locos: &[Locomotion],
) -> (Vec<FrameSource>, Vec<Option<FrameSource>>) {
    let mut out: Vec<FrameSource> = Vec::with_capacity(plan.frames as usize);
    let mut replaced: Vec<Option<FrameSource>> = Vec::with_capacity(plan.frames as usize);
    for (k, step) in plan.steps.iter().enumerate() {
        let v = graph.vertices[step.vertex as usize];
        let (c, loco) = (v.clip as usize, &locos[v.clip as usize]);
        let frames = v.play_range(graph.clips[c].frames);
        let mut s = step.s_m;
        for f in frames.clone() {
            if f > frames.start {
                s += loco.forward_m[f];
            }
            let src = FrameSource { clip: c, frame: f, step: k, s_m: s };
            if f == frames.start && !out.is_empty() {
                // The first frame of the next primitive replaces the last frame so far.
                let last = out.len() - 1;
                replaced[last] = Some(out[last]);
                out[last] = src;
            } else {
                out.push(src);
                replaced.push(None);
            }
        }
    }
    (out, replaced)
}

/// Ends the motion as near the route's end `end_m` as its last clip allows.
///
/// A plan ends anywhere within its end tolerance of the route's end, and the cheapest plan
/// usually ends as early as the tolerance lets it, a step or so short. Here the last
/// primitive's clip plays on, frame by frame, while that brings the route position closer
/// to `end_m`; and frames of the last primitive that overshoot are dropped while the frame
/// before is closer. Only the last primitive's own clip, in order: no new junction.
pub fn finish_at_end(
    out: &mut Vec<FrameSource>,
    replaced: &mut Vec<Option<FrameSource>>,
    locos: &[Locomotion],
    end_m: f64,
) {
    let Some(&last) = out.last() else { return };
    let gap = |s: &FrameSource| (s.s_m - end_m).abs();
    let frames = locos[last.clip].forward_m.len();
    let mut cur = last;
    while cur.frame + 1 < frames {
        let next = FrameSource { frame: cur.frame + 1, s_m: cur.s_m + locos[cur.clip].forward_m[cur.frame + 1], ..cur };
        if gap(&next) >= gap(&cur) {
            break;
        }
        out.push(next);
        replaced.push(None);
        cur = next;
    }
    // Never drop the last primitive's first frame (its junction) or anything before it,
    // nor the second frame of a motion (a one-step plan's motion is at least two frames).
    let first_of_last = out.iter().rposition(|s| s.step != last.step).map_or(0, |i| i + 1);
    let keep = (first_of_last + 1).max(2);
    while out.len() > keep && gap(&out[out.len() - 2]) < gap(&out[out.len() - 1]) {
        out.pop();
        replaced.pop();
    }
}

/// The most [`stretch_to_end`] scales a motion's route positions, as a share.
pub const MAX_STRETCH: f64 = 0.02;

/// Scales every frame's route position so that the last lands on the route's end `end_m`,
/// by at most [`MAX_STRETCH`] either way: each frame's ground step becomes its own times
/// one factor. When its last clip has no frames left to play on ([`finish_at_end`]) a plan
/// ends wherever its end tolerance let it, often a quarter metre short (the paper-analogue
/// library's clips end where their loops jump back, and the cheapest plan ends on such a
/// frame: circle r = 3 0.17 m short, coverage 0.991); spread over the whole motion that is
/// under 1 % of each stride, which a held foot absorbs.
pub fn stretch_to_end(out: &mut [FrameSource], end_m: f64) {
    let Some(last) = out.last() else { return };
    if !(last.s_m > 0.0 && end_m > 0.0) {
        return;
    }
    let k = (end_m / last.s_m).clamp(1.0 - MAX_STRETCH, 1.0 + MAX_STRETCH);
    for f in out.iter_mut() {
        f.s_m *= k;
    }
}

/// The route point and heading at `s`, continued straight beyond the ends.
pub fn route_pose(route: &Route, s_m: f64) -> (DVec2, f64) {
    let len = route.length_m();
    let s = s_m.clamp(0.0, len);
    let (p, h) = (route.point_at(s), route.heading_unwrapped_at(s));
    let beyond = s_m - s;
    (p + DVec2::new(h.sin(), h.cos()) * beyond, h)
}

/// Half the stretch of route, metres, whose mean direction the body faces
/// ([`facing_at`]).
pub const FACING_HALF_WIDTH_M: f64 = 0.15;

/// The heading the body faces at route position `s_m`: the direction of the chord from
/// `s_m − FACING_HALF_WIDTH_M` to `s_m + FACING_HALF_WIDTH_M` (the mean of the route's
/// tangent over that stretch; the route continued straight beyond its ends, as for
/// placing). Inside a stretch of one curvature (a line, an arc, a fillet) that is the
/// tangent at `s_m` itself; where the route's heading changes faster than a body can turn
/// (a hand-drawn path's jitter: a 10 m line drawn with 4 cm zig-zags every 5 cm made the
/// root turn 1.05 rad in one frame) the body faces the stretch's mean direction instead
/// of swinging with every kink. The motion starts facing along the tangent at the route's
/// first point (docs/CLI.md#routes) and eases into the chord's direction over the first
/// two half-widths. Unwrapped like [`Route::heading_unwrapped_at`]; the hips still sit on
/// the route itself.
pub fn facing_at(route: &Route, s_m: f64) -> f64 {
    let (_, tangent) = route_pose(route, s_m);
    let chord = route_pose(route, s_m + FACING_HALF_WIDTH_M).0 - route_pose(route, s_m - FACING_HALF_WIDTH_M).0;
    if chord.length() <= 1e-9 {
        return tangent;
    }
    let pi = std::f64::consts::PI;
    let mean = tangent + (chord.x.atan2(chord.y) - tangent + pi).rem_euclid(2.0 * pi) - pi;
    let first = route.heading_unwrapped_at(0.0);
    let x = (s_m / (2.0 * FACING_HALF_WIDTH_M)).clamp(0.0, 1.0);
    first + (mean - first) * smoothstep(x)
}

/// Frames over which a jump in the sway at a junction is faded out.
pub const SWAY_FADE_FRAMES: usize = 12;

/// The body's sway about its track in each output frame, (leftward offset m, yaw rad),
/// made continuous across junctions.
///
/// Each source frame has its own sway (the pelvis' offset and yaw from its smoothed
/// track). At a junction the new primitive's first frame replaces a frame whose sway may
/// differ; the difference is carried as a correction that fades out smoothly over
/// [`SWAY_FADE_FRAMES`] frames, so the pelvis never jumps sideways (offset blending, as in
/// inertialization). The first frame's sway is faded in the same way, so the motion starts
/// exactly on the route, facing along it.
pub fn continuous_sway(
    sources: &[FrameSource],
    locos: &[Locomotion],
    replaced: &[Option<FrameSource>],
) -> Vec<(f64, f64)> {
    let raw = |s: &FrameSource| (locos[s.clip].sway_m[s.frame], locos[s.clip].sway_rad[s.frame]);
    let mut out: Vec<(f64, f64)> = sources.iter().map(raw).collect();
    // The motion starts on the route, facing along it (docs/CLI.md#routes): the first frame's own
    // sway is faded in like a junction's.
    let first = sources.first().map_or((0.0, 0.0), raw);
    let mut correction = (-first.0, -first.1);
    let mut since = 0;
    for (i, slot) in out.iter_mut().enumerate() {
        if let Some(old) = replaced.get(i).copied().flatten() {
            // The frame that would have been shown had sway a, plus what was left of the
            // running correction; the new frame has b.
            let (a, b) = (raw(&old), raw(&sources[i]));
            let left = fade_weight(since);
            correction = (a.0 + correction.0 * left - b.0, a.1 + correction.1 * left - b.1);
            since = 0;
        }
        let w = fade_weight(since);
        *slot = (slot.0 + correction.0 * w, slot.1 + correction.1 * w);
        since = since.saturating_add(1);
    }
    out
}

/// What is left of a sway correction `since` frames after its junction: 1 − smoothstep,
/// so the fade adds no kink to the pelvis' sideways speed where it starts or ends.
fn fade_weight(since: usize) -> f64 {
    if since >= SWAY_FADE_FRAMES {
        return 0.0;
    }
    let x = since as f64 / SWAY_FADE_FRAMES as f64;
    1.0 - smoothstep(x)
}

/// Where the body's track goes at route position `s_m`: the route point, and the heading
/// the track faces there: [`facing_at`] when the sway is kept, the route's tangent itself
/// as in the paper's placement.
pub fn track_pose(route: &Route, s_m: f64, sway: bool) -> (DVec2, f64) {
    let (p, tangent) = route_pose(route, s_m);
    (p, if sway { facing_at(route, s_m) } else { tangent })
}

/// The rigid ground move (yaw about y, then a shift on the ground) that places a source
/// frame with ground data `g` at route position `s_m`. `sway` is the (leftward offset m,
/// yaw rad) to keep about the route, the body facing [`facing_at`], or `None` to pin the
/// hips to it and face its tangent as the paper does.
pub fn ground_move(
    route: &Route,
    g: &mps_model::formats::library::GroundFrame,
    s_m: f64,
    sway: Option<(f64, f64)>,
) -> (f64, DVec3) {
    let (p, theta) = track_pose(route, s_m, sway.is_some());
    let (src_heading, target) = match sway {
        // The facing becomes tangent + sway yaw; the hips sit at the sway offset to the
        // left of the route point.
        Some((offset_m, yaw_rad)) => {
            let left = DVec2::new(theta.cos(), -theta.sin());
            (g.heading_rad as f64 - yaw_rad, p + left * offset_m)
        }
        None => (g.heading_rad as f64, p),
    };
    let yaw = theta - src_heading;
    let rotated = DQuat::from_rotation_y(yaw) * DVec3::new(g.x as f64, 0.0, g.z as f64);
    (yaw, DVec3::new(target.x - rotated.x, 0.0, target.y - rotated.z))
}

/// The locomotion of every clip of a graph.
pub fn clip_locomotion(graph: &GraphFile) -> Vec<Locomotion> {
    graph.clips.iter().map(|c| locomotion(&c.ground, graph.body.fps)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_body_faces_the_tangent_on_an_arc_and_the_mean_direction_on_a_jittery_path() {
        let circle = Route::parse_spec("circle:radius=3").unwrap();
        assert_eq!(facing_at(&circle, 0.0), circle.heading_unwrapped_at(0.0));
        for k in 0..180 {
            let s = 0.3 + 0.1 * k as f64;
            let d = facing_at(&circle, s) - circle.heading_unwrapped_at(s);
            // (The route holds the circle as short pieces: chord and tangent differ by
            // their rounding, 10⁻⁴ rad.)
            assert!(d.abs() < 1e-3, "circle at {s} m: {d} rad off the tangent");
        }
        // A 10 m line drawn with 4 cm zig-zags every 5 cm: the tangent swings by about
        // 1.3 rad from one kink to the next; the facing stays near the line's direction.
        let points: Vec<String> = (0..200).map(|i| format!("{},{}", 0.05 * i as f64, 0.04 * (i % 2) as f64)).collect();
        let saw = Route::parse_spec(&format!("polyline:{}", points.join(";"))).unwrap();
        let along = saw.heading_unwrapped_at(saw.length_m() / 2.0);
        let (mut last, mut widest_tangent) = (facing_at(&saw, 0.5), 0.0_f64);
        for k in 1..200 {
            let s = 0.5 + 0.04 * k as f64;
            let f = facing_at(&saw, s);
            assert!((f - last).abs() < 0.1, "at {s} m the facing turned {} rad", f - last);
            assert!((f - std::f64::consts::FRAC_PI_2).abs() < 0.2, "at {s} m facing {f}, the line runs at π/2");
            widest_tangent = widest_tangent.max((saw.heading_unwrapped_at(s) - along).abs());
            last = f;
        }
        assert!(widest_tangent > 0.5, "the route itself zig-zags: {widest_tangent}");
    }

    #[test]
    fn strides_are_scaled_to_land_on_the_end_by_at_most_the_cap() {
        let frames = |last_m: f64| -> Vec<FrameSource> {
            (0..=10).map(|f| FrameSource { clip: 0, frame: f, step: 0, s_m: last_m * f as f64 / 10.0 }).collect()
        };
        let mut short = frames(9.9);
        stretch_to_end(&mut short, 10.0);
        assert!((short[10].s_m - 10.0).abs() < 1e-12 && short[0].s_m == 0.0);
        assert!((short[5].s_m - 5.0).abs() < 1e-12, "one factor for every step");
        let mut far = frames(9.0);
        stretch_to_end(&mut far, 10.0);
        assert!((far[10].s_m - 9.0 * (1.0 + MAX_STRETCH)).abs() < 1e-12, "capped: {}", far[10].s_m);
        let mut past = frames(10.1);
        stretch_to_end(&mut past, 10.0);
        assert!((past[10].s_m - 10.0).abs() < 1e-12);
    }

    #[test]
    fn a_jump_in_sway_at_a_junction_fades_out_smoothly() {
        // Clip 0 sways 0, clip 1 sways 5 cm and 0.1 rad; frame 10 of the output is clip
        // 1's first frame, replacing clip 0's frame 10.
        let loco = |m: f64, rad: f64| Locomotion { sway_m: vec![m; 40], sway_rad: vec![rad; 40], ..Default::default() };
        let locos = [loco(0.0, 0.0), loco(0.05, 0.1)];
        let src = |clip: usize, frame: usize| FrameSource { clip, frame, step: clip, s_m: 0.0 };
        let sources: Vec<FrameSource> = (0..40).map(|f| if f < 10 { src(0, f) } else { src(1, f) }).collect();
        let mut replaced = vec![None; 40];
        replaced[10] = Some(src(0, 10));
        let sway = continuous_sway(&sources, &locos, &replaced);
        assert_eq!(sway[10], (0.0, 0.0), "the junction frame keeps the replaced frame's sway");
        // Starting with a sway of its own, the motion still starts on the route.
        let started = continuous_sway(&sources[10..], &locos, &[None; 30]);
        assert_eq!(started[0], (0.0, 0.0));
        assert_eq!(started[SWAY_FADE_FRAMES], (0.05, 0.1));
        assert_eq!(sway[10 + SWAY_FADE_FRAMES], (0.05, 0.1));
        let steps: Vec<f64> = sway.windows(2).map(|w| w[1].0 - w[0].0).collect();
        let peak = 1.5 * 0.05 / SWAY_FADE_FRAMES as f64;
        assert!(steps.iter().all(|d| (0.0..=peak + 1e-12).contains(d)), "{steps:?}");
        // No kink: the first and last steps of the fade are small.
        assert!(steps[10] < 0.2 * peak && steps[9 + SWAY_FADE_FRAMES] < 0.2 * peak, "{steps:?}");
    }

    /// Clip 0 advances 0.1 m a frame over 30 frames; the plan played frames 0..=9 of it
    /// as step 0 and frames 10..=19 as step 1, from s = 0.
    fn played(end_frame: usize) -> (Vec<FrameSource>, Vec<Option<FrameSource>>, Vec<Locomotion>) {
        let locos = vec![Locomotion { forward_m: vec![0.1; 30], ..Default::default() }];
        let src = |f: usize| FrameSource { clip: 0, frame: f, step: usize::from(f >= 10), s_m: 0.1 * f as f64 };
        let out: Vec<FrameSource> = (0..=end_frame).map(src).collect();
        let replaced = vec![None; out.len()];
        (out, replaced, locos)
    }

    #[test]
    fn a_motion_short_of_the_end_plays_its_last_clip_on_to_the_frame_nearest_the_end() {
        let (mut out, mut replaced, locos) = played(19);
        finish_at_end(&mut out, &mut replaced, &locos, 2.32);
        assert_eq!(out.len(), 24, "frames 20..=23 added: s = 2.3 is the nearest to 2.32");
        assert_eq!(replaced.len(), out.len());
        assert!(out[20..].iter().enumerate().all(|(i, s)| s.frame == 20 + i && s.step == 1 && s.clip == 0));
        assert!((out[23].s_m - 2.3).abs() < 1e-9);
        // The clip's last frame is as far as it goes.
        let (mut out, mut replaced, locos) = played(19);
        finish_at_end(&mut out, &mut replaced, &locos, 9.0);
        assert_eq!(out.last().unwrap().frame, 29);
    }

    #[test]
    fn a_motion_past_the_end_is_trimmed_but_never_into_its_last_junction() {
        let (mut out, mut replaced, locos) = played(19);
        finish_at_end(&mut out, &mut replaced, &locos, 1.52);
        assert_eq!(out.last().unwrap().frame, 15, "s = 1.5 is the nearest to 1.52");
        assert_eq!(replaced.len(), out.len());
        let (mut out, mut replaced, locos) = played(19);
        finish_at_end(&mut out, &mut replaced, &locos, 0.3);
        assert_eq!(out.last().unwrap().frame, 10, "the last primitive's first frame stays");
        // A one-step motion keeps two frames, however short the route.
        let (mut out, mut replaced, locos) = played(9);
        finish_at_end(&mut out, &mut replaced, &locos, 0.01);
        assert_eq!(out.len(), 2);
        assert_eq!(replaced.len(), 2);
    }
}
