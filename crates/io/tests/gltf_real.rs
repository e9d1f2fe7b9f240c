//! The GLB writer and glTF reader on the real clips of the shared mocap folder, and the
//! Khronos glTF validator on what the writer makes.
//!
//! Without the mocap folder the real-data tests print a notice and pass, unless
//! `MPS_REQUIRE_DATA=1`; without node or `scripts/gltf-validate/node_modules` (run
//! `npm ci` there) the validator test does the same, unless `MPS_REQUIRE_TOOLS=1`.

use mps_io::bvh::read_bvh;
use mps_io::gltf::{parse_gltf, parse_gltf_with_meta, write_glb};
use mps_model::rotation::euler_to_quat;
use mps_model::units::{detect_unit, standing_height};
use mps_model::{Channel, Clip, DVec3, Joint, Skeleton};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The clip's unit, as `mps convert` chooses it: detected from the standing height.
fn metres_per_unit(clip: &Clip) -> f64 {
    detect_unit(standing_height(clip)).0
}

/// Checks that `back` (read from a GLB of `clip`) is `clip` in metres: same joints,
/// layouts, end sites and timing, world points within 1e-4 of the figure's height.
fn assert_same_motion(name: &str, clip: &Clip, back: &Clip, m: f64) {
    assert_eq!(back.skeleton.len(), clip.skeleton.len(), "{name}");
    for (a, b) in clip.skeleton.joints().iter().zip(back.skeleton.joints()) {
        assert_eq!((&a.name, a.parent, &a.channels), (&b.name, b.parent, &b.channels), "{name}");
        assert_eq!(a.end_site.is_some(), b.end_site.is_some(), "{name}: {}", a.name);
    }
    assert_eq!(back.frames(), clip.frames(), "{name}");
    let dt = (back.frame_time_s - clip.frame_time_s).abs();
    assert!(dt <= 1e-6 * clip.frame_time_s, "{name}: frame time {} vs {}", back.frame_time_s, clip.frame_time_s);
    let metres = clip.scaled(m);
    let height = standing_height(&metres);
    let diff = metres.max_world_distance(back);
    assert!(diff <= 1e-4 * height, "{name}: {diff} m > 1e-4 × {height} m");
}

#[test]
fn every_real_clip_round_trips_bvh_to_glb_and_back() {
    let Some(files) = mps_io::shared_bvh_clips() else { return };
    for path in files {
        let clip = read_bvh(&path).unwrap_or_else(|e| panic!("{e}"));
        let m = metres_per_unit(&clip);
        let glb = write_glb(&clip, m);
        let (back, meta) = parse_gltf_with_meta(Path::new("back.glb"), &glb).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(meta.source_metres_per_unit, Some(m));
        assert_same_motion(&path.display().to_string(), &clip, &back, m);
    }
}

/// A small clip with mixed rotation orders, a non-root joint with position channels and
/// end sites, in centimetres.
fn constructed_clip() -> Clip {
    let joint = |name: &str, parent, offset: [f64; 3], channels: &str, end: Option<[f64; 3]>| Joint {
        name: name.into(),
        parent,
        offset: DVec3::from_array(offset),
        channels: channels.split_whitespace().filter_map(Channel::parse).collect(),
        end_site: end.map(DVec3::from_array),
    };
    let skeleton = Skeleton::new(vec![
        joint("Hips", None, [0.0, 90.0, 0.0], "Xposition Yposition Zposition Zrotation Yrotation Xrotation", None),
        joint("Spine", Some(0), [0.0, 15.0, 0.0], "Zrotation Xrotation Yrotation", None),
        joint(
            "Head",
            Some(1),
            [0.0, 55.0, 0.0],
            "Xposition Yposition Zposition Zrotation Xrotation Yrotation",
            Some([0.0, 18.0, 0.0]),
        ),
        joint("Leg", Some(0), [10.0, -5.0, 0.0], "Yrotation Xrotation Zrotation", None),
        joint("Foot", Some(3), [0.0, -80.0, 0.0], "Xrotation", Some([0.0, -5.0, 10.0])),
    ])
    .unwrap();
    let (mut translations, mut rotations) = (Vec::new(), Vec::new());
    for f in 0..60 {
        let s = f as f64 / 10.0;
        for j in skeleton.joints() {
            translations.push(match j.name.as_str() {
                "Hips" => DVec3::new(0.0, 90.0 + s.sin(), 20.0 * s),
                "Head" => j.offset + DVec3::new(0.0, s.cos(), 0.0),
                _ => j.offset,
            });
            let q = euler_to_quat(j.rotation_order(), [s.sin(), 3.0 * s, -0.5 * s.cos()]);
            rotations.push(if f % 2 == 0 { q } else { -q });
        }
    }
    Clip::new("constructed", skeleton, 1.0 / 30.0, translations, rotations).unwrap()
}

#[test]
fn constructed_clip_round_trips() {
    let clip = constructed_clip();
    let back = parse_gltf(Path::new("back.glb"), &write_glb(&clip, 0.01)).unwrap_or_else(|e| panic!("{e}"));
    assert_same_motion("constructed", &clip, &back, 0.01);
}

/// The repository root: two levels above this crate.
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The validator script, if node and its installed package are there; otherwise a
/// notice, or a failure under `MPS_REQUIRE_TOOLS=1`.
fn validator() -> Option<PathBuf> {
    let folder = repo_root().join("scripts/gltf-validate");
    let node_ok = Command::new("node").arg("--version").output().is_ok_and(|o| o.status.success());
    let installed = folder.join("node_modules/gltf-validator").is_dir();
    if node_ok && installed {
        return Some(folder.join("validate.mjs"));
    }
    let why = if node_ok { "run `npm ci` in scripts/gltf-validate" } else { "node is not installed" };
    if std::env::var("MPS_REQUIRE_TOOLS").is_ok_and(|v| v == "1") {
        panic!("MPS_REQUIRE_TOOLS=1 but the glTF validator cannot run: {why}");
    }
    eprintln!("note: skipping the glTF validator check: {why}");
    None
}

#[test]
fn the_khronos_validator_finds_no_errors_or_warnings() {
    let Some(script) = validator() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let mut files = vec![tmp.path().join("constructed.glb")];
    std::fs::write(&files[0], write_glb(&constructed_clip(), 0.01)).unwrap();
    match mps_io::mocap_dir() {
        Some(dir) => {
            for path in mps_io::bvh_files_in(&dir) {
                let clip = read_bvh(&path).unwrap_or_else(|e| panic!("{e}"));
                let out = tmp.path().join(path.with_extension("glb").file_name().unwrap());
                std::fs::write(&out, write_glb(&clip, metres_per_unit(&clip))).unwrap();
                files.push(out);
            }
            assert!(files.len() > 5, "expected real clips");
        }
        None => eprintln!("note: validating the constructed clip only"),
    }
    let output = Command::new("node").arg(&script).args(&files).output().unwrap();
    let report = String::from_utf8_lossy(&output.stdout);
    eprintln!("{report}{}", String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "the validator found errors:\n{report}");
    let lines: Vec<&str> = report.lines().filter(|l| !l.starts_with(' ')).collect();
    assert_eq!(lines.len(), files.len(), "one line per file:\n{report}");
    for line in lines {
        assert!(line.contains(": 0 errors, 0 warnings"), "{line}");
    }
}
