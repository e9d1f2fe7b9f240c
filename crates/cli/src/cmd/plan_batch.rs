//! `mps plan GRAPH --routes FILE -o DIR [--shard K/N] [--jobs N]`: many routes, one graph
//! load, all cores.

use crate::cmd::plan::{plan_json, PlanArgs};
use crate::cmd::Output;
use crate::failure::{bad, Failure, Result};
use mps_model::formats::graph::GraphFile;
use mps_plan::batch::{plan_all, RouteLine, RoutesFile, Shard};
use mps_plan::{Config, PlanError};
use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;

/// Plans every route of `file` (of this shard) into `a.output`, a folder. Input errors
/// (the routes file, the graph, the folder) are found before anything is written; a
/// route without a plan does not stop the others, and the command then exits 1 naming
/// every such route.
pub fn run(a: &PlanArgs, file: &Path, cfg: Config, out: &Output) -> Result<()> {
    let routes = RoutesFile::read(file).map_err(bad)?;
    let shard = a.shard.unwrap_or(Shard::ALL);
    let chosen: Vec<&RouteLine> = shard.select(&routes.routes).collect();
    let dir = &a.output;
    if dir.exists() && !dir.is_dir() {
        return Err(bad(format!("{}: not a folder (with --routes, -o names the folder for the plans)", dir.display())));
    }
    let (header, graph) = GraphFile::load_with(&a.graph, mps_model::formats::graph::Frames::None).map_err(bad)?;
    let t0 = Instant::now();
    let shapes: Vec<_> = chosen.iter().map(|r| &r.route).collect();
    let bar = crate::progress::Bar::new(out.quiet || out.json);
    let jobs = a.jobs.map(|n| n as usize);
    let results = plan_all(&graph, &header.fingerprint, &shapes, &cfg, jobs, &bar).map_err(|e| bad(e.to_string()))?;
    let secs = t0.elapsed().as_secs_f64();
    std::fs::create_dir_all(dir).map_err(|e| bad(format!("{}: cannot make the folder: {e}", dir.display())))?;
    let mut written: Vec<Value> = Vec::new();
    let mut failed: Vec<(&RouteLine, String)> = Vec::new();
    for (r, result) in chosen.iter().zip(results) {
        match result {
            Ok(planned) => {
                let path = dir.join(format!("{}.mpsplan", r.name));
                planned
                    .plan
                    .save(&path, &planned.fingerprint)
                    .map_err(|e| bad(format!("{}: cannot write: {e}", path.display())))?;
                let mut v = plan_json(&planned.plan);
                if let Some(o) = v.as_object_mut() {
                    o.insert("name".into(), json!(r.name));
                    o.insert("output".into(), json!(path.display().to_string()));
                }
                written.push(v);
            }
            Err(PlanError::NoPlan(why)) => failed.push((r, why.to_string())),
            Err(PlanError::Config(m)) => return Err(bad(m)),
            Err(PlanError::Control(c)) => {
                let e = super::plan::plan_failure(PlanError::Control(c), &a.graph, &r.text, &r.route);
                match e {
                    crate::failure::Failure::NoResult(m) => failed.push((r, m)),
                    other => return Err(other),
                }
            }
        }
    }
    let shard_text = if shard == Shard::ALL {
        String::new()
    } else {
        format!(" (shard {}/{} of {} routes)", shard.k, shard.n, routes.routes.len())
    };
    let summary = json!({
        "routes_file": file.display().to_string(),
        "output": dir.display().to_string(),
        "shard": [shard.k, shard.n],
        "routes": chosen.len(),
        "planned": written.len(),
        "failed": failed.iter().map(|(r, why)| json!({"name": r.name, "line": r.line, "route": r.text, "reason": why})).collect::<Vec<_>>(),
        "wall_time_s": secs,
        "plans": written,
    });
    let mut human = format!(
        "{}: {} of {} routes planned{shard_text}, {} without a plan, in {secs:.3} s",
        dir.display(),
        written.len(),
        chosen.len(),
        failed.len()
    );
    for (r, why) in &failed {
        human.push_str(&format!("\n  no plan for {} (line {}, {}): {why}", r.name, r.line, r.route.spec()));
    }
    out.emit(&summary, &human)?;
    if failed.is_empty() {
        return Ok(());
    }
    let names: Vec<String> = failed.iter().map(|(r, _)| format!("{} (line {})", r.name, r.line)).collect();
    Err(Failure::NoResult(format!(
        "{}: {} of {} routes found no plan: {}; the other plans are written",
        file.display(),
        failed.len(),
        chosen.len(),
        names.join(", ")
    )))
}
