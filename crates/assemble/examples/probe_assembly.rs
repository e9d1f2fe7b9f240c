//! Looks inside an assembled motion (a debugging aid): the clips it uses, the frames where
//! a planted foot moves fast, and the largest joint jumps with where they come from.
//! `cargo run --release -p mps-assemble --example probe_assembly PLAN GRAPH [--no-sway] [--no-foot-lock] [M_PER_S]`
use mps_assemble::{assemble, Config};
use mps_model::formats::library::{CONTACT_LEFT, CONTACT_RIGHT};
use mps_model::formats::{graph::GraphFile, plan::PlanFile};
use mps_model::rotation::angle_between;
use std::collections::BTreeMap;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (_, plan) = PlanFile::load(a[1].as_ref()).expect("plan");
    let (gh, graph) = GraphFile::load(a[2].as_ref()).expect("graph");
    let flag = |f: &str| a.iter().any(|x| x == f);
    let limit: f64 = a[3..].iter().find_map(|s| s.parse().ok()).unwrap_or(1.0);
    let cfg = Config { sway: !flag("--no-sway"), foot_lock: !flag("--no-foot-lock"), ..Config::default() };
    let out = assemble(&graph, &gh.fingerprint, &plan, &cfg).expect("assemble");
    let clip = &out.clip;
    let mut used: BTreeMap<&str, usize> = BTreeMap::new();
    for s in &out.sources {
        *used.entry(graph.clips[s.clip].name.as_str()).or_default() += 1;
    }
    println!("frames {}; clips used: {used:?}", clip.frames());
    // `--csv FILE`: per frame, both contact points (x, y, z), with and without the lock.
    if let Some(path) = a.iter().position(|x| x == "--csv").and_then(|i| a.get(i + 1)) {
        let other = Config { foot_lock: !cfg.foot_lock, ..cfg.clone() };
        let alt = assemble(&graph, &gh.fingerprint, &plan, &other).expect("assemble").clip;
        let feet = graph.body.feet.expect("feet");
        let mut csv = String::from("frame,junction,contacts,lx,ly,lz,rx,ry,rz,alx,aly,alz,arx,ary,arz\n");
        for f in 0..clip.frames() {
            let (p, q) = (clip.world_points(f), alt.world_points(f));
            let j = f > 0 && out.sources[f].step != out.sources[f - 1].step;
            csv += &format!("{f},{},{}", j as u8, out.contacts[f]);
            for w in [&p, &q] {
                for &k in &feet {
                    let v = w[k as usize];
                    csv += &format!(",{:.4},{:.4},{:.4}", v.x, v.y, v.z);
                }
            }
            csv += "\n";
        }
        std::fs::write(path, csv).expect("write csv");
    }
    let junction = |f: usize| {
        let near = (f.saturating_sub(6)..(f + 6).min(out.sources.len()))
            .filter(|&i| i > 0 && out.sources[i].step != out.sources[i - 1].step)
            .map(|i| i as isize - f as isize)
            .min_by_key(|d| d.abs());
        near.map_or("-".to_string(), |d| format!("{d:+}"))
    };
    let Some(feet) = graph.body.feet else { return };
    let fps = graph.body.fps;
    for (side, j, bit) in [("L", feet[0] as usize, CONTACT_LEFT), ("R", feet[1] as usize, CONTACT_RIGHT)] {
        let pts: Vec<_> = (0..clip.frames()).map(|f| clip.world_points(f)[j]).collect();
        let mut hs: Vec<f64> = pts.iter().map(|p| p.y).collect();
        hs.sort_by(f64::total_cmp);
        let level = hs[hs.len() / 20] + 0.02;
        let (mut n, mut sum) = (0, 0.0);
        // Contact steps inside a primitive that follows itself (a self-loop in the plan).
        let (mut n_loop, mut sum_loop) = (0, 0.0);
        let looped = |f: usize| {
            let k = out.sources[f].step;
            k > 0 && plan.steps[k].vertex == plan.steps[k - 1].vertex
        };
        for f in 1..pts.len() {
            let d = pts[f] - pts[f - 1];
            let v = d.x.hypot(d.z) * fps;
            let low = pts[f].y < level && pts[f - 1].y < level;
            if low {
                n += 1;
                sum += v;
                if looped(f) {
                    n_loop += 1;
                    sum_loop += v;
                }
            }
            if low && v > limit {
                let s = out.sources[f];
                println!(
                    "{side} f{f:4}: {v:5.2} m/s contact bit {} src {}:{} step {} junction {}",
                    out.contacts[f] & bit != 0,
                    graph.clips[s.clip].name,
                    s.frame,
                    s.step,
                    junction(f)
                );
            }
        }
        println!(
            "{side}: {n} contact steps, mean {:.3} m/s; {n_loop} of them in self-loops, mean {:.3} m/s; the rest {:.3} m/s",
            sum / n.max(1) as f64,
            sum_loop / n_loop.max(1) as f64,
            (sum - sum_loop) / (n - n_loop).max(1) as f64
        );
    }
    let mut jumps = Vec::new();
    for f in 1..clip.frames() {
        for (jn, (qa, qb)) in clip.rotations(f - 1).iter().zip(clip.rotations(f)).enumerate() {
            jumps.push((angle_between(*qa, *qb), f, jn));
        }
    }
    jumps.sort_by(|x, y| y.0.total_cmp(&x.0));
    // `--joint NAME`: that joint's per-frame change around its largest jump, with the
    // other setting of the foot lock beside it.
    if let Some(name) = a.iter().position(|x| x == "--joint").and_then(|i| a.get(i + 1)) {
        let other = Config { foot_lock: !cfg.foot_lock, ..cfg.clone() };
        let alt = assemble(&graph, &gh.fingerprint, &plan, &other).expect("assemble").clip;
        let jn = clip.skeleton.joints().iter().position(|j| &j.name == name).expect("joint");
        let at = jumps.iter().find(|j| j.2 == jn).map_or(1, |j| j.1);
        for f in at.saturating_sub(6).max(1)..(at + 6).min(clip.frames()) {
            let d = |c: &mps_model::Clip| angle_between(c.rotations(f - 1)[jn], c.rotations(f)[jn]);
            let (fl, c) = (clip.world_points(f)[feet[0] as usize], out.contacts[f]);
            println!("{name} f{f}: {:.3} rad (other {:.3}) contacts {c:02b} left toe y {:.3}", d(clip), d(&alt), fl.y);
        }
    }
    for (rad, f, jn) in jumps.iter().take(12) {
        let s = out.sources[*f];
        println!(
            "jump {rad:.3} rad {} f{f} src {}:{} junction {}",
            clip.skeleton.joints()[*jn].name,
            graph.clips[s.clip].name,
            s.frame,
            junction(*f)
        );
    }
}
