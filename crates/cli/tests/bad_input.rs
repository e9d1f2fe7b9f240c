//! Every malformed fixture gives exit 2, one `error:` line naming the file, and no output.

mod common;
use common::*;

#[test]
fn every_malformed_bvh_is_refused_cleanly() {
    let bad = repo().join("fixtures/bad");
    let mut count = 0;
    for entry in std::fs::read_dir(&bad).unwrap().flatten() {
        let path = entry.path();
        if path.extension().and_then(|e| e.to_str()) != Some("bvh") {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        for out in ["out.bvh", "out.glb"] {
            let tmp = tempfile::tempdir().unwrap();
            let o = mps(tmp.path(), &["convert", path.to_str().unwrap(), "-o", out]);
            assert_bad_input(&o, &name);
            assert!(files_in(tmp.path()).is_empty(), "{name}: left {:?}", files_in(tmp.path()));
        }
        let tmp = tempfile::tempdir().unwrap();
        assert_bad_input(&mps(tmp.path(), &["eval", path.to_str().unwrap()]), &name);
        count += 1;
    }
    assert!(count >= 25, "only {count} malformed files");
}

#[test]
fn text_errors_name_the_line() {
    let tmp = tempfile::tempdir().unwrap();
    let o = mps(tmp.path(), &["convert", &fixture("bad/too_few_numbers.bvh"), "-o", "x.bvh"]);
    assert_bad_input(&o, "too_few_numbers.bvh:20: frame 2 has 8 numbers, but the hierarchy declares 9 channels");
}

#[test]
fn missing_files_and_unknown_formats() {
    let tmp = tempfile::tempdir().unwrap();
    assert_bad_input(&mps(tmp.path(), &["convert", "nope.bvh", "-o", "x.bvh"]), "nope.bvh: cannot read");
    std::fs::write(tmp.path().join("clip.txt"), "x").unwrap();
    assert_bad_input(&mps(tmp.path(), &["convert", "clip.txt", "-o", "x.bvh"]), "clip.txt: unknown motion format");
    let good = repo().join("fixtures/bad/../bad/too_few_numbers.bvh");
    assert_bad_input(
        &mps(tmp.path(), &["convert", good.to_str().unwrap(), "-o", "x.fbx"]),
        "x.fbx: unknown output format",
    );
    assert_bad_input(&mps(tmp.path(), &["inspect", "nope.mpslib"]), "nope.mpslib: cannot read");
}

#[test]
fn usage_errors_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let o = mps(tmp.path(), &["convert"]);
    assert_eq!(o.status.code(), Some(2));
    let o = mps(tmp.path(), &["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
    let o = mps(tmp.path(), &["--help"]);
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn damaged_artifacts_are_refused_with_advice() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("x.mpsgraph"), b"definitely not an artifact").unwrap();
    assert_bad_input(&mps(tmp.path(), &["inspect", "x.mpsgraph"]), "x.mpsgraph: not an mps artifact");
    let art = mps_model::artifact::encode_artifact(
        mps_model::artifact::ArtifactKind::Plan,
        1,
        &mps_model::fingerprint::Fingerprint::default(),
        b"payload",
    );
    std::fs::write(tmp.path().join("p.mpsplan"), &art[..100]).unwrap();
    assert_bad_input(&mps(tmp.path(), &["inspect", "p.mpsplan"]), "p.mpsplan: truncated");
}

#[test]
fn convert_prints_json_and_assemble_refuses_format_without_out_dir() {
    let tmp = tempfile::tempdir().unwrap();
    let clip = repo().join("fixtures/walks/walk_normal.bvh");
    let o = mps(tmp.path(), &["--json", "convert", clip.to_str().unwrap(), "-o", "w.glb"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("convert --json prints one JSON object");
    assert!(v["frames"].as_u64().unwrap() > 0 && v["joints"].as_u64().unwrap() > 0, "{v}");
    // `--format` picks the outputs of `--out-dir`; with `-o` it would be ignored silently.
    let d = tmp.path();
    mps(d, &["extract", repo().join("fixtures/walks").to_str().unwrap(), "-o", "l.mpslib", "-q"]);
    mps(d, &["graph", "l.mpslib", "-o", "g.mpsgraph", "-q"]);
    mps(d, &["plan", "g.mpsgraph", "--route", "line:length=3", "-o", "p.mpsplan", "-q"]);
    let o = mps(d, &["assemble", "p.mpsplan", "--graph", "g.mpsgraph", "--format", "bvh", "-o", "a.bvh"]);
    assert_bad_input(&o, "--format chooses the outputs of --out-dir");
    assert!(!d.join("a.bvh").exists());
}

#[test]
fn an_output_in_a_missing_folder_is_named_not_its_temporary() {
    let tmp = tempfile::tempdir().unwrap();
    let o = mps(tmp.path(), &["convert", &fixture("walks/walk_normal.bvh"), "-o", "nowhere/w.glb"]);
    assert_bad_input(&o, "nowhere/w.glb: cannot write: the folder nowhere does not exist");
    assert!(!stderr(&o).contains(".mps-tmp"), "{}", stderr(&o));
}

#[test]
fn a_clip_too_short_to_loop_is_not_slid_along_the_route() {
    // The first 8 frames (0.27 s) of a walk: its one primitive looped on itself would be
    // one pose gliding along the route.
    let tmp = tempfile::tempdir().unwrap();
    let walk = std::fs::read_to_string(fixture("walks/walk_normal.bvh")).unwrap();
    let (head, motion) = walk.split_once("MOTION\n").unwrap();
    let frames: Vec<&str> = motion.lines().skip(2).take(8).collect();
    let cut = format!("{head}MOTION\nFrames: 8\nFrame Time: 0.0333333\n{}\n", frames.join("\n"));
    std::fs::write(tmp.path().join("cut.bvh"), cut).unwrap();
    let o = mps(tmp.path(), &["run", "cut.bvh", "--route", "line:length=5", "-o", "out.bvh"]);
    assert_bad_input(&o, "no vertex survives pruning");
    assert!(!tmp.path().join("out.bvh").exists());
}

#[test]
fn a_route_too_long_to_plan_is_refused_before_the_search() {
    let tmp = small_graph_dir();
    let o = mps(tmp.path(), &["plan", "g.mpsgraph", "--route", "polyline:0,0;0,1e6", "-o", "p.mpsplan"]);
    assert_bad_input(&o, "the route is 1000000 m long; routes of at most 20000 m are planned");
    assert!(!tmp.path().join("p.mpsplan").exists());
}
