//! Units: how long one skeleton unit is in metres, detected from the standing height.
//!
//! Motion capture comes in metres, centimetres, millimetres, inches, feet or CMU's
//! "0.45 inch" unit (≈ 5.6444 cm). The standing height of a human figure, measured in the
//! clip's own units, tells which one: we take the candidate unit that brings the height
//! nearest (in ratio) to a typical adult's 1.7 m. The height itself is the median, over up
//! to 64 evenly spaced frames, of the longest side of the bounding box of the body's joint
//! and end-site positions (the hips and everything below them: a static `joint_Root` left
//! at the origin while the body walks away is not part of the body): for a standing or
//! walking body that is its height, whatever the rest pose or the up axis.

use crate::clip::Clip;
use glam::DVec3;

/// Candidate units, as (metres per unit, name).
pub const UNITS: &[(f64, &str)] =
    &[(1.0, "m"), (0.01, "cm"), (0.001, "mm"), (0.0254, "in"), (0.3048, "ft"), (0.056444, "cmu")];

/// The height taken as typical when choosing a unit, in metres.
pub const TYPICAL_HEIGHT_M: f64 = 1.7;

/// The figure's standing height in the clip's own units (see the module docs).
pub fn standing_height(clip: &Clip) -> f64 {
    body_extent(clip).max_element()
}

/// Which way is up in a source clip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Up {
    /// Decide from the body's extent: z if the figure is clearly taller along z than y.
    #[default]
    Auto,
    /// +y is up (BVH and glTF convention).
    Y,
    /// +z is up (some exporters).
    Z,
}

/// Whether `clip` is z-up by `up`: with [`Up::Auto`], whether its body ([`body_extent`])
/// is more than 1.3 times as tall along z as along y.
pub fn is_z_up(clip: &Clip, up: Up) -> bool {
    match up {
        Up::Y => false,
        Up::Z => true,
        Up::Auto => {
            let e = body_extent(clip);
            e.z > 1.3 * e.y
        }
    }
}

/// Turns a z-up clip to y up: Rx(−90°), which maps +z to +y, applied to the root joint
/// turns the whole body (the hierarchy and channel layout stay as they were).
pub fn turn_z_up_to_y_up(clip: &mut Clip) {
    let fix = glam::DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2);
    for f in 0..clip.frames() {
        let (t, r) = clip.frame_mut(f);
        t[0] = fix * t[0];
        r[0] = fix * r[0];
    }
}

/// The extent of the body along x, y and z in the clip's own units: per axis, the median
/// over up to 64 evenly spaced frames of the bounding box of the hips and every joint and
/// end site below them.
pub fn body_extent(clip: &Clip) -> DVec3 {
    let n = clip.frames();
    if n == 0 {
        return DVec3::splat(clip.skeleton.rest_height());
    }
    let sk = &clip.skeleton;
    let hips = sk.hips();
    // world_points lists the joints, then the end sites in joint order.
    let body: Vec<bool> = (0..sk.len())
        .map(|j| sk.is_in_subtree(j, hips))
        .chain(
            sk.joints()
                .iter()
                .enumerate()
                .filter(|(_, j)| j.end_site.is_some())
                .map(|(i, _)| sk.is_in_subtree(i, hips)),
        )
        .collect();
    let samples = n.min(64);
    let extents: Vec<DVec3> = (0..samples)
        .map(|k| {
            let f = if samples > 1 { k * (n - 1) / (samples - 1) } else { 0 };
            let pts = clip.world_points(f);
            let mut lo = DVec3::splat(f64::INFINITY);
            let mut hi = DVec3::splat(f64::NEG_INFINITY);
            for (p, _) in pts.iter().zip(&body).filter(|(_, b)| **b) {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
            hi - lo
        })
        .collect();
    let median = |axis: usize| {
        let mut v: Vec<f64> = extents.iter().map(|e| e[axis]).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    DVec3::new(median(0), median(1), median(2))
}

/// The unit (metres per unit, name) that makes `height` nearest to [`TYPICAL_HEIGHT_M`].
pub fn detect_unit(height: f64) -> (f64, &'static str) {
    let mut best = UNITS[0];
    let mut best_err = f64::INFINITY;
    for &(s, name) in UNITS {
        let err = (height * s / TYPICAL_HEIGHT_M).ln().abs();
        if err < best_err {
            best_err = err;
            best = (s, name);
        }
    }
    best
}

/// How long one unit of a clip is: detected from the standing height ([`detect_unit`]) or
/// given in metres per unit. The one definition extract, eval and the command line share.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Scale {
    /// Detected from the standing height.
    #[default]
    Auto,
    /// Given: metres per unit.
    MetresPerUnit(f64),
}

impl std::str::FromStr for Scale {
    type Err = String;

    /// `auto` (any case) or a positive number of metres per unit.
    fn from_str(s: &str) -> Result<Scale, String> {
        if s.eq_ignore_ascii_case("auto") {
            return Ok(Scale::Auto);
        }
        match s.parse::<f64>() {
            Ok(x) if x.is_finite() && x > 0.0 => Ok(Scale::MetresPerUnit(x)),
            _ => Err(format!("expected `auto` or a positive number of metres per unit, got {s:?}")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_obvious_unit() {
        assert_eq!(detect_unit(1.75).1, "m");
        assert_eq!(detect_unit(172.0).1, "cm");
        assert_eq!(detect_unit(1800.0).1, "mm");
        assert_eq!(detect_unit(68.0).1, "in");
        assert_eq!(detect_unit(30.5).1, "cmu");
    }
}
