//! `mps inspect PLAN` lists the plan's steps (vertex, clip, frames, route position,
//! natural continuation, costs) and how the plan uses its clips, from the plan alone.

mod common;
use common::*;
use mps_model::formats::{graph::GraphFile, plan};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};

fn json_of(o: &std::process::Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

fn text_of(o: &std::process::Output) -> String {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn inspect_lists_each_step_and_the_clip_use_agrees_with_the_steps() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let walks = repo().join("fixtures/walks");
    json_of(&mps(d, &["extract", walks.to_str().unwrap(), "-o", "lib.mpslib", "--json"]));
    let lib = json_of(&mps(d, &["inspect", "lib.mpslib", "--json"]));
    let clip_frames: BTreeMap<String, u64> = lib["clip_summaries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["name"].as_str().unwrap().to_string(), c["frames"].as_u64().unwrap()))
        .collect();
    json_of(&mps(d, &["graph", "lib.mpslib", "-o", "g.mpsgraph", "--json"]));
    let route = "sine:amplitude=1,wavelength=8,length=16";
    let planned = json_of(&mps(d, &["plan", "g.mpsgraph", "--route", route, "-o", "p.mpsplan", "--json"]));
    let p = json_of(&mps(d, &["inspect", "p.mpsplan", "--json"]));
    assert_eq!(p["format_version"], plan::VERSION);

    let steps = p["steps"].as_array().unwrap_or_else(|| panic!("inspect lacks steps: {p}"));
    assert_eq!(steps.len() as u64, p["primitives"].as_u64().unwrap());
    assert!(steps.len() > 5, "{p}");
    let (_, graph) = GraphFile::load(&d.join("g.mpsgraph")).unwrap();
    let mut prev: Option<(&str, u64, f64)> = None;
    let (mut natural, mut switches, mut used) = (0, 0, BTreeSet::new());
    let (mut cost_t, mut cost_f) = (0.0, 0.0);
    for (i, s) in steps.iter().enumerate() {
        for key in ["vertex", "clip", "frames", "s_m", "natural", "cost_transition", "cost_fitness"] {
            assert!(s.get(key).is_some(), "step {i} lacks {key}: {s}");
        }
        let vertex = s["vertex"].as_u64().unwrap();
        assert_eq!(p["vertices"][i], vertex, "step {i}");
        let clip = s["clip"].as_str().unwrap();
        let frames = s["frames"].as_array().unwrap();
        assert_eq!(frames.len(), 2, "step {i}: {s}");
        let (start, end) = (frames[0].as_u64().unwrap(), frames[1].as_u64().unwrap());
        assert!(start < end && end <= clip_frames[clip], "step {i}: frames {start}..{end} of {clip}");
        // The same as the graph's vertex.
        let v = graph.vertices[vertex as usize];
        assert_eq!((graph.clips[v.clip as usize].name.as_str(), v.start as u64, v.end as u64), (clip, start, end));
        let s_m = s["s_m"].as_f64().unwrap();
        let is_natural = s["natural"].as_bool().unwrap();
        match prev {
            None => {
                assert!(!is_natural, "the first step is never natural");
                assert_eq!(s_m, 0.0);
            }
            Some((pclip, pend, ps)) => {
                assert!(s_m > ps, "step {i}: s_m {s_m} after {ps}");
                assert_eq!(is_natural, clip == pclip && start == pend, "step {i}: {s}");
                natural += is_natural as usize;
                switches += (clip != pclip) as usize;
            }
        }
        used.insert(clip.to_string());
        cost_t += s["cost_transition"].as_f64().unwrap();
        cost_f += s["cost_fitness"].as_f64().unwrap();
        prev = Some((clip, end, s_m));
    }
    assert!((cost_t - p["cost_transition"].as_f64().unwrap()).abs() < 1e-9);
    assert!((cost_f - p["cost_fitness"].as_f64().unwrap()).abs() < 1e-9);
    assert!(natural > 0, "no natural transition in {p}");

    // The summary numbers, in inspect and in `mps plan --json`.
    let share = natural as f64 / (steps.len() - 1) as f64;
    for j in [&p, &planned] {
        assert!((j["natural_share"].as_f64().unwrap() - share).abs() < 1e-12, "{j}");
        assert_eq!(j["clip_switches"], switches, "{j}");
        assert_eq!(j["clips_used"], used.len(), "{j}");
    }

    // The human forms: the share as a percentage, no per-step records.
    let human = text_of(&mps(d, &["inspect", "p.mpsplan"]));
    let pct = format!("{:.1}% ({natural} of {} transitions)", 100.0 * share, steps.len() - 1);
    let line = |key: &str| human.lines().find(|l| l.starts_with(key)).unwrap_or_else(|| panic!("{key}: {human}"));
    assert!(line("natural_share").ends_with(&pct), "{human}");
    assert!(line("clip_switches").ends_with(&format!(" {switches}")), "{human}");
    assert!(line("clips_used").ends_with(&format!(" {}", used.len())), "{human}");
    assert!(!human.lines().any(|l| l.starts_with("steps")), "{human}");
    let one = text_of(&mps(d, &["plan", "g.mpsgraph", "--route", route, "-o", "q.mpsplan"]));
    let pct = format!("natural {:.1}% ({natural}/{}), {switches} clip switch", 100.0 * share, steps.len() - 1);
    assert!(one.contains(&pct) && one.contains(&format!(", {} clip", used.len())), "{one}");
    assert_eq!(one.lines().count(), 1, "{one}");
}

#[test]
fn a_plan_of_the_previous_format_is_refused_with_advice() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let old = repo().join("fixtures/compat/v1/walk.mpsplan");
    std::fs::copy(&old, d.join("old.mpsplan")).unwrap();
    std::fs::copy(repo().join("fixtures/compat/walk.mpsgraph"), d.join("walk.mpsgraph")).unwrap();
    let advice =
        format!("old.mpsplan: is plan format v1, this build reads v{}: rebuild it with `mps plan`", plan::VERSION);
    assert_bad_input(&mps(d, &["inspect", "old.mpsplan"]), &advice);
    assert_bad_input(&mps(d, &["assemble", "old.mpsplan", "--graph", "walk.mpsgraph", "-o", "x.bvh"]), &advice);
    assert!(!d.join("x.bvh").exists());
}
