//! Reading a glTF document into a clip: parse and validate the document (the `gltf`
//! crate), find the skeleton ([`super::skeleton`]), read the animation's tracks from the
//! buffers ([`super::buffers`]) and sample them on one time grid ([`super::sample`]).
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use super::buffers::{check_glb_header, Buffers};
use super::sample::{grid, Interpolation, Track};
use super::skeleton::{self, Rig};
use super::{GltfMeta, EXTRAS_CHANNELS, EXTRAS_METRES_PER_UNIT, EXTRAS_UNIT};
use glam::{DMat4, DQuat, DVec3};
use gltf_json as json;
use json::accessor::Type;
use json::animation::{Interpolation as Interp, Property};
use json::validation::Checked;
use mps_model::rotation::Axis;
use mps_model::{Channel, Clip, Joint, Skeleton};
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// The most values (frames × joints) a clip read from glTF may hold, about 1.9 GB.
const MAX_CLIP_VALUES: usize = 1 << 25;

/// Animation samplers by target: (node, is rotation) → sampler index.
type Targets = HashMap<(usize, bool), usize>;

/// The tracks driving each joint, if any.
struct Motion {
    translation: Vec<Option<Track>>,
    rotation: Vec<Option<Track>>,
}

/// The transform of the nodes above the skeleton's root, as rotation, translation and a
/// uniform scale: a point `p` below the root is at `translation + rotation · (scale · p)`.
struct Base {
    rotation: DQuat,
    translation: DVec3,
    scale: f64,
}

/// The clip in `bytes` (see the parent module for what is read and how).
pub(super) fn parse(path: &Path, bytes: &[u8]) -> Result<(Clip, GltfMeta), String> {
    if bytes.is_empty() {
        return Err("is empty, not a glTF or GLB file".into());
    }
    check_glb_header(bytes)?;
    let gltf = ::gltf::Gltf::from_slice(bytes).map_err(|e| describe(e, bytes.starts_with(b"glTF")))?;
    let blob = gltf.blob;
    let root = gltf.document.into_json();
    check_version(&root.asset)?;
    let animation = root
        .animations
        .first()
        .ok_or("has no animation: a glTF clip needs an animation of its nodes' translations and rotations")?;
    let parent = skeleton::parents(&root)?;
    let targets = targets(&root, animation);
    let animated: HashSet<usize> = targets.keys().map(|(n, _)| *n).collect();
    let rig = skeleton::find(&root, &parent, &animated)?;
    let mut buffers = Buffers::new(path, &root, blob);
    let motion = read_motion(&mut buffers, animation, &targets, &rig)?;
    let base = base_transform(&root, &rig.ancestors)?;
    let skeleton = build_skeleton(&root, &rig, &motion, &base)?;
    let name = path.file_stem().map_or("clip".into(), |s| s.to_string_lossy().into_owned());
    let clip = sample_clip(name, skeleton, &root, &rig, &motion, &base)?;
    Ok((clip, meta(&root, animation)))
}

/// Refuses a document whose `asset.version` (or `minVersion`) is not glTF 2.x: a 1.0
/// document has another layout that the 2.0 parser would misread.
fn check_version(asset: &json::Asset) -> Result<(), String> {
    let major = |v: &str| v.split('.').next().map(str::trim).map(str::to_owned);
    for v in std::iter::once(asset.version.as_str()).chain(asset.min_version.as_deref()) {
        if major(v).as_deref() != Some("2") {
            return Err(format!("is glTF version {v:?}: only glTF 2.0 is read"));
        }
    }
    Ok(())
}

/// A `gltf` crate error in words; of a long list of validation errors, the first three.
/// `glb` tells whether the bytes were a GLB container.
fn describe(e: ::gltf::Error, glb: bool) -> String {
    match e {
        ::gltf::Error::Validation(list) => {
            let shown: Vec<String> = list.iter().take(3).map(|(p, e)| format!("{p}: {e}")).collect();
            let more = match list.len() {
                n if n > 3 => format!(" (and {} more)", n - 3),
                _ => String::new(),
            };
            format!("invalid glTF: {}{more}", shown.join("; "))
        }
        ::gltf::Error::Deserialize(e) if glb => format!("the JSON chunk of this GLB is not a valid glTF document: {e}"),
        ::gltf::Error::Deserialize(e) => format!("is neither GLB nor valid glTF JSON: {e}"),
        ::gltf::Error::Binary(e) => format!("is not a valid GLB file: {e}"),
        other => format!("cannot read glTF: {other}"),
    }
}

/// The parsed JSON of an `extras` field.
pub(super) fn extras_value(extras: &json::Extras) -> Option<serde_json::Value> {
    extras.as_ref().and_then(|raw| serde_json::from_str(raw.get()).ok())
}

/// The translation and rotation channels of `animation`; of two channels with one target
/// (which glTF forbids) the first.
fn targets(root: &json::Root, animation: &json::Animation) -> Targets {
    let mut out = Targets::new();
    for channel in &animation.channels {
        let rotation = match channel.target.path {
            Checked::Valid(Property::Translation) => false,
            Checked::Valid(Property::Rotation) => true,
            _ => continue,
        };
        let node = channel.target.node.value();
        if node < root.nodes.len() {
            out.entry((node, rotation)).or_insert(channel.sampler.value());
        }
    }
    out
}

/// The tracks of every joint of `rig`.
fn read_motion(
    buffers: &mut Buffers,
    animation: &json::Animation,
    targets: &Targets,
    rig: &Rig,
) -> Result<Motion, String> {
    let mut motion = Motion { translation: Vec::new(), rotation: Vec::new() };
    for &node in &rig.nodes {
        for rotation in [false, true] {
            let track = match targets.get(&(node, rotation)) {
                Some(&s) => Some(read_track(buffers, animation, s, rotation)?),
                None => None,
            };
            match rotation {
                false => motion.translation.push(track),
                true => motion.rotation.push(track),
            }
        }
    }
    Ok(motion)
}

/// Sampler `index` as a translation or rotation track.
fn read_track(
    buffers: &mut Buffers,
    animation: &json::Animation,
    index: usize,
    rotation: bool,
) -> Result<Track, String> {
    let in_sampler = |e: String| format!("animation sampler {index}: {e}");
    let sampler = animation.samplers.get(index).ok_or_else(|| in_sampler("does not exist".into()))?;
    let times = buffers.read(sampler.input.value(), Type::Scalar, false).map_err(in_sampler)?;
    let (kind, width) = if rotation { (Type::Vec4, 4) } else { (Type::Vec3, 3) };
    let mut values = buffers.read(sampler.output.value(), kind, rotation).map_err(in_sampler)?;
    let interpolation = match sampler.interpolation {
        Checked::Valid(Interp::Step) => Interpolation::Step,
        Checked::Valid(Interp::CubicSpline) => {
            values = spline_vertices(&values, width, times.len()).map_err(in_sampler)?;
            Interpolation::Linear
        }
        _ => Interpolation::Linear,
    };
    Track::new(times, values, width, interpolation).map_err(in_sampler)
}

/// The keyframe values of a `CUBICSPLINE` output, which stores each key as
/// (in-tangent, value, out-tangent): the middle element of each triple.
fn spline_vertices(values: &[f64], width: usize, keys: usize) -> Result<Vec<f64>, String> {
    if values.len() != 3 * keys * width {
        return Err(format!(
            "a CUBICSPLINE output needs 3 elements per key: {} keys, {} elements",
            keys,
            values.len() / width
        ));
    }
    Ok(values
        .chunks_exact(3 * width)
        .flat_map(|triple| triple.get(width..2 * width).unwrap_or_default().iter().copied())
        .collect())
}

/// A node's rest translation and rotation, from its TRS fields or its matrix.
fn rest(node: &json::Node) -> (DVec3, DQuat) {
    if let Some(m) = node.matrix {
        let (_, r, t) = DMat4::from_cols_array(&m.map(f64::from)).to_scale_rotation_translation();
        return (t, r.normalize());
    }
    let t = node.translation.map_or(DVec3::ZERO, |t| DVec3::from_array(t.map(f64::from)));
    let r = node.rotation.map_or(DQuat::IDENTITY, |q| DQuat::from_array(q.0.map(f64::from)));
    (t, if r.length() > 1e-6 { r.normalize() } else { DQuat::IDENTITY })
}

/// A node's local matrix, `T · R · S` or its `matrix`.
fn local_matrix(node: &json::Node) -> DMat4 {
    if let Some(m) = node.matrix {
        return DMat4::from_cols_array(&m.map(f64::from));
    }
    let (t, r) = rest(node);
    let s = node.scale.map_or(DVec3::ONE, |s| DVec3::from_array(s.map(f64::from)));
    DMat4::from_scale_rotation_translation(s, r, t)
}

/// The product of the ancestors' matrices (top down), as a rigid transform and a
/// uniform scale: the cube root of the determinant, the volume scale, which is exact for
/// the uniform scales that exporters put there (such as 0.01 for centimetres).
fn base_transform(root: &json::Root, ancestors: &[usize]) -> Result<Base, String> {
    let m = ancestors.iter().filter_map(|&a| root.nodes.get(a)).fold(DMat4::IDENTITY, |m, n| m * local_matrix(n));
    let det = m.determinant();
    if !(det.is_finite() && det > 1e-12) {
        return Err(format!("the nodes above the skeleton's root mirror or collapse it (determinant {det})"));
    }
    let (_, rotation, translation) = m.to_scale_rotation_translation();
    Ok(Base { rotation: rotation.normalize(), translation, scale: det.cbrt() })
}

impl Base {
    /// The root's local translation or rotation expressed above the ancestors.
    fn root(&self, t: DVec3, r: DQuat) -> (DVec3, DQuat) {
        (self.translation + self.rotation * (self.scale * t), self.rotation * r)
    }
}

/// The joints: unique names, offsets (rest translations), channel layouts, end sites.
fn build_skeleton(root: &json::Root, rig: &Rig, motion: &Motion, base: &Base) -> Result<Skeleton, String> {
    let mut used = HashSet::new();
    let mut joints = Vec::with_capacity(rig.nodes.len());
    for (j, &n) in rig.nodes.iter().enumerate() {
        let node = root.nodes.get(n).ok_or_else(|| format!("joint node {n} does not exist"))?;
        let (t, _) = rest(node);
        let offset = match j {
            0 => base.root(t, DQuat::IDENTITY).0,
            _ => t * base.scale,
        };
        let animated = motion.translation.get(j).is_some_and(Option::is_some);
        joints.push(Joint {
            name: unique_name(node, n, &mut used),
            parent: rig.parents.get(j).copied().flatten(),
            offset,
            channels: channels(node, j == 0, animated),
            end_site: rig
                .end_sites
                .get(j)
                .copied()
                .flatten()
                .and_then(|e| root.nodes.get(e))
                .map(|e| rest(e).0 * base.scale),
        });
    }
    Skeleton::new(joints).map_err(|e| format!("its nodes do not make a skeleton: {e}"))
}

/// The node's name, or `node<index>`, with `_<index>` appended if it is taken.
fn unique_name(node: &json::Node, index: usize, used: &mut HashSet<String>) -> String {
    let mut name = node.name.clone().unwrap_or_else(|| format!("node{index}"));
    while used.contains(&name) {
        name = format!("{name}_{index}");
    }
    used.insert(name.clone());
    name
}

/// The joint's channel layout: from the `mps_channels` extras if they parse, else the
/// defaults (see the parent module).
fn channels(node: &json::Node, is_root: bool, animated_translation: bool) -> Vec<Channel> {
    let recorded: Option<Vec<Channel>> = extras_value(&node.extras)
        .and_then(|v| v.get(EXTRAS_CHANNELS)?.as_str().map(str::to_owned))
        .and_then(|s| s.split_whitespace().map(Channel::parse).collect());
    if let Some(layout) = recorded {
        return layout;
    }
    let position = [Axis::X, Axis::Y, Axis::Z].map(Channel::Position);
    let rotation = [Axis::Z, Axis::X, Axis::Y].map(Channel::Rotation);
    match is_root || animated_translation {
        true => position.into_iter().chain(rotation).collect(),
        false => rotation.to_vec(),
    }
}

/// Every joint's local translation and rotation on the time grid.
fn sample_clip(
    name: String,
    skeleton: Skeleton,
    root: &json::Root,
    rig: &Rig,
    motion: &Motion,
    base: &Base,
) -> Result<Clip, String> {
    let joints = rig.nodes.len();
    let tracks: Vec<&Track> = motion.translation.iter().chain(&motion.rotation).flatten().collect();
    let grid = grid(&tracks, MAX_CLIP_VALUES / joints.max(1))?;
    let rests: Vec<(DVec3, DQuat)> = rig.nodes.iter().filter_map(|&n| root.nodes.get(n)).map(rest).collect();
    let mut translations = Vec::with_capacity(grid.frames * joints);
    let mut rotations = Vec::with_capacity(grid.frames * joints);
    for k in 0..grid.frames {
        let time = grid.time(k);
        for (j, (rest_t, rest_r)) in rests.iter().enumerate() {
            let t = motion.translation.get(j).and_then(Option::as_ref).map_or(*rest_t, |tr| tr.vec3_at(time));
            let r = motion.rotation.get(j).and_then(Option::as_ref).map_or(*rest_r, |tr| tr.quat_at(time));
            let (t, r) = if j == 0 { base.root(t, r) } else { (t * base.scale, r) };
            translations.push(t);
            rotations.push(r);
        }
    }
    Clip::new(name, skeleton, grid.step_s, translations, rotations).map_err(|e| e.to_string())
}

/// What the file records about its source.
fn meta(root: &json::Root, animation: &json::Animation) -> GltfMeta {
    let extras = extras_value(&root.asset.extras);
    let field = |key: &str| extras.as_ref().and_then(|v| v.get(key).cloned());
    GltfMeta {
        source_metres_per_unit: field(EXTRAS_METRES_PER_UNIT)
            .and_then(|v| v.as_f64())
            .filter(|m| m.is_finite() && *m > 0.0),
        source_unit: field(EXTRAS_UNIT).and_then(|v| v.as_str().map(str::to_owned)),
        animation: animation.name.clone(),
    }
}
