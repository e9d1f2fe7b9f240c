//! Mutation fuzzing of every reader of outside bytes: the BVH reader, the glTF/GLB reader
//! and the artifact reader (header checks, bincode decode, validation), with proptest.
//!
//! Seeds are real files: the fixture walk (and, with the shared mocap folder, a CMU and a
//! Bandai Namco clip) cut to 40 frames, the GLB the writer makes of them, and the
//! committed artifacts of `fixtures/compat/`. Each case applies one to six mutations
//! (bit flips, truncation, insertion or overwrite with tokens that matter to the grammar,
//! deletion, duplication of a slice; for glTF also numbers of the JSON replaced by
//! hostile ones; for artifacts also payload damage behind recomputed checksums, so that
//! decoding and validation are reached) and checks that the reader returns without a
//! panic, within 10 s, and that the memory it allocates at its peak stays within a
//! bound proportional to the input (a counting global allocator, per thread).
//!
//! `cargo test` runs 1,000 cases per reader from a fixed seed. `MPS_FUZZ_CASES=N` runs N
//! per reader from a random seed (the long runs recorded in docs/ROBUSTNESS.md):
//! `MPS_FUZZ_CASES=20000 cargo test --release -p mps-io --test fuzz_readers -- --nocapture`

use mps_model::artifact::{decode_header, encode_artifact, ArtifactKind, HEADER_LEN};
use mps_model::formats::{graph::GraphFile, library::LibraryFile, plan::PlanFile};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------
// A global allocator that counts, per thread, the bytes live and their peak.

struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn track(delta: isize) {
    let _ = LIVE.try_with(|live| {
        let now = live.get() + delta;
        live.set(now);
        let _ = PEAK.try_with(|peak| peak.set(peak.get().max(now)));
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            track(layout.size() as isize);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        track(-(layout.size() as isize));
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            track(new_size as isize - layout.size() as isize);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Runs `f`, returning its result and the most bytes it had allocated at once.
fn peak_during<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    let r = f();
    let peak = PEAK.with(Cell::get) - base;
    (r, peak.max(0) as usize)
}

// ---------------------------------------------------------------------------------------
// Mutations.

/// Tokens that mean something to one of the grammars, or to number parsing.
const TOKENS: &[&[u8]] = &[
    b"nan",
    b"inf",
    b"-inf",
    b"-1",
    b"0",
    b"1e999",
    b"-0",
    b".",
    b"e",
    b"-",
    b"+",
    b"99999999999999999999",
    b"4294967296",
    b"1000000000",
    b"18446744073709551615",
    b"{",
    b"}",
    b"\n",
    b"\r\n",
    b" ",
    b"\t",
    b"\0",
    b"\xff\xfe",
    b"\xef\xbb\xbf",
    b"ROOT R\n{\nOFFSET 0 0 0\n",
    b"JOINT J\n{\nOFFSET 0 1 0\n",
    b"End Site\n{\nOFFSET 0 0 0\n}\n",
    b"CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
    b"CHANNELS 0",
    b"MOTION\n",
    b"Frames: 1000000000\n",
    b"Frame Time: 0\n",
    b"HIERARCHY\n",
    b"\"",
    b":",
    b",",
    b"[",
    b"]",
    b"null",
    b"true",
    b"\"bufferView\":0",
    b"\"count\":1e9",
    b"\"children\":[0]",
    b"\"byteOffset\":4294967295",
    b"\"uri\":\"x.bin\"",
];

#[derive(Debug, Clone)]
enum Mutation {
    Flip(Index, u8),
    Truncate(Index),
    Insert(Index, usize),
    Overwrite(Index, usize),
    Delete(Index, u16),
    Duplicate(Index, u16),
    /// The first digit at or after a position replaced by another: the file stays
    /// well-formed, only its values change (so that valid files reach clip building).
    Digit(Index, u8),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let token = 0..TOKENS.len();
    prop_oneof![
        3 => (any::<Index>(), 0u8..8).prop_map(|(i, b)| Mutation::Flip(i, b)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
        3 => (any::<Index>(), token.clone()).prop_map(|(i, t)| Mutation::Insert(i, t)),
        3 => (any::<Index>(), token).prop_map(|(i, t)| Mutation::Overwrite(i, t)),
        1 => (any::<Index>(), 1u16..400).prop_map(|(i, n)| Mutation::Delete(i, n)),
        1 => (any::<Index>(), 1u16..2000).prop_map(|(i, n)| Mutation::Duplicate(i, n)),
        6 => (any::<Index>(), 0u8..10).prop_map(|(i, d)| Mutation::Digit(i, d)),
    ]
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..=6)
}

/// Applies the mutations to bytes `b` from `range.start` on (a header may be spared).
fn mutate(b: &mut Vec<u8>, ms: &[Mutation], from: usize) {
    for m in ms {
        if b.len() <= from {
            return;
        }
        let at = |i: &Index, len: usize| from + i.index(len - from);
        match m {
            Mutation::Flip(i, bit) => {
                let p = at(i, b.len());
                b[p] ^= 1 << bit;
            }
            Mutation::Truncate(i) => b.truncate(at(i, b.len())),
            Mutation::Insert(i, t) => {
                let p = at(i, b.len());
                b.splice(p..p, TOKENS[*t].iter().copied());
            }
            Mutation::Overwrite(i, t) => {
                let p = at(i, b.len());
                let end = (p + TOKENS[*t].len()).min(b.len());
                b.splice(p..end, TOKENS[*t].iter().copied());
            }
            Mutation::Delete(i, n) => {
                let p = at(i, b.len());
                let end = (p + *n as usize).min(b.len());
                b.drain(p..end);
            }
            Mutation::Digit(i, d) => {
                let p = at(i, b.len());
                if let Some(q) = b[p..].iter().position(u8::is_ascii_digit) {
                    b[p + q] = b'0' + d;
                }
            }
            Mutation::Duplicate(i, n) => {
                let p = at(i, b.len());
                let end = (p + *n as usize).min(b.len());
                let copy = b[p..end].to_vec();
                b.splice(p..p, copy);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Seeds.

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A BVH file cut to its first `frames` frame lines (the `Frames:` count fixed).
fn first_frames(text: &str, frames: usize) -> String {
    let motion = text.find("MOTION").expect("a BVH seed has MOTION");
    let (head, rest) = text.split_at(motion);
    let lines: Vec<&str> = rest.lines().collect();
    let (header, body) = lines.split_at(3);
    let kept: Vec<&str> = body.iter().copied().filter(|l| !l.trim().is_empty()).take(frames).collect();
    let mut out = String::from(head);
    for l in header {
        match l.trim_start().starts_with("Frames") {
            true => out.push_str(&format!("Frames: {}\n", kept.len())),
            false => out.push_str(&format!("{l}\n")),
        }
    }
    for l in kept {
        out.push_str(l);
        out.push('\n');
    }
    out
}

fn bvh_seeds() -> Vec<Vec<u8>> {
    let mut files = vec![repo().join("fixtures/walks/walk_normal.bvh")];
    if let Some(m) = mps_io::mocap_dir() {
        // A 120 fps CMU clip and the paper's "Normal Walk" analogue.
        files.push(m.join("cmu_cgspeed_max/131_01.bvh"));
        files.push(m.join("bandai_namco_1/dataset-1_walk_normal_001.bvh"));
    }
    files.iter().map(|f| first_frames(&std::fs::read_to_string(f).unwrap(), 40).into_bytes()).collect()
}

fn glb_seeds() -> Vec<Vec<u8>> {
    bvh_seeds()
        .iter()
        .map(|b| mps_io::gltf::write_glb(&mps_io::bvh::parse_bvh(Path::new("seed.bvh"), b).unwrap(), 0.01))
        .collect()
}

/// The JSON and BIN chunks of a GLB made by the writer.
fn glb_chunks(glb: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let bin = glb.get(28 + json_len..).unwrap_or_default().to_vec();
    (json, bin)
}

/// A GLB of a JSON document and a BIN chunk.
fn glb_of(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut js = serde_json::to_vec(json).unwrap();
    js.resize(js.len().div_ceil(4) * 4, b' ');
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

/// Numbers that break counts, offsets, indices and strides.
const HOSTILE_NUMBERS: &[f64] = &[0.0, -1.0, 1.0, 3.0, 7.0, 0.5, 1e9, 4294967295.0, 4294967296.0, 1e300, 5126.0];

/// Every number in a JSON value, as a mutable reference, in document order.
fn numbers(v: &mut serde_json::Value, out: &mut Vec<*mut serde_json::Value>) {
    match v {
        serde_json::Value::Number(_) => out.push(v as *mut _),
        serde_json::Value::Array(a) => a.iter_mut().for_each(|x| numbers(x, out)),
        serde_json::Value::Object(o) => o.values_mut().for_each(|x| numbers(x, out)),
        _ => {}
    }
}

/// Replaces the numbers picked by `picks` with hostile ones.
fn hostile_json(json: &serde_json::Value, picks: &[(Index, usize)]) -> serde_json::Value {
    let mut doc = json.clone();
    let mut slots = Vec::new();
    numbers(&mut doc, &mut slots);
    for (i, n) in picks {
        if slots.is_empty() {
            break;
        }
        let slot = slots[i.index(slots.len())];
        // SAFETY: the pointers point into `doc`, which is not otherwise touched here.
        unsafe { *slot = serde_json::json!(HOSTILE_NUMBERS[*n]) };
    }
    doc
}

fn compat(kind: ArtifactKind) -> Vec<u8> {
    std::fs::read(repo().join("fixtures/compat").join(format!("walk.{}", kind.extension()))).unwrap()
}

/// The previous versions' samples (library v1, graph v2: one bincode payload each).
fn previous(kind: ArtifactKind) -> Vec<u8> {
    let dir = if kind == ArtifactKind::Library { "fixtures/compat/v1" } else { "fixtures/compat/v2" };
    std::fs::read(repo().join(dir).join(format!("walk.{}", kind.extension()))).unwrap()
}

/// Makes every checksum of a sectioned artifact valid again after its sections were
/// damaged: each section's blake3 in the table (entries whose range lies outside the
/// file are left), then the table's in the header, then the header's own.
fn resign_sectioned(b: &mut [u8]) {
    let table = HEADER_LEN;
    let Some(n) = b.get(table..table + 8).map(|c| u64::from_le_bytes(c.try_into().unwrap()) as usize) else { return };
    let Some(table_end) = n.checked_mul(56).and_then(|x| x.checked_add(table + 8)).filter(|&e| e <= b.len()) else {
        return;
    };
    for i in 0..n {
        let e = table + 8 + 56 * i;
        let off = u64::from_le_bytes(b[e + 8..e + 16].try_into().unwrap()) as usize;
        let len = u64::from_le_bytes(b[e + 16..e + 24].try_into().unwrap()) as usize;
        if let Some(bytes) = off.checked_add(len).and_then(|end| b.get(off..end)) {
            let sum = *blake3::hash(bytes).as_bytes();
            b[e + 24..e + 56].copy_from_slice(&sum);
        }
    }
    let sum = *blake3::hash(&b[table..table_end]).as_bytes();
    b[88..120].copy_from_slice(&sum);
    let h = *blake3::hash(&b[..120]).as_bytes();
    b[120..128].copy_from_slice(&h[..8]);
}

// ---------------------------------------------------------------------------------------
// The runs.

/// Cases per reader: `MPS_FUZZ_CASES`, else 1,000 from a fixed seed.
fn runner() -> (TestRunner, u32) {
    let long = std::env::var("MPS_FUZZ_CASES").ok().and_then(|v| v.parse::<u32>().ok());
    let cases = long.unwrap_or(1000);
    let config = Config { cases, failure_persistence: None, max_shrink_iters: 2000, ..Config::default() };
    let runner = match long {
        Some(_) => TestRunner::new(config),
        None => TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha)),
    };
    (runner, cases)
}

/// Checks one case: no panic (proptest catches it), bounded time and memory.
fn check_bounds(what: &str, len: usize, elapsed: Duration, peak: usize, per_byte: usize) -> Result<(), TestCaseError> {
    prop_assert!(elapsed < Duration::from_secs(10), "{what}: {len} bytes took {elapsed:?}");
    let bound = per_byte * len + (16 << 20);
    prop_assert!(peak <= bound, "{what}: {len} bytes allocated {peak} bytes at peak (bound {bound})");
    Ok(())
}

fn report(what: &str, cases: u32, started: Instant, outcomes: &[usize; 2]) {
    eprintln!(
        "fuzz {what}: {cases} cases in {:.1} s ({} read, {} refused)",
        started.elapsed().as_secs_f64(),
        outcomes[0],
        outcomes[1]
    );
}

#[test]
fn bvh_reader_survives_mutated_real_clips() {
    let seeds = bvh_seeds();
    let (mut runner, cases) = runner();
    let started = Instant::now();
    let outcomes = std::cell::RefCell::new([0usize; 2]);
    runner
        .run(&(0..seeds.len(), mutations()), |(s, ms)| {
            let mut b = seeds[s].clone();
            mutate(&mut b, &ms, 0);
            let t = Instant::now();
            let (r, peak) = peak_during(|| mps_io::bvh::parse_bvh(Path::new("fuzz.bvh"), &b));
            outcomes.borrow_mut()[r.is_err() as usize] += 1;
            if let Err(e) = &r {
                prop_assert!(e.line.is_some(), "a BVH error without a line: {e}");
            }
            check_bounds("bvh", b.len(), t.elapsed(), peak, 128)
        })
        .unwrap();
    report("bvh", cases, started, &outcomes.borrow());
}

#[test]
fn gltf_reader_survives_mutated_glb_bytes_and_hostile_numbers() {
    let seeds = glb_seeds();
    let chunks: Vec<_> = seeds.iter().map(|g| glb_chunks(g)).collect();
    let (mut runner, cases) = runner();
    let started = Instant::now();
    let outcomes = std::cell::RefCell::new([0usize; 2]);
    let picks = prop::collection::vec((any::<Index>(), 0..HOSTILE_NUMBERS.len()), 1..4);
    runner
        .run(&(0..seeds.len(), any::<bool>(), mutations(), picks), |(s, structured, ms, picks)| {
            let b = match structured {
                true => glb_of(&hostile_json(&chunks[s].0, &picks), &chunks[s].1),
                false => {
                    let mut b = seeds[s].clone();
                    mutate(&mut b, &ms, 0);
                    b
                }
            };
            let t = Instant::now();
            let (r, peak) = peak_during(|| mps_io::gltf::parse_gltf(Path::new("fuzz.glb"), &b));
            outcomes.borrow_mut()[r.is_err() as usize] += 1;
            check_bounds("glb", b.len(), t.elapsed(), peak, 512)
        })
        .unwrap();
    report("glb", cases, started, &outcomes.borrow());
}

/// Reads an artifact as its loader does (from a file: the sectioned formats are
/// memory-mapped), then uses it as consumers do.
fn read_artifact(kind: ArtifactKind, bytes: &[u8]) -> Result<(), String> {
    let path = std::env::temp_dir().join(format!("mps-fuzz-{}.artifact", std::process::id()));
    std::fs::write(&path, bytes).map_err(|e| e.to_string())?;
    let r = use_artifact(kind, &path);
    let _ = std::fs::remove_file(&path);
    r
}

fn use_artifact(kind: ArtifactKind, path: &Path) -> Result<(), String> {
    let err = |e: mps_model::artifact::ArtifactError| e.to_string();
    match kind {
        ArtifactKind::Library => {
            let (_, lib) = LibraryFile::load(path).map_err(err)?;
            let skeleton = lib.reference_skeleton()?;
            for c in &lib.clips {
                c.to_clip(&skeleton, lib.body.fps)?;
            }
        }
        ArtifactKind::Graph => {
            let (_, g) = GraphFile::load(path).map_err(err)?;
            for i in 0..g.vertices.len() {
                let (t, w) = g.successors(i);
                assert_eq!(t.len(), w.len());
            }
            // The partial loads check what they read as well.
            GraphFile::load_with(path, mps_model::formats::graph::Frames::None).map_err(err)?;
            GraphFile::load_for_assembly(path, &[0]).map_err(err)?;
        }
        ArtifactKind::Plan => {
            PlanFile::load(path).map_err(err)?;
        }
    }
    Ok(())
}

#[test]
fn artifact_reader_survives_damage_behind_valid_checksums() {
    let mut seeds: Vec<(ArtifactKind, Vec<u8>)> = ArtifactKind::ALL.iter().map(|&k| (k, compat(k))).collect();
    seeds.extend([ArtifactKind::Library, ArtifactKind::Graph].map(|k| (k, previous(k))));
    for (kind, b) in &seeds {
        read_artifact(*kind, b).unwrap_or_else(|e| panic!("the {kind} seed does not read: {e}"));
    }
    let (mut runner, cases) = runner();
    let started = Instant::now();
    let outcomes = std::cell::RefCell::new([0usize; 2]);
    runner
        .run(&(0..seeds.len(), 0u8..4, mutations()), |(s, mode, ms)| {
            let (kind, good) = &seeds[s];
            let b = match mode {
                // Raw damage anywhere (the checksums should catch it).
                0 => {
                    let mut b = good.clone();
                    mutate(&mut b, &ms, 0);
                    b
                }
                // Payload damage re-wrapped with a valid header: decode and validate.
                // (Sectioned files: damage after the table, every checksum made valid again.)
                _ => {
                    let h = decode_header(Path::new("seed"), good).unwrap();
                    let sectioned =
                        matches!((kind, h.format_version), (ArtifactKind::Library, 2) | (ArtifactKind::Graph, 3));
                    if sectioned {
                        let n = u64::from_le_bytes(good[HEADER_LEN..HEADER_LEN + 8].try_into().unwrap()) as usize;
                        let start = HEADER_LEN + 8 + 56 * n;
                        let mut rest = good[start..].to_vec();
                        mutate(&mut rest, &ms, 0);
                        let mut b = [&good[..start], rest.as_slice()].concat();
                        // Keep the header's length right, or the damage never gets past it.
                        let len = (b.len() - HEADER_LEN) as u64;
                        b[80..88].copy_from_slice(&len.to_le_bytes());
                        resign_sectioned(&mut b);
                        b
                    } else {
                        let mut payload = good[HEADER_LEN..].to_vec();
                        mutate(&mut payload, &ms, 0);
                        encode_artifact(*kind, h.format_version, &h.fingerprint, &payload)
                    }
                }
            };
            let t = Instant::now();
            let (r, peak) = peak_during(|| read_artifact(*kind, &b));
            outcomes.borrow_mut()[r.is_err() as usize] += 1;
            check_bounds("artifact", b.len(), t.elapsed(), peak, 64)
        })
        .unwrap();
    report("artifact", cases, started, &outcomes.borrow());
}
