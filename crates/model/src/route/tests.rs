//! Tests of route parsing, geometry and projection.

use super::*;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

fn route(spec: &str) -> Route {
    Route::parse(spec).unwrap_or_else(|e| panic!("{spec}: {e}"))
}

fn err(spec: &str) -> String {
    match Route::parse(spec) {
        Ok(r) => panic!("{spec} was accepted as {}", r.spec()),
        Err(e) => e.to_string(),
    }
}

/// Asserts that each spec is refused with an error that contains its words.
fn assert_all_refused(cases: &[(&str, &str)]) {
    for (spec, want) in cases {
        let got = err(spec);
        assert!(got.contains(want), "{spec:?}: {got:?} does not contain {want:?}");
    }
}

fn close(a: DVec2, b: DVec2, tol: f64) -> bool {
    a.distance(b) <= tol
}

/// The largest heading change between positions `step_m` apart along the route.
fn max_heading_step(r: &Route, step_m: f64) -> f64 {
    let n = (r.length_m() / step_m).ceil() as usize;
    (0..n)
        .map(|i| {
            let (a, b) = (i as f64 * step_m, (i + 1) as f64 * step_m);
            (r.heading_unwrapped_at(b) - r.heading_unwrapped_at(a)).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn line_geometry() {
    let r = route("line:length=10");
    assert_eq!(r.spec(), "line:length=10");
    assert_eq!(r.start(), DVec2::ZERO);
    assert!(close(r.end(), DVec2::new(0.0, 10.0), 1e-12));
    assert!((r.length_m() - 10.0).abs() < 1e-12);
    assert!(close(r.point_at(2.5), DVec2::new(0.0, 2.5), 1e-12));
    assert!(close(r.point_at(-3.0), DVec2::ZERO, 0.0), "clamped below");
    assert!(close(r.point_at(99.0), r.end(), 0.0), "clamped above");
    assert_eq!(r.heading_at(4.0), 0.0);
    assert!(close(r.tangent_at(4.0), DVec2::new(0.0, 1.0), 1e-12));
    assert_eq!(r.curvature_at(4.0), 0.0);
    assert!(!r.is_closed());
}

#[test]
fn circle_geometry_ccw() {
    let r = route("circle:radius=3");
    assert_eq!(r.spec(), "circle:radius=3,turns=1,direction=ccw");
    assert!((r.length_m() - TAU * 3.0).abs() < 1e-9);
    assert_eq!(r.start(), DVec2::ZERO);
    assert!(r.heading_at(0.0).abs() < 1e-12, "starts heading +z");
    assert!(r.is_closed());
    // Every stored vertex lies on the circle around (3, 0); positions between vertices
    // are within the sagitta.
    let centre = DVec2::new(3.0, 0.0);
    for i in 0..=1000 {
        let s = r.length_m() * i as f64 / 1000.0;
        let p = r.point_at(s);
        assert!((p.distance(centre) - 3.0).abs() <= SAGITTA_M + 1e-12, "s = {s}");
        // The exact point of the formula at θ = s / R.
        let th = s / 3.0;
        let exact = DVec2::new(3.0 - 3.0 * th.cos(), 3.0 * th.sin());
        assert!(close(p, exact, 1e-3), "s = {s}: {p} vs {exact}");
        assert!((wrap_angle(r.heading_at(s) - th)).abs() < 1e-9);
        assert!((r.curvature_at(s) - 1.0 / 3.0).abs() < 1e-9);
    }
    // A quarter of the way round it is at (R, R), heading +x.
    assert!(close(r.point_at(1.5 * PI), DVec2::new(3.0, 3.0), 1e-3));
    assert!((r.heading_at(1.5 * PI) - FRAC_PI_2).abs() < 1e-9);
}

#[test]
fn circle_cw_turns_mirror() {
    let r = route("circle:radius=2,turns=2,direction=cw");
    assert_eq!(r.spec(), "circle:radius=2,turns=2,direction=cw");
    assert!((r.length_m() - 2.0 * TAU * 2.0).abs() < 1e-9);
    let centre = DVec2::new(-2.0, 0.0);
    for i in 0..=500 {
        let s = r.length_m() * i as f64 / 500.0;
        assert!((r.point_at(s).distance(centre) - 2.0).abs() <= SAGITTA_M + 1e-12);
        assert!((r.curvature_at(s) + 0.5).abs() < 1e-9);
    }
    assert!(close(r.point_at(PI), DVec2::new(-2.0, 2.0), 1e-3));
    assert!((r.heading_at(PI) + FRAC_PI_2).abs() < 1e-9);
    let turned = r.heading_unwrapped_at(r.length_m()) - r.heading_unwrapped_at(0.0);
    assert!((turned + 2.0 * TAU).abs() < 1e-9);
    assert!(r.is_closed());
    assert!(!route("circle:radius=2,turns=0.5").is_closed());
}

#[test]
fn sine_geometry() {
    let (a, w, l) = (1.0, 8.0, 40.0);
    let r = route("sine:amplitude=1,wavelength=8,length=40");
    assert_eq!(r.spec(), "sine:amplitude=1,wavelength=8,length=40");
    assert_eq!(r.start(), DVec2::ZERO);
    let k = TAU / w;
    assert!((r.heading_at(0.0) - (a * k).atan()).abs() < 1e-12);
    assert!(close(r.end(), DVec2::new(a * (k * l).sin(), l), 1e-9));
    // Arc length: a fine independent midpoint-rule integral of √(1 + x'(u)²).
    let n = 400_000;
    let du = l / n as f64;
    let exact: f64 = (0..n)
        .map(|i| {
            let u = (i as f64 + 0.5) * du;
            (1.0 + (a * k * (k * u).cos()).powi(2)).sqrt() * du
        })
        .sum();
    assert!((r.length_m() - exact).abs() < 1e-6, "{} vs {exact}", r.length_m());
    // Every position lies on the curve (within the sagitta, measured along x).
    for i in 0..=2000 {
        let p = r.point_at(r.length_m() * i as f64 / 2000.0);
        assert!((p.x - a * (k * p.y).sin()).abs() < 1e-3);
    }
    // Curvature at a crest (u = W/4) is −A k²: the route bends back towards −x.
    let (s_crest, _) = r.project([a, w / 4.0], None);
    assert!((r.curvature_at(s_crest) + a * k * k).abs() < 0.01);
}

#[test]
fn arc_length_parametrisation() {
    for spec in ["circle:radius=0.7,turns=3", "sine:amplitude=2,wavelength=5,length=12", "polyline:0,0;4,0;4,3;-2,8"] {
        let r = route(spec);
        let step = 0.01;
        let n = (r.length_m() / step) as usize;
        for i in 0..n {
            let d = r.point_at((i + 1) as f64 * step).distance(r.point_at(i as f64 * step));
            assert!((d - step).abs() < 1e-5, "{spec}: step {i} moves {d}");
        }
    }
}

#[test]
fn polyline_corners_are_rounded() {
    let r = route("polyline:0,0;5,0;5,5");
    assert_eq!(r.spec(), "polyline:0,0;5,0;5,5");
    assert_eq!(r.start(), DVec2::ZERO);
    assert_eq!(r.end(), DVec2::new(5.0, 5.0));
    // First heading +x: π/2; last +z: 0. The corner turns right (negative curvature).
    assert!((r.heading_at(0.0) - FRAC_PI_2).abs() < 1e-12);
    assert!(r.heading_at(r.length_m()).abs() < 1e-12);
    let mid_corner = r.project([5.0, 0.0], None).0;
    assert!((r.curvature_at(mid_corner) + 1.0 / FILLET_RADIUS_M).abs() < 1e-6);
    // A 90° fillet of radius 0.5 replaces 2·0.5 of straight line by a quarter circle.
    let expected = 10.0 - 1.0 + FRAC_PI_2 * 0.5;
    assert!((r.length_m() - expected).abs() < 1e-9);
    // The tangent is continuous: over 1 mm it turns at most 1 mm / 0.5 m (+ rounding).
    assert!(max_heading_step(&r, 1e-3) < 2.1e-3 + 1e-9);
    // It passes near the corner: 0.5 (√2 − 1) ≈ 0.207 m.
    let (_, d) = r.project([5.0, 0.0], None);
    assert!((d - 0.5 * (2f64.sqrt() - 1.0)).abs() < 1e-3, "{d}");
}

#[test]
fn short_segments_get_smaller_fillets() {
    // Segment of 0.5 m: the fillets may take half of it, 0.25 m, each; a 90° corner then
    // has a radius of 0.25 m.
    let r = route("polyline:0,0;0,3;0.5,3;0.5,6");
    let (s, _) = r.project([0.0, 3.0], None);
    assert!((r.curvature_at(s) - 1.0 / 0.25).abs() < 1e-6);
    let corner_len = FRAC_PI_2 * 0.25;
    assert!((r.length_m() - (6.5 - 4.0 * 0.25 + 2.0 * corner_len)).abs() < 1e-9);
    assert!(max_heading_step(&r, 1e-3) < 4.1e-3 + 1e-9);
}

#[test]
fn gentle_corners_turn_over_a_quarter_turn_of_the_nominal_radius() {
    // A corner of φ < 90° gets the radius whose arc is as long as a quarter turn on the
    // nominal radius: r = 0.5 m × (π/2) / φ.
    let r = route("polyline:0,0;0,10;2,20"); // a left turn (towards +x)
    let phi = (2.0f64 / 10.0).atan();
    let (s, _) = r.project([0.0, 10.0], None);
    let radius = FILLET_RADIUS_M * FRAC_PI_2 / phi;
    assert!((r.curvature_at(s) - 1.0 / radius).abs() < 1e-6, "{}", r.curvature_at(s));
    // A right angle and sharper keep the nominal radius (polyline_corners_are_rounded).
}

#[test]
fn a_densely_sampled_circle_keeps_its_curvature() {
    // 0.2 m chords of a circle of radius 3 (a drawn curve): the fillets meet, so the
    // route is a chain of arcs of about the circle's own radius, with no straight pieces
    // between tight bends, and its length is the arc's.
    let (radius, chord) = (3.0f64, 0.2f64);
    let step = 2.0 * (chord / (2.0 * radius)).asin();
    let points: Vec<String> = (0..=60)
        .map(|i| {
            let a = i as f64 * step;
            format!("{:.6},{:.6}", radius * (1.0 - a.cos()), radius * a.sin())
        })
        .collect();
    let r = route(&format!("polyline:{}", points.join(";")));
    let sweep = 60.0 * step;
    // The ends are half a chord of straight line each; the rest is arc of radius ≈ 3.
    for i in 1..100 {
        let s = chord + (r.length_m() - 2.0 * chord) * i as f64 / 100.0;
        assert!((r.curvature_at(s) - 1.0 / radius).abs() < 0.01, "at {s}: {}", r.curvature_at(s));
    }
    // Its length: half a chord at either end and 59 arcs from chord middle to middle.
    assert!((r.length_m() - (chord + radius * (sweep - step))).abs() < 0.01, "{}", r.length_m());
    // The heading turns steadily: no piece turns back (the pieces join exactly).
    let n = (r.length_m() / 0.01) as usize;
    for i in 0..n {
        let (a, b) = (r.heading_unwrapped_at(i as f64 * 0.01), r.heading_unwrapped_at((i + 1) as f64 * 0.01));
        assert!(b >= a - 1e-9, "heading turns back at {}", i as f64 * 0.01);
    }
}

#[test]
fn polyline_drops_repeats_and_turns_back_by_a_loop() {
    let r = route("polyline:0,0;0,0;0,2;0,2;0,5");
    assert_eq!(r.spec(), "polyline:0,0;0,2;0,5");
    assert!((r.length_m() - 5.0).abs() < 1e-12);
    // Out 4 m and back 3: the loop leaves the segment 0.5 m before the corner, goes
    // round it and rejoins the way back 0.5 m after it, heading continuous throughout.
    let back = route("polyline:0,0;0,4;0,1");
    assert!(back.heading_at(3.0).abs() < 1e-12);
    assert!(max_heading_step(&back, 0.01) < 0.03, "{}", max_heading_step(&back, 0.01));
    let end = back.length_m();
    assert!(close(back.end(), DVec2::new(0.0, 1.0), 1e-12));
    assert!((back.heading_at(end - 1.0).abs() - PI).abs() < 1e-9);
    assert!(close(back.point_at(end - 2.5), DVec2::new(0.0, 3.5), 1e-9));
    let far = (0..=1000).map(|i| back.point_at(3.5 + i as f64 * (end - 6.0) / 1000.0).y).fold(0.0, f64::max);
    assert!(far > 4.0 && far < 4.0 + 2.5 * FILLET_RADIUS_M, "the loop reaches {far}");
    assert!((0..=1000).all(|i| back.curvature_at(i as f64 * end / 1000.0).abs() <= 1.0 / FILLET_RADIUS_M + 1e-9));
}

/// Hairpins of 150° to 180°, either way: the loop leaves and rejoins the segments where
/// it should, with the segments' headings, reaches past the corner, stays within a loop's
/// width of the bisector, and never turns tighter than its radius.
#[test]
fn hairpins_are_turned_by_a_symmetric_loop() {
    for deg in [150.0, 160.0, 170.0, 179.9, 180.0, -155.0, -179.0] {
        let phi = f64::to_radians(deg);
        // In along +z to the corner (0, 10), out turning by φ (headings from +z to +x).
        let h_out = phi;
        let out = DVec2::new(h_out.sin(), h_out.cos());
        let end = DVec2::new(0.0, 10.0) + out * 10.0;
        let r = route(&format!("polyline:0,0;0,10;{},{}", end.x, end.y));
        let total = r.length_m();
        assert!(max_heading_step(&r, 0.01) < 0.03, "{deg}°: {}", max_heading_step(&r, 0.01));
        // 9.5 m in, then the loop, then 9.5 m out along the outgoing segment.
        assert!(close(r.point_at(9.5), DVec2::new(0.0, 9.5), 1e-9), "{deg}°");
        assert!(r.heading_at(9.4).abs() < 1e-9, "{deg}°");
        assert!(close(r.point_at(total - 9.5), DVec2::new(0.0, 10.0) + out * 0.5, 1e-6), "{deg}°");
        assert!(mps_rotation_diff(r.heading_at(total - 1.0), h_out) < 1e-6, "{deg}°");
        let loop_len = total - 19.0;
        assert!(loop_len > FILLET_RADIUS_M * phi.abs() && loop_len < FILLET_RADIUS_M * 3.0 * TAU, "{deg}°: {loop_len}");
        let pts: Vec<DVec2> = (0..=400).map(|i| r.point_at(9.5 + loop_len * i as f64 / 400.0)).collect();
        assert!(pts.iter().any(|p| p.y > 10.0), "{deg}°: the loop does not reach past the corner");
        assert!(pts.iter().all(|p| p.distance(DVec2::new(0.0, 10.0)) < 4.0 * FILLET_RADIUS_M), "{deg}°");
        assert!(
            (0..=400).all(|i| r.curvature_at(9.5 + loop_len * i as f64 / 400.0).abs() <= 1.0 / FILLET_RADIUS_M + 1e-9)
        );
    }
}

/// A drawn point that doubles back by a centimetre gets a loop of about a centimetre.
#[test]
fn a_jittery_reversal_gets_a_small_loop() {
    let r = route("polyline:0,0;0,5;0,4.99;0,10");
    assert!(r.length_m() < 10.0 + 0.2, "{}", r.length_m());
    let n = 2000;
    assert!((0..=n).all(|i| r.point_at(r.length_m() * i as f64 / n as f64).x.abs() < 0.05));
}

fn mps_rotation_diff(a: f64, b: f64) -> f64 {
    crate::rotation::wrap_angle(a - b).abs()
}

#[test]
fn degenerate_specs_are_refused_with_a_reason() {
    assert_all_refused(&[
        ("", "empty route"),
        ("   ", "empty route"),
        ("circle:radius=0", "circle route needs radius > 0, got 0"),
        ("circle:radius=-1", "circle route needs radius > 0, got -1"),
        ("circle:turns=2", "circle route needs radius"),
        ("circle:radius=3,turns=0", "circle route needs turns > 0, got 0"),
        ("circle:radius=3,turns=-1", "turns > 0"),
        ("circle:radius=3,direction=up", "direction must be ccw or cw"),
        ("circle:radius=3,size=2", "unknown key \"size\" for a circle route"),
        ("circle:radius=3,radius=4", "gives radius twice"),
        ("circle:radius", "is not key=value"),
        ("line:length=-1", "line route needs length > 0, got -1"),
        ("line:length=0", "line route needs length > 0, got 0"),
        ("line:length=nan", "line route needs a finite length"),
        ("line:length=inf", "line route needs a finite length"),
        ("line:length=ten", "length=\"ten\" is not a number"),
        ("line:", "line route needs length"),
        ("line:length=1e9", "at most"),
        ("sine:amplitude=1,wavelength=0,length=4", "wavelength > 0, got 0"),
        ("sine:amplitude=1,length=4", "sine route needs wavelength"),
        ("sine:amplitude=nan,wavelength=3,length=4", "finite amplitude"),
        ("sine:amplitude=1,wavelength=0.001,length=100000", "too long"),
        ("circle:radius=3,turns=100000", "too long"),
        ("polyline:1,1;1,1", "at least two distinct points, got 1"),
        ("polyline:0,0", "at least two distinct points, got 1"),
        ("polyline:", "at least two points"),
        ("polyline:0,0;1", "polyline point 2 is \"1\""),
        ("polyline:0,0;1,2,3", "polyline point 2"),
        ("polyline:0,0;nan,1", "polyline point 2"),
        ("spiral:radius=3", "unknown route shape \"spiral\""),
        ("no/such/route.json", "route file no/such/route.json: cannot read it"),
        ("nosuchroute", "route file nosuchroute: cannot read it"),
    ]);
}

fn json_route(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("route.json");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

#[test]
fn json_routes() {
    let (_d, path) = json_route(r#"{"points": [[0, 0], [4, 0], [4, 4]], "closed": true}"#);
    let r = Route::parse(path.to_str().unwrap()).unwrap();
    assert!(r.is_closed());
    assert_eq!(r.spec(), "polyline:0,0;4,0;4,4;0,0");
    assert_eq!(r.end(), DVec2::ZERO);
    // The canonical text rebuilds the same route.
    let again = route(r.spec());
    assert_eq!(again.spec(), r.spec());
    assert_eq!(again.length_m(), r.length_m());
    let (_d, open) = json_route(r#"{"points": [[0, 0], [0, 3]]}"#);
    let r = Route::from_json_file(&open).unwrap();
    assert!(!r.is_closed() && (r.length_m() - 3.0).abs() < 1e-12);
    // A byte-order mark at the start is not content.
    let (_d, bom) = json_route("\u{feff}{\"points\": [[0, 0], [0, 3]]}");
    assert_eq!(Route::from_json_file(&bom).unwrap().spec(), r.spec());
}

#[test]
fn bad_json_routes_name_the_file() {
    let cases = [
        (r#"{"points": [[1, 2]]}"#, "at least two distinct points, got 1"),
        (r#"{"points": []}"#, "at least two distinct points, got 0"),
        (r#"{"points": [[0, 0], [1, 1]], "closed": false"#, "line 1"),
        (r#"{"pts": [[0, 0], [1, 1]]}"#, "unknown field"),
        (r#"{"points": [[0, 0], [1]]}"#, "not a route file"),
        (r#"{"points": [[0, 0], [1e300, 0]]}"#, "farther than"),
    ];
    for (text, want) in cases {
        let (_d, path) = json_route(text);
        let got = Route::parse(path.to_str().unwrap()).unwrap_err().to_string();
        assert!(got.starts_with("route file "), "{got}");
        assert!(got.contains("route.json"), "{got}");
        assert!(got.contains(want), "{text}: {got:?} lacks {want:?}");
    }
}

#[test]
fn global_projection() {
    let r = route("line:length=10");
    let (s, d) = r.project([1.0, 4.0], None);
    assert!((s - 4.0).abs() < 1e-12 && (d - 1.0).abs() < 1e-12);
    let (s, d) = r.project([0.0, -2.0], None);
    assert!(s == 0.0 && (d - 2.0).abs() < 1e-12);
    let c = route("circle:radius=3,turns=2");
    // The start of a closed route projects to s = 0, not to the end of a lap.
    let (s, d) = c.project([0.0, 0.0], None);
    assert!(s == 0.0 && d < 1e-9, "{s} {d}");
    // Nearest point of a circle from outside: along the radius.
    let (s, d) = c.project([3.0, 5.0], None);
    assert!((s - 1.5 * PI).abs() < 0.02 && (d - 2.0).abs() < 1e-4, "{s} {d}");
    let (s, d) = c.project([3.0, 3.01], None);
    assert!((s - 1.5 * PI).abs() < 1e-3 && (d - 0.01).abs() < 1e-4, "{s} {d}");
}

#[test]
fn hinted_projection_keeps_the_lap() {
    let c = route("circle:radius=3,turns=2");
    let lap = TAU * 3.0;
    // Track a point going round twice: s grows continuously to the end.
    let mut s = c.project([0.0, 0.0], None).0;
    for i in 1..=400 {
        let th = 2.0 * TAU * i as f64 / 400.0;
        let p = DVec2::new(3.0 - 3.2 * th.cos(), 3.2 * th.sin());
        let (next, d) = c.project(p, Some(s));
        assert!(next >= s - 1e-9 && next - s < 0.2, "step {i}: {s} -> {next}");
        assert!(d < 0.25);
        s = next;
    }
    assert!((s - 2.0 * lap).abs() < 1e-6, "{s}");
    // With a hint on the second lap, a point near the start stays on that lap.
    let (s2, _) = c.project([0.1, 0.5], Some(lap + 0.3));
    assert!((s2 - lap - 0.5).abs() < 0.05, "{s2}");
}

#[test]
fn hinted_projection_at_a_figure_eight_crossing() {
    // A bowtie: the two diagonals cross at (5, 5), once at s = 5√2 and once on the third
    // segment, after two 135° corners rounded by 0.5 m fillets (tangent length
    // 0.5·tan 67.5°, arc 0.5·3π/4 each).
    let r = route("polyline:0,0;10,10;10,0;0,10;0,0");
    let t = 0.5 * (67.5f64).to_radians().tan();
    let arc = 0.5 * 0.75 * PI;
    let first = 5.0 * 2f64.sqrt();
    let second = 15.0 * 2f64.sqrt() + 10.0 - 4.0 * t + 2.0 * arc;
    assert!(r.point_at(second).distance(DVec2::new(5.0, 5.0)) < 1e-9);
    for off in [DVec2::ZERO, DVec2::new(0.05, -0.05), DVec2::new(-0.1, 0.1)] {
        let p = DVec2::new(5.0, 5.0) + off;
        let (a, _) = r.project(p, Some(first - 0.3));
        let (b, _) = r.project(p, Some(second + 0.3));
        assert!((a - first).abs() < 0.2, "{a} vs {first}");
        assert!((b - second).abs() < 0.2, "{b} vs {second}");
    }
    // Without a hint, the earliest of the equally near positions.
    let (g, d) = r.project([5.0, 5.0], None);
    assert!((g - first).abs() < 1e-9 && d < 1e-9);
}

#[test]
fn windowed_projection_is_local() {
    let r = route("line:length=100");
    let (s, d) = r.project([0.0, 50.0], Some(10.0));
    assert!((s - 12.0).abs() < 1e-9 && (d - 38.0).abs() < 1e-9);
}

proptest! {
    #[test]
    fn canonical_spec_round_trips(radius in 0.05f64..50.0, turns in 0.1f64..4.0, cw in any::<bool>(),
                                  a in -1.0f64..1.0, w in 0.5f64..20.0, l in 0.5f64..60.0) {
        // Amplitudes up to half the wavelength: a steeper sine (2.9 m at 0.5 m, 52 m long)
        // needs more than MAX_VERTICES to stay within SAGITTA_M, and is refused.
        let a = a * (w / 2.0).min(3.0);
        let dir = if cw { "cw" } else { "ccw" };
        for spec in [format!("circle:radius={radius},turns={turns},direction={dir}"),
                     format!("sine:amplitude={a},wavelength={w},length={l}")] {
            let r = route(&spec);
            let again = route(r.spec());
            prop_assert_eq!(again.spec(), r.spec());
            prop_assert_eq!(again.length_m(), r.length_m());
        }
    }

    #[test]
    fn projection_of_a_route_point_is_itself(x in -20.0f64..20.0, z in -20.0f64..20.0, f in 0.0f64..1.0) {
        let r = route(&format!("polyline:0,0;{x},{z};{},{}", x + 3.0, z - 1.0));
        let s = f * r.length_m();
        // Ties within 1 µm go to the earliest position, so allow that much.
        let (back, d) = r.project(r.point_at(s), None);
        prop_assert!(d < 2e-6);
        prop_assert!(r.point_at(back).distance(r.point_at(s)) < 1e-3);
        let (near, d) = r.project(r.point_at(s), Some(s));
        prop_assert!(d < 2e-6 && (near - s).abs() < 1e-3);
        prop_assert!((r.tangent_at(s).length() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn a_point_drawn_a_fraction_of_a_millimetre_past_a_corner_merges_into_it() {
    let clean = route("polyline:0,0;0,3;3,3");
    for spec in ["polyline:0,0;0,3;0.0001,3;3,3", "polyline:0,0;0,3;0.004,3;3,3", "polyline:0,0;0,3;3,3;3.003,3"] {
        let r = route(spec);
        assert!((r.length_m() - clean.length_m()).abs() < 0.01, "{spec}: {} m", r.length_m());
        assert!(max_heading_step(&r, 0.01) < 0.05, "{spec}: the corner is not rounded");
    }
    // The route still ends at its last point, and a short route stays a route.
    assert!(close(route("polyline:0,0;0,3;3,3;3.003,3").point_at(1e9), DVec2::new(3.003, 3.0), 1e-9));
    assert!((route("polyline:0,0;0.003,0").length_m() - 0.003).abs() < 1e-9);
}

#[test]
fn a_finely_sampled_straight_or_gentle_polyline_is_not_refused_as_too_finely_curved() {
    // 20,000 points on a line, 12,000 on a 10 m arc: each corner needs a few samples at
    // most, not the worst case of a hairpin's loop (which refused 7,500 points of any kind).
    let line: Vec<String> = (0..20_000).map(|i| format!("0,{}", 0.1 * i as f64)).collect();
    assert!((route(&format!("polyline:{}", line.join(";"))).length_m() - 1999.9).abs() < 1e-6);
    let arc: Vec<String> =
        (0..12_000).map(|i| format!("{},{}", 10.0 * (5e-4 * i as f64).cos(), 10.0 * (5e-4 * i as f64).sin())).collect();
    assert!((route(&format!("polyline:{}", arc.join(";"))).length_m() - 59.995).abs() < 1e-3);
}

#[test]
fn a_route_shorter_than_a_millimetre_is_refused_by_its_length() {
    for spec in ["line:length=1e-9", "circle:radius=1e-300", "polyline:0,0;2e-9,0"] {
        assert!(err(spec).contains("needs a length of at least 0.001 m"), "{spec}: {}", err(spec));
    }
    assert!((route("polyline:0,0;0.002,0").length_m() - 0.002).abs() < 1e-12);
}
