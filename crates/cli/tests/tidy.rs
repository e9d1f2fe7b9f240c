//! Tidy: the invariants docs/ARCHITECTURE.md states about the code's shape, checked on the
//! source tree itself (in the style of rust-analyzer's `tidy` tests), so that breaking one
//! fails `make check` instead of waiting for a reader to notice.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// Every `.rs` file below `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let entry = entry.unwrap();
            let (path, kind) = (entry.path(), entry.file_type().unwrap());
            if kind.is_dir() {
                stack.push(path);
            } else if kind.is_file() && path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

fn relative(path: &Path) -> String {
    path.strip_prefix(workspace()).unwrap_or(path).display().to_string()
}

/// The workspace crates (`mps-*`) a crate's `[dependencies]` table names (not dev- or
/// build-dependencies).
fn workspace_dependencies(krate: &str) -> BTreeSet<String> {
    let toml = std::fs::read_to_string(workspace().join("crates").join(krate).join("Cargo.toml")).unwrap();
    let mut in_deps = false;
    let mut out = BTreeSet::new();
    for line in toml.lines().map(str::trim) {
        if line.starts_with('[') {
            in_deps = line == "[dependencies]";
            continue;
        }
        if !in_deps {
            continue;
        }
        let name = line.split(['=', '.', ' ']).next().unwrap_or("");
        if name.starts_with("mps-") {
            out.insert(name.to_string());
        }
    }
    out
}

#[test]
fn stage_crates_depend_only_on_model_and_extract_also_on_io() {
    let allowed: &[(&str, &[&str])] = &[
        ("model", &[]),
        ("io", &["mps-model"]),
        ("eval", &["mps-model"]),
        ("extract", &["mps-model", "mps-io"]),
        ("graph-build", &["mps-model"]),
        ("plan", &["mps-model"]),
        ("assemble", &["mps-model"]),
    ];
    for (krate, ok) in allowed {
        let deps = workspace_dependencies(krate);
        let extra: Vec<_> = deps.iter().filter(|d| !ok.contains(&d.as_str())).collect();
        assert!(extra.is_empty(), "crates/{krate} depends on {extra:?}; docs/ARCHITECTURE.md allows only {ok:?}");
    }
    // The check reads real tables: the CLI names every stage.
    assert!(workspace_dependencies("cli").len() >= 7, "{:?}", workspace_dependencies("cli"));
}

/// The modules that read untrusted bytes: no input may make them panic (ARCHITECTURE,
/// `crates/io`), so they deny the lints that would let one in.
const READERS: &[&str] = &[
    "crates/io/src/bvh.rs",
    "crates/io/src/gltf/buffers.rs",
    "crates/io/src/gltf/read.rs",
    "crates/io/src/gltf/sample.rs",
    "crates/io/src/gltf/skeleton.rs",
    "crates/model/src/artifact.rs",
    "crates/model/src/codec.rs",
];

#[test]
fn reader_modules_keep_their_no_panic_lints() {
    for file in READERS {
        let path = workspace().join(file);
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{file}: {e} (renamed? update READERS in this test)"));
        let deny = text.lines().find(|l| l.starts_with("#![deny(")).unwrap_or("");
        for lint in ["clippy::unwrap_used", "clippy::expect_used", "clippy::panic", "clippy::indexing_slicing"] {
            assert!(deny.contains(lint), "{file} no longer denies {lint}");
        }
    }
}

/// Library code that may print: the test-data locator, whose note says why real-data
/// checks are skipped (it runs only in tests and benchmarks).
const MAY_PRINT: &[&str] = &["crates/io/src/lib.rs"];

#[test]
fn nothing_prints_outside_binaries() {
    let root = workspace();
    let mut found = Vec::new();
    for krate in ["model", "io", "eval", "extract", "graph-build", "plan", "assemble", "walkgen", "bench"] {
        for file in rust_files(&root.join("crates").join(krate).join("src")) {
            let rel = relative(&file);
            let binary = rel.ends_with("/main.rs") || rel.contains("/bin/");
            if binary || rel.ends_with("/tests.rs") || MAY_PRINT.contains(&rel.as_str()) {
                continue;
            }
            let text = std::fs::read_to_string(&file).unwrap();
            // Unit tests may print; they sit at the end of a file, after `#[cfg(test)]`.
            let code = text.split("#[cfg(test)]").next().unwrap_or("");
            for (n, line) in code.lines().enumerate() {
                let line = line.split("//").next().unwrap_or("");
                if ["println!", "print!(", "eprintln!", "eprint!(", "dbg!("].iter().any(|m| line.contains(m)) {
                    found.push(format!("{rel}:{}", n + 1));
                }
            }
        }
    }
    assert!(found.is_empty(), "library code prints (return it, or report through mps_model::progress): {found:?}");
}

#[test]
fn no_source_file_is_over_900_lines() {
    let long: Vec<String> = rust_files(&workspace().join("crates"))
        .into_iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(&f).unwrap().lines().count();
            (n > 900).then(|| format!("{} ({n} lines)", relative(&f)))
        })
        .collect();
    assert!(long.is_empty(), "split along its seams: {long:?}");
}
