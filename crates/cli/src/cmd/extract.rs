//! `mps extract`: clips → primitive library.

use crate::args::{parse_feet, read_labels, ExtractArgs, ExtractKnobs};
use crate::cmd::Output;
use crate::failure::{bad, Result};
use crate::progress::Bar;
use mps_extract::{CanonConfig, Components, Config};
use serde_json::json;
use std::path::PathBuf;

/// Expands folders (recursively, sorted) into motion files; files are kept as given
/// ([`mps_io::motion_files`]).
pub fn expand_inputs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    mps_io::motion_files(inputs).map_err(|e| bad(e.to_string()))
}

/// The extract configuration from the flags, for the clip files `files`.
pub fn config(a: &ExtractKnobs, files: &[PathBuf]) -> Result<Config> {
    let stems: Vec<String> = files.iter().map(|f| mps_extract::clip_name(f)).collect();
    Ok(Config {
        canon: CanonConfig { scale: a.scale, up: a.up.into(), fps: a.fps, skip_frames: a.skip_frames },
        components: match a.components {
            Some(c) => Components::Count(c),
            None => Components::Variance(a.variance),
        },
        t_min: a.tmin,
        threshold: a.threshold,
        backend: a.svd.into(),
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
    out.warn_if_footless(&lib.body);
    out.warn_if_up_contradicts(&files, cfg.canon.up);
    let frames: u64 = lib.clips.iter().map(|c| c.frames as u64).sum();
    let n = lib.primitives.len().max(1) as f64;
    let mean_len = lib.primitives.iter().map(|p| (p.end - p.start) as f64).sum::<f64>() / n;
    let summary = json!({
        "output": a.output.display().to_string(),
        "clips": lib.clips.len(),
        "frames": frames,
        "primitives": lib.primitives.len(),
        "mean_primitive_frames": mean_len,
        "mean_primitive_s": mean_len / lib.body.fps,
        "fingerprint": fp.to_hex(),
    });
    let human = format!(
        "{}: {} clips, {} frames, {} primitives, mean primitive {:.1} frames ({:.2} s)",
        a.output.display(),
        lib.clips.len(),
        frames,
        lib.primitives.len(),
        mean_len,
        mean_len / lib.body.fps
    );
    out.emit(&summary, &human)
}
