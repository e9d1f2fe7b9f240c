//! `mps run`: every stage in one command, with a content-addressed artifact cache.
//!
//! With `--cache DIR`, each artifact is stored as `DIR/<kind>-<fingerprint>.<ext>` where
//! the fingerprint is computed *before* the stage runs, from exactly what determines its
//! output (like cargo's fingerprints): the library's from the input files' bytes and the
//! extract parameters, the graph's from the library's fingerprint and the graph
//! parameters, the plan's from the graph's fingerprint, the route and the plan
//! parameters — never paths or times. A cached artifact is reused only if it reads back
//! whole (every header and checksum check) with the expected fingerprint; anything else is
//! rebuilt and replaced. Writes are atomic, so two runs filling one cache at once each
//! leave a complete artifact (the same bytes), never a torn one.

use crate::args::ExtractKnobs;
use crate::cmd::assemble::{output_kinds, render, write_all, AssembleKnobs};
use crate::cmd::graph::GraphKnobs;
use crate::cmd::plan::PlanKnobs;
use crate::cmd::Output;
use crate::failure::{bad, Result};
use crate::progress::Bar;
use clap::Args;
use mps_model::fingerprint::Fingerprint;
use mps_model::formats::{graph::GraphFile, library::LibraryFile, plan::PlanFile};
use mps_model::route::Route;
use serde_json::json;
use std::path::{Path, PathBuf};

/// `mps run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Clips (.bvh, .gltf, .glb) or folders searched recursively for them.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The route: line:…, circle:…, sine:…, polyline:… or a JSON file.
    #[arg(long)]
    pub route: String,
    /// Outputs: .bvh, .glb, .svg or .html (an animated viewer page), by extension; may repeat.
    #[arg(short, long, required = true)]
    pub output: Vec<PathBuf>,
    /// Cache folder for the library, graph and plan, keyed by content fingerprints.
    #[arg(long)]
    pub cache: Option<PathBuf>,
    #[command(flatten)]
    pub extract: ExtractKnobs,
    #[command(flatten)]
    pub graph: GraphKnobs,
    #[command(flatten)]
    pub plan: PlanKnobs,
    #[command(flatten)]
    pub assemble: AssembleKnobs,
    #[command(flatten)]
    pub preset: crate::args::Preset,
}

/// The cache file of an artifact with this fingerprint.
fn cache_path(dir: &Path, kind: &str, fp: &Fingerprint, ext: &str) -> PathBuf {
    dir.join(format!("{kind}-{}.{ext}", fp.to_hex()))
}

/// Loads a cached artifact if it is complete and has the expected fingerprint; else says
/// why it cannot be reused.
fn cached<T>(
    path: Option<&Path>,
    want: &Fingerprint,
    load: impl Fn(&Path) -> std::result::Result<(Fingerprint, T), String>,
) -> std::result::Result<T, String> {
    let Some(p) = path else { return Err(String::new()) };
    if !p.is_file() {
        return Err(why_missing(p));
    }
    match load(p) {
        Ok((fp, v)) if fp == *want => Ok(v),
        Ok((fp, _)) => {
            Err(format!("{} holds fingerprint {}, not {}; replacing it", p.display(), fp.short(), want.short()))
        }
        Err(e) => Err(format!("{} does not read back ({e}); replacing it", p.display())),
    }
}

/// Why the cache has no entry at `path` (`DIR/<kind>-<fingerprint>.<ext>`): entries of
/// that kind made by other code (another version or build: fingerprints cover the code),
/// or none for these inputs and parameters.
fn why_missing(path: &Path) -> String {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let kind = name.split('-').next().unwrap_or_default().to_string();
    let ext = path.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
    let here = mps_model::artifact::producer();
    let mut others: Vec<String> = Vec::new();
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if !(n.starts_with(&format!("{kind}-")) && n.ends_with(&format!(".{ext}"))) {
            continue;
        }
        let head = mps_model::artifact::read_head(&e.path()).ok();
        let producer = head.and_then(|h| mps_model::artifact::decode_header(&e.path(), &h).ok()).map(|h| h.producer);
        if let Some(p) = producer.filter(|p| *p != here) {
            if !others.contains(&p) {
                others.push(p);
            }
        }
    }
    if others.is_empty() {
        format!("no cached {kind} for these inputs and parameters ({name})")
    } else {
        format!(
            "the cached {kind} entries were made by other code ({}; this is {here}), and fingerprints cover the code",
            others.join(", ")
        )
    }
}

/// The artifact cached at `path` if its fingerprint is `want` (then noted as reused), else
/// the one `build` makes (with its fingerprint), stored in the cache by `save`; why it was
/// rebuilt is noted in `rebuilt`.
fn reuse_or_build<'k, T>(
    path: Option<&Path>,
    want: &Fingerprint,
    (kind, reused, rebuilt, quiet): (&'k str, &mut Vec<&'k str>, &mut Vec<(&'k str, String)>, bool),
    load: impl Fn(&Path) -> std::result::Result<(Fingerprint, T), String>,
    build: impl FnOnce() -> Result<(T, Fingerprint)>,
    save: impl Fn(&T, &Path, &Fingerprint) -> std::io::Result<()>,
) -> Result<T> {
    let why = match cached(path, want, load) {
        Ok(v) => {
            reused.push(kind);
            return Ok(v);
        }
        Err(why) => why,
    };
    let (v, fp) = build()?;
    // Said once the stage has succeeded: bad input still gets its one error line.
    if path.is_some() {
        if !quiet {
            eprintln!("mps run: built the {kind}: {why}");
        }
        rebuilt.push((kind, why));
    }
    save_to(path, |p| save(&v, p, &fp))?;
    Ok(v)
}

/// Stores an artifact in the cache, making the cache folder when the first one is stored
/// (so that a run refused for bad input leaves nothing behind, not even the folder).
fn save_to(path: Option<&Path>, save: impl Fn(&Path) -> std::io::Result<()>) -> Result<()> {
    let Some(p) = path else { return Ok(()) };
    if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| bad(format!("{}: cannot create the cache folder: {e}", dir.display())))?;
    }
    save(p).map_err(|e| bad(format!("{}: cannot write the cache: {e}", p.display())))
}

/// Runs `mps run`.
pub fn run(a: &RunArgs, out: &Output) -> Result<()> {
    let kinds = output_kinds(&a.output)?;
    let route = Route::parse(&a.route).map_err(|e| bad(format!("--route: {e}")))?;
    let files = crate::cmd::extract::expand_inputs(&a.inputs)?;
    let extract_cfg = a.preset.apply(crate::cmd::extract::config(&a.extract, &files)?);
    let graph_cfg = a.preset.apply(crate::cmd::graph::config(&a.graph)?);
    graph_cfg.validate().map_err(bad)?;
    let plan_cfg = a.preset.apply(crate::cmd::plan::config(&a.plan)?);
    let assemble_cfg = a.preset.apply(a.assemble.config());
    let cache = a.cache.as_deref();
    let bar = Bar::new(out.quiet || out.json);
    let mut reused: Vec<&str> = Vec::new();
    let mut rebuilt: Vec<(&str, String)> = Vec::new();

    // Library.
    let bytes: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(f).map_err(|e| bad(format!("{}: cannot read: {e}", f.display()))))
        .collect::<Result<_>>()?;
    let lib_fp = mps_extract::fingerprint(&extract_cfg, &files, &bytes);
    let lib_path = cache.map(|d| cache_path(d, "library", &lib_fp, "mpslib"));
    let library = reuse_or_build(
        lib_path.as_deref(),
        &lib_fp,
        ("library", &mut reused, &mut rebuilt, out.quiet),
        |p| LibraryFile::load(p).map(|(h, l)| (h.fingerprint, l)).map_err(|e| e.to_string()),
        || mps_extract::extract(&files, &extract_cfg, &bar).map_err(bad),
        |lib, p, fp| lib.save(p, fp),
    )?;

    // Graph.
    let graph_fp = mps_graph_build::fingerprint(&lib_fp, &mps_graph_build::params(&graph_cfg, library.fps));
    let graph_path = cache.map(|d| cache_path(d, "graph", &graph_fp, "mpsgraph"));
    let graph = reuse_or_build(
        graph_path.as_deref(),
        &graph_fp,
        ("graph", &mut reused, &mut rebuilt, out.quiet),
        |p| GraphFile::load(p).map(|(h, g)| (h.fingerprint, g)).map_err(|e| e.to_string()),
        || {
            let built = mps_graph_build::build(library, &lib_fp, &graph_cfg, &bar).map_err(bad)?;
            if built.fingerprint != graph_fp {
                return Err(bad("internal error: the graph's fingerprint changed while building it"));
            }
            Ok((built.graph, built.fingerprint))
        },
        |graph, p, fp| graph.save(p, fp),
    )?;

    // Plan.
    let plan_fp = mps_plan::fingerprint(&graph_fp, &route, &plan_cfg);
    let plan_path = cache.map(|d| cache_path(d, "plan", &plan_fp, "mpsplan"));
    let plan = reuse_or_build(
        plan_path.as_deref(),
        &plan_fp,
        ("plan", &mut reused, &mut rebuilt, out.quiet),
        |p| PlanFile::load(p).map(|(h, pl)| (h.fingerprint, pl)).map_err(|e| e.to_string()),
        || {
            let planned = mps_plan::plan(&graph, &graph_fp, &route, &plan_cfg)
                .map_err(|e| crate::cmd::plan::plan_failure(e, Path::new("the graph"), &a.route, &route))?;
            Ok((planned.plan, planned.fingerprint))
        },
        |plan, p, fp| plan.save(p, fp),
    )?;

    // Motion.
    let assembled = mps_assemble::assemble(&graph, &graph_fp, &plan, &assemble_cfg).map_err(bad)?;
    let title = a.output[0].file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let rendered = render(&assembled, &graph, &kinds, &title);
    write_all(&a.output, &rendered)?;
    let summary = json!({
        "outputs": a.output.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "frames": assembled.clip.frames(),
        "primitives": plan.steps.len(),
        "cost": plan.cost,
        "reused": reused,
        "rebuilt": rebuilt.iter().map(|(k, why)| json!({"kind": k, "reason": why})).collect::<Vec<_>>(),
        "library_fingerprint": lib_fp.to_hex(),
        "graph_fingerprint": graph_fp.to_hex(),
        "plan_fingerprint": plan_fp.to_hex(),
    });
    let human = format!(
        "{}: {} frames from {} primitives along {} (cache: {})",
        a.output.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "),
        assembled.clip.frames(),
        plan.steps.len(),
        route.spec(),
        if reused.is_empty() { "nothing reused".to_string() } else { format!("reused {}", reused.join(", ")) }
    );
    out.emit(&summary, &human)
}
