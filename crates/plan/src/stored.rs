//! The parts of A*'s heuristic ([`crate::heuristic`]) that depend on the graph alone, which
//! `mps graph` stores with it: the straight-route table (λ, potentials and the first rows,
//! the same for every straight route) and the ladder of λ and potentials for curvature
//! ranges; and the checks that a stored part holds for the view a plan searches.

use crate::bounds::vertex_bounds;
use crate::fill::{fill, Levels};
use crate::fitness::{HeadingTable, ONE_CURVATURE, TABLE_STEP_M};
use crate::heuristic::{Floors, MIN_STEP_M, PER_METRE_MARGIN};
use crate::ratio::RatioBound;
use crate::view::PlanGraph;
use mps_model::formats::graph::{LadderMeta, RatioLadder, StraightMeta, StraightTable};
use std::sync::Arc;

/// The highest table level stored with a graph for straight routes ([`straight_table`]):
/// 10 m at [`MIN_STEP_M`]. A line up to that long reads its whole table; a longer one
/// computes only the levels beyond it.
pub const STRAIGHT_LEVELS: usize = 100;

/// The heuristic of every straight route at [`MIN_STEP_M`] on `g` (costs per metre, no
/// style or speed terms), for fitness scale `sigma_rad`: λ, the potentials and the table's
/// rows up to [`STRAIGHT_LEVELS`], which `mps graph` stores with the graph.
///
/// On a straight line the fitness bounds are every vertex's exact fitness on a line,
/// wherever it is placed, and the table's rows count distance back from the goal, so
/// λ, the potentials and each row are the same for every straight route: what
/// [`CostToGo::new`] computes for one is what it would read here. (For a line the bounds
/// of the route's own stretch and those valid past its end are the same, so the strict
/// build either succeeds with rows equal to the non-strict build's, or fails and the
/// non-strict build is used: the stored rows are the non-strict build's.) It is `None`
/// when no vertex moves forward.
pub fn straight_table(g: &PlanGraph, sigma_rad: f64) -> Option<StraightTable> {
    if !(0..g.len()).any(|v| g.moves_forward(v)) {
        return None;
    }
    let scale = 1.0 / (sigma_rad * std::f64::consts::LN_10);
    let bounds = vertex_bounds(g, (0.0, 0.0), scale);
    let ratio = RatioBound::new(g, &bounds);
    let (lambda, x) = (ratio.per_metre(), ratio.potentials().to_vec());
    let levels = Levels { step_m: MIN_STEP_M, levels: STRAIGHT_LEVELS };
    let table = fill(g, &|_| Floors { row: &bounds, slot: None }, levels, lambda, &x, None, false)?;
    let meta = StraightMeta {
        code: mps_model::build::code_id(),
        fitness_scale_rad: sigma_rad,
        per_metre: g.basis == crate::view::CostBasis::PerMetre,
        step_m: MIN_STEP_M,
        levels: STRAIGHT_LEVELS as u32,
        lambda,
    };
    Some(StraightTable { meta, potential: x, table })
}

/// The curvature bounds K of [`ratio_ladder`]'s rungs, per metre: a route whose curvature
/// (and the straight continuation beyond its ends) stays within `[−K, K]` may use the
/// rung's λ and potentials. The last is any curvature a route of fillets and samples has.
pub const LADDER_KAPPAS: [f64; 10] = [0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 1000.0];

/// λ and the potentials on `g` for every curvature range `[−K, K]` of [`LADDER_KAPPAS`]
/// (costs per metre, no style or speed terms), for fitness scale `sigma_rad`, which `mps
/// graph` stores with the graph: with the fitness bounds of such a range (each vertex's
/// least forced yaw for any curvature in it) they depend on the graph alone. A route
/// whose curvature varies reads the least rung covering its range instead of running
/// policy iteration ([`CostToGo::new`]). `None` when no vertex moves forward.
pub fn ratio_ladder(g: &PlanGraph, sigma_rad: f64) -> Option<RatioLadder> {
    if !(0..g.len()).any(|v| g.moves_forward(v)) {
        return None;
    }
    let scale = 1.0 / (sigma_rad * std::f64::consts::LN_10);
    let rungs: Vec<(f64, Vec<f64>)> = LADDER_KAPPAS
        .iter()
        .map(|&k| {
            let ratio = RatioBound::new(g, &vertex_bounds(g, (-k, k), scale));
            (ratio.per_metre(), ratio.potentials().to_vec())
        })
        .collect();
    let meta = LadderMeta {
        code: mps_model::build::code_id(),
        fitness_scale_rad: sigma_rad,
        per_metre: g.basis == crate::view::CostBasis::PerMetre,
        kappas: LADDER_KAPPAS.to_vec(),
        lambdas: rungs.iter().map(|r| r.0).collect(),
    };
    Some(RatioLadder { meta, potentials: rungs.into_iter().map(|r| r.1).collect() })
}

/// Whether a stored table of these parameters holds for this view: made by this code, for
/// this σ, on a view of its cost basis without style filters or control floors (which
/// change the bounds).
pub(crate) fn holds(g: &PlanGraph, code: &str, fitness_scale_rad: f64, per_metre: bool, sigma_rad: f64) -> bool {
    per_metre == (g.basis == crate::view::CostBasis::PerMetre)
        && g.allowed.iter().all(|&a| a)
        && g.step_floor.iter().all(|&f| f == 0.0)
        && fitness_scale_rad == sigma_rad
        && code == mps_model::build::code_id()
}

/// The stored rung for a route whose curvature, and the straight continuation beyond its
/// ends, lies in `kappa` (widened by [`PER_METRE_MARGIN`] for the cells' rounding): λ and
/// the potentials of the least rung covering it, if the ladder holds for this view.
pub(crate) fn ladder_rung(g: &PlanGraph, sigma_rad: f64, kappa: (f64, f64)) -> Option<(f64, &[f64])> {
    let l = g.ladder.as_ref()?;
    let m = &l.meta;
    if !holds(g, &m.code, m.fitness_scale_rad, m.per_metre, sigma_rad) {
        return None;
    }
    let reach = kappa.0.abs().max(kappa.1.abs()) + PER_METRE_MARGIN;
    let i = m.kappas.iter().position(|&k| k >= reach)?;
    let x = l.potentials.get(i).filter(|x| x.len() == g.len())?;
    Some((*m.lambdas.get(i)?, x))
}

/// The graph's stored straight-route table if it holds for this view and these knobs:
/// made by this code, for this σ and step, on a view of its cost basis without style
/// filters or control floors (which change the bounds).
pub(crate) fn stored(g: &PlanGraph, sigma_rad: f64, step_m: f64) -> Option<&Arc<StraightTable>> {
    let t = g.straight.as_ref()?;
    let m = &t.meta;
    let same = holds(g, &m.code, m.fitness_scale_rad, m.per_metre, sigma_rad) && m.step_m == step_m;
    (same && t.potential.len() == g.len() && t.rows() > 0).then_some(t)
}

/// The highest table level a straight route needs if `table` (of a route `length_m`
/// long) is straight, with its goal `goal_m` along it: what a reader loads of the stored
/// table ([`StraightRows`]); `None` on any other route.
///
/// [`StraightRows`]: mps_model::formats::graph::StraightRows
pub fn straight_levels(table: &HeadingTable, length_m: f64, goal_m: f64) -> Option<usize> {
    let kappa = table.curvature_index().range(-TABLE_STEP_M, length_m + TABLE_STEP_M);
    (kappa.0.abs() <= ONE_CURVATURE && kappa.1.abs() <= ONE_CURVATURE)
        .then(|| (goal_m.max(0.0) / MIN_STEP_M).ceil() as usize)
}
