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
        ArtifactKind::Library => library::OLDEST_READ,
        ArtifactKind::Graph => graph::OLDEST_READ,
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
    for kind in ArtifactKind::ALL {
        let good = std::fs::read(compat(kind)).unwrap();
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
        // Bit flips: every bit of the header, 600 payload offsets (cycling through bits).
        let header_bits = (0..HEADER_LEN).flat_map(|b| (0..8).map(move |bit| (b, bit)));
        let payload_bits = spread(HEADER_LEN..len, 600).into_iter().enumerate().map(|(i, b)| (b, i % 8));
        for (byte, bit) in header_bits.chain(payload_bits) {
            let mut d = good.clone();
            d[byte] ^= 1 << bit;
            let want = match byte {
                b if b < 8 => "magic",
                b if b < HEADER_LEN => "header checksum",
                _ => "payload checksum",
            };
            assert_eq!(damage_class(kind, &file, &d), want, "{kind} flip at {byte}.{bit}");
            checked += 1;
        }
    }
    eprintln!("{checked} damaged artifacts checked");
    assert!(checked > 5000);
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
        "is library format v{}, this build reads v{}: rebuild it with `mps extract`",
        library::VERSION + 1,
        library::VERSION
    );
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("a.mpslib", lib[..lib.len() / 2].to_vec(), "truncated: the header promises"),
        ("b.mpslib", lib[..40].to_vec(), "truncated: 40 bytes is shorter than the 128-byte header"),
        ("c.mpslib", flip(&lib, 20), "the header is damaged (checksum mismatch); rebuild the file"),
        (
            "d.mpslib",
            flip(&lib, lib.len() - 7),
            "the payload is damaged (checksum mismatch); rebuild it with `mps extract`",
        ),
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
    std::fs::write(d.join("f.mpsgraph"), flip(&gr, gr.len() / 3)).unwrap();
    std::fs::write(d.join("v0.mpsgraph"), rewrapped(ArtifactKind::Graph, ArtifactKind::Graph, 0)).unwrap();
    std::fs::write(d.join("t.mpsplan"), &pl[..pl.len() - 1]).unwrap();
    std::fs::write(d.join("f.mpsplan"), flip(&pl, HEADER_LEN + 5)).unwrap();
    std::fs::write(d.join("v9.mpsplan"), rewrapped(ArtifactKind::Plan, ArtifactKind::Plan, 9)).unwrap();
    std::fs::write(d.join("good.mpsgraph"), &gr).unwrap();
    std::fs::write(d.join("good.mpsplan"), &pl).unwrap();
    let plan = |g: &'static str| vec!["plan", g, "--route", "line:length=2", "-o", "out.mpsplan"];
    assert_bad_input(&mps(d, &plan("t.mpsgraph")), "t.mpsgraph: truncated: the header promises");
    assert_bad_input(&mps(d, &plan("f.mpsgraph")), "f.mpsgraph: the payload is damaged");
    assert_bad_input(
        &mps(d, &plan("v0.mpsgraph")),
        &format!("v0.mpsgraph: is graph format v0, this build reads v{}: rebuild it with `mps graph`", graph::VERSION),
    );
    let assemble = |p: &'static str, g: &'static str| vec!["assemble", p, "--graph", g, "-o", "out.bvh"];
    assert_bad_input(&mps(d, &assemble("t.mpsplan", "good.mpsgraph")), "t.mpsplan: truncated");
    assert_bad_input(&mps(d, &assemble("f.mpsplan", "good.mpsgraph")), "f.mpsplan: the payload is damaged");
    assert_bad_input(
        &mps(d, &assemble("v9.mpsplan", "good.mpsgraph")),
        &format!("v9.mpsplan: is plan format v9, this build reads v{}: rebuild it with `mps plan`", plan::VERSION),
    );
    assert_bad_input(&mps(d, &assemble("good.mpsplan", "f.mpsgraph")), "f.mpsgraph: the payload is damaged");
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
    // Library v1 and graph v2 (before labels) read with the default labels of their
    // clips' names, and plan as they did: the committed plan again, step for step.
    assert_eq!((gh.format_version, plan::VERSION), (2, 2));
    assert_eq!(g_file.clips[0].labels, ["walk", "normal"]);
    let (lh, lib) = library::LibraryFile::load(&compat(ArtifactKind::Library)).unwrap();
    assert_eq!(
        (lh.format_version, lib.clips[0].labels.as_slice()),
        (1, ["walk".to_string(), "normal".into()].as_slice())
    );
    let o = mps(d, &["plan", g.to_str().unwrap(), "--route", &plan.route, "-o", "again.mpsplan", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, again) = plan::PlanFile::load(&d.join("again.mpsplan")).unwrap();
    assert_eq!(again.steps, plan.steps);
    assert_eq!((again.cost, again.frames, again.end_s_m), (plan.cost, plan.frames, plan.end_s_m));
    // A graph built from the v1 library now is v3, and keeps the labels.
    let l = compat(ArtifactKind::Library);
    let o = mps(d, &["graph", l.to_str().unwrap(), "-o", "new.mpsgraph", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (nh, ng) = graph::GraphFile::load(&d.join("new.mpsgraph")).unwrap();
    assert_eq!((nh.format_version, ng.clips[0].labels.as_slice()), (graph::VERSION, g_file.clips[0].labels.as_slice()));
}
