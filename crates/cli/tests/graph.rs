//! `mps graph` through the real binary: the graph's figures, determinism, the
//! nearest-neighbour search against the exact one, and bad input.

mod common;
use common::*;
use mps_model::formats::graph::{GraphFile, NO_VERTEX};
use mps_model::formats::library::LibraryFile;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn json_of(o: &std::process::Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Extracts `inputs` into `dir/lib.mpslib`.
fn library(dir: &Path, inputs: &[PathBuf]) -> PathBuf {
    let mut args = vec!["extract"];
    args.extend(inputs.iter().map(|p| s(p)));
    args.extend(["-o", "lib.mpslib", "-q"]);
    let o = mps(dir, &args);
    assert_eq!(o.status.code(), Some(0), "extract: {}", stderr(&o));
    dir.join("lib.mpslib")
}

fn load(path: &Path) -> GraphFile {
    GraphFile::load(path).unwrap().1
}

#[test]
fn fixture_graph_is_valid_sparse_and_deterministic() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    library(d, &[repo().join("fixtures/walks")]);
    let out = json_of(&mps(d, &["graph", "lib.mpslib", "-o", "a.mpsgraph", "--json"]));
    // One thread or all of them: the same bytes.
    let one = std::process::Command::new(env!("CARGO_BIN_EXE_mps"))
        .args(["graph", "lib.mpslib", "-o", "b.mpsgraph", "-q"])
        .env("RAYON_NUM_THREADS", "1")
        .current_dir(d)
        .output()
        .unwrap();
    assert_eq!(one.status.code(), Some(0), "{}", stderr(&one));
    let (a, b) = (std::fs::read(d.join("a.mpsgraph")).unwrap(), std::fs::read(d.join("b.mpsgraph")).unwrap());
    assert!(a == b, "the same library and flags gave different graphs");
    for key in
        ["vertices", "edges", "cross_clip_edges", "scc_kept_fraction", "mean_out_degree", "fingerprint", "seconds"]
    {
        assert!(out.get(key).is_some(), "mps graph --json lacks {key}: {out}");
    }
    let g = load(&d.join("a.mpsgraph"));
    let (_, lib) = LibraryFile::load(&d.join("lib.mpslib")).unwrap();
    assert_eq!(g.clips, lib.clips, "the graph carries the library's clips");
    assert!(g.vertices.len() > 50);
    for i in 0..g.vertices.len() {
        let (t, w) = g.successors(i);
        assert!(!t.is_empty() && t.len() <= 21, "vertex {i} has {} successors", t.len());
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-4, "row {i} does not sum to 1");
        assert!(t.windows(2).all(|p| p[0] < p[1]), "row {i} is not sorted by target");
        if g.natural[i] != NO_VERTEX {
            assert!(t.contains(&g.natural[i]), "vertex {i} lost its natural successor");
        }
        // No jump back within a clip replays less than --min-loop (1 s at 30 fps).
        let from = g.vertices[i];
        for &j in t.iter().filter(|&&j| j != g.natural[i]) {
            let to = g.vertices[j as usize];
            if to.clip == from.clip && to.start <= from.end {
                assert!(from.end - to.start >= 30, "edge {i} -> {j} loops back {} frames", from.end - to.start);
            }
        }
    }
    // --min-loop 0 allows them again (the fixture's periodic walks have such loops).
    mps(d, &["graph", "lib.mpslib", "-o", "loops.mpsgraph", "--min-loop", "0", "-q"]);
    let loops = load(&d.join("loops.mpsgraph"));
    let short = (0..loops.vertices.len())
        .flat_map(|i| loops.successors(i).0.iter().map(move |&j| (i, j as usize)).collect::<Vec<_>>())
        .filter(|&(i, j)| {
            let (a, b) = (loops.vertices[i], loops.vertices[j]);
            loops.natural[i] != j as u32 && a.clip == b.clip && b.start <= a.end && a.end - b.start < 30
        })
        .count();
    assert!(short > 0, "--min-loop 0 should keep some short loops");
    // Another parameter, another fingerprint; the library's is recorded.
    json_of(&mps(d, &["graph", "lib.mpslib", "-o", "c.mpsgraph", "--top-k", "10", "--json"]));
    let c = json_of(&mps(d, &["inspect", "c.mpsgraph", "--json"]));
    let lib_info = json_of(&mps(d, &["inspect", "lib.mpslib", "--json"]));
    assert_ne!(c["fingerprint"], out["fingerprint"]);
    assert_eq!(c["library_fingerprint"], lib_info["fingerprint"]);
}

#[test]
fn human_summary_is_one_line_and_inspect_reports_the_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    library(d, &[repo().join("fixtures/walks")]);
    let o = mps(d, &["graph", "lib.mpslib", "-o", "g.mpsgraph"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(text.contains("vertices") && text.contains("cross-clip") && text.contains("kept"), "{text}");
    let g = json_of(&mps(d, &["inspect", "g.mpsgraph", "--json"]));
    for key in [
        "kind",
        "vertices",
        "edges",
        "cross_clip_edges",
        "scc_kept_fraction",
        "mean_out_degree",
        "clips",
        "frames",
        "library_fingerprint",
        "dropped_by_clip",
        "natural_is_top_fraction",
        "params",
    ] {
        assert!(g.get(key).is_some(), "inspect lacks {key}: {g}");
    }
    assert_eq!(g["kind"], "graph");
    assert!(g["natural_is_top_fraction"].as_f64().unwrap() >= 0.95, "{g}");
}

/// Of the exact search's edges (besides the natural successor and the clip starts, which
/// are candidates by construction), the fraction the nearest-neighbour search also keeps.
fn recall(nearest: &GraphFile, exact: &GraphFile) -> f64 {
    let (mut found, mut total) = (0usize, 0usize);
    for i in 0..exact.vertices.len() {
        let (te, _) = exact.successors(i);
        let (tn, _) = nearest.successors(i);
        for t in te.iter().filter(|&&t| t != exact.natural[i] && exact.vertices[t as usize].start > 0) {
            total += 1;
            found += usize::from(tn.contains(t));
        }
    }
    found as f64 / total.max(1) as f64
}

#[test]
fn nearest_neighbours_recover_the_exact_top_k_on_cmu_clips() {
    let Some(mocap) = mps_io::mocap_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    library(d, &[mocap.join("cmu_cgspeed_mb")]);
    for k in ["5", "10"] {
        let common = ["graph", "lib.mpslib", "--prune", "none", "--top-k", k, "-q"];
        let o = mps(d, &[&common[..], &["-o", "n.mpsgraph"]].concat());
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let o = mps(d, &[&common[..], &["-o", "e.mpsgraph", "--exact"]].concat());
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let (n, e) = (load(&d.join("n.mpsgraph")), load(&d.join("e.mpsgraph")));
        assert!(e.vertices.len() > 100, "only {} primitives", e.vertices.len());
        let r = recall(&n, &e);
        eprintln!("cmu_cgspeed_mb, top-k {k}: nearest-neighbour recall {r:.4}");
        assert!(r >= 0.95, "recall {r} at top-k {k}");
    }
}

#[test]
fn bandai_walks_link_across_clips() {
    let Some(mocap) = mps_io::mocap_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    library(d, &[mocap.join("bandai_namco_1"), mocap.join("bandai_namco_2")]);
    let g = json_of(&mps(d, &["graph", "lib.mpslib", "-o", "g.mpsgraph", "--json"]));
    eprintln!("bandai graph: {g}");
    assert_eq!(g["clips"], 35);
    assert!(g["natural_is_top_fraction"].as_f64().unwrap() >= 0.95, "{g}");
    assert_eq!(g["clips_without_cross_clip_edges"], serde_json::json!([]), "{g}");
    assert!(g["scc_kept_fraction"].as_f64().unwrap() > 0.9, "{g}");
    // Before pruning, every clip has edges to other clips.
    json_of(&mps(d, &["graph", "lib.mpslib", "-o", "all.mpsgraph", "--prune", "none", "--json"]));
    let all = load(&d.join("all.mpsgraph"));
    for (c, clip) in all.clips.iter().enumerate() {
        let out = (0..all.vertices.len())
            .filter(|&i| all.vertices[i].clip as usize == c)
            .any(|i| all.successors(i).0.iter().any(|&t| all.vertices[t as usize].clip as usize != c));
        assert!(out, "{} has no edge to another clip", clip.name);
    }
}

/// On the paper-analogue clips the junction costs walk the circle and the sine in long
/// natural runs of one clip, where the paper's −lg P costs patch the two clips together.
#[test]
fn junction_costs_play_clips_on_and_paper_costs_patch_them() {
    let Some(mocap) = mps_io::mocap_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let b = mocap.join("bandai_namco_1");
    library(d, &[b.join("dataset-1_walk_normal_001.bvh"), b.join("dataset-1_walk_feminine_001.bvh")]);
    json_of(&mps(d, &["graph", "lib.mpslib", "-o", "junction.mpsgraph", "--json"]));
    json_of(&mps(d, &["graph", "lib.mpslib", "-o", "paper.mpsgraph", "--costs", "paper", "--json"]));
    for route in ["circle:radius=3", "sine:amplitude=1,wavelength=8,length=40"] {
        let shape = |graph: &str| {
            json_of(&mps(d, &["plan", graph, "--route", route, "-o", "p.mpsplan", "--json"]));
            let p = json_of(&mps(d, &["inspect", "p.mpsplan", "--json"]));
            (p["natural_share"].as_f64().unwrap(), p["clip_switches"].as_u64().unwrap())
        };
        let (junction, paper) = (shape("junction.mpsgraph"), shape("paper.mpsgraph"));
        eprintln!("{route}: natural share and clip switches, junction {junction:?}, paper {paper:?}");
        assert!(junction.0 >= 0.8 && junction.1 <= 2, "{route}: {junction:?}");
        assert!(paper.0 < junction.0 - 0.3 && paper.1 > junction.1, "{route}: {paper:?} vs {junction:?}");
    }
}

#[test]
fn bad_flags_exit_2_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    library(d, &[repo().join("fixtures/walks/walk_normal.bvh")]);
    let cases: [(&[&str], &str); 12] = [
        (&["--jump-cost", "-1"], "--jump-cost must be a non-negative number, got -1"),
        (&["--style-cost", "nan"], "--style-cost must be a non-negative number, got NaN"),
        (&["--window", "0"], "--window must be between 1"),
        (&["--alpha", "1.5"], "--alpha must be in [0, 1], got 1.5"),
        (&["--beta", "-0.1"], "--beta must be in [0, 1], got -0.1"),
        (&["--top-k", "0"], "--top-k must be at least 1"),
        (&["--candidates", "0"], "--candidates must be at least 1"),
        (&["--sigma-t", "nan"], "--sigma-t must be a positive finite number"),
        (&["--sigma-p", "inf"], "--sigma-p must be a positive finite number"),
        (&["--joint-weights", "NoSuchJoint=1"], "lib.mpslib: --joint-weights names \"NoSuchJoint\""),
        (&["--joint-weights", "Hips"], "expected `uniform`, `length` or NAME=WEIGHT"),
        (&["--no-precedent", "0"], "--no-precedent must be in (0, 1], got 0"),
    ];
    for (flags, needle) in cases {
        let args = [&["graph", "lib.mpslib", "-o", "g.mpsgraph"][..], flags].concat();
        let o = mps(d, &args);
        assert_bad_input(&o, needle);
        assert!(!d.join("g.mpsgraph").exists(), "{flags:?} left an output");
    }
    assert_eq!(files_in(d), vec!["lib.mpslib"]);
}

#[test]
fn empty_missing_and_foreign_inputs_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let lib_path = library(d, &[repo().join("fixtures/walks/walk_normal.bvh")]);
    let (h, mut lib) = LibraryFile::load(&lib_path).unwrap();
    lib.primitives.clear();
    lib.save(&d.join("empty.mpslib"), &h.fingerprint).unwrap();
    assert_bad_input(
        &mps(d, &["graph", "empty.mpslib", "-o", "g.mpsgraph"]),
        "empty.mpslib: the library has no primitives",
    );
    assert_bad_input(&mps(d, &["graph", "nope.mpslib", "-o", "g.mpsgraph"]), "nope.mpslib: cannot read");
    let o = mps(d, &["graph", "lib.mpslib", "-o", "g.mpsgraph", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_bad_input(
        &mps(d, &["graph", "g.mpsgraph", "-o", "h.mpsgraph"]),
        "is a graph artifact, but a library is needed",
    );
    let mut bytes = std::fs::read(&lib_path).unwrap();
    let n = bytes.len();
    bytes[n - 3] ^= 0x40;
    std::fs::write(d.join("flipped.mpslib"), &bytes).unwrap();
    assert_bad_input(
        &mps(d, &["graph", "flipped.mpslib", "-o", "h.mpsgraph"]),
        "flipped.mpslib: the `prim` section is damaged",
    );
    assert!(!d.join("h.mpsgraph").exists());
}
