//! The malformed-input corpus of `fixtures/bad/` beyond the BVH files that `bad_input.rs`
//! converts: every file, of every kind, is refused by the real binary with exit 2 and one
//! `error:` line that names it (and, for BVH text, the line), never a panic, and no
//! output left behind. The counts by kind are kept in `docs/ROBUSTNESS.md`.

mod common;
use common::*;
use std::path::{Path, PathBuf};

fn bad_dir() -> PathBuf {
    repo().join("fixtures/bad")
}

fn name_of(p: &Path) -> String {
    p.file_name().unwrap().to_string_lossy().into_owned()
}

#[test]
fn every_bad_bvh_is_refused_by_inspect_and_extract_naming_its_line() {
    let files = fixtures_with_ext(&bad_dir(), &["bvh"]);
    assert!(files.len() >= 50, "only {} BVH fixtures", files.len());
    for f in &files {
        let name = name_of(f);
        assert_refused_leaving_nothing(&["inspect", f.to_str().unwrap()], &name);
        let err = assert_refused_leaving_nothing(&["extract", f.to_str().unwrap(), "-o", "lib.mpslib"], &name);
        if !f.is_dir() {
            assert!(names_a_line(&err, &name), "{name}: no line number in {err}");
        }
    }
}

#[test]
fn every_bad_gltf_and_glb_is_refused_by_convert_eval_inspect_and_extract() {
    let files = fixtures_with_ext(&bad_dir(), &["gltf", "glb"]);
    assert!(files.len() >= 30, "only {} glTF/GLB fixtures", files.len());
    for f in &files {
        let (name, path) = (name_of(f), f.to_str().unwrap());
        for out in ["out.bvh", "out.glb"] {
            assert_refused_leaving_nothing(&["convert", path, "-o", out], &name);
        }
        assert_refused_leaving_nothing(&["eval", path], &name);
        assert_refused_leaving_nothing(&["inspect", path], &name);
        assert_refused_leaving_nothing(&["extract", path, "-o", "lib.mpslib"], &name);
    }
}

/// A folder `clips` in `dir` holding `fixtures/walks/walk_normal.bvh` as `name`.
fn clips_folder(dir: &Path, name: &str) -> PathBuf {
    let clips = dir.join("clips");
    std::fs::create_dir(&clips).unwrap();
    std::fs::copy(repo().join("fixtures/walks/walk_normal.bvh"), clips.join(name)).unwrap();
    clips
}

#[test]
fn a_bad_file_in_an_input_folder_fails_the_whole_extract() {
    let tmp = tempfile::tempdir().unwrap();
    let clips = clips_folder(tmp.path(), "a.bvh");
    std::fs::copy(bad_dir().join("glb_truncated.glb"), clips.join("b.glb")).unwrap();
    let o = mps(tmp.path(), &["extract", "clips", "-o", "lib.mpslib"]);
    assert_bad_input(&o, "b.glb: truncated or corrupt GLB");
    assert!(!tmp.path().join("lib.mpslib").exists());
    // `mps run` on the same folder leaves no output and no cache folder.
    let o = mps(tmp.path(), &["run", "clips", "--route", "line:length=2", "-o", "m.bvh", "--cache", "cache"]);
    assert_bad_input(&o, "b.glb: truncated or corrupt GLB");
    assert_eq!(files_in(tmp.path()), ["clips"]);
    // A directory named like a glTF file.
    std::fs::create_dir(tmp.path().join("dir.glb")).unwrap();
    assert_bad_input(&mps(tmp.path(), &["convert", "dir.glb", "-o", "x.bvh"]), "dir.glb: is a directory");
}

/// A skeleton of `n` joints, nested (`deep`) or all children of the root.
fn many_joints_bvh(n: usize, deep: bool) -> String {
    let mut s = String::from("HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n");
    for i in 1..n {
        s.push_str(&format!("JOINT j{i}\n{{\nOFFSET 0 1 0\n"));
        if !deep {
            s.push_str("}\n");
        }
    }
    let closing = if deep { n } else { 1 };
    s.push_str(&"}\n".repeat(closing));
    s.push_str("MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n");
    s
}

#[test]
fn skeletons_beyond_the_joint_limit_are_refused_without_recursion() {
    let tmp = tempfile::tempdir().unwrap();
    let too_many = mps_io::bvh::MAX_JOINTS + 1;
    for (name, deep) in [("deep.bvh", true), ("wide.bvh", false)] {
        std::fs::write(tmp.path().join(name), many_joints_bvh(too_many, deep)).unwrap();
        let o = mps(tmp.path(), &["convert", name, "-o", "x.glb"]);
        assert_bad_input(&o, &format!("more than {} joints", mps_io::bvh::MAX_JOINTS));
        assert!(names_a_line(&stderr(&o), name), "{}", stderr(&o));
        assert!(!tmp.path().join("x.glb").exists());
    }
    // 9,999 joints without channels over 100,000 one-number frames: 490 kB of text that
    // would be 56 GB of clip (regression: this aborted on a failed allocation).
    let mut bomb = String::from("HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n");
    for i in 0..9_999 {
        bomb.push_str(&format!("JOINT j{i}\n{{\nOFFSET 0 1 0\n}}\n"));
    }
    bomb.push_str("}\nMOTION\nFrames: 100000\nFrame Time: 0.1\n");
    bomb.push_str(&"0\n".repeat(100_000));
    std::fs::write(tmp.path().join("bomb.bvh"), bomb).unwrap();
    let o = mps(tmp.path(), &["convert", "bomb.bvh", "-o", "x.glb"]);
    assert_bad_input(&o, "100000 frames of 10000 joints (1 with channels) are more than a");
    assert!(!tmp.path().join("x.glb").exists());
    // A deep chain just under the limit is valid and converts (no recursion anywhere).
    std::fs::write(tmp.path().join("chain.bvh"), many_joints_bvh(3000, true)).unwrap();
    let o = mps(tmp.path(), &["convert", "chain.bvh", "-o", "chain.glb"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = mps(tmp.path(), &["convert", "chain.glb", "-o", "chain2.bvh"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Plans `route` on [`small_graph`]'s graph in `d` and asserts a clean refusal naming
/// `needle`; returns the error.
fn refused_plan(d: &Path, route: &str, needle: &str) -> String {
    let o = mps(d, &["plan", "g.mpsgraph", "--route", route, "-o", "p.mpsplan"]);
    assert_bad_input(&o, needle);
    stderr(&o)
}

/// Degenerate, non-finite and malformed route specs.
const BAD_ROUTE_SPECS: [(&str, &str); 16] = [
    ("", "empty route"),
    ("line:length=0", "length > 0"),
    ("line:length=-3", "length > 0"),
    ("line:length=nan", "finite length"),
    ("line:length=inf", "finite length"),
    ("line:length=1e400", "finite length"),
    ("line:length=1e7", "at most"),
    ("circle:radius=-1", "radius > 0"),
    ("circle:radius=nan", "finite radius"),
    ("circle:radius=3,turns=0", "turns > 0"),
    ("circle:radius=3,direction=up", "ccw or cw"),
    ("polyline:0,0", "two distinct points"),
    ("polyline:0,0;0,0", "two distinct points"),
    ("polyline:0,0;nan,1", "finite numbers"),
    ("sine:amplitude=1,wavelength=0,length=10", "wavelength > 0"),
    ("bogus:x=1", "unknown route shape"),
];

#[test]
fn degenerate_and_non_finite_routes_are_refused_and_write_no_plan() {
    let tmp = small_graph_dir();
    let d = tmp.path();
    let before = files_in(d);
    for (spec, needle) in BAD_ROUTE_SPECS {
        let err = refused_plan(d, spec, needle);
        assert!(err.starts_with("error: --route: "), "{spec}: {err}");
    }
    let routes = fixtures_with_ext(&bad_dir().join("routes"), &["json"]);
    assert!(routes.len() >= 10, "only {} route files", routes.len());
    for r in &routes {
        refused_plan(d, r.to_str().unwrap(), &name_of(r));
    }
    // `mps run` refuses a bad route before it does any work.
    let walk = repo().join("fixtures/walks/walk_normal.bvh");
    let o = mps(d, &["run", walk.to_str().unwrap(), "--route", "line:length=nan", "-o", "m.bvh", "--cache", "c"]);
    assert_bad_input(&o, "finite length");
    assert_eq!(files_in(d), before);
}

#[cfg(unix)]
#[test]
fn an_output_that_is_a_pipe_or_a_folder_is_refused_not_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let walk = &fixture("walks/walk_normal.bvh");
    std::fs::create_dir(d.join("folder.bvh")).unwrap();
    assert_bad_input(&mps(d, &["convert", walk, "-o", "folder.bvh"]), "folder.bvh: cannot write");
    assert_bad_input(&mps(d, &["convert", walk, "-o", "no/such/x.bvh"]), "x.bvh: cannot write");
    let fifo = std::process::Command::new("mkfifo").arg(d.join("pipe.mpslib")).status().is_ok_and(|s| s.success());
    if fifo {
        let o = mps(d, &["extract", walk, "-o", "pipe.mpslib"]);
        assert_bad_input(&o, "pipe.mpslib: cannot write: not a regular file");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(d.join("pipe.mpslib")).unwrap().file_type().is_fifo(), "the pipe was replaced");
    }
    let expected: &[&str] = if fifo { &["folder.bvh", "pipe.mpslib"] } else { &["folder.bvh"] };
    assert_eq!(files_in(d), expected);
}

#[cfg(unix)]
#[test]
fn links_back_up_an_input_folder_do_not_make_the_search_endless() {
    let tmp = tempfile::tempdir().unwrap();
    let clips = clips_folder(tmp.path(), "walk.bvh");
    for link in ["a", "b"] {
        std::os::unix::fs::symlink(".", clips.join(link)).unwrap();
    }
    let o = mps(tmp.path(), &["extract", "clips", "-o", "lib.mpslib", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains(r#""clips":1"#), "{}", String::from_utf8_lossy(&o.stdout));
}

/// Knob values outside their range, per command: each must be a usage error (exit 2),
/// never a panic, a hang or an output.
const BAD_FLAGS: [(&str, &str, &str); 29] = [
    ("extract", "--fps=0", "--fps must be in"),
    ("extract", "--fps=nan", "--fps must be in"),
    ("extract", "--tmin=0", "--tmin must be at least 3"),
    ("extract", "--threshold=nan", "--threshold must be"),
    ("extract", "--components=0", "--components must be at least 1"),
    ("extract", "--variance=2", "--variance must be in"),
    ("extract", "--feet=Nope,Nada", "no joint named \"Nope\""),
    ("graph", "--window=0", "--window must be between"),
    ("graph", "--alpha=nan", "--alpha must be in"),
    ("graph", "--beta=-1", "--beta must be in"),
    ("graph", "--sigma-t=0", "--sigma-t must be"),
    ("graph", "--top-k=0", "--top-k must be at least 1"),
    ("graph", "--no-precedent=nan", "--no-precedent must be in"),
    ("graph", "--joint-weights=Hips=-1", "must be a non-negative number"),
    ("graph", "--joint-weights=Nope=1", "which the skeleton lacks"),
    ("plan", "--end-tolerance=nan", "--end-tolerance must be"),
    ("plan", "--fitness-scale=0", "--fitness-scale must be"),
    ("plan", "--position-step=0", "--position-step must be"),
    ("plan", "--max-expansions=0", "--max-expansions must be at least 1"),
    ("plan", "--start=99999", "the graph has"),
    ("plan", "--start=x", "expected a vertex number"),
    ("plan", "--speed=-1.2", "--speed must be a positive number"),
    ("plan", "--speed=nan", "--speed must be a positive number"),
    (
        "plan",
        "--style=sneak",
        "walk.mpsgraph: --style: no clip is labelled \"sneak\"; the graph's labels are normal, walk",
    ),
    ("plan", "--style-window=-1", "--style-window must be a non-negative number"),
    ("plan", "--horizon=2", "--horizon must be 0 (off) or at least 5 metres"),
    ("plan", "--horizon=nan", "--horizon must be 0 (off) or at least 5 metres"),
    ("assemble", "--smooth-sigma=nan", "--smooth-sigma must be positive"),
    ("assemble", "--smooth-sigma=-1", "--smooth-sigma must be positive"),
];

#[test]
fn knob_values_out_of_range_are_usage_errors() {
    let compat = repo().join("fixtures/compat");
    let [lib, graph, plan] = ["walk.mpslib", "walk.mpsgraph", "walk.mpsplan"].map(|f| compat.join(f));
    let walk = repo().join("fixtures/walks/walk_normal.bvh");
    for (command, flag, needle) in BAD_FLAGS {
        let mut args: Vec<&str> = vec![command];
        match command {
            "extract" => args.extend([walk.to_str().unwrap(), "-o", "x.mpslib"]),
            "graph" => args.extend([lib.to_str().unwrap(), "-o", "x.mpsgraph"]),
            "plan" => args.extend([graph.to_str().unwrap(), "--route", "line:length=2", "-o", "x.mpsplan"]),
            _ => args.extend([plan.to_str().unwrap(), "--graph", graph.to_str().unwrap(), "-o", "x.bvh"]),
        }
        args.push(flag);
        assert_refused_leaving_nothing(&args, needle);
    }
}

/// What each bad labels file's error says (besides its name and line).
const BAD_LABELS: [(&str, &str); 8] = [
    ("clip_twice.tsv", ":2: clip \"walk_normal\" is labelled twice (first on line 1)"),
    ("empty_label.tsv", ":1: clip \"walk_normal\" has an empty label"),
    ("empty_name.tsv", ":2: the clip name before the tab is empty"),
    ("label_with_space.tsv", ":1: label \"slow walk\" of clip \"walk_normal\" contains whitespace"),
    ("no_labels.tsv", ":1: clip \"walk_normal\" has an empty label"),
    ("no_tab.tsv", ":1: expected `CLIP<TAB>label,label,...`, found no tab"),
    ("not_utf8.tsv", ": the labels file is not UTF-8 text"),
    ("unknown_clip.tsv", ":2: no input clip is named \"sneak_001\""),
];

#[test]
fn every_bad_labels_file_is_refused_by_extract_and_run_naming_its_line() {
    let files = fixtures_with_ext(&bad_dir().join("labels"), &["tsv"]);
    assert_eq!(files.len(), BAD_LABELS.len());
    let walk = repo().join("fixtures/walks/walk_normal.bvh");
    for (f, (name, words)) in files.iter().zip(BAD_LABELS) {
        assert_eq!(name_of(f), name);
        let needle = format!("{}{words}", f.display());
        let args = ["extract", walk.to_str().unwrap(), "--labels", f.to_str().unwrap(), "-o", "x.mpslib"];
        assert_refused_leaving_nothing(&args, &needle);
        let args = [
            "run",
            walk.to_str().unwrap(),
            "--labels",
            f.to_str().unwrap(),
            "--route",
            "line:length=2",
            "-o",
            "x.bvh",
            "--cache",
            "c",
        ];
        assert_refused_leaving_nothing(&args, &needle);
    }
}

#[test]
fn bad_route_segments_are_refused_by_plan_and_run_naming_the_file() {
    let tmp = small_graph_dir();
    let d = tmp.path();
    let before = files_in(d);
    let walk = fixture("walks/walk_normal.bvh");
    // What each bad route segment's error says.
    let segments: [(&str, &str); 8] = [
        ("segment_beyond_route.json", "segment 2: to_m = 9 m lies beyond the route's end (6.000 m)"),
        ("segment_empty_style.json", "segment 1: style is empty"),
        (
            "segment_negative_speed.json",
            "segment 1: speed_m_per_s must be a positive number of metres per second, got -1.2",
        ),
        ("segment_unknown_field.json", "unknown field `speed`"),
        (
            "segment_unknown_style.json",
            "route segment 2: no clip is labelled \"sneak\"; the graph's labels are normal, walk",
        ),
        ("segment_zero_to.json", "segment 1: to_m = 0 m does not lie beyond the route's start"),
        ("segments_decrease.json", "segment 2: to_m = 2 m does not lie beyond segment 1's end (4 m)"),
        ("segments_overlap.json", "segment 2: to_m = 3 m does not lie beyond segment 1's end (3 m)"),
    ];
    for (name, words) in segments {
        let r = bad_dir().join("routes").join(name);
        let route = r.to_str().unwrap();
        let err = refused_plan(d, route, words);
        assert!(err.contains(route), "{name}: {err}");
        let o = mps(d, &["run", &walk, "--route", route, "-o", "m.bvh", "--cache", "c", "-q"]);
        assert_bad_input(&o, words);
        assert!(stderr(&o).contains(route), "{name}: {}", stderr(&o));
        // A cache may have been filled up to the graph; no plan and no motion are written.
        let _ = std::fs::remove_dir_all(d.join("c"));
        assert_eq!(files_in(d), before, "{name}");
    }
}
