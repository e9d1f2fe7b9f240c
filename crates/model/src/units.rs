//! Units: how long one skeleton unit is in metres, detected from the standing height.
//!
//! Motion capture comes in metres, centimetres, millimetres, inches, feet or CMU's
//! "0.45 inch" unit (≈ 5.6444 cm). The standing height of a human figure, measured in the
//! clip's own units, tells which one: we take the candidate unit that brings the height
//! nearest (in ratio) to a typical adult's 1.7 m. The height itself is the median, over up
//! to 64 evenly spaced frames, of the longest side of the bounding box of all joint and
//! end-site positions: for a standing or walking body that is its height, whatever the
//! rest pose or the up axis.

use crate::clip::Clip;

/// Candidate units, as (metres per unit, name).
pub const UNITS: &[(f64, &str)] = &[
    (1.0, "m"),
    (0.01, "cm"),
    (0.001, "mm"),
    (0.0254, "in"),
    (0.3048, "ft"),
    (0.056444, "cmu"),
];

/// The height taken as typical when choosing a unit, in metres.
pub const TYPICAL_HEIGHT_M: f64 = 1.7;

/// The figure's standing height in the clip's own units (see the module docs).
pub fn standing_height(clip: &Clip) -> f64 {
    let n = clip.frames();
    if n == 0 {
        return clip.skeleton.rest_height();
    }
    let samples = n.min(64);
    let mut heights: Vec<f64> = (0..samples)
        .map(|k| {
            let f = if samples > 1 {
                k * (n - 1) / (samples - 1)
            } else {
                0
            };
            let pts = clip.world_points(f);
            let mut lo = pts[0];
            let mut hi = pts[0];
            for p in &pts {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
            (hi - lo).max_element()
        })
        .collect();
    heights.sort_by(f64::total_cmp);
    heights[heights.len() / 2]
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
