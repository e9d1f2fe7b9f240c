//! Tests of glTF reading and writing: round trips of a constructed clip, hand-written
//! documents (STEP and CUBICSPLINE sampling, samplers with different key times, a scaled
//! armature node), and bad input of every kind.

use super::*;
use mps_model::rotation::euler_to_quat;
use mps_model::{Channel, DQuat, DVec3, Joint, Skeleton};
use serde_json::{json, Value};
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------
// A constructed clip: mixed rotation orders, a non-root joint with position channels, a
// joint with two rotation channels, one without channels, and end sites. Units: cm.
// Joints are in depth-first order, as BVH files and the glTF reader list them.

fn layout(names: &str) -> Vec<Channel> {
    names.split_whitespace().filter_map(Channel::parse).collect()
}

fn joint(name: &str, parent: Option<usize>, offset: [f64; 3], channels: &str, end: Option<[f64; 3]>) -> Joint {
    Joint {
        name: name.into(),
        parent,
        offset: DVec3::from_array(offset),
        channels: layout(channels),
        end_site: end.map(DVec3::from_array),
    }
}

fn test_clip(frames: usize) -> Clip {
    let skeleton = Skeleton::new(vec![
        joint("hips", None, [0.0, 95.0, 0.0], "Xposition Yposition Zposition Zrotation Xrotation Yrotation", None),
        joint("spine", Some(0), [0.0, 12.0, 1.0], "Zrotation Yrotation Xrotation", None),
        joint(
            "head",
            Some(1),
            [0.0, 50.0, 0.0],
            "Xposition Yposition Zposition Yrotation Xrotation Zrotation",
            Some([0.0, 20.0, 0.0]),
        ),
        joint("prop", Some(1), [-20.0, 30.0, 0.0], "", None),
        joint("leg", Some(0), [9.0, -5.0, 0.0], "Zrotation Xrotation Yrotation", None),
        joint("foot", Some(4), [0.0, -85.0, 0.0], "Xrotation Zrotation", Some([0.0, -5.0, 12.0])),
    ])
    .unwrap();
    let mut translations = Vec::new();
    let mut rotations = Vec::new();
    for f in 0..frames {
        let s = f as f64 * 0.21;
        for j in skeleton.joints() {
            let t = match j.name.as_str() {
                "hips" => DVec3::new(3.0 * s, 95.0 + 2.0 * s.sin(), -1.5 * s),
                "head" => j.offset + DVec3::new(s.cos(), 0.5 * s.sin(), 0.0),
                _ => j.offset,
            };
            // Large angles, so that consecutive quaternions cross hemispheres.
            let angles = [2.9 * (s + 0.3).sin() + PI * s, 0.7 * s.cos(), -1.2 * (2.0 * s).sin()];
            let r = match j.channels.is_empty() {
                true => DQuat::IDENTITY,
                false => euler_to_quat(j.rotation_order(), angles),
            };
            translations.push(t);
            rotations.push(if f % 3 == 0 { -r } else { r });
        }
    }
    Clip::new("test", skeleton, 1.0 / 60.0, translations, rotations).unwrap()
}

fn parse_ok(bytes: &[u8]) -> Clip {
    parse_gltf(Path::new("test.glb"), bytes).unwrap_or_else(|e| panic!("{e}"))
}

fn parse_err(bytes: &[u8]) -> String {
    match parse_gltf(Path::new("bad.gltf"), bytes) {
        Ok(_) => panic!("a bad file was read"),
        Err(e) => {
            assert_eq!(e.path, Path::new("bad.gltf"));
            e.message
        }
    }
}

#[test]
fn round_trip_keeps_skeleton_motion_and_timing() {
    let clip = test_clip(40);
    let (back, meta) = parse_gltf_with_meta(Path::new("test.glb"), &write_glb(&clip, 0.01)).unwrap();
    assert_eq!(back.frames(), 40);
    assert!((back.frame_time_s - clip.frame_time_s).abs() < 1e-7 * clip.frame_time_s);
    for (a, b) in clip.skeleton.joints().iter().zip(back.skeleton.joints()) {
        assert_eq!((&a.name, a.parent, &a.channels), (&b.name, b.parent, &b.channels));
        assert_eq!(a.end_site.is_some(), b.end_site.is_some(), "{}", a.name);
    }
    assert_eq!(back.skeleton.len(), clip.skeleton.len());
    let metres = clip.scaled(0.01);
    let height = mps_model::units::standing_height(&metres);
    assert_eq!(metres.frames(), back.frames());
    let diff = metres.max_world_distance(&back);
    assert!(diff < 1e-4 * height, "{diff} m");
    assert_eq!(meta.source_metres_per_unit, Some(0.01));
    assert_eq!(meta.source_unit.as_deref(), Some("cm"));
    assert_eq!(meta.animation.as_deref(), Some("test"));
}

#[test]
fn written_rotations_stay_in_one_hemisphere() {
    let clip = test_clip(30);
    for j in 0..clip.joints() {
        let q = write::rotations(&clip, j);
        for pair in q.chunks_exact(4).collect::<Vec<_>>().windows(2) {
            let dot: f32 = pair[0].iter().zip(pair[1]).map(|(a, b)| a * b).sum();
            assert!(dot >= 0.0, "joint {j}: {dot}");
        }
        for k in q.chunks_exact(4) {
            let len: f32 = k.iter().map(|c| c * c).sum::<f32>().sqrt();
            assert!((len - 1.0).abs() < 1e-6);
        }
    }
}

#[test]
fn a_clip_without_frames_is_written_without_animation() {
    let clip = test_clip(0);
    let glb = write_glb(&clip, 1.0);
    assert!(parse_err(&glb).contains("has no animation"));
}

#[test]
fn single_frame_round_trips() {
    let clip = test_clip(1);
    let back = parse_ok(&write_glb(&clip, 1.0));
    assert_eq!(back.frames(), 1);
    assert_eq!(clip.frames(), back.frames());
    assert!(clip.max_world_distance(&back) < 1e-4);
}

// ---------------------------------------------------------------------------------------
// Hand-written documents with data-URI buffers.

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[test]
fn base64_decodes_what_it_encodes() {
    for n in 0..10 {
        let bytes: Vec<u8> = (0..n).map(|i| (i * 37 + 5) as u8).collect();
        assert_eq!(buffers::base64_decode(&base64(&bytes)).unwrap(), bytes);
    }
    assert!(buffers::base64_decode("ab$d").is_none());
}

/// A document with one data-URI buffer holding `arrays` (each its own view and
/// accessor of the given glTF type; scalars get min/max) plus the given nodes,
/// animation samplers and channels.
struct Doc {
    arrays: Vec<(Vec<f32>, &'static str)>,
    nodes: Value,
    samplers: Vec<Value>,
    channels: Vec<Value>,
}

impl Doc {
    fn new(nodes: Value) -> Doc {
        Doc { arrays: Vec::new(), nodes, samplers: Vec::new(), channels: Vec::new() }
    }

    fn accessor(&mut self, values: &[f32], kind: &'static str) -> usize {
        self.arrays.push((values.to_vec(), kind));
        self.arrays.len() - 1
    }

    /// Animates `node`'s `path` with keys at `times` and `values`.
    fn animate(&mut self, node: usize, path: &str, interpolation: &str, times: &[f32], values: &[f32]) {
        let input = self.accessor(times, "SCALAR");
        let output = self.accessor(values, if path == "rotation" { "VEC4" } else { "VEC3" });
        self.channels.push(json!({ "sampler": self.samplers.len(), "target": { "node": node, "path": path } }));
        self.samplers.push(json!({ "input": input, "output": output, "interpolation": interpolation }));
    }

    fn json(&self) -> Value {
        let mut bytes = Vec::new();
        let (mut views, mut accessors) = (Vec::new(), Vec::new());
        for (i, (values, kind)) in self.arrays.iter().enumerate() {
            let offset = bytes.len();
            bytes.extend(values.iter().flat_map(|v| v.to_le_bytes()));
            views.push(json!({ "buffer": 0, "byteOffset": offset, "byteLength": values.len() * 4 }));
            let width = match *kind {
                "SCALAR" => 1,
                "VEC3" => 3,
                _ => 4,
            };
            let mut acc =
                json!({ "bufferView": i, "componentType": 5126, "count": values.len() / width, "type": kind });
            if width == 1 {
                let lo = values.iter().copied().fold(f32::INFINITY, f32::min);
                let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
                acc["min"] = json!([lo]);
                acc["max"] = json!([hi]);
            }
            accessors.push(acc);
        }
        let mut doc = json!({
            "asset": { "version": "2.0" },
            "scene": 0,
            "scenes": [{ "nodes": [0] }],
            "nodes": self.nodes,
            "buffers": [{
                "byteLength": bytes.len(),
                "uri": format!("data:application/octet-stream;base64,{}", base64(&bytes)),
            }],
            "bufferViews": views,
            "accessors": accessors,
        });
        if !self.channels.is_empty() {
            doc["animations"] = json!([{ "samplers": self.samplers, "channels": self.channels }]);
        }
        doc
    }

    fn bytes(&self) -> Vec<u8> {
        serde_json::to_vec(&self.json()).unwrap()
    }
}

fn rot_z(deg: f32) -> [f32; 4] {
    let h = deg.to_radians() / 2.0;
    [0.0, 0.0, h.sin(), h.cos()]
}

/// A three-node chain: `a` (root), `b` below it at +y, `c` below `b` with a rest
/// rotation and no animation.
fn chain_nodes() -> Value {
    let h = (30f32.to_radians() / 2.0).sin();
    let w = (30f32.to_radians() / 2.0).cos();
    json!([
        { "name": "a", "children": [1] },
        { "name": "b", "translation": [0.0, 1.0, 0.0], "children": [2] },
        { "name": "c", "translation": [0.0, 0.5, 0.0], "rotation": [h, 0.0, 0.0, w] },
    ])
}

#[test]
fn step_and_different_key_times_are_sampled_on_the_finest_grid() {
    let mut doc = Doc::new(chain_nodes());
    let t = [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0];
    doc.animate(0, "translation", "STEP", &[0.0, 0.5, 1.0], &t);
    let id = [0.0, 0.0, 0.0, 1.0].repeat(5);
    doc.animate(0, "rotation", "LINEAR", &[0.0, 0.25, 0.5, 0.75, 1.0], &id);
    doc.animate(1, "rotation", "LINEAR", &[0.0, 1.0], &[rot_z(0.0), rot_z(90.0)].concat());
    let clip = parse_ok(&doc.bytes());
    assert_eq!(clip.frames(), 5);
    assert!((clip.frame_time_s - 0.25).abs() < 1e-9);
    let root_x: Vec<f64> = (0..5).map(|f| clip.root_translation(f).x).collect();
    assert_eq!(root_x, [0.0, 0.0, 1.0, 1.0, 2.0]);
    let root_y: Vec<f64> = (0..5).map(|f| clip.root_translation(f).y).collect();
    assert_eq!(root_y, [1.0, 1.0, 0.0, 0.0, 0.0]);
    for f in 0..5 {
        let angle = mps_model::rotation::angle_between(DQuat::IDENTITY, clip.rotations(f)[1]);
        assert!((angle - f as f64 * PI / 8.0).abs() < 1e-6, "frame {f}: {angle}");
        // The unanimated joint keeps its rest rotation and translation.
        assert!((mps_model::rotation::angle_between(DQuat::IDENTITY, clip.rotations(f)[2]) - PI / 6.0).abs() < 1e-6);
        assert!((clip.translations(f)[2] - DVec3::new(0.0, 0.5, 0.0)).length() < 1e-7);
    }
    // Default layouts: six channels on the root, ZXY rotations elsewhere.
    let names: Vec<String> = clip.skeleton.joints().iter().map(|j| j.name.clone()).collect();
    assert_eq!(names, ["a", "b", "c"]);
    assert_eq!(
        clip.skeleton.joints()[0].channels,
        layout("Xposition Yposition Zposition Zrotation Xrotation Yrotation")
    );
    assert_eq!(clip.skeleton.joints()[1].channels, layout("Zrotation Xrotation Yrotation"));
    assert_eq!(clip.skeleton.joints()[1].offset, DVec3::new(0.0, 1.0, 0.0));
}

#[test]
fn animated_translation_of_a_non_root_gets_position_channels() {
    let mut doc = Doc::new(chain_nodes());
    doc.animate(1, "translation", "LINEAR", &[0.0, 0.1], &[0.0, 1.0, 0.0, 0.0, 2.0, 0.0]);
    let clip = parse_ok(&doc.bytes());
    assert_eq!(clip.frames(), 2);
    // The common root of the animated nodes is `b`: `a` is not part of the skeleton.
    assert_eq!(clip.skeleton.joints()[0].name, "b");
    let clip = {
        let mut doc = Doc::new(chain_nodes());
        doc.animate(0, "rotation", "LINEAR", &[0.0, 0.1], &[rot_z(0.0), rot_z(10.0)].concat());
        doc.animate(1, "translation", "LINEAR", &[0.0, 0.1], &[0.0, 1.0, 0.0, 0.0, 2.0, 0.0]);
        parse_ok(&doc.bytes())
    };
    assert_eq!(
        clip.skeleton.joints()[1].channels,
        layout("Xposition Yposition Zposition Zrotation Xrotation Yrotation")
    );
    assert_eq!(clip.translations(1)[1], DVec3::new(0.0, 2.0, 0.0));
}

#[test]
fn cubic_spline_keeps_the_keyframe_values() {
    let mut doc = Doc::new(chain_nodes());
    // (in-tangent, value, out-tangent) per key.
    let values = [[9.0, 9.0, 9.0], [1.0, 2.0, 3.0], [9.0, 9.0, 9.0], [9.0, 9.0, 9.0], [4.0, 5.0, 6.0], [9.0, 9.0, 9.0]];
    doc.animate(0, "translation", "CUBICSPLINE", &[0.0, 0.5], &values.concat());
    let clip = parse_ok(&doc.bytes());
    assert_eq!(clip.frames(), 2);
    assert_eq!(clip.root_translation(0), DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(clip.root_translation(1), DVec3::new(4.0, 5.0, 6.0));
}

#[test]
fn normalised_short_rotations_are_read() {
    let mut doc = Doc::new(chain_nodes());
    doc.animate(0, "rotation", "LINEAR", &[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0].repeat(2));
    let mut json = doc.json();
    // The output again as normalised 16-bit integers: the identity, then 90° about z.
    let half = (32767.0 * (PI / 4.0).sin()).round() as i16;
    let shorts: [i16; 8] = [0, 0, 0, 32767, 0, 0, half, half];
    let mut bytes: Vec<u8> = [0.0f32, 1.0].iter().flat_map(|t| t.to_le_bytes()).collect();
    bytes.extend(shorts.iter().flat_map(|v| v.to_le_bytes()));
    json["buffers"][0] = json!({ "byteLength": bytes.len(), "uri": format!("data:;base64,{}", base64(&bytes)) });
    json["bufferViews"][1] = json!({ "buffer": 0, "byteOffset": 8, "byteLength": 16 });
    json["accessors"][1]["componentType"] = json!(5122);
    json["accessors"][1]["normalized"] = json!(true);
    let clip = parse_ok(&serde_json::to_vec(&json).unwrap());
    let angle = mps_model::rotation::angle_between(DQuat::from_rotation_z(PI / 2.0), clip.rotations(1)[0]);
    assert!(angle < 1e-4, "{angle}");
}

#[test]
fn nodes_above_the_root_are_folded_into_it() {
    // An "Armature" node scaling centimetres to metres and turning the figure about y.
    let h = (PI / 4.0).sin() as f32;
    let mut nodes = chain_nodes();
    for n in nodes.as_array_mut().unwrap().iter_mut() {
        if let Some(children) = n.get_mut("children") {
            *children = json!([children[0].as_u64().unwrap() + 1]);
        }
    }
    let mut nodes = nodes.as_array().unwrap().clone();
    nodes.insert(
        0,
        json!({ "name": "Armature", "children": [1], "scale": [0.01, 0.01, 0.01], "rotation": [0.0, h, 0.0, h] }),
    );
    let mut doc = Doc::new(Value::Array(nodes));
    doc.animate(1, "translation", "LINEAR", &[0.0, 1.0], &[100.0, 0.0, 0.0, 200.0, 0.0, 0.0]);
    doc.animate(2, "rotation", "LINEAR", &[0.0, 1.0], &[rot_z(0.0), rot_z(0.0)].concat());
    let clip = parse_ok(&doc.bytes());
    assert_eq!(clip.skeleton.joints()[0].name, "a");
    // Turned 90° about y, +x goes to −z.
    assert!((clip.root_translation(1) - DVec3::new(0.0, 0.0, -2.0)).length() < 1e-6);
    assert!((clip.translations(0)[1] - DVec3::new(0.0, 0.01, 0.0)).length() < 1e-9);
}

#[test]
fn a_skin_chooses_the_joints() {
    let mut doc = Doc::new(json!([
        { "name": "root", "children": [1, 3] },
        { "name": "hip", "children": [2] },
        { "name": "knee", "translation": [0.0, -0.5, 0.0] },
        { "name": "mesh_holder" },
    ]));
    doc.animate(1, "rotation", "LINEAR", &[0.0, 0.1], &[rot_z(0.0), rot_z(10.0)].concat());
    let mut json = doc.json();
    json["skins"] = json!([{ "joints": [1, 2] }]);
    let clip = parse_ok(&serde_json::to_vec(&json).unwrap());
    let names: Vec<&str> = clip.skeleton.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["hip", "knee"]);
}

// ---------------------------------------------------------------------------------------
// Bad input: an error with a message, never a panic.

#[test]
fn empty_and_garbage_files_are_refused() {
    assert!(parse_err(b"").contains("is empty"));
    assert!(parse_err(b"\x00\x01 garbage \xff").contains("neither GLB nor valid glTF JSON"));
    assert!(parse_err(b"{\"asset\": {}}").contains("glTF"));
    assert!(parse_err(b"glTF\x02\x00\x00\x00\x04\x00\x00\x00").contains("corrupt GLB"));
    assert!(parse_err(b"glTF\x01\x00").contains("truncated GLB"));
}

#[test]
fn a_file_without_animation_is_refused() {
    let doc = Doc::new(chain_nodes());
    let message = parse_err(&doc.bytes());
    assert!(message.starts_with("has no animation"), "{message}");
}

#[test]
fn an_animation_of_scale_only_is_refused() {
    let mut doc = Doc::new(chain_nodes());
    doc.animate(0, "scale", "LINEAR", &[0.0, 1.0], &[1.0; 6]);
    assert!(parse_err(&doc.bytes()).contains("animates no node's translation or rotation"));
}

fn two_key_doc() -> Value {
    let mut doc = Doc::new(chain_nodes());
    doc.animate(0, "translation", "LINEAR", &[0.0, 1.0], &[0.0; 6]);
    doc.json()
}

fn with(mut doc: Value, edit: impl FnOnce(&mut Value)) -> Vec<u8> {
    edit(&mut doc);
    serde_json::to_vec(&doc).unwrap()
}

#[test]
fn accessors_out_of_range_are_refused() {
    let m = parse_err(&with(two_key_doc(), |d| d["accessors"][1]["count"] = json!(3)));
    assert!(m.contains("accessor 1 is out of range"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["accessors"][1]["count"] = json!(1u64 << 40)));
    assert!(m.contains("too many"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["bufferViews"][1]["byteLength"] = json!(1000)));
    assert!(m.contains("buffer view 1 is out of range"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["accessors"][1]["byteOffset"] = json!(4)));
    assert!(m.contains("out of range"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["animations"][0]["samplers"][0]["output"] = json!(9)));
    assert!(m.contains("invalid glTF"), "{m}");
}

#[test]
fn accessors_of_the_wrong_kind_are_refused() {
    let m = parse_err(&with(two_key_doc(), |d| d["accessors"][1]["type"] = json!("VEC2")));
    assert!(m.contains("expected Vec3"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["accessors"][0]["componentType"] = json!(5123)));
    assert!(m.contains("expected 32-bit floats"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| {
        d["accessors"][1]["sparse"] =
            json!({"count": 1, "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 1}})
    }));
    assert!(m.contains("sparse"), "{m}");
}

#[test]
fn missing_buffers_are_refused() {
    let m = parse_err(&with(two_key_doc(), |d| d["buffers"][0]["uri"] = json!("nowhere.bin")));
    assert!(m.contains("buffer 0 is missing") && m.contains("nowhere.bin"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["buffers"][0] = json!({ "byteLength": 32 })));
    assert!(m.contains("no GLB BIN chunk"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["buffers"][0]["byteLength"] = json!(4000)));
    assert!(m.contains("buffer 0 is missing data"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["buffers"][0]["uri"] = json!("data:x;base64,!!!")));
    assert!(m.contains("not base64"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["buffers"][0]["uri"] = json!("https://example.invalid/a.bin")));
    assert!(m.contains("only relative paths"), "{m}");
}

#[test]
fn bad_values_are_refused() {
    let mut doc = Doc::new(chain_nodes());
    doc.animate(0, "translation", "LINEAR", &[0.0, 1.0], &[0.0, f32::NAN, 0.0, 0.0, 0.0, 0.0]);
    assert!(parse_err(&doc.bytes()).contains("NaN"));
    let mut doc = Doc::new(chain_nodes());
    doc.animate(0, "translation", "LINEAR", &[0.0, 1.0, 1.0], &[0.0; 9]);
    assert!(parse_err(&doc.bytes()).contains("do not increase"));
    let mut doc = Doc::new(chain_nodes());
    doc.animate(0, "rotation", "LINEAR", &[0.0, 1.0], &[0.0; 8]);
    assert!(parse_err(&doc.bytes()).contains("not a rotation"));
    let mut doc = Doc::new(chain_nodes());
    doc.animate(0, "translation", "LINEAR", &[0.0, 1.0], &[0.0; 9]);
    assert!(parse_err(&doc.bytes()).contains("2 key times but 3 values"));
    // A tiny step over a long range would need billions of frames.
    let mut doc = Doc::new(chain_nodes());
    doc.animate(0, "translation", "LINEAR", &[0.0, 1e-6, 1e5], &[0.0; 9]);
    assert!(parse_err(&doc.bytes()).contains("too many"));
}

#[test]
fn bad_hierarchies_are_refused() {
    let m = parse_err(&with(two_key_doc(), |d| d["nodes"][2]["children"] = json!([0])));
    assert!(m.contains("cycle"), "{m}");
    let m = parse_err(&with(two_key_doc(), |d| d["nodes"][0]["children"] = json!([1, 2])));
    assert!(m.contains("child of both"), "{m}");
}

#[test]
fn duplicate_names_are_made_unique() {
    let clip = parse_ok(&with(two_key_doc(), |d| {
        d["nodes"][1]["name"] = json!("a");
        d["nodes"][2]["name"] = json!("a");
    }));
    let names: Vec<&str> = clip.skeleton.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["a", "a_1", "a_2"]);
}

#[test]
fn damaged_glb_never_panics() {
    let glb = write_glb(&test_clip(3), 0.01);
    for len in 0..glb.len() {
        let _ = parse_gltf(Path::new("cut.glb"), &glb[..len]);
    }
    for i in 0..glb.len() {
        for bit in [0x01u8, 0x80] {
            let mut bad = glb.clone();
            bad[i] ^= bit;
            let _ = parse_gltf(Path::new("flip.glb"), &bad);
        }
    }
    assert!(parse_gltf(Path::new("cut.glb"), &glb[..glb.len() / 2]).is_err());
}

#[test]
fn external_buffers_are_read_beside_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut doc = two_key_doc();
    let uri = doc["buffers"][0]["uri"].as_str().unwrap().to_owned();
    let data = buffers::base64_decode(uri.split_once(',').unwrap().1).unwrap();
    std::fs::write(dir.path().join("motion data.bin"), data).unwrap();
    doc["buffers"][0]["uri"] = json!("motion%20data.bin");
    let path = dir.path().join("clip.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    let clip = read_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((clip.name.as_str(), clip.frames()), ("clip", 2));
}

#[test]
fn the_writer_records_layouts_and_end_sites_in_extras() {
    let glb = write_glb(&test_clip(2), 0.01);
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let doc: Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    assert_eq!(
        doc["nodes"][2]["extras"][EXTRAS_CHANNELS],
        "Xposition Yposition Zposition Yrotation Xrotation Zrotation"
    );
    assert_eq!(doc["nodes"][6]["name"], "head_end");
    assert_eq!(doc["nodes"][6]["extras"][EXTRAS_END_SITE], true);
    assert_eq!(doc["asset"]["extras"][EXTRAS_METRES_PER_UNIT], 0.01);
    let channels = doc["animations"][0]["channels"].as_array().unwrap();
    // Root translation, six rotations, the head's translation.
    assert_eq!(channels.len(), 8);
}
