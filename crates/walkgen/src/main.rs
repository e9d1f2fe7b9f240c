//! `walkgen`: procedural walks written as BVH files (metres, y up, facing +z).
//!
//! ```text
//! walkgen demo -o DIR                                   # the demo library (8 walks)
//! walkgen library --clips N --seconds S --seed K -o DIR # N random clips
//! walkgen clip [--speed V --turn-rate W ...] -o FILE.bvh
//! walkgen tile --copies N --seed K -o DIR CLIP_OR_DIR...   # varied copies of real clips
//! ```
//!
//! The binary is glue: the gaits are made by the `mps_walkgen` library and written by
//! `mps_io::bvh`. Exit codes: 0 success, 2 bad usage or a failed write, with one
//! `error:` line on stderr.

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use mps_model::Clip;
use mps_walkgen::tile::TileSpec;
use mps_walkgen::{GaitParams, LibrarySpec, Style};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(name = "walkgen", version, about = "Procedural walks and runs on a 1.75 m skeleton, written as BVH files")]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Print nothing but errors.
    #[arg(short, long, global = true)]
    quiet: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Write the demo library (8 walks of 5–8 s at 30 fps) into a folder.
    Demo {
        /// The folder (created if missing).
        #[arg(short, long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Write a library of random walks (and optionally runs) into a folder.
    Library(LibraryArgs),
    /// Write one clip.
    Clip(ClipArgs),
    /// Write N slightly varied copies of every given clip (per-joint rotation offsets and
    /// a time warp, like repeated takes), as STEM_KK.bvh.
    Tile(TileArgs),
}

#[derive(Args)]
struct TileArgs {
    /// Copies of each clip (numbered 0..N-1, every one varied; the original is not among
    /// them).
    #[arg(long, default_value_t = 20)]
    copies: usize,
    /// Seed of the tiled library; copy k of a clip depends only on the seed, the clip's
    /// file stem and k.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Mean per-joint rotation offset in degrees (each joint's is 0.5–1.5 times this).
    #[arg(long, default_value_t = 1.5)]
    angle: f64,
    /// Largest relative speed change: each copy plays at a speed uniform in
    /// [1 - WARP, 1 + WARP].
    #[arg(long, default_value_t = 0.1)]
    warp: f64,
    /// The folder (created if missing).
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
    /// BVH, glTF or GLB files, or folders (every .bvh below them).
    #[arg(required = true, value_name = "CLIP_OR_DIR")]
    inputs: Vec<PathBuf>,
}

#[derive(Args)]
struct LibraryArgs {
    /// Number of clips.
    #[arg(long, default_value_t = 100)]
    clips: usize,
    /// Mean clip length in seconds (each clip is 0.75–1.25 times this).
    #[arg(long, default_value_t = 6.0)]
    seconds: f64,
    /// Seed of the library; clip i depends only on the seed and i.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Make about 15% of the clips runs (2.6–3.4 m/s).
    #[arg(long)]
    runs: bool,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// The folder (created if missing).
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
}

#[derive(Clone, Copy, ValueEnum)]
enum StyleName {
    /// An ordinary walk.
    Walk,
    /// Feet on one line, more hip roll and sway.
    Feminine,
    /// Bent elbows, high knees.
    Run,
}

#[derive(Args)]
struct ClipArgs {
    /// Run instead of walking.
    #[arg(long)]
    run: bool,
    /// Speed in m/s [default: 1.3 walking, 3.0 running].
    #[arg(long)]
    speed: Option<f64>,
    /// Turn rate in rad/s; positive turns left (counter-clockwise seen from above).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    turn_rate: f64,
    /// Step length in metres [default: typical for the speed].
    #[arg(long)]
    step_length: Option<f64>,
    /// Body language [default: walk, or run when running].
    #[arg(long, value_enum)]
    style: Option<StyleName>,
    /// Sideways distance between the feet's lines in metres (negative crosses over).
    #[arg(long, allow_negative_numbers = true)]
    step_width: Option<f64>,
    /// Arm swing amplitude at the shoulder, radians.
    #[arg(long)]
    arm_swing: Option<f64>,
    /// Side-to-side sway of the pelvis, metres (amplitude).
    #[arg(long)]
    hip_sway: Option<f64>,
    /// Vertical excursion of the pelvis, metres (peak to peak).
    #[arg(long)]
    bounce: Option<f64>,
    /// Forward lean of the trunk, radians.
    #[arg(long, allow_negative_numbers = true)]
    lean: Option<f64>,
    /// Lift of the swing foot, metres.
    #[arg(long)]
    foot_lift: Option<f64>,
    /// Length in seconds.
    #[arg(long, default_value_t = 6.0)]
    duration: f64,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Seed of the per-step variation.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Scale of the per-step variation (0 = perfectly periodic).
    #[arg(long, default_value_t = 1.0)]
    variation: f64,
    /// Gait phase at the first frame, in cycles (0 = left heel strike).
    #[arg(long, default_value_t = 0.0)]
    start_phase: f64,
    /// The BVH file to write.
    #[arg(short, long, value_name = "FILE")]
    out: PathBuf,
}

impl ClipArgs {
    fn params(&self) -> GaitParams {
        let base = if self.run {
            GaitParams::run(self.speed.unwrap_or(3.0))
        } else {
            GaitParams::walk(self.speed.unwrap_or(1.3))
        };
        let mut style = match self.style {
            None => base.style,
            Some(StyleName::Walk) => Style::walk(),
            Some(StyleName::Feminine) => Style::feminine(),
            Some(StyleName::Run) => Style::run(),
        };
        let set = |field: &mut f64, value: Option<f64>| *field = value.unwrap_or(*field);
        set(&mut style.step_width_m, self.step_width);
        set(&mut style.arm_swing_rad, self.arm_swing);
        set(&mut style.hip_sway_m, self.hip_sway);
        set(&mut style.bounce_m, self.bounce);
        set(&mut style.torso_lean_rad, self.lean);
        set(&mut style.foot_lift_m, self.foot_lift);
        GaitParams {
            turn_rate_rad_per_s: self.turn_rate,
            step_length_m: self.step_length,
            style,
            fps: self.fps,
            duration_s: self.duration,
            seed: self.seed,
            variation: self.variation,
            start_phase: self.start_phase,
            ..base
        }
    }
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            std::process::exit(if e.use_stderr() { 2 } else { 0 });
        }
    };
    if let Err(e) = run(&cli) {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}

fn run(cli: &Cli) -> Result<()> {
    let report = |path: &Path, clip: &Clip, bytes: usize| {
        if !cli.quiet {
            println!(
                "{}: {} frames, {:.1} s, {} KB",
                path.display(),
                clip.frames(),
                clip.duration_s(),
                bytes.div_ceil(1024)
            );
        }
    };
    match &cli.command {
        Command::Demo { out } => {
            create_dir(out)?;
            for clip in mps_walkgen::demo_library() {
                let path = out.join(format!("{}.bvh", clip.name));
                report(&path, &clip, write_bvh(&path, &clip)?);
            }
        }
        Command::Library(args) => {
            let spec = LibrarySpec {
                clips: args.clips,
                seconds_per_clip: args.seconds,
                seed: args.seed,
                include_runs: args.runs,
                fps: args.fps,
            };
            spec.validate()?;
            create_dir(&args.out)?;
            for clip in mps_walkgen::library_iter(&spec) {
                let path = args.out.join(format!("{}.bvh", clip.name));
                report(&path, &clip, write_bvh(&path, &clip)?);
            }
        }
        Command::Clip(args) => {
            let clip = mps_walkgen::try_generate(&args.params())?;
            report(&args.out, &clip, write_bvh(&args.out, &clip)?);
        }
        Command::Tile(args) => tile(args, cli.quiet)?,
    }
    Ok(())
}

/// `walkgen tile`: reads every input, then writes its copies one source at a time.
fn tile(args: &TileArgs, quiet: bool) -> Result<()> {
    let spec = TileSpec { seed: args.seed, angle_deg: args.angle, warp: args.warp };
    spec.validate().map_err(|e| anyhow::anyhow!("invalid tile parameters: {e}"))?;
    if args.copies == 0 {
        bail!("--copies must be at least 1");
    }
    let mut files = Vec::new();
    for input in &args.inputs {
        if input.is_dir() {
            let found = mps_io::bvh_files_in(input);
            if found.is_empty() {
                bail!("{}: no .bvh files in this folder", input.display());
            }
            files.extend(found);
        } else {
            files.push(input.clone());
        }
    }
    let mut stems = std::collections::BTreeMap::new();
    for file in &files {
        let stem = file.file_stem().and_then(|s| s.to_str()).map(str::to_owned);
        let stem = stem.with_context(|| format!("{}: no usable file stem", file.display()))?;
        if let Some(first) = stems.insert(stem.clone(), file.clone()) {
            bail!("{}: same stem {stem:?} as {} (the copies' names would clash)", file.display(), first.display());
        }
    }
    create_dir(&args.out)?;
    let (mut written, mut frames) = (0usize, 0usize);
    for (stem, file) in &stems {
        let clip = mps_io::read_clip(file)?;
        for k in 0..args.copies {
            let (copy, v) = mps_walkgen::tile::tile_copy(&clip, stem, k, args.copies, &spec);
            let path = args.out.join(format!("{}.bvh", copy.name));
            let bytes = write_bvh(&path, &copy)?;
            if !quiet {
                println!(
                    "{}: {} frames (source {}, speed {:.3}), {} KB",
                    path.display(),
                    copy.frames(),
                    clip.frames(),
                    v.speed,
                    bytes.div_ceil(1024)
                );
            }
            written += 1;
            frames += copy.frames();
        }
    }
    if !quiet {
        println!(
            "{} clips × {} copies: {written} files, {frames} frames in {}",
            stems.len(),
            args.copies,
            args.out.display()
        );
    }
    Ok(())
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the folder", dir.display()))
}

/// Writes `clip` as BVH to `path` atomically; returns the file's size.
fn write_bvh(path: &Path, clip: &Clip) -> Result<usize> {
    let text = mps_io::bvh::write_bvh_string(clip);
    if text.is_empty() {
        bail!("{}: the BVH writer (mps-io) produced nothing", path.display());
    }
    mps_model::artifact::write_atomic(path, text.as_bytes())
        .with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(text.len())
}
