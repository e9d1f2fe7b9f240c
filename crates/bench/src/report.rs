//! The report: what machine and commit a run was on, the figures, the growth exponents,
//! as one markdown document (printed, written under `bench/`, optionally put into the
//! README's "Benchmarks" section) and as JSON.

use crate::kernels::Kernel;
use crate::stages::{Assemble, Extract, Graph, Parse, Plan, Status, Synthesis};
use serde::Serialize;
use std::fmt::Write as _;
use std::process::Command;

/// Where a run happened.
#[derive(Debug, Clone, Serialize)]
pub struct Machine {
    pub cpu: String,
    pub cores: usize,
    pub memory_gib: f64,
    pub kernel: String,
    pub rustc: String,
    pub load_start: String,
    pub load_end: String,
}

impl Machine {
    /// Reads this machine's description (Linux: /proc).
    pub fn this() -> Machine {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let cpu = cpuinfo
            .lines()
            .find(|l| l.starts_with("model name"))
            .and_then(|l| l.split(':').nth(1))
            .map(|s| s.trim().to_string())
            .unwrap_or_else(|| "unknown".into());
        let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
        let kib: f64 = meminfo
            .lines()
            .find(|l| l.starts_with("MemTotal"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|s| s.parse().ok())
            .unwrap_or(0.0);
        Machine {
            cpu,
            cores: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            memory_gib: kib / (1024.0 * 1024.0),
            kernel: command_line("uname", &["-sr"]),
            rustc: command_line("rustc", &["-V"]),
            load_start: load_average(),
            load_end: String::new(),
        }
    }
}

/// The 1-, 5- and 15-minute load averages (how busy the shared machine was).
pub fn load_average() -> String {
    let s = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    s.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
}

/// The first line a command prints, or "" if it cannot run.
pub fn command_line(cmd: &str, args: &[&str]) -> String {
    Command::new(cmd)
        .args(args)
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|s| s.lines().next().map(str::to_string))
        .unwrap_or_default()
}

/// How time and peak memory grow with the number of primitives: the least-squares slope
/// of log(figure) against log(primitives) over the synthetic libraries (1 = linear).
#[derive(Debug, Clone, Serialize)]
pub struct Growth {
    pub from_primitives: u64,
    pub to_primitives: u64,
    pub points: usize,
    pub time_exponent: f64,
    pub memory_exponent: f64,
}

/// The growth exponents over the given graph builds (at least two sizes).
pub fn growth(builds: &[&Graph]) -> Option<Growth> {
    if builds.len() < 2 {
        return None;
    }
    let x: Vec<f64> = builds.iter().map(|g| (g.primitives as f64).ln()).collect();
    let slope = |y: Vec<f64>| {
        let n = x.len() as f64;
        let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
        let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
        sxy / sxx
    };
    Some(Growth {
        from_primitives: builds.iter().map(|g| g.primitives).min()?,
        to_primitives: builds.iter().map(|g| g.primitives).max()?,
        points: builds.len(),
        time_exponent: slope(builds.iter().map(|g| g.wall_s.ln()).collect()),
        memory_exponent: slope(builds.iter().map(|g| (g.peak_rss_bytes as f64).ln()).collect()),
    })
}

/// One run's figures.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub date_utc: String,
    pub commit: String,
    pub machine: Machine,
    pub runs: usize,
    pub plan_limit_s: f64,
    pub parse: Parse,
    pub extract: Vec<Extract>,
    pub graph: Vec<Graph>,
    /// Per family of libraries (its label), the growth exponents.
    pub growth: Vec<(String, Growth)>,
    pub plan: Vec<Plan>,
    pub assemble: Vec<Assemble>,
    pub synthesis: Vec<Synthesis>,
    pub kernels: Vec<Kernel>,
}

/// `1234567` → `1,234,567`.
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Seconds with a sensible number of digits.
pub fn secs(s: f64) -> String {
    match s {
        s if s.is_nan() => "–".into(),
        s if s < 0.01 => format!("{:.1} ms", s * 1e3),
        s if s < 1.0 => format!("{:.0} ms", s * 1e3),
        s if s < 10.0 => format!("{s:.2} s"),
        s => format!("{s:.1} s"),
    }
}

/// Bytes as MB (10⁶) below a GB, else GiB.
pub fn bytes(b: u64) -> String {
    if b >= 1 << 30 {
        format!("{:.2} GiB", b as f64 / (1u64 << 30) as f64)
    } else {
        format!("{:.0} MB", b as f64 / 1e6)
    }
}

fn plan_cell(p: Option<&Plan>, limit_s: f64) -> String {
    match p {
        None => "–".into(),
        Some(p) => match &p.status {
            Status::Ok => {
                format!(
                    "{} (search {}) / {} states / {:.1}",
                    secs(p.wall_s),
                    secs(p.search_s),
                    thousands(p.expanded),
                    p.cost
                )
            }
            Status::BudgetHit => format!("budget hit (> {limit_s:.0} s)"),
            Status::NoPlan(why) => format!("no plan ({})", why.trim_start_matches("error: ")),
            Status::Failed(why) => format!("failed: {why}"),
        },
    }
}

impl Report {
    /// The report as markdown: a heading line, then the tables.
    pub fn markdown(&self) -> String {
        let mut md = String::new();
        let m = &self.machine;
        let _ = writeln!(md, "Run of {} on commit `{}`.", self.date_utc, self.commit);
        let _ = writeln!(
            md,
            "Machine: {}, {} cores, {:.0} GiB, {}, {}; load average {} at the start, {} at the end.",
            m.cpu, m.cores, m.memory_gib, m.kernel, m.rustc, m.load_start, m.load_end
        );
        let _ = writeln!(
            md,
            "Wall times of the release `mps` as a child process (start-up, artifact reading and writing \
             included), median of {} runs where a run takes under a few seconds; peak memory is the \
             child's maximum resident set; plan runs are killed after {:.0} s (\"budget hit\").\n",
            self.runs, self.plan_limit_s
        );
        self.stage_table(&mut md);
        self.plan_table(&mut md);
        self.kernel_table(&mut md);
        md
    }

    fn stage_table(&self, md: &mut String) {
        let p = &self.parse;
        md.push_str("| stage | case | figure |\n| --- | --- | --- |\n");
        let _ = writeln!(
            md,
            "| BVH parse (in process, from memory, one core) | all of `mocap/`: {} files, {:.1} MB, {} frames | **{:.0} MB/s, {} frames/s** (by CPU time {:.0} MB/s) |",
            p.files,
            p.bytes as f64 / 1e6,
            thousands(p.frames as u64),
            p.mb_per_s,
            thousands(p.frames_per_s as u64),
            p.mb_per_cpu_s
        );
        for Extract { case, clips, frames, primitives, wall_s, ms_per_1k_frames, peak_rss_bytes, .. } in &self.extract {
            let _ = writeln!(
                md,
                "| extract | {case}: {clips} clips, {} frames → {} primitives | **{ms_per_1k_frames:.0} ms per 1,000 frames** ({} in all, {} peak) |",
                thousands(*frames),
                thousands(*primitives),
                secs(*wall_s),
                bytes(*peak_rss_bytes)
            );
        }
        for g in &self.graph {
            let _ = writeln!(
                md,
                "| graph build | {}: {} primitives → {} vertices, {} edges | **{}, {} peak** ({} CPU) |",
                g.case,
                thousands(g.primitives),
                thousands(g.vertices),
                thousands(g.edges),
                secs(g.wall_s),
                bytes(g.peak_rss_bytes),
                secs(g.cpu_s)
            );
        }
        for (label, gr) in &self.growth {
            let _ = writeln!(
                md,
                "| graph-build growth | {label} libraries, {} → {} primitives ({} sizes), log-log slope | **time ∝ N^{:.2}, peak memory ∝ N^{:.2}** |",
                thousands(gr.from_primitives),
                thousands(gr.to_primitives),
                gr.points,
                gr.time_exponent,
                gr.memory_exponent
            );
        }
        for p in self.plan.iter().filter(|p| p.route == crate::SHORT_ROUTE.0 && p.status == Status::Ok) {
            let _ = writeln!(
                md,
                "| plan (whole process) | {} graph, {} vertices, {} `{}` | **{} wall, {} peak** (search {}) |",
                p.graph,
                thousands(p.vertices),
                p.route,
                p.search,
                secs(p.wall_s),
                bytes(p.peak_rss_bytes),
                secs(p.search_s)
            );
        }
        let frames: u64 = self.assemble.iter().map(|a| a.frames).sum();
        let wall: f64 = self.assemble.iter().map(|a| a.wall_s).sum();
        for graph in unique(self.assemble.iter().map(|a| a.graph.clone())) {
            let rows: Vec<&Assemble> = self.assemble.iter().filter(|a| a.graph == graph).collect();
            let f: u64 = rows.iter().map(|a| a.frames).sum();
            let w: f64 = rows.iter().map(|a| a.wall_s).sum();
            let (lo, hi) = rows
                .iter()
                .map(|a| a.ms_per_1k_frames)
                .fold((f64::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
            let _ = writeln!(
                md,
                "| assemble (to BVH) | {graph} graph, {} plans, {} frames | **{:.0} ms per 1,000 frames** (per plan {:.0}–{:.0}) |",
                rows.len(),
                thousands(f),
                w * 1e3 / (f as f64 / 1e3),
                lo,
                hi
            );
        }
        if frames > 0 && unique(self.assemble.iter().map(|a| a.graph.clone())).len() > 1 {
            let _ = writeln!(
                md,
                "| assemble (to BVH) | all | {:.0} ms per 1,000 frames |",
                wall * 1e3 / (frames as f64 / 1e3)
            );
        }
        for s in &self.synthesis {
            let _ = writeln!(
                md,
                "| synthesis speed | {}, {}, `{}`: {} of motion in {} wall, {} CPU | **{:.0}× real time** (by CPU time {:.0}×) |",
                s.case,
                s.route,
                s.search,
                secs(s.motion_s),
                secs(s.compute_s),
                secs(s.cpu_s),
                s.times_real_time,
                s.times_real_time_cpu
            );
        }
        md.push('\n');
    }

    fn plan_table(&self, md: &mut String) {
        let searches = unique(self.plan.iter().map(|p| p.search.clone()));
        md.push_str(
            "Plan: process wall time (the search alone, as `mps plan` reports it) / expanded states / plan cost, \
             per graph and route; frames of the plans found.\n\n| graph | route |",
        );
        for s in &searches {
            let _ = write!(md, " `{s}` |");
        }
        md.push_str(" frames |\n| --- | --- |");
        md.push_str(&" --- |".repeat(searches.len() + 1));
        md.push('\n');
        for graph in unique(self.plan.iter().map(|p| p.graph.clone())) {
            for route in unique(self.plan.iter().filter(|p| p.graph == graph).map(|p| p.route.clone())) {
                let rows: Vec<&Plan> = self.plan.iter().filter(|p| p.graph == graph && p.route == route).collect();
                let vertices = rows.first().map(|p| p.vertices).unwrap_or(0);
                let _ = write!(md, "| {graph} ({} vertices) | {route} |", thousands(vertices));
                for s in &searches {
                    let _ = write!(
                        md,
                        " {} |",
                        plan_cell(rows.iter().copied().find(|p| &p.search == s), self.plan_limit_s)
                    );
                }
                let frames: Vec<String> =
                    rows.iter().filter(|p| p.status == Status::Ok).map(|p| p.frames.to_string()).collect();
                let _ = writeln!(md, " {} |", frames.join(" / "));
            }
        }
        md.push('\n');
    }

    fn kernel_table(&self, md: &mut String) {
        if self.kernels.is_empty() {
            return;
        }
        md.push_str("Kernels (criterion, `cargo bench -p mps-bench`; median time per iteration):\n\n");
        md.push_str("| kernel | median | throughput |\n| --- | --- | --- |\n");
        for k in &self.kernels {
            let _ = writeln!(md, "| `{}` | {} | {} |", k.id, k.median_text(), k.throughput_text());
        }
        md.push('\n');
    }
}

/// The distinct values in first-seen order.
fn unique(it: impl Iterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in it {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// Replaces the body of the `## Benchmarks` section of a README (up to the next `## `
/// heading) with `body`, appending the section if there is none.
pub fn replace_section(readme: &str, body: &str) -> String {
    const HEADING: &str = "## Benchmarks";
    let section = format!("{HEADING}\n\n{}\n", body.trim_end());
    let Some(start) = readme.find(&format!("\n{HEADING}\n")).map(|i| i + 1) else {
        return format!("{}\n\n{section}", readme.trim_end());
    };
    let after = start + HEADING.len();
    let end = readme[after..].find("\n## ").map(|i| after + i + 1).unwrap_or(readme.len());
    let rest = &readme[end..];
    if rest.is_empty() {
        format!("{}{section}", &readme[..start])
    } else {
        format!("{}{section}\n{rest}", &readme[..start])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_groups_digits() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(thousands(1234567), "1,234,567");
    }

    #[test]
    fn replace_section_keeps_the_others() {
        let r = "# T\n\n## A\n\na\n\n## Benchmarks\n\nold\n\n## C\n\nc\n";
        assert_eq!(replace_section(r, "new"), "# T\n\n## A\n\na\n\n## Benchmarks\n\nnew\n\n## C\n\nc\n");
        let last = "# T\n\n## Benchmarks\n\nold\n";
        assert_eq!(replace_section(last, "new"), "# T\n\n## Benchmarks\n\nnew\n");
        assert_eq!(replace_section("# T\n", "new"), "# T\n\n## Benchmarks\n\nnew\n");
    }

    #[test]
    fn growth_of_a_power_law() {
        let g = |n: u64, t: f64, m: u64| Graph {
            case: String::new(),
            primitives: n,
            vertices: n,
            edges: 0,
            frames: 0,
            fps: 30.0,
            runs: 1,
            wall_s: t,
            cpu_s: t,
            peak_rss_bytes: m,
            path: String::new(),
        };
        let (a, b, c) = (g(1000, 1.0, 1000), g(10_000, 10.0, 100_000), g(100_000, 100.0, 10_000_000));
        let gr = growth(&[&a, &b, &c]).unwrap();
        assert!((gr.time_exponent - 1.0).abs() < 1e-9);
        assert!((gr.memory_exponent - 2.0).abs() < 1e-9);
    }
}
