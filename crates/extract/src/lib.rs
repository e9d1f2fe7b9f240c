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
use mps_model::formats::library::{self, ClipFile, GroundFrame, LibraryFile, PrimitiveFile};
use mps_model::formats::skeleton::SkeletonFile;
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

/// The library's fingerprint: the format version, every parameter and every input's
/// bytes in input order (never paths or times).
pub fn fingerprint(cfg: &Config, inputs: &[Vec<u8>]) -> Fingerprint {
    let mut fp = FingerprintBuilder::new();
    fp.str("artifact", "mps library").u64("version", library::VERSION as u64);
    fp.str("config", &format!("{cfg:?}"));
    for bytes in inputs {
        fp.fingerprint("input", &mps_model::fingerprint::of_bytes(bytes));
    }
    fp.finish()
}

/// Reads the inputs, builds the library.
pub fn extract(
    files: &[PathBuf],
    cfg: &Config,
    progress: &dyn Progress,
) -> Result<(LibraryFile, Fingerprint), ExtractError> {
    validate(cfg)?;
    if files.is_empty() {
        return Err(ExtractError::NoInput);
    }
    progress.start("reading", files.len() as u64);
    let mut bytes = Vec::with_capacity(files.len());
    let mut clips = Vec::with_capacity(files.len());
    for path in files {
        let b = std::fs::read(path)
            .map_err(|e| ExtractError::Read(mps_io::Error::file(path, format!("cannot read: {e}"))))?;
        clips.push(parse_clip(path, &b)?);
        bytes.push(b);
        progress.advance(1);
    }
    progress.finish();
    let fp = fingerprint(cfg, &bytes);
    let lib = build_library(files, &clips, &bytes, cfg, progress)?;
    Ok((lib, fp))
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
    let reference = &clips[0];
    for (path, c) in files.iter().zip(clips).skip(1) {
        if let Some(difference) = reference.skeleton.hierarchy_difference(&c.skeleton) {
            return Err(ExtractError::Hierarchy { first: files[0].clone(), other: path.clone(), difference });
        }
    }
    let clip_err = |path: &Path, message: String| ExtractError::Clip { path: path.to_path_buf(), message };
    let sk = &reference.skeleton;
    let hips = sk.hips();
    let feet = contacts::find_feet(sk, cfg.feet.as_ref()).map_err(|m| clip_err(&files[0], m))?;
    let hip_joints = feet.and_then(|f| sk.hip_joints(hips, f));
    let facing = match hip_joints {
        Some([left, right]) => pose::Facing::HipJoints { left, right },
        None => pose::Facing::HipsYaw { offset_rad: 0.0 },
    };
    let stem = |p: &Path| p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if let Some((name, _)) = cfg.labels.iter().find(|(n, _)| !files.iter().any(|f| stem(f) == *n)) {
        return Err(ExtractError::Config(format!("labels are given for {name:?}, which is not an input clip")));
    }
    let mut out_clips = Vec::with_capacity(clips.len());
    let mut primitives = Vec::new();
    let mut ref_skeleton: Option<Skeleton> = None;
    progress.start("clips", clips.len() as u64);
    for (ci, (path, clip)) in files.iter().zip(clips).enumerate() {
        let canon = canon::canonicalize(clip, &cfg.canon).map_err(|m| clip_err(path, m))?;
        let c = &canon.clip;
        if ref_skeleton.is_none() {
            ref_skeleton = Some(c.skeleton.clone());
        }
        let ground = pose::ground_track(c, hips, facing);
        let height = mps_model::units::standing_height(c);
        let (m, dims) = pose::pose_matrix(c, hips, &ground, height);
        let matrix =
            ndarray::Array2::from_shape_vec((c.frames(), dims), m).map_err(|e| clip_err(path, e.to_string()))?;
        let principal = svd::principal(matrix.view(), cfg.components, cfg.backend).map_err(|m| clip_err(path, m))?;
        let q = principal.scores.ncols();
        let scores: Vec<f64> = principal.scores.iter().copied().collect();
        let threshold = cfg.threshold * segment::score_scale(&scores, q);
        for s in segment::segment(&scores, q, cfg.t_min, threshold) {
            primitives.push(PrimitiveFile {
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
        let mut file = clip_file(path, c, &canon, &bytes[ci], clip, &ground, flags);
        if let Some((_, labels)) = cfg.labels.iter().find(|(n, _)| *n == file.name) {
            file.labels = labels.clone();
        }
        out_clips.push(file);
        progress.advance(1);
    }
    progress.finish();
    let skeleton = ref_skeleton.map(|s| SkeletonFile::from_skeleton(&s)).ok_or(ExtractError::NoInput)?;
    Ok(LibraryFile {
        skeleton,
        fps: cfg.canon.fps,
        hips: hips as u32,
        hip_joints: hip_joints.map(|h| [h[0] as u32, h[1] as u32]),
        feet: feet.map(|f| [f[0] as u32, f[1] as u32]),
        params: params(cfg),
        clips: out_clips,
        primitives,
    })
}

fn clip_file(
    path: &Path,
    c: &Clip,
    canon: &canon::Canonical,
    bytes: &[u8],
    source: &Clip,
    ground: &[pose::Ground],
    contacts: Vec<u8>,
) -> ClipFile {
    let f32x3 = |v: mps_model::DVec3| [v.x as f32, v.y as f32, v.z as f32];
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    ClipFile {
        labels: mps_model::labels::labels_of(&name),
        name,
        source_fingerprint: mps_model::fingerprint::of_bytes(bytes).0,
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
    }
}

fn params(cfg: &Config) -> Vec<(String, String)> {
    let kv = |k: &str, v: String| (k.to_string(), v);
    vec![
        kv("fps", cfg.canon.fps.to_string()),
        kv("scale", format!("{:?}", cfg.canon.scale)),
        kv("up", format!("{:?}", cfg.canon.up)),
        kv("skip_frames", format!("{:?}", cfg.canon.skip_frames)),
        kv("components", format!("{:?}", cfg.components)),
        kv("tmin", cfg.t_min.to_string()),
        kv("threshold", cfg.threshold.to_string()),
        kv("svd", format!("{:?}", cfg.backend)),
    ]
}
