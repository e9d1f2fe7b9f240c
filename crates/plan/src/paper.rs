//! The paper's adapted Dijkstra (paper §4.1, see [`crate::search`]'s docs for how it
//! reads the paper), and the same search as A*'s check: pruned by a bound and the
//! heuristic ([`paper_below`]), and level by level on all cores ([`paper_check`]).

use crate::heuristic::CostToGo;
use crate::search::{tick, trace, Entry, FitnessMemo, Found, Memo, NoPlan, Node, Problem, StateMap, PROGRESS_EVERY};
use rayon::prelude::*;
use std::collections::BinaryHeap;

/// A candidate of [`paper_check`]: target, floor of its cost, parent node, edge cost.
type Candidate = (u32, f64, u32, f64);

/// Fewest nodes of a level for which [`paper_check`] takes it on all cores.
const PARALLEL_PARENTS: usize = 256;
/// Successors whose table cells [`paper_check`] asks for at once.
const PREFETCH: usize = 16;

/// The candidates of all `parts` into `out` in order of target, then floor, then parent:
/// a counting sort on the target (`counts` has one zeroed counter per vertex and one
/// more, and is left zeroed), then each target's few candidates sorted in place. On the
/// 100k-primitive tiled graph's 40 m sine the check's 70 levels hold 3.35M candidates
/// over 95k targets: joined into one vector and sorted by comparison on both cores they
/// took 0.18 s, this 0.09 s.
fn by_target(parts: &[Vec<Candidate>], counts: &mut [u32], out: &mut Vec<Candidate>) {
    let candidates = || parts.iter().flatten();
    for c in candidates() {
        counts[c.0 as usize + 1] += 1;
    }
    let mut at = 0u32;
    for k in counts.iter_mut() {
        at += *k;
        *k = at - *k;
    }
    // counts[t + 1] is now where target t's run starts; filling moves it to the run's end.
    out.clear();
    out.resize(parts.iter().map(Vec::len).sum(), (0, 0.0, 0, 0.0));
    for &c in candidates() {
        let slot = &mut counts[c.0 as usize + 1];
        out[*slot as usize] = c;
        *slot += 1;
    }
    counts.fill(0);
    for run in out.chunk_by_mut(|a, b| a.0 == b.0) {
        run.sort_unstable_by(|a, b| a.1.total_cmp(&b.1).then(a.2.cmp(&b.2)));
    }
}

/// [`paper_below`] with a heuristic, level by level on all cores (A*'s check).
///
/// The paper's search keeps, of every (level, primitive), the candidate with the least d,
/// and a candidate comes from a node one level up; Dijkstra's order only decides which
/// comes first. Since costs are ≥ 0, a node's survivor is the cheapest candidate from the
/// survivors above it, whatever the order: so the levels can be taken one after another,
/// each level's candidates made on all cores from the one above. A candidate below the
/// bound even with its fitness at the heuristic's floor is kept for its target; each
/// target's are then priced (their fitness) in order of that floor until one costs no
/// more than the next one's floor, and the cheapest of those below the bound survives.
/// Goals are not expanded and, as Dijkstra's first goal, the cheapest of them is the
/// result; nodes no cheaper than it, or the bound, are not expanded either. The result is
/// [`paper_below`]'s but where two candidates cost the same to within 10⁻¹² (then either
/// may survive); a unit test compares them on random graphs. Where it finds no plan below
/// the bound it says `Unreachable`, with the states it expanded, as [`paper_below`]'s
/// queue running dry does.
pub fn paper_check(p: &Problem, start: usize, bound: f64, cost_to_go: &CostToGo) -> Result<Option<Found>, NoPlan> {
    let g = p.graph;
    let mut fitness = FitnessMemo::new(p);
    p.paper_start(start)?;
    let mut nodes = vec![Node::first(p, start, fitness.cost(start, 0.0))];
    let mut level: Vec<u32> = vec![0];
    let (mut best, mut expanded, mut told) = (None::<u32>, 0u64, 0u64);
    let goal_m = p.goal_m();
    // The candidates by target, and the counting sort's counters (one per vertex).
    let (mut sorted, mut counts) = (Vec::new(), vec![0u32; g.len() + 1]);
    while !level.is_empty() {
        // Goals end their paths; the rest below the bound and the best goal expand.
        let mut parents = Vec::with_capacity(level.len());
        for &i in &level {
            let n = nodes[i as usize];
            expanded += 1;
            if p.is_goal(n.s_end) {
                if best.is_none_or(|b| n.g < nodes[b as usize].g) {
                    best = Some(i);
                }
            } else {
                parents.push(i);
            }
        }
        if expanded >= p.max_expansions {
            return Err(NoPlan::Budget(expanded));
        }
        while told + PROGRESS_EVERY <= expanded {
            told += PROGRESS_EVERY;
            p.progress.advance(PROGRESS_EVERY);
        }
        let below = best.map_or(bound, |b| bound.min(nodes[b as usize].g));
        let (nodes_now, memo) = (&nodes, &fitness);
        // Candidates (target, floor of its cost, parent, edge cost), by target: a parent's
        // successors in runs of `PREFETCH`, each run's table cells asked for before any
        // is read (each is a load at random in the table, which the check otherwise waited
        // for one after another: 100k graph, sine 40 m, 1.78 → 1.65 s, median of five).
        let candidates_of = |out: &mut Vec<Candidate>, i: u32| {
            let vc = nodes_now[i as usize];
            if vc.g >= below {
                return;
            }
            let floors = cost_to_go.fitness_floors(goal_m - vc.s_end);
            let v = vc.vertex as usize;
            let (first, end) = (g.offsets[v] as usize, g.offsets[v + 1] as usize);
            for run in (first..end).step_by(PREFETCH) {
                let run = run..(run + PREFETCH).min(end);
                for &t in &g.targets[run.clone()] {
                    let t = t as usize;
                    cost_to_go.prefetch(t, goal_m - (vc.s_end + g.advance_m[t]));
                }
                for (&t, &ct) in g.targets[run.clone()].iter().zip(&g.cost[run]) {
                    let t = t as usize;
                    let p_end = vc.s_end + g.advance_m[t];
                    let least = vc.g + ct + floors.at(t) as f64;
                    if !p.overshoots(p_end) && least + cost_to_go.at(t, goal_m - p_end) < bound {
                        out.push((t as u32, least, i, ct));
                    }
                }
            }
        };
        // Each target's survivor, and the one-curvature memo its pricing leaves (stored
        // after the level, as Dijkstra stores it as it goes).
        let survivor = |group: &&[Candidate]| -> (Option<Node>, Option<Memo>) {
            let (mut kept, mut last) = (None::<Node>, None);
            for &(t, least, i, ct) in group.iter() {
                if kept.is_some_and(|k| k.g <= least + 1e-12) {
                    break;
                }
                let vc = nodes_now[i as usize];
                let t = t as usize;
                let (shape, m) = memo.shape_after(t, vc.s_end, last);
                last = m.or(last);
                let n = Node::next(p, &vc, i, t, ct, shape + memo.control_cost(t, vc.s_end));
                if n.g + cost_to_go.at(t, goal_m - n.s_end) >= bound {
                    continue;
                }
                if kept.is_none_or(|k| n.g < k.g - 1e-12) {
                    kept = Some(n);
                }
            }
            (kept, last)
        };
        // (On all cores where a level is large: a small graph's levels cost less than
        // handing them to the thread pool.)
        let parallel = parents.len() >= PARALLEL_PARENTS;
        let of_all = |parents: &[u32]| {
            let mut out = Vec::new();
            for &i in parents {
                candidates_of(&mut out, i);
            }
            out
        };
        let candidates: Vec<Vec<Candidate>> = if parallel {
            parents.par_chunks(PARALLEL_PARENTS / 4).map(of_all).collect()
        } else {
            vec![of_all(&parents)]
        };
        by_target(&candidates, &mut counts, &mut sorted);
        let groups: Vec<&[Candidate]> = sorted.chunk_by(|a, b| a.0 == b.0).collect();
        let priced: Vec<(Option<Node>, Option<Memo>)> =
            if parallel { groups.par_iter().map(survivor).collect() } else { groups.iter().map(survivor).collect() };
        let targets: Vec<usize> = groups.iter().map(|group| group[0].0 as usize).collect();
        let mut survivors = Vec::with_capacity(priced.len());
        for (t, (kept, last)) in targets.into_iter().zip(priced) {
            if let Some(m) = last {
                fitness.remember(t, m);
            }
            survivors.extend(kept);
        }
        let first = nodes.len() as u32;
        level = (first..first + survivors.len() as u32).collect();
        nodes.extend(survivors);
    }
    match best {
        // Dijkstra would have expanded the nodes cheaper than the goal, then the goal.
        Some(b) => {
            let cost = nodes[b as usize].g;
            let expanded = nodes.iter().filter(|n| n.g < cost).count() as u64 + 1;
            Ok(Some(trace(p, &mut fitness, &nodes, b, expanded)))
        }
        // (As `paper_below`'s queue runs dry: the expansions are counted.)
        None => Err(p.unreachable(expanded)),
    }
}

/// The paper's adapted Dijkstra from `start` (see the module docs).
pub fn paper(p: &Problem, start: usize) -> Result<Found, NoPlan> {
    paper_below(p, start, f64::INFINITY, None).map(|f| f.expect("an infinite bound never stops the search"))
}

/// The paper's search, but only for a plan cheaper than `bound`: `Ok(None)` if it has
/// none. With a heuristic, states that cannot finish below the bound (`d + h ≥ bound`)
/// are not queued. That cannot hide a paper plan cheaper than the bound: every state on
/// it has `d + h` below its cost, and a state's survivor is the cheapest of its
/// candidates, which dropping others does not change (ties aside), so by induction the
/// whole plan survives; and anything else it finds is a real plan cheaper than the bound.
pub fn paper_below(
    p: &Problem,
    start: usize,
    bound: f64,
    cost_to_go: Option<&CostToGo>,
) -> Result<Option<Found>, NoPlan> {
    let g = p.graph;
    let mut fitness = FitnessMemo::new(p);
    p.paper_start(start)?;
    // Q and S: the node of each (level, primitive), its level, and whether it is in S.
    let mut index: StateMap<(u32, u32)> = StateMap::default();
    let first = Node::first(p, start, fitness.cost(start, 0.0));
    let (mut nodes, mut levels, mut closed) = (vec![first], vec![0u32], vec![false]);
    index.insert((0, start as u32), 0);
    let mut heap = BinaryHeap::new();
    heap.push(Entry { key: first.g, node: 0 });
    let mut expanded = 0u64;
    while let Some(Entry { key, node }) = heap.pop() {
        let vc = nodes[node as usize];
        if closed[node as usize] || key > vc.g {
            continue;
        }
        if vc.g >= bound {
            return Ok(None);
        }
        closed[node as usize] = true; // Add(Vc, S); Remove(Vc, Q)
        expanded += 1;
        tick(p, expanded);
        if p.is_goal(vc.s_end) {
            return Ok(Some(trace(p, &mut fitness, &nodes, node, expanded)));
        }
        if expanded >= p.max_expansions {
            return Err(NoPlan::Budget(expanded));
        }
        let level = levels[node as usize] + 1;
        let floors = cost_to_go.map(|h| h.fitness_floors(p.goal_m() - vc.s_end));
        for (t, ct) in g.successors(vc.vertex as usize) {
            let p_end = vc.s_end + g.advance_m[t]; // Reach-end(R, Vc.p_end, Vi)
            if p.overshoots(p_end) {
                continue;
            }
            // With the heuristic, first the cheap test: below the bound even with the
            // fitness at its lower bound, and cheaper than what (level, t) holds.
            if let (Some(h), Some(floors)) = (cost_to_go, floors) {
                let least = vc.g + ct + floors.at(t) as f64;
                let held = index.get(&(level, t as u32)).is_some_and(|&i| nodes[i as usize].g <= least + 1e-12);
                if held || least + h.at(t, p.goal_m() - p_end) >= bound {
                    continue;
                }
            }
            let cf = fitness.cost(t, vc.s_end);
            let n = Node::next(p, &vc, node, t, ct, cf);
            if let Some(h) = cost_to_go {
                if n.g + h.at(t, p.goal_m() - p_end) >= bound {
                    continue;
                }
            }
            // Keep the smaller d. A closed vertex is never improved (Dijkstra extracts in
            // increasing d), so a node overwritten here has no children yet.
            match index.get(&(level, t as u32)) {
                Some(&i) if nodes[i as usize].g <= n.g + 1e-12 => {}
                Some(&i) => {
                    nodes[i as usize] = n;
                    heap.push(Entry { key: n.g, node: i });
                }
                None => {
                    let i = nodes.len() as u32;
                    nodes.push(n);
                    levels.push(level);
                    closed.push(false);
                    index.insert((level, t as u32), i);
                    heap.push(Entry { key: n.g, node: i });
                }
            }
        }
    }
    Err(p.unreachable(expanded))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fitness::HeadingTable;
    use crate::view::PlanGraph;
    use mps_model::route::Route;

    #[test]
    fn candidates_by_target_are_in_the_comparison_sorts_order() {
        let mut uniform = crate::testing::uniform(7);
        let (n, mut counts, mut out) = (50usize, vec![0u32; 51], Vec::new());
        for round in 0..5 {
            let candidates: Vec<Candidate> = (0..200 * round)
                .map(|_| {
                    let t = (uniform(0.0, n as f64) as u32).min(n as u32 - 1);
                    // Repeated floors, so that the parent decides some ties.
                    (t, uniform(0.0, 8.0).floor(), uniform(0.0, 1e4) as u32, uniform(0.0, 1.0))
                })
                .collect();
            let parts: Vec<Vec<Candidate>> = candidates.chunks(77).map(<[Candidate]>::to_vec).collect();
            by_target(&parts, &mut counts, &mut out);
            let mut expected = candidates.clone();
            expected.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
            let key = |c: &Candidate| (c.0, c.1.to_bits(), c.2);
            assert_eq!(out.iter().map(key).collect::<Vec<_>>(), expected.iter().map(key).collect::<Vec<_>>());
            assert!(counts.iter().all(|&c| c == 0), "the counters are left zeroed");
        }
    }

    /// A random graph: vertices of 4–15 frames walking forward with some turning, six
    /// random successors each (one of them the next vertex).
    fn random_graph(seed: u64, n: usize) -> PlanGraph {
        let mut uniform = crate::testing::uniform(seed);
        let vertices: Vec<Vec<(f64, f64)>> = (0..n)
            .map(|i| {
                let rate = uniform(-0.8, 0.8);
                (0..4 + i % 12).map(|_| (uniform(0.01, 0.06), uniform(-0.01, 0.01) + 0.03 * rate)).collect()
            })
            .collect();
        let mut edges = Vec::new();
        for v in 0..n {
            for _ in 0..5 {
                edges.push((v, (uniform(0.0, n as f64) as usize).min(n - 1), uniform(0.0, 2.0)));
            }
            edges.push((v, (v + 1) % n, 0.0));
        }
        edges.sort_by_key(|e| (e.0, e.1));
        edges.dedup_by_key(|e| (e.0, e.1));
        crate::testing::plan_graph(&vertices, &edges)
    }

    /// The level-by-level check finds what the paper's Dijkstra, pruned the same way,
    /// finds: a plan of the same cost below a bound under, at and above the paper's own
    /// cost (nearly always the same plan), and the paper's cost with no bound.
    #[test]
    fn the_level_by_level_check_finds_what_the_paper_search_finds() {
        let routes = [
            "line:length=6",
            "circle:radius=1.5",
            "sine:amplitude=0.5,wavelength=4,length=7",
            "polyline:0,0;1,1.5;0,3;1,4.5",
        ];
        let (mut compared, mut same) = (0, 0);
        for seed in 1u64..=6 {
            let g = random_graph(0x9e37_79b9_7f4a_7c15 ^ seed, 40);
            for spec in routes {
                let route = Route::parse(spec).unwrap();
                let table = HeadingTable::new(&route);
                let p = Problem::new(&g, &table, route.length_m(), &crate::Config::default());
                let h = CostToGo::new(&g, &table, p.goal_m(), p.fitness_scale_rad);
                let Ok(own) = paper(&p, 0) else { continue };
                let plan = |f: &Found| (f.steps.iter().map(|s| s.vertex).collect::<Vec<_>>(), f.cost());
                for bound in [own.cost() * 0.9, own.cost() + 1e-6, own.cost() * 1.5, f64::INFINITY] {
                    let dijkstra = paper_below(&p, 0, bound, Some(&h)).ok().flatten();
                    let levels = paper_check(&p, 0, bound, &h).ok().flatten();
                    let (a, b) = (dijkstra.as_ref().map(plan), levels.as_ref().map(plan));
                    assert_eq!(a.is_some(), b.is_some(), "seed {seed}, {spec}, bound {bound}");
                    if let (Some(a), Some(b)) = (a, b) {
                        // (On a line, loops of free natural continuations can come in another
                        // order at the same cost: a tie.)
                        assert!((a.1 - b.1).abs() <= 1e-9, "seed {seed}, {spec}: {} against {}", a.1, b.1);
                        compared += 1;
                        same += usize::from(a.0 == b.0);
                    }
                }
                let levels = paper_check(&p, 0, f64::INFINITY, &h).unwrap().unwrap();
                assert!((levels.cost() - own.cost()).abs() <= 1e-9, "seed {seed}, {spec}: the paper's plan");
            }
        }
        assert!(compared > 40, "{compared}");
        assert!(same * 10 >= compared * 8, "{same} of {compared} the same plan");
    }
}
