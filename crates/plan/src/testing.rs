//! What the unit tests share.

use crate::view::PlanGraph;

/// A small deterministic generator (xorshift64, no extra dependency): uniform numbers in
/// `[lo, hi)` from `seed`.
pub fn uniform(mut seed: u64) -> impl FnMut(f64, f64) -> f64 {
    move |lo, hi| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A planner's graph of `vertices` (each its steps, (forward m, turn rad)) and `edges`
/// (v, w, transition cost), every vertex allowed.
pub fn plan_graph(vertices: &[Vec<(f64, f64)>], edges: &[(usize, usize, f64)]) -> PlanGraph {
    let mut step_start = vec![0u32];
    let (mut forward_m, mut turn_rad, mut offset_m, mut advance_m) = (vec![], vec![], vec![], vec![]);
    for steps in vertices {
        let mut at = 0.0;
        for &(d, t) in steps {
            at += d;
            forward_m.push(d);
            turn_rad.push(t);
            offset_m.push(at);
        }
        advance_m.push(at);
        step_start.push(forward_m.len() as u32);
    }
    let n = vertices.len();
    let mut sorted = edges.to_vec();
    sorted.sort_by_key(|e| (e.0, e.1));
    let mut offsets = vec![0u32; n + 1];
    for &(v, _, _) in &sorted {
        offsets[v + 1] += 1;
    }
    for v in 0..n {
        offsets[v + 1] += offsets[v];
    }
    PlanGraph {
        allowed: vec![true; n],
        clip: vec![0; n],
        speed_m_per_s: vec![1.0; n],
        step_floor: vec![0.0; n],
        cost_weight: vec![1.0; n],
        step_start,
        forward_m: std::sync::Arc::new(forward_m),
        turn_rad: std::sync::Arc::new(turn_rad),
        offset_m,
        advance_m,
        added_frames: vec![1; n],
        offsets,
        targets: sorted.iter().map(|e| e.1 as u32).collect(),
        cost: sorted.iter().map(|e| e.2).collect(),
        straight: None,
        ladder: None,
        basis: crate::view::CostBasis::PerPrimitive,
    }
}
