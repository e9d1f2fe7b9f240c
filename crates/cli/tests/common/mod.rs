//! Running the real `mps` binary in a fresh temporary folder.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// Runs `mps` with these arguments in `dir`.
pub fn mps(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mps")).args(args).current_dir(dir).output().unwrap()
}

/// A path under the repository's `fixtures` folder, as text.
pub fn fixture(rel: &str) -> String {
    repo().join("fixtures").join(rel).to_str().unwrap().to_owned()
}

/// Builds a one-clip graph to plan on in `dir`: `l.mpslib` and `g.mpsgraph` from
/// `fixtures/walks/walk_normal.bvh`.
pub fn small_graph(dir: &Path) {
    let walk = fixture("walks/walk_normal.bvh");
    assert_eq!(mps(dir, &["extract", &walk, "-o", "l.mpslib", "-q"]).status.code(), Some(0));
    assert_eq!(mps(dir, &["graph", "l.mpslib", "-o", "g.mpsgraph", "-q"]).status.code(), Some(0));
}

/// A fresh temporary folder holding [`small_graph`]'s library and graph.
pub fn small_graph_dir() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    small_graph(tmp.path());
    tmp
}

/// Asserts that no temporary file of an atomic write (`.mps-tmp-*`) is left in `dir`.
pub fn assert_no_temporaries(dir: &Path) {
    let leftovers: Vec<String> = files_in(dir).into_iter().filter(|f| f.starts_with(".mps-tmp-")).collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// Stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts exit 2 with exactly one `error:` line that contains `needle`, and no panic.
pub fn assert_bad_input(o: &Output, needle: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one error line, got: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    assert!(lines[0].contains(needle), "{:?} not in {err}", needle);
}

/// The files in `dir` (names), sorted.
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// The files directly in `dir` whose extension is one of `exts`, sorted by path.
pub fn fixtures_with_ext(dir: &Path, exts: &[&str]) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().and_then(|e| e.to_str()).is_some_and(|e| exts.contains(&e)))
        .collect();
    v.sort();
    v
}

/// Runs `mps args` in a fresh folder and asserts a clean refusal (exit 2, one `error:`
/// line holding `needle`, no panic) that leaves the folder empty.
pub fn assert_refused_leaving_nothing(args: &[&str], needle: &str) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let o = mps(tmp.path(), args);
    assert_bad_input(&o, needle);
    assert!(files_in(tmp.path()).is_empty(), "{args:?} left {:?}", files_in(tmp.path()));
    stderr(&o)
}

/// True if `err` holds `name:<line>:`, a file name followed by a line number.
pub fn names_a_line(err: &str, name: &str) -> bool {
    err.match_indices(&format!("{name}:")).any(|(i, m)| {
        let rest = &err[i + m.len()..];
        let digits = rest.chars().take_while(char::is_ascii_digit).count();
        digits > 0 && rest[digits..].starts_with(':')
    })
}

/// A fixture walk with `roots` (each a joint name and its channel line) put above its root,
/// outermost first, every frame line starting with `prefix` (the new channels' values).
pub fn wrapped(walk: &str, roots: &[(&str, &str)], prefix: &str) -> String {
    let text = std::fs::read_to_string(fixture(&format!("walks/{walk}"))).unwrap();
    let at = text.find("MOTION").unwrap();
    let mut hierarchy = text[..at].strip_prefix("HIERARCHY\n").unwrap().to_string();
    if !roots.is_empty() {
        hierarchy = hierarchy.replacen("ROOT ", "JOINT ", 1);
    }
    let mut head = String::from("HIERARCHY\n");
    for (i, (name, channels)) in roots.iter().enumerate() {
        let kw = if i == 0 { "ROOT" } else { "JOINT" };
        head += &format!("{kw} {name}\n{{\n\tOFFSET 0 0 0\n\t{channels}\n");
    }
    let tail = "}\n".repeat(roots.len());
    let lines: Vec<&str> = text[at..].lines().collect();
    let frames: Vec<String> =
        lines[3..].iter().filter(|l| !l.trim().is_empty()).map(|l| format!("{prefix}{l}")).collect();
    format!("{head}{hierarchy}{tail}{}\n{}\n{}\n{}\n", lines[0], lines[1], lines[2], frames.join("\n"))
}
