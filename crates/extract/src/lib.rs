//! extract: canonical clips and motion primitives (paper §3.1) into a primitive library.
//!
//! For each input clip: bring it to canonical form ([`canon`]: metres, y up, one frame
//! rate, no synthetic first frame), find the body's ground trajectory and foot contacts,
//! build the pose matrix ([`pose`]), reduce it to its principal components ([`svd`]) and
//! cut the component scores greedily into primitives that a quadratic dynamic model fits
//! ([`segment`]). The result is a [`LibraryFile`], written as a `.mpslib` artifact whose
//! fingerprint covers the input files' bytes and every parameter.
//!
//! ```no_run
//! use mps_extract::{extract, Config};
//! let files = vec![std::path::PathBuf::from("walk.bvh")];
//! let (library, fingerprint) = extract(&files, &Config::default(), &mps_model::progress::Silent).unwrap();
//! println!("{} primitives", library.primitives.len());
//! ```
#![deny(missing_docs)]

pub mod canon;
mod contacts;
pub mod pose;
pub mod segment;
pub mod svd;

use mps_model::fingerprint::{Fingerprint, FingerprintBuilder};
use mps_model::formats::library::{self, ClipFacts, ClipFile, GroundFrame, LibraryFile, PrimitiveFile};
use mps_model::formats::skeleton::{BodyFile, SkeletonFile};
use mps_model::progress::Progress;
use mps_model::{Clip, Skeleton};
use std::path::{Path, PathBuf};

pub use canon::{CanonConfig, Scale, Up};
pub use svd::{Backend, Components};

/// Every knob of extract. All of them enter the library's fingerprint.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Canonical form.
    pub canon: CanonConfig,
    /// Principal components to keep (paper's q).
    pub components: Components,
    /// Shortest primitive, frames at the canonical rate (paper's T_min).
    pub t_min: usize,
    /// Fitting threshold, relative to the clip's RMS score norm (see [`segment`]).
    pub threshold: f64,
    /// SVD backend.
    pub backend: Backend,
    /// The left and right foot joints by name (default: found by name).
    pub feet: Option<(String, String)>,
    /// Labels by clip name (`mps extract --labels`), replacing the default labels of the
    /// clips they name ([`mps_model::labels::labels_of`]); every name must be an input's.
    pub labels: Vec<(String, Vec<String>)>,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            canon: CanonConfig::default(),
            components: Components::Variance(0.9),
            t_min: 6,
            threshold: 0.15,
            backend: Backend::Nalgebra,
            feet: None,
            labels: Vec::new(),
        }
    }
}

/// The segmentation threshold of the paper preset: on the paper-analogue clips (Bandai
/// Namco walk normal and walk feminine) it gives primitives of 18.2 frames at 30 fps, the
/// paper's Table 1 having 136/7 = 19.4 and 121/8 = 15.1 (257/15 = 17.1 pooled). Of the
/// thresholds 0.05 apart, 0.35 is the one nearest the pooled length (0.30: 15.2 frames,
/// 0.40: 18.9, 0.15, the default: 9.4); docs/DECISIONS.md has the table.
pub const PAPER_THRESHOLD: f64 = 0.35;

impl Config {
    /// The paper preset (`--paper`): the segmentation threshold that gives the paper's
    /// primitive length ([`PAPER_THRESHOLD`]); everything the paper leaves open (T_min,
    /// the components kept, units, frame rate) stays as given.
    pub fn paper_preset(self) -> Config {
        Config { threshold: PAPER_THRESHOLD, ..self }
    }
}

/// Why extract failed. Each names the file(s) concerned.
#[derive(Debug, thiserror::Error)]
pub enum ExtractError {
    /// No input clips.
    #[error("no input clips: give .bvh, .gltf or .glb files or folders holding them")]
    NoInput,
    /// A clip could not be read.
    #[error("{0}")]
    Read(mps_io::Error),
    /// A clip could not be canonicalised.
    #[error("{}: {message}", path.display())]
    Clip {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A clip whose joint hierarchy differs from the first clip's.
    #[error("{} and {} have different joint hierarchies ({difference}); a library needs one hierarchy", first.display(), other.display())]
    Hierarchy {
        /// The first clip (the reference).
        first: PathBuf,
        /// The clip that differs.
        other: PathBuf,
        /// The first difference.
        difference: String,
    },
    /// A bad parameter.
    #[error("{0}")]
    Config(String),
}

/// Checks the parameters.
fn validate(cfg: &Config) -> Result<(), ExtractError> {
    let bad = |m: String| Err(ExtractError::Config(m));
    if !(cfg.canon.fps.is_finite() && cfg.canon.fps > 0.0 && cfg.canon.fps <= 1000.0) {
        return bad(format!("--fps must be in (0, 1000], got {}", cfg.canon.fps));
    }
    if cfg.t_min < 3 {
        return bad(format!("--tmin must be at least 3 frames (a quadratic has 3 parameters), got {}", cfg.t_min));
    }
    if !(cfg.threshold.is_finite() && cfg.threshold >= 0.0) {
        return bad(format!("--threshold must be a non-negative number, got {}", cfg.threshold));
    }
    match cfg.components {
        Components::Count(0) => return bad("--components must be at least 1".into()),
        Components::Variance(v) if !(v > 0.0 && v <= 1.0) => {
            return bad(format!("--variance must be in (0, 1], got {v}"))
        }
        _ => {}
    }
    if let Scale::MetresPerUnit(s) = cfg.canon.scale {
        if !(s.is_finite() && s > 0.0) {
            return bad(format!("--scale must be positive, got {s}"));
        }
    }
    if !Backend::available().contains(&cfg.backend) {
        return bad("--svd lapack needs a build with the `lapack` feature".into());
    }
    Ok(())
}

/// The library's fingerprint: the producing code ([`mps_model::build`]), the format
/// version, every parameter, and every input's clip name ([`clip_name`]: the library
/// stores it, and styles come from it) and bytes, in input order (never folders or times).
pub fn fingerprint(cfg: &Config, files: &[PathBuf], inputs: &[Vec<u8>]) -> Fingerprint {
    let hashed: Vec<(String, Fingerprint)> =
        files.iter().zip(inputs).map(|(f, b)| (clip_name(f), mps_model::fingerprint::of_bytes(b))).collect();
    fingerprint_of_hashes(cfg, &hashed)
}

/// [`fingerprint`] from each input's clip name and the blake3 of its bytes.
pub fn fingerprint_of_hashes(cfg: &Config, inputs: &[(String, Fingerprint)]) -> Fingerprint {
    let mut fp = FingerprintBuilder::new();
    fp.str("artifact", "mps library").u64("version", library::VERSION as u64);
    fp.str("code", &mps_model::build::code_id());
    fp.str("config", &format!("{cfg:?}"));
    for (name, h) in inputs {
        fp.str("name", name).fingerprint("input", h);
    }
    fp.finish()
}

/// The name a clip gets in the library: its file's stem.
pub fn clip_name(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// Reads the inputs, builds the library.
///
/// One clip at a time: a file is read, hashed, parsed and cut, and only its canonical
/// clip record is kept, so memory holds the library's frames once (as the f32 arrays of
/// its records) plus one source file and its parse.
pub fn extract(
    files: &[PathBuf],
    cfg: &Config,
    progress: &dyn Progress,
) -> Result<(LibraryFile, Fingerprint), ExtractError> {
    validate(cfg)?;
    if files.is_empty() {
        return Err(ExtractError::NoInput);
    }
    check_labels(files, cfg)?;
    progress.start("clips", files.len() as u64);
    let mut hashes = Vec::with_capacity(files.len());
    let mut builder: Option<Builder> = None;
    for path in files {
        let b = std::fs::read(path)
            .map_err(|e| ExtractError::Read(mps_io::Error::file(path, format!("cannot read: {e}"))))?;
        let clip = parse_clip(path, &b)?;
        hashes.push((clip_name(path), mps_model::fingerprint::of_bytes(&b)));
        drop(b);
        let builder = match &mut builder {
            Some(bd) => bd,
            None => builder.insert(Builder::new(path, &clip, cfg)?),
        };
        builder.add(path, &clip, hashes.last().map(|h| h.1).unwrap_or_default(), cfg)?;
        progress.advance(1);
    }
    progress.finish();
    let fp = fingerprint_of_hashes(cfg, &hashes);
    let lib = builder.ok_or(ExtractError::NoInput)?.finish(cfg)?;
    Ok((lib, fp))
}

/// Labels given (`--labels`) only for clips that are inputs.
fn check_labels(files: &[PathBuf], cfg: &Config) -> Result<(), ExtractError> {
    match cfg.labels.iter().find(|(n, _)| !files.iter().any(|f| clip_name(f) == *n)) {
        Some((name, _)) => {
            Err(ExtractError::Config(format!("labels are given for {name:?}, which is not an input clip")))
        }
        None => Ok(()),
    }
}

fn parse_clip(path: &Path, bytes: &[u8]) -> Result<Clip, ExtractError> {
    let r = match mps_io::Format::of_path(path) {
        Some(mps_io::Format::Bvh) => mps_io::bvh::parse_bvh(path, bytes),
        Some(_) => mps_io::gltf::parse_gltf(path, bytes),
        None => Err(mps_io::Error::file(path, "unknown motion format: expected a .bvh, .gltf or .glb file")),
    };
    r.map_err(ExtractError::Read)
}

/// The library from parsed clips (`bytes` are the source files, for their fingerprints).
pub fn build_library(
    files: &[PathBuf],
    clips: &[Clip],
    bytes: &[Vec<u8>],
    cfg: &Config,
    progress: &dyn Progress,
) -> Result<LibraryFile, ExtractError> {
    check_labels(files, cfg)?;
    let (Some(first), Some(reference)) = (files.first(), clips.first()) else { return Err(ExtractError::NoInput) };
    let mut builder = Builder::new(first, reference, cfg)?;
    progress.start("clips", clips.len() as u64);
    for ((path, clip), b) in files.iter().zip(clips).zip(bytes) {
        builder.add(path, clip, mps_model::fingerprint::of_bytes(b), cfg)?;
        progress.advance(1);
    }
    progress.finish();
    builder.finish(cfg)
}

/// A library being built, clip by clip: the first clip fixes the hierarchy, the hips,
/// the feet and the facing.
struct Builder {
    first: PathBuf,
    reference: Skeleton,
    hips: usize,
    feet: Option<[usize; 2]>,
    hip_joints: Option<[usize; 2]>,
    facing: pose::Facing,
    clips: Vec<ClipFile>,
    primitives: Vec<PrimitiveFile>,
    ref_skeleton: Option<Skeleton>,
}

impl Builder {
    fn new(first: &Path, reference: &Clip, cfg: &Config) -> Result<Builder, ExtractError> {
        let sk = &reference.skeleton;
        let hips = sk.hips();
        let feet = contacts::find_feet(sk, cfg.feet.as_ref())
            .map_err(|message| ExtractError::Clip { path: first.to_path_buf(), message })?;
        let hip_joints = feet.and_then(|f| sk.hip_joints(hips, f));
        let facing = match hip_joints {
            Some([left, right]) => pose::Facing::HipJoints { left, right },
            None => pose::Facing::HipsYaw { offset_rad: 0.0 },
        };
        Ok(Builder {
            first: first.to_path_buf(),
            reference: sk.clone(),
            hips,
            feet,
            hip_joints,
            facing,
            clips: Vec::new(),
            primitives: Vec::new(),
            ref_skeleton: None,
        })
    }

    /// Canonicalises and cuts one clip, keeping only its record.
    fn add(&mut self, path: &Path, clip: &Clip, source_hash: Fingerprint, cfg: &Config) -> Result<(), ExtractError> {
        if let Some(difference) = self.reference.hierarchy_difference(&clip.skeleton) {
            return Err(ExtractError::Hierarchy { first: self.first.clone(), other: path.to_path_buf(), difference });
        }
        let clip_err = |message: String| ExtractError::Clip { path: path.to_path_buf(), message };
        let (hips, feet) = (self.hips, self.feet);
        let ci = self.clips.len();
        let canon = canon::canonicalize(clip, &cfg.canon).map_err(clip_err)?;
        let c = &canon.clip;
        let ref_skeleton = self.ref_skeleton.get_or_insert_with(|| c.skeleton.clone());
        let ground = pose::ground_track(c, hips, self.facing);
        let height = mps_model::units::standing_height(c);
        let (m, dims) = pose::pose_matrix(c, hips, &ground, height);
        let matrix = ndarray::Array2::from_shape_vec((c.frames(), dims), m).map_err(|e| clip_err(e.to_string()))?;
        let principal = svd::principal(matrix.view(), cfg.components, cfg.backend).map_err(clip_err)?;
        let q = principal.scores.ncols();
        let scores: Vec<f64> = principal.scores.iter().copied().collect();
        let threshold = cfg.threshold * segment::score_scale(&scores, q);
        for s in segment::segment(&scores, q, cfg.t_min, threshold) {
            self.primitives.push(PrimitiveFile {
                clip: ci as u32,
                start: s.start as u32,
                end: s.end as u32,
                fit_error: s.error as f32,
            });
        }
        let flags = match feet {
            Some(f) => contacts::contact_flags(c, f),
            None => vec![0; c.frames()],
        };
        let mut record = clip_file(path, c, &canon, source_hash, clip, &ground, flags);
        if let Some((_, labels)) = cfg.labels.iter().find(|(n, _)| *n == record.name) {
            record.labels = labels.clone();
        }
        let feet32 = feet.map(|f| [f[0] as u32, f[1] as u32]);
        record.facts =
            ClipFacts::of(ref_skeleton, hips, feet32, cfg.canon.fps, &record.translations, &record.rotations);
        self.clips.push(record);
        Ok(())
    }

    fn finish(self, cfg: &Config) -> Result<LibraryFile, ExtractError> {
        let skeleton = self.ref_skeleton.map(|s| SkeletonFile::from_skeleton(&s)).ok_or(ExtractError::NoInput)?;
        Ok(LibraryFile {
            body: BodyFile {
                skeleton,
                fps: cfg.canon.fps,
                hips: self.hips as u32,
                hip_joints: self.hip_joints.map(|h| [h[0] as u32, h[1] as u32]),
                feet: self.feet.map(|f| [f[0] as u32, f[1] as u32]),
            },
            params: params(cfg),
            clips: self.clips,
            primitives: self.primitives,
        })
    }
}

fn clip_file(
    path: &Path,
    c: &Clip,
    canon: &canon::Canonical,
    source_hash: Fingerprint,
    source: &Clip,
    ground: &[pose::Ground],
    contacts: Vec<u8>,
) -> ClipFile {
    let f32x3 = |v: mps_model::DVec3| [v.x as f32, v.y as f32, v.z as f32];
    let name = clip_name(path);
    ClipFile {
        labels: mps_model::labels::labels_of(&name),
        name,
        source_fingerprint: source_hash.0,
        source_frames: source.frames() as u32,
        skipped_frames: canon.skipped as u32,
        source_fps: source.fps(),
        metres_per_unit: canon.metres_per_unit,
        frames: c.frames() as u32,
        translations: c.all_translations().iter().map(|t| f32x3(*t)).collect(),
        rotations: c.all_rotations().iter().map(|q| [q.x as f32, q.y as f32, q.z as f32, q.w as f32]).collect(),
        ground: ground
            .iter()
            .map(|g| GroundFrame {
                x: g.x as f32,
                z: g.z as f32,
                heading_rad: g.heading_rad as f32,
                height_m: g.height_m as f32,
            })
            .collect(),
        contacts,
        facts: ClipFacts::default(),
    }
}

/// The settings as `mps inspect` shows them, in the command line's words.
fn params(cfg: &Config) -> Vec<(String, String)> {
    let kv = |k: &str, v: String| (k.to_string(), v);
    vec![
        kv("fps", cfg.canon.fps.to_string()),
        kv(
            "scale",
            match cfg.canon.scale {
                Scale::Auto => "auto".into(),
                Scale::MetresPerUnit(m) => format!("{m} m per unit"),
            },
        ),
        kv(
            "up",
            match cfg.canon.up {
                Up::Auto => "auto",
                Up::Y => "y",
                Up::Z => "z",
            }
            .into(),
        ),
        kv("skip_frames", cfg.canon.skip_frames.map_or("auto".into(), |n| n.to_string())),
        kv(
            "components",
            match cfg.components {
                Components::Count(n) => n.to_string(),
                Components::Variance(v) => format!("explaining {v} of the variance"),
            },
        ),
        kv("tmin", cfg.t_min.to_string()),
        kv("threshold", cfg.threshold.to_string()),
        kv(
            "svd",
            match cfg.backend {
                Backend::Nalgebra => "nalgebra",
                Backend::Lapack => "lapack",
            }
            .into(),
        ),
    ]
}
