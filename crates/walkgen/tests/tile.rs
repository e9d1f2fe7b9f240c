//! `walkgen tile` on one of the project's fixture clips, run for real.

use mps_model::rotation::angle_between;
use mps_model::Clip;
use std::path::{Path, PathBuf};
use std::process::Command;

const SOURCE: &str = "walk_normal";

fn source_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../fixtures/walks/{SOURCE}.bvh"))
}

/// A fresh empty folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("walkgen-tile-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `walkgen tile --copies 3` with `extra` flags into `dir`; returns the sorted file names.
fn tile(dir: &Path, seed: &str, extra: &[&str]) -> Vec<String> {
    let out = Command::new(env!("CARGO_BIN_EXE_walkgen"))
        .args(["tile", "--quiet", "--copies", "3", "--seed", seed])
        .args(extra)
        .arg("-o")
        .arg(dir)
        .arg(source_path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    names
}

fn read(path: &Path) -> Clip {
    mps_io::bvh::read_bvh(path).unwrap()
}

/// Per joint, the angle (degrees) between the two clips' local rotations at the frames given.
fn joint_angles(a: &Clip, fa: usize, b: &Clip, fb: usize) -> Vec<f64> {
    a.rotations(fa).iter().zip(b.rotations(fb)).map(|(&p, &q)| angle_between(p, q).to_degrees()).collect()
}

#[test]
fn tiles_three_varied_copies() {
    let source = read(&source_path());
    let n = source.frames();
    let dir = scratch("main");
    let names = tile(&dir, "1", &[]);
    let expected: Vec<String> = (0..3).map(|k| format!("{SOURCE}_{k}.bvh")).collect();
    assert_eq!(names, expected);
    let mut counts = Vec::new();
    for name in &names {
        let copy = read(&dir.join(name));
        assert!(copy.skeleton.hierarchy_difference(&source.skeleton).is_none());
        assert_eq!(copy.frame_time_s, source.frame_time_s);
        // A speed in [0.9, 1.1] over the n − 1 intervals, plus rounding.
        let m = copy.frames();
        let (lo, hi) = (((n - 1) as f64 / 1.1).floor() as usize + 1, ((n - 1) as f64 / 0.9).ceil() as usize + 1);
        assert!((lo..=hi).contains(&m), "{name}: {m} frames, source {n}");
        counts.push(m);
        // Frame 0 is the source's frame 0, unwarped: only the offsets differ.
        let d = joint_angles(&source, 0, &copy, 0);
        assert!(d.iter().all(|&x| (0.1..5.0).contains(&x)), "{name}: {d:?}");
        // The root's translation is untouched at the first and last frames.
        assert!((copy.root_translation(0) - source.root_translation(0)).length() < 1e-5);
        assert!((copy.root_translation(m - 1) - source.root_translation(n - 1)).length() < 1e-5);
    }
    assert!(counts.iter().any(|&m| m != n), "no copy was time-warped: {counts:?}");

    // The same seed gives the same bytes; another seed other ones.
    let again = scratch("again");
    assert_eq!(tile(&again, "1", &[]), names);
    let other = scratch("other");
    tile(&other, "2", &[]);
    for name in &names {
        let a = std::fs::read(dir.join(name)).unwrap();
        assert_eq!(a, std::fs::read(again.join(name)).unwrap(), "{name} differs between runs");
        assert_ne!(a, std::fs::read(other.join(name)).unwrap(), "{name} is the same for seeds 1 and 2");
    }
    for d in [dir, again, other] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn without_warp_every_frame_carries_the_same_small_offsets() {
    let source = read(&source_path());
    let dir = scratch("nowarp");
    for name in tile(&dir, "5", &["--warp", "0"]) {
        let copy = read(&dir.join(&name));
        assert_eq!(copy.frames(), source.frames());
        let first = joint_angles(&source, 0, &copy, 0);
        assert!(first.iter().all(|&x| (0.1..5.0).contains(&x)), "{name}: {first:?}");
        let mean = first.iter().sum::<f64>() / first.len() as f64;
        assert!((1.0..2.0).contains(&mean), "{name}: mean offset {mean}°");
        for f in 0..source.frames() {
            let d = joint_angles(&source, f, &copy, f);
            for (j, (x, y)) in d.iter().zip(&first).enumerate() {
                // Constant to the BVH text's 6 decimals of a degree.
                assert!((x - y).abs() < 0.01, "{name} frame {f} joint {j}: {x}° vs {y}°");
            }
            let t = (copy.root_translation(f) - source.root_translation(f)).length();
            assert!(t < 1e-5, "{name} frame {f}: root moved {t}");
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_tile_parameters_exit_2() {
    let dir = scratch("bad");
    for args in [&["--copies", "0"][..], &["--warp", "0.9"][..]] {
        let out = Command::new(env!("CARGO_BIN_EXE_walkgen"))
            .arg("tile")
            .args(args)
            .arg("-o")
            .arg(&dir)
            .arg(source_path())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: "));
    }
    std::fs::remove_dir_all(dir).unwrap();
}
