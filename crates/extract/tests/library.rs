//! The extract stage on real clips and on the fixture library.

use mps_extract::{extract, Backend, Config};
use mps_model::progress::Silent;
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fixture_clips() -> Vec<PathBuf> {
    mps_io::bvh_files_in(&repo().join("fixtures/walks"))
}

#[test]
fn fixture_library_extracts_deterministically() {
    let files = fixture_clips();
    assert!(files.len() >= 6);
    let (a, fa) = extract(&files, &Config::default(), &Silent).unwrap();
    let (b, fb) = extract(&files, &Config::default(), &Silent).unwrap();
    assert_eq!(fa, fb);
    assert!(a == b);
    // And the artifacts are byte-identical.
    let dir = std::env::temp_dir().join(format!("mps-extract-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (pa, pb) = (dir.join("a.mpslib"), dir.join("b.mpslib"));
    a.save(&pa, &fa).unwrap();
    b.save(&pb, &fb).unwrap();
    assert!(std::fs::read(&pa).unwrap() == std::fs::read(&pb).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(a.body.feet.is_some() && a.body.hip_joints.is_some());
    // Primitives tile every clip exactly, in order.
    for (ci, clip) in a.clips.iter().enumerate() {
        let prims: Vec<_> = a.primitives.iter().filter(|p| p.clip as usize == ci).collect();
        assert_eq!(prims.first().unwrap().start, 0);
        assert_eq!(prims.last().unwrap().end, clip.frames);
        assert!(prims.windows(2).all(|w| w[0].end == w[1].start));
    }
    // Another parameter, another fingerprint.
    let cfg = Config { threshold: 0.2, ..Config::default() };
    let (_, fc) = extract(&files, &cfg, &Silent).unwrap();
    assert_ne!(fa, fc);
}

#[test]
fn paper_clips_give_quarter_to_one_step_primitives() {
    let Some(dir) = mps_io::mocap_dir() else { return };
    let files: Vec<PathBuf> = ["dataset-1_walk_normal_001.bvh", "dataset-1_walk_feminine_001.bvh"]
        .iter()
        .map(|f| dir.join("bandai_namco_1").join(f))
        .collect();
    let (lib, _) = extract(&files, &Config::default(), &Silent).unwrap();
    for (ci, clip) in lib.clips.iter().enumerate() {
        // Gait period from the left foot's contact onsets.
        let onsets: Vec<usize> =
            (1..clip.frames as usize).filter(|&f| clip.contacts[f] & 1 != 0 && clip.contacts[f - 1] & 1 == 0).collect();
        let cycle = (onsets.last().unwrap() - onsets[0]) as f64 / (onsets.len() - 1) as f64;
        let step = cycle / 2.0;
        let prims: Vec<_> = lib.primitives.iter().filter(|p| p.clip as usize == ci).collect();
        let mean = prims.iter().map(|p| (p.end - p.start) as f64).sum::<f64>() / prims.len() as f64;
        eprintln!(
            "{}: {} frames, step {step:.1} frames, {} primitives, mean {mean:.1} frames",
            clip.name,
            clip.frames,
            prims.len()
        );
        assert!(mean >= 0.25 * step && mean <= step, "{}: mean primitive {mean} frames, step {step}", clip.name);
    }
}

#[test]
fn every_mocap_folder_extracts_and_cmu_tposes_are_dropped() {
    let Some(dir) = mps_io::mocap_dir() else { return };
    let sets: Vec<Vec<PathBuf>> = vec![
        mps_io::bvh_files_in(&dir.join("cmu_cgspeed_mb")),
        mps_io::bvh_files_in(&dir.join("cmu_cgspeed_max")),
        [mps_io::bvh_files_in(&dir.join("bandai_namco_1")), mps_io::bvh_files_in(&dir.join("bandai_namco_2"))].concat(),
    ];
    for files in sets {
        let (lib, _) = extract(&files, &Config::default(), &Silent).unwrap();
        assert_eq!(lib.clips.len(), files.len());
        for (ci, c) in lib.clips.iter().enumerate() {
            let n = lib.primitives.iter().filter(|p| p.clip as usize == ci).count();
            assert!(n >= 2, "{}: {n} primitives", c.name);
            // cgspeed's CMU "mb" conversions start with a T-pose (07_12 with two frames).
            let want = match c.name.as_str() {
                "07_12" => 2,
                "16_11" | "131_01" | "131_02" => 0,
                n if n.starts_with("dataset") => 0,
                _ => 1,
            };
            assert_eq!(c.skipped_frames, want, "{}", c.name);
        }
    }
}

#[test]
fn cmu_tposes_are_dropped_at_30_and_24_fps_too() {
    // At a quarter of its rate a clip's own motion between frames is four times larger,
    // and the T-pose's jump into the capture no longer stands out; it is still exactly
    // the rest pose.
    let Some(dir) = mps_io::mocap_dir() else { return };
    for name in ["02_01", "02_03", "07_01", "08_01", "09_01"] {
        let clip = mps_io::read_clip(&dir.join("cmu_cgspeed_mb").join(format!("{name}.bvh"))).unwrap();
        for fps in [30.0, 24.0] {
            let slow = mps_extract::canon::resample(&clip, fps);
            let c = mps_extract::canon::canonicalize(&slow, &mps_extract::CanonConfig::default()).unwrap();
            assert_eq!(c.skipped, 1, "{name} at {fps} fps");
        }
    }
}

#[test]
fn mixed_hierarchies_are_refused_naming_both_clips() {
    let Some(dir) = mps_io::mocap_dir() else { return };
    let files = vec![dir.join("cmu_cgspeed_mb/02_01.bvh"), dir.join("bandai_namco_1/dataset-1_walk_normal_001.bvh")];
    let e = extract(&files, &Config::default(), &Silent).unwrap_err().to_string();
    assert!(
        e.contains("02_01.bvh and") && e.contains("dataset-1_walk_normal_001.bvh have different joint hierarchies"),
        "{e}"
    );
    assert!(e.contains("joint 0 is \"Hips\" in one and \"joint_Root\" in the other"), "{e}");
}

#[test]
fn backends_give_the_same_primitives() {
    let files = match mps_io::mocap_dir() {
        Some(dir) => mps_io::bvh_files_in(&dir.join("cmu_cgspeed_mb")),
        None => fixture_clips(),
    };
    let base = extract(&files, &Config::default(), &Silent).unwrap().0;
    for &backend in Backend::available() {
        let other = extract(&files, &Config { backend, ..Config::default() }, &Silent).unwrap().0;
        let ranges = |l: &mps_model::formats::library::LibraryFile| {
            l.primitives.iter().map(|p| (p.clip, p.start, p.end)).collect::<Vec<_>>()
        };
        assert_eq!(ranges(&base), ranges(&other), "{backend:?}");
        for (a, b) in base.primitives.iter().zip(&other.primitives) {
            assert!((a.fit_error - b.fit_error).abs() <= 1e-4 * a.fit_error.max(1e-3), "{backend:?}");
        }
    }
}

#[test]
fn the_fingerprint_follows_clip_names_not_folders() {
    // The library stores each clip's name (its file's stem), and styles come from it, so
    // two libraries of the same bytes under other names must not share a fingerprint
    // (`mps run --cache` reused a library with the old names); the folder is not part of it.
    let src = fixture_clips();
    let dir = std::env::temp_dir().join(format!("mps-extract-names-{}", std::process::id()));
    let copy = |sub: &str, names: [&str; 2]| -> Vec<PathBuf> {
        let d = dir.join(sub);
        std::fs::create_dir_all(&d).unwrap();
        src.iter()
            .zip(names)
            .map(|(f, n)| {
                let to = d.join(format!("{n}.bvh"));
                std::fs::copy(f, &to).unwrap();
                to
            })
            .collect()
    };
    let fp = |files: &[PathBuf]| extract(files, &Config::default(), &Silent).unwrap().1;
    let same = fp(&copy("a", ["walk_one", "walk_two"]));
    assert_eq!(same, fp(&copy("b", ["walk_one", "walk_two"])), "another folder, the same library");
    assert_ne!(same, fp(&copy("c", ["walk_tired", "walk_two"])), "another name, another library");
    std::fs::remove_dir_all(&dir).unwrap();
}
