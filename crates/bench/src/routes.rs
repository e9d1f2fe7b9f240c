//! The routes the benchmarks plan: the four of issue #8 (the synthesis figures use these)
//! and the three more of issue #17 (a zig-zag, a figure-eight and a 200 m wandering path,
//! the last two written as route JSON files into the work folder), the same shapes as
//! `scripts/results.py` draws.

use std::path::Path;

/// The routes of issue #8: a 40 m line, a circle, a sine, and a 200 m polyline with four
/// right-angle corners (50 + 25 + 50 + 25 + 50 m).
pub const ROUTES: [(&str, &str); 4] = [
    ("line 40 m", "line:length=40"),
    ("circle r=3", "circle:radius=3"),
    ("sine 1/8/40", "sine:amplitude=1,wavelength=8,length=40"),
    ("polyline 200 m", "polyline:0,0;0,50;25,50;25,100;0,100;0,150"),
];

/// A figure-eight (x = 1.5 sin 2t, z = 4 sin t, closed): two lobes 3 m wide and 4 m
/// long, tightest radius ≈ 1.3 m, crossing itself at the origin.
fn figure_eight() -> Vec<[f64; 2]> {
    let n = 120;
    (0..n)
        .map(|i| {
            let t = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            [round4(1.5 * (2.0 * t).sin()), round4(4.0 * t.sin())]
        })
        .collect()
}

/// A 200 m wandering path: the heading integrated from a curvature made of three
/// incommensurate sines (|κ| ≤ 0.4 /m, radius ≥ 2.5 m), from the origin along +z.
fn wander(length_m: f64, step_m: f64) -> Vec<[f64; 2]> {
    use std::f64::consts::PI;
    let (mut x, mut z, mut h) = (0.0f64, 0.0f64, 0.0f64);
    let mut pts = vec![[0.0, 0.0]];
    for i in 0..(length_m / step_m) as usize {
        let s = (i as f64 + 0.5) * step_m;
        let k = 0.2 * (2.0 * PI * s / 37.0).sin()
            + 0.12 * (2.0 * PI * s / 23.0 + 1.0).sin()
            + 0.08 * (2.0 * PI * s / 11.0 + 2.0).sin();
        h += k * step_m;
        x += step_m * h.sin();
        z += step_m * h.cos();
        pts.push([round4(x), round4(z)]);
    }
    pts
}

fn round4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// Issue #17's further routes as (name, `--route` argument); the JSON ones are written
/// into `work`.
pub fn scale_routes(work: &Path) -> std::io::Result<Vec<(String, String)>> {
    let mut routes = vec![("zig-zag 14 m".to_string(), "polyline:0,0;2,3;0,6;2,9;0,12".to_string())];
    for (name, file, points, closed) in [
        ("figure-eight", "figure8.json", figure_eight(), true),
        ("wander 200 m", "wander200.json", wander(200.0, 0.5), false),
    ] {
        let path = work.join(file);
        let json = serde_json::json!({ "points": points, "closed": closed });
        std::fs::write(&path, format!("{json}\n"))?;
        routes.push((name.to_string(), path.display().to_string()));
    }
    Ok(routes)
}
