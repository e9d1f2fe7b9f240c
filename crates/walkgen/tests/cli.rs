//! The `walkgen` binary, run for real in a fresh folder.

use std::path::PathBuf;
use std::process::Command;

/// A fresh empty folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("walkgen-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn walkgen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_walkgen"))
}

#[test]
fn demo_writes_every_clip() {
    let dir = scratch("demo");
    let out = walkgen().args(["demo", "--quiet", "-o"]).arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names.len(), mps_walkgen::demo_params().len());
    assert!(names.contains(&"walk_normal.bvh".to_string()));
    let text = std::fs::read_to_string(dir.join("walk_normal.bvh")).unwrap();
    assert!(text.starts_with("HIERARCHY"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn clip_and_library_write_files() {
    let dir = scratch("clip");
    let file = dir.join("arc.bvh");
    let out = walkgen()
        .args(["clip", "--speed", "1.1", "--turn-rate", "-0.5", "--duration", "2", "-o"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let clip = mps_io::bvh::read_bvh(&file).unwrap();
    assert_eq!(clip.frames(), 60);
    let lib = dir.join("lib");
    let out =
        walkgen().args(["library", "--clips", "3", "--seconds", "1", "--seed", "4", "-o"]).arg(&lib).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_dir(&lib).unwrap().count(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_parameters_exit_2_with_one_error_line() {
    let dir = scratch("bad");
    let file = dir.join("x.bvh");
    let out = walkgen().args(["clip", "--speed=-3", "-o"]).arg(&file).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: invalid gait parameters: speed_m_per_s"), "{err}");
    assert_eq!(err.lines().count(), 1);
    assert!(!file.exists(), "no partial output");
    let out = walkgen().args(["library", "--seconds", "nan", "-o"]).arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}
