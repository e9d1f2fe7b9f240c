//! `mps inspect`: what a file is. For an artifact, its header (kind, format version,
//! producer, fingerprint, payload size) and a summary of its payload; for a clip, its
//! size, rate, skeleton and detected unit.

use crate::args::InspectArgs;
use crate::cmd::Output;
use crate::failure::{bad, Result};
use mps_model::artifact::{self, ArtifactKind, MAGIC};
use mps_model::formats::library::LibraryFile;
use mps_model::units;
use serde_json::{json, Value};

/// Runs `mps inspect`.
pub fn run(a: &InspectArgs, out: &Output) -> Result<()> {
    if a.file.is_dir() {
        return Err(bad(format!("{}: is a directory, not a file", a.file.display())));
    }
    let bytes = artifact::read_file(&a.file).map_err(bad)?;
    let (value, shown) = if bytes.starts_with(&MAGIC[..4]) || mps_io::Format::of_path(&a.file).is_none() {
        inspect_artifact(&a.file, &bytes)?
    } else {
        let v = inspect_clip(&a.file)?;
        (v.clone(), v)
    };
    out.emit(&value, &human(&shown))
}

/// The artifact's JSON, and what its human form shows (the same but for plans, whose
/// per-step records are left out).
fn inspect_artifact(path: &std::path::Path, bytes: &[u8]) -> Result<(Value, Value)> {
    let h = artifact::decode_header(path, bytes).map_err(bad)?;
    let mut v = json!({
        "kind": h.kind.name(),
        "format_version": h.format_version,
        "producer": h.producer,
        "fingerprint": h.fingerprint.to_hex(),
        "payload_bytes": h.payload_len,
    });
    let (summary, shown) = match h.kind {
        ArtifactKind::Library => library_summary(path).map(|s| (s.clone(), s))?,
        ArtifactKind::Graph => super::graph::summary(path).map(|s| (s.clone(), s))?,
        ArtifactKind::Plan => super::plan::summary(path)?,
    };
    let mut human = v.clone();
    for (obj, more) in [(&mut v, summary), (&mut human, shown)] {
        if let (Some(obj), Value::Object(more)) = (obj.as_object_mut(), more) {
            obj.extend(more);
        }
    }
    Ok((v, human))
}

fn library_summary(path: &std::path::Path) -> Result<Value> {
    let (_, lib) = LibraryFile::load(path).map_err(bad)?;
    let per_clip: Vec<Value> = lib
        .clips
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let prims = lib.primitives.iter().filter(|p| p.clip as usize == i).count();
            json!({"name": c.name, "frames": c.frames, "primitives": prims, "skipped_frames": c.skipped_frames, "labels": c.labels})
        })
        .collect();
    let frames: u64 = lib.clips.iter().map(|c| c.frames as u64).sum();
    let n = lib.primitives.len().max(1) as f64;
    let mean = lib.primitives.iter().map(|p| (p.end - p.start) as f64).sum::<f64>() / n;
    let sk = lib.reference_skeleton().map_err(bad)?;
    Ok(json!({
        "clips": lib.clips.len(),
        "frames": frames,
        "fps": lib.body.fps,
        "primitives": lib.primitives.len(),
        "mean_primitive_frames": mean,
        "joints": sk.len(),
        "hips": sk.joints()[lib.body.hips as usize].name,
        "feet": lib.body.feet.map(|f| [sk.joints()[f[0] as usize].name.clone(), sk.joints()[f[1] as usize].name.clone()]),
        "params": lib.params.iter().map(|(k, v)| (k.clone(), Value::String(v.clone()))).collect::<serde_json::Map<_, _>>(),
        "labels": label_counts(&lib.clips),
        "clip_summaries": per_clip,
    }))
}

/// Every label of `clips` with the number of clips that carry it, by label.
pub fn label_counts(clips: &[mps_model::formats::library::ClipFile]) -> Value {
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    for l in clips.iter().flat_map(|c| &c.labels) {
        *counts.entry(l.as_str()).or_default() += 1;
    }
    json!(counts)
}

fn inspect_clip(path: &std::path::Path) -> Result<Value> {
    let clip = mps_io::read_clip(path).map_err(bad)?;
    let height = units::standing_height(&clip);
    let (scale, unit) = units::detect_unit(height);
    Ok(json!({
        "kind": "clip",
        "name": clip.name,
        "frames": clip.frames(),
        "fps": clip.fps(),
        "duration_s": clip.duration_s(),
        "joints": clip.skeleton.len(),
        "channels": clip.skeleton.channel_count(),
        "root": clip.skeleton.joints()[0].name,
        "unit": unit,
        "scale": scale,
        "height_m": height * scale,
    }))
}

/// `key  value` lines, keys aligned.
pub fn human(value: &Value) -> String {
    let Some(obj) = value.as_object() else { return value.to_string() };
    let width = obj.keys().map(|k| k.len()).max().unwrap_or(0);
    let mut s = String::new();
    for (k, v) in obj {
        let v = match v {
            Value::String(t) => t.clone(),
            Value::Number(n) => match n.as_f64() {
                Some(x) if n.is_f64() => format!("{x:.4}"),
                _ => n.to_string(),
            },
            other => other.to_string(),
        };
        s.push_str(&format!("{k:<width$}  {v}\n"));
    }
    s
}
