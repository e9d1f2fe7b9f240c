//! The kernel figures that `cargo bench -p mps-bench --bench kernels` (criterion) left in
//! `<target>/criterion/<group>/<function>/new/`: `benchmark.json` names the benchmark and
//! its throughput unit, `estimates.json` holds the median time per iteration (ns).

use serde::Serialize;
use serde_json::Value;
use std::path::Path;

/// One criterion benchmark's latest result.
#[derive(Debug, Clone, Serialize)]
pub struct Kernel {
    /// `group/function`.
    pub id: String,
    /// Median time per iteration, nanoseconds.
    pub median_ns: f64,
    /// Bytes processed per iteration, if declared.
    pub bytes: Option<f64>,
    /// Elements processed per iteration, if declared.
    pub elements: Option<f64>,
}

impl Kernel {
    /// The median as text.
    pub fn median_text(&self) -> String {
        let ns = self.median_ns;
        match ns {
            ns if ns < 1e3 => format!("{ns:.0} ns"),
            ns if ns < 1e6 => format!("{:.1} µs", ns / 1e3),
            ns if ns < 1e9 => format!("{:.2} ms", ns / 1e6),
            ns => format!("{:.2} s", ns / 1e9),
        }
    }

    /// The throughput as text (MB/s or elements/s), or "–".
    pub fn throughput_text(&self) -> String {
        let per_s = 1e9 / self.median_ns;
        match (self.bytes, self.elements) {
            (Some(b), _) => format!("{:.0} MB/s", b * per_s / 1e6),
            // Output frames of the paper graph (30 fps): the multiple of real time.
            (_, Some(e)) if self.id.starts_with("synthesis/") => {
                format!(
                    "{} frames/s = {:.0}× real time",
                    crate::report::thousands((e * per_s) as u64),
                    e * per_s / 30.0
                )
            }
            (_, Some(e)) => format!("{} elements/s", crate::report::thousands((e * per_s) as u64)),
            _ => "–".into(),
        }
    }
}

/// Every benchmark found under `dir` (criterion's output folder), sorted by id. A missing
/// folder gives none.
pub fn read(dir: &Path) -> Vec<Kernel> {
    let mut found = Vec::new();
    walk(dir, &mut found);
    found.sort_by(|a, b| a.id.cmp(&b.id));
    found
}

fn walk(dir: &Path, found: &mut Vec<Kernel>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.file_name().is_some_and(|n| n == "new") && p.join("estimates.json").is_file() {
            if let Some(k) = kernel(&p) {
                found.push(k);
            }
        } else if p.is_dir() && p.file_name().is_some_and(|n| n != "report" && n != "base" && n != "change") {
            walk(&p, found);
        }
    }
}

fn kernel(new: &Path) -> Option<Kernel> {
    let read = |f: &str| -> Option<Value> { serde_json::from_str(&std::fs::read_to_string(new.join(f)).ok()?).ok() };
    let meta = read("benchmark.json")?;
    let est = read("estimates.json")?;
    let tp = meta.get("throughput");
    Some(Kernel {
        id: meta.get("full_id")?.as_str()?.to_string(),
        median_ns: est.pointer("/median/point_estimate")?.as_f64()?,
        bytes: tp.and_then(|t| t.get("Bytes")).and_then(Value::as_f64),
        elements: tp.and_then(|t| t.get("Elements")).and_then(Value::as_f64),
    })
}
