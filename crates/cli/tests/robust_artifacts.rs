//! Damaged, foreign and old artifacts of every kind, and the committed compatibility
//! samples in `fixtures/compat/` (remade by `scripts/make-compat-fixtures.sh`).
//!
//! Damage is checked in-process on the real readers (`LibraryFile::load`, …) at many
//! offsets, each class of damage with its own error variant; a sample of each class
//! then goes through the real binary to check the words and the exit code.

mod common;
use common::*;
use mps_model::artifact::{decode_header, encode_artifact, ArtifactError, ArtifactKind, HEADER_LEN};
use mps_model::formats::{graph, library, plan};
use std::path::{Path, PathBuf};

fn compat(kind: ArtifactKind) -> PathBuf {
    repo().join("fixtures/compat").join(format!("walk.{}", kind.extension()))
}

/// The committed samples of the previous versions: library v1, graph v2 (one bincode
/// payload each), and the plan made on that graph.
fn previous(kind: ArtifactKind) -> PathBuf {
    let dir = match kind {
        ArtifactKind::Library => "fixtures/compat/v1",
        _ => "fixtures/compat/v2",
    };
    repo().join(dir).join(format!("walk.{}", kind.extension()))
}

/// The sections of a sectioned artifact (library v2, graph v3), or none for a plan.
fn sections_of(kind: ArtifactKind, path: &Path) -> Vec<mps_model::sections::Entry> {
    let version = version_of(kind);
    match kind {
        ArtifactKind::Plan => Vec::new(),
        _ => mps_model::sections::SectionedFile::open(path, kind, version).unwrap().entries().to_vec(),
    }
}

fn version_of(kind: ArtifactKind) -> u32 {
    match kind {
        ArtifactKind::Library => library::VERSION,
        ArtifactKind::Graph => graph::VERSION,
        ArtifactKind::Plan => plan::VERSION,
    }
}

/// The oldest version of `kind` this build still reads.
fn oldest_of(kind: ArtifactKind) -> u32 {
    match kind {
        ArtifactKind::Library => library::OLDEST_VERSION,
        ArtifactKind::Graph => graph::OLDEST_VERSION,
        ArtifactKind::Plan => plan::VERSION,
    }
}

/// Loads `path` with the reader of `kind` (header, checksums, decode, validation).
fn load(kind: ArtifactKind, path: &Path) -> Result<(), ArtifactError> {
    match kind {
        ArtifactKind::Library => library::LibraryFile::load(path).map(drop),
        ArtifactKind::Graph => graph::GraphFile::load(path).map(drop),
        ArtifactKind::Plan => plan::PlanFile::load(path).map(drop),
    }
}

/// The class of damage an error reports.
fn class(e: &ArtifactError) -> &'static str {
    match e {
        ArtifactError::NotAnArtifact { .. } => "magic",
        ArtifactError::TruncatedHeader { .. } => "short header",
        ArtifactError::HeaderDamaged { .. } => "header checksum",
        ArtifactError::TruncatedPayload { .. } => "short payload",
        ArtifactError::TrailingBytes { .. } => "trailing bytes",
        ArtifactError::PayloadDamaged { .. } => "payload checksum",
        ArtifactError::SectionDamaged { .. } => "section checksum",
        ArtifactError::WrongKind { .. } => "kind",
        ArtifactError::Version { .. } => "version",
        ArtifactError::UnknownKind { .. } => "unknown kind",
        ArtifactError::Decode { .. } => "decode",
        ArtifactError::Invalid { .. } => "invalid",
        ArtifactError::Io { .. } => "io",
    }
}

/// `count` offsets spread evenly over `range` (all of them if it is shorter).
fn spread(range: std::ops::Range<usize>, count: usize) -> Vec<usize> {
    let n = range.len();
    if n <= count {
        return range.collect();
    }
    (0..count).map(|i| range.start + i * (n - 1) / (count - 1)).collect()
}

/// Writes `bytes` to a new file `file` and returns the class of the error the reader
/// reports. (A new file each time: overwriting one makes ext4 flush it to disk on close.)
fn damage_class(kind: ArtifactKind, file: &Path, bytes: &[u8]) -> &'static str {
    std::fs::write(file, bytes).unwrap();
    let result = load(kind, file);
    std::fs::remove_file(file).unwrap();
    match result {
        Ok(()) => panic!("a damaged {kind} ({} bytes) was read", bytes.len()),
        Err(e) => class(&e),
    }
}

#[test]
fn truncation_and_bit_flips_at_many_offsets_are_detected_by_class() {
    let tmp = tempfile::tempdir().unwrap();
    let mut checked = 0;
    let current = ArtifactKind::ALL.map(|k| (k, compat(k)));
    let old = [ArtifactKind::Library, ArtifactKind::Graph].map(|k| (k, previous(k)));
    for (kind, path) in current.into_iter().chain(old) {
        let good = std::fs::read(&path).unwrap();
        let h = decode_header(&path, &good).unwrap();
        // Sectioned files: the table right after the header, then the sections.
        let sections = if h.format_version == version_of(kind) { sections_of(kind, &path) } else { Vec::new() };
        let file = tmp.path().join(format!("x.{}", kind.extension()));
        let len = good.len();
        // Truncation: every cut inside the header, 400 cuts spread over the payload.
        for cut in (0..HEADER_LEN).chain(spread(HEADER_LEN..len, 400)) {
            let want = match cut {
                0 => "magic",
                c if c < HEADER_LEN => "short header",
                _ => "short payload",
            };
            assert_eq!(damage_class(kind, &file, &good[..cut]), want, "{kind} cut at {cut}");
            checked += 1;
        }
        // Bytes appended.
        let mut longer = good.clone();
        longer.extend_from_slice(b"\0\0\0");
        assert_eq!(damage_class(kind, &file, &longer), "trailing bytes", "{kind}");
        // Bit flips: every bit of the header, 600 payload offsets (cycling through bits),
        // and in a sectioned file the first and last byte of every section and every
        // padding byte between them.
        let header_bits = (0..HEADER_LEN).flat_map(|b| (0..8).map(move |bit| (b, bit)));
        let payload_bits = spread(HEADER_LEN..len, 600).into_iter().enumerate().map(|(i, b)| (b, i % 8));
        let mut edges: Vec<usize> = Vec::new();
        let mut end = sections.first().map_or(0, |e| e.offset as usize);
        for e in &sections {
            edges.extend(end..e.offset as usize);
            if e.len > 0 {
                edges.extend([e.offset as usize, (e.offset + e.len - 1) as usize]);
            }
            end = (e.offset + e.len) as usize;
        }
        let edge_bits = edges.into_iter().map(|b| (b, 3));
        for (byte, bit) in header_bits.chain(payload_bits).chain(edge_bits) {
            let mut d = good.clone();
            d[byte] ^= 1 << bit;
            // A section owns its bytes and the padding after it; the table and the padding
            // before the first section are checked at opening.
            let in_section = sections.first().is_some_and(|e| byte as u64 >= e.offset);
            let want = match byte {
                b if b < 8 => "magic",
                b if b < HEADER_LEN => "header checksum",
                _ if in_section => "section checksum",
                _ => "payload checksum",
            };
            assert_eq!(damage_class(kind, &file, &d), want, "{kind} {} flip at {byte}.{bit}", path.display());
            checked += 1;
        }
    }
    eprintln!("{checked} damaged artifacts checked");
    assert!(checked > 5000, "{checked}");
}

/// The artifact `kind` re-wrapped with another header (tag and version), checksums valid.
fn rewrapped(kind: ArtifactKind, as_kind: ArtifactKind, version: u32) -> Vec<u8> {
    let good = std::fs::read(compat(kind)).unwrap();
    let h = decode_header(Path::new("x"), &good).unwrap();
    encode_artifact(as_kind, version, &h.fingerprint, &good[HEADER_LEN..])
}

#[test]
fn the_binary_words_each_kind_of_damage_with_advice() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let [lib, gr, pl] = ArtifactKind::ALL.map(|k| std::fs::read(compat(k)).unwrap());
    let version_advice = format!(
        "is library format v{}, this build reads v{} to v{}: rebuild it with `mps extract`",
        library::VERSION + 1,
        library::OLDEST_VERSION,
        library::VERSION
    );
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("a.mpslib", lib[..lib.len() / 2].to_vec(), "truncated: the header promises"),
        ("b.mpslib", lib[..40].to_vec(), "truncated: 40 bytes is shorter than the 128-byte header"),
        ("c.mpslib", flip(&lib, 20), "the header is damaged (checksum mismatch); rebuild the file"),
        (
            "d.mpslib",
            flip(&lib, lib.len() - 7),
            "the `prim` section is damaged (checksum mismatch); rebuild it with `mps extract`",
        ),
        ("h.mpslib", flip(&lib, HEADER_LEN + 9), "the payload is damaged (checksum mismatch)"),
        ("e.mpslib", flip(&lib, 3), "not an mps artifact"),
        ("f.mpslib", rewrapped(ArtifactKind::Library, ArtifactKind::Library, library::VERSION + 1), &version_advice),
        ("g.mpslib", [lib.as_slice(), b"x"].concat(), "1 unexpected bytes after the payload"),
    ];
    for (name, bytes, needle) in &cases {
        std::fs::write(d.join(name), bytes).unwrap();
        assert_bad_input(&mps(d, &["inspect", name]), &format!("{name}: {needle}"));
        let o = mps(d, &["graph", name, "-o", "out.mpsgraph"]);
        assert_bad_input(&o, &format!("{name}: {needle}"));
        assert!(!d.join("out.mpsgraph").exists());
    }
    // Graph and plan: truncated, flipped and old versions through their consumers.
    std::fs::write(d.join("t.mpsgraph"), &gr[..gr.len() - 1]).unwrap();
    // A flip in the edge targets (read by plan and assemble) and one in the first clip's
    // frames (read by assemble only, for the plan's clips).
    let entries = sections_of(ArtifactKind::Graph, &compat(ArtifactKind::Graph));
    let at = |name: &[u8; 4]| entries.iter().find(|e| &e.tag.name == name).unwrap().offset as usize + 1;
    std::fs::write(d.join("f.mpsgraph"), flip(&gr, at(b"targ"))).unwrap();
    std::fs::write(d.join("fr.mpsgraph"), flip(&gr, at(b"fram"))).unwrap();
    std::fs::write(d.join("v0.mpsgraph"), rewrapped(ArtifactKind::Graph, ArtifactKind::Graph, 0)).unwrap();
    std::fs::write(d.join("t.mpsplan"), &pl[..pl.len() - 1]).unwrap();
    std::fs::write(d.join("f.mpsplan"), flip(&pl, HEADER_LEN + 5)).unwrap();
    std::fs::write(d.join("v9.mpsplan"), rewrapped(ArtifactKind::Plan, ArtifactKind::Plan, 9)).unwrap();
    std::fs::write(d.join("good.mpsgraph"), &gr).unwrap();
    std::fs::write(d.join("good.mpsplan"), &pl).unwrap();
    let plan = |g: &'static str| vec!["plan", g, "--route", "line:length=2", "-o", "out.mpsplan"];
    assert_bad_input(&mps(d, &plan("t.mpsgraph")), "t.mpsgraph: truncated: the header promises");
    assert_bad_input(&mps(d, &plan("f.mpsgraph")), "f.mpsgraph: the `targ` section is damaged");
    assert_bad_input(
        &mps(d, &plan("v0.mpsgraph")),
        &format!(
            "v0.mpsgraph: is graph format v0, this build reads v{} to v{}: rebuild it with `mps graph`",
            graph::OLDEST_VERSION,
            graph::VERSION
        ),
    );
    let assemble = |p: &'static str, g: &'static str| vec!["assemble", p, "--graph", g, "-o", "out.bvh"];
    assert_bad_input(&mps(d, &assemble("t.mpsplan", "good.mpsgraph")), "t.mpsplan: truncated");
    assert_bad_input(&mps(d, &assemble("f.mpsplan", "good.mpsgraph")), "f.mpsplan: the payload is damaged");
    assert_bad_input(
        &mps(d, &assemble("v9.mpsplan", "good.mpsgraph")),
        &format!("v9.mpsplan: is plan format v9, this build reads v{}: rebuild it with `mps plan`", plan::VERSION),
    );
    // assemble reads no edges: the vertices' damage is what it meets.
    std::fs::write(d.join("fv.mpsgraph"), flip(&gr, at(b"vert"))).unwrap();
    assert_bad_input(&mps(d, &assemble("good.mpsplan", "fv.mpsgraph")), "fv.mpsgraph: the `vert` section is damaged");
    assert_bad_input(&mps(d, &assemble("good.mpsplan", "fr.mpsgraph")), "fr.mpsgraph: the `fram` section is damaged");
    // A forged plan (valid checksums) whose route string claims 1 GiB: refused by the
    // decoder without allocating it (regression: bincode allocated the claimed length).
    let mut forged = vec![0u8; 32];
    forged.push(0xfd);
    forged.extend_from_slice(&(1u64 << 30).to_le_bytes());
    forged.extend_from_slice(b"line");
    let fp = mps_model::fingerprint::Fingerprint::default();
    std::fs::write(d.join("forged.mpsplan"), encode_artifact(ArtifactKind::Plan, plan::VERSION, &fp, &forged)).unwrap();
    assert_bad_input(
        &mps(d, &assemble("forged.mpsplan", "good.mpsgraph")),
        "forged.mpsplan: the plan payload does not decode",
    );
    for out in ["out.mpsplan", "out.bvh"] {
        assert!(!d.join(out).exists(), "{out} was written");
    }
}

fn flip(bytes: &[u8], at: usize) -> Vec<u8> {
    let mut d = bytes.to_vec();
    d[at] ^= 0x10;
    d
}

#[test]
fn an_artifact_of_another_kind_gets_advice_on_what_to_make() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for k in ArtifactKind::ALL {
        std::fs::copy(compat(k), d.join(format!("walk.{}", k.extension()))).unwrap();
    }
    let cases = [
        (
            vec!["graph", "walk.mpsgraph", "-o", "o.mpsgraph"],
            "walk.mpsgraph: is a graph artifact, but a library is needed here; make one with `mps extract`",
        ),
        (
            vec!["graph", "walk.mpsplan", "-o", "o.mpsgraph"],
            "walk.mpsplan: is a plan artifact, but a library is needed here",
        ),
        (
            vec!["plan", "walk.mpslib", "--route", "line:length=2", "-o", "o.mpsplan"],
            "walk.mpslib: is a library artifact, but a graph is needed here; make one with `mps graph`",
        ),
        (
            vec!["assemble", "walk.mpsgraph", "--graph", "walk.mpsgraph", "-o", "o.bvh"],
            "walk.mpsgraph: is a graph artifact, but a plan is needed here; make one with `mps plan`",
        ),
        (
            vec!["assemble", "walk.mpsplan", "--graph", "walk.mpslib", "-o", "o.bvh"],
            "walk.mpslib: is a library artifact, but a graph is needed here",
        ),
    ];
    for (args, needle) in cases {
        assert_bad_input(&mps(d, &args), needle);
    }
    // A kind no build knows, with a valid header checksum.
    let mut alien = rewrapped(ArtifactKind::Plan, ArtifactKind::Plan, 1);
    alien[8..12].copy_from_slice(b"MESH");
    let sum = blake3::hash(&alien[..120]);
    alien[120..128].copy_from_slice(&sum.as_bytes()[..8]);
    std::fs::write(d.join("alien.mpsplan"), alien).unwrap();
    assert_bad_input(&mps(d, &["inspect", "alien.mpsplan"]), "alien.mpsplan: unknown artifact kind \"MESH\"");
    assert_eq!(files_in(d).len(), 4, "{:?}", files_in(d));
}

#[test]
fn committed_artifacts_of_the_versions_this_build_reads_still_read() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for kind in ArtifactKind::ALL {
        let path = compat(kind);
        let bytes = std::fs::read(&path).unwrap();
        let h = decode_header(&path, &bytes).unwrap();
        assert_eq!(h.kind, kind, "{}", path.display());
        assert!((oldest_of(kind)..=version_of(kind)).contains(&h.format_version), "{}", path.display());
        load(kind, &path).unwrap_or_else(|e| panic!("{e}"));
        let o = mps(d, &["inspect", path.to_str().unwrap(), "--json"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let (p, g) = (compat(ArtifactKind::Plan), compat(ArtifactKind::Graph));
    let o = mps(d, &["assemble", p.to_str().unwrap(), "--graph", g.to_str().unwrap(), "-o", "w.bvh", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // The plan records the committed graph's fingerprint.
    let (gh, g_file) = graph::GraphFile::load(&g).unwrap();
    let (_, plan) = plan::PlanFile::load(&p).unwrap();
    assert_eq!(plan.graph_fingerprint, gh.fingerprint.0);
    // The current formats carry each clip's labels (its name's words by default).
    assert_eq!((gh.format_version, plan::VERSION), (graph::VERSION, 2));
    assert_eq!(g_file.clips[0].labels, ["walk", "normal"]);
    let (lh, lib) = library::LibraryFile::load(&compat(ArtifactKind::Library)).unwrap();
    assert_eq!(
        (lh.format_version, lib.clips[0].labels.as_slice()),
        (library::VERSION, ["walk".to_string(), "normal".into()].as_slice())
    );
    // Planning the committed plan's route again gives it step for step.
    let o = mps(d, &["plan", g.to_str().unwrap(), "--route", &plan.route, "-o", "again.mpsplan", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, again) = plan::PlanFile::load(&d.join("again.mpsplan")).unwrap();
    assert_eq!(again.steps, plan.steps);
    assert_eq!((again.cost, again.frames, again.end_s_m), (plan.cost, plan.frames, plan.end_s_m));
    // A graph built from the v1 library (before labels) is of the current version and
    // has the default labels of its clips' names.
    let l = previous(ArtifactKind::Library);
    let o = mps(d, &["graph", l.to_str().unwrap(), "-o", "new.mpsgraph", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (nh, ng) = graph::GraphFile::load(&d.join("new.mpsgraph")).unwrap();
    assert_eq!((nh.format_version, ng.clips[0].labels.as_slice()), (graph::VERSION, g_file.clips[0].labels.as_slice()));
}

#[test]
fn the_previous_versions_still_read_with_the_same_results() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for (kind, version) in [(ArtifactKind::Library, 1), (ArtifactKind::Graph, 2), (ArtifactKind::Plan, 2)] {
        let path = previous(kind);
        let h = decode_header(&path, &std::fs::read(&path).unwrap()).unwrap();
        assert_eq!((h.kind, h.format_version), (kind, version), "{}", path.display());
        load(kind, &path).unwrap_or_else(|e| panic!("{e}"));
    }
    // The v2 graph and the plan made on it assemble to the BVH the previous build wrote
    // (fixtures/compat/v2/walk.bvh, written by commit f3ae697), byte for byte, given the
    // assembly changes made since on purpose switched off (e3db6a4: `--no-finish`; smoothing
    // only jumps, centred: `--paper-smoothing`). Rewritten twice in the twelfth session,
    // for changes with no switch: a released foot lock fading over the whole swing (the
    // legs' channels of swing frames 10–31 moved by up to 4.5°), and the sway without the
    // smoothing's cut inside a turn (the root's x by 1.8 mm, joints by 0.12° at most).
    let (p, g) = (previous(ArtifactKind::Plan), previous(ArtifactKind::Graph));
    let (ps, gs) = (p.to_str().unwrap(), g.to_str().unwrap());
    let o = mps(d, &["assemble", ps, "--graph", gs, "-o", "w.bvh", "-q", "--no-finish", "--paper-smoothing"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let want = std::fs::read(repo().join("fixtures/compat/v2/walk.bvh")).unwrap();
    assert!(std::fs::read(d.join("w.bvh")).unwrap() == want, "the v2 graph's motion changed");
    // The v1 library reads as the same library the current format holds.
    let old = library::LibraryFile::load(&previous(ArtifactKind::Library)).unwrap().1;
    let new = library::LibraryFile::load(&compat(ArtifactKind::Library)).unwrap().1;
    assert_eq!(old.clips.len(), new.clips.len());
    assert!(old == new, "the v1 library reads as the library v2 holds");
    // Both were written before labels: they read with their clips' names' words.
    assert_eq!(old.clips[0].labels, ["walk", "normal"]);
    let old_graph = graph::GraphFile::load(&previous(ArtifactKind::Graph)).unwrap().1;
    assert_eq!(old_graph.clips[0].labels, ["walk", "normal"]);
    // Planning on the v2 graph again gives the plan the previous build made on it.
    let o = mps(d, &["plan", g.to_str().unwrap(), "--route", "line:length=3", "-o", "again.mpsplan", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = plan::PlanFile::load(&p).unwrap().1;
    let again = plan::PlanFile::load(&d.join("again.mpsplan")).unwrap().1;
    assert_eq!((again.steps, again.cost.to_bits()), (before.steps, before.cost.to_bits()));
}

/// `mps graph` of the committed sample library into `d` (as `g.mpsgraph`), and the graph.
fn graph_of_compat_library(d: &Path) -> (std::path::PathBuf, graph::GraphFile) {
    let l = compat(ArtifactKind::Library);
    let o = mps(d, &["graph", l.to_str().unwrap(), "-o", "g.mpsgraph", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let path = d.join("g.mpsgraph");
    let (_, g) = graph::GraphFile::load(&path).unwrap();
    (path, g)
}

/// `key` of `mps inspect ARTIFACT --json`.
fn inspected(d: &Path, artifact: &Path, key: &str) -> serde_json::Value {
    let o = mps(d, &["inspect", artifact.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()[key].clone()
}

/// `mps graph` stores the planner's ratio ladder ([`graph::RatioLadder`]); `mps inspect`
/// shows it, and every plan reads it (a few megabytes), so damage to any of its sections
/// is named with exit 2 by a plan of any route.
#[test]
fn a_graph_carries_its_ratio_ladder_and_damage_to_it_is_caught() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let (path, g) = graph_of_compat_library(d);
    let ladder = g.ladder.as_ref().expect("mps graph stores the ratio ladder");
    assert_eq!(ladder.meta.code, mps_model::build::code_id());
    assert_eq!(ladder.potentials.len(), ladder.meta.kappas.len());
    let shown = inspected(d, &path, "ratio_ladder");
    assert_eq!(shown["kappas_per_m"].as_array().map(Vec::len), Some(ladder.meta.kappas.len()));
    assert_eq!(shown["this_build"].as_bool(), Some(true));
    assert!(inspected(d, &compat(ArtifactKind::Graph), "ratio_ladder").is_null());
    let bytes = std::fs::read(&path).unwrap();
    let entries = sections_of(ArtifactKind::Graph, &path);
    let rungs: Vec<_> = entries.iter().filter(|e| [b"ladm", b"ladx"].contains(&&e.tag.name)).collect();
    assert_eq!(rungs.len(), 1 + ladder.meta.kappas.len());
    for e in rungs {
        for at in [e.offset as usize, (e.offset + e.len) as usize - 1] {
            std::fs::write(d.join("f.mpsgraph"), flip(&bytes, at)).unwrap();
            let damaged = format!("f.mpsgraph: the {} section is damaged", e.tag);
            for route in ["sine:amplitude=0.5,wavelength=4,length=6", "line:length=2"] {
                assert_bad_input(&mps(d, &["plan", "f.mpsgraph", "--route", route, "-o", "out.mpsplan"]), &damaged);
            }
        }
    }
}

#[test]
fn a_graph_carries_its_straight_route_table_and_damage_to_it_is_caught() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let (path, g) = graph_of_compat_library(d);
    let t = g.straight.as_ref().expect("mps graph stores the straight-route table");
    assert_eq!(t.meta.code, mps_model::build::code_id());
    assert_eq!(t.table.len(), (t.meta.levels as usize + 1) * g.vertices.len());
    // `mps inspect` says so; a graph written before it has none.
    let inspect = |p: &Path| inspected(d, p, "straight_table");
    let shown = inspect(&path);
    assert_eq!((shown["levels"].as_u64(), shown["this_build"].as_bool()), (Some(t.meta.levels as u64), Some(true)));
    assert!(inspect(&compat(ArtifactKind::Graph)).is_null());
    // A straight plan reads its meta, potentials and the chunks of rows its length needs
    // (a 2 m line: levels 0–18 of 0.1 m, the first two chunks of 10), each verified before
    // use; a longer line reads more chunks, a curved route none.
    let bytes = std::fs::read(&path).unwrap();
    let entries = sections_of(ArtifactKind::Graph, &path);
    let chunks: Vec<_> = entries.iter().filter(|e| &e.tag.name == b"strt").collect();
    assert_eq!(chunks.len(), t.rows().div_ceil(graph::STRAIGHT_CHUNK));
    let plan = |route: &str| mps(d, &["plan", "f.mpsgraph", "--route", route, "-o", "out.mpsplan"]);
    for (i, e) in entries.iter().enumerate().filter(|(_, e)| [b"strm", b"strx", b"strt"].contains(&&e.tag.name)) {
        let chunk = chunks.iter().position(|c| c.offset == e.offset);
        for at in [e.offset as usize, (e.offset + e.len) as usize - 1] {
            std::fs::write(d.join("f.mpsgraph"), flip(&bytes, at)).unwrap();
            let damaged = format!("f.mpsgraph: the {} section is damaged", e.tag);
            if chunk.is_none_or(|c| c < 2) {
                assert_bad_input(&plan("line:length=2"), &damaged);
            } else {
                let o = plan("line:length=2");
                assert_eq!(o.status.code(), Some(0), "section {i}: {}", stderr(&o));
            }
            assert_bad_input(&plan("line:length=12"), &damaged);
            let o = plan("circle:radius=2");
            assert_eq!(o.status.code(), Some(0), "section {i}: {}", stderr(&o));
            std::fs::remove_file(d.join("out.mpsplan")).unwrap();
        }
    }
}
