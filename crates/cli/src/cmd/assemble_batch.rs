//! `mps assemble PLAN... --graph GRAPH --out-dir DIR --format bvh[,glb,svg]`: every plan
//! on one graph load, `DIR/STEM.EXT` for each plan and format.

use crate::cmd::assemble::{output_kinds, render, write_all, AssembleArgs};
use crate::cmd::Output;
use crate::failure::{bad, Failure, Result};
use mps_model::formats::graph::GraphFile;
use mps_model::formats::plan::PlanFile;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Assembles every plan of `a` into `dir`. Every plan is read and checked against the
/// graph, and the formats and output names checked, before anything is written.
pub fn run(a: &AssembleArgs, dir: &Path, out: &Output) -> Result<()> {
    let formats: Vec<String> = a.format.iter().map(|f| f.trim().trim_start_matches('.').to_string()).collect();
    for f in &formats {
        output_kinds(&[PathBuf::from(format!("x.{f}"))]).map_err(|e| match e {
            Failure::BadInput(m) => bad(format!("--format {f}: {}", m.split_once(": ").map_or(m.as_str(), |x| x.1))),
            e => e,
        })?;
    }
    if dir.exists() && !dir.is_dir() {
        return Err(bad(format!("{}: not a folder (--out-dir names the folder for the outputs)", dir.display())));
    }
    let mut stems: Vec<String> = Vec::new();
    let mut plans: Vec<PlanFile> = Vec::new();
    for p in &a.plan {
        let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        if let Some(i) = stems.iter().position(|s| *s == stem) {
            return Err(bad(format!(
                "{}: its outputs would overwrite those of {} (the same name {stem:?} in --out-dir)",
                p.display(),
                a.plan[i].display()
            )));
        }
        stems.push(stem);
        plans.push(PlanFile::load(p).map_err(bad)?.1);
    }
    // Only the frames of the clips the plans use are read.
    let vertices: Vec<u32> = plans.iter().flat_map(|p| p.steps.iter().map(|s| s.vertex)).collect();
    let (gh, graph) = GraphFile::load_for_assembly(&a.graph, &vertices).map_err(bad)?;
    let cfg = a.preset.apply(a.knobs.config());
    // The wrong graph is refused before any output, with assemble's own words.
    if let Some((path, plan)) = a.plan.iter().zip(&plans).find(|(_, p)| p.graph_fingerprint != gh.fingerprint.0) {
        let e = mps_assemble::assemble(&graph, &gh.fingerprint, plan, &cfg)
            .err()
            .map_or_else(|| "the plan was made on another graph".to_string(), |e| e.to_string());
        return Err(bad(format!("{}: {e}", path.display())));
    }
    std::fs::create_dir_all(dir).map_err(|e| bad(format!("{}: cannot make the folder: {e}", dir.display())))?;
    let mut written = Vec::new();
    let mut frames = 0usize;
    let bar = crate::progress::Bar::new(out.quiet || out.json);
    mps_model::progress::Progress::start(&bar, "plans", plans.len() as u64);
    for ((path, plan), stem) in a.plan.iter().zip(&plans).zip(&stems) {
        let assembled = mps_assemble::assemble(&graph, &gh.fingerprint, plan, &cfg)
            .map_err(|e| bad(format!("{}: {e}", path.display())))?;
        let outputs: Vec<PathBuf> = formats.iter().map(|f| dir.join(format!("{stem}.{f}"))).collect();
        let kinds = output_kinds(&outputs)?;
        write_all(&outputs, &render(&assembled, &graph, &kinds, stem))?;
        out.warn_if_glb_imprecise(&assembled.clip, &kinds);
        frames += assembled.clip.frames();
        written.extend(outputs.iter().map(|p| p.display().to_string()));
        mps_model::progress::Progress::advance(&bar, 1);
    }
    mps_model::progress::Progress::finish(&bar);
    let summary =
        json!({ "out_dir": dir.display().to_string(), "plans": plans.len(), "outputs": written, "frames": frames });
    let human = format!("{}: {} plans, {} files, {frames} frames", dir.display(), plans.len(), written.len());
    out.emit(&summary, &human)
}
