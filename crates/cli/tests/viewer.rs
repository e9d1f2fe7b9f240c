//! The viewer page (`-o NAME.html`): self-contained, holding exactly the GLB `mps` writes,
//! and, in headless Chromium, showing the BVH's forward kinematics.
//!
//! The browser test runs `scripts/viewer-test/check.mjs` (puppeteer-core driving Debian's
//! `/usr/bin/chromium`, or `$CHROMIUM`): no request but the page itself, no console
//! error, three frames' joints within 1 mm of the BVH's forward kinematics, a screenshot
//! that is not blank. Without node, chromium or `scripts/viewer-test/node_modules` (run
//! `npm ci` there) it skips, saying so, unless `MPS_REQUIRE_TOOLS=1`.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The page's own code and renderer stay under this (the issue's budget), the motion aside.
const CODE_BUDGET_BYTES: usize = 2_000_000;

#[test]
fn the_page_is_self_contained_and_holds_the_glb_it_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let walks = repo().join("fixtures/walks");
    let route = "circle:radius=2";
    let o = mps(d, &["run", walks.to_str().unwrap(), "--route", route, "-o", "c.glb", "-o", "c.html", "-o", "c.svg"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let page = std::fs::read_to_string(d.join("c.html")).unwrap();
    let glb = std::fs::read(d.join("c.glb")).unwrap();
    let embedded = between(&page, r#"<script id="mps-glb" type="application/octet-stream">"#, "</script>");
    assert_eq!(decode_base64(embedded), glb, "the page's GLB is not the .glb output");
    assert!(page.len() - embedded.len() < CODE_BUDGET_BYTES, "page code {} bytes", page.len() - embedded.len());
    // No element loads anything (three.js' loaders can fetch, but the page hands the GLB
    // loader bytes; the browser test counts every request).
    let lower = page.to_ascii_lowercase();
    for external in ["<script src", "<link", "<img", "<iframe", "@import", "src=\"http", "href=\"http"] {
        assert!(!lower.contains(external), "the page holds {external:?}");
    }
    let data = between(&page, r#"<script id="mps-data" type="application/json">"#, "</script>");
    let data: serde_json::Value = serde_json::from_str(data).unwrap();
    assert_eq!(data["title"], "c");
    assert!(data["route"].as_array().unwrap().len() > 20, "route polyline");
    assert!(data["footprints"].as_array().unwrap().len() > 10, "footprints");
}

#[test]
fn a_bad_output_extension_writes_nothing() {
    let walks = repo().join("fixtures/walks");
    let args = ["run", walks.to_str().unwrap(), "--route", "line:length=3", "-o", "c.html", "-o", "c.htm"];
    let err = assert_refused_leaving_nothing(&args, "c.htm: unknown output format");
    assert!(err.contains(".html"), "{err}");
}

#[test]
fn in_chromium_the_page_shows_the_bvh_forward_kinematics() {
    let Some(script) = viewer_check() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let walks = repo().join("fixtures/walks");
    let summary = check_page(&script, tmp.path(), walks.to_str().unwrap(), "circle:radius=3");
    assert_eq!(summary["hips"], "Hips", "{summary}");
    eprintln!("viewer check: {summary}");
}

/// Joints above the hips (a static root, as Bandai's `joint_Root`) are no bones, and the
/// camera follows the hips: the page draws what it draws of the plain skeleton.
#[test]
fn in_chromium_a_static_root_above_the_hips_is_no_bone() {
    let Some(script) = viewer_check() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    const SIX: &str = "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";
    for (name, roots, prefix) in [("plain", vec![], ""), ("rooted", vec![("Reference", SIX)], "0 0 0 0 0 0 ")] {
        std::fs::create_dir(d.join(name)).unwrap();
        std::fs::write(d.join(name).join("walk.bvh"), wrapped("walk_normal.bvh", &roots, prefix)).unwrap();
    }
    let plain = check_page(&script, &d.join("plain"), "walk.bvh", "line:length=4");
    let rooted = check_page(&script, &d.join("rooted"), "walk.bvh", "line:length=4");
    assert_eq!((&rooted["hips"], &rooted["bones"]), (&plain["hips"], &plain["bones"]), "{rooted} against {plain}");
    assert_eq!(rooted["hips"], "Hips");
}

/// `mps run` of `clips` (in `d`) along `route` to a BVH and a page, then the browser check
/// of the page against the BVH's forward kinematics at three frames: its JSON summary.
fn check_page(script: &Path, d: &Path, clips: &str, route: &str) -> serde_json::Value {
    let o = mps(d, &["run", clips, "--route", route, "-o", "c.bvh", "-o", "c.html"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let clip = mps_io::bvh::read_bvh(&d.join("c.bvh")).unwrap_or_else(|e| panic!("{e}"));
    let n = clip.frames();
    let frames = [0, n / 2, n - 1];
    let joints: Vec<serde_json::Value> = frames.iter().map(|&f| world_positions(&clip, f)).collect();
    let expect = serde_json::json!({ "frames": frames, "joints": joints });
    std::fs::write(d.join("expect.json"), expect.to_string()).unwrap();
    let shot = d.join("c.png");
    let out = Command::new("node")
        .arg(script)
        .arg(d.join("c.html"))
        .arg("--expect")
        .arg(d.join("expect.json"))
        .arg("--screenshot")
        .arg(&shot)
        .args(["--tolerance-m", "0.001"])
        .output()
        .unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "viewer check failed:\n{stdout}\n{stderr}");
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{e}: {stdout}"));
    assert_eq!(summary["frames"], n);
    assert_eq!(summary["requests"], 0);
    assert_eq!(summary["checked"].as_array().unwrap().len(), 3, "{summary}");
    assert!(summary["max_error_m"].as_f64().unwrap() <= 0.001, "{summary}");
    assert!(std::fs::metadata(&shot).unwrap().len() > 10_000, "screenshot");
    summary
}

/// `{name: [x, y, z]}` of every joint and end site (named `<joint>_end`, as in the GLB)
/// at frame `f`, by the model's forward kinematics of the BVH.
fn world_positions(clip: &mps_model::Clip, f: usize) -> serde_json::Value {
    let xf = clip.world_transforms(f);
    let mut out = serde_json::Map::new();
    for (i, j) in clip.skeleton.joints().iter().enumerate() {
        let (q, p) = xf[i];
        out.insert(j.name.clone(), serde_json::json!([p.x, p.y, p.z]));
        if let Some(e) = j.end_site {
            let e = p + q * e;
            out.insert(format!("{}_end", j.name), serde_json::json!([e.x, e.y, e.z]));
        }
    }
    out.into()
}

/// The text of `page` between the first `start` and the next `end`.
fn between<'a>(page: &'a str, start: &str, end: &str) -> &'a str {
    let from = page.find(start).unwrap_or_else(|| panic!("no {start}")) + start.len();
    let len = page[from..].find(end).unwrap_or_else(|| panic!("no {end}"));
    &page[from..from + len]
}

fn decode_base64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    for quad in text.as_bytes().chunks(4) {
        let pad = quad.iter().filter(|&&c| c == b'=').count();
        let n = quad.iter().take(4 - pad).fold(0u32, |n, &c| (n << 6) | u32::from(value(c))) << (6 * pad);
        out.extend_from_slice(&n.to_be_bytes()[1..4 - pad]);
    }
    out
}

/// The check script, if node, its installed puppeteer-core and chromium are there;
/// otherwise a notice, or a failure under `MPS_REQUIRE_TOOLS=1`.
fn viewer_check() -> Option<PathBuf> {
    let folder = repo().join("scripts/viewer-test");
    let node_ok = Command::new("node").arg("--version").output().is_ok_and(|o| o.status.success());
    let installed = folder.join("node_modules/puppeteer-core").is_dir();
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    let why = if !node_ok {
        "node is not installed"
    } else if !installed {
        "run `npm ci` in scripts/viewer-test"
    } else if !Path::new(&chromium).exists() {
        "chromium is not installed (apt-get install chromium)"
    } else {
        return Some(folder.join("check.mjs"));
    };
    if std::env::var("MPS_REQUIRE_TOOLS").is_ok_and(|v| v == "1") {
        panic!("MPS_REQUIRE_TOOLS=1 but the viewer check cannot run: {why}");
    }
    eprintln!("note: skipping the viewer check in Chromium: {why}");
    None
}
