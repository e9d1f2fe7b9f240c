//! `mps-bench`: the whole-stage benchmarks of `make bench` (docs/BENCHMARKS.md).
//!
//! Runs the release `mps` on the real clips, on synthetic libraries of the given sizes
//! (made beforehand by `make bench-data`) and on tiled real-clip libraries of the given
//! copy counts (`--tiled`, made by `make bench-tiled`), collects the kernel figures criterion left
//! behind, and prints one markdown report; writes it, with a JSON twin, to
//! `bench/<date>-<time>-<commit>.{md,json}`, and with `--readme` into the README's
//! "Benchmarks" section.
//!
//! ```text
//! mps-bench [--mps PATH] [--data DIR] [--sizes 1000,10000] [--tiled 20,165] [--runs 3] [--plan-timeout 20]
//!           [--record DIR] [--criterion DIR] [--readme README.md] [--work DIR]
//! ```

mod child;
mod kernels;
mod report;
mod routes;
mod stages;

use report::{Machine, Report};
use routes::ROUTES;
use stages::{Graph, Setup, Status};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The default bounded search first (the synthesis figures are the default's), then the
/// exact A* and the paper's.
const SEARCHES: [&str; 3] = ["bounded", "optimal", "paper"];
/// The short route planned and assembled on the paper graph and on the largest tiled
/// graph (issue 16: a graph built once serves plans at any size).
pub const SHORT_ROUTE: (&str, &str) = ("line 5 m", "line:length=5");
/// The paper-analogue library (`make demo-real`, docs/RESULTS.md).
const PAPER_CLIPS: [&str; 2] =
    ["bandai_namco_1/dataset-1_walk_normal_001.bvh", "bandai_namco_1/dataset-1_walk_feminine_001.bvh"];

struct Args {
    mps: PathBuf,
    data: PathBuf,
    sizes: Vec<u64>,
    tiled: Vec<u64>,
    runs: usize,
    plan_timeout_s: f64,
    record: PathBuf,
    criterion: PathBuf,
    readme: Option<PathBuf>,
    work: PathBuf,
}

/// A list of numbers separated by commas or spaces.
fn numbers(flag: &str, list: &str) -> Result<Vec<u64>, String> {
    list.split([',', ' '])
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().map_err(|_| format!("{flag}: not a number: {s}")))
        .collect()
}

fn parse_args() -> Result<Args, String> {
    let target = PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()));
    let mut a = Args {
        mps: target.join("release/mps"),
        data: PathBuf::from("bench/cache"),
        sizes: vec![1000, 10_000],
        tiled: Vec::new(),
        runs: 3,
        plan_timeout_s: 20.0,
        record: PathBuf::from("bench"),
        criterion: target.join("criterion"),
        readme: None,
        work: PathBuf::from("bench/cache/run"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--mps" => a.mps = value()?.into(),
            "--data" => a.data = value()?.into(),
            "--sizes" => a.sizes = numbers(&flag, &value()?)?,
            "--tiled" => a.tiled = numbers(&flag, &value()?)?,
            "--runs" => a.runs = value()?.parse().map_err(|_| "--runs: not a number")?,
            "--plan-timeout" => a.plan_timeout_s = value()?.parse().map_err(|_| "--plan-timeout: not a number")?,
            "--record" => a.record = value()?.into(),
            "--criterion" => a.criterion = value()?.into(),
            "--readme" => a.readme = Some(value()?.into()),
            "--work" => a.work = value()?.into(),
            "-h" | "--help" => {
                println!(
                    "{}",
                    include_str!("main.rs")
                        .lines()
                        .take_while(|l| l.starts_with("//!"))
                        .map(|l| l.trim_start_matches("//! ").trim_start_matches("//!"))
                        .collect::<Vec<_>>()
                        .join("\n")
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument {other} (see --help)")),
        }
    }
    Ok(a)
}

fn main() {
    let args = parse_args().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    if !args.mps.is_file() {
        eprintln!("error: {}: no mps binary (cargo build --release -p mps-cli)", args.mps.display());
        std::process::exit(2);
    }
    let Some(mocap) = mps_io::mocap_dir() else {
        eprintln!("error: no mocap folder (../shared/mocap beside the repository, or MPS_MOCAP_DIR)");
        std::process::exit(2)
    };
    let mut libraries: Vec<(String, PathBuf)> =
        args.sizes.iter().map(|&n| (format!("synthetic-{n}"), args.data.join(format!("synthetic-{n}")))).collect();
    libraries.extend(args.tiled.iter().map(|&c| (format!("tiled-{c}"), args.data.join(format!("tiled-{c}")))));
    for (case, dir) in &libraries {
        if !dir.join("clips").is_dir() {
            eprintln!("error: {}: no library {case} (make bench-data, make bench-tiled)", dir.display());
            std::process::exit(2);
        }
    }
    std::fs::create_dir_all(&args.work).unwrap_or_else(|e| panic!("{}: {e}", args.work.display()));
    let setup = Setup {
        mps: args.mps.clone(),
        mocap: mocap.clone(),
        work: args.work.clone(),
        runs: args.runs.max(1),
        plan_limit: Duration::from_secs_f64(args.plan_timeout_s),
        stage_limit: Duration::from_secs(3600),
    };
    let report = measure(&setup, &args, &libraries);
    let md = report.markdown();
    println!("{md}");
    record(&args, &report, &md);
}

fn say(what: &str) {
    eprintln!("mps-bench: {what}");
}

fn measure(s: &Setup, args: &Args, libraries: &[(String, PathBuf)]) -> Report {
    let machine = Machine::this();
    let commit = commit();
    let date_utc = report::command_line("date", &["-u", "+%Y-%m-%d %H:%M UTC"]);
    say("BVH parse");
    let parse = stages::parse(&s.mocap, 15);
    let paper_clips: Vec<String> = PAPER_CLIPS.iter().map(|c| s.mocap.join(c).display().to_string()).collect();
    let paper_lib = s.scratch("paper.mpslib");
    let bandai: Vec<String> =
        ["bandai_namco_1", "bandai_namco_2"].iter().map(|d| s.mocap.join(d).display().to_string()).collect();
    say("extract");
    let mut extract = vec![
        stages::extract(s, "paper clips", &paper_clips, &paper_lib),
        stages::extract(s, "all Bandai Namco clips", &bandai, &s.scratch("bandai.mpslib")),
    ];
    let mut graph = Vec::new();
    say("graph paper");
    graph.push(stages::graph(s, "paper", &paper_lib, &s.scratch("paper.mpsgraph")));
    for (case, dir) in libraries {
        let lib = s.scratch(&format!("{case}.mpslib"));
        say(&format!("extract {case}"));
        extract.push(stages::extract(s, case, &[dir.join("clips").display().to_string()], &lib));
        say(&format!("graph {case}"));
        graph.push(stages::graph(s, case, &lib, &s.scratch(&format!("{case}.mpsgraph"))));
    }
    let growth: Vec<(String, report::Growth)> = [("synthetic", "walkgen's synthetic"), ("tiled", "tiled real-clip")]
        .iter()
        .filter_map(|(prefix, label)| {
            let builds: Vec<&Graph> = graph.iter().filter(|g| g.case.starts_with(prefix)).collect();
            report::growth(&builds).map(|g| (label.to_string(), g))
        })
        .collect();
    let (mut plan, mut assemble) = (Vec::new(), Vec::new());
    let more = routes::scale_routes(&s.work).unwrap_or_else(|e| panic!("{}: {e}", s.work.display()));
    let all: Vec<(&str, &str)> =
        ROUTES.iter().copied().chain(more.iter().map(|(n, r)| (n.as_str(), r.as_str()))).collect();
    for g in &graph {
        for &route in &all {
            for search in SEARCHES {
                say(&format!("plan {} {} {search}", g.case, route.0));
                let p = stages::plan(s, g, route, search);
                if p.status == Status::Ok {
                    say(&format!("assemble {} {} {search}", g.case, route.0));
                    assemble.push(stages::assemble(s, g, &p));
                }
                plan.push(p);
            }
        }
    }
    // A short plan and its assembly on the paper graph and on the largest tiled graph:
    // what a plan costs on a big graph beyond its search (loading, peak memory).
    let largest = graph.iter().filter(|g| g.case.starts_with("tiled")).max_by_key(|g| g.vertices);
    for g in std::iter::once(&graph[0]).chain(largest) {
        say(&format!("plan {} {} astar", g.case, SHORT_ROUTE.0));
        let p = stages::plan(s, g, SHORT_ROUTE, "astar");
        if p.status == Status::Ok {
            assemble.push(stages::assemble(s, g, &p));
        }
        plan.push(p);
    }
    let synthesis = synthesis(s, &graph[0], &plan, &assemble, &paper_clips);
    let mut machine = machine;
    machine.load_end = report::load_average();
    Report {
        date_utc,
        commit,
        machine,
        runs: s.runs,
        plan_limit_s: args.plan_timeout_s,
        parse,
        extract,
        graph,
        growth,
        plan,
        assemble,
        synthesis,
        kernels: kernels::read(&args.criterion),
    }
}

/// Synthesis speed on the paper library: per route (plan + assemble, the graph built
/// once), summed over all routes, and from the clips with `mps run`.
fn synthesis(
    s: &Setup,
    paper: &Graph,
    plans: &[stages::Plan],
    assembled: &[stages::Assemble],
    clips: &[String],
) -> Vec<stages::Synthesis> {
    let mut out = Vec::new();
    for search in SEARCHES {
        let (mut motion, mut compute, mut cpu) = (0.0, 0.0, 0.0);
        // The four routes of issue #8 only, as the figure always was.
        let four = |p: &&stages::Plan| ROUTES.iter().any(|r| r.0 == p.route);
        for p in
            plans.iter().filter(|p| p.graph == paper.case && p.search == search && p.status == Status::Ok).filter(four)
        {
            if let Some(a) = assembled.iter().find(|a| a.graph == p.graph && a.route == p.route && a.search == search) {
                motion += a.duration_s;
                compute += p.wall_s + a.wall_s;
                cpu += p.cpu_s + a.cpu_s;
            }
        }
        out.extend(synthesis_row("paper graph, `mps plan` + `mps assemble`", search, motion, compute, cpu));
    }
    for search in SEARCHES {
        let (mut motion, mut compute, mut cpu) = (0.0, 0.0, 0.0);
        for route in ROUTES {
            say(&format!("run from clips {} {search}", route.0));
            if let Some(r) = stages::run_from_clips(s, clips, paper.fps, route, search) {
                motion += r.motion_s;
                compute += r.compute_s;
                cpu += r.cpu_s;
            }
        }
        out.extend(synthesis_row("paper clips, `mps run` (all stages, no cache)", search, motion, compute, cpu));
    }
    out
}

/// One synthesis-speed row over all routes, if anything was measured.
fn synthesis_row(case: &str, search: &str, motion: f64, compute: f64, cpu: f64) -> Option<stages::Synthesis> {
    (compute > 0.0).then(|| stages::Synthesis {
        case: case.into(),
        route: "all 4 routes".into(),
        search: search.into(),
        motion_s: motion,
        compute_s: compute,
        cpu_s: cpu,
        times_real_time: motion / compute,
        times_real_time_cpu: motion / cpu,
    })
}

/// The commit the run measured, `-dirty` if tracked files were changed.
fn commit() -> String {
    let id = report::command_line("git", &["rev-parse", "--short=7", "HEAD"]);
    let dirty = !report::command_line("git", &["status", "--porcelain", "--untracked-files=no"]).is_empty();
    if id.is_empty() {
        "unknown".into()
    } else if dirty {
        format!("{id}-dirty")
    } else {
        id
    }
}

/// Writes the report under `record` and, if asked, into the README.
fn record(args: &Args, report: &Report, md: &str) {
    let stamp = report::command_line("date", &["-u", "+%Y-%m-%d-%H%M"]);
    let base = args.record.join(format!("{stamp}-{}", report.commit));
    let write = |path: &Path, text: &str| {
        std::fs::create_dir_all(&args.record).and_then(|_| std::fs::write(path, text)).unwrap_or_else(|e| {
            eprintln!("error: {}: cannot write: {e}", path.display());
            std::process::exit(2)
        });
        say(&format!("wrote {}", path.display()));
    };
    write(&base.with_extension("md"), &format!("# Benchmarks {}\n\n{md}", report.date_utc));
    let json = serde_json::to_string_pretty(report).expect("report serialises");
    write(&base.with_extension("json"), &format!("{json}\n"));
    if let Some(readme) = &args.readme {
        let text = std::fs::read_to_string(readme).unwrap_or_default();
        let body = format!(
            "`make bench` (docs/BENCHMARKS.md explains what is measured and how); every run is kept under `bench/`.\n\n{md}"
        );
        write(readme, &report::replace_section(&text, &body));
    }
}
