//! `mps extract`: clips → primitive library.

use crate::args::{parse_feet, read_labels, ExtractArgs, ExtractKnobs, Scale};
use crate::cmd::Output;
use crate::failure::{bad, Result};
use crate::progress::Bar;
use mps_extract::{Backend, CanonConfig, Components, Config, Up};
use serde_json::json;
use std::path::PathBuf;

/// Expands folders (recursively, sorted) into motion files; files are kept as given.
pub fn expand_inputs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let mut found: Vec<PathBuf> =
                walk(p)?.into_iter().filter(|f| mps_io::Format::of_path(f).is_some()).collect();
            found.sort();
            if found.is_empty() {
                return Err(bad(format!("{}: folder holds no .bvh, .gltf or .glb files", p.display())));
            }
            files.extend(found);
        } else if p.exists() {
            if mps_io::Format::of_path(p).is_none() {
                return Err(bad(format!(
                    "{}: unknown motion format: expected a .bvh, .gltf or .glb file",
                    p.display()
                )));
            }
            files.push(p.clone());
        } else {
            return Err(bad(format!("{}: no such file or folder", p.display())));
        }
    }
    Ok(files)
}

/// Every file below `dir`, following links to folders but entering each folder once
/// (by its canonical path), so that a link back up the tree cannot make the walk endless
/// (two links to `.` used to make it 2⁴⁰ paths long).
fn walk(dir: &std::path::Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let canonical = d.canonicalize().map_err(|e| bad(format!("{}: cannot read folder: {e}", d.display())))?;
        if !seen.insert(canonical) {
            continue;
        }
        let entries = std::fs::read_dir(&d).map_err(|e| bad(format!("{}: cannot read folder: {e}", d.display())))?;
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p);
            }
        }
    }
    Ok(out)
}

/// The extract configuration from the flags, for the clip files `files`.
pub fn config(a: &ExtractKnobs, files: &[PathBuf]) -> Result<Config> {
    let stems: Vec<String> =
        files.iter().map(|f| f.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()).collect();
    Ok(Config {
        canon: CanonConfig {
            scale: match a.scale {
                Scale::Auto => mps_extract::Scale::Auto,
                Scale::MetresPerUnit(s) => mps_extract::Scale::MetresPerUnit(s),
            },
            up: match a.up.as_str() {
                "y" => Up::Y,
                "z" => Up::Z,
                _ => Up::Auto,
            },
            fps: a.fps,
            skip_frames: a.skip_frames,
        },
        components: match a.components {
            Some(c) => Components::Count(c),
            None => Components::Variance(a.variance),
        },
        t_min: a.tmin,
        threshold: a.threshold,
        backend: if a.svd == "lapack" { Backend::Lapack } else { Backend::Nalgebra },
        feet: a.feet.as_deref().map(parse_feet).transpose().map_err(bad)?,
        labels: a.labels.as_deref().map(|p| read_labels(p, &stems)).transpose().map_err(bad)?.unwrap_or_default(),
    })
}

/// Runs `mps extract`.
pub fn run(a: &ExtractArgs, out: &Output) -> Result<()> {
    let files = expand_inputs(&a.inputs)?;
    let cfg = a.preset.apply(config(&a.knobs, &files)?);
    let bar = Bar::new(out.quiet || out.json);
    let (lib, fp) = mps_extract::extract(&files, &cfg, &bar).map_err(bad)?;
    lib.save(&a.output, &fp).map_err(|e| bad(format!("{}: cannot write: {e}", a.output.display())))?;
    let frames: u64 = lib.clips.iter().map(|c| c.frames as u64).sum();
    let n = lib.primitives.len().max(1) as f64;
    let mean_len = lib.primitives.iter().map(|p| (p.end - p.start) as f64).sum::<f64>() / n;
    let summary = json!({
        "output": a.output.display().to_string(),
        "clips": lib.clips.len(),
        "frames": frames,
        "primitives": lib.primitives.len(),
        "mean_primitive_frames": mean_len,
        "mean_primitive_s": mean_len / lib.fps,
        "fingerprint": fp.to_hex(),
    });
    let human = format!(
        "{}: {} clips, {} frames, {} primitives, mean primitive {:.1} frames ({:.2} s)",
        a.output.display(),
        lib.clips.len(),
        frames,
        lib.primitives.len(),
        mean_len,
        mean_len / lib.fps
    );
    out.emit(&summary, &human)
}
