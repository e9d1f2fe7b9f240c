//! The whole pipeline through the real binary, on the project's fixture clips (and on a real
//! clip where the shared motion-capture folder is there).

mod common;
use common::*;
use serde_json::Value;

fn json_of(o: &std::process::Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

#[test]
fn extract_graph_plan_assemble_eval_on_fixtures() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let walks = repo().join("fixtures/walks");
    let lib = json_of(&mps(d, &["extract", walks.to_str().unwrap(), "-o", "lib.mpslib", "--json"]));
    assert!(lib["primitives"].as_u64().unwrap() > 50);
    let info = json_of(&mps(d, &["inspect", "lib.mpslib", "--json"]));
    for key in
        ["kind", "format_version", "producer", "fingerprint", "clips", "frames", "fps", "primitives", "clip_summaries"]
    {
        assert!(info.get(key).is_some(), "inspect lacks {key}: {info}");
    }
    json_of(&mps(d, &["graph", "lib.mpslib", "-o", "g.mpsgraph", "--json"]));
    let g = json_of(&mps(d, &["inspect", "g.mpsgraph", "--json"]));
    for key in ["vertices", "edges", "cross_clip_edges", "scc_kept_fraction", "mean_out_degree"] {
        assert!(g.get(key).is_some(), "inspect lacks {key}: {g}");
    }
    // `astar` is the old name of `optimal`; the default is `bounded`.
    for (search, recorded, bound) in
        [("bounded", "bounded", Some(1.5)), ("astar", "optimal", Some(1.0)), ("paper", "paper", None)]
    {
        let plan = format!("circle-{search}.mpsplan");
        json_of(&mps(
            d,
            &["plan", "g.mpsgraph", "--route", "circle:radius=3", "--search", search, "-o", &plan, "--json"],
        ));
        let p = json_of(&mps(d, &["inspect", &plan, "--json"]));
        for key in ["primitives", "frames", "cost", "search", "expanded", "route_length_m", "graph_fingerprint"] {
            assert!(p.get(key).is_some(), "inspect lacks {key}: {p}");
        }
        assert_eq!(p["search"], recorded);
        assert_eq!(p["search_bound"].as_f64(), bound, "{p}");
    }
    let a = json_of(&mps(d, &["inspect", "circle-astar.mpsplan", "--json"]));
    let b = json_of(&mps(d, &["inspect", "circle-bounded.mpsplan", "--json"]));
    let p = json_of(&mps(d, &["inspect", "circle-paper.mpsplan", "--json"]));
    assert!(a["cost"].as_f64().unwrap() <= p["cost"].as_f64().unwrap() + 1e-9);
    assert!(b["cost"].as_f64().unwrap() <= p["cost"].as_f64().unwrap() + 1e-9);
    assert!(b["cost"].as_f64().unwrap() <= 1.5 * a["cost"].as_f64().unwrap() + 1e-9);
    json_of(&mps(
        d,
        &[
            "assemble",
            "circle-astar.mpsplan",
            "--graph",
            "g.mpsgraph",
            "-o",
            "c.bvh",
            "-o",
            "c.glb",
            "-o",
            "c.svg",
            "--json",
        ],
    ));
    for f in ["c.bvh", "c.glb", "c.svg"] {
        assert!(std::fs::metadata(d.join(f)).unwrap().len() > 1000, "{f}");
    }
    let e = json_of(&mps(d, &["eval", "c.bvh", "--route", "circle:radius=3", "--json"]));
    assert!(e["route_mean_m"].as_f64().unwrap() < 0.15, "{e}");
    assert!(e["route_coverage"].as_f64().unwrap() > 0.98, "{e}");
    assert!(e["route_end_m"].as_f64().unwrap() < 0.3, "{e}");
    let glb = json_of(&mps(d, &["eval", "c.glb", "--json"]));
    assert_eq!(glb["frames"], e["frames"]);
}

#[test]
fn a_plan_on_another_graph_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let walks = repo().join("fixtures/walks");
    let one = walks.join("walk_normal.bvh");
    let two = walks.join("walk_arc_left.bvh");
    for (clips, name) in [(vec![one.to_str().unwrap(), two.to_str().unwrap()], "a"), (vec![one.to_str().unwrap()], "b")]
    {
        let lib = format!("{name}.mpslib");
        let mut args = vec!["extract"];
        args.extend(clips);
        args.extend(["-o", &lib, "-q"]);
        assert_eq!(mps(d, &args).status.code(), Some(0));
        assert_eq!(mps(d, &["graph", &lib, "-o", &format!("{name}.mpsgraph"), "-q"]).status.code(), Some(0));
    }
    let o = mps(d, &["plan", "a.mpsgraph", "--route", "line:length=4", "-o", "p.mpsplan", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = mps(d, &["assemble", "p.mpsplan", "--graph", "b.mpsgraph", "-o", "x.bvh"]);
    assert_bad_input(&o, "the plan was made on graph");
    assert!(!d.join("x.bvh").exists());
}

#[test]
fn plan_failures_exit_1_with_a_reason() {
    let tmp = small_graph_dir();
    let d = tmp.path();
    let o = mps(d, &["plan", "g.mpsgraph", "--route", "line:length=40", "--max-expansions", "5", "-o", "p.mpsplan"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("error: ") && stderr(&o).contains("--max-expansions"), "{}", stderr(&o));
    assert!(!d.join("p.mpsplan").exists());
    let o = mps(d, &["plan", "g.mpsgraph", "--route", "circle:radius=0", "-o", "p.mpsplan"]);
    assert_bad_input(&o, "--route: circle route needs radius > 0");
}

#[test]
fn run_caches_by_fingerprint_and_is_deterministic() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let w = &fixture("walks");
    let first = json_of(&mps(
        d,
        &["run", w, "--route", "line:length=6", "-o", "a.bvh", "-o", "a.glb", "--cache", "c", "--json"],
    ));
    assert_eq!(first["reused"], serde_json::json!([]));
    let a = std::fs::read(d.join("a.bvh")).unwrap();
    let second = json_of(&mps(
        d,
        &["run", w, "--route", "line:length=6", "-o", "a.bvh", "-o", "a.glb", "--cache", "c", "--json"],
    ));
    assert_eq!(second["reused"], serde_json::json!(["library", "graph", "plan"]));
    assert_eq!(std::fs::read(d.join("a.bvh")).unwrap(), a);
    // Without a cache, the same bytes.
    json_of(&mps(d, &["run", w, "--route", "line:length=6", "-o", "b.bvh", "--json"]));
    assert_eq!(std::fs::read(d.join("b.bvh")).unwrap(), a);
    // Another route reuses the library and graph only.
    let third = json_of(&mps(d, &["run", w, "--route", "circle:radius=2", "-o", "c.bvh", "--cache", "c", "--json"]));
    assert_eq!(third["reused"], serde_json::json!(["library", "graph"]));
    // A damaged cache entry is rebuilt, not trusted.
    let lib = std::fs::read_dir(d.join("c"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == "mpslib"))
        .unwrap();
    let mut bytes = std::fs::read(&lib).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x55;
    std::fs::write(&lib, &bytes).unwrap();
    let fourth = json_of(&mps(d, &["run", w, "--route", "line:length=6", "-o", "a.bvh", "--cache", "c", "--json"]));
    assert_eq!(fourth["reused"], serde_json::json!(["graph", "plan"]));
    assert_eq!(std::fs::read(d.join("a.bvh")).unwrap(), a);
}

/// `mps` run as another build: `MPS_BUILD_ID` stands in for the compiled-in build id.
fn mps_as_build(dir: &std::path::Path, build: &str, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_mps"))
        .args(args)
        .env("MPS_BUILD_ID", build)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn another_build_id_invalidates_the_cache_and_run_says_why() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let walks = repo().join("fixtures/walks");
    let args = ["run", walks.to_str().unwrap(), "--route", "line:length=4", "-o", "a.bvh", "--cache", "c", "--json"];
    let first = json_of(&mps_as_build(d, "build-one", &args));
    assert_eq!(first["reused"], serde_json::json!([]));
    assert!(first["rebuilt"][0]["reason"].as_str().unwrap().contains("no cached library"), "{first}");
    let same = json_of(&mps_as_build(d, "build-one", &args));
    assert_eq!(same["reused"], serde_json::json!(["library", "graph", "plan"]));
    // Another build: same inputs and parameters, nothing reused, and each reason names
    // the other code.
    let other = mps_as_build(d, "build-two", &args[..args.len() - 1]);
    assert_eq!(other.status.code(), Some(0), "{}", stderr(&other));
    let err = stderr(&other);
    for kind in ["library", "graph", "plan"] {
        let line = err
            .lines()
            .find(|l| l.starts_with(&format!("mps run: built the {kind}: ")))
            .unwrap_or_else(|| panic!("{err}"));
        assert!(
            line.contains("made by other code (mps ") && line.contains("build-one") && line.contains("build-two"),
            "{line}"
        );
    }
    assert!(String::from_utf8_lossy(&other.stdout).contains("nothing reused"));
    let again = json_of(&mps_as_build(d, "build-two", &args));
    assert_eq!(again["reused"], serde_json::json!(["library", "graph", "plan"]));
    assert_ne!(again["library_fingerprint"], first["library_fingerprint"]);
    assert_eq!(files_in(&d.join("c")).len(), 6);
}

#[test]
fn two_runs_filling_one_cache_at_once_both_succeed() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().to_path_buf();
    let walks = repo().join("fixtures/walks");
    let runs: Vec<_> = (0..2)
        .map(|i| {
            let (d, w) = (d.clone(), walks.clone());
            std::thread::spawn(move || {
                let out = format!("m{i}.bvh");
                mps(&d, &["run", w.to_str().unwrap(), "--route", "line:length=5", "-o", &out, "--cache", "c", "-q"])
            })
        })
        .collect();
    for r in runs {
        let o = r.join().unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read(d.join("m0.bvh")).unwrap(), std::fs::read(d.join("m1.bvh")).unwrap());
    // The cache holds exactly the three artifacts, each complete.
    let names = files_in(&d.join("c"));
    assert_eq!(names.len(), 3, "{names:?}");
    let again = json_of(&mps(
        &d,
        &["run", walks.to_str().unwrap(), "--route", "line:length=5", "-o", "m2.bvh", "--cache", "c", "--json"],
    ));
    assert_eq!(again["reused"], serde_json::json!(["library", "graph", "plan"]));
}

/// A heel strike whose toe comes down low while still gliding (Bandai's `walk_elderly`:
/// 2.6 m/s for three frames) is held where the foot settles, not where it first dips:
/// held from the first low frame, every stance stood 12–30 cm off the source and its
/// release turned the knee 1.37× the clip's own largest step (docs/DECISIONS.md, "Foot
/// lock: anchored where the foot settles").
#[test]
fn a_gliding_heel_strike_is_held_where_the_foot_settles() {
    let Some(mocap) = mps_io::mocap_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let clip = mocap.join("bandai_namco_2/dataset-2_walk_elderly_001.bvh");
    let clip = clip.to_str().unwrap();
    json_of(&mps(d, &["extract", clip, "-o", "lib.mpslib", "--json"]));
    json_of(&mps(d, &["graph", "lib.mpslib", "-o", "g.mpsgraph", "--json"]));
    json_of(&mps(d, &["plan", "g.mpsgraph", "--route", "line:length=20", "-o", "p.mpsplan", "--json"]));
    json_of(&mps(d, &["assemble", "p.mpsplan", "--graph", "g.mpsgraph", "-o", "out.bvh", "--json"]));
    let out = json_of(&mps(d, &["eval", "out.bvh", "--json"]));
    let source = json_of(&mps(d, &["eval", clip, "--json"]));
    let (jump, own) = (out["max_joint_jump_rad"].as_f64().unwrap(), source["max_joint_jump_rad"].as_f64().unwrap());
    let (skate, own_skate) =
        (out["foot_skate_m_per_s"].as_f64().unwrap(), source["foot_skate_m_per_s"].as_f64().unwrap());
    eprintln!("largest joint jump {jump:.3} rad (source {own:.3}), skate {skate:.3} m/s (source {own_skate:.3})");
    assert!(jump <= 1.1 * own, "largest joint jump {jump} rad against the source's {own}");
    assert!(skate <= own_skate, "skate {skate} m/s against the source's {own_skate}");
}
