//! Parsing route specs (docs/CLI.md#routes) and JSON route files into checked [`Shape`]s.

use super::build::{Shape, SAME_POINT_M};
use super::{DVec2, Route, RouteError, MAX_EXTENT_M};
use std::path::Path;

const SHAPES: &str = "line, circle, sine or polyline";
const EXPECTED: &str = "expected line:length=L, circle:radius=R[,turns=T][,direction=ccw|cw], \
     sine:amplitude=A,wavelength=W,length=L, polyline:x,z;x,z;… or a JSON route file";

fn invalid(msg: impl Into<String>) -> RouteError {
    RouteError::Invalid(msg.into())
}

/// Parses a spec: a built-in shape when the text before the first `:` names one, else a
/// JSON file. Text with an unknown `name:` prefix that is not an existing file is an
/// unknown shape, not a missing file.
pub(super) fn parse(spec: &str) -> Result<Route, RouteError> {
    parse_with(spec, true)
}

/// Parses a built-in shape only, never opening a file: what a reader of a stored route
/// spec uses (a plan stores the canonical spec, [`Route::spec`]).
pub(super) fn parse_spec(spec: &str) -> Result<Route, RouteError> {
    parse_with(spec, false)
}

fn parse_with(spec: &str, files: bool) -> Result<Route, RouteError> {
    let text = spec.trim();
    if text.is_empty() {
        return Err(invalid(format!("empty route: {EXPECTED}")));
    }
    if let Some((name, rest)) = text.split_once(':') {
        let shape = match name.trim().to_ascii_lowercase().as_str() {
            "line" => Some(parse_line(rest)?),
            "circle" => Some(parse_circle(rest)?),
            "sine" => Some(parse_sine(rest)?),
            "polyline" => Some(Shape::Polyline { points: parse_points(rest)? }),
            _ => None,
        };
        if let Some(shape) = shape {
            return shape.build();
        }
        if !files {
            return Err(invalid(format!("unknown route shape {name:?}: expected {SHAPES}")));
        }
        let looks_like_file = Path::new(text).exists() || text.ends_with(".json");
        let is_word = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if is_word && !looks_like_file {
            return Err(invalid(format!(
                "unknown route shape {name:?}: expected {SHAPES}, or a path to a JSON route file"
            )));
        }
    }
    if !files {
        return Err(invalid(format!("not a route spec: {EXPECTED}")));
    }
    from_json_file(Path::new(text))
}

/// The route file's content, as written.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RouteFile {
    points: Vec<[f64; 2]>,
    #[serde(default)]
    closed: bool,
    #[serde(default)]
    segments: Vec<SegmentEntry>,
}

/// One entry of a route file's `"segments"`.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentEntry {
    to_m: f64,
    #[serde(default)]
    style: Option<String>,
    #[serde(default)]
    speed_m_per_s: Option<f64>,
}

/// Checks a route file's segments against its route's length (see [`Route::segments`]).
fn check_segments(entries: Vec<SegmentEntry>, length_m: f64) -> Result<Vec<super::Segment>, String> {
    let mut out: Vec<super::Segment> = Vec::with_capacity(entries.len());
    let mut from_m = 0.0;
    for (i, e) in entries.into_iter().enumerate() {
        let k = i + 1;
        if !e.to_m.is_finite() {
            return Err(format!("segment {k}: to_m must be a finite number of metres, got {}", e.to_m));
        }
        if e.to_m <= from_m {
            let what =
                if i == 0 { "the route's start (0 m)".to_string() } else { format!("segment {i}'s end ({from_m} m)") };
            return Err(format!(
                "segment {k}: to_m = {} m does not lie beyond {what}: segments must end at increasing positions and not overlap",
                e.to_m
            ));
        }
        if e.to_m > length_m + 1e-6 {
            return Err(format!("segment {k}: to_m = {} m lies beyond the route's end ({length_m:.3} m)", e.to_m));
        }
        if let Some(v) = e.speed_m_per_s {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "segment {k}: speed_m_per_s must be a positive number of metres per second, got {v}"
                ));
            }
        }
        let style = e.style.map(|s| s.trim().to_lowercase());
        if style.as_deref().is_some_and(str::is_empty) {
            return Err(format!("segment {k}: style is empty (a clip label, or leave it out)"));
        }
        from_m = e.to_m;
        out.push(super::Segment { to_m: e.to_m, style, speed_m_per_s: e.speed_m_per_s });
    }
    Ok(out)
}

/// Reads `{"points": [[x, z], ...], "closed": false}`; a closed route gets its first point
/// again at the end. Every error names the file.
pub(super) fn from_json_file(path: &Path) -> Result<Route, RouteError> {
    let in_file = |message: String| RouteError::File { path: path.to_path_buf(), message };
    let text = std::fs::read_to_string(path)
        .map_err(|e| in_file(format!("cannot read it ({e}); a route is a shape ({SHAPES}) or a JSON file")))?;
    // Editors on Windows may start the file with a byte-order mark.
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let file: RouteFile = serde_json::from_str(text).map_err(|e| {
        in_file(format!("not a route file: {e} (expected {{\"points\": [[x, z], ...], \"closed\": false}})"))
    })?;
    let mut points: Vec<DVec2> = file.points.iter().map(|p| DVec2::new(p[0], p[1])).collect();
    if file.closed && points.len() > 1 && points[0] != points[points.len() - 1] {
        points.push(points[0]);
    }
    let shape = check_points(points).map_err(|e| in_file(e.to_string()))?;
    let mut route = shape.build().map_err(|e| in_file(e.to_string()))?;
    route.segments = check_segments(file.segments, route.length_m()).map_err(in_file)?;
    Ok(route)
}

/// `key=value` pairs of a shape, each key allowed once and known.
struct Keys<'a> {
    shape: &'static str,
    pairs: Vec<(String, &'a str)>,
}

impl<'a> Keys<'a> {
    fn parse(shape: &'static str, rest: &'a str, allowed: &[&str]) -> Result<Keys<'a>, RouteError> {
        let mut pairs: Vec<(String, &str)> = Vec::new();
        for item in rest.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (key, value) = item
                .split_once('=')
                .ok_or_else(|| invalid(format!("{shape} route: {item:?} is not key=value ({EXPECTED})")))?;
            let key = key.trim().to_ascii_lowercase();
            if !allowed.contains(&key.as_str()) {
                return Err(invalid(format!(
                    "unknown key {key:?} for a {shape} route: expected {}",
                    allowed.join(", ")
                )));
            }
            if pairs.iter().any(|(k, _)| *k == key) {
                return Err(invalid(format!("{shape} route gives {key} twice")));
            }
            pairs.push((key, value.trim()));
        }
        Ok(Keys { shape, pairs })
    }

    fn get(&self, key: &str) -> Option<&'a str> {
        self.pairs.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }

    /// A finite number, or an error naming the key.
    fn number(&self, key: &str, what: &str) -> Result<Option<f64>, RouteError> {
        let Some(text) = self.get(key) else {
            return Ok(None);
        };
        let v: f64 =
            text.parse().map_err(|_| invalid(format!("{} route: {key}={text:?} is not a number", self.shape)))?;
        if !v.is_finite() {
            return Err(invalid(format!("{} route needs a finite {key} ({what}), got {v}", self.shape)));
        }
        if v.abs() > MAX_EXTENT_M {
            return Err(invalid(format!(
                "{} route needs a {key} of at most {MAX_EXTENT_M} m either way, got {v}",
                self.shape
            )));
        }
        Ok(Some(v))
    }

    fn required(&self, key: &str, what: &str) -> Result<f64, RouteError> {
        self.number(key, what)?.ok_or_else(|| invalid(format!("{} route needs {key}=… ({what})", self.shape)))
    }

    /// A number that must be > 0.
    fn positive(&self, key: &str, what: &str, default: Option<f64>) -> Result<f64, RouteError> {
        let v = match (self.number(key, what)?, default) {
            (Some(v), _) => v,
            (None, Some(d)) => d,
            (None, None) => self.required(key, what)?,
        };
        if v <= 0.0 {
            return Err(invalid(format!("{} route needs {key} > 0, got {v}", self.shape)));
        }
        Ok(v)
    }
}

fn parse_line(rest: &str) -> Result<Shape, RouteError> {
    let keys = Keys::parse("line", rest, &["length"])?;
    Ok(Shape::Line { length_m: keys.positive("length", "metres", None)? })
}

fn parse_circle(rest: &str) -> Result<Shape, RouteError> {
    let keys = Keys::parse("circle", rest, &["radius", "turns", "direction"])?;
    let radius_m = keys.positive("radius", "metres", None)?;
    let turns = keys.positive("turns", "number of times around", Some(1.0))?;
    let ccw = match keys.get("direction").map(str::to_ascii_lowercase).as_deref() {
        None | Some("ccw") => true,
        Some("cw") => false,
        Some(other) => return Err(invalid(format!("circle route direction must be ccw or cw, got {other:?}"))),
    };
    Ok(Shape::Circle { radius_m, turns, ccw })
}

fn parse_sine(rest: &str) -> Result<Shape, RouteError> {
    let keys = Keys::parse("sine", rest, &["amplitude", "wavelength", "length"])?;
    Ok(Shape::Sine {
        amplitude_m: keys.required("amplitude", "metres")?,
        wavelength_m: keys.positive("wavelength", "metres", None)?,
        length_m: keys.positive("length", "metres along z", None)?,
    })
}

/// `x,z;x,z;…`, every item exactly two finite numbers.
fn parse_points(rest: &str) -> Result<Vec<DVec2>, RouteError> {
    let mut points = Vec::new();
    if rest.trim().is_empty() {
        return Err(invalid("polyline route needs at least two points x,z;x,z"));
    }
    for (i, item) in rest.split(';').enumerate() {
        let nums: Vec<&str> = item.split(',').map(str::trim).collect();
        let bad = || invalid(format!("polyline point {} is {:?}: expected two finite numbers x,z", i + 1, item.trim()));
        if nums.len() != 2 {
            return Err(bad());
        }
        let x: f64 = nums[0].parse().map_err(|_| bad())?;
        let z: f64 = nums[1].parse().map_err(|_| bad())?;
        if !x.is_finite() || !z.is_finite() {
            return Err(bad());
        }
        points.push(DVec2::new(x, z));
    }
    match check_points(points)? {
        Shape::Polyline { points } => Ok(points),
        _ => unreachable!("check_points makes polylines"),
    }
}

/// Points of a polyline closer than this to the previous one are merged into it (the
/// route's first and last points stay where they are): a corner drawn with an extra
/// point a fraction of a millimetre past it left a segment too short to fillet, and the
/// body turned 24° a frame there.
pub const MERGE_POINT_M: f64 = 0.005;

/// Merges near-repeated consecutive points ([`MERGE_POINT_M`]; the first and last stay)
/// and checks what is left: finite, within [`MAX_EXTENT_M`], at least two distinct
/// points.
fn check_points(points: Vec<DVec2>) -> Result<Shape, RouteError> {
    if let Some(p) = points.iter().find(|p| !p.is_finite()) {
        return Err(invalid(format!("route point ({}, {}) is not finite", p.x, p.y)));
    }
    if let Some(p) = points.iter().find(|p| p.abs().max_element() > MAX_EXTENT_M) {
        return Err(invalid(format!(
            "route point ({}, {}) is farther than {MAX_EXTENT_M} m from the origin",
            p.x, p.y
        )));
    }
    let given = points.len();
    let mut kept: Vec<DVec2> = Vec::with_capacity(given);
    let last = points.last().copied();
    for p in points {
        if kept.last().is_none_or(|q| q.distance(p) > MERGE_POINT_M) {
            kept.push(p);
        }
    }
    // The route ends at its last point: it replaces a kept point it was merged into
    // (unless that is the start), or is appended if it was within 1 nm of the start.
    if let Some(end) = last {
        if kept.last().is_some_and(|q| q.distance(end) > SAME_POINT_M) {
            if kept.len() > 1 {
                *kept.last_mut().unwrap() = end;
            } else {
                kept.push(end);
            }
        }
    }
    if kept.len() < 2 {
        return Err(invalid(format!("a route needs at least two distinct points, got {} ({given} given)", kept.len())));
    }
    Ok(Shape::Polyline { points: kept })
}
