//! Sampling the route shapes into the dense arc-length parametrised polyline.

use super::{
    DVec2, Route, RouteError, FILLET_RADIUS_M, FILLET_SHARE, GENTLE_TURN_RAD, HAIRPIN_RAD, MAX_VERTICES, SAGITTA_M,
};
use crate::rotation::wrap_angle;
use std::f64::consts::{PI, TAU};

/// Largest heading change across one stored piece of an arc, whatever its radius.
const MAX_STEP_RAD: f64 = PI / 32.0;
/// Points closer than this are the same point.
pub(super) const SAME_POINT_M: f64 = 1e-9;
/// The shortest route built, metres.
pub const MIN_LENGTH_M: f64 = 1e-3;
/// A corner turning by less than this is straight through.
const STRAIGHT_RAD: f64 = 1e-6;

/// A route shape with its numbers checked by the parser.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Shape {
    /// From (0, 0) to (0, length).
    Line { length_m: f64 },
    /// p(θ) = (R − R cos θ, R sin θ), mirrored in x when clockwise.
    Circle { radius_m: f64, turns: f64, ccw: bool },
    /// p(u) = (A sin(2πu/W), u) for u in [0, L].
    Sine { amplitude_m: f64, wavelength_m: f64, length_m: f64 },
    /// Distinct consecutive points, at least two.
    Polyline { points: Vec<DVec2> },
}

impl Shape {
    /// The canonical spec text (see [`Route::spec`]).
    pub(super) fn canonical(&self) -> String {
        match self {
            Shape::Line { length_m } => format!("line:length={}", num(*length_m)),
            Shape::Circle { radius_m, turns, ccw } => format!(
                "circle:radius={},turns={},direction={}",
                num(*radius_m),
                num(*turns),
                if *ccw { "ccw" } else { "cw" }
            ),
            Shape::Sine { amplitude_m, wavelength_m, length_m } => format!(
                "sine:amplitude={},wavelength={},length={}",
                num(*amplitude_m),
                num(*wavelength_m),
                num(*length_m)
            ),
            Shape::Polyline { points } => {
                let pts: Vec<String> = points.iter().map(|p| format!("{},{}", num(p.x), num(p.y))).collect();
                format!("polyline:{}", pts.join(";"))
            }
        }
    }

    /// Samples the shape into a route.
    pub(super) fn build(&self) -> Result<Route, RouteError> {
        let mut path = PathBuilder::new();
        match self {
            Shape::Line { length_m } => {
                path.start(DVec2::ZERO, 0.0);
                path.line_to(DVec2::new(0.0, *length_m));
            }
            Shape::Circle { radius_m, turns, ccw } => {
                let sweep = TAU * turns * if *ccw { 1.0 } else { -1.0 };
                check_vertices("circle", arc_steps(sweep, *radius_m))?;
                path.start(DVec2::ZERO, 0.0);
                path.arc(sweep, *radius_m);
            }
            Shape::Sine { amplitude_m, wavelength_m, length_m } => {
                sample_sine(&mut path, *amplitude_m, *wavelength_m, *length_m)?
            }
            Shape::Polyline { points } => fillet_polyline(&mut path, points)?,
        }
        // Shorter than a millimetre is no route to walk (a circle of radius 10⁻³⁰⁰ m was
        // planned as a few frames of walking on the spot).
        if path.arc_m.len() < 2 || path.length_m() < MIN_LENGTH_M {
            return Err(RouteError::Invalid(format!(
                "a route needs a length of at least {MIN_LENGTH_M} m, this one is {:.1e} m",
                path.length_m()
            )));
        }
        Ok(Route::from_vertices(self.canonical(), path.points, path.arc_m, path.heading_rad))
    }
}

/// A number as the canonical text writes it: Rust's shortest round-trip decimal, with
/// −0 written as 0.
fn num(x: f64) -> String {
    format!("{}", if x == 0.0 { 0.0 } else { x })
}

fn check_vertices(shape: &str, n: f64) -> Result<(), RouteError> {
    if n > MAX_VERTICES as f64 {
        return Err(RouteError::Invalid(format!(
            "{shape} route is too long or too finely curved: it needs {n:.0} samples to \
             stay within 0.1 mm of the curve, the limit is {MAX_VERTICES}"
        )));
    }
    Ok(())
}

/// The angular step for an arc of radius `r`: the largest whose chord stays within
/// [`SAGITTA_M`] of the arc (sagitta r·(1 − cos(δ/2))), at most [`MAX_STEP_RAD`], and
/// dividing a whole turn evenly, so that the laps of a multi-turn circle share vertices.
/// The point reached from `a` at heading `h0` (radians) by an arc of radius `radius_m`
/// turning by `turned_rad` (positive: left). With curvature κ = ±1/r and the left normal
/// N(h) = (cos h, −sin h) (the tangent (sin h, cos h) turned a quarter towards +x), the
/// centre is c = a + N(h₀)/κ and the point at heading h is c − N(h)/κ.
fn arc_point(a: DVec2, h0: f64, turned_rad: f64, radius_m: f64) -> DVec2 {
    let inv_k = turned_rad.signum() * radius_m;
    let normal = |h: f64| DVec2::new(h.cos(), -h.sin());
    let centre = a + normal(h0) * inv_k;
    centre - normal(h0 + turned_rad) * inv_k
}

fn arc_step_rad(radius_m: f64) -> f64 {
    let by_sagitta = 2.0 * (1.0 - SAGITTA_M / radius_m).max(-1.0).acos();
    let step = by_sagitta.min(MAX_STEP_RAD);
    TAU / (TAU / step).ceil()
}

fn arc_steps(sweep_rad: f64, radius_m: f64) -> f64 {
    (sweep_rad.abs() / arc_step_rad(radius_m)).ceil()
}

/// Vertices under construction: position, arc length and unwrapped heading.
struct PathBuilder {
    points: Vec<DVec2>,
    arc_m: Vec<f64>,
    heading_rad: Vec<f64>,
}

impl PathBuilder {
    fn new() -> PathBuilder {
        PathBuilder { points: Vec::new(), arc_m: Vec::new(), heading_rad: Vec::new() }
    }

    fn start(&mut self, p: DVec2, heading_rad: f64) {
        self.push(p, 0.0, heading_rad);
    }

    fn push(&mut self, p: DVec2, arc_m: f64, heading_rad: f64) {
        self.points.push(p);
        self.arc_m.push(arc_m);
        self.heading_rad.push(heading_rad);
    }

    fn last(&self) -> (DVec2, f64, f64) {
        let i = self.points.len() - 1;
        (self.points[i], self.arc_m[i], self.heading_rad[i])
    }

    fn length_m(&self) -> f64 {
        self.arc_m.last().copied().unwrap_or(0.0)
    }

    /// A straight piece to `p`. Its heading is unwrapped next to the current one; if it
    /// differs (a sharp corner: only at reversals), the current vertex is repeated with
    /// the new heading, making a zero-length piece the lookups step over.
    fn line_to(&mut self, p: DVec2) {
        let (q, s, h) = self.last();
        let d = p - q;
        let len = d.length();
        if len <= SAME_POINT_M {
            return;
        }
        let h_line = h + wrap_angle(d.x.atan2(d.y) - h);
        if (h_line - h).abs() > 1e-9 {
            self.push(q, s, h_line);
        }
        self.push(p, s + len, h_line);
    }

    /// Moves the last vertex to `p` (by rounding errors only), keeping its arc length
    /// and heading.
    fn snap_last(&mut self, p: DVec2) {
        if let Some(last) = self.points.last_mut() {
            *last = p;
        }
    }

    /// A circular arc from the current point and heading, turning by `sweep_rad`
    /// (positive: left) on radius `radius_m`, its points by [`arc_point`]; the arc length
    /// grows by r·|Δh|.
    fn arc(&mut self, sweep_rad: f64, radius_m: f64) {
        let (a, s0, h0) = self.last();
        let sign = sweep_rad.signum();
        let step = arc_step_rad(radius_m);
        // The 1e-9 keeps a last piece of rounding-error length from being made.
        let n = (sweep_rad.abs() / step - 1e-9).ceil().max(1.0) as usize;
        for k in 1..=n {
            let turned = if k == n { sweep_rad.abs() } else { k as f64 * step };
            self.push(arc_point(a, h0, sign * turned, radius_m), s0 + radius_m * turned, h0 + sign * turned);
        }
    }
}

/// Samples p(u) = (A sin(ku), u), k = 2π/W, at even steps of u.
///
/// Curvature is at most κ = |A|k², so a chord of length c strays κc²/8 from the curve:
/// c ≤ √(8·SAGITTA/κ), also at most W/16 so every wave keeps its shape. Since
/// ds/du = √(1 + (Ak cos ku)²) ≤ √(1 + (Ak)²), the u-step is c over that bound. Each
/// piece's arc length is ∫√(1 + x'(u)²) du by Simpson's rule on four sub-intervals;
/// the heading is atan2(x'(u), 1).
fn sample_sine(path: &mut PathBuilder, amplitude_m: f64, wavelength_m: f64, length_m: f64) -> Result<(), RouteError> {
    let k = TAU / wavelength_m;
    let slope = |u: f64| amplitude_m * k * (k * u).cos();
    let speed = |u: f64| (1.0 + slope(u).powi(2)).sqrt();
    let kappa_max = amplitude_m.abs() * k * k;
    let chord =
        if kappa_max > 0.0 { (8.0 * SAGITTA_M / kappa_max).sqrt() } else { f64::INFINITY }.min(wavelength_m / 16.0);
    let du_max = chord / (1.0 + (amplitude_m * k).powi(2)).sqrt();
    let n_f = (length_m / du_max).ceil().max(1.0);
    check_vertices("sine", n_f)?;
    let n = n_f as usize;
    let du = length_m / n as f64;
    let point = |u: f64| DVec2::new(amplitude_m * (k * u).sin(), u);
    path.start(point(0.0), slope(0.0).atan());
    let mut s = 0.0;
    for i in 1..=n {
        let (u0, u1) = ((i - 1) as f64 * du, if i == n { length_m } else { i as f64 * du });
        let h = (u1 - u0) / 4.0;
        let f = |j: f64| speed(u0 + j * h);
        s += h / 3.0 * (f(0.0) + 4.0 * f(1.0) + 2.0 * f(2.0) + 4.0 * f(3.0) + f(4.0));
        path.push(point(u1), s, slope(u1).atan());
    }
    Ok(())
}

/// Straight segments through `points`, each interior corner rounded by a fillet, or
/// turned around by a loop ([`hairpin`]) where it turns by [`HAIRPIN_RAD`] or more.
///
/// At a corner turning by φ (|φ| < [`HAIRPIN_RAD`]), a fillet of radius r touches both
/// segments at the tangent length t = r·tan(|φ|/2) from the corner. r is
/// [`FILLET_RADIUS_M`] × max(1, [`GENTLE_TURN_RAD`]/|φ|) unless t would exceed
/// [`FILLET_SHARE`] of the shorter adjacent segment, in which case r is reduced to make t
/// exactly that share. Straight-through vertices get no fillet.
fn fillet_polyline(path: &mut PathBuilder, points: &[DVec2]) -> Result<(), RouteError> {
    let dir = |i: usize| (points[i + 1] - points[i]).normalize();
    let yaw = |d: DVec2| d.x.atan2(d.y);
    // What the corners need at most: a hairpin's loop turns by up to 2π in all, a fillet
    // by its turn at the largest radius it may have (a smaller one needs fewer steps).
    let corner = |i: usize| {
        let turn = wrap_angle(yaw(dir(i)) - yaw(dir(i - 1))).abs();
        if turn >= HAIRPIN_RAD {
            arc_steps(TAU, FILLET_RADIUS_M) + 5.0
        } else if turn < STRAIGHT_RAD {
            0.0
        } else {
            arc_steps(turn, FILLET_RADIUS_M * (GENTLE_TURN_RAD / turn).max(1.0)) + 1.0
        }
    };
    check_vertices("polyline", 2.0 * points.len() as f64 + (1..points.len() - 1).map(corner).sum::<f64>())?;
    path.start(points[0], yaw(dir(0)));
    for i in 1..points.len() - 1 {
        let (d_in, d_out) = (dir(i - 1), dir(i));
        let turn = wrap_angle(yaw(d_out) - yaw(d_in));
        let shorter = points[i].distance(points[i - 1]).min(points[i].distance(points[i + 1]));
        if turn.abs() >= HAIRPIN_RAD {
            // A loop no wider than the segments are long: a jittery drawn point that
            // doubles back gets a small one, not a metre-wide detour.
            let radius_m = FILLET_RADIUS_M.min(shorter);
            hairpin(path, points[i], d_in, d_out, turn, radius_m, (FILLET_SHARE * shorter).min(radius_m));
            continue;
        }
        let tan_half = (turn.abs() / 2.0).tan();
        let straight = turn.abs() < STRAIGHT_RAD;
        let radius_m = FILLET_RADIUS_M * (GENTLE_TURN_RAD / turn.abs()).max(1.0);
        let tangent_m = if straight { 0.0 } else { (radius_m * tan_half).min(FILLET_SHARE * shorter) };
        if tangent_m <= SAME_POINT_M {
            path.line_to(points[i]);
            continue;
        }
        path.line_to(points[i] - d_in * tangent_m);
        path.arc(turn, tangent_m / tan_half);
        // The arc ends on the outgoing segment to rounding; put it there exactly, so that
        // the short straight pieces between the fillets of a densely sampled curve keep
        // their segments' headings instead of compounding millimetre errors.
        path.snap_last(points[i] + d_out * tangent_m);
    }
    path.line_to(points[points.len() - 1]);
    Ok(())
}

/// Turns the path around the hairpin corner `corner` (incoming direction `d_in`,
/// outgoing `d_out`, turning by `turn`, |turn| ≥ [`HAIRPIN_RAD`]) by a loop: from the
/// point `lead_m` before the corner, an arc of radius `r` turning away by
/// β, one turning back by |turn| + 2β, and one turning away by β again, which ends
/// `lead_m` past the corner on the outgoing segment. The loop is symmetric about the
/// corner's bisector, so β is where its middle point lies on the bisector (found by
/// bisection; it exists for every hairpin, see the tests). A reversal turns left
/// (`wrap_angle` gives it +π).
fn hairpin(path: &mut PathBuilder, corner: DVec2, d_in: DVec2, d_out: DVec2, turn: f64, r: f64, lead_m: f64) {
    let side = if turn >= 0.0 { 1.0 } else { -1.0 };
    let from = corner - d_in * lead_m;
    // The bisector's direction (for a reversal, back along the incoming segment).
    let axis = (d_out - d_in).normalize_or(-d_in);
    let h0 = d_in.x.atan2(d_in.y);
    // The signed distance from the bisector line through the corner of the loop's middle
    // point for β: after the arc away and half the arc back.
    let middle = |beta: f64| {
        let away = arc_point(from, h0, -side * beta, r);
        let m = arc_point(away, h0 - side * beta, side * (turn.abs() / 2.0 + beta), r);
        let off = m - corner;
        off.x * axis.y - off.y * axis.x
    };
    let (mut lo, mut hi) = (0.0, PI);
    let at_lo = middle(lo);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if (middle(mid) > 0.0) == (at_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let beta = 0.5 * (lo + hi);
    path.line_to(from);
    if beta > STRAIGHT_RAD {
        path.arc(-side * beta, r);
    }
    path.arc(side * (turn.abs() + 2.0 * beta), r);
    if beta > STRAIGHT_RAD {
        path.arc(-side * beta, r);
    }
    // The loop ends on the outgoing segment to rounding; put it there exactly.
    path.snap_last(corner + d_out * lead_m);
}
