//! Concurrency and crashes: many readers of one graph, writers racing for one output,
//! and stages killed with SIGKILL while they write (the writer's temporary file exists),
//! which must leave under the final name either nothing, the previous good artifact or
//! the new complete one, never a torn file.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

fn ok(o: &std::process::Output) {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
}

fn walks() -> String {
    repo().join("fixtures/walks").to_string_lossy().into_owned()
}

/// Runs `n` copies of `mps` at once (one `args` per copy) and returns their outputs.
fn at_once(dir: &Path, runs: Vec<Vec<String>>) -> Vec<std::process::Output> {
    let threads: Vec<_> = runs
        .into_iter()
        .map(|args| {
            let dir = dir.to_path_buf();
            std::thread::spawn(move || mps(&dir, &args.iter().map(String::as_str).collect::<Vec<_>>()))
        })
        .collect();
    threads.into_iter().map(|t| t.join().unwrap()).collect()
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

#[test]
fn eight_plans_read_one_graph_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    ok(&mps(d, &["extract", &walks(), "-o", "l.mpslib", "-q"]));
    ok(&mps(d, &["graph", "l.mpslib", "-o", "g.mpsgraph", "-q"]));
    let routes =
        ["circle:radius=3", "line:length=6", "sine:amplitude=1,wavelength=8,length=10", "polyline:0,0;0,4;3,4"];
    // Eight plans, two per route, each to its own file; then eight to one shared file.
    let own: Vec<Vec<String>> = (0..8)
        .map(|i| strings(&["plan", "g.mpsgraph", "--route", routes[i % 4], "-o", &format!("p{i}.mpsplan"), "-q"]))
        .collect();
    at_once(d, own).iter().for_each(ok);
    for (i, route) in routes.iter().enumerate() {
        let a = std::fs::read(d.join(format!("p{i}.mpsplan"))).unwrap();
        assert_eq!(a, std::fs::read(d.join(format!("p{}.mpsplan", i + 4))).unwrap(), "route {route}");
    }
    let shared: Vec<Vec<String>> =
        (0..8).map(|_| strings(&["plan", "g.mpsgraph", "--route", routes[0], "-o", "same.mpsplan", "-q"])).collect();
    at_once(d, shared).iter().for_each(ok);
    assert_eq!(std::fs::read(d.join("same.mpsplan")).unwrap(), std::fs::read(d.join("p0.mpsplan")).unwrap());
    assert_no_temporaries(d);
}

#[test]
fn two_runs_writing_the_same_cache_and_outputs_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let run =
        strings(&["run", &walks(), "--route", "line:length=4", "-o", "m.bvh", "-o", "m.glb", "--cache", "c", "-q"]);
    at_once(d, vec![run.clone(), run.clone()]).iter().for_each(ok);
    let bvh = std::fs::read(d.join("m.bvh")).unwrap();
    let again = mps(d, &["run", &walks(), "--route", "line:length=4", "-o", "n.bvh", "--cache", "c", "--json"]);
    ok(&again);
    assert!(String::from_utf8_lossy(&again.stdout).contains(r#""reused":["library","graph","plan"]"#));
    assert_eq!(std::fs::read(d.join("n.bvh")).unwrap(), bvh);
    assert_eq!(files_in(&d.join("c")).len(), 3);
}

/// Starts `mps args` in `dir` and kills it (SIGKILL) `delay` after a temporary output
/// file appears in `watch` (or at `deadline`). Returns whether the kill came while the
/// process was still running with its temporary file present.
fn kill_while_writing(dir: &Path, watch: &Path, args: &[&str], delay: Duration, deadline: Duration) -> bool {
    let mut child: Child = Command::new(env!("CARGO_BIN_EXE_mps")).args(args).current_dir(dir).spawn().unwrap();
    let start = Instant::now();
    let mut writing = false;
    while start.elapsed() < deadline {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        let tmp_present = std::fs::read_dir(watch)
            .map(|r| r.flatten().any(|e| e.file_name().to_string_lossy().starts_with(".mps-tmp-")))
            .unwrap_or(false);
        if tmp_present {
            writing = true;
            std::thread::sleep(delay);
            break;
        }
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    // Killed by the signal (no exit code) means it had not finished.
    writing && status.code().is_none()
}

/// The names in `dir` that are not temporary files.
fn finished(dir: &Path) -> Vec<String> {
    files_in(dir).into_iter().filter(|f| !f.starts_with(".mps-tmp-")).collect()
}

#[test]
fn a_stage_killed_mid_write_leaves_the_old_or_the_new_artifact() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    ok(&mps(d, &["extract", &walks(), "-o", "l.mpslib", "-q"]));
    // The previous good graph (other flags, so other bytes) and the new one for reference.
    ok(&mps(d, &["graph", "l.mpslib", "-o", "g.mpsgraph", "--top-k", "5", "-q"]));
    ok(&mps(d, &["graph", "l.mpslib", "-o", "new.mpsgraph", "-q"]));
    let old = std::fs::read(d.join("g.mpsgraph")).unwrap();
    let new = std::fs::read(d.join("new.mpsgraph")).unwrap();
    assert_ne!(old, new);
    // Eight attempts, more (up to 32) until one kill has landed mid-write.
    let (mut hits, mut attempts) = (0, 0);
    for i in 0..32u64 {
        if i >= 8 && hits > 0 {
            break;
        }
        attempts += 1;
        std::fs::write(d.join("g.mpsgraph"), &old).unwrap();
        // Kill at once, or up to 2.1 ms later: while the bytes or the fsync are going out.
        let delay = Duration::from_micros(300 * (i % 8));
        if kill_while_writing(d, d, &["graph", "l.mpslib", "-o", "g.mpsgraph", "-q"], delay, Duration::from_secs(20)) {
            hits += 1;
        }
        let now = std::fs::read(d.join("g.mpsgraph")).unwrap();
        assert!(now == old || now == new, "a torn graph of {} bytes", now.len());
        mps_model::formats::graph::GraphFile::load(&d.join("g.mpsgraph")).unwrap();
    }
    eprintln!("{hits} of {attempts} kills landed while the temporary graph was being written");
    assert!(hits > 0, "no kill landed during the write; the test proved nothing");
    // A first write killed mid-way leaves no artifact at all.
    let mut first_hits = 0;
    for i in 0..4 {
        let name = format!("fresh{i}.mpslib");
        let delay = Duration::from_micros(500 * i);
        if kill_while_writing(d, d, &["extract", &walks(), "-o", &name, "-q"], delay, Duration::from_secs(20)) {
            first_hits += 1;
            assert!(!d.join(&name).exists(), "{name} exists after a kill mid-write");
        } else if d.join(&name).exists() {
            mps_model::formats::library::LibraryFile::load(&d.join(&name)).unwrap();
        }
    }
    eprintln!("{first_hits} of 4 first writes killed mid-write");
    // Whatever temporaries the killed writers left, the next write into the folder
    // removes them (their processes are gone).
    ok(&mps(d, &["plan", "g.mpsgraph", "--route", "line:length=2", "-o", "after.mpsplan", "-q"]));
    assert_no_temporaries(d);
}

#[test]
fn a_run_killed_while_filling_the_cache_is_finished_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cache: PathBuf = d.join("c");
    std::fs::create_dir(&cache).unwrap();
    let args = ["run", &walks(), "--route", "line:length=4", "-o", "m.bvh", "--cache", "c", "-q"];
    let killed = kill_while_writing(d, &cache, &args, Duration::ZERO, Duration::from_secs(20));
    eprintln!("killed mid-write: {killed}");
    for f in finished(&cache) {
        let p = cache.join(&f);
        let ok = match p.extension().and_then(|e| e.to_str()) {
            Some("mpslib") => mps_model::formats::library::LibraryFile::load(&p).is_ok(),
            Some("mpsgraph") => mps_model::formats::graph::GraphFile::load(&p).is_ok(),
            _ => mps_model::formats::plan::PlanFile::load(&p).is_ok(),
        };
        assert!(ok, "{f} is torn");
    }
    ok(&mps(d, &args));
    ok(&mps(d, &["run", &walks(), "--route", "line:length=4", "-o", "ref.bvh", "-q"]));
    assert_eq!(std::fs::read(d.join("m.bvh")).unwrap(), std::fs::read(d.join("ref.bvh")).unwrap());
    assert_eq!(finished(&cache).len(), 3, "{:?}", files_in(&cache));
}
