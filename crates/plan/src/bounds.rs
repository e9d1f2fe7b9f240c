//! Lower bounds on a primitive's fitness cost wherever on a stretch of the route it may
//! be placed: the bounds the heuristic ([`crate::heuristic`]) adds to every edge, per
//! vertex for one curvature range (a line, a circle, the whole route) or per shape (a
//! vertex, or a class of near-alike vertices: [`crate::shapes`]) and table level for a
//! start within the level's window.
//!
//! A frame of w with forward step `d_f` and own turning `Δh_f` is forced through
//! `|Δθ_route − Δh_f|`, and the route turns on that step by `d_f·κ` for a curvature κ in
//! the range of the route's curvature over the stretch the frame can cover (the heading
//! table is piecewise linear, so this holds exactly for it); near a corner the route's
//! headings bound a run of frames together ([`least_forced_yaw_quick`]). A shape's frames
//! are intervals over its members (step, turning, where the frame starts and ends), and
//! each bound is taken over the whole interval, so it holds for every member.

use crate::fitness::TABLE_STEP_M;
use crate::fitness::{least, most, CellRuns, CurvatureIndex};
use crate::shapes::Shapes;
use crate::simd::with_avx2;
use crate::view::PlanGraph;

/// The least and greatest prefix sums of a vertex's forward steps (how far behind and
/// ahead of its start position its frames can be).
pub(crate) fn vertex_reach(g: &PlanGraph, v: usize) -> (f64, f64) {
    let (mut lo, mut hi, mut s) = (0.0f64, 0.0f64, 0.0);
    for (d, _) in g.steps(v) {
        s += d;
        lo = lo.min(s);
        hi = hi.max(s);
    }
    (lo, hi)
}

/// [`vertex_reach`]'s extremes over all vertices.
pub(crate) fn reach_extent(g: &PlanGraph) -> (f64, f64) {
    (0..g.len()).map(|v| vertex_reach(g, v)).fold((0.0, 0.0), |(lo, hi), (a, b)| (lo.min(a), hi.max(b)))
}

/// `Σ_f dist(Δh_f, d_f·[κ_lo, κ_hi])`: the least forced yaw of vertex v on any route whose
/// curvature stays in `[κ_lo, κ_hi]`.
pub(crate) fn least_forced_yaw(g: &PlanGraph, v: usize, kappa: (f64, f64)) -> f64 {
    g.steps(v).map(|(d, turn)| outside(turn, d * kappa.0, d * kappa.1)).sum()
}

/// [`least_forced_yaw`] for shape c: at most each member's.
pub(crate) fn shape_forced_yaw(s: &Shapes, c: usize, kappa: (f64, f64)) -> f64 {
    s.frames(c).map(|i| apart(s.turn[i], turning(s.d[i], kappa.0, kappa.1))).sum()
}

/// The route's turning `d·κ` on a frame for a forward step in `d` and κ in `[k0, k1]`: the
/// least and greatest of the products (for a single vertex, `d` one value, the ordered
/// interval of `d·k0` and `d·k1`).
#[inline(always)]
fn turning(d: [f64; 2], k0: f64, k1: f64) -> (f64, f64) {
    let (a, b, e, f) = (d[0] * k0, d[0] * k1, d[1] * k0, d[1] * k1);
    (least(least(a, b), least(e, f)), most(most(a, b), most(e, f)))
}

/// How far the interval `x` lies from `[lo, hi]` (0 where they meet; for one value, as
/// [`outside`]).
#[inline(always)]
fn apart(x: [f64; 2], (lo, hi): (f64, f64)) -> f64 {
    most(lo - x[1], 0.0) + most(x[0] - hi, 0.0)
}

/// An open run of wide frames: where it starts (least, greatest), Σ own turning (least,
/// greatest), Σ of the frames' route turning intervals (lo, hi), Σ of the frames' own
/// bounds.
type WideRun = ([f64; 2], [f64; 2], f64, f64, f64);

/// A new run from a frame starting at `at` and one wide frame's terms added to it.
#[inline(always)]
fn extend(run: &mut Option<WideRun>, at: [f64; 2], turn: [f64; 2], (i_lo, i_hi): (f64, f64), own: f64) {
    let r = run.get_or_insert((at, [0.0, 0.0], 0.0, 0.0, 0.0));
    (r.1, r.2, r.3, r.4) = ([r.1[0] + turn[0], r.1[1] + turn[1]], r.2 + i_lo, r.3 + i_hi, r.4 + own);
}

/// A closed run's bound, the route turning `t` between its ends: the greater of its frames'
/// own bounds and the distance of its total own turning from its total route turning.
#[inline(always)]
fn run_bound((_, turn, sum_lo, sum_hi, each): WideRun, (t_lo, t_hi): (f64, f64)) -> f64 {
    let (r_lo, r_hi) = (sum_lo.max(t_lo), sum_hi.min(t_hi));
    if r_lo <= r_hi {
        apart(turn, (r_lo, r_hi)).max(each)
    } else {
        each
    }
}

/// Widest interval of a frame's route turning (radians) that the curvature bound alone
/// gives before [`least_forced_yaw_quick`] consults the headings (a corner in its stretch).
pub(crate) const WIDE_TURN_RAD: f64 = 0.01;

/// The route's turning between positions `s + from` and `s + to` for any start `s` in
/// `window` and positions within the intervals `from` and `to`: between the least and
/// greatest difference of the headings there.
fn turn_between(
    curvature: &CurvatureIndex,
    headings: Option<&CellRuns>,
    window: (f64, f64),
    from: [f64; 2],
    to: [f64; 2],
) -> (f64, f64) {
    let range =
        |a: f64, b: f64| headings.and_then(|h| h.heading_range(a, b)).unwrap_or_else(|| curvature.heading_range(a, b));
    let (a_lo, a_hi) = range(window.0 + from[0], window.1 + from[1]);
    let (b_lo, b_hi) = range(window.0 + to[0], window.1 + to[1]);
    (b_lo - a_hi, b_hi - a_lo)
}

/// [`least_forced_yaw_quick`] with every range from the index (the reference the quick
/// ranges are tested against).
#[cfg(test)]
fn least_forced_yaw_in(s: &Shapes, curvature: &CurvatureIndex, c: usize, window: (f64, f64)) -> f64 {
    least_forced_yaw_quick(s, curvature, None, c, window)
}

/// The least forced yaw of shape c (of each of its members) whose first frame starts
/// anywhere in `window`.
///
/// Frame f's route turning `Δθ_f` lies in `d_f·[κ_lo, κ_hi]` over the stretch it can
/// cover, and also within the heading differences between where it can start and end
/// ([`turn_between`]); its forced yaw is at least the distance of its own turning from
/// that interval. Near a corner the curvature range is useless (a polyline's corner is a
/// cell of huge curvature) and, the corner's cell being uncertain within the window,
/// each of the frames that may hold it can be spared it, but not all of them: for a run
/// of such frames `Σ_f |Δθ_f − Δh_f| ≥ |Σ_f Δθ_f − Σ_f Δh_f|`, and the run's total
/// route turning is bounded by the heading differences between its ends. A run's bound
/// is the greater of the two.
///
/// With `quick` each frame's curvature range, and near a corner the heading ranges, are
/// read from [`CellRuns`] (the same cells or samples, so the same values, as the index's
/// queries, as one load) where they hold the stretch's length; [`least_forced_yaw_runs`]
/// is the loop for the shapes without a wide frame.
pub(crate) fn least_forced_yaw_quick(
    s: &Shapes,
    curvature: &CurvatureIndex,
    quick: Option<(&CellRuns, &CellRuns)>,
    c: usize,
    window: (f64, f64),
) -> f64 {
    let (lo, hi) = window;
    let mut yaw = 0.0;
    let mut run: Option<WideRun> = None;
    let between = |from: [f64; 2], to: [f64; 2]| turn_between(curvature, quick.map(|q| q.1), window, from, to);
    for i in s.frames(c) {
        let (at, next, turn) = (s.at[i], s.next[i], s.turn[i]);
        let (a, b) = s.stretch(i);
        let (from, to) = (lo + a - TABLE_STEP_M, hi + b + TABLE_STEP_M);
        let kappa = quick.and_then(|(runs, _)| runs.range(from, to)).unwrap_or_else(|| curvature.range(from, to));
        let (mut i_lo, mut i_hi) = turning(s.d[i], kappa.0, kappa.1);
        if i_hi - i_lo > WIDE_TURN_RAD {
            let (t_lo, t_hi) = between(at, next);
            if i_lo.max(t_lo) <= i_hi.min(t_hi) {
                (i_lo, i_hi) = (i_lo.max(t_lo), i_hi.min(t_hi));
            }
            extend(&mut run, at, turn, (i_lo, i_hi), apart(turn, (i_lo, i_hi)));
        } else {
            if let Some(r) = run.take() {
                yaw += run_bound(r, between(r.0, at));
            }
            yaw += apart(turn, (i_lo, i_hi));
        }
    }
    if let Some(r) = run.take() {
        let end = s.frames(c).last().map_or([0.0, 0.0], |i| s.next[i]);
        yaw += run_bound(r, between(r.0, end));
    }
    yaw
}

/// Fewest heading samples a quick heading range covers (a window straddling the route's
/// start).
pub(crate) const HEADING_RUNS_FROM: usize = 2;

/// Most heading samples a quick heading range over a window of `window_m` covers: the
/// index reads one sample more either side than the window's, and one more for rounding.
pub(crate) fn heading_lens(window_m: f64) -> usize {
    (window_m / TABLE_STEP_M).ceil() as usize + 5
}

/// [`least_forced_yaw_quick`] where no frame is wide (most shapes away from corners) and
/// every frame's range is one load, as a tight loop: `None` where either fails.
pub(crate) fn least_forced_yaw_runs(s: &Shapes, runs: &CellRuns, c: usize, window: (f64, f64)) -> Option<f64> {
    let (lo, hi) = window;
    let mut yaw = 0.0;
    for i in s.frames(c) {
        let (a, b) = s.stretch(i);
        let (k_lo, k_hi) = runs.range(lo + a - TABLE_STEP_M, hi + b + TABLE_STEP_M)?;
        let (i_lo, i_hi) = turning(s.d[i], k_lo, k_hi);
        if i_hi - i_lo > WIDE_TURN_RAD {
            return None;
        }
        yaw += apart(s.turn[i], (i_lo, i_hi));
    }
    Some(yaw)
}

with_avx2! {
    /// [`least_forced_yaw_runs`] of shape `c` for `L` windows `step` cells apart: window l
    /// is `(lo − l·step·TS, hi − l·step·TS)` (a group of the table's levels, whose windows
    /// step back by Δ, a whole number of cells). Each window's bound, or `None` where the
    /// tight loop has none (a wide frame, or a run not built: then for all the windows).
    ///
    /// A frame's cells for window l are its cells for window 0 moved back l·step cells, so
    /// only window 0's are computed and the windows are the inner loop, which the compiler
    /// turns into vector code. The cells are those of [`least_forced_yaw_runs`] for each
    /// window but where its start falls within rounding of a cell boundary; both cover the
    /// frame's stretch widened by a cell either side, so either bound holds.
    pub(crate) fn least_forced_yaw_stepped<const L: usize>(
        s: &Shapes,
        runs: &CellRuns,
        c: usize,
        window: (f64, f64),
        step: usize,
    ) -> [Option<f64>; L] = stepped;
}

#[inline(always)]
fn stepped<const L: usize>(
    s: &Shapes,
    runs: &CellRuns,
    c: usize,
    (lo, hi): (f64, f64),
    step: usize,
) -> [Option<f64>; L] {
    // Each window's sum and its widest frame interval.
    let (mut yaw, mut widest) = ([0.0f64; L], [0.0f64; L]);
    for i in s.frames(c) {
        let (a, b) = s.stretch(i);
        let Some(cells) = runs.stepped(lo + a - TABLE_STEP_M, hi + b + TABLE_STEP_M, step, L) else {
            return [None; L];
        };
        let (d, turn) = (s.d[i], s.turn[i]);
        // The windows' ranges gathered (window l's run is `step·l` cells before the last),
        // then the arithmetic on whole arrays.
        let last = cells.len() - 1;
        let (mut k0, mut k1) = ([0.0f64; L], [0.0f64; L]);
        for l in 0..L {
            let p = cells[last - l * step];
            (k0[l], k1[l]) = (p[0], p[1]);
        }
        for l in 0..L {
            let (i_lo, i_hi) = turning(d, k0[l], k1[l]);
            widest[l] = most(widest[l], i_hi - i_lo);
            yaw[l] += apart(turn, (i_lo, i_hi));
        }
    }
    std::array::from_fn(|l| (widest[l] <= WIDE_TURN_RAD).then_some(yaw[l]))
}

/// The heading ranges at both ends of a stretch for a group of windows
/// ([`CellRuns::heading_stepped`]).
type Ranges<'a> = (&'a [[f64; 2]], &'a [[f64; 2]]);

/// [`least_forced_yaw_quick`] (with the quick ranges) of shape `c` for `L` windows `step`
/// cells apart, as [`least_forced_yaw_stepped`] takes them: for the shapes with a wide
/// frame (near a corner), each frame's curvature range and, where a window finds it wide,
/// its heading ranges read once for all the windows. Each window's arithmetic is the quick
/// bound's, in its order; the cells are the same but where a window's end falls within
/// rounding of a cell boundary (both hold). `None` where a run of the quick ranges was not
/// built for all the windows, or the earliest heading range starts before the route (the
/// caller then takes each window's quick bound).
pub(crate) fn least_forced_yaw_quick_stepped<const L: usize>(
    s: &Shapes,
    runs: &CellRuns,
    headings: &CellRuns,
    c: usize,
    (lo, hi): (f64, f64),
    step: usize,
) -> Option<[f64; L]> {
    // Window l's heading ranges of `[lo + from, hi + from]` and `[lo + to, hi + to]`, for
    // the first `count` windows, from the last: the route's turning between (as
    // `turn_between`).
    let between = |from: [f64; 2], to: [f64; 2], count: usize| -> Option<Ranges> {
        Some((
            headings.heading_stepped(lo + from[0], hi + from[1], step, count)?,
            headings.heading_stepped(lo + to[0], hi + to[1], step, count)?,
        ))
    };
    let turn_at = |(a, b): Ranges, l: usize| -> (f64, f64) {
        let (a, b) = (a[a.len() - 1 - l * step], b[b.len() - 1 - l * step]);
        (b[0] - a[1], b[1] - a[0])
    };
    let mut yaw = [0.0f64; L];
    // Each window's open run of wide frames, as in the quick bound.
    let mut run: [Option<WideRun>; L] = [None; L];
    let close = |r: WideRun, end: [f64; 2], l: usize| -> Option<f64> {
        Some(run_bound(r, turn_at(between(r.0, end, l + 1)?, l)))
    };
    for i in s.frames(c) {
        let (at, next, turn) = (s.at[i], s.next[i], s.turn[i]);
        let (a, b) = s.stretch(i);
        let cells = runs.stepped(lo + a - TABLE_STEP_M, hi + b + TABLE_STEP_M, step, L)?;
        let last = cells.len() - 1;
        let mut frame_turn = None;
        for l in 0..L {
            let p = cells[last - l * step];
            let (mut i_lo, mut i_hi) = turning(s.d[i], p[0], p[1]);
            if i_hi - i_lo > WIDE_TURN_RAD {
                let ranges = match frame_turn {
                    Some(r) => r,
                    None => *frame_turn.insert(between(at, next, L)?),
                };
                let (t_lo, t_hi) = turn_at(ranges, l);
                if i_lo.max(t_lo) <= i_hi.min(t_hi) {
                    (i_lo, i_hi) = (i_lo.max(t_lo), i_hi.min(t_hi));
                }
                extend(&mut run[l], at, turn, (i_lo, i_hi), apart(turn, (i_lo, i_hi)));
            } else {
                if let Some(r) = run[l].take() {
                    yaw[l] += close(r, at, l)?;
                }
                yaw[l] += apart(turn, (i_lo, i_hi));
            }
        }
    }
    let end = s.frames(c).last().map_or([0.0, 0.0], |i| s.next[i]);
    for l in 0..L {
        if let Some(r) = run[l].take() {
            yaw[l] += close(r, end, l)?;
        }
    }
    Some(yaw)
}

/// How far `x` lies outside the interval spanned by `a` and `b` (without branches: at
/// most one of the two terms is not 0).
#[inline]
fn outside(x: f64, a: f64, b: f64) -> f64 {
    let (lo, hi) = (least(a, b), most(a, b));
    most(lo - x, 0.0) + most(x - hi, 0.0)
}

/// Per-vertex fitness bounds for one curvature range, plus each vertex's control floor (0
/// for vertices that do not move forward).
pub(crate) fn vertex_bounds(g: &PlanGraph, kappa: (f64, f64), scale: f64) -> Vec<f32> {
    (0..g.len())
        .map(
            |v| if g.moves_forward(v) { (least_forced_yaw(g, v, kappa) * scale + g.step_floor[v]) as f32 } else { 0.0 },
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fitness::{forced_yaw, HeadingTable};
    use mps_model::route::Route;

    /// A graph of `vertices` (each its steps (forward m, turn rad)) and no edges: enough
    /// for the fitness bounds, which read only the steps.
    fn steps_graph(vertices: &[Vec<(f64, f64)>]) -> PlanGraph {
        crate::testing::plan_graph(vertices, &[])
    }

    /// The corner-aware bound never exceeds the forced yaw of any placement in its window,
    /// on routes with fillets, corners that turn back, smooth curvature and none; with the
    /// quick per-frame ranges, and in the tight loop, it is the same bound. Shapes of one
    /// vertex each, and classes of near-copies (each of 40 vertices with two copies whose
    /// steps differ by up to 0.2 mm and 0.2 mrad): a class's bound holds for every member.
    #[test]
    fn the_windowed_forced_yaw_bound_holds_for_every_start_in_the_window() {
        let mut uniform = crate::testing::uniform(0x2545_f491_4f6c_dd1du64);
        let mut vertices: Vec<Vec<(f64, f64)>> = (0..40)
            .map(|i| {
                let frames = 2 + i % 14;
                let rate = uniform(-1.5, 1.5);
                (0..frames)
                    .map(|_| {
                        let d = uniform(-0.01, 0.07);
                        (d, d * rate + uniform(-0.03, 0.03))
                    })
                    .collect()
            })
            .collect();
        let alone = steps_graph(&vertices);
        for i in 0..40 {
            for _ in 0..2 {
                let copy =
                    vertices[i].iter().map(|&(d, t)| (d + uniform(-2e-4, 2e-4), t + uniform(-2e-4, 2e-4))).collect();
                vertices.push(copy);
            }
        }
        let copies = steps_graph(&vertices);
        let routes = [
            "polyline:0,0;2,3;0,6;2,9;0,12",
            "polyline:0,0;0,1;0.2,1.1;0.1,1.3;0.3,1.4;0.2,1.6;0,0",
            "sine:amplitude=1,wavelength=3,length=6",
            "circle:radius=1.5",
            "line:length=3",
        ];
        let (mut tight, mut loops, mut stepped, mut quick_stepped) = (0usize, 0usize, 0usize, 0usize);
        let mut shared = 0usize;
        for (g, merge) in [(&alone, false), (&copies, true)] {
            let s = Shapes::new(g, merge);
            for c in 0..s.len() {
                shared += usize::from(s.members(c).len() > 1);
            }
            for spec in routes {
                let route = Route::parse(spec).unwrap();
                let table = HeadingTable::new(&route);
                let index = table.curvature_index();
                let length = route.length_m();
                let lens = s.lens(0.1);
                let runs = index.runs(lens.0..=lens.1, -0.15 - 1.0, length + 0.2 + 1.5);
                let headings =
                    index.heading_runs(HEADING_RUNS_FROM..=heading_lens(0.1), -0.15 - 1.0, length + 0.2 + 1.5);
                // The least forced yaw of any member of shape c placed from `start` to
                // `start` + 0.1.
                let least_from = |c: usize, start: f64| {
                    let placed =
                        |w: u32, i: usize| forced_yaw(&table, start + 0.1 * i as f64 / 20.0, g.steps(w as usize));
                    let each = s.members(c).iter().flat_map(|&w| (0..=20).map(move |i| placed(w, i)));
                    each.fold(f64::INFINITY, f64::min)
                };
                let mut lo = -0.15;
                while lo < length + 0.1 {
                    let window = (lo, lo + 0.1);
                    for c in 0..s.len() {
                        let bound = least_forced_yaw_in(&s, index, c, window);
                        // The quick ranges are the index's: the same bound to the bit.
                        let quick = least_forced_yaw_quick(&s, index, Some((&runs, &headings)), c, window);
                        assert_eq!(quick.to_bits(), bound.to_bits(), "{spec}: shape {c} from {lo:.3}");
                        let fast = least_forced_yaw_runs(&s, &runs, c, window);
                        if let Some(fast) = fast {
                            assert_eq!(fast.to_bits(), bound.to_bits(), "{spec}: shape {c} from {lo:.3}");
                            loops += 1;
                        }
                        // This window and the three 0.1 m before it at once: each holds, and
                        // is the same bound where the windows' ends do not fall within
                        // rounding of a cell boundary (their cells are then the same), or
                        // none for all four.
                        let many: [Option<f64>; 4] = least_forced_yaw_stepped(&s, &runs, c, window, 10);
                        let each: Vec<Option<f64>> = (0..4)
                            .map(|l| {
                                least_forced_yaw_runs(&s, &runs, c, (lo - 0.1 * l as f64, lo + 0.1 - 0.1 * l as f64))
                            })
                            .collect();
                        let on_boundary = ((lo * 100.0).round() - lo * 100.0).abs() < 1e-6;
                        for (l, (m, e)) in many.iter().zip(&each).enumerate() {
                            let Some(m) = m else { continue };
                            let start = lo - 0.1 * l as f64;
                            let least = least_from(c, start);
                            assert!(*m <= least + 1e-9, "{spec}: shape {c} from {start:.3}: stepped {m} > {least}");
                            if !on_boundary {
                                assert_eq!(Some(m.to_bits()), e.map(f64::to_bits), "{spec}: shape {c} from {start:.3}");
                                stepped += 1;
                            }
                        }
                        assert!(many.iter().any(Option::is_some) || !each.iter().all(Option::is_some));
                        // And the quick bound for the four windows at once: the same where no
                        // window end falls on a cell boundary.
                        if let Some(group) = least_forced_yaw_quick_stepped::<4>(&s, &runs, &headings, c, window, 10) {
                            for (l, q) in group.iter().enumerate() {
                                let start = lo - 0.1 * l as f64;
                                let one = least_forced_yaw_quick(
                                    &s,
                                    index,
                                    Some((&runs, &headings)),
                                    c,
                                    (start, start + 0.1),
                                );
                                if !on_boundary {
                                    assert_eq!(q.to_bits(), one.to_bits(), "{spec}: shape {c} from {start:.3}: quick");
                                    quick_stepped += 1;
                                }
                                let least = least_from(c, start);
                                assert!(*q <= least + 1e-9, "{spec}: shape {c} from {start:.3}: quick {q} > {least}");
                            }
                        }
                        let least = least_from(c, lo);
                        assert!(bound <= least + 1e-9, "{spec}: shape {c} from {lo:.3}: bound {bound} > {least}");
                        tight += usize::from(bound > 0.5 * least && least > 0.05);
                    }
                    lo += 0.037;
                }
            }
        }
        // Not vacuous; the tight loop takes most shapes; and the copies form classes.
        assert!(tight > 200, "{tight}");
        assert!(loops > 2000, "{loops}");
        assert!(stepped > 2000, "{stepped}");
        assert!(quick_stepped > 2000, "{quick_stepped}");
        assert!(shared >= 20, "{shared} classes");
    }
}
