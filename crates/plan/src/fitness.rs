//! The fitness P(MP_j | R, s) of paper §4.1: how little a primitive must be bent to follow
//! the route from arc position s.
//!
//! Assembly (paper §4.2) turns every frame to face along the route's tangent at the
//! frame's route position. Over one step a frame's facing therefore changes by the
//! route's turning `Δθ_route = θ(s_f) − θ(s_{f−1})`, while the captured body turned by its
//! own `Δh_f` (the travel heading's change). The extra yaw forced on that step is
//! `e_f = Δθ_route − Δh_f`; the total change needed to adapt the primitive is
//! `C = Σ_f |e_f|` (radians). The fitness is `P = exp(−C / σ)` with the scale σ
//! (`--fitness-scale`, radians), so its cost is `−lg P = C / (σ · ln 10)`: a primitive
//! that turns exactly as the route does costs nothing, and every σ radians of forced yaw
//! cost one factor of e in probability.
//!
//! Route headings are tabulated every [`TABLE_STEP_M`] of arc length (interpolated
//! linearly in between), so a fitness costs a few table reads per frame; beyond the
//! route's ends the heading is held (the body walks straight on).

use mps_model::route::Route;

/// Spacing of the heading table, metres.
pub const TABLE_STEP_M: f64 = 0.01;
/// Table entries per metre.
const PER_M: f64 = 1.0 / TABLE_STEP_M;

/// The route's continuous heading as a table.
#[derive(Debug, Clone)]
pub struct HeadingTable {
    heading_rad: Vec<f64>,
    curvature: CurvatureIndex,
}

impl HeadingTable {
    /// Tabulates a route's unwrapped heading.
    pub fn new(route: &Route) -> HeadingTable {
        HeadingTable::part(route, 0.0, route.length_m())
    }

    /// The headings of the stretch `[from_m, to_m]` of `route`, as the table of a route of
    /// length `to_m − from_m` that starts there (a window of [`crate::window`]; beyond its
    /// end the heading is held, as beyond a route's).
    pub fn part(route: &Route, from_m: f64, to_m: f64) -> HeadingTable {
        let length_m = (to_m - from_m).max(0.0);
        let n = (length_m / TABLE_STEP_M).ceil() as usize + 1;
        let heading_rad: Vec<f64> =
            (0..n).map(|i| route.heading_unwrapped_at(from_m + (i as f64 * TABLE_STEP_M).min(length_m))).collect();
        let curvature = CurvatureIndex::new(&heading_rad);
        HeadingTable { heading_rad, curvature }
    }

    /// The heading at arc position `s` (held constant beyond the ends).
    pub fn at(&self, s_m: f64) -> f64 {
        let last = self.heading_rad.len() - 1;
        if last == 0 {
            return self.heading_rad[0];
        }
        // `u` is clamped to ≥ 0, so truncation is the floor (and much cheaper than a call).
        let u = (s_m * PER_M).clamp(0.0, last as f64);
        let i = (u as usize).min(last - 1);
        let w = u - i as f64;
        self.heading_rad[i] * (1.0 - w) + self.heading_rad[i + 1] * w
    }

    /// The curvature cells indexed for range queries.
    pub fn curvature_index(&self) -> &CurvatureIndex {
        &self.curvature
    }

    /// The least and greatest curvature (heading change per metre) of the tabulated
    /// heading over arc positions `[from_m, to_m]`, including the straight (κ = 0)
    /// continuation beyond either end when the interval reaches past it.
    pub fn curvature_range(&self, from_m: f64, to_m: f64) -> (f64, f64) {
        let last = self.heading_rad.len() - 1;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        if from_m < 0.0 || to_m > last as f64 * TABLE_STEP_M || last == 0 {
            lo = 0.0;
            hi = 0.0;
        }
        let first = (from_m / TABLE_STEP_M).floor().clamp(0.0, last as f64) as usize;
        let end = (to_m / TABLE_STEP_M).ceil().clamp(0.0, last as f64) as usize;
        for i in first..end {
            let k = (self.heading_rad[i + 1] - self.heading_rad[i]) / TABLE_STEP_M;
            lo = lo.min(k);
            hi = hi.max(k);
        }
        range_or_zero(lo, hi)
    }
}

/// Range-min/max queries over a heading table's curvature cells (a sparse table: each
/// query costs two lookups per bound).
#[derive(Debug, Clone)]
pub struct CurvatureIndex {
    /// Least and greatest curvature of cells `i..i + 2^j`.
    kappa: Sparse,
    /// Per cell, the first and the last cell of its run of one curvature (within
    /// [`ONE_CURVATURE`] of the run's first cell).
    run_start: Vec<u32>,
    run_end: Vec<u32>,
    /// Arc length the table covers, metres.
    length_m: f64,
    /// Least and greatest heading sample of samples `i..i + 2^j` (for
    /// [`CurvatureIndex::heading_range`]).
    theta: Sparse,
}

/// A sparse table over values (levels of spans 1, 2, 4, … up to 2^[`TOP_LEVEL`]) for
/// range minima and maxima: level j's entry i holds the least and the greatest of
/// `values[i..i + 2^j]`, side by side (one load per lookup), the levels one after another
/// in one array.
#[derive(Debug, Clone)]
struct Sparse {
    /// Entries per level (the values' count).
    len: usize,
    /// Number of levels (at least 1 when there are values).
    levels: usize,
    /// `pairs[j·len + i]`; entries past `len − 2^j` of level j are unused.
    pairs: Vec<[f64; 2]>,
}

impl Sparse {
    fn new(values: &[f64]) -> Sparse {
        let len = values.len();
        let mut pairs: Vec<[f64; 2]> = values.iter().map(|&v| [v, v]).collect();
        let mut levels = 1;
        let mut span = 1;
        while 2 * span <= len && levels <= TOP_LEVEL {
            let prev = (levels - 1) * len;
            for i in 0..len {
                let pair = if i + span < len {
                    let (a, b) = (pairs[prev + i], pairs[prev + i + span]);
                    [a[0].min(b[0]), a[1].max(b[1])]
                } else {
                    pairs[prev + i]
                };
                pairs.push(pair);
            }
            levels += 1;
            span *= 2;
        }
        Sparse { len, levels, pairs }
    }

    /// Level 0's entry i: the value itself.
    fn value(&self, i: usize) -> f64 {
        self.pairs[i][0]
    }

    /// Least and greatest value of `first..end` (non-empty, within the values): two
    /// overlapping spans of 2^j entries cover it; longer than twice the top level's span,
    /// it is walked in top-level spans.
    #[inline]
    fn query(&self, first: usize, end: usize) -> (f64, f64) {
        let j = ((usize::BITS - 1 - (end - first).leading_zeros()) as usize).min(self.levels - 1);
        let span = 1 << j;
        let level = &self.pairs[j * self.len..(j + 1) * self.len];
        if end - first <= 2 * span {
            let (a, b) = (level[first], level[end - span]);
            return (least(a[0], b[0]), most(a[1], b[1]));
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut at = first;
        loop {
            let k = at.min(end - span);
            lo = lo.min(level[k][0]);
            hi = hi.max(level[k][1]);
            if k + span >= end {
                break;
            }
            at += span;
        }
        (lo, hi)
    }
}

/// The sparse table's top level: spans of up to 2^5 cells (32 cm), more than a frame's
/// stretch in any query the planner repeats; longer ranges (a few a route) are walked.
/// Capping it keeps the index at a few megabytes on long routes.
const TOP_LEVEL: usize = 5;

/// Most spread of curvature, per metre, that still counts as one value (the cells of a
/// circle's table differ by rounding).
pub const ONE_CURVATURE: f64 = 1e-9;

/// The smaller of two numbers that are not NaN, as one instruction (`f64::min` also
/// handles NaN, which costs a few more in the planner's innermost loops).
#[inline(always)]
pub fn least(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// The greater of two numbers that are not NaN (see [`least`]).
#[inline(always)]
pub fn most(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// `⌊x / TABLE_STEP_M⌋` for x ≥ 0 (0 below), without a call to `floor` (through `i64`,
/// whose conversions are single instructions, unlike `usize`'s).
#[inline]
fn cell_floor(x_m: f64) -> usize {
    (most(x_m, 0.0) * PER_M) as i64 as usize
}

/// `⌈x / TABLE_STEP_M⌉` for x ≥ 0 (0 below).
#[inline]
fn cell_ceil(x_m: f64) -> usize {
    let u = most(x_m, 0.0) * PER_M;
    let t = u as i64;
    (if (t as f64) < u { t + 1 } else { t }) as usize
}

impl CurvatureIndex {
    /// The index of a tabulated heading's curvature cells.
    fn new(heading_rad: &[f64]) -> CurvatureIndex {
        let cells: Vec<f64> = heading_rad.windows(2).map(|w| (w[1] - w[0]) / TABLE_STEP_M).collect();
        let kappa = Sparse::new(&cells);
        let theta = Sparse::new(heading_rad);
        let (mut run_start, mut run_end) = (vec![0u32; cells.len()], vec![0u32; cells.len()]);
        let mut start = 0;
        while start < cells.len() {
            let mut end = start;
            while end + 1 < cells.len() && (cells[end + 1] - cells[start]).abs() <= ONE_CURVATURE {
                end += 1;
            }
            run_start[start..=end].fill(start as u32);
            run_end[start..=end].fill(end as u32);
            start = end + 1;
        }
        let length_m = (heading_rad.len() - 1) as f64 * TABLE_STEP_M;
        CurvatureIndex { kappa, run_start, run_end, length_m, theta }
    }

    /// The least and greatest heading [`HeadingTable::at`] gives at any arc position in
    /// `[from_m, to_m]` (held beyond the ends). The heading is interpolated linearly
    /// between samples, so it stays within the samples bracketing the interval; one more
    /// sample either side absorbs rounding of the positions.
    pub fn heading_range(&self, from_m: f64, to_m: f64) -> (f64, f64) {
        let samples = self.theta.len;
        let first = cell_floor(from_m).saturating_sub(1).min(samples - 1);
        let end = (cell_ceil(to_m) + 2).clamp(first + 1, samples);
        self.theta.query(first, end)
    }

    /// The curvature over arc positions `[from_m, to_m]` if it is one value there (within
    /// [`ONE_CURVATURE`]; the straight continuation beyond the ends counts as κ = 0), as
    /// one table read.
    pub fn one_curvature(&self, from_m: f64, to_m: f64) -> Option<f64> {
        self.one_curvature_span(from_m, to_m).map(|(kappa, _)| kappa)
    }

    /// Arc length the table covers, metres.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// The longest stretch of one curvature, metres (on a sine, one cell).
    pub fn longest_run_m(&self) -> f64 {
        let mut longest = 0;
        let mut at = 0;
        while at < self.run_end.len() {
            let end = self.run_end[at] as usize + 1;
            longest = longest.max(end - at);
            at = end;
        }
        longest as f64 * TABLE_STEP_M
    }

    /// [`CurvatureIndex::one_curvature`], with a stretch `[lo, hi]` around the interval
    /// over which that curvature holds: every interval inside it gives the same answer.
    pub fn one_curvature_span(&self, from_m: f64, to_m: f64) -> Option<(f64, (f64, f64))> {
        let cells = self.run_end.len();
        let outside = from_m < 0.0 || to_m > self.length_m;
        let (first, end) = (cell_floor(from_m).min(cells), cell_ceil(to_m).min(cells));
        if first >= end {
            return outside.then_some((0.0, (from_m, to_m)));
        }
        let last = self.run_end[first] as usize;
        if last + 1 < end {
            return None;
        }
        let kappa = self.kappa.value(first);
        let straight = kappa.abs() <= ONE_CURVATURE;
        if outside && !straight {
            return None;
        }
        let start = self.run_start[first] as usize;
        // A straight run at either end goes on beyond it.
        let lo = if start == 0 && straight { f64::NEG_INFINITY } else { start as f64 * TABLE_STEP_M };
        let hi = if last + 1 == cells && straight { f64::INFINITY } else { (last + 1) as f64 * TABLE_STEP_M };
        Some((kappa, (lo, hi)))
    }

    /// The least and greatest curvature over arc positions `[from_m, to_m]`, as
    /// [`HeadingTable::curvature_range`].
    #[inline]
    pub fn range(&self, from_m: f64, to_m: f64) -> (f64, f64) {
        self.range_of(from_m, to_m, true)
    }

    /// The same over the route's own cells only, leaving out the straight continuation
    /// beyond its ends.
    pub fn range_within(&self, from_m: f64, to_m: f64) -> (f64, f64) {
        self.range_of(from_m, to_m, false)
    }

    #[inline]
    fn range_of(&self, from_m: f64, to_m: f64, beyond: bool) -> (f64, f64) {
        let cells = self.kappa.len;
        let outside = (beyond && (from_m < 0.0 || to_m > self.length_m)) || cells == 0;
        let (first, end) = (cell_floor(from_m).min(cells), cell_ceil(to_m).min(cells));
        let (mut lo, mut hi) = if outside { (0.0, 0.0) } else { (f64::INFINITY, f64::NEG_INFINITY) };
        if first < end {
            let (l, h) = self.kappa.query(first, end);
            lo = least(lo, l);
            hi = most(hi, h);
        }
        range_or_zero(lo, hi)
    }
}

/// Least and greatest curvature over every run of `len` consecutive cells, for each `len`
/// of a range, with the straight continuation (κ = 0) beyond the route's ends: a
/// [`CurvatureIndex::range`] over a stretch of one of those lengths is then one load
/// ([`CellRuns::range`]). The per-level fitness bounds ask one range per frame, vertex and
/// level, each over the frame's stretch widened by the level's window, so the lengths are
/// few.
#[derive(Debug, Clone)]
pub struct CellRuns {
    /// Least run length.
    first_len: usize,
    /// How many run lengths (from `first_len` on).
    lens: usize,
    /// Cells per row (the runs' start cells).
    width: usize,
    /// Row index of arc position 0's cell (every start the caller asked for is then ≥ 0).
    origin: i64,
    /// `rows[(len − first_len)·width + c]`: least and greatest curvature of padded cells
    /// `c..c + len`.
    rows: Vec<[f64; 2]>,
}

impl CellRuns {
    /// The least and greatest curvature over arc positions `[from_m, to_m]`, the same
    /// cells and so the same values as [`CurvatureIndex::range`], as one load; `None`
    /// where the stretch spans a number of cells it was not built for, or starts outside
    /// the stretch it was built for (the caller then asks the index).
    #[inline]
    pub fn range(&self, from_m: f64, to_m: f64) -> Option<(f64, f64)> {
        let (first, end) = curvature_cells(from_m, to_m);
        self.cells(first, end)
    }
}

impl CurvatureIndex {
    /// The runs of `lens` cells starting anywhere in `[from_m, to_m]` (arc positions, may
    /// lie beyond the ends), for [`CellRuns::range`].
    pub fn runs(&self, lens: std::ops::RangeInclusive<usize>, from_m: f64, to_m: f64) -> CellRuns {
        let cells = self.kappa.len as i64;
        let cell = |i: i64| if (0..cells).contains(&i) { self.kappa.value(i as usize) } else { 0.0 };
        CellRuns::new(&cell, lens, from_m, to_m)
    }

    /// The runs of `lens` heading samples starting anywhere in `[from_m, to_m]`, the
    /// samples held beyond the ends, for [`CellRuns::heading_range`].
    pub fn heading_runs(&self, lens: std::ops::RangeInclusive<usize>, from_m: f64, to_m: f64) -> CellRuns {
        let last = self.theta.len as i64 - 1;
        let sample = |i: i64| self.theta.value(i.clamp(0, last.max(0)) as usize);
        CellRuns::new(&sample, lens, from_m, to_m)
    }
}

impl CellRuns {
    /// Runs of `lens` values (`value(i)` for any index i) starting from one cell before
    /// `from_m`'s to one after `to_m`'s.
    fn new(value: &dyn Fn(i64) -> f64, lens: std::ops::RangeInclusive<usize>, from_m: f64, to_m: f64) -> CellRuns {
        let (first_len, last_len) = (*lens.start(), (*lens.end()).max(*lens.start()));
        let lo = (from_m * PER_M).floor() as i64 - 1;
        let hi = (to_m * PER_M).floor() as i64 + 1;
        let width = (hi - lo + 1).max(1) as usize;
        let mut rows = Vec::with_capacity((last_len - first_len + 1) * width);
        // Runs of first_len values, then each row from the one before and one more value.
        for c in 0..width as i64 {
            let start = lo + c;
            let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
            for i in start..start + first_len as i64 {
                let k = value(i);
                a = least(a, k);
                b = most(b, k);
            }
            rows.push([a, b]);
        }
        for len in first_len + 1..=last_len {
            let prev = (len - 1 - first_len) * width;
            for c in 0..width {
                let k = value(lo + c as i64 + len as i64 - 1);
                let p = rows[prev + c];
                rows.push([least(p[0], k), most(p[1], k)]);
            }
        }
        CellRuns { first_len, lens: last_len - first_len + 1, width, origin: -lo, rows }
    }

    /// [`CurvatureIndex::heading_range`] from runs of [`CurvatureIndex::heading_runs`]: the
    /// same samples, so the same values, as one load (`None` as for
    /// [`CellRuns::range`]).
    #[inline]
    pub fn heading_range(&self, from_m: f64, to_m: f64) -> Option<(f64, f64)> {
        // The index's samples from ⌊max(from, 0)/step⌋ − 1, held beyond the ends (which
        // the runs' values are).
        let (first, end) = heading_samples(most(from_m, 0.0), most(to_m, 0.0));
        self.cells(first, end)
    }

    /// [`CellRuns::heading_range`] of `[from_m, to_m]` and of the stretches `step`
    /// samples earlier, `2·step` earlier, …, `count` of them, as [`CellRuns::stepped`]
    /// gives them; `None` where the earliest starts before the route (the index holds the
    /// first sample there, which does not step) or a run was not built.
    #[inline]
    pub fn heading_stepped(&self, from_m: f64, to_m: f64, step: usize, count: usize) -> Option<&[[f64; 2]]> {
        if from_m - (step * (count - 1)) as f64 * TABLE_STEP_M < 0.0 {
            return None;
        }
        let (first, end) = heading_samples(from_m, to_m);
        self.stepped_cells(first, end, step, count)
    }

    /// The runs of cells `first..end` and of the `count − 1` runs before it `step` apart,
    /// from the earliest, if built.
    #[inline]
    fn stepped_cells(&self, first: i64, end: i64, step: usize, count: usize) -> Option<&[[f64; 2]]> {
        let len = ((end - first) as usize).wrapping_sub(self.first_len);
        let c = first + self.origin;
        let earliest = c - (step * (count - 1)) as i64;
        if len >= self.lens || earliest < 0 || c as usize >= self.width {
            return None;
        }
        Some(&self.rows[len * self.width..][earliest as usize..=c as usize])
    }

    /// The runs over arc positions `[from_m, to_m]` and those starting `step` cells
    /// earlier, `2·step` earlier, …, `count` of them: the least and greatest curvature of
    /// each, from the last (earliest) to the first, as a slice to step through backwards
    /// (`step` apart); `None` where [`CellRuns::range`] of the first or the last would be.
    #[inline]
    pub fn stepped(&self, from_m: f64, to_m: f64, step: usize, count: usize) -> Option<&[[f64; 2]]> {
        let (first, end) = curvature_cells(from_m, to_m);
        self.stepped_cells(first, end, step, count)
    }

    /// The run of values `first..end`, if built.
    #[inline]
    fn cells(&self, first: i64, end: i64) -> Option<(f64, f64)> {
        let len = (end - first) as usize;
        let c = (first + self.origin) as usize;
        if len.wrapping_sub(self.first_len) >= self.lens || c >= self.width {
            return None;
        }
        let p = self.rows[(len - self.first_len) * self.width + c];
        Some((p[0], p[1]))
    }
}

/// The cells `⌊from/step⌋..⌈to/step⌉` of arc positions `[from_m, to_m]` (those
/// [`CurvatureIndex::range`] reads), in integers, without calls to `floor` and `ceil` (and
/// before adding an origin, which would round 57.99… up to the next cell).
#[inline]
fn curvature_cells(from_m: f64, to_m: f64) -> (i64, i64) {
    let (u, v) = (from_m * PER_M, to_m * PER_M);
    let (t, s) = (u as i64, v as i64);
    (t - i64::from(u < t as f64), s + i64::from(v > s as f64))
}

/// The heading samples `⌊from/step⌋ − 1..⌈to/step⌉ + 2` of arc positions `[from_m, to_m]`
/// (≥ 0; those [`CurvatureIndex::heading_range`] reads).
#[inline]
fn heading_samples(from_m: f64, to_m: f64) -> (i64, i64) {
    let (u, v) = (from_m * PER_M, to_m * PER_M);
    let (t, s) = (u as i64, v as i64);
    (t - 1, s + i64::from(v > s as f64) + 2)
}

/// `(lo, hi)`, or (0, 0) where the range is empty (`lo > hi`: no cell was read).
fn range_or_zero(lo: f64, hi: f64) -> (f64, f64) {
    if lo > hi {
        (0.0, 0.0)
    } else {
        (lo, hi)
    }
}

/// The total extra yaw `C` (radians) of a primitive with these steps placed from `s_m`.
pub fn forced_yaw(table: &HeadingTable, s_m: f64, steps: impl Iterator<Item = (f64, f64)>) -> f64 {
    let mut s = s_m;
    let mut prev = table.at(s);
    let mut total = 0.0;
    for (forward_m, turn_rad) in steps {
        s += forward_m;
        let h = table.at(s);
        total += (h - prev - turn_rad).abs();
        prev = h;
    }
    total
}

/// [`forced_yaw`] for steps given as offsets from the first frame (`offsets_m[f]`, the
/// forward progress up to the end of step f) and the clip's turning per step: the
/// search's form, whose table reads do not wait on each other.
pub fn forced_yaw_at(table: &HeadingTable, s_m: f64, offsets_m: &[f64], turns_rad: &[f64]) -> f64 {
    let mut prev = table.at(s_m);
    let mut total = 0.0;
    for (&offset, &turn) in offsets_m.iter().zip(turns_rad) {
        let h = table.at(s_m + offset);
        total += (h - prev - turn).abs();
        prev = h;
    }
    total
}

/// `−lg P(MP_j | R, s)` for a forced yaw `c_rad` and scale `sigma_rad`.
pub fn fitness_cost(c_rad: f64, sigma_rad: f64) -> f64 {
    c_rad / (sigma_rad * std::f64::consts::LN_10)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_primitive_turning_like_the_route_costs_nothing() {
        let route = Route::parse("circle:radius=3").unwrap();
        let table = HeadingTable::new(&route);
        // Ten steps of 4 cm turning exactly 4 cm / 3 m each.
        let steps = [(0.04, 0.04 / 3.0); 10];
        assert!(forced_yaw(&table, 1.0, steps.iter().copied()) < 1e-3);
        // Walking straight on the circle needs the route's whole turning.
        let straight = [(0.04, 0.0); 10];
        let c = forced_yaw(&table, 1.0, straight.iter().copied());
        assert!((c - 0.4 / 3.0).abs() < 1e-3, "{c}");
        assert!((fitness_cost(c, 0.1) - c / (0.1 * std::f64::consts::LN_10)).abs() < 1e-12);
    }

    #[test]
    fn curvature_ranges() {
        let circle = HeadingTable::new(&Route::parse("circle:radius=2").unwrap());
        let (lo, hi) = circle.curvature_range(1.0, 3.0);
        assert!((lo - 0.5).abs() < 1e-6 && (hi - 0.5).abs() < 1e-6, "{lo} {hi}");
        // Reaching past the end adds the held heading (κ = 0).
        let (lo, _) = circle.curvature_range(12.0, 20.0);
        assert_eq!(lo, 0.0);
        let line = HeadingTable::new(&Route::parse("line:length=5").unwrap());
        assert_eq!(line.curvature_range(-1.0, 9.0), (0.0, 0.0));
        // The index answers as the scan does.
        let sine = HeadingTable::new(&Route::parse("sine:amplitude=1,wavelength=8,length=40").unwrap());
        let index = sine.curvature_index();
        for (a, b) in [(0.0, 0.3), (1.0, 1.01), (2.5, 9.75), (-0.5, 0.5), (39.0, 50.0), (3.3, 3.3), (0.0, 45.0)] {
            assert_eq!(index.range(a, b), sine.curvature_range(a, b), "{a}..{b}");
        }
    }

    #[test]
    fn one_curvature_where_the_range_is_a_point() {
        let line = HeadingTable::new(&Route::parse("line:length=5").unwrap());
        assert_eq!(line.curvature_index().one_curvature(-1.0, 9.0), Some(0.0));
        let circle = HeadingTable::new(&Route::parse("circle:radius=2").unwrap());
        let k = circle.curvature_index().one_curvature(1.0, 3.0).unwrap();
        assert!((k - 0.5).abs() < 1e-6, "{k}");
        // Past the end the heading is held: two curvatures.
        assert_eq!(circle.curvature_index().one_curvature(12.0, 20.0), None);
        let poly = HeadingTable::new(&Route::parse("polyline:0,0;0,10;10,10").unwrap());
        let index = poly.curvature_index();
        for (a, b) in [(0.0, 1.0), (2.0, 9.0), (9.0, 11.0), (9.9, 10.1), (12.0, 18.0), (18.0, 40.0)] {
            let (lo, hi) = index.range(a, b);
            match index.one_curvature(a, b) {
                Some(k) => assert!(hi - lo <= ONE_CURVATURE && (k - lo).abs() <= ONE_CURVATURE, "{a}..{b}"),
                None => assert!(hi - lo > ONE_CURVATURE, "{a}..{b}: {lo}..{hi}"),
            }
        }
        assert_eq!(index.one_curvature(2.0, 9.0), Some(0.0));
        assert_eq!(index.one_curvature(9.0, 11.0), None);
    }

    #[test]
    fn heading_is_held_beyond_the_ends() {
        let route = Route::parse("line:length=2").unwrap();
        let table = HeadingTable::new(&route);
        assert_eq!(table.at(-1.0), table.at(0.0));
        assert_eq!(table.at(5.0), table.at(2.0));
    }
}
