//! `mps run`: every stage in one command, with a content-addressed artifact cache.
//!
//! With `--cache DIR`, the library, graph and plan are kept in a content-addressed cache
//! ([`mps_model::cache`]): each is reused when an entry with the fingerprint of exactly
//! what determines it reads back whole, else rebuilt and stored, saying why.

use crate::args::ExtractKnobs;
use crate::cmd::assemble::{output_kinds, render, write_all, AssembleKnobs};
use crate::cmd::graph::GraphKnobs;
use crate::cmd::plan::PlanKnobs;
use crate::cmd::Output;
use crate::failure::{bad, Result};
use crate::progress::Bar;
use clap::Args;
use mps_model::cache::Cache;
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

/// The cached stages of one run (library, graph, plan) and what each did.
struct Stages<'a> {
    cache: Option<Cache<'a>>,
    quiet: bool,
    /// The kinds reused from the cache.
    reused: Vec<&'static str>,
    /// The kinds rebuilt, each with why.
    rebuilt: Vec<(&'static str, String)>,
}

impl Stages<'_> {
    /// The `kind` of artifact (file extension `ext`) cached under fingerprint `want` if it
    /// reads back (then noted as reused), else the one `build` makes (with its
    /// fingerprint), stored in the cache by `save`; why it was rebuilt is noted in
    /// `rebuilt` and, unless quiet, said. Without a cache, just built.
    fn reuse_or_build<T>(
        &mut self,
        (kind, ext, want): (&'static str, &str, &Fingerprint),
        load: impl FnOnce(&Path) -> std::result::Result<(Fingerprint, T), String>,
        build: impl FnOnce() -> Result<(T, Fingerprint)>,
        save: impl FnOnce(&T, &Path, &Fingerprint) -> std::io::Result<()>,
    ) -> Result<T> {
        let Some(cache) = self.cache else { return Ok(build()?.0) };
        let entry = cache.path(kind, want, ext);
        let why = match cache.lookup(&entry, want, load) {
            Ok(v) => {
                self.reused.push(kind);
                return Ok(v);
            }
            Err(why) => why,
        };
        let (v, fp) = build()?;
        // Said once the stage has succeeded: bad input still gets its one error line.
        if !self.quiet {
            eprintln!("mps run: built the {kind}: {why}");
        }
        self.rebuilt.push((kind, why));
        cache.store(&entry, |p| save(&v, p, &fp)).map_err(|e| bad(e.to_string()))?;
        Ok(v)
    }
}

/// The clip name and blake3 of each input's bytes, one file in memory at a time.
fn hash_inputs(files: &[PathBuf]) -> Result<Vec<(String, Fingerprint)>> {
    files
        .iter()
        .map(|f| {
            let bytes = std::fs::read(f).map_err(|e| bad(format!("{}: cannot read: {e}", f.display())))?;
            Ok((mps_extract::clip_name(f), mps_model::fingerprint::of_bytes(&bytes)))
        })
        .collect()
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
    let cache = a.cache.as_deref().map(Cache::new);
    let mut stages = Stages { cache, quiet: out.quiet, reused: Vec::new(), rebuilt: Vec::new() };
    let bar = Bar::new(out.quiet || out.json);

    // Library.
    let lib_fp = mps_extract::fingerprint_of_hashes(&extract_cfg, &hash_inputs(&files)?);
    let library = stages.reuse_or_build(
        ("library", "mpslib", &lib_fp),
        |p| LibraryFile::load(p).map(|(h, l)| (h.fingerprint, l)).map_err(|e| e.to_string()),
        || mps_extract::extract(&files, &extract_cfg, &bar).map_err(bad),
        |lib, p, fp| lib.save(p, fp),
    )?;
    out.warn_if_footless(&library.body);
    out.warn_if_up_contradicts(&files, extract_cfg.canon.up);

    // Graph.
    let graph_fp = mps_graph_build::fingerprint(&lib_fp, &mps_graph_build::params(&graph_cfg, library.body.fps));
    let graph = stages.reuse_or_build(
        ("graph", "mpsgraph", &graph_fp),
        |p| GraphFile::load(p).map(|(h, g)| (h.fingerprint, g)).map_err(|e| e.to_string()),
        || {
            let mut built = mps_graph_build::build(library, &lib_fp, &graph_cfg, &bar).map_err(bad)?;
            if built.fingerprint != graph_fp {
                return Err(bad("internal error: the graph's fingerprint changed while building it"));
            }
            built.graph.straight = mps_plan::straight_table(&built.graph);
            built.graph.ladder = mps_plan::ratio_ladder(&built.graph);
            Ok((built.graph, built.fingerprint))
        },
        |graph, p, fp| graph.save(p, fp),
    )?;

    // Plan.
    let plan_fp = mps_plan::fingerprint(&graph_fp, &route, &plan_cfg);
    let plan = stages.reuse_or_build(
        ("plan", "mpsplan", &plan_fp),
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
    out.warn_if_glb_imprecise(&assembled.clip, &kinds);
    let Stages { reused, rebuilt, .. } = stages;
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
