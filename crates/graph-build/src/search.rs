//! The successors of every vertex: candidates, exact similarity, the best k.
//!
//! For vertex i the candidates are, with [`Search::Nearest`], the `per_k·k` vertices whose
//! in-window descriptors lie nearest to i's out-window descriptor (a kd-tree query), and
//! with [`Search::Exact`] every vertex. To both are added i's natural successor and the
//! first k vertices (by index) that start their clip: those have no precedent and the
//! paper's fixed connectivity 0.5, so of them only the lowest-indexed k can ever make a
//! top-k list, ties being broken by index. The exact similarity of each candidate is
//! computed, the k best are kept (similarity descending, index ascending on ties), and the
//! natural successor is added if it is not among them.
//!
//! Rows are computed in parallel (rayon) in fixed blocks and collected in vertex order,
//! so the result does not depend on the thread count.

use crate::config::Search;
use crate::descriptor::{Describer, DIMS};
use crate::similarity::{bounded_similarity, window_trajectory, SimParams};
use crate::windows::{Motion, Window};
use crate::GraphError;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use mps_model::formats::library::PrimitiveFile;
use mps_model::progress::Progress;
use rayon::prelude::*;
use std::num::NonZeroUsize;

/// Similarities below this are no edge at all (they would round to a zero weight).
pub const MIN_SIMILARITY: f64 = 1e-12;

/// Nearest descriptors scored exactly per vertex when connecting components.
pub const CONNECT_CANDIDATES: usize = 16;

/// Vertices per parallel block (also the progress step).
const BLOCK: usize = 1024;

/// One successor and its similarity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scored {
    /// The successor vertex.
    pub target: u32,
    /// Its similarity (before normalisation).
    pub sim: f64,
}

/// What the row builder needs.
pub struct Rows<'a> {
    /// The frames.
    pub motion: &'a Motion<'a>,
    /// The vertices (library primitives).
    pub primitives: &'a [PrimitiveFile],
    /// L, frames.
    pub window: usize,
    /// The similarity knobs.
    pub params: SimParams,
    /// k.
    pub top_k: usize,
    /// The no-precedent connectivity.
    pub no_precedent: f64,
    /// Shortest loop back within one clip, frames (0: any, self-loops included).
    pub min_loop_frames: u32,
}

/// A kd-tree over the in-window descriptors, with the vertex of each tree item.
struct Index<'a> {
    describer: Describer<'a>,
    tree: Tree,
}

/// A kd-tree over window descriptors, with the vertex of each window.
struct Tree {
    /// `None` when there are no windows.
    tree: Option<ImmutableKdTree<f32, DIMS>>,
    vertex: Vec<u32>,
}

impl Tree {
    /// The descriptors of `items` (vertex, window), in a kd-tree.
    fn build(describer: &Describer, items: &[(u32, Window)]) -> Result<Tree, GraphError> {
        let points: Vec<[f32; DIMS]> = items.par_iter().map(|(_, w)| describer.describe(*w)).collect();
        let tree = match points.is_empty() {
            true => None,
            false => Some(
                ImmutableKdTree::new_from_slice(&points)
                    .map_err(|e| GraphError::Library(format!("cannot index the windows: {e}")))?,
            ),
        };
        Ok(Tree { tree, vertex: items.iter().map(|(j, _)| *j).collect() })
    }

    /// The vertices of the `count` windows whose descriptors lie nearest to `w`'s.
    fn nearest(&self, describer: &Describer, w: Window, count: usize) -> Vec<u32> {
        let (Some(tree), Some(count)) = (&self.tree, NonZeroUsize::new(count.min(self.vertex.len()))) else {
            return Vec::new();
        };
        let found = tree.query(&describer.describe(w)).nearest_n::<SquaredEuclidean<f32>>(count).execute();
        found.into_iter().filter_map(|r| self.vertex.get(r.item as usize).copied()).collect()
    }
}

impl<'a> Rows<'a> {
    /// The natural successor of each vertex (the next primitive of its clip, if it
    /// starts where this one ends).
    pub fn natural(&self) -> Vec<Option<u32>> {
        let p = self.primitives;
        (0..p.len())
            .map(|i| {
                let next = p.get(i + 1)?;
                (next.clip == p[i].clip && next.start == p[i].end).then_some(i as u32 + 1)
            })
            .collect()
    }

    /// Every vertex's kept successors (unnormalised, sorted by similarity).
    pub fn all(&self, search: Search, progress: &dyn Progress) -> Result<Vec<Vec<Scored>>, GraphError> {
        Ok(self.all_and_describer(search, progress)?.0)
    }

    /// [`Rows::all`], and the window describer the nearest-neighbour search fitted (for
    /// [`Rows::connect`] to reuse; `None` with [`Search::Exact`]).
    pub fn all_and_describer(
        &self,
        search: Search,
        progress: &dyn Progress,
    ) -> Result<(Vec<Vec<Scored>>, Option<Describer<'a>>), GraphError> {
        let natural = self.natural();
        let starts: Vec<u32> = (0..self.primitives.len() as u32)
            .filter(|&j| self.primitives[j as usize].start == 0)
            .take(self.top_k)
            .collect();
        let index = match search {
            Search::Nearest { per_k } => Some((self.index(progress)?, per_k)),
            Search::Exact => None,
        };
        let n = self.primitives.len();
        progress.start("edges", n as u64);
        let mut rows = Vec::with_capacity(n);
        for block in (0..n).step_by(BLOCK) {
            let end = (block + BLOCK).min(n);
            let part: Vec<Vec<Scored>> = (block..end)
                .into_par_iter()
                .map(|i| {
                    let mut cands: Vec<u32> = natural[i].into_iter().chain(starts.iter().copied()).collect();
                    match &index {
                        Some((ix, per_k)) => cands.extend(self.nearest(ix, i, per_k.saturating_mul(self.top_k))),
                        None => cands.extend(0..n as u32),
                    }
                    self.best(i, cands, natural[i], index.is_none())
                })
                .collect();
            rows.extend(part);
            progress.advance((end - block) as u64);
        }
        progress.finish();
        Ok((rows, index.map(|(ix, _)| ix.describer)))
    }

    /// Descriptors of every in-window, in a kd-tree.
    fn index(&self, progress: &dyn Progress) -> Result<Index<'a>, GraphError> {
        let l = self.window;
        let ins: Vec<(u32, Window)> = (0..self.primitives.len())
            .filter_map(|j| Window::in_of(&self.primitives[j], l).map(|w| (j as u32, w)))
            .collect();
        let mut fit_on: Vec<Window> = ins.iter().map(|(_, w)| *w).collect();
        fit_on.extend(self.primitives.iter().map(|p| Window::out_of(p, l)));
        progress.start("descriptors", ins.len() as u64);
        let describer = Describer::fit(self.motion, &fit_on, l, self.params);
        let tree = Tree::build(&describer, &ins)?;
        progress.advance(ins.len() as u64);
        progress.finish();
        Ok(Index { describer, tree })
    }

    /// The `count` vertices whose in-windows look most like vertex i's out-window.
    fn nearest(&self, ix: &Index, i: usize, count: usize) -> Vec<u32> {
        ix.tree.nearest(&ix.describer, Window::out_of(&self.primitives[i], self.window), count)
    }

    /// The exact similarity P(MP_j | MP_i) before normalisation.
    pub fn similarity(&self, i: usize, j: usize) -> f64 {
        let a = Window::out_of(&self.primitives[i], self.window);
        match self.first_part(a, j) {
            Part::Exact(s) => s,
            Part::Trajectory(b, st) => {
                bounded_similarity(self.motion, a, b, &self.params, st, f64::NEG_INFINITY).unwrap_or(0.0)
            }
        }
    }

    /// What is known of the similarity of vertex j after i's out-window `a` for the cost
    /// of the trajectory alone.
    fn first_part(&self, a: Window, j: usize) -> Part {
        match Window::in_of(&self.primitives[j], self.window) {
            None => Part::Exact(self.no_precedent),
            Some(b) if b == a => Part::Exact(1.0),
            Some(b) => Part::Trajectory(
                b,
                self.params.trajectory_term(window_trajectory(self.motion, a, b, self.params.alpha)),
            ),
        }
    }

    /// True if i → j jumps back within i's clip and replays less than the shortest loop;
    /// looping a whole clip (its last primitive back to its first, as with a one-cycle
    /// walk clip) is allowed when it replays at least half that, about a step: a clip of a
    /// few frames looped on itself is one pose sliding along the route (a 2-frame cut of a
    /// walk: 157 repeats, every contact frame skating).
    fn short_loop(&self, i: usize, j: u32, natural: Option<u32>) -> bool {
        let (from, to) = (&self.primitives[i], &self.primitives[j as usize]);
        if to.clip != from.clip || to.start > from.end {
            return false;
        }
        let replayed = from.end - to.start;
        let whole_clip = natural.is_none() && to.start == 0 && 2 * replayed >= self.min_loop_frames;
        replayed < self.min_loop_frames && !whole_clip
    }

    /// Joins every vertex outside the largest strongly connected component of `rows` to
    /// it: each such vertex gets its best edge into the component and, if it has an
    /// in-window, its best edge from the component (both by exact similarity among the
    /// [`CONNECT_CANDIDATES`] nearest descriptors). Returns the number of edges added.
    ///
    /// Near-identical takes fill each other's rows (the k best successors of a primitive
    /// are the copies of its natural successor), so a library of repeated takes splits
    /// into one component per family of takes and the largest component alone keeps a
    /// fraction of it; one edge out and one edge in per vertex puts every family back on
    /// a cycle with the rest, and the planner prices those edges like any other.
    pub fn connect(
        &self,
        rows: &mut [Vec<Scored>],
        fitted: Option<&Describer<'a>>,
        progress: &dyn Progress,
    ) -> Result<usize, GraphError> {
        let Some(largest) = crate::prune::largest_component(rows) else { return Ok(0) };
        let mut inside = vec![false; rows.len()];
        for &v in &largest {
            inside[v as usize] = true;
        }
        let outside: Vec<u32> = (0..rows.len() as u32).filter(|&v| !inside[v as usize]).collect();
        if outside.is_empty() {
            return Ok(0);
        }
        let l = self.window;
        let natural = self.natural();
        let owned;
        let describer = match fitted {
            Some(d) => d,
            None => {
                let windows: Vec<Window> = (0..self.primitives.len())
                    .filter_map(|j| Window::in_of(&self.primitives[j], l))
                    .chain(self.primitives.iter().map(|p| Window::out_of(p, l)))
                    .collect();
                owned = Describer::fit(self.motion, &windows, l, self.params);
                &owned
            }
        };
        let ins: Vec<(u32, Window)> =
            largest.iter().filter_map(|&v| Window::in_of(&self.primitives[v as usize], l).map(|w| (v, w))).collect();
        let outs: Vec<(u32, Window)> =
            largest.iter().map(|&v| (v, Window::out_of(&self.primitives[v as usize], l))).collect();
        let (in_tree, out_tree) = (Tree::build(describer, &ins)?, Tree::build(describer, &outs)?);
        // The best pair by exact similarity, most promising bound first, each later pair
        // cut short once it cannot beat the best so far (as in `best`).
        let pose_max = 1.0 - self.params.beta;
        let best = |pairs: Vec<(u32, u32)>| -> Option<(u32, u32, f64)> {
            let mut parts: Vec<(f64, u32, u32, Part)> = pairs
                .into_iter()
                .filter(|&(i, j)| !self.short_loop(i as usize, j, natural[i as usize]))
                .map(|(i, j)| {
                    let part = self.first_part(Window::out_of(&self.primitives[i as usize], l), j as usize);
                    let bound = match part {
                        Part::Exact(s) => s,
                        Part::Trajectory(_, st) => st + pose_max,
                    };
                    (bound, i, j, part)
                })
                .collect();
            parts.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
            let mut found: Option<(u32, u32, f64)> = None;
            for (bound, i, j, part) in parts {
                let floor = found.map_or(MIN_SIMILARITY, |f| f.2);
                if bound < floor {
                    break;
                }
                let a = Window::out_of(&self.primitives[i as usize], l);
                let sim = match part {
                    Part::Exact(s) => Some(s),
                    Part::Trajectory(b, st) => bounded_similarity(self.motion, a, b, &self.params, st, floor),
                };
                if let Some(s) = sim.filter(|s| *s >= floor && found.is_none_or(|f| *s > f.2)) {
                    found = Some((i, j, s));
                }
            }
            found
        };
        progress.start("connecting", outside.len() as u64);
        let added: Vec<[Option<(u32, u32, f64)>; 2]> = outside
            .par_iter()
            .map(|&v| {
                let p = &self.primitives[v as usize];
                let out = best(
                    in_tree
                        .nearest(describer, Window::out_of(p, l), CONNECT_CANDIDATES)
                        .into_iter()
                        .map(|t| (v, t))
                        .collect(),
                );
                let into = Window::in_of(p, l).and_then(|w| {
                    best(out_tree.nearest(describer, w, CONNECT_CANDIDATES).into_iter().map(|s| (s, v)).collect())
                });
                [out, into]
            })
            .collect();
        progress.advance(outside.len() as u64);
        progress.finish();
        let mut count = 0;
        for (from, to, sim) in added.into_iter().flatten().flatten() {
            let row = &mut rows[from as usize];
            if row.iter().all(|s| s.target != to) {
                row.push(Scored { target: to, sim });
                count += 1;
            }
        }
        Ok(count)
    }

    /// The k best of the candidates, plus the natural successor.
    ///
    /// Candidates come most promising first: the natural successor, the clip starts,
    /// then the nearest neighbours by descriptor distance — or, with `by_bound` (the
    /// exact search), by decreasing upper bound, the trajectory part plus the largest
    /// possible pose part 1 − β. A candidate whose bound is below the k-th best similarity
    /// found so far cannot enter (and, ordered by bound, neither can any later one);
    /// within a candidate the pose frames stop as soon as its bound drops below it
    /// ([`bounded_similarity`]). The result is the same as scoring every candidate in
    /// full and sorting, since [`TopK`] orders its entries whatever the order of offers.
    fn best(&self, i: usize, cands: Vec<u32>, natural: Option<u32>, by_bound: bool) -> Vec<Scored> {
        let a = Window::out_of(&self.primitives[i], self.window);
        let pose_max = 1.0 - self.params.beta;
        let mut parts: Vec<(f64, u32, Part)> = first_occurrences(cands)
            .into_iter()
            .filter(|&j| Some(j) == natural || !self.short_loop(i, j, natural))
            .map(|j| {
                let part = self.first_part(a, j as usize);
                let bound = match part {
                    Part::Exact(s) => s,
                    Part::Trajectory(_, st) => st + pose_max,
                };
                (bound, j, part)
            })
            .collect();
        if by_bound {
            parts.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        }
        let mut top = TopK { k: self.top_k, kept: Vec::with_capacity(self.top_k.min(parts.len()) + 1) };
        for (bound, target, part) in parts {
            let floor = top.floor().max(MIN_SIMILARITY);
            if bound < floor {
                match by_bound {
                    true => break,
                    false => continue,
                }
            }
            let sim = match part {
                Part::Exact(s) => Some(s),
                Part::Trajectory(b, st) => bounded_similarity(self.motion, a, b, &self.params, st, floor),
            };
            if let Some(sim) = sim.filter(|s| *s >= MIN_SIMILARITY) {
                top.offer(Scored { target, sim });
            }
        }
        let mut kept = top.kept;
        if let Some(n) = natural.filter(|n| kept.iter().all(|s| s.target != *n)) {
            kept.push(Scored { target: n, sim: self.similarity(i, n as usize) });
        }
        kept
    }
}

/// The values in their order of first occurrence, repeats removed.
fn first_occurrences(values: Vec<u32>) -> Vec<u32> {
    let mut at: Vec<(u32, usize)> = values.into_iter().enumerate().map(|(k, v)| (v, k)).collect();
    at.sort_unstable();
    at.dedup_by_key(|e| e.0);
    at.sort_unstable_by_key(|e| e.1);
    at.into_iter().map(|e| e.0).collect()
}

/// The similarity of a pair, as far as it is known before the pose is compared.
#[derive(Debug, Clone, Copy)]
enum Part {
    /// Known exactly (no precedent, or the same frames).
    Exact(f64),
    /// The in-window and the trajectory part of the similarity.
    Trajectory(Window, f64),
}

/// The best k scored successors, similarity descending, index ascending on ties.
struct TopK {
    k: usize,
    kept: Vec<Scored>,
}

impl TopK {
    /// The similarity a candidate must reach to enter: the k-th best once there are k.
    fn floor(&self) -> f64 {
        match self.kept.len() >= self.k {
            true => self.kept.last().map_or(f64::NEG_INFINITY, |s| s.sim),
            false => f64::NEG_INFINITY,
        }
    }

    fn offer(&mut self, s: Scored) {
        let better = |a: &Scored, b: &Scored| a.sim > b.sim || (a.sim == b.sim && a.target < b.target);
        let at = self.kept.iter().position(|k| better(&s, k)).unwrap_or(self.kept.len());
        if at < self.k {
            self.kept.insert(at, s);
            self.kept.truncate(self.k);
        }
    }
}
