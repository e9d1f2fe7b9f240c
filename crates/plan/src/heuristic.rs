//! A*'s heuristic: a table of the least transition cost needed to advance a given
//! distance from each vertex.
//!
//! `H[v][k]` is a lower bound on the transition cost of any sequence that starts right
//! after vertex v and advances at least `k·Δ` metres. It is computed by a backward dynamic
//! programme over k: `H[v][0] = 0` and
//!
//! `H[v][k] = min over edges v → w of cost(v, w) + H[w][⌊(k·Δ − advance(w)) / Δ⌋]`
//!
//! (an index ≤ 0 meaning 0). Rounding the remaining distance *down* only lowers the bound,
//! and fitness costs (≥ 0) are left out, so `h(v, s) = H[v][⌊(L − tol − s)/Δ⌋]` never
//! overestimates the true cost to go: A* with it stays optimal. Vertices that do not move
//! forward are left out, as in the searches. The table has `vertices × (K + 1)` entries with
//! `Δ = max(MIN_STEP_M, reach / MAX_LEVELS)`; building it costs `edges × K` steps.

use crate::motion::PlanGraph;

/// Finest distance step of the table, metres.
pub const MIN_STEP_M: f64 = 0.25;
/// Most distance levels of the table.
pub const MAX_LEVELS: usize = 256;

/// The cost-to-go table.
#[derive(Debug, Clone)]
pub struct CostToGo {
    step_m: f64,
    levels: usize,
    table: Vec<f32>,
}

impl CostToGo {
    /// The table for advancing up to `reach_m` metres.
    pub fn new(g: &PlanGraph, reach_m: f64) -> CostToGo {
        let n = g.len();
        let reach = reach_m.max(0.0);
        let step_m = (reach / MAX_LEVELS as f64).max(MIN_STEP_M);
        let levels = (reach / step_m).ceil() as usize;
        let mut table = vec![0.0f32; n * (levels + 1)];
        // Per edge, how many whole levels its target's advance is worth (rounded up, so the
        // remaining requirement is rounded down).
        for k in 1..=levels {
            for v in 0..n {
                let mut best = f32::INFINITY;
                for (w, c) in g.successors(v) {
                    if !g.moves_forward(w) {
                        continue;
                    }
                    let covered = (g.advance_m[w] / step_m).ceil() as usize;
                    let rest = k.saturating_sub(covered);
                    let h = c as f32 + table[w * (levels + 1) + rest];
                    if h < best {
                        best = h;
                    }
                }
                table[v * (levels + 1) + k] = best;
            }
        }
        CostToGo { step_m, levels, table }
    }

    /// The lower bound on the cost of advancing `remaining_m` metres after vertex `v`.
    pub fn at(&self, v: usize, remaining_m: f64) -> f64 {
        if remaining_m <= 0.0 {
            return 0.0;
        }
        let k = ((remaining_m / self.step_m).floor() as usize).min(self.levels);
        self.table[v * (self.levels + 1) + k] as f64
    }
}
