//! Many routes in one process (issue 18): `mps plan --routes FILE -o DIR` writes the same
//! bytes as one `mps plan --route` per route, shards split the file between processes,
//! a route without a plan does not stop the others, bad routes files are refused before
//! anything is written, and `mps assemble --out-dir` assembles many plans.

mod common;
use common::*;
use std::path::Path;

/// Names and routes of the routes file `write_routes` writes (the JSON route as the
/// path a process started in the test folder would give).
const ROUTES: [(&str, &str); 6] = [
    ("straight", "line:length=5"),
    ("ring", "circle:radius=2"),
    ("ring.cw", "circle:radius=2,direction=cw"),
    ("wave_1", "sine:amplitude=0.5,wavelength=6,length=8"),
    ("ell-2", "polyline:0,0;0,3;3,3"),
    ("bend", "routes/bend.json"),
];

/// `routes/list.txt` with comments and blank lines, its JSON route beside it.
fn write_routes(dir: &Path) {
    std::fs::create_dir_all(dir.join("routes")).unwrap();
    std::fs::write(dir.join("routes/bend.json"), r#"{"points": [[0, 0], [0, 3], [2, 5]]}"#).unwrap();
    let mut text = String::from("# name route\n\n");
    for (name, route) in ROUTES {
        let route = route.strip_prefix("routes/").unwrap_or(route);
        text.push_str(&format!("{name}   {route}  # {name}\n"));
    }
    std::fs::write(dir.join("routes/list.txt"), text).unwrap();
}

fn read(p: impl AsRef<Path>) -> Vec<u8> {
    std::fs::read(p.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", p.as_ref().display()))
}

#[test]
fn a_batch_writes_the_bytes_of_one_process_per_route_and_shards_split_it() {
    let tmp = small_graph_dir();
    let d = tmp.path();
    write_routes(d);
    let o = mps(d, &["plan", "g.mpsgraph", "--routes", "routes/list.txt", "-o", "batch", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["planned"], 6);
    let mut names: Vec<String> = ROUTES.iter().map(|(n, _)| format!("{n}.mpsplan")).collect();
    names.sort();
    assert_eq!(files_in(&d.join("batch")), names);
    for (name, route) in ROUTES {
        let o = mps(d, &["plan", "g.mpsgraph", "--route", route, "-o", "one.mpsplan", "-q"]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        assert!(read(d.join("one.mpsplan")) == read(d.join(format!("batch/{name}.mpsplan"))), "{name} differs");
    }
    // Three shards into one folder, one at a time on one thread each: the same files.
    for k in 0..3 {
        let shard = format!("{k}/3");
        let o = mps(
            d,
            &[
                "plan",
                "g.mpsgraph",
                "--routes",
                "routes/list.txt",
                "-o",
                "shards",
                "--shard",
                &shard,
                "--jobs",
                "1",
                "--json",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(s["routes"], 2, "shard {shard}");
        // Route lines k and k + 3 (comments and blank lines do not count).
        let wanted: Vec<&str> = vec![ROUTES[k].0, ROUTES[k + 3].0];
        let got: Vec<&str> = s["plans"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
        assert_eq!(got, wanted);
    }
    assert_eq!(files_in(&d.join("shards")), names);
    for n in &names {
        assert!(read(d.join("shards").join(n)) == read(d.join("batch").join(n)), "{n}: shard differs");
    }
}

#[test]
fn a_route_without_a_plan_does_not_stop_the_others() {
    let tmp = small_graph_dir();
    let d = tmp.path();
    std::fs::write(d.join("r.txt"), "short line:length=1\nfar line:length=60\nnear line:length=2\n").unwrap();
    // The exact search, whose expansions on these lines the budget was set against.
    let o = mps(
        d,
        &["plan", "g.mpsgraph", "--routes", "r.txt", "-o", "out", "--max-expansions", "400", "--search", "optimal"],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: r.txt: 1 of 3 routes found no plan: far (line 2)"), "{err}");
    assert_eq!(files_in(&d.join("out")), ["near.mpsplan", "short.mpsplan"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("no plan for far (line 2, line:length=60)"), "{out}");
}

#[test]
fn every_bad_routes_file_is_refused_naming_its_line_and_nothing_is_written() {
    let tmp = small_graph_dir();
    let d = tmp.path();
    let before = files_in(d);
    let files = fixtures_with_ext(&repo().join("fixtures/bad/routes"), &["txt"]);
    assert!(files.len() >= 10, "only {} routes files", files.len());
    let whole_file = ["empty.txt", "comments_only.txt"];
    for f in &files {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let o = mps(d, &["plan", "g.mpsgraph", "--routes", f.to_str().unwrap(), "-o", "out"]);
        assert_bad_input(&o, &name);
        let err = stderr(&o);
        if whole_file.contains(&name.as_str()) {
            assert!(err.contains("no routes"), "{name}: {err}");
        } else {
            assert!(names_a_line(&err, &name), "{name}: no line number in {err}");
        }
        assert_eq!(files_in(d), before, "{name} left output");
    }
    let expect = [
        ("duplicate_names.txt", "duplicate_names.txt:4: duplicate route name \"ring\" (first on line 2)"),
        ("bad_name_slash.txt", "bad_name_slash.txt:2: bad route name \"no/slash\""),
        ("bad_route_spec.txt", "bad_route_spec.txt:4: route \"small\": circle route needs radius > 0"),
        ("missing_json.txt", "does_not_exist.json: cannot read it"),
        ("bad_json_file.txt", "not_json.json: not a route file"),
        ("name_without_route.txt", "name_without_route.txt:1: route \"lonely\" has no route"),
        ("unknown_shape.txt", "unknown route shape \"squiggle\""),
    ];
    for (file, needle) in expect {
        let f = repo().join("fixtures/bad/routes").join(file);
        assert_bad_input(&mps(d, &["plan", "g.mpsgraph", "--routes", f.to_str().unwrap(), "-o", "out"]), needle);
    }
    // A missing routes file, a file as the output folder, the flags' rules.
    assert_bad_input(&mps(d, &["plan", "g.mpsgraph", "--routes", "nope.txt", "-o", "out"]), "nope.txt: cannot read it");
    std::fs::write(d.join("r.txt"), "a line:length=2\n").unwrap();
    assert_bad_input(&mps(d, &["plan", "g.mpsgraph", "--routes", "r.txt", "-o", "l.mpslib"]), "l.mpslib: not a folder");
    for args in [
        &["plan", "g.mpsgraph", "--routes", "r.txt", "--route", "line:length=2", "-o", "out"][..],
        &["plan", "g.mpsgraph", "-o", "out"],
        &["plan", "g.mpsgraph", "--route", "line:length=2", "--shard", "0/2", "-o", "p.mpsplan"],
        &["plan", "g.mpsgraph", "--routes", "r.txt", "--shard", "2/2", "-o", "out"],
        &["plan", "g.mpsgraph", "--routes", "r.txt", "--shard", "0/0", "-o", "out"],
        &["plan", "g.mpsgraph", "--routes", "r.txt", "--jobs", "0", "-o", "out"],
    ] {
        let o = mps(d, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    assert_eq!(files_in(d), [before.clone(), vec!["r.txt".to_string()]].concat());
}

#[test]
fn assemble_out_dir_writes_every_plan_in_every_format() {
    let tmp = small_graph_dir();
    let d = tmp.path();
    std::fs::write(d.join("r.txt"), "a line:length=3\nb circle:radius=2\n").unwrap();
    assert_eq!(mps(d, &["plan", "g.mpsgraph", "--routes", "r.txt", "-o", "plans", "-q"]).status.code(), Some(0));
    let o = mps(
        d,
        &[
            "assemble",
            "plans/a.mpsplan",
            "plans/b.mpsplan",
            "--graph",
            "g.mpsgraph",
            "--out-dir",
            "m",
            "--format",
            "bvh,glb,svg",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(files_in(&d.join("m")), ["a.bvh", "a.glb", "a.svg", "b.bvh", "b.glb", "b.svg"]);
    // The same bytes as one plan at a time with -o.
    let o = mps(d, &["assemble", "plans/b.mpsplan", "--graph", "g.mpsgraph", "-o", "b.bvh", "-o", "b.svg"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(read(d.join("b.bvh")) == read(d.join("m/b.bvh")) && read(d.join("b.svg")) == read(d.join("m/b.svg")));
    // Refusals, with nothing written.
    let plans = ["assemble", "plans/a.mpsplan", "plans/b.mpsplan", "--graph", "g.mpsgraph"];
    assert_bad_input(&mps(d, &[&plans[..], &["-o", "x.bvh"]].concat()), "several plans: give --out-dir");
    assert_bad_input(
        &mps(d, &[&plans[..], &["--out-dir", "n", "--format", "bvh,mp4"]].concat()),
        "--format mp4: unknown output format",
    );
    std::fs::create_dir(d.join("again")).unwrap();
    std::fs::copy(d.join("plans/a.mpsplan"), d.join("again/a.mpsplan")).unwrap();
    let o = mps(
        d,
        &[
            "assemble",
            "plans/a.mpsplan",
            "again/a.mpsplan",
            "--graph",
            "g.mpsgraph",
            "--out-dir",
            "n",
            "--format",
            "bvh",
        ],
    );
    assert_bad_input(&o, "would overwrite those of plans/a.mpsplan");
    assert!(!d.join("n").exists() && !d.join("x.bvh").exists());
    let o = mps(d, &["assemble", "plans/a.mpsplan", "--graph", "g.mpsgraph", "--out-dir", "n"]);
    assert_eq!(o.status.code(), Some(2), "--out-dir without --format: {}", stderr(&o));
}
