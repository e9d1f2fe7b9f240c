//! assemble: joining a plan's primitives onto its route (paper §4.2).
//!
//! Frame by frame ([`place`]): each primitive's frames are appended with the first
//! replacing the last frame so far, each frame moved rigidly so the body stands on the
//! route at its route position and faces along it; then the junctions are smoothed with
//! the paper's Gaussian template ([`smooth`]). Beyond the paper, both on by default and
//! each switchable off to reproduce the paper exactly: `sway` keeps the pelvis' natural
//! side-to-side motion about the route, and `foot_lock` holds planted feet still with
//! two-bone leg IK ([`footlock`]). The result is a [`Clip`] on the graph's reference
//! skeleton, in metres, which the caller writes as BVH, GLB, an SVG preview ([`svg`]) or
//! an animated viewer page ([`html`]).
//!
//! ```no_run
//! use mps_model::formats::{graph::GraphFile, plan::PlanFile};
//! let (gh, graph) = GraphFile::load("walks.mpsgraph".as_ref()).unwrap();
//! let (_, plan) = PlanFile::load("circle.mpsplan".as_ref()).unwrap();
//! let out = mps_assemble::assemble(&graph, &gh.fingerprint, &plan, &mps_assemble::Config::default()).unwrap();
//! println!("{} frames", out.clip.frames());
//! ```
#![deny(missing_docs)]

pub mod footlock;
pub mod html;
pub mod place;
pub mod smooth;
/// The SVG preview: a top view of route, path and footprints, and a strip of stick figures.
pub mod svg;

use mps_model::fingerprint::Fingerprint;
use mps_model::formats::graph::GraphFile;
use mps_model::formats::library::{ClipFile, CONTACT_LEFT, CONTACT_RIGHT};
use mps_model::formats::plan::PlanFile;
use mps_model::route::{DVec2, Route};
use mps_model::{Clip, DQuat, DVec3};

/// Every knob of assembly.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Keep the pelvis' natural sway about the route (off: pinned, as in the paper).
    pub sway: bool,
    /// Hold planted feet with leg IK (off: as in the paper).
    pub foot_lock: bool,
    /// Half-width T_b of the smoothing window at each junction, frames.
    pub smooth_frames: usize,
    /// σ of the smoothing Gaussian, frames (the paper's standard normal: 1).
    pub smooth_sigma: f64,
    /// Smooth as the paper does: at every step boundary, natural continuations included
    /// ("every two nearby motion primitives"), each window frame a mean of the window's
    /// frames only. Off: only at jumps, where there is a discontinuity to hide (a natural
    /// continuation is the source's own next frame), each window frame a mean of the
    /// frames around it ([`smooth`]'s centred mean), so that a fast joint does not lag at
    /// the window's last frame and catch up on the next.
    pub paper_smoothing: bool,
    /// The fewest frames over which a released foot lock eases onto the source motion.
    pub lock_blend: usize,
    /// End at the route's end: play the last primitive's clip on, or trim it, to the frame
    /// nearest the end ([`place::finish_at_end`]), then scale the strides by at most 2 % to
    /// land on it ([`place::stretch_to_end`]); off: stop where the plan's last primitive
    /// ends, anywhere within the end tolerance, as in the paper.
    pub finish: bool,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            sway: true,
            foot_lock: true,
            smooth_frames: 3,
            smooth_sigma: 1.0,
            paper_smoothing: false,
            lock_blend: 3,
            finish: true,
        }
    }
}

impl Config {
    /// The paper preset (`--paper`): the pelvis pinned to the route, feet not locked, every
    /// step boundary smoothed and the motion ending where the plan's last primitive ends,
    /// as paper §4.2 joins frames; the smoothing window stays as given.
    pub fn paper_preset(self) -> Config {
        Config { sway: false, foot_lock: false, paper_smoothing: true, finish: false, ..self }
    }
}

/// Why assembly failed.
#[derive(Debug, thiserror::Error)]
pub enum AssembleError {
    /// The plan was made on another graph.
    #[error("the plan was made on graph {plan} but the given graph is {graph}: plan again with `mps plan` on this graph, or give the graph it was planned on")]
    WrongGraph {
        /// The plan's graph fingerprint (short).
        plan: String,
        /// The given graph's fingerprint (short).
        graph: String,
    },
    /// The plan refers to vertices the graph lacks, or has a bad route.
    #[error("{0}")]
    Invalid(String),
}

/// An assembled motion.
#[derive(Debug, Clone)]
pub struct Assembled {
    /// The motion: reference skeleton, metres, the graph's frame rate.
    pub clip: Clip,
    /// Where each frame came from.
    pub sources: Vec<place::FrameSource>,
    /// Per frame, the source's contact bits.
    pub contacts: Vec<u8>,
    /// The route.
    pub route: Route,
}

impl Assembled {
    /// The primitives of the motion as the SVG preview draws them: a segment runs while
    /// the source clip plays on in order, so a natural continuation (the next primitive of
    /// the same clip) is no junction and gets no tick.
    pub fn svg_segments(&self, graph: &GraphFile) -> Vec<svg::SvgSegment> {
        let mut segments: Vec<svg::SvgSegment> = Vec::new();
        for (i, src) in self.sources.iter().enumerate() {
            let continues =
                |p: &place::FrameSource| p.step == src.step || (p.clip == src.clip && p.frame + 1 == src.frame);
            match segments.last_mut() {
                Some(s) if i > 0 && continues(&self.sources[i - 1]) => s.end_frame = i + 1,
                _ => segments.push(svg::SvgSegment {
                    start_frame: i,
                    end_frame: i + 1,
                    clip: src.clip,
                    clip_name: graph.clips[src.clip].name.clone(),
                }),
            }
        }
        segments
    }
}

/// The SVG preview of an assembled motion made on `graph` ([`svg::render_svg`]).
pub fn preview_svg(out: &Assembled, graph: &GraphFile, title: &str) -> String {
    let segments = out.svg_segments(graph);
    svg::render_svg(&svg::SvgInput {
        motion: &out.clip,
        route: Some(&out.route),
        feet: graph.body.feet.map(|f| [f[0] as usize, f[1] as usize]),
        contacts: &out.contacts,
        segments: &segments,
        title,
    })
}

/// Per clip, the reference skeleton's leg length over the clip's own: clips of another
/// performer are played on the reference skeleton, so their hips height is scaled by this
/// ratio to keep the feet on the ground (1 where no legs are known).
fn leg_scales(graph: &GraphFile, sk: &mps_model::Skeleton) -> Vec<f64> {
    let Some(feet) = graph.body.feet else { return vec![1.0; graph.clips.len()] };
    let hips = graph.body.hips as usize;
    // The joints from just below the hips down to a foot.
    let chain = |foot: usize| {
        let mut c = Vec::new();
        let mut j = foot;
        while j != hips {
            c.push(j);
            match sk.joints()[j].parent {
                Some(p) => j = p,
                None => break,
            }
        }
        c
    };
    let chains: Vec<Vec<usize>> = feet.iter().map(|&f| chain(f as usize)).collect();
    let reference: f64 = chains.iter().flatten().map(|&j| sk.joints()[j].offset.length()).sum();
    graph
        .clips
        .iter()
        .map(|c| {
            // The clip's own leg length, computed once when the library was made.
            let own = c.facts.leg_length_m;
            if own > 1e-6 && reference > 1e-6 {
                reference / own
            } else {
                1.0
            }
        })
        .collect()
}

/// Makes the root joint follow the body when it is not the hips.
///
/// Some skeletons (Bandai Namco's) put a static `joint_Root` above the travelling hips.
/// Moving the body rigidly onto the route moves that root wherever the source's origin
/// lands, which jumps at every junction. So the body's placement goes to the *carrier*,
/// the lowest joint on the way from the root to the hips that can hold any transform (all
/// three position and all three rotation channels; usually the hips themselves), whose
/// local transform is recomputed so that its world transform, and so every joint below
/// it, stays as placed. The joints above it are put at rest (their offset, no rotation),
/// so that nothing of a source's own origin is left in them (a static root two levels up,
/// `Reference` → `joint_Root` → `Hips`, otherwise kept each clip's origin in the middle
/// joint, and smoothing a junction blended two of them: the body jumped 1.4 m for a
/// frame), except the root itself, which goes on the route where its channels can hold
/// that (position, and rotation or a yaw): at each frame's `track` pose, the route point
/// PS and the heading the body's track faces there ([`place::track_pose`]). So the root
/// is the character's trajectory, as a game engine's root motion (or Holden's simulation
/// bone) is, and the hips sway about it as they swayed about their smoothed track in the
/// source; with the paper's placement the two coincide at the hips' ground point. A root
/// without such channels (`CHANNELS 0`) stays where the skeleton puts it, and the carrier
/// takes the whole placement. Without a carrier the placement stays on the root.
fn carry_ground_motion_on_root(
    sk: &mps_model::Skeleton,
    hips: usize,
    translations: &mut [DVec3],
    rotations: &mut [DQuat],
    track: &[(DVec2, f64)],
) {
    use mps_model::{rotation::Axis, Channel};
    let has = |j: usize, c: Channel| sk.joints()[j].channels.contains(&c);
    let all = |j: usize, c: fn(Axis) -> Channel| [Axis::X, Axis::Y, Axis::Z].into_iter().all(|a| has(j, c(a)));
    let free = |j: usize| all(j, Channel::Position) && all(j, Channel::Rotation);
    // The path root → hips.
    let mut path = vec![hips];
    while let Some(p) = path.last().and_then(|&j| sk.joints()[j].parent) {
        path.push(p);
    }
    path.reverse();
    let Some(k) = (1..path.len()).rev().find(|&i| free(path[i])) else {
        return;
    };
    let carrier = path[k];
    let root_follows = all(0, Channel::Position) && (all(0, Channel::Rotation) || has(0, Channel::Rotation(Axis::Y)));
    let nj = sk.len();
    let mut world = Vec::with_capacity(nj);
    for (f, &(point, heading)) in track.iter().enumerate() {
        let (t, r) = (&mut translations[f * nj..(f + 1) * nj], &mut rotations[f * nj..(f + 1) * nj]);
        mps_model::clip::forward_kinematics(sk, t, r, &mut world);
        let (carrier_q, carrier_p) = world[carrier];
        let (mut above_q, mut above_p) = if root_follows {
            (DQuat::from_rotation_y(heading), DVec3::new(point.x, 0.0, point.y))
        } else {
            (DQuat::IDENTITY, sk.joints()[0].offset)
        };
        t[0] = above_p;
        r[0] = above_q;
        for &j in &path[1..k] {
            t[j] = sk.joints()[j].offset;
            r[j] = DQuat::IDENTITY;
            above_p += above_q * t[j];
            above_q *= r[j];
        }
        t[carrier] = above_q.inverse() * (carrier_p - above_p);
        r[carrier] = (above_q.inverse() * carrier_q).normalize();
    }
}

/// How much faster than the fastest source foot an assembled foot may move: bending a
/// clip onto a curved route adds the turn's speed at the foot.
pub const FOOT_SPEED_MARGIN: f64 = 1.15;

/// The fastest horizontal speed of either foot's contact point in the clips that `sources`
/// uses, each clip in its own world (infinite if unknown): the clips' stored facts.
fn source_foot_speed(graph: &GraphFile, sources: &[place::FrameSource]) -> f64 {
    let mut used: Vec<usize> = sources.iter().map(|s| s.clip).collect();
    used.sort_unstable();
    used.dedup();
    let fastest = used.iter().map(|&c| graph.clips[c].facts.foot_speed_max_m_per_s).fold(0.0, f64::max);
    if fastest > 0.0 {
        fastest
    } else {
        f64::INFINITY
    }
}

/// Joint j's stored local translation and rotation at `frame` of `clip` (`nj` joints).
fn stored_local(clip: &ClipFile, nj: usize, frame: usize, j: usize) -> (DVec3, DQuat) {
    let (t, q) = (clip.translations[frame * nj + j], clip.rotations[frame * nj + j]);
    (
        DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64),
        DQuat::from_xyzw(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64).normalize(),
    )
}

/// Per leg, per output frame, how fast the contact point moves over the ground in the
/// frame's own source clip (from the previous source frame; the next for a clip's first),
/// m/s: where the captured foot itself settles, before the plan bends it onto the route
/// or a junction moves it ([`footlock::SETTLE_SPEED_LEGS_PER_S`]).
fn source_contact_speeds(
    graph: &GraphFile,
    sk: &mps_model::Skeleton,
    sources: &[place::FrameSource],
    contacts: &[usize],
) -> Vec<Vec<f64>> {
    let nj = sk.len();
    let needed = mps_model::clip::with_ancestors(sk, contacts);
    let (mut t, mut r, mut world) = (Vec::with_capacity(nj), Vec::with_capacity(nj), Vec::with_capacity(nj));
    let mut ground = |clip: usize, frame: usize| -> Vec<DVec2> {
        let c = &graph.clips[clip];
        t.clear();
        r.clear();
        for (j, joint) in sk.joints().iter().enumerate() {
            let (p, q) = stored_local(c, nj, frame, j);
            t.push(if j == 0 || joint.has_position_channels() { p } else { joint.offset });
            r.push(q);
        }
        mps_model::clip::forward_kinematics_of(sk, &t, &r, &needed, &mut world);
        contacts.iter().map(|&k| DVec2::new(world[k].1.x, world[k].1.z)).collect()
    };
    // A source frame's contact points, once each: a natural continuation's frames are each
    // other's neighbours.
    let mut seen: std::collections::HashMap<(usize, usize), Vec<DVec2>> = std::collections::HashMap::new();
    let mut at = |clip: usize, frame: usize| seen.entry((clip, frame)).or_insert_with(|| ground(clip, frame)).clone();
    let mut speeds = vec![Vec::with_capacity(sources.len()); contacts.len()];
    for src in sources {
        let frames = graph.clips[src.clip].frames as usize;
        let other = if src.frame > 0 { src.frame - 1 } else { (src.frame + 1).min(frames.saturating_sub(1)) };
        let (a, b) = (at(src.clip, src.frame), at(src.clip, other));
        for (k, out) in speeds.iter_mut().enumerate() {
            out.push((a[k] - b[k]).length() * graph.body.fps);
        }
    }
    speeds
}

/// The output frames where a step starts and that are smoothed: all of them with the
/// paper's smoothing, else only those that start a jump (a natural continuation is the
/// source's own next frame, with nothing to hide).
fn junctions_to_smooth(sources: &[place::FrameSource], plan: &PlanFile, paper: bool) -> Vec<usize> {
    (1..sources.len())
        .filter(|&i| sources[i].step != sources[i - 1].step)
        .filter(|&i| paper || !plan.is_natural(sources[i].step))
        .collect()
}

/// Puts a static root under the body ([`carry_ground_motion_on_root`]), then smooths the
/// junctions ([`smooth::smooth_junctions`]) on every joint's rotation and on the heights
/// from the root down to the hips.
///
/// The order matters: before the root is carried, a static root's child (Bandai's hips)
/// holds the source clip's own world heading, which differs from clip to clip, so blending
/// it across a junction mixes two unrelated headings (measured: 1.6 rad hips jumps on a
/// library of 31 Bandai walks). Afterwards every joint below the root is in the body's
/// frame on both sides, and the root itself holds the route's pose.
fn smooth_in_body_frame(
    sk: &mps_model::Skeleton,
    hips: usize,
    translations: &mut [DVec3],
    rotations: &mut [DQuat],
    track: &[(DVec2, f64)],
    junctions: &[usize],
    cfg: &Config,
) {
    carry_ground_motion_on_root(sk, hips, translations, rotations, track);
    let height_joints: Vec<usize> = (0..=hips).filter(|&j| sk.is_in_subtree(hips, j)).collect();
    smooth::smooth_junctions(
        rotations,
        translations,
        sk.len(),
        junctions,
        smooth::Window { half_width: cfg.smooth_frames, sigma_frames: cfg.smooth_sigma, centred: !cfg.paper_smoothing },
        &height_joints,
    );
}

/// Assembles `plan` on `graph` (whose artifact fingerprint is `graph_fingerprint`).
pub fn assemble(
    graph: &GraphFile,
    graph_fingerprint: &Fingerprint,
    plan: &PlanFile,
    cfg: &Config,
) -> Result<Assembled, AssembleError> {
    if plan.graph_fingerprint != graph_fingerprint.0 {
        return Err(AssembleError::WrongGraph {
            plan: Fingerprint(plan.graph_fingerprint).short(),
            graph: graph_fingerprint.short(),
        });
    }
    if let Some(s) = plan.steps.iter().find(|s| s.vertex as usize >= graph.vertices.len()) {
        return Err(AssembleError::Invalid(format!(
            "the plan uses vertex {} but the graph has {}",
            s.vertex,
            graph.vertices.len()
        )));
    }
    if !(cfg.smooth_sigma.is_finite() && cfg.smooth_sigma > 0.0) {
        return Err(AssembleError::Invalid(format!("--smooth-sigma must be positive, got {}", cfg.smooth_sigma)));
    }
    let route = Route::parse_spec(&plan.route).map_err(|e| AssembleError::Invalid(format!("the plan's route: {e}")))?;
    let sk = graph.body.skeleton.to_skeleton().map_err(|e| AssembleError::Invalid(e.to_string()))?;
    let nj = sk.len();
    let locos = place::clip_locomotion(graph);
    let (mut sources, mut replaced) = place::frame_sources(plan, graph, &locos);
    if cfg.finish {
        place::finish_at_end(&mut sources, &mut replaced, &locos, route.length_m());
        place::stretch_to_end(&mut sources, route.length_m());
    }
    let hips = graph.body.hips as usize;
    let on_hips_path: Vec<bool> = (0..nj).map(|j| sk.is_in_subtree(hips, j)).collect();
    let leg_scale = leg_scales(graph, &sk);
    let sway = place::continuous_sway(&sources, &locos, &replaced);
    let mut translations = Vec::with_capacity(sources.len() * nj);
    let mut rotations = Vec::with_capacity(sources.len() * nj);
    let mut contacts = Vec::with_capacity(sources.len());
    let mut facing = Vec::with_capacity(sources.len());
    let mut track = Vec::with_capacity(sources.len());
    for (src, sway) in sources.iter().zip(&sway) {
        let clip = &graph.clips[src.clip];
        let g = &clip.ground[src.frame];
        let keep = cfg.sway.then_some(*sway);
        let (yaw, shift) = place::ground_move(&route, g, src.s_m, keep);
        let turn = DQuat::from_rotation_y(yaw);
        let heading = g.heading_rad as f64 + yaw;
        facing.push(DVec3::new(heading.sin(), 0.0, heading.cos()));
        track.push(place::track_pose(&route, src.s_m, cfg.sway));
        let height_scale = leg_scale[src.clip];
        for (j, &on_path) in on_hips_path.iter().enumerate() {
            let (mut t, mut q) = stored_local(clip, nj, src.frame, j);
            if on_path {
                // Retarget the height: the reference's legs may be longer or shorter.
                t.y *= height_scale;
            }
            let joint = &sk.joints()[j];
            if j == 0 {
                t = turn * t + shift;
                q = turn * q;
            } else if !joint.has_position_channels() {
                // One reference skeleton: bone lengths are the reference's.
                t = joint.offset;
            }
            translations.push(t);
            rotations.push(q);
        }
        contacts.push(clip.contacts[src.frame]);
    }
    let junctions = junctions_to_smooth(&sources, plan, cfg.paper_smoothing);
    smooth_in_body_frame(&sk, hips, &mut translations, &mut rotations, &track, &junctions, cfg);
    if cfg.foot_lock {
        if let Some(feet) = graph.body.feet {
            let speeds = source_contact_speeds(graph, &sk, &sources, &[feet[0] as usize, feet[1] as usize]);
            let legs: Vec<_> = [(feet[0], CONTACT_LEFT), (feet[1], CONTACT_RIGHT)]
                .iter()
                .zip(speeds)
                .filter_map(|(&(j, bit), speed)| {
                    footlock::leg_of(&sk, j as usize).map(|leg| footlock::LegTrack {
                        leg,
                        planted: contacts.iter().map(|c| c & bit != 0).collect(),
                        source_speed_m_per_s: speed,
                    })
                })
                .collect();
            let cap = FOOT_SPEED_MARGIN * source_foot_speed(graph, &sources);
            footlock::lock_feet(
                &sk,
                &legs,
                &translations,
                &mut rotations,
                &facing,
                graph.body.fps,
                cfg.lock_blend,
                cap,
            );
        }
    }
    let clip = Clip::new("synthesized", sk, 1.0 / graph.body.fps, translations, rotations)
        .map_err(|e| AssembleError::Invalid(e.to_string()))?;
    Ok(Assembled { clip, sources, contacts, route })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::rotation::{angle_between, Axis};
    use mps_model::skeleton::{Channel, Joint};

    /// A static root above hips with position channels, and one leg bone.
    fn static_root_skeleton() -> mps_model::Skeleton {
        let rot = || vec![Channel::Rotation(Axis::Z), Channel::Rotation(Axis::X), Channel::Rotation(Axis::Y)];
        let pos = || vec![Channel::Position(Axis::X), Channel::Position(Axis::Y), Channel::Position(Axis::Z)];
        let joint = |name: &str, parent, offset, channels| Joint {
            name: String::from(name),
            parent,
            offset,
            channels,
            end_site: None,
        };
        mps_model::Skeleton::new(vec![
            joint("Root", None, DVec3::ZERO, [pos(), rot()].concat()),
            joint("Hips", Some(0), DVec3::ZERO, [pos(), rot()].concat()),
            joint("Leg", Some(1), DVec3::new(0.1, -0.5, 0.0), rot()),
        ])
        .unwrap()
    }

    /// Steps a 0..5, a 5..9 (natural), b 3..6 (a jump), b 6..8 (natural): by default only
    /// the jump's first frame is smoothed, with the paper's smoothing every step's.
    #[test]
    fn only_jumps_are_smoothed_unless_the_paper_is_asked_for() {
        use mps_model::formats::plan::PlanStep;
        let step = |clip: u32, start: u32, end: u32| PlanStep {
            vertex: 0,
            clip,
            start,
            end,
            s_m: 0.0,
            cost_transition: 0.0,
            cost_fitness: 0.0,
        };
        let plan = PlanFile {
            graph_fingerprint: [0; 32],
            route: "line:length=1".into(),
            route_length_m: 1.0,
            search: "bounded".into(),
            params: vec![],
            clips: vec!["a".into(), "b".into()],
            steps: vec![step(0, 0, 5), step(0, 5, 9), step(1, 3, 6), step(1, 6, 8)],
            frames: 15,
            end_s_m: 1.0,
            cost: 0.0,
            cost_transition: 0.0,
            cost_fitness: 0.0,
            expanded: 1,
        };
        // Output frames by step, a step's first frame replacing the last one before it.
        let mut sources = Vec::new();
        for (k, s) in plan.steps.iter().enumerate() {
            for f in s.start..=s.end {
                let src = place::FrameSource { clip: s.clip as usize, frame: f as usize, step: k, s_m: 0.0 };
                if f == s.start && !sources.is_empty() {
                    *sources.last_mut().unwrap() = src;
                } else {
                    sources.push(src);
                }
            }
        }
        assert_eq!(junctions_to_smooth(&sources, &plan, false), [9]);
        assert_eq!(junctions_to_smooth(&sources, &plan, true), [5, 9, 12]);
    }

    #[test]
    fn regression_smoothing_a_static_roots_hips_does_not_blend_two_clips_headings() {
        // Two clips whose hips face +z and +x in their own worlds, each placed (the root
        // turned) so the body faces +z: the same world pose on both sides of the junction.
        let sk = static_root_skeleton();
        let (mut t, mut r, mut track) = (Vec::new(), Vec::new(), Vec::new());
        for f in 0..20 {
            let own_heading = if f < 10 { 0.0 } else { std::f64::consts::FRAC_PI_2 };
            let turn = DQuat::from_rotation_y(-own_heading);
            let hips_p = DVec3::new(0.0, 0.9, 0.05 * f as f64);
            t.extend([DVec3::ZERO, turn.inverse() * hips_p, sk.joints()[2].offset]);
            r.extend([turn, DQuat::from_rotation_y(own_heading), DQuat::IDENTITY]);
            track.push((DVec2::new(0.0, 0.05 * f as f64), 0.0));
        }
        smooth_in_body_frame(&sk, 1, &mut t, &mut r, &track, &[10], &Config::default());
        let mut world = Vec::new();
        for f in 0..20 {
            mps_model::clip::forward_kinematics(&sk, &t[f * 3..f * 3 + 3], &r[f * 3..f * 3 + 3], &mut world);
            assert!(angle_between(world[1].0, DQuat::IDENTITY) < 1e-9, "frame {f}: hips turned");
            assert!((world[1].1 - DVec3::new(0.0, 0.9, 0.05 * f as f64)).length() < 1e-9, "frame {f}");
        }
    }
}
