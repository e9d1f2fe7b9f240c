//! Foot contact, as docs/CLI.md#metrics defines it: the one rule that eval measures with, extract
//! stores per source frame, and the SVG preview draws.
//!
//! A foot is one point (its toe joint, else its foot joint). Its ground level is the 5th
//! percentile of that point's height over the motion; it is *low* in a frame while less
//! than [`CONTACT_HEIGHT_M`] above that level, and *in contact* over two consecutive low
//! frames. [`planted`] flags every frame that belongs to such a pair.

/// Height above a foot's ground level under which it may be in contact, metres.
pub const CONTACT_HEIGHT_M: f64 = 0.02;

/// The `q`-th percentile (0–100) of `values`, interpolating linearly between order
/// statistics (rank `q/100 · (n − 1)`, numpy's default); 0 for an empty slice.
pub fn percentile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = (q / 100.0).clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (lo, hi) = (rank.floor() as usize, rank.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (rank - lo as f64)
}

/// The frames whose foot height is below the contact level.
pub fn low_frames(heights_m: &[f64], contact_height_m: f64) -> Vec<bool> {
    let level = percentile(heights_m, 5.0) + contact_height_m;
    heights_m.iter().map(|h| *h < level).collect()
}

/// Per frame, whether the foot is planted: low in this frame and in a neighbouring one.
pub fn planted(heights_m: &[f64]) -> Vec<bool> {
    let low = low_frames(heights_m, CONTACT_HEIGHT_M);
    (0..low.len()).map(|f| low[f] && ((f > 0 && low[f - 1]) || low.get(f + 1).copied().unwrap_or(false))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_and_planted() {
        assert_eq!(percentile(&[3.0, 1.0, 2.0], 50.0), 2.0);
        assert_eq!(percentile(&[], 5.0), 0.0);
        let h = [0.0, 0.0, 0.1, 0.0, 0.1, 0.1, 0.005, 0.01];
        assert_eq!(planted(&h), vec![true, true, false, false, false, false, true, true]);
    }
}
