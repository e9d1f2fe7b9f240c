//! A second admissible heuristic, free of rounding: the least cost per metre of any long
//! walk through the graph.
//!
//! Give each edge v → w the cost `c(v, w) + F_w` (transition plus a lower bound on w's
//! fitness that holds anywhere on the route) and the length `advance(w)`. Let λ be the
//! least ratio cost / length over the graph's cycles, and x potentials with
//! `x(v) ≤ c(v, w) + F_w − λ·advance(w) + x(w)` on every edge. Summing along any sequence
//! v → u₁ → … → u_m that covers the remaining length r:
//!
//! `cost ≥ λ·Σ advance + x(v) − x(u_m) ≥ λ·r + x(v) − max x`,
//!
//! so `h(v, r) = max(0, λ·r + x(v) − max x)` never overestimates; [`crate::heuristic`]
//! uses λ and x to factor the distance out of its table. λ and x come from
//! Howard's policy iteration for the minimum cycle ratio (Cochet-Terrasson et al., 1998),
//! which converges in a few passes over the edges; the potentials are then checked edge
//! by edge, and if the check fails (it should not) the bound is switched off rather than
//! risk overestimating. Each round's improvement is one pass in which every vertex moves
//! to a successor reaching a cheaper cycle if it has one, and otherwise to a successor on
//! a cycle of its own ratio with a lower potential. The textbook rule changes potentials
//! only in rounds where no vertex can lower its ratio; doing both at once reaches the same
//! fixed point (no improvement of either kind) in fewer rounds, 63 → 41 on the
//! 100k-primitive tiled graph for a line, with the same λ and plans (docs/BENCHMARKS.md,
//! "Search at scale"). Its termination is not covered by the textbook proof: a round limit
//! switches the bound off, and the edge-by-edge check stays the guarantee. Unlike a table over distance levels it does not round
//! distances, which on long routes loses a little at every step.

use crate::view::PlanGraph;
use rayon::prelude::*;

/// Most policy-iteration rounds before giving up (the bound is then switched off).
const MAX_ROUNDS: usize = 200;
/// Vertices per parallel task of a policy-improvement pass.
const PARALLEL_VERTICES: usize = 4096;

/// What an improvement pass reads of a successor w, side by side: 32 bytes, aligned, so
/// that each read is one cache line (as a flag and four floats, 40 bytes, half the reads
/// spanned two). A vertex that cannot walk on forever has η = +∞, which no test takes.
#[derive(Clone, Copy, Default)]
#[repr(align(32))]
struct Facts {
    eta: f64,
    x: f64,
    /// w's fitness bound.
    fit: f64,
    /// w's advance, metres.
    len: f64,
}

/// The cost-per-metre bound: λ and the potentials x.
#[derive(Debug, Clone)]
pub struct RatioBound {
    /// Least cost per metre λ (0 when switched off).
    lambda: f64,
    /// x(v) per vertex.
    potential: Vec<f64>,
}

impl RatioBound {
    /// The bound with per-vertex fitness lower bounds `fit` (transition costs from `g`).
    pub fn new(g: &PlanGraph, fit: &[f32]) -> RatioBound {
        match howard(g, fit) {
            Some((lambda, potential)) if lambda > 0.0 => RatioBound { lambda, potential },
            _ => RatioBound { lambda: 0.0, potential: vec![0.0; g.len()] },
        }
    }

    /// The potentials x.
    pub fn potentials(&self) -> &[f64] {
        &self.potential
    }

    /// λ, cost per metre.
    pub fn per_metre(&self) -> f64 {
        self.lambda
    }
}

/// Edge cost and length of v → w.
fn edge(g: &PlanGraph, fit: &[f32], w: usize, c: f64) -> (f64, f64) {
    (c + fit[w] as f64, g.advance_m[w])
}

/// Howard's policy iteration on the vertices that can walk on forever; returns λ and
/// feasible potentials for every vertex (dead-end parts included), or `None`.
fn howard(g: &PlanGraph, fit: &[f32]) -> Option<(f64, Vec<f64>)> {
    let n = g.len();
    // The vertices with an infinite forward walk: repeatedly drop those without a
    // successor that is kept.
    let mut alive: Vec<bool> = (0..n).map(|v| g.moves_forward(v)).collect();
    loop {
        let mut changed = false;
        for v in 0..n {
            if alive[v] && !g.successors(v).any(|(w, _)| alive[w]) {
                alive[v] = false;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    if !alive.iter().any(|&a| a) {
        return None;
    }
    // Initial policy: each vertex's cheapest kept successor per metre, with its
    // transition cost (so that evaluating a policy never searches a row).
    let mut policy = vec![(usize::MAX, 0.0); n];
    for v in (0..n).filter(|&v| alive[v]) {
        let mut best = (f64::INFINITY, usize::MAX, 0.0);
        for (w, c) in g.successors(v).filter(|&(w, _)| alive[w]) {
            let (cost, len) = edge(g, fit, w, c);
            if cost / len < best.0 {
                best = (cost / len, w, c);
            }
        }
        policy[v] = (best.1, best.2);
    }
    let mut eta = vec![0.0; n];
    let mut x = vec![0.0; n];
    let eps = 1e-10;
    let mut converged = false;
    // One buffer for every round (a new one each round was 3.8 MB of fresh pages on the
    // 100k-primitive graph, zeroed by the kernel 25 to 40 times a plan).
    let mut facts = vec![Facts::default(); n];
    for _ in 0..MAX_ROUNDS {
        evaluate(g, fit, &alive, &policy, &mut eta, &mut x);
        // Improve each vertex's choice in one pass over its edges: to a successor that
        // reaches a cheaper cycle (η) if there is one, else to one on a cycle of its own
        // η with lower potential. Each vertex's choice depends only on η and x, so the
        // rows are scanned in parallel, over the successors' facts packed side by side
        // (one cache line per edge instead of four).
        facts.par_iter_mut().with_min_len(PARALLEL_VERTICES).enumerate().for_each(|(w, f)| {
            let eta = if alive[w] { eta[w] } else { f64::INFINITY };
            *f = Facts { eta, x: x[w], fit: fit[w] as f64, len: g.advance_m[w] };
        });
        let choose = |v: usize| -> Option<(usize, f64)> {
            let (eta_v, x_v) = (eta[v], x[v]);
            let mut by_ratio = (eta_v - eps, usize::MAX, 0.0);
            let mut by_potential = (x_v - eps * (1.0 + x_v.abs()), usize::MAX, 0.0);
            for (w, c) in g.successors(v) {
                let f = &facts[w];
                if f.eta < by_ratio.0 {
                    by_ratio = (f.eta, w, c);
                }
                if (f.eta - eta_v).abs() <= eps {
                    let value = (c + f.fit) - eta_v * f.len + f.x;
                    if value < by_potential.0 {
                        by_potential = (value, w, c);
                    }
                }
            }
            if by_ratio.1 != usize::MAX {
                Some((by_ratio.1, by_ratio.2))
            } else {
                (by_potential.1 != usize::MAX).then_some((by_potential.1, by_potential.2))
            }
        };
        let better: Vec<(usize, (usize, f64))> = (0..n)
            .into_par_iter()
            .with_min_len(PARALLEL_VERTICES)
            .filter(|&v| alive[v])
            .filter_map(|v| choose(v).map(|p| (v, p)))
            .collect();
        let changed = !better.is_empty();
        for (v, p) in better {
            policy[v] = p;
        }
        if !changed {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    // λ: the least cycle ratio; slightly lowered so rounding cannot make it too large.
    let lambda = (0..n).filter(|&v| alive[v]).map(|v| eta[v]).fold(f64::INFINITY, f64::min) * (1.0 - 1e-9);
    // Potentials for every vertex under λ: start from the policy's and relax to a fixed
    // point (vertices outside the walkable part form no cycles, so this ends).
    let start: Vec<f64> = (0..n).map(|v| if alive[v] { x[v] } else { 0.0 }).collect();
    relax(g, fit, lambda, start).map(|pot| (lambda, pot))
}

/// Lowers potentials until `x(v) ≤ c(v, w) + F_w − λ·advance(w) + x(w)` holds on every
/// edge between moving vertices; `None` if that does not settle (a cycle cheaper than λ
/// per metre, which policy iteration rules out).
fn relax(g: &PlanGraph, fit: &[f32], lambda: f64, mut pot: Vec<f64>) -> Option<Vec<f64>> {
    let n = g.len();
    for _ in 0..=n.min(1000) {
        let mut changed = false;
        for v in (0..n).filter(|&v| g.moves_forward(v)) {
            for (w, c) in g.successors(v).filter(|&(w, _)| g.moves_forward(w)) {
                let (cost, len) = edge(g, fit, w, c);
                let value = cost - lambda * len + pot[w];
                if value < pot[v] {
                    pot[v] = value;
                    changed = true;
                }
            }
        }
        if !changed {
            return Some(pot);
        }
    }
    None
}

/// Howard's value determination: for the policy graph (one successor per vertex), the
/// ratio η of the cycle each vertex reaches and potentials x along the way.
fn evaluate(g: &PlanGraph, fit: &[f32], alive: &[bool], policy: &[(usize, f64)], eta: &mut [f64], x: &mut [f64]) {
    let n = g.len();
    // 0: unvisited, 1: on the current walk, 2: done.
    let mut state = vec![0u8; n];
    let mut walk: Vec<usize> = Vec::new();
    let cost_of = |v: usize| {
        let (w, c) = policy[v];
        edge(g, fit, w, c)
    };
    for s in (0..n).filter(|&v| alive[v]) {
        if state[s] != 0 {
            continue;
        }
        walk.clear();
        let mut v = s;
        while state[v] == 0 {
            state[v] = 1;
            walk.push(v);
            v = policy[v].0;
        }
        if state[v] == 1 {
            // A new cycle, from v round to v.
            let at = walk.iter().position(|&u| u == v).unwrap_or(0);
            let (mut cost, mut len) = (0.0, 0.0);
            for &u in &walk[at..] {
                let (c, l) = cost_of(u);
                cost += c;
                len += l;
            }
            let ratio = cost / len;
            // x(v) = 0 on the cycle's entry; the others backwards from it.
            eta[v] = ratio;
            x[v] = 0.0;
            for &u in walk[at + 1..].iter().rev() {
                let (c, l) = cost_of(u);
                eta[u] = ratio;
                x[u] = c - ratio * l + x[policy[u].0];
            }
            for &u in &walk[at..] {
                state[u] = 2;
            }
            walk.truncate(at);
        }
        // The walk's remaining vertices lead into a finished part.
        for &u in walk.iter().rev() {
            let (c, l) = cost_of(u);
            let w = policy[u].0;
            eta[u] = eta[w];
            x[u] = c - eta[w] * l + x[w];
            state[u] = 2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A graph of `n` vertices, vertex v advancing `advance[v]` metres in one step, with
    /// the given edges (v, w, transition cost).
    fn graph(advance: &[f64], edges: &[(usize, usize, f64)]) -> PlanGraph {
        let steps: Vec<Vec<(f64, f64)>> = advance.iter().map(|&a| vec![(a, 0.0)]).collect();
        crate::testing::plan_graph(&steps, edges)
    }

    /// True if some cycle has cost − λ·length < 0 (Bellman-Ford from a virtual source).
    fn cheaper_cycle(g: &PlanGraph, fit: &[f32], lambda: f64) -> bool {
        let n = g.len();
        let mut d = vec![0.0f64; n];
        for _ in 0..=n {
            let mut changed = false;
            for v in 0..n {
                for (w, c) in g.successors(v) {
                    let (cost, len) = edge(g, fit, w, c);
                    if d[v] + cost - lambda * len < d[w] - 1e-12 {
                        d[w] = d[v] + cost - lambda * len;
                        changed = true;
                    }
                }
            }
            if !changed {
                return false;
            }
        }
        true
    }

    /// On random graphs Howard's λ is the least cycle ratio (no cycle is cheaper per metre
    /// than λ, one is within 1e-6 of it) and its potentials hold on every edge.
    #[test]
    fn howard_finds_the_least_cycle_ratio_with_feasible_potentials() {
        let mut uniform = crate::testing::uniform(0x9e37_79b9_7f4a_7c15u64);
        for case in 0..200 {
            let n = 2 + (uniform(0.0, 14.0) as usize);
            let advance: Vec<f64> = (0..n).map(|_| uniform(0.1, 1.5)).collect();
            let fit: Vec<f32> = (0..n).map(|_| uniform(0.0, 2.0) as f32).collect();
            // A chain through every vertex back to the start (so every vertex walks on
            // forever), plus random edges; some cost 0 like natural continuations.
            let mut edges: Vec<(usize, usize, f64)> = (0..n).map(|v| (v, (v + 1) % n, uniform(0.0, 3.0))).collect();
            for _ in 0..(uniform(0.0, 3.0 * n as f64) as usize) {
                let (v, w) = (uniform(0.0, n as f64) as usize, uniform(0.0, n as f64) as usize);
                let c = if uniform(0.0, 1.0) < 0.3 { 0.0 } else { uniform(0.0, 3.0) };
                if !edges.iter().any(|e| e.0 == v && e.1 == w) {
                    edges.push((v, w, c));
                }
            }
            let g = graph(&advance, &edges);
            let bound = RatioBound::new(&g, &fit);
            let lambda = bound.per_metre();
            assert!(lambda > 0.0, "case {case}: the bound is off");
            assert!(!cheaper_cycle(&g, &fit, lambda), "case {case}: a cycle is cheaper than λ = {lambda}");
            assert!(
                cheaper_cycle(&g, &fit, lambda * (1.0 + 1e-6) + 1e-9),
                "case {case}: λ = {lambda} is not the least"
            );
            let x = bound.potentials();
            for v in 0..n {
                for (w, c) in g.successors(v) {
                    let (cost, len) = edge(&g, &fit, w, c);
                    assert!(x[v] <= cost - lambda * len + x[w] + 1e-9, "case {case}: potentials fail on {v} -> {w}");
                }
            }
        }
    }
}
