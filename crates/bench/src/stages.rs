//! The whole-stage measurements: each runs the release `mps` binary as a child process
//! (as `make` and build systems do) and records what it cost, or parses BVH in process.

use crate::child::{self, Ended, Measured};
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Where and how to run.
pub struct Setup {
    /// The release `mps` binary.
    pub mps: PathBuf,
    /// The shared mocap folder.
    pub mocap: PathBuf,
    /// Scratch folder for the artifacts the runs write.
    pub work: PathBuf,
    /// Runs per quick measurement (the median is reported).
    pub runs: usize,
    /// Wall-clock limit of one `mps plan` run.
    pub plan_limit: Duration,
    /// Wall-clock limit of any other child.
    pub stage_limit: Duration,
}

impl Setup {
    /// Runs `mps ARGS... --json` once under `limit`.
    pub fn mps(&self, args: &[&str], limit: Duration) -> Measured {
        let mut cmd = Command::new(&self.mps);
        cmd.args(args).arg("--json");
        child::run(&mut cmd, limit, &self.work).unwrap_or_else(|e| panic!("cannot run {}: {e}", self.mps.display()))
    }

    /// Runs it `runs` times (once if the first run takes longer than `once_over_s`) and
    /// returns the run with the median wall time and the largest peak memory seen.
    pub fn mps_median(&self, args: &[&str], once_over_s: f64) -> (Measured, u64) {
        let first = self.mps(args, self.stage_limit);
        if !first.ok() || first.wall_s > once_over_s {
            let peak = first.peak_rss_bytes;
            return (first, peak);
        }
        let mut all = vec![first];
        while all.len() < self.runs {
            all.push(self.mps(args, self.stage_limit));
        }
        let peak = all.iter().map(|m| m.peak_rss_bytes).max().unwrap_or(0);
        all.sort_by(|a, b| a.wall_s.total_cmp(&b.wall_s));
        (all.swap_remove(all.len() / 2), peak)
    }

    /// A path in the scratch folder; `name` may hold spaces and slashes (route labels),
    /// which become dashes.
    pub fn scratch(&self, name: &str) -> String {
        let safe: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' { c } else { '-' }).collect();
        self.work.join(safe).display().to_string()
    }
}

/// Fails loudly: a stage that does not run on the bench inputs is a bug to see.
pub fn expect_ok(m: &Measured, what: &str) {
    assert!(m.ok(), "{what}: {:?}: {}", m.ended, m.error_line());
}

fn num(v: &Value, key: &str) -> f64 {
    v.get(key).and_then(Value::as_f64).unwrap_or(f64::NAN)
}

/// BVH parse throughput over every BVH file of a folder, parsed from memory in process.
#[derive(Debug, Clone, Serialize)]
pub struct Parse {
    pub files: usize,
    pub bytes: usize,
    pub frames: usize,
    pub rounds: usize,
    pub median_s: f64,
    pub mb_per_s: f64,
    pub frames_per_s: f64,
    /// The median round's CPU time (this thread's), and the throughput by it: on a
    /// machine shared with other work it shows what the parser does when it has a core.
    pub median_cpu_s: f64,
    pub mb_per_cpu_s: f64,
}

/// This thread's user + system CPU seconds so far (Linux `RUSAGE_THREAD`).
fn thread_cpu_s() -> f64 {
    // SAFETY: rusage is plain old data; getrusage fills it.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: a valid pointer to a local.
    unsafe { libc::getrusage(libc::RUSAGE_THREAD, &mut u) };
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    secs(u.ru_utime) + secs(u.ru_stime)
}

/// Parses every BVH file under `dir` `rounds` times; the median round counts.
pub fn parse(dir: &Path, rounds: usize) -> Parse {
    let files: Vec<(PathBuf, Vec<u8>)> = mps_io::bvh_files_in(dir)
        .into_iter()
        .map(|p| {
            let b = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p, b)
        })
        .collect();
    let bytes = files.iter().map(|(_, b)| b.len()).sum();
    let mut frames = 0;
    let mut times = Vec::with_capacity(rounds);
    for _ in 0..rounds.max(1) {
        let (t, cpu) = (Instant::now(), thread_cpu_s());
        frames = 0;
        for (p, b) in &files {
            frames += mps_io::bvh::parse_bvh(p, b).unwrap_or_else(|e| panic!("{e}")).frames();
        }
        times.push((t.elapsed().as_secs_f64(), thread_cpu_s() - cpu));
    }
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (median_s, median_cpu_s) = times[times.len() / 2];
    Parse {
        files: files.len(),
        bytes,
        frames,
        rounds: times.len(),
        median_s,
        mb_per_s: bytes as f64 / 1e6 / median_s,
        frames_per_s: frames as f64 / median_s,
        median_cpu_s,
        mb_per_cpu_s: bytes as f64 / 1e6 / median_cpu_s,
    }
}

/// One `mps extract` measurement.
#[derive(Debug, Clone, Serialize)]
pub struct Extract {
    pub case: String,
    pub clips: u64,
    pub frames: u64,
    pub primitives: u64,
    pub runs: usize,
    pub wall_s: f64,
    pub ms_per_1k_frames: f64,
    pub peak_rss_bytes: u64,
}

/// Extracts `inputs` into `output`.
pub fn extract(s: &Setup, case: &str, inputs: &[String], output: &str) -> Extract {
    let mut args: Vec<&str> = vec!["extract"];
    args.extend(inputs.iter().map(String::as_str));
    args.extend(["-o", output]);
    let (m, peak) = s.mps_median(&args, 20.0);
    expect_ok(&m, &format!("mps extract ({case})"));
    let j = m.json().unwrap_or_default();
    let frames = num(&j, "frames") as u64;
    Extract {
        case: case.into(),
        clips: num(&j, "clips") as u64,
        frames,
        primitives: num(&j, "primitives") as u64,
        runs: if m.wall_s > 20.0 { 1 } else { s.runs },
        wall_s: m.wall_s,
        ms_per_1k_frames: m.wall_s * 1e3 / (frames as f64 / 1e3),
        peak_rss_bytes: peak,
    }
}

/// One `mps graph` measurement.
#[derive(Debug, Clone, Serialize)]
pub struct Graph {
    pub case: String,
    pub primitives: u64,
    pub vertices: u64,
    pub edges: u64,
    pub frames: u64,
    pub fps: f64,
    pub runs: usize,
    pub wall_s: f64,
    pub cpu_s: f64,
    pub peak_rss_bytes: u64,
    #[serde(skip)]
    pub path: String,
}

/// Builds the graph of `library` into `output`.
pub fn graph(s: &Setup, case: &str, library: &str, output: &str) -> Graph {
    let once_over = 30.0;
    let (m, peak) = s.mps_median(&["graph", library, "-o", output], once_over);
    expect_ok(&m, &format!("mps graph ({case})"));
    let j = m.json().unwrap_or_default();
    Graph {
        case: case.into(),
        primitives: num(&j, "primitives_before") as u64,
        vertices: num(&j, "vertices") as u64,
        edges: num(&j, "edges") as u64,
        frames: num(&j, "frames") as u64,
        fps: num(&j, "fps"),
        runs: if m.wall_s > once_over { 1 } else { s.runs },
        wall_s: m.wall_s,
        cpu_s: m.cpu_s,
        peak_rss_bytes: peak,
        path: output.into(),
    }
}

/// How a plan run ended.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub enum Status {
    /// A plan was found.
    Ok,
    /// The wall-clock budget passed first; the run was killed.
    BudgetHit,
    /// The planner gave up (exit 1: no plan, or its expansion budget).
    NoPlan(String),
    /// Anything else (a bug).
    Failed(String),
}

/// One `mps plan` measurement (and the assembly of its plan).
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    pub graph: String,
    pub vertices: u64,
    pub route: String,
    pub route_spec: String,
    pub search: String,
    pub status: Status,
    pub runs: usize,
    /// Process wall time (load the graph, search, write the plan).
    pub wall_s: f64,
    /// User + system CPU seconds of the process.
    pub cpu_s: f64,
    /// The search alone, as `mps plan` reports it.
    pub search_s: f64,
    pub expanded: u64,
    pub cost: f64,
    pub frames: u64,
    /// Peak resident memory of the median run.
    pub peak_rss_bytes: u64,
    #[serde(skip)]
    pub path: String,
}

/// Plans `route` on `graph` with `search`, under the plan limit. Quick runs are repeated.
pub fn plan(s: &Setup, g: &Graph, route: (&str, &str), search: &str) -> Plan {
    let out = s.scratch(&format!("{}-{}-{}.mpsplan", g.case, route.0, search));
    let args = ["plan", &g.path, "--route", route.1, "--search", search, "-o", &out];
    let mut runs = vec![s.mps(&args, s.plan_limit)];
    while runs[0].ok() && runs[0].wall_s < 2.0 && runs.len() < s.runs {
        runs.push(s.mps(&args, s.plan_limit));
    }
    let n = runs.len();
    runs.sort_by(|a, b| a.wall_s.total_cmp(&b.wall_s));
    let m = runs.swap_remove(n / 2);
    let status = match m.ended {
        Ended::Exit(0) => Status::Ok,
        Ended::TimedOut => Status::BudgetHit,
        Ended::Exit(1) => Status::NoPlan(m.error_line()),
        other => Status::Failed(format!("{other:?}: {}", m.error_line())),
    };
    let j = m.json().unwrap_or_default();
    Plan {
        graph: g.case.clone(),
        vertices: g.vertices,
        route: route.0.into(),
        route_spec: route.1.into(),
        search: search.into(),
        status,
        runs: n,
        wall_s: m.wall_s,
        cpu_s: m.cpu_s,
        search_s: num(&j, "search_time_s"),
        expanded: num(&j, "expanded").max(0.0) as u64,
        cost: num(&j, "cost"),
        frames: num(&j, "frames").max(0.0) as u64,
        peak_rss_bytes: m.peak_rss_bytes,
        path: out,
    }
}

/// One `mps assemble` measurement.
#[derive(Debug, Clone, Serialize)]
pub struct Assemble {
    pub graph: String,
    pub route: String,
    pub search: String,
    pub frames: u64,
    pub duration_s: f64,
    pub runs: usize,
    pub wall_s: f64,
    pub cpu_s: f64,
    pub ms_per_1k_frames: f64,
}

/// Assembles the plan `p` on graph `g` into a BVH file.
pub fn assemble(s: &Setup, g: &Graph, p: &Plan) -> Assemble {
    let out = s.scratch(&format!("{}-{}-{}.bvh", g.case, p.route, p.search));
    let (m, _) = s.mps_median(&["assemble", &p.path, "--graph", &g.path, "-o", &out], 20.0);
    expect_ok(&m, &format!("mps assemble ({} {} {})", g.case, p.route, p.search));
    let j = m.json().unwrap_or_default();
    let frames = num(&j, "frames") as u64;
    Assemble {
        graph: g.case.clone(),
        route: p.route.clone(),
        search: p.search.clone(),
        frames,
        duration_s: num(&j, "duration_s"),
        runs: s.runs,
        wall_s: m.wall_s,
        cpu_s: m.cpu_s,
        ms_per_1k_frames: m.wall_s * 1e3 / (frames as f64 / 1e3),
    }
}

/// End-to-end synthesis speed: seconds of motion produced per second of compute.
#[derive(Debug, Clone, Serialize)]
pub struct Synthesis {
    pub case: String,
    pub route: String,
    pub search: String,
    pub motion_s: f64,
    /// Wall-clock seconds.
    pub compute_s: f64,
    /// User + system CPU seconds (less sensitive to other work on a shared machine).
    pub cpu_s: f64,
    /// `motion_s / compute_s`.
    pub times_real_time: f64,
    /// `motion_s / cpu_s`.
    pub times_real_time_cpu: f64,
}

/// `mps run` from the clips with no cache: every stage, in one process.
/// `fps` is the library's rate (`mps run` reports frames, not seconds).
pub fn run_from_clips(s: &Setup, clips: &[String], fps: f64, route: (&str, &str), search: &str) -> Option<Synthesis> {
    let out = s.scratch(&format!("run-{}-{search}.bvh", route.0));
    let mut args: Vec<&str> = vec!["run"];
    args.extend(clips.iter().map(String::as_str));
    args.extend(["--route", route.1, "--search", search, "-o", &out]);
    let (m, _) = s.mps_median(&args, 20.0);
    if !m.ok() {
        return None;
    }
    let motion_s = m.json().map(|j| num(&j, "frames") / fps).unwrap_or(f64::NAN);
    Some(Synthesis {
        case: "from clips (`mps run`, no cache)".into(),
        route: route.0.into(),
        search: search.into(),
        motion_s,
        compute_s: m.wall_s,
        cpu_s: m.cpu_s,
        times_real_time: motion_s / m.wall_s,
        times_real_time_cpu: motion_s / m.cpu_s,
    })
}
