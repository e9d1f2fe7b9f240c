//! Many routes on one graph: the routes file, shards, and planning every route on one
//! derived [`PlanGraph`] on all cores.
//!
//! A routes file has one route a line, `NAME ROUTE`: NAME is `[A-Za-z0-9_.-]+` and names
//! the plan (`NAME.mpsplan`), ROUTE is any route spec (`circle:radius=3`) or the path of a
//! JSON route file, relative to the routes file's folder when not absolute. `#` starts a
//! comment; blank lines are skipped. [`RoutesFile::read`] checks every line before any
//! planning starts and names the file and line of the first bad one; a name used twice
//! is refused.
//!
//! A shard `K/N` keeps the route lines whose index among route lines (0-based, comments
//! and blank lines not counted) is K modulo N, so N processes given `0/N` … `N−1/N` plan
//! every route exactly once between them, with no coordination but the file.
//!
//! [`plan_all`] derives the planner's view of the graph once and plans the routes in
//! parallel; each plan is the one [`crate::plan`] makes for that route alone (the searches
//! are deterministic and share nothing mutable), so a batch writes the same bytes as one
//! process per route.
//!
//! ```
//! use mps_plan::batch::{RoutesFile, Shard};
//! let f = RoutesFile::parse("routes.txt".as_ref(), "# two routes\nring circle:radius=3\n\nstraight line:length=8\n").unwrap();
//! assert_eq!(f.routes.len(), 2);
//! assert_eq!((f.routes[1].name.as_str(), f.routes[1].line), ("straight", 4));
//! let s: Shard = "1/2".parse().unwrap();
//! assert_eq!(s.select(&f.routes).map(|r| r.name.as_str()).collect::<Vec<_>>(), ["straight"]);
//! let e = RoutesFile::parse("routes.txt".as_ref(), "a line:length=5\na circle:radius=2\n").unwrap_err();
//! assert_eq!(e.to_string(), "routes.txt:2: duplicate route name \"a\" (first on line 1)");
//! ```

use crate::{plan_on, validate, view::PlanGraph, Config, PlanError, Planned};
use mps_model::fingerprint::Fingerprint;
use mps_model::formats::graph::GraphFile;
use mps_model::progress::Progress;
use mps_model::route::{Route, RouteError};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// One route line of a routes file.
#[derive(Debug, Clone)]
pub struct RouteLine {
    /// The plan's name (`NAME.mpsplan`).
    pub name: String,
    /// The 1-based line number in the file.
    pub line: usize,
    /// The route's text as written on the line.
    pub text: String,
    /// The parsed route.
    pub route: Route,
}

/// A parsed, checked routes file.
#[derive(Debug, Clone)]
pub struct RoutesFile {
    /// The file, as given.
    pub path: PathBuf,
    /// Its route lines in file order.
    pub routes: Vec<RouteLine>,
}

/// A bad routes file: the file, the line (none for a file-wide problem) and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct RoutesError {
    /// The routes file, as given.
    pub path: PathBuf,
    /// The 1-based line, if the problem is on one line.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

/// The shapes [`Route::parse`] knows by name; any other route text is a JSON file path.
const SHAPES: [&str; 4] = ["line", "circle", "sine", "polyline"];

impl RoutesFile {
    /// Reads and checks a routes file.
    pub fn read(path: &Path) -> Result<RoutesFile, RoutesError> {
        let text = std::fs::read(path).map_err(|e| RoutesError {
            path: path.into(),
            line: None,
            message: format!("cannot read it ({e})"),
        })?;
        let text = String::from_utf8(text).map_err(|e| RoutesError {
            path: path.into(),
            line: Some(1 + e.as_bytes()[..e.utf8_error().valid_up_to()].iter().filter(|&&b| b == b'\n').count()),
            message: "not UTF-8 text".into(),
        })?;
        RoutesFile::parse(path, &text)
    }

    /// Parses the text of the routes file `path` (JSON route paths resolve against its
    /// folder).
    pub fn parse(path: &Path, text: &str) -> Result<RoutesFile, RoutesError> {
        let dir = path.parent().unwrap_or(Path::new(""));
        let mut routes: Vec<RouteLine> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let err = |message: String| RoutesError { path: path.into(), line: Some(line), message };
            let content = raw.split_once('#').map_or(raw, |(before, _)| before).trim();
            if content.is_empty() {
                continue;
            }
            let (name, spec) = content.split_once(char::is_whitespace).unwrap_or((content, ""));
            let spec = spec.trim();
            if !name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-')) {
                return Err(err(format!("bad route name {name:?}: a name is letters, digits, `_`, `.` and `-`")));
            }
            if let Some(first) = routes.iter().find(|r| r.name == name) {
                return Err(err(format!("duplicate route name {name:?} (first on line {})", first.line)));
            }
            if spec.is_empty() {
                return Err(err(format!("route {name:?} has no route: expected `NAME ROUTE`")));
            }
            let route = parse_route(dir, spec).map_err(|e| err(format!("route {name:?}: {e}")))?;
            routes.push(RouteLine { name: name.to_string(), line, text: spec.to_string(), route });
        }
        if routes.is_empty() {
            return Err(RoutesError {
                path: path.into(),
                line: None,
                message: "no routes: expected lines `NAME ROUTE` (e.g. `ring circle:radius=3`)".into(),
            });
        }
        Ok(RoutesFile { path: path.into(), routes })
    }
}

/// A route spec, or a JSON route file relative to `dir`.
fn parse_route(dir: &Path, spec: &str) -> Result<Route, RouteError> {
    let prefix = spec.split_once(':').map(|(name, _)| name.trim().to_ascii_lowercase());
    let file = Path::new(spec);
    let file = if file.is_relative() { dir.join(file) } else { file.to_path_buf() };
    match prefix {
        Some(p) if SHAPES.contains(&p.as_str()) => Route::parse(spec),
        // `foo:bar` that is no file: let the spec parser name the unknown shape.
        Some(p)
            if p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !file.exists()
                && !spec.ends_with(".json") =>
        {
            Route::parse(spec)
        }
        _ => Route::from_json_file(&file),
    }
}

/// Shard `K/N`: the route lines whose index is K modulo N.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 ≤ k < n`.
    pub k: usize,
    /// The number of shards, at least 1.
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("expected K/N with 0 ≤ K < N (e.g. 0/4), got {s:?}");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

impl Shard {
    /// The whole file as one shard.
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    /// The route lines of this shard, in file order.
    pub fn select<'a>(&self, routes: &'a [RouteLine]) -> impl Iterator<Item = &'a RouteLine> {
        let (k, n) = (self.k, self.n);
        routes.iter().enumerate().filter(move |(i, _)| i % n == k).map(|(_, r)| r)
    }
}

/// Plans every route on `graph` (artifact fingerprint `graph_fingerprint`): the planner's
/// view of the graph is derived once and the routes share it, `jobs` at a time (all
/// cores when `None`). Each result is what [`crate::plan`] returns for that route; a
/// bad configuration fails the whole batch before any search.
pub fn plan_all(
    graph: &GraphFile,
    graph_fingerprint: &Fingerprint,
    routes: &[&Route],
    cfg: &Config,
    jobs: Option<usize>,
    progress: &dyn Progress,
) -> Result<Vec<Result<Planned, PlanError>>, PlanError> {
    validate(graph, cfg)?;
    let pg = PlanGraph::with_basis(graph, cfg.cost_basis);
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = jobs {
        pool = pool.num_threads(n.max(1));
    }
    let pool = pool.build().map_err(|e| PlanError::Config(format!("cannot start the worker threads: {e}")))?;
    progress.start("routes", routes.len() as u64);
    let results = pool.install(|| {
        routes
            .par_iter()
            .with_max_len(1)
            .map(|route| {
                let r = plan_on(graph, &pg, graph_fingerprint, route, cfg);
                progress.advance(1);
                r
            })
            .collect()
    });
    progress.finish();
    Ok(results)
}
