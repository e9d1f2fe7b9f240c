//! The body's progress over the ground, frame by frame: what the planner and the assembler
//! must agree on.
//!
//! A clip's [`GroundFrame`]s give the hips' ground position and facing. The facing swings
//! with the pelvis (±5–10° per step in a walk); the *travel heading* is that facing
//! smoothed over about a gait cycle (a Gaussian of σ = [`HEADING_SMOOTHING_S`] seconds,
//! with the clip's ends reflected), the direction the body is going. Per frame f ≥ 1:
//!
//! - `forward_m[f]`: the hips' ground displacement from frame f − 1 to f projected on the
//!   travel heading (the paper's "distance from the appended frame to its previous
//!   frame", measured along the way the body goes, so the pelvis' side-to-side sway does
//!   not count as progress);
//! - `lateral_m[f]`: the leftward part of that displacement;
//! - `turn_rad[f]`: the change of travel heading (the clip's own turning);
//! - `sway_rad[f]`, `sway_m[f]`: the facing's and the position's deviation from the
//!   smoothed track at frame f (kept by `--sway`, dropped by the paper's method), less,
//!   on a turn, the track's own cut inside the path (see [`locomotion`]).
//!
//! Frame 0's steps are zero. Both `mps plan` (route positions, fitness) and
//! `mps assemble` (placement) use these same numbers, so a plan's route positions are
//! exactly where assembly puts the frames.

use crate::formats::library::GroundFrame;

/// σ of the Gaussian that smooths the facing into the travel heading, seconds.
pub const HEADING_SMOOTHING_S: f64 = 0.4;

/// Per-frame locomotion of one clip (see the module docs). All vectors have one entry per
/// frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Locomotion {
    /// Travel heading (smoothed facing), radians, continuous.
    pub heading_rad: Vec<f64>,
    /// Forward progress from the previous frame, metres.
    pub forward_m: Vec<f64>,
    /// Leftward displacement from the previous frame, metres.
    pub lateral_m: Vec<f64>,
    /// Change of travel heading from the previous frame, radians.
    pub turn_rad: Vec<f64>,
    /// Facing minus travel heading, radians (the pelvis' yaw sway).
    pub sway_rad: Vec<f64>,
    /// Leftward offset of the hips from the smoothed track, metres.
    pub sway_m: Vec<f64>,
}

/// Gaussian-weighted local linear regression: at each sample, the value at that sample of
/// the straight line fitted with weights `exp(−k²/2σ²)` to the samples within 3σ that
/// exist. In the interior this equals a Gaussian average; near the ends it follows a
/// steady trend (a constant turn) without bending it and without passing through the
/// end sample's own wobble, which reflected padding would do.
fn smooth(values: &[f64], sigma_frames: f64) -> Vec<f64> {
    let n = values.len();
    if n < 3 || sigma_frames <= 0.0 {
        return values.to_vec();
    }
    let radius = (3.0 * sigma_frames).ceil() as usize;
    let weights: Vec<f64> = (0..=radius).map(|k| (-0.5 * (k as f64 / sigma_frames).powi(2)).exp()).collect();
    (0..n)
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(radius), (i + radius).min(n - 1));
            // Weighted sums for the line v ≈ a + b·k with k = j − i.
            let (mut sw, mut sk, mut skk, mut sv, mut skv) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (j, v) in values.iter().enumerate().take(hi + 1).skip(lo) {
                let k = j as f64 - i as f64;
                let w = weights[j.abs_diff(i)];
                sw += w;
                sk += w * k;
                skk += w * k * k;
                sv += w * v;
                skv += w * k * v;
            }
            let det = sw * skk - sk * sk;
            if det.abs() < 1e-12 * sw * sw.max(1.0) {
                return sv / sw;
            }
            // The line's value at k = 0.
            (skk * sv - sk * skv) / det
        })
        .collect()
}

/// The locomotion of a clip from its ground track at `fps`.
pub fn locomotion(ground: &[GroundFrame], fps: f64) -> Locomotion {
    let n = ground.len();
    let facing: Vec<f64> = ground.iter().map(|g| g.heading_rad as f64).collect();
    let heading = smooth(&facing, HEADING_SMOOTHING_S * fps);
    let xs: Vec<f64> = ground.iter().map(|g| g.x as f64).collect();
    let zs: Vec<f64> = ground.iter().map(|g| g.z as f64).collect();
    let (sx, sz) = (smooth(&xs, HEADING_SMOOTHING_S * fps), smooth(&zs, HEADING_SMOOTHING_S * fps));
    let mut loco = Locomotion {
        heading_rad: heading.clone(),
        forward_m: vec![0.0; n],
        lateral_m: vec![0.0; n],
        turn_rad: vec![0.0; n],
        sway_rad: vec![0.0; n],
        sway_m: vec![0.0; n],
    };
    for f in 0..n {
        let (s, c) = heading[f].sin_cos();
        loco.sway_rad[f] = facing[f] - heading[f];
        // Leftward unit vector when facing (sin h, cos h) on (x, z) is (cos h, −sin h).
        loco.sway_m[f] = (xs[f] - sx[f]) * c - (zs[f] - sz[f]) * s;
        if f == 0 {
            continue;
        }
        let (dx, dz) = (xs[f] - xs[f - 1], zs[f] - zs[f - 1]);
        // Project on the mean travel heading of the two frames.
        let (s2, c2) = (0.5 * (heading[f] + heading[f - 1])).sin_cos();
        loco.forward_m[f] = dx * s2 + dz * c2;
        loco.lateral_m[f] = dx * c2 - dz * s2;
        loco.turn_rad[f] = heading[f] - heading[f - 1];
    }
    // On a turn the smoothed track cuts inside the path: the Gaussian mean (σ seconds) of
    // a circle of radius R = v/ω walked at v turning at ω lies R·(1 − exp(−ω²σ²/2))
    // towards its centre (v·ω·σ²/2 for gentle turns), so the hips read as swaying outwards
    // by that much for the whole turn, and placed on a route they rode that far outside
    // it. That share is the smoothing's, not the pelvis': it is given back where the
    // smoothing is that mean, at least 3σ from the clip's ends, and eased in towards them
    // (nearer, the fitted line leans on one side and the formula does not hold; cut off
    // there instead, the hips stepped by the whole correction in one frame).
    let sigma = HEADING_SMOOTHING_S;
    let inside = |v: f64, w: f64| {
        let x = 0.5 * (w * sigma).powi(2);
        if x < 1e-8 {
            v * w * sigma * sigma / 2.0
        } else {
            v / w * -(-x).exp_m1()
        }
    };
    let speed: Vec<f64> = loco.forward_m.iter().map(|d| d * fps).collect();
    let speed = smooth(&speed, HEADING_SMOOTHING_S * fps);
    let rate: Vec<f64> = loco.turn_rad.iter().map(|d| d * fps).collect();
    let rate = smooth(&rate, HEADING_SMOOTHING_S * fps);
    let reach = (3.0 * HEADING_SMOOTHING_S * fps).ceil().max(1.0);
    for f in 0..n {
        let x = (f.min(n - 1 - f) as f64 / reach).min(1.0);
        loco.sway_m[f] += inside(speed[f], rate[f]) * crate::ease::smoothstep(x);
    }
    loco
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(n: usize, speed: f64, turn_rate: f64, sway: f64, fps: f64) -> Vec<GroundFrame> {
        // An arc walked at `speed` m/s turning `turn_rate` rad/s, with a pelvis yaw sway.
        let mut out = Vec::new();
        let (mut x, mut z, mut h) = (0.0f64, 0.0f64, 0.0f64);
        for f in 0..n {
            let t = f as f64 / fps;
            // Pelvis yaw swings once per gait cycle (about 1.1 s).
            let wobble = sway * (2.0 * std::f64::consts::PI * t / 1.1).sin();
            out.push(GroundFrame { x: x as f32, z: z as f32, heading_rad: (h + wobble) as f32, height_m: 0.9 });
            x += speed / fps * h.sin();
            z += speed / fps * h.cos();
            h += turn_rate / fps;
        }
        out
    }

    #[test]
    fn straight_walk_progress_and_sway() {
        let fps = 30.0;
        let loco = locomotion(&track(120, 1.2, 0.0, 0.1, fps), fps);
        let total: f64 = loco.forward_m.iter().sum();
        assert!((total - 1.2 * 119.0 / fps).abs() < 0.01, "{total}");
        // The travel heading stays near 0 even though the facing sways ±0.1 rad; within
        // 1 s of the clip's ends a wobble cannot be told from the start of a turn, so the
        // bound is looser there.
        for (f, h) in loco.heading_rad.iter().enumerate() {
            let bound = if (30..90).contains(&f) { 0.01 } else { 0.1 };
            assert!(h.abs() < bound, "frame {f}: {h}");
        }
        assert!(loco.sway_rad.iter().map(|s| s.abs()).fold(0.0, f64::max) > 0.07);
    }

    #[test]
    fn an_arc_without_sway_reads_no_sway() {
        let fps = 30.0;
        for turn in [0.3, 0.6, -0.8] {
            let loco = locomotion(&track(150, 1.2, turn, 0.0, fps), fps);
            let worst = loco.sway_m[45..105].iter().map(|s| s.abs()).fold(0.0, f64::max);
            assert!(worst < 0.003, "turning {turn} rad/s: sway reads {worst} m");
        }
    }

    #[test]
    fn arc_turning_is_recovered_at_the_ends_too() {
        let fps = 30.0;
        let loco = locomotion(&track(90, 1.0, 0.5, 0.0, fps), fps);
        for f in 1..90 {
            assert!((loco.turn_rad[f] - 0.5 / fps).abs() < 1e-3, "frame {f}: {}", loco.turn_rad[f]);
        }
    }
}
