//! Dead-end pruning and the final, normalised rows.
//!
//! A planner walking the graph must never be trapped: from every vertex kept, every
//! other kept vertex must be reachable. So only the largest strongly connected component
//! is kept (Kosaraju's algorithm, petgraph's `kosaraju_scc`: iterative, so a deep graph
//! cannot overflow the stack), ties going to the component with the lowest vertex index.
//! A component of one vertex counts only if that vertex has a self-loop. Vertices are
//! then renumbered densely in their old order, edges to dropped vertices are removed, and
//! each row is normalised to sum to 1 (paper §3.2: `Σ_j e_ij = 1`) and sorted by target.

use crate::config::Prune;
use crate::search::Scored;
use crate::GraphError;
use petgraph::algo::kosaraju_scc;
use petgraph::graph::{DiGraph, NodeIndex};

/// The vertices kept and their rows in the new numbering.
#[derive(Debug, Clone, PartialEq)]
pub struct Pruned {
    /// Old index of each kept vertex, ascending.
    pub kept: Vec<u32>,
    /// New index of each old vertex, if kept.
    pub new_index: Vec<Option<u32>>,
    /// Per kept vertex, its successors (new indices, ascending) and weights (sum 1).
    pub rows: Vec<Vec<(u32, f32)>>,
}

/// The largest strongly connected component that has an edge, as sorted old indices.
pub fn largest_component(rows: &[Vec<Scored>]) -> Option<Vec<u32>> {
    let mut g = DiGraph::<(), ()>::with_capacity(rows.len(), rows.iter().map(Vec::len).sum());
    for _ in rows {
        g.add_node(());
    }
    for (i, row) in rows.iter().enumerate() {
        for s in row {
            g.add_edge(NodeIndex::new(i), NodeIndex::new(s.target as usize), ());
        }
    }
    let has_edge = |c: &[u32]| c.len() > 1 || rows[c[0] as usize].iter().any(|s| s.target == c[0]);
    kosaraju_scc(&g)
        .into_iter()
        .map(|c| {
            let mut c: Vec<u32> = c.into_iter().map(|n| n.index() as u32).collect();
            c.sort_unstable();
            c
        })
        .filter(|c| !c.is_empty() && has_edge(c))
        .min_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])))
}

/// Keeps the vertices `mode` says and builds the normalised rows.
pub fn prune(rows: &[Vec<Scored>], mode: Prune) -> Result<Pruned, GraphError> {
    let kept: Vec<u32> = match mode {
        Prune::None => (0..rows.len() as u32).collect(),
        Prune::Scc | Prune::Connect => {
            largest_component(rows).ok_or(GraphError::NothingSurvives { primitives: rows.len() })?
        }
    };
    let mut new_index = vec![None; rows.len()];
    for (new, &old) in kept.iter().enumerate() {
        new_index[old as usize] = Some(new as u32);
    }
    let rows = kept.iter().map(|&old| normalised(&rows[old as usize], &new_index)).collect();
    Ok(Pruned { kept, new_index, rows })
}

/// One row restricted to kept targets, renumbered, sorted by target, summing to 1.
fn normalised(row: &[Scored], new_index: &[Option<u32>]) -> Vec<(u32, f32)> {
    let mut out: Vec<(u32, f64)> =
        row.iter().filter_map(|s| new_index[s.target as usize].map(|t| (t, s.sim))).collect();
    out.sort_by_key(|e| e.0);
    let total: f64 = out.iter().map(|e| e.1).sum();
    out.into_iter().map(|(t, s)| (t, (s / total) as f32)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(edges: &[&[(u32, f64)]]) -> Vec<Vec<Scored>> {
        edges.iter().map(|r| r.iter().map(|&(target, sim)| Scored { target, sim }).collect()).collect()
    }

    #[test]
    fn keeps_the_largest_cycle_and_renumbers() {
        // 0 → 1 → 2 → 0 is a cycle; 3 → 0 leads in but cannot be reached; 4 is a dead end
        // reached from 2.
        let r = rows(&[&[(1, 1.0)], &[(2, 1.0)], &[(0, 0.6), (4, 0.2)], &[(0, 1.0)], &[]]);
        let p = prune(&r, Prune::Scc).unwrap();
        assert_eq!(p.kept, vec![0, 1, 2]);
        assert_eq!(p.rows[2], vec![(0, 1.0)]);
        assert_eq!(p.new_index, vec![Some(0), Some(1), Some(2), None, None]);
        let all = prune(&r, Prune::None).unwrap();
        assert_eq!(all.rows[2], vec![(0, 0.75), (4, 0.25)]);
        assert!(all.rows[4].is_empty());
    }

    #[test]
    fn ties_go_to_the_lowest_index_and_lone_vertices_need_a_loop() {
        let r = rows(&[&[(1, 1.0)], &[(0, 1.0)], &[(3, 1.0)], &[(2, 1.0)]]);
        assert_eq!(prune(&r, Prune::Scc).unwrap().kept, vec![0, 1]);
        let lone = rows(&[&[(1, 1.0)], &[(1, 0.5)], &[]]);
        assert_eq!(prune(&lone, Prune::Scc).unwrap().kept, vec![1]);
        let none = rows(&[&[(1, 1.0)], &[]]);
        assert!(matches!(prune(&none, Prune::Scc), Err(GraphError::NothingSurvives { primitives: 2 })));
    }
}
