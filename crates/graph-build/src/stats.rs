//! Figures about a built graph, for `mps graph` and `mps inspect`.

use mps_model::formats::graph::{GraphFile, NO_VERTEX};

/// What a graph looks like.
#[derive(Debug, Clone, PartialEq)]
pub struct GraphStats {
    /// Vertices kept.
    pub vertices: usize,
    /// Primitives in the library.
    pub primitives_before: usize,
    /// Edges.
    pub edges: usize,
    /// Edges between primitives of different clips.
    pub cross_clip_edges: usize,
    /// Edges from a vertex to itself.
    pub self_loops: usize,
    /// vertices / primitives_before.
    pub scc_kept_fraction: f64,
    /// edges / vertices.
    pub mean_out_degree: f64,
    /// Smallest and largest out-degree.
    pub out_degree_range: (usize, usize),
    /// Vertices that have a natural successor in the graph.
    pub with_natural: usize,
    /// Of those, the fraction whose natural successor carries the largest weight of the
    /// row (ties included).
    pub natural_is_top_fraction: f64,
    /// Clips in the graph's clip table.
    pub clips: usize,
    /// Frames in all clips.
    pub frames: u64,
    /// Clips with vertices in the graph that lack an outgoing or an incoming cross-clip
    /// edge (names).
    pub clips_without_cross_edges: Vec<String>,
}

impl GraphStats {
    /// The figures of a (validated) graph.
    pub fn of(g: &GraphFile) -> GraphStats {
        let nv = g.vertices.len();
        let nc = g.clips.len();
        let (mut cross, mut loops, mut top, mut with_nat) = (0, 0, 0, 0);
        let (mut out_cross, mut in_cross, mut present) = (vec![false; nc], vec![false; nc], vec![false; nc]);
        let mut degrees = (usize::MAX, 0);
        for i in 0..nv {
            let (targets, weights) = g.successors(i);
            let ci = g.vertices[i].clip as usize;
            present[ci] = true;
            degrees = (degrees.0.min(targets.len()), degrees.1.max(targets.len()));
            for &t in targets {
                let ct = g.vertices[t as usize].clip as usize;
                if ct != ci {
                    cross += 1;
                    out_cross[ci] = true;
                    in_cross[ct] = true;
                }
                loops += usize::from(t as usize == i);
            }
            if g.natural[i] != NO_VERTEX {
                with_nat += 1;
                let max = weights.iter().copied().fold(0.0f32, f32::max);
                let nat = targets.iter().position(|&t| t == g.natural[i]).map(|p| weights[p]);
                top += usize::from(nat.is_some_and(|w| w >= max));
            }
        }
        let lacking = (0..nc).filter(|&c| present[c] && !(out_cross[c] && in_cross[c]));
        GraphStats {
            vertices: nv,
            primitives_before: g.pruning.primitives_before as usize,
            edges: g.targets.len(),
            cross_clip_edges: cross,
            self_loops: loops,
            scc_kept_fraction: nv as f64 / (g.pruning.primitives_before.max(1)) as f64,
            mean_out_degree: g.targets.len() as f64 / nv.max(1) as f64,
            out_degree_range: if nv == 0 { (0, 0) } else { degrees },
            with_natural: with_nat,
            natural_is_top_fraction: top as f64 / with_nat.max(1) as f64,
            clips: nc,
            frames: g.clips.iter().map(|c| c.frames as u64).sum(),
            clips_without_cross_edges: lacking.map(|c| g.clips[c].name.clone()).collect(),
        }
    }
}
