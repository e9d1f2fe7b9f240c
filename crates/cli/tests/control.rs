//! Style and speed end to end on the fixture walks: labels from file names or a labels
//! file, listed by `inspect`; `plan --style`/`--speed`, the summary's mean speed; `run`
//! passing them through into the plan's fingerprint and its cache key.

mod common;
use common::*;
use serde_json::Value;
use std::path::Path;

fn json(o: &std::process::Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn walks() -> Vec<String> {
    ["walk_normal", "walk_feminine", "walk_slow", "walk_brisk"]
        .iter()
        .map(|n| repo().join(format!("fixtures/walks/{n}.bvh")).to_string_lossy().into_owned())
        .collect()
}

fn extract(d: &Path, extra: &[&str]) {
    let w = walks();
    let mut args: Vec<&str> = vec!["extract"];
    args.extend(w.iter().map(String::as_str));
    args.extend(["-o", "l.mpslib", "-q"]);
    args.extend(extra);
    assert_eq!(mps(d, &args).status.code(), Some(0));
    assert_eq!(mps(d, &["graph", "l.mpslib", "-o", "g.mpsgraph", "-q"]).status.code(), Some(0));
}

#[test]
fn labels_come_from_file_names_or_a_labels_file_and_inspect_lists_them() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    extract(d, &[]);
    let lib = json(&mps(d, &["inspect", "l.mpslib", "--json"]));
    assert_eq!(lib["labels"], serde_json::json!({"brisk": 1, "feminine": 1, "normal": 1, "slow": 1, "walk": 4}));
    assert_eq!(lib["clip_summaries"][1]["labels"], serde_json::json!(["walk", "feminine"]));
    let g = json(&mps(d, &["inspect", "g.mpsgraph", "--json"]));
    assert_eq!(g["labels"], lib["labels"]);
    std::fs::write(d.join("labels.tsv"), "# clip\tlabels\nwalk_slow\tWalk,Tired\nwalk_brisk\twalk,hurried\n").unwrap();
    extract(d, &["--labels", "labels.tsv"]);
    let lib = json(&mps(d, &["inspect", "l.mpslib", "--json"]));
    assert_eq!(lib["clip_summaries"][2]["labels"], serde_json::json!(["walk", "tired"]));
    assert_eq!(lib["labels"]["hurried"], 1);
    assert!(lib["labels"].get("slow").is_none());
    // The style asked for picks the clip so labelled.
    let p = json(&mps(
        d,
        &["plan", "g.mpsgraph", "--route", "line:length=6", "--style", "tired", "-o", "p.mpsplan", "--json"],
    ));
    assert_eq!(p["clips_used"], 1);
    let ins = json(&mps(d, &["inspect", "p.mpsplan", "--json"]));
    let steps = ins["steps"].as_array().unwrap();
    assert!(steps.iter().all(|s| s["clip"] == "walk_slow"), "{steps:?}");
    assert_eq!(ins["params"]["style"], "tired");
}

#[test]
fn the_plan_reports_its_mean_speed_and_a_speed_out_of_range_exits_1_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    extract(d, &[]);
    let free = json(&mps(d, &["plan", "g.mpsgraph", "--route", "line:length=8", "-o", "p.mpsplan", "--json"]));
    let v = free["mean_speed_m_per_s"].as_f64().unwrap();
    assert!(v > 0.3 && v < 3.0, "{v}");
    let human = mps(d, &["plan", "g.mpsgraph", "--route", "line:length=8", "-o", "p.mpsplan"]);
    assert!(String::from_utf8_lossy(&human.stdout).contains(" m/s"), "{}", String::from_utf8_lossy(&human.stdout));
    let o = mps(d, &["plan", "g.mpsgraph", "--route", "line:length=8", "--speed", "20", "-o", "fast.mpsplan"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.starts_with(
            "error: g.mpsgraph: --speed: a mean speed of 20 m/s is outside what the graph's clips can do: "
        ),
        "{err}"
    );
    assert!(!d.join("fast.mpsplan").exists());
    // The slowest and the fastest clip's speeds are both reachable, and met within 10 %.
    let range = err.split("can do: ").nth(1).unwrap();
    let (lo, hi): (f64, f64) = {
        let mut it = range.split(" m/s").next().unwrap().split(" to ").map(|x| x.parse().unwrap());
        (it.next().unwrap(), it.next().unwrap())
    };
    for target in [lo, hi] {
        let t = format!("{target}");
        let p = json(&mps(
            d,
            &["plan", "g.mpsgraph", "--route", "line:length=8", "--speed", &t, "-o", "s.mpsplan", "--json"],
        ));
        let got = p["mean_speed_m_per_s"].as_f64().unwrap();
        assert!((got / target - 1.0).abs() < 0.1, "target {target}: {got}");
    }
}

#[test]
fn run_passes_style_and_speed_into_the_plan_fingerprint_and_cache_key() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let w = walks();
    let base: Vec<&str> = ["run"].into_iter().chain(w.iter().map(String::as_str)).collect();
    let run = |extra: &[&str]| {
        let mut args = base.clone();
        args.extend(["--route", "line:length=5", "-o", "m.bvh", "--cache", "c", "-q"]);
        args.extend(extra);
        let o = mps(d, &args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    };
    let plans = || {
        let mut v: Vec<String> = files_in(&d.join("c")).into_iter().filter(|f| f.starts_with("plan-")).collect();
        v.sort();
        v
    };
    run(&[]);
    assert_eq!(plans().len(), 1);
    run(&["--style", "feminine"]);
    assert_eq!(plans().len(), 2);
    run(&["--style", "feminine"]);
    assert_eq!(plans().len(), 2, "the same style reuses its plan");
    run(&["--speed", "1.0"]);
    assert_eq!(plans().len(), 3);
    let feminine = plans().into_iter().map(|p| d.join("c").join(p)).find(|p| {
        let ins = json(&mps(d, &["inspect", p.to_str().unwrap(), "--json"]));
        ins["params"]["style"] == "feminine"
    });
    let ins = json(&mps(d, &["inspect", feminine.unwrap().to_str().unwrap(), "--json"]));
    assert!(ins["steps"].as_array().unwrap().iter().all(|s| s["clip"] == "walk_feminine"));
    let o = mps(d, &[&base[..], &["--route", "line:length=5", "-o", "x.bvh", "--style", "sneak"]].concat());
    assert_bad_input(&o, "--style: no clip is labelled \"sneak\"");
    assert!(!d.join("x.bvh").exists());
}
