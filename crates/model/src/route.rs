//! Routes on the ground plane: the one place routes are parsed and evaluated.
//!
//! A route is a curve on the ground, in metres, in mps' canonical frame: points are
//! `(x, z)` pairs (a [`DVec2`] whose `y` field holds z), y is up. docs/CLI.md#routes fixes the
//! accepted forms (parsed by [`Route::parse`]):
//!
//! - `line:length=L` runs from (0, 0) to (0, L).
//! - `circle:radius=R[,turns=T][,direction=ccw|cw]` is p(θ) = (R − R cos θ, R sin θ),
//!   θ ∈ [0, 2π·T]: it starts at the origin heading +z, centre (R, 0); `cw` mirrors x
//!   (centre (−R, 0)).
//! - `sine:amplitude=A,wavelength=W,length=L` is p(u) = (A sin(2πu/W), u), u ∈ [0, L].
//! - `polyline:x,z;x,z;…` runs through the points, its corners rounded by small arcs.
//! - anything else is a path to a JSON file `{"points": [[x, z], …], "closed": false}`
//!   ([`Route::from_json_file`]); `closed: true` adds the first point again at the end.
//!
//! # Representation
//!
//! Every route is stored as one dense polyline of vertices, each with its exact arc
//! length `s` from the start and the exact heading of the curve there. Analytic curves
//! are sampled by their parameter finely enough that every chord stays within
//! [`SAGITTA_M`] (0.1 mm) of the curve, so positions are accurate to well under 1 mm;
//! arc lengths are the curve's own (Rθ on arcs, Simpson's rule on the sine), not chord
//! sums, so `length_m()` of `circle:radius=R` is 2πR to rounding. Between vertices a
//! position is interpolated along the chord and the heading linearly, so the tangent is
//! continuous and the curvature is constant on each piece.
//!
//! Polyline corners are rounded by a circular fillet tangent to both segments: nominal
//! radius [`FILLET_RADIUS_M`] (0.5 m, about a walker's tightest comfortable turn) for a
//! corner of 90° or more; a gentler corner of φ gets the radius whose arc is as long as a
//! quarter turn on the nominal one (r = 0.5 m × (π/2)/φ, [`GENTLE_TURN_RAD`]), so that a
//! polyline sampled from a smooth curve (a route drawn by hand, a figure-eight given as
//! points) keeps that curve's curvature instead of becoming straight pieces joined by
//! tight 0.5 m bends. Either radius is made smaller where needed so that the fillet uses
//! at most [`FILLET_SHARE`] (half) of the shorter adjacent segment — two fillets on one
//! segment then at most meet, and on a densely sampled curve they do, leaving a chain of
//! arcs. Each fillet ends exactly on its outgoing segment, so that rounding errors cannot
//! build up along thousands of short pieces. The first and last points are never moved
//! (a closed polyline's start is a corner that stays sharp: the avatar starts there). A
//! hairpin corner (turning [`HAIRPIN_RAD`], 150°, or more, a 180° reversal included) is
//! turned around by a loop instead: a short arc away from the turn, a long one of radius
//! [`FILLET_RADIUS_M`] (at most the shorter adjacent segment's length) around the corner
//! point, a short one back, symmetric about the corner's bisector and leaving and
//! rejoining the segments at most that radius and half the shorter segment from the
//! corner, so the route still reaches the corner and its heading stays continuous (a
//! walker turning back walks such a loop).
//!
//! # Conventions
//!
//! Headings follow [`crate::rotation::yaw_of`]: the angle from +z towards +x,
//! `atan2(dx, dz)`, in radians. Curvature is `d(heading)/ds`: positive for a turn
//! towards +x from +z, which is a left (counter-clockwise seen from above) turn; the
//! default circle has curvature +1/R.
//!
//! ```
//! use mps_model::route::Route;
//! let r = Route::parse("circle:radius=3").unwrap();
//! assert!((r.length_m() - 6.0 * std::f64::consts::PI).abs() < 1e-9);
//! assert_eq!(r.spec(), "circle:radius=3,turns=1,direction=ccw");
//! let top = r.point_at(r.length_m() / 2.0);
//! assert!((top.x - 6.0).abs() < 1e-3 && top.y.abs() < 1e-3);
//! let (s, d) = r.project([6.5, 0.0], None);
//! assert!((s - 3.0 * std::f64::consts::PI).abs() < 1e-3 && (d - 0.5).abs() < 1e-3);
//! assert!(Route::parse("circle:radius=-1").unwrap_err().to_string().contains("radius > 0"));
//! ```

mod build;
mod parse;
#[cfg(test)]
mod tests;

use crate::rotation::wrap_angle;
pub use glam::DVec2;
use std::path::{Path, PathBuf};

/// Largest distance allowed between a chord of the stored polyline and the true curve.
pub const SAGITTA_M: f64 = 1e-4;
/// Nominal radius of the arc that rounds a polyline corner.
pub const FILLET_RADIUS_M: f64 = 0.5;
/// Largest share of the shorter adjacent segment a corner's fillet may take.
pub const FILLET_SHARE: f64 = 0.5;
/// Corners turning less than this get a fillet radius of [`FILLET_RADIUS_M`] ×
/// `GENTLE_TURN_RAD / φ`: every fillet's arc is at least a quarter turn of the nominal
/// radius long (0.785 m), where the segments leave room.
pub const GENTLE_TURN_RAD: f64 = std::f64::consts::FRAC_PI_2;
/// Corners turning by this much or more (a hairpin, up to a 180° reversal) are not
/// filleted but turned around by a loop of radius [`FILLET_RADIUS_M`] that reaches past
/// the corner point (`build::hairpin`): a fillet tangent to two nearly opposite segments
/// touches them far from the corner (t = r·tan(φ/2), 9.5 m for a 174° turn at r = 0.5 m),
/// so it either cut the corner off by metres or, shrunk to fit, turned on the spot.
pub const HAIRPIN_RAD: f64 = 5.0 * std::f64::consts::PI / 6.0;
/// Default half-width (arc length) of the window a hinted [`Route::project`] searches.
pub const PROJECT_WINDOW_M: f64 = 2.0;
/// A hinted projection also stops where the route has turned this far from the hint's
/// heading: less than π either way, so a window never reaches another lap of a circle
/// or the other branch of a figure-eight's crossing.
pub const PROJECT_WINDOW_TURN_RAD: f64 = 0.75 * std::f64::consts::PI;
/// Most vertices a route may need; beyond this a route is refused as too long.
pub const MAX_VERTICES: usize = 1_000_000;
/// Largest coordinate or length accepted in a route (1,000 km).
pub const MAX_EXTENT_M: f64 = 1e6;

/// Distances this close count as equal when choosing between projections.
const TIE_M: f64 = 1e-6;
/// Segments per leaf box of the projection tree.
const LEAF_SEGMENTS: usize = 16;

/// Why a route could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RouteError {
    /// A route spec (or a file's content) that does not describe a usable route; the
    /// message says what was expected, e.g. `circle route needs radius > 0, got -1`.
    #[error("{0}")]
    Invalid(String),
    /// A route file that could not be read, parsed or used.
    #[error("route file {}: {message}", path.display())]
    File {
        /// The file, as given.
        path: PathBuf,
        /// What went wrong, with the line and column for JSON syntax errors.
        message: String,
    },
}

/// One stretch of a route's `"segments"` (JSON routes): from the previous stretch's end
/// (or 0) to `to_m` metres along the route, with the style (a clip label) and the speed
/// asked for there; a missing field inherits the command line's (`mps plan --style`,
/// `--speed`). Beyond the last stretch the command line's hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Where the stretch ends, metres of arc length.
    pub to_m: f64,
    /// The style, a clip label.
    pub style: Option<String>,
    /// The mean root speed, metres per second.
    pub speed_m_per_s: Option<f64>,
}

/// An arc-length parametrised route on the ground plane (see the module docs).
#[derive(Debug, Clone)]
pub struct Route {
    segments: Vec<Segment>,
    spec: String,
    points: Vec<DVec2>,
    arc_m: Vec<f64>,
    heading_rad: Vec<f64>,
    tree: BoxTree,
}

impl Route {
    /// Parses a route spec of docs/CLI.md#routes (see the module docs); text that is not one of the
    /// built-in shapes is read as a path to a JSON route file.
    pub fn parse(spec: &str) -> Result<Route, RouteError> {
        parse::parse(spec)
    }

    /// Parses a built-in shape's spec only (never a file): for route text stored in an
    /// artifact, which is always a canonical spec ([`Route::spec`]), so reading an
    /// artifact never opens a file it names.
    pub fn parse_spec(spec: &str) -> Result<Route, RouteError> {
        parse::parse_spec(spec)
    }

    /// Reads a JSON route file `{"points": [[x, z], ...], "closed": false}`.
    pub fn from_json_file(path: impl AsRef<Path>) -> Result<Route, RouteError> {
        parse::from_json_file(path.as_ref())
    }

    /// Builds a route from stored vertices (arc lengths non-decreasing, starting at 0).
    fn from_vertices(spec: String, points: Vec<DVec2>, arc_m: Vec<f64>, heading_rad: Vec<f64>) -> Route {
        let tree = BoxTree::new(&points);
        Route { segments: Vec::new(), spec, points, arc_m, heading_rad, tree }
    }

    /// The stretches of a JSON route's `"segments"`, in order (empty for other routes):
    /// checked to end at strictly increasing positions, none beyond the route's length,
    /// with positive finite speeds and non-empty styles.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The canonical text of this route: a spec that [`Route::parse`] turns back into the
    /// same route, with every key spelled out (`circle:radius=3,turns=1,direction=ccw`).
    /// A JSON file's route is given as the equivalent `polyline:` spec, so the text
    /// depends on the route, never on the file's path: use it in fingerprints.
    pub fn spec(&self) -> &str {
        &self.spec
    }

    /// Total arc length, metres.
    pub fn length_m(&self) -> f64 {
        *self.arc_m.last().unwrap_or(&0.0)
    }

    /// The first point.
    pub fn start(&self) -> DVec2 {
        self.points[0]
    }

    /// The last point.
    pub fn end(&self) -> DVec2 {
        *self.points.last().unwrap_or(&self.points[0])
    }

    /// True if the route ends where it starts (within 1 µm): a whole number of circle
    /// turns, a closed JSON route, a polyline back to its first point.
    pub fn is_closed(&self) -> bool {
        self.start().distance(self.end()) < TIE_M
    }

    /// The stored polyline (dense, with corners rounded), for drawing.
    pub fn polyline(&self) -> &[DVec2] {
        &self.points
    }

    /// The point at arc length `s_m` (clamped to `[0, length]`).
    pub fn point_at(&self, s_m: f64) -> DVec2 {
        let (i, t) = self.locate(s_m);
        self.points[i].lerp(self.points[i + 1], t)
    }

    /// The heading (yaw, radians, in `(−π, π]`) of the route's tangent at `s_m`.
    pub fn heading_at(&self, s_m: f64) -> f64 {
        wrap_angle(self.heading_unwrapped_at(s_m))
    }

    /// The heading at `s_m` without wrapping: continuous along the route, so that
    /// `heading_unwrapped_at(L) − heading_unwrapped_at(0)` is the total signed turning
    /// (2π·turns on a `ccw` circle).
    pub fn heading_unwrapped_at(&self, s_m: f64) -> f64 {
        let (i, t) = self.locate(s_m);
        let (h0, h1) = (self.heading_rad[i], self.heading_rad[i + 1]);
        h0 + (h1 - h0) * t
    }

    /// The unit tangent at `s_m`, `(sin h, cos h)` for heading `h`.
    pub fn tangent_at(&self, s_m: f64) -> DVec2 {
        let h = self.heading_unwrapped_at(s_m);
        DVec2::new(h.sin(), h.cos())
    }

    /// Signed curvature (1/m) at `s_m`: `d(heading)/ds`, positive turning left
    /// (towards +x when heading +z). Constant on each stored piece.
    pub fn curvature_at(&self, s_m: f64) -> f64 {
        let (i, _) = self.locate(s_m);
        let ds = self.arc_m[i + 1] - self.arc_m[i];
        (self.heading_rad[i + 1] - self.heading_rad[i]) / ds
    }

    /// The nearest point of the route to `p`: `(s, distance)`, both in metres.
    ///
    /// Without a hint the whole route is searched (through a box tree, O(log n) in
    /// practice); among positions equally near (within 1 µm), the earliest wins, so the
    /// start of a closed route projects to `s = 0`, not to its end.
    ///
    /// With a hint (usually the previous frame's `s`), only a window around it is
    /// searched: [`PROJECT_WINDOW_M`] of arc either way, cut short where the route has
    /// turned more than [`PROJECT_WINDOW_TURN_RAD`] from its heading at the hint. A
    /// point tracked frame by frame therefore stays on its own lap of a multi-turn
    /// circle and on its own branch at a figure-eight's crossing. Among equally near
    /// positions the one nearest the hint wins.
    pub fn project(&self, p: impl Into<DVec2>, hint_s: Option<f64>) -> (f64, f64) {
        match hint_s {
            None => self.project_global(p.into()),
            Some(h) => self.project_near(p, h, PROJECT_WINDOW_M),
        }
    }

    /// Like a hinted [`Route::project`] with a window of `window_m` either side of
    /// `hint_s` (still cut short by [`PROJECT_WINDOW_TURN_RAD`]). A NaN hint searches
    /// the whole route.
    pub fn project_near(&self, p: impl Into<DVec2>, hint_s: f64, window_m: f64) -> (f64, f64) {
        let p = p.into();
        if hint_s.is_nan() {
            return self.project_global(p);
        }
        let window_m = window_m.max(0.0);
        let hint = hint_s.clamp(0.0, self.length_m());
        let (i0, _) = self.locate(hint);
        let h_hint = self.heading_unwrapped_at(hint);
        let inside = |k: usize| {
            (self.arc_m[k] - hint).abs() <= window_m && (self.heading_rad[k] - h_hint).abs() <= PROJECT_WINDOW_TURN_RAD
        };
        let (lo, hi) = (hint - window_m, hint + window_m);
        let mut best = Best::new();
        let key = |s: f64| (s - hint).abs();
        // Forward: segments i0, i0+1, … while their first vertex is inside the window.
        for k in i0..self.pieces() {
            if k > i0 && !inside(k) {
                break;
            }
            let (d, s) = self.project_segment(k, p, lo, hi);
            best.offer(d, s, key(s));
        }
        // Backward: segments i0−1, i0−2, … while their last vertex is inside.
        for k in (0..i0).rev() {
            if !inside(k + 1) {
                break;
            }
            let (d, s) = self.project_segment(k, p, lo, hi);
            best.offer(d, s, key(s));
        }
        (best.s, best.d)
    }

    fn project_global(&self, p: DVec2) -> (f64, f64) {
        let mut best = Best::new();
        self.tree.search(p, &mut best, |k, best| {
            let end = ((k + 1) * LEAF_SEGMENTS).min(self.pieces());
            for seg in k * LEAF_SEGMENTS..end {
                let (d, s) = self.project_segment(seg, p, 0.0, f64::INFINITY);
                best.offer(d, s, s);
            }
        });
        (best.s, best.d)
    }

    /// Number of stored segments (vertices − 1, at least 1).
    fn pieces(&self) -> usize {
        self.points.len() - 1
    }

    /// Distance from `p` to segment `k`, restricted to arc lengths in `[lo, hi]`, and the
    /// arc length of the nearest point. The nearest point of a chord, not of the curve:
    /// for a point at distance d from a curved route its `s` can be off by about d times
    /// half the chord's turning (d · 0.008 on a 3 m circle), its distance by the sagitta.
    fn project_segment(&self, k: usize, p: DVec2, lo: f64, hi: f64) -> (f64, f64) {
        let (a, b) = (self.points[k], self.points[k + 1]);
        let (s0, s1) = (self.arc_m[k], self.arc_m[k + 1]);
        let ab = b - a;
        let len2 = ab.length_squared();
        let mut t = if len2 > 0.0 { (p - a).dot(ab) / len2 } else { 0.0 };
        if s1 > s0 {
            t = t.clamp((lo - s0) / (s1 - s0), (hi - s0) / (s1 - s0));
        }
        let t = t.clamp(0.0, 1.0);
        let q = a + ab * t;
        (p.distance(q), s0 + t * (s1 - s0))
    }

    /// The segment holding arc length `s_m` (clamped) and the fraction along it. Never a
    /// zero-length segment (those only sit at a reversal, between two vertices of one
    /// arc length, and the search steps over them).
    fn locate(&self, s_m: f64) -> (usize, f64) {
        let s = if s_m.is_nan() { 0.0 } else { s_m.clamp(0.0, self.length_m()) };
        let after = self.arc_m.partition_point(|&a| a <= s);
        let i = after.clamp(1, self.pieces()) - 1;
        let ds = self.arc_m[i + 1] - self.arc_m[i];
        let t = if ds > 0.0 { ((s - self.arc_m[i]) / ds).clamp(0.0, 1.0) } else { 0.0 };
        (i, t)
    }
}

/// The best projection found so far: smallest distance, ties (within [`TIE_M`]) broken
/// by the smaller `key`.
struct Best {
    d: f64,
    s: f64,
    key: f64,
}

impl Best {
    fn new() -> Best {
        Best { d: f64::INFINITY, s: 0.0, key: f64::INFINITY }
    }

    fn offer(&mut self, d: f64, s: f64, key: f64) {
        if d < self.d - TIE_M || (d <= self.d + TIE_M && key < self.key) {
            *self = Best { d, s, key };
        }
    }
}

/// An axis-aligned box on the ground.
#[derive(Debug, Clone, Copy)]
struct Aabb {
    lo: DVec2,
    hi: DVec2,
}

impl Aabb {
    fn union(self, o: Aabb) -> Aabb {
        Aabb { lo: self.lo.min(o.lo), hi: self.hi.max(o.hi) }
    }

    /// Distance from `p` to the box (0 inside).
    fn distance(&self, p: DVec2) -> f64 {
        (self.lo - p).max(p - self.hi).max(DVec2::ZERO).length()
    }
}

/// A bounding-box tree over runs of consecutive segments, for the global projection:
/// `levels[0][k]` bounds segments `k·16 .. (k+1)·16`, each higher level merges pairs,
/// and the last level is one box. Searched branch-and-bound, nearest box first.
#[derive(Debug, Clone)]
struct BoxTree {
    levels: Vec<Vec<Aabb>>,
}

impl BoxTree {
    fn new(points: &[DVec2]) -> BoxTree {
        let segments = points.len().saturating_sub(1).max(1);
        let leaves: Vec<Aabb> = (0..segments.div_ceil(LEAF_SEGMENTS))
            .map(|k| {
                let end = ((k + 1) * LEAF_SEGMENTS + 1).min(points.len());
                let run = &points[k * LEAF_SEGMENTS..end];
                run.iter().fold(Aabb { lo: run[0], hi: run[0] }, |b, &p| b.union(Aabb { lo: p, hi: p }))
            })
            .collect();
        let mut levels = vec![leaves];
        while levels.last().is_some_and(|l| l.len() > 1) {
            let below = levels.last().unwrap_or(&Vec::new()).clone();
            let up = below.chunks(2).map(|c| c.iter().skip(1).fold(c[0], |b, x| b.union(*x))).collect();
            levels.push(up);
        }
        BoxTree { levels }
    }

    /// Visits the leaves that may hold a point nearer to `p` than `best` (plus the tie
    /// tolerance), nearest first, calling `leaf(k, best)` on each. The explicit stack
    /// holds at most one pending sibling per level, so a fixed array suffices.
    fn search(&self, p: DVec2, best: &mut Best, mut leaf: impl FnMut(usize, &mut Best)) {
        let mut stack = [(0usize, 0usize, 0.0f64); 64];
        let top = self.levels.len() - 1;
        stack[0] = (top, 0, self.levels[top][0].distance(p));
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let (level, k, d) = stack[len];
            if d > best.d + TIE_M {
                continue;
            }
            if level == 0 {
                leaf(k, best);
                continue;
            }
            let below = &self.levels[level - 1];
            let mut kids = [(2 * k, f64::INFINITY), (2 * k + 1, f64::INFINITY)];
            for kid in kids.iter_mut().filter(|kid| kid.0 < below.len()) {
                kid.1 = below[kid.0].distance(p);
            }
            // Push the farther child first so the nearer one is searched first.
            if kids[1].1 > kids[0].1 {
                kids.swap(0, 1);
            }
            for (c, dc) in kids {
                if dc.is_finite() {
                    stack[len] = (level - 1, c, dc);
                    len += 1;
                }
            }
        }
    }
}
