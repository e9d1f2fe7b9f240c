//! The greedy segmentation of paper §3.1: primitives are runs of frames that a quadratic
//! dynamic model `F_t = F_0 + A·t² + B·t` fits within a threshold.
//!
//! Input is the clip's principal-component scores, `n` frames × `q` components. Starting
//! at frame `s`, take `T_min` frames, fit the model by least squares and keep adding the
//! next frame while the fitting error stays at or under the threshold; the primitive is
//! the longest run that passed, and the next one starts right after it. A tail shorter
//! than `T_min` joins the primitive before it (a primitive of fewer than `T_min` frames
//! would carry no dynamics); a clip shorter than `T_min` is one primitive.
//!
//! The fit is closed-form and incremental. With local time `t = 0, 1, …, m−1` and, per
//! component `c`, the unknowns `β_c = (F_0, B, A)`, the normal equations are
//! `S·β_c = b_c` with `S[i][k] = Σ t^(i+k)` and `b_c[i] = Σ t^i·y_c(t)`; the residual sum
//! of squares is `Σ y_c² − β_c·b_c`. Adding a frame adds one term to each sum, so growing a
//! primitive by a frame costs O(q), not a refit from scratch.
//!
//! The error is the RMS residual per frame, `sqrt(Σ_c RSS_c / m)`, in score units; the
//! threshold is relative: it is multiplied by the clip's RMS score norm
//! `sqrt(Σ_c var_c)`, so one default works for any skeleton, unit and clip.

/// One segment: frames `start..end` and its fit error (RMS residual, score units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// RMS residual per frame of the quadratic fit.
    pub error: f64,
}

/// Running sums for a quadratic least-squares fit of several components at once.
struct QuadFit {
    q: usize,
    m: usize,
    /// Σ t^k for k = 0..=4.
    s: [f64; 5],
    /// Per component: Σ y, Σ t·y, Σ t²·y, Σ y².
    b: Vec<[f64; 4]>,
}

impl QuadFit {
    fn new(q: usize) -> QuadFit {
        QuadFit { q, m: 0, s: [0.0; 5], b: vec![[0.0; 4]; q] }
    }

    /// Adds the next frame, at local time `t = m / 32` (time scaled by an exact power of
    /// two keeps the normal equations well conditioned; the fitted curve is the same).
    fn push(&mut self, y: &[f64]) {
        let t = self.m as f64 / 32.0;
        let mut tk = 1.0;
        for k in 0..5 {
            self.s[k] += tk;
            tk *= t;
        }
        for (acc, &v) in self.b.iter_mut().zip(y) {
            acc[0] += v;
            acc[1] += t * v;
            acc[2] += t * t * v;
            acc[3] += v * v;
        }
        self.m += 1;
    }

    /// RMS residual per frame of the best quadratic, `sqrt(Σ_c RSS_c / m)`.
    fn error(&self) -> f64 {
        if self.m < 3 {
            return 0.0; // three parameters fit up to three points exactly
        }
        let s = &self.s;
        let mat = [[s[0], s[1], s[2]], [s[1], s[2], s[3]], [s[2], s[3], s[4]]];
        let Some(inv) = invert3(mat) else { return 0.0 };
        let mut rss = 0.0;
        for acc in &self.b[..self.q] {
            let rhs = [acc[0], acc[1], acc[2]];
            let mut fit = 0.0;
            for i in 0..3 {
                let beta_i = inv[i][0] * rhs[0] + inv[i][1] * rhs[1] + inv[i][2] * rhs[2];
                fit += beta_i * rhs[i];
            }
            rss += (acc[3] - fit).max(0.0);
        }
        (rss / self.m as f64).sqrt()
    }
}

/// The inverse of a symmetric positive definite 3×3 matrix (adjugate over determinant).
fn invert3(m: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let c = |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let adj = [
        [c(1, 2, 1, 2), -c(0, 2, 1, 2), c(0, 1, 1, 2)],
        [-c(1, 2, 0, 2), c(0, 2, 0, 2), -c(0, 1, 0, 2)],
        [c(1, 2, 0, 1), -c(0, 2, 0, 1), c(0, 1, 0, 1)],
    ];
    let det = m[0][0] * adj[0][0] + m[0][1] * adj[1][0] + m[0][2] * adj[2][0];
    if det.abs() < 1e-300 {
        return None;
    }
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for k in 0..3 {
            out[i][k] = adj[i][k] / det;
        }
    }
    Some(out)
}

/// The RMS norm of the scores about their mean, `sqrt(Σ_c var_c)`: the unit the relative
/// threshold is measured in.
pub fn score_scale(scores: &[f64], q: usize) -> f64 {
    let n = scores.len() / q.max(1);
    if n == 0 {
        return 0.0;
    }
    let mut total = 0.0;
    for c in 0..q {
        let mean = (0..n).map(|f| scores[f * q + c]).sum::<f64>() / n as f64;
        total += (0..n).map(|f| (scores[f * q + c] - mean).powi(2)).sum::<f64>() / n as f64;
    }
    total.sqrt()
}

/// Cuts `n = scores.len() / q` frames (row-major scores) into segments; `threshold` is
/// absolute, in score units (see the module docs for the relative form).
pub fn segment(scores: &[f64], q: usize, t_min: usize, threshold: f64) -> Vec<Segment> {
    let q = q.max(1);
    let n = scores.len() / q;
    let t_min = t_min.max(1);
    let frame = |f: usize| &scores[f * q..(f + 1) * q];
    let mut out: Vec<Segment> = Vec::new();
    let mut s = 0;
    while s < n {
        if n - s < t_min {
            match out.last_mut() {
                Some(last) => {
                    // Refit the extended last segment for its recorded error.
                    let mut fit = QuadFit::new(q);
                    (last.start..n).for_each(|f| fit.push(frame(f)));
                    last.end = n;
                    last.error = fit.error();
                }
                None => {
                    let mut fit = QuadFit::new(q);
                    (s..n).for_each(|f| fit.push(frame(f)));
                    out.push(Segment { start: s, end: n, error: fit.error() });
                }
            }
            break;
        }
        let mut fit = QuadFit::new(q);
        (s..s + t_min).for_each(|f| fit.push(frame(f)));
        let mut error = fit.error();
        let mut end = s + t_min;
        while end < n {
            // Try one more frame; keep it only if the fit stays within the threshold.
            let mut grown = QuadFit { q, m: fit.m, s: fit.s, b: fit.b.clone() };
            grown.push(frame(end));
            let e = grown.error();
            if e > threshold {
                break;
            }
            fit = grown;
            error = e;
            end += 1;
        }
        out.push(Segment { start: s, end, error });
        s = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn fit_is_exact_on_a_quadratic() {
        let mut fit = QuadFit::new(2);
        for t in 0..50 {
            let t = t as f64;
            fit.push(&[3.0 - 2.0 * t + 0.25 * t * t, -1.0 + 0.5 * t]);
        }
        // Exact up to rounding: the residual is a tiny fraction of the signal (≈ 250 RMS).
        assert!(fit.error() < 1e-7 * 250.0, "{}", fit.error());
    }

    #[test]
    fn short_tails_join_the_last_segment() {
        let scores: Vec<f64> = (0..23).map(|t| (t as f64 * 0.7).sin()).collect();
        let segs = segment(&scores, 1, 5, 0.0);
        // Threshold 0: every segment is T_min frames; the 3-frame tail joins the last.
        assert_eq!(segs.iter().map(|s| s.end - s.start).collect::<Vec<_>>(), vec![5, 5, 5, 8]);
        assert_eq!(segment(&scores[..3], 1, 5, 0.0).len(), 1);
    }

    proptest! {
        // A signal made of quadratic pieces with known breakpoints is cut at those
        // breakpoints, within two frames.
        #[test]
        fn cuts_piecewise_quadratics_at_their_breakpoints(
            lengths in proptest::collection::vec(12usize..40, 2..6),
            coefs in proptest::collection::vec((-1.0f64..1.0, -0.2f64..0.2, 0.2f64..0.6), 6),
            q in 1usize..4,
        ) {
            let mut scores = Vec::new();
            let mut breaks = Vec::new();
            let mut y0 = vec![0.0; q];
            let mut at = 0;
            for (k, &len) in lengths.iter().enumerate() {
                let (b, _, a) = coefs[k];
                // Alternate the curvature's sign so neighbouring pieces differ clearly.
                let a = if k % 2 == 0 { a } else { -a };
                for t in 0..len {
                    let t = t as f64;
                    for (c, y) in y0.iter().enumerate() {
                        let w = 1.0 + c as f64 * 0.5;
                        scores.push(y + w * (b * t + a * t * t));
                    }
                }
                let t = len as f64;
                for (c, y) in y0.iter_mut().enumerate() {
                    let w = 1.0 + c as f64 * 0.5;
                    *y += w * (b * t + a * t * t);
                }
                at += len;
                breaks.push(at);
            }
            let segs = segment(&scores, q, 6, 0.05);
            let found: Vec<usize> = segs.iter().map(|s| s.end).collect();
            // Every true breakpoint has a cut within two frames, and every cut is a true
            // breakpoint within two frames.
            for b in &breaks {
                prop_assert!(found.iter().any(|f| f.abs_diff(*b) <= 2), "breaks {breaks:?} found {found:?}");
            }
            for f in &found {
                prop_assert!(breaks.iter().any(|b| f.abs_diff(*b) <= 2), "breaks {breaks:?} found {found:?}");
            }
        }
    }
}
