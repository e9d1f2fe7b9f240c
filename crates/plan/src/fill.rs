//! The table J of [`crate::heuristic`]: its backward dynamic programme over distance levels
//! (see that module's docs for what it bounds), `edges × levels` steps, each level's
//! first pass over the vertices in parallel.

use crate::heuristic::Floors;
use crate::simd::with_avx2;
use crate::view::PlanGraph;
use rayon::prelude::*;
use std::sync::Mutex;

/// Fewest vertices for which a level's relaxation is split over threads (below it,
/// handing the work to the thread pool costs more than the work).
const PARALLEL_VERTICES: usize = 2048;
/// Most relaxation passes over one level before its in-level term is bounded by J's least
/// possible value.
const LEVEL_PASSES: usize = 12;

/// The table's step and highest level.
#[derive(Clone, Copy)]
pub(crate) struct Levels {
    pub(crate) step_m: f64,
    pub(crate) levels: usize,
}

/// The table J (level-major, `(levels + 1) × n`) for λ and potentials x, with level k's
/// fitness bounds `fit_at(k)`; levels up to `prefix.1` copied from `prefix.0` (rows this
/// same computation made). `None` if `strict` and a level's relaxation does not settle.
pub(crate) fn fill<'f>(
    g: &PlanGraph,
    fit_at: &dyn Fn(usize) -> Floors<'f>,
    Levels { step_m, levels }: Levels,
    lambda: f64,
    x: &[f64],
    prefix: Option<(&[f32], usize)>,
    strict: bool,
) -> Option<Vec<f32>> {
    let n = g.len();
    let width = levels + 1;
    // Per vertex w, the levels its advance a = advance/Δ is sure to cover: the
    // remaining length after it lies on levels k − ⌈a⌉ and k − ⌈a⌉ + 1.
    let covers: Vec<i64> = g.advance_m.iter().map(|a| (a / step_m).ceil() as i64).collect();
    // Each vertex's edges to moving successors, flattened for the inner loop (as two
    // arrays, which the first pass of every level streams): target and reduced cost
    // without the level's fitness (c − λ·a_w + x(w) − x(v)).
    let mut edge_start = Vec::with_capacity(n + 1);
    let mut edge_to: Vec<u32> = Vec::with_capacity(g.targets.len());
    let mut edge_reduced: Vec<f32> = Vec::with_capacity(g.targets.len());
    for v in 0..n {
        edge_start.push(edge_to.len());
        for (w, c) in g.successors(v).filter(|&(w, _)| g.moves_forward(w)) {
            edge_to.push(w as u32);
            edge_reduced.push((c - lambda * g.advance_m[w] + x[w] - x[v]) as f32);
        }
    }
    edge_start.push(edge_to.len());
    // J below level 0 (the goal reached, r ≤ 0): at least −x(w).
    let floor: Vec<f32> = x.iter().map(|x| -x as f32).collect();
    let least = floor.iter().copied().fold(f32::INFINITY, f32::min).min(0.0);
    // Vertices with a successor that may leave the remaining length on the same level.
    let in_level: Vec<usize> =
        (0..n).filter(|&v| g.successors(v).any(|(w, _)| g.moves_forward(w) && covers[w] <= 1)).collect();
    let slabs = Slabs::new(&edge_start, edge_to, edge_reduced);
    let (edge_to, edge_reduced) = (&slabs.edge_to, &slabs.edge_reduced);
    // The first pass's per-vertex terms, one buffer for every level (+∞ for vertices that
    // do not move forward: no edge leads to them); the moving vertices of each task by
    // cover.
    let mut terms = vec![f32::INFINITY; n];
    let by_cover: Vec<Vec<(i64, Vec<u32>)>> = (0..n.div_ceil(TASK_VERTICES))
        .map(|i| {
            let mut classes: Vec<(i64, Vec<u32>)> = Vec::new();
            for w in (i * TASK_VERTICES..((i + 1) * TASK_VERTICES).min(n)).filter(|&w| g.moves_forward(w)) {
                match classes.iter_mut().find(|c| c.0 == covers[w]) {
                    Some(c) => c.1.push(w as u32),
                    None => classes.push((covers[w], vec![w as u32])),
                }
            }
            classes
        })
        .collect();
    // Level-major: level k's row is J[k·n..(k+1)·n], so the rows a level reads stay in
    // cache.
    let mut h = table_cells(n * width);
    let first = match prefix {
        Some((rows, stored)) => {
            let copied = stored.min(levels) + 1;
            h[..copied * n].copy_from_slice(&rows[..copied * n]);
            copied
        }
        None => 0,
    };
    for k in first..=levels {
        let fit = fit_at(k);
        let (done, row) = h.split_at_mut(k * n);
        let row = &mut row[..n];
        let below = |j: i64, w: usize| -> f32 {
            if j >= 0 {
                done[j as usize * n + w]
            } else {
                floor[w]
            }
        };
        // Levels below k are final; level-k terms start at +∞.
        let relax = |v: usize, row: &[f32], give_up: bool| -> f32 {
            let mut best = f32::INFINITY;
            let (a, b) = (edge_start[v], edge_start[v + 1]);
            for (&w, &reduced) in edge_to[a..b].iter().zip(&edge_reduced[a..b]) {
                let w = w as usize;
                let j = k as i64 - covers[w];
                let first = below(j, w);
                let second = if j + 1 < k as i64 {
                    below(j + 1, w)
                } else if give_up {
                    least
                } else {
                    row[w]
                };
                let total = reduced + fit.at(w) + first.min(second);
                if total < best {
                    best = total;
                }
            }
            best
        };
        // First pass, with level k's own terms at +∞: an edge v → w adds to its
        // reduced cost a term that depends on w alone (w's fitness bound and the
        // smaller of its two levels below), so that term is computed once per
        // vertex and each edge reads one value of it.
        // By task of vertices and, within it, by cover, so that each cover's two rows
        // below are read in order (the ~10 rows a level reads, interleaved vertex by
        // vertex, were most of this pass's time on large graphs).
        let task = |(i, out): (usize, &mut [f32])| {
            let from = i * TASK_VERTICES;
            for (cover, ws) in &by_cover[i] {
                let j = k as i64 - cover;
                let row_of = |j: i64| -> &[f32] {
                    if j >= 0 {
                        &done[j as usize * n..(j as usize + 1) * n]
                    } else {
                        &floor
                    }
                };
                let first = row_of(j);
                let second = (j + 1 < k as i64).then(|| row_of(j + 1));
                for &w in ws {
                    let w = w as usize;
                    let below = match second {
                        Some(second) => first[w].min(second[w]),
                        None => first[w],
                    };
                    out[w - from] = fit.at(w) + below;
                }
            }
        };
        if n >= PARALLEL_VERTICES {
            terms.par_chunks_mut(TASK_VERTICES).enumerate().for_each(task);
        } else {
            terms.chunks_mut(TASK_VERTICES).enumerate().for_each(task);
        }
        slabs.least(&terms, row, n >= PARALLEL_VERTICES);
        // A vertex advancing at most Δ can leave the remaining length on level k
        // itself: those rows are relaxed until they stop changing (Bellman-Ford from
        // +∞). If that takes too long, a strict build gives up; otherwise (reduced
        // costs ≥ 0) the level-k term is bounded by the least J can be instead, which
        // is weaker but still admissible.
        for pass in 1..=LEVEL_PASSES {
            let give_up = pass == LEVEL_PASSES;
            if give_up && strict {
                return None;
            }
            let mut changed = false;
            for &v in &in_level {
                let best = relax(v, row, give_up);
                if best < row[v] || give_up {
                    changed |= best != row[v];
                    row[v] = best;
                }
            }
            if !changed {
                break;
            }
        }
    }
    Some(h)
}

/// The cells of the last table dropped ([`recycle`]), for the next to reuse: the windows
/// of a long plan build tables of one size one after the other, and a fresh allocation of
/// one (160 MB on the 100k-primitive graph) is mapped and zeroed by the kernel page by
/// page as its levels are written (100k graph, 200 m wander: 4.47 → 3.95 s, median of 3).
static SPARE: Mutex<Vec<f32>> = Mutex::new(Vec::new());

/// `len` cells for a table, in the spare's allocation if it is large enough, whose
/// values are left as they are (zero, or a dropped table's): [`fill`] writes every cell,
/// so zeroing them first would only cost a pass over 160 MB.
fn table_cells(len: usize) -> Vec<f32> {
    let spare = SPARE.lock().map(|mut s| std::mem::take(&mut *s)).unwrap_or_default();
    if spare.capacity() < len {
        return zeroed_cells(len);
    }
    let mut cells = spare;
    cells.truncate(len);
    cells.resize(len, 0.0);
    cells
}

/// Allocations from this many bytes ask for transparent huge pages ([`zeroed_cells`]).
const HUGE_FROM: usize = 16 << 20;

/// `len` zeroed cells in a new allocation, which, from [`HUGE_FROM`] bytes on Linux, asks
/// the kernel for transparent huge pages before it is written (`madvise(MADV_HUGEPAGE)`;
/// where the system gives none on request, nothing changes). A table and its per-level
/// bounds are 160 MB each on the 100k-primitive graph: in 4 kB pages, 80k page faults
/// and as many TLB entries (100k graph, sine 40 m: 2.18, 1.98, 2.58 → 2.05, 1.82, 2.23 s
/// with huge pages, alternating). The zeros come from the allocator as zeroed memory
/// (`calloc`: a large one is fresh pages, zero without being written), so the pages are
/// first touched where the cells are first written, on the threads that write them,
/// not by one thread clearing them all beforehand.
pub(crate) fn zeroed_cells(len: usize) -> Vec<f32> {
    let mut cells = vec![0.0f32; len];
    advise_huge_pages(&mut cells);
    cells
}

#[cfg(target_os = "linux")]
fn advise_huge_pages(cells: &mut Vec<f32>) {
    const PAGE: usize = 4096;
    let bytes = cells.capacity() * std::mem::size_of::<f32>();
    if bytes < HUGE_FROM {
        return;
    }
    let start = cells.as_mut_ptr() as usize;
    let (first, end) = (start.next_multiple_of(PAGE), (start + bytes) / PAGE * PAGE);
    if end > first {
        // SAFETY: [first, end) lies inside this vector's own allocation, which nothing else
        // refers to; MADV_HUGEPAGE changes only how the kernel backs those pages, never
        // what they hold, and where it fails (no transparent huge pages) nothing changes.
        unsafe { libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE) };
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages(_: &mut Vec<f32>) {}

/// Keeps a dropped table's cells for the next [`fill`] (the larger of them and the spare).
pub(crate) fn recycle(cells: Vec<f32>) {
    if let Ok(mut spare) = SPARE.lock() {
        if cells.capacity() > spare.capacity() {
            *spare = cells;
        }
    }
}

/// Vertices side by side in a slab of [`Slabs`] (one vector of `f32`s with AVX2).
const LANES: usize = 8;
/// Vertices per task of a level's first pass (a multiple of [`LANES`]).
const TASK_VERTICES: usize = 1024;

/// The edges of [`fill`]'s first pass, laid out so that it runs over vertices in lanes:
/// the first `width` edges of every vertex (`width` the degree of nine vertices in ten)
/// in slabs of [`LANES`] vertices, slot by slot, each slab one contiguous stretch, and
/// slots past a vertex's degree costing +∞; the edges past `width` of the vertices in
/// `over` in compressed rows. The first pass then reads each slab's edges once, in order,
/// with no per-vertex loop. Before, each vertex took a call, 8-edge lanes, a scalar tail
/// and a horizontal minimum: on the 100k-primitive tiled graph, whose vertices have 20 or
/// 21 edges, that was 14 % slower on the 200 m wander (medians of three;
/// docs/DECISIONS.md, "The table's first pass in slabs").
struct Slabs {
    width: usize,
    to: Vec<u32>,
    reduced: Vec<f32>,
    over: Vec<usize>,
    rest: Vec<(usize, usize)>,
    edge_to: Vec<u32>,
    edge_reduced: Vec<f32>,
}

impl Slabs {
    /// Slabs of the compressed rows `start`, `to`, `reduced` (kept, for the edges past
    /// `width` and for the relaxation within a level).
    fn new(start: &[usize], to: Vec<u32>, reduced: Vec<f32>) -> Slabs {
        let n = start.len() - 1;
        let degree = |v: usize| start[v + 1] - start[v];
        let mut degrees: Vec<usize> = (0..n).map(degree).collect();
        degrees.sort_unstable();
        let width = degrees.get(n * 9 / 10).copied().unwrap_or(0).max(1);
        let slabs = n.div_ceil(LANES);
        let mut slab = Slabs {
            width,
            to: vec![0; slabs * width * LANES],
            reduced: vec![f32::INFINITY; slabs * width * LANES],
            over: Vec::new(),
            rest: Vec::new(),
            edge_to: Vec::new(),
            edge_reduced: Vec::new(),
        };
        for v in 0..n {
            let (a, b) = (start[v], start[v + 1]);
            for e in 0..(b - a).min(width) {
                let at = ((v / LANES) * width + e) * LANES + v % LANES;
                slab.to[at] = to[a + e];
                slab.reduced[at] = reduced[a + e];
            }
            if b - a > width {
                slab.over.push(v);
                slab.rest.push((a + width, b));
            }
        }
        (slab.edge_to, slab.edge_reduced) = (to, reduced);
        slab
    }

    /// Into `row`, every vertex's least `reduced + terms[to]` over its edges (+∞ for none),
    /// in tasks over the vertices if `parallel`.
    fn least(&self, terms: &[f32], row: &mut [f32], parallel: bool) {
        let per_task = TASK_VERTICES * self.width;
        let task = |(i, out): (usize, &mut [f32])| {
            let edges = i * per_task..((i + 1) * per_task).min(self.to.len());
            least_in_slabs(self.width, &self.to[edges.clone()], &self.reduced[edges], terms, out);
        };
        let through = |&(a, b): &(usize, usize)| least_through(&self.edge_to[a..b], &self.edge_reduced[a..b], terms);
        if parallel {
            row.par_chunks_mut(TASK_VERTICES).enumerate().for_each(task);
            let rest: Vec<f32> = self.rest.par_iter().map(through).collect();
            self.over.iter().zip(rest).for_each(|(&v, r)| row[v] = row[v].min(r));
        } else {
            row.chunks_mut(TASK_VERTICES).enumerate().for_each(task);
            self.over.iter().zip(&self.rest).for_each(|(&v, r)| row[v] = row[v].min(through(r)));
        }
    }
}

with_avx2! {
    /// Into `out`, for each vertex of these slabs (`width` edge slots each), the least
    /// `reduced[i] + ahead[to[i]]` over its slots: [`Slabs::least`]'s loop, in lanes of
    /// vertices.
    fn least_in_slabs(width: usize, to: &[u32], reduced: &[f32], ahead: &[f32], out: &mut [f32]) -> () = least_in_slabs_lanes;
}

#[inline(always)]
fn least_in_slabs_lanes(width: usize, to: &[u32], reduced: &[f32], ahead: &[f32], out: &mut [f32]) {
    // Indices clamped to the last (every target is a vertex, so this changes none): the
    // loads then need no bounds checks.
    let Some(last) = ahead.len().checked_sub(1) else {
        out.fill(f32::INFINITY);
        return;
    };
    let last = last.min(u32::MAX as usize) as u32;
    let slab = width * LANES;
    for ((cells, t), r) in out.chunks_mut(LANES).zip(to.chunks_exact(slab)).zip(reduced.chunks_exact(slab)) {
        let mut acc = [f32::INFINITY; LANES];
        for (t, r) in t.chunks_exact(LANES).zip(r.chunks_exact(LANES)) {
            let mut x = [0.0f32; LANES];
            for l in 0..LANES {
                x[l] = ahead[t[l].min(last) as usize];
            }
            for l in 0..LANES {
                let y = r[l] + x[l];
                acc[l] = if y < acc[l] { y } else { acc[l] };
            }
        }
        cells.copy_from_slice(&acc[..cells.len()]);
    }
}

with_avx2! {
    /// The least `reduced[i] + ahead[to[i]]` (+∞ for no edges): the first pass of a level
    /// of [`fill`] for one vertex, in eight lanes (the minimum is the same in any order).
    fn least_through(to: &[u32], reduced: &[f32], ahead: &[f32]) -> f32 = least_through_lanes;
}

#[inline(always)]
fn least_through_lanes(to: &[u32], reduced: &[f32], ahead: &[f32]) -> f32 {
    const LANES: usize = 8;
    let mut acc = [f32::INFINITY; LANES];
    let (to_chunks, reduced_chunks) = (to.chunks_exact(LANES), reduced.chunks_exact(LANES));
    let (to_rest, reduced_rest) = (to_chunks.remainder(), reduced_chunks.remainder());
    for (t, r) in to_chunks.zip(reduced_chunks) {
        let mut x = [0.0f32; LANES];
        for l in 0..LANES {
            x[l] = ahead[t[l] as usize];
        }
        for l in 0..LANES {
            let y = r[l] + x[l];
            acc[l] = if y < acc[l] { y } else { acc[l] };
        }
    }
    let mut best = acc.iter().copied().fold(f32::INFINITY, f32::min);
    for (&t, &r) in to_rest.iter().zip(reduced_rest) {
        best = best.min(r + ahead[t as usize]);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The slabs' least over every vertex's edges is the plain least, bit for bit: for
    /// degrees 0–40 (slots padded, edges past the width in compressed rows), vertex counts
    /// that are not a whole number of slabs or of tasks, in one task and in many.
    #[test]
    fn the_slabs_least_is_every_vertexs_plain_least() {
        let mut uniform = crate::testing::uniform(0xbb67_ae85_84ca_a73b);
        for n in [0, 1, 7, 9, 300, 2 * TASK_VERTICES + 13] {
            let terms: Vec<f32> = (0..n).map(|_| uniform(-3.0, 3.0) as f32).collect();
            let mut start = vec![0];
            let (mut to, mut reduced) = (Vec::new(), Vec::new());
            for v in 0..n {
                let degree = if v % 5 == 0 { uniform(0.0, 40.99) as usize } else { 20 + v % 2 };
                for _ in 0..degree {
                    to.push(uniform(0.0, n as f64 - 0.01) as u32);
                    reduced.push(uniform(0.0, 2.0) as f32);
                }
                start.push(to.len());
            }
            let plain: Vec<f32> = (0..n)
                .map(|v| {
                    (start[v]..start[v + 1]).map(|e| reduced[e] + terms[to[e] as usize]).fold(f32::INFINITY, f32::min)
                })
                .collect();
            let slabs = Slabs::new(&start, to, reduced);
            for parallel in [false, true] {
                let mut row = vec![0.0f32; n];
                slabs.least(&terms, &mut row, parallel);
                let bits = |r: &[f32]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&row), bits(&plain), "{n} vertices, parallel {parallel}");
            }
        }
    }

    /// The eight-lane least over a vertex's edges is the plain one, for any number of
    /// edges (whole lanes and a remainder).
    #[test]
    fn the_least_through_a_vertexs_edges_is_the_plain_least() {
        let mut uniform = crate::testing::uniform(0x6a09_e667_f3bc_c908);
        let ahead: Vec<f32> = (0..50).map(|_| uniform(-3.0, 3.0) as f32).collect();
        for len in 0..40 {
            let to: Vec<u32> = (0..len).map(|_| uniform(0.0, 49.99) as u32).collect();
            let reduced: Vec<f32> = (0..len).map(|_| uniform(0.0, 2.0) as f32).collect();
            let plain = to.iter().zip(&reduced).map(|(&w, &r)| r + ahead[w as usize]).fold(f32::INFINITY, f32::min);
            assert_eq!(least_through(&to, &reduced, &ahead).to_bits(), plain.to_bits(), "{len} edges");
        }
    }
}
