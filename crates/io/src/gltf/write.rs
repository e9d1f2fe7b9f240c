//! Writing a clip as GLB: the JSON document built with `serde_json`, the binary chunk
//! built beside it, one buffer view per accessor (see the parent module for the layout).

use super::{EXTRAS_CHANNELS, EXTRAS_END_SITE, EXTRAS_METRES_PER_UNIT, EXTRAS_UNIT};
use mps_model::rotation::align_hemisphere;
use mps_model::{Clip, DQuat, DVec3, Skeleton};
use serde_json::{json, Value};

/// The binary chunk and the buffer views and accessors that describe it.
#[derive(Default)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    /// Appends `values` (f32, `width` per element) as a new buffer view and accessor of
    /// glTF type `kind` (`"SCALAR"`, `"VEC3"`, …); returns the accessor's index. With
    /// `bounds`, the accessor records the per-component `min` and `max`.
    fn push(&mut self, values: &[f32], width: usize, kind: &str, bounds: bool) -> usize {
        let offset = self.bytes.len();
        for v in values {
            self.bytes.extend_from_slice(&v.to_le_bytes());
        }
        self.views.push(json!({
            "buffer": 0,
            "byteOffset": offset,
            "byteLength": values.len() * 4,
        }));
        let mut accessor = json!({
            "bufferView": self.views.len() - 1,
            "componentType": 5126, // FLOAT
            "count": values.len() / width,
            "type": kind,
        });
        if bounds {
            let (lo, hi) = component_bounds(values, width);
            accessor["min"] = json!(lo);
            accessor["max"] = json!(hi);
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }
}

/// Per-component minimum and maximum of `width`-wide elements.
fn component_bounds(values: &[f32], width: usize) -> (Vec<f32>, Vec<f32>) {
    let mut lo = vec![f32::INFINITY; width];
    let mut hi = vec![f32::NEG_INFINITY; width];
    for element in values.chunks_exact(width) {
        for (c, v) in element.iter().enumerate() {
            lo[c] = lo[c].min(*v);
            hi[c] = hi[c].max(*v);
        }
    }
    (lo, hi)
}

/// The GLB file of `clip` with lengths multiplied by `m` (metres per unit, positive).
pub(super) fn glb(clip: &Clip, m: f64) -> Vec<u8> {
    let mut bin = Bin::default();
    let skeleton = &clip.skeleton;
    let nodes = nodes(skeleton, m);
    let skin = skin(skeleton, m, &mut bin);
    let mut doc = json!({
        "asset": asset(m),
        "scene": 0,
        "scenes": [{ "name": clip.name, "nodes": [0] }],
        "nodes": nodes,
        "skins": [skin],
    });
    if clip.frames() > 0 {
        doc["animations"] = json!([animation(clip, m, &mut bin)]);
    }
    doc["buffers"] = json!([{ "byteLength": bin.bytes.len() }]);
    doc["bufferViews"] = Value::Array(bin.views);
    doc["accessors"] = Value::Array(bin.accessors);
    // Serialising a `Value` built from strings and finite numbers cannot fail; an empty
    // document would only come from a broken serde_json.
    let json = serde_json::to_vec(&doc).unwrap_or_default();
    pack_glb(&json, &bin.bytes)
}

/// The `asset` object: glTF version, generator, and the source unit in `extras`.
fn asset(m: f64) -> Value {
    let mut extras = json!({ EXTRAS_METRES_PER_UNIT: m });
    let known = mps_model::units::UNITS.iter().find(|(s, _)| ((s - m) / s).abs() < 1e-9);
    if let Some((_, name)) = known {
        extras[EXTRAS_UNIT] = json!(name);
    }
    json!({
        "version": "2.0",
        "generator": concat!("mps-io ", env!("CARGO_PKG_VERSION")),
        "extras": extras,
    })
}

/// One node per joint (same index), then one per end site.
fn nodes(skeleton: &Skeleton, m: f64) -> Vec<Value> {
    let joints = skeleton.joints();
    let mut nodes = Vec::with_capacity(joints.len() * 2);
    let mut end_sites = Vec::new();
    for (i, joint) in joints.iter().enumerate() {
        let mut children: Vec<usize> = skeleton.children(i).collect();
        if let Some(end) = joint.end_site {
            children.push(joints.len() + end_sites.len());
            end_sites.push(json!({
                "name": format!("{}_end", joint.name),
                "translation": vec3(end * m),
                "extras": { EXTRAS_END_SITE: true },
            }));
        }
        let layout: Vec<&str> = joint.channels.iter().map(|c| c.name()).collect();
        let mut node = json!({
            "name": joint.name,
            "translation": vec3(joint.offset * m),
            "extras": { EXTRAS_CHANNELS: layout.join(" ") },
        });
        if !children.is_empty() {
            node["children"] = json!(children);
        }
        nodes.push(node);
    }
    nodes.extend(end_sites);
    nodes
}

/// The skin over every node, joints and end sites (so that tools which make bones of
/// skin joints give each bone a tail to point at). Rest rotations are the identity, so a
/// node's rest world transform is a translation by its rest position `p`, and its inverse
/// bind matrix is the translation by `−p` (column-major, the translation in the last
/// column). Node order is that of [`Skeleton::rest_points`]: joints, then end sites.
fn skin(skeleton: &Skeleton, m: f64, bin: &mut Bin) -> Value {
    let rest = skeleton.rest_points();
    let mut matrices = Vec::with_capacity(rest.len() * 16);
    for p in &rest {
        let t = -*p * m;
        matrices.extend_from_slice(&[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        matrices.extend_from_slice(&[t.x as f32, t.y as f32, t.z as f32, 1.0]);
    }
    let ibm = bin.push(&matrices, 16, "MAT4", false);
    json!({
        "joints": (0..rest.len()).collect::<Vec<_>>(),
        "skeleton": 0,
        "inverseBindMatrices": ibm,
    })
}

/// The animation: shared frame times, then one sampler and channel per animated property.
fn animation(clip: &Clip, m: f64, bin: &mut Bin) -> Value {
    let times: Vec<f32> = (0..clip.frames()).map(|k| (k as f64 * clip.frame_time_s) as f32).collect();
    let input = bin.push(&times, 1, "SCALAR", true);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let mut add = |node: usize, path: &str, output: usize| {
        channels.push(json!({
            "sampler": samplers.len(),
            "target": { "node": node, "path": path },
        }));
        samplers.push(json!({ "input": input, "output": output, "interpolation": "LINEAR" }));
    };
    for (j, joint) in clip.skeleton.joints().iter().enumerate() {
        if j == 0 || joint.has_position_channels() {
            add(j, "translation", bin.push(&translations(clip, j, m), 3, "VEC3", false));
        }
        add(j, "rotation", bin.push(&rotations(clip, j), 4, "VEC4", false));
    }
    json!({ "name": clip.name, "samplers": samplers, "channels": channels })
}

/// Joint `j`'s local translation in every frame, scaled to metres, as f32 `x, y, z`.
fn translations(clip: &Clip, j: usize, m: f64) -> Vec<f32> {
    let mut out = Vec::with_capacity(clip.frames() * 3);
    for f in 0..clip.frames() {
        out.extend_from_slice(&vec3(clip.translations(f)[j] * m));
    }
    out
}

/// Joint `j`'s local rotation in every frame as f32 `x, y, z, w`, normalised, each in
/// the hemisphere of the one before.
pub(super) fn rotations(clip: &Clip, j: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(clip.frames() * 4);
    let mut prev = DQuat::IDENTITY;
    for f in 0..clip.frames() {
        let q = align_hemisphere(prev, clip.rotations(f)[j].normalize());
        out.extend_from_slice(&[q.x as f32, q.y as f32, q.z as f32, q.w as f32]);
        prev = q;
    }
    out
}

fn vec3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// A GLB container: the 12-byte header (`glTF`, version 2, total length), the JSON chunk
/// padded with spaces and the BIN chunk padded with zeros, each to a multiple of four
/// bytes and preceded by its length and type.
fn pack_glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let padded = |n: usize| n.div_ceil(4) * 4;
    let total = 12 + 8 + padded(json.len()) + 8 + padded(bin.len());
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    for (data, kind, pad) in [(json, b"JSON", b' '), (bin, b"BIN\0", 0u8)] {
        out.extend_from_slice(&(padded(data.len()) as u32).to_le_bytes());
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        out.resize(out.len() + padded(data.len()) - data.len(), pad);
    }
    out
}
