//! The vertices as the per-level fitness bounds of [`crate::heuristic`] see them:
//! *shapes*, each one vertex or a class of vertices whose frames step and turn nearly
//! alike (a studio's repeated takes of one motion, cut alike), so that the bounds are
//! computed once per class instead of once per vertex ([`crate::bounds`]).
//!
//! A shape's frames carry its members' extremes: where each frame starts and ends relative
//! to the vertex's first frame, its forward step and its own turning, each as the least
//! and greatest over the members (one value for a single vertex). A bound computed on
//! those intervals holds for every member: the route's turning on a frame lies within
//! `[d_lo, d_hi]·[κ_lo, κ_hi]` for any member (κ over the widest of the members'
//! stretches), and the frame's forced yaw is at least the distance between that interval
//! and the members' own turnings. A loose class gives a weaker bound, never a wrong one.
//!
//! Vertices fall in one class when they have the same number of frames and the same
//! rounded forward progress and own turning over each quarter of their frames. On a
//! library without near-copies the shapes are mostly single vertices, and the work is the
//! per-vertex work.

use crate::fitness::{least, most, TABLE_STEP_M};
use crate::view::PlanGraph;
use std::collections::HashMap;

/// Rounding of a quarter's forward progress in the class key, metres.
const KEY_FORWARD_M: f64 = 0.005;
/// Rounding of a quarter's own turning in the class key, radians.
const KEY_TURN_RAD: f64 = 0.002;
/// Longest run of cells the quick ranges cover (a frame stepping further than about
/// this many centimetres, less the window, asks the index).
const MAX_RUN_CELLS: usize = 64;

/// A graph's vertices that move forward, as shapes.
#[derive(Debug)]
pub(crate) struct Shapes {
    /// Members of shape c: `member[start[c]..start[c + 1]]`, ascending.
    start: Vec<u32>,
    member: Vec<u32>,
    /// Frames of shape c: `frame_start[c]..frame_start[c + 1]` index the frame arrays.
    pub(crate) frame_start: Vec<u32>,
    /// Where each frame starts and ends, metres from the vertex's first frame: least and
    /// greatest over the members.
    pub(crate) at: Vec<[f64; 2]>,
    pub(crate) next: Vec<[f64; 2]>,
    /// Each frame's forward step (metres) and own turning (radians): least and greatest.
    pub(crate) d: Vec<[f64; 2]>,
    pub(crate) turn: Vec<[f64; 2]>,
    /// How far behind and ahead of its start any member's frames reach
    /// ([`crate::bounds::vertex_reach`]: the least and the greatest).
    pub(crate) reach: Vec<(f64, f64)>,
    /// The least of the members' floors ([`PlanGraph::step_floor`]).
    pub(crate) floor: Vec<f64>,
    /// Each vertex's slot in a row of bounds: its shape's, or for a vertex that does not
    /// move forward the last ([`Shapes::len`]), whose bound stays 0.
    pub(crate) slot: Vec<u32>,
    /// The shortest and longest stretch of any frame (from the least of its ends to the
    /// greatest, [`Shapes::stretch`]), metres.
    spans: (f64, f64),
}

impl Shapes {
    /// `g`'s moving vertices as shapes, near-alike vertices merged into classes if `merge`
    /// (else one shape per vertex).
    pub(crate) fn new(g: &PlanGraph, merge: bool) -> Shapes {
        let mut index: HashMap<Vec<i64>, u32> = HashMap::new();
        let mut of: Vec<Vec<u32>> = Vec::new();
        for v in (0..g.len()).filter(|&v| g.moves_forward(v)) {
            let next = of.len() as u32;
            let c = if merge { *index.entry(shape_key(g, v)).or_insert(next) } else { next };
            if c == next {
                of.push(Vec::new());
            }
            of[c as usize].push(v as u32);
        }
        let frames: usize = of.iter().map(|m| g.steps(m[0] as usize).count()).sum();
        let mut s = Shapes {
            start: Vec::with_capacity(of.len() + 1),
            member: Vec::with_capacity(g.len()),
            frame_start: Vec::with_capacity(of.len() + 1),
            at: vec![[f64::INFINITY, f64::NEG_INFINITY]; frames],
            next: vec![[f64::INFINITY, f64::NEG_INFINITY]; frames],
            d: vec![[f64::INFINITY, f64::NEG_INFINITY]; frames],
            turn: vec![[f64::INFINITY, f64::NEG_INFINITY]; frames],
            reach: Vec::with_capacity(of.len()),
            floor: Vec::with_capacity(of.len()),
            slot: vec![of.len() as u32; g.len()],
            spans: (f64::INFINITY, 0.0),
        };
        let widen = |x: &mut [f64; 2], v: f64| *x = [least(x[0], v), most(x[1], v)];
        let mut first = 0;
        s.start.push(0);
        s.frame_start.push(0);
        for (c, members) in of.iter().enumerate() {
            let (mut reach, mut floor) = ((0.0f64, 0.0f64), f64::INFINITY);
            for &w in members {
                let w = w as usize;
                s.slot[w] = c as u32;
                floor = floor.min(g.step_floor[w]);
                let mut at = 0.0;
                for (f, (d, turn)) in g.steps(w).enumerate() {
                    let next = at + d;
                    widen(&mut s.at[first + f], at);
                    widen(&mut s.next[first + f], next);
                    widen(&mut s.d[first + f], d);
                    widen(&mut s.turn[first + f], turn);
                    reach = (reach.0.min(next), reach.1.max(next));
                    at = next;
                }
            }
            let count = g.steps(members[0] as usize).count();
            for f in first..first + count {
                let (a, b) = s.stretch(f);
                s.spans = (s.spans.0.min(b - a), s.spans.1.max(b - a));
            }
            first += count;
            s.member.extend_from_slice(members);
            s.start.push(s.member.len() as u32);
            s.frame_start.push(first as u32);
            s.reach.push(reach);
            s.floor.push(floor);
        }
        s
    }

    /// Least and greatest number of cells a frame's stretch widened by a window of
    /// `window_m` and a cell either side can span (the run lengths of
    /// [`crate::fitness::CellRuns`] to build), at most [`MAX_RUN_CELLS`].
    pub(crate) fn lens(&self, window_m: f64) -> (usize, usize) {
        // [lo + a − step, lo + window + b + step] spans ⌈l⌉ or ⌈l⌉ + 1 cells, l its length
        // in cells (one more either way for rounding).
        let cells = |span: f64| ((window_m + span + 2.0 * TABLE_STEP_M) / TABLE_STEP_M).ceil() as usize;
        if self.spans.0 > self.spans.1 {
            return (1, 1);
        }
        let most = (cells(self.spans.1) + 2).min(MAX_RUN_CELLS);
        (cells(self.spans.0).saturating_sub(1).max(1).min(most), most)
    }

    /// How many shapes.
    pub(crate) fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// Slots in a row of bounds: the shapes', and one for the vertices that do not move.
    pub(crate) fn width(&self) -> usize {
        self.len() + 1
    }

    /// Shape c's members.
    pub(crate) fn members(&self, c: usize) -> &[u32] {
        &self.member[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Shape c's frames (indices into the frame arrays).
    #[inline]
    pub(crate) fn frames(&self, c: usize) -> std::ops::Range<usize> {
        self.frame_start[c] as usize..self.frame_start[c + 1] as usize
    }

    /// Frame i's stretch relative to its vertex's first frame, over all members: from the
    /// least of its ends to the greatest.
    #[inline(always)]
    pub(crate) fn stretch(&self, i: usize) -> (f64, f64) {
        (least(self.at[i][0], self.next[i][0]), most(self.at[i][1], self.next[i][1]))
    }

    /// A row of per-vertex bounds as a row of slots: each shape's the least of its
    /// members', the still vertices' 0.
    pub(crate) fn compact(&self, per_vertex: &[f32]) -> Vec<f32> {
        let mut row: Vec<f32> = (0..self.len())
            .map(|c| self.members(c).iter().map(|&w| per_vertex[w as usize]).fold(f32::INFINITY, f32::min))
            .collect();
        row.push(0.0);
        row
    }
}

/// A vertex's class key: its frame count, and each quarter's rounded forward progress and
/// own turning.
fn shape_key(g: &PlanGraph, v: usize) -> Vec<i64> {
    let (first, end) = (g.step_start[v] as usize, g.step_start[v + 1] as usize);
    let count = end - first;
    let mut key = Vec::with_capacity(9);
    key.push(count as i64);
    for q in 0..4 {
        let (from, to) = (first + q * count / 4, first + (q + 1) * count / 4);
        let forward: f64 = g.forward_m[from..to].iter().sum();
        let turn: f64 = g.turn_rad[from..to].iter().sum();
        key.push((forward / KEY_FORWARD_M).round() as i64);
        key.push((turn / KEY_TURN_RAD).round() as i64);
    }
    key
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Near-copies fall in one class whose intervals hold every member's frames; a vertex
    /// unlike the others stays alone; without merging every vertex is its own shape; the
    /// still vertex has the last slot.
    #[test]
    fn near_copies_share_a_shape_that_holds_each_members_frames() {
        let base: Vec<(f64, f64)> = (0..12).map(|i| (0.05, 0.01 * (i as f64 - 6.0))).collect();
        let copy: Vec<(f64, f64)> = base.iter().map(|&(d, t)| (d + 1e-4, t - 1e-4)).collect();
        let other: Vec<(f64, f64)> = base.iter().map(|&(d, t)| (d * 1.5, -t)).collect();
        let still = vec![(0.0, 0.0); 5];
        let g = crate::testing::plan_graph(&[base.clone(), copy, other, still], &[]);
        let s = Shapes::new(&g, true);
        assert_eq!(s.len(), 2);
        assert_eq!(s.members(0), &[0, 1]);
        assert_eq!(s.members(1), &[2]);
        assert_eq!(s.slot, vec![0, 0, 1, 2]);
        for w in [0usize, 1] {
            let mut at = 0.0;
            for (i, (d, t)) in s.frames(0).zip(g.steps(w)) {
                assert!(s.d[i][0] <= d && d <= s.d[i][1] && s.turn[i][0] <= t && t <= s.turn[i][1]);
                assert!(s.at[i][0] <= at && at <= s.at[i][1]);
                at += d;
                assert!(s.next[i][0] <= at && at <= s.next[i][1]);
            }
        }
        let alone = Shapes::new(&g, false);
        assert_eq!(alone.len(), 3);
        assert_eq!(alone.slot, vec![0, 1, 2, 3]);
        assert_eq!(alone.compact(&[1.0, 2.0, 3.0, 0.0]), vec![1.0, 2.0, 3.0, 0.0]);
        assert_eq!(s.compact(&[1.0, 2.0, 3.0, 0.0]), vec![1.0, 3.0, 0.0]);
    }
}
