//! `mps assemble`: plan + graph → motion (BVH, GLB), preview (SVG) and viewer page (HTML).

use crate::cmd::Output;
use crate::failure::{bad, Result};
use clap::Args;
use mps_assemble::{Assembled, Config};
use mps_model::formats::graph::GraphFile;
use mps_model::formats::plan::PlanFile;
use serde_json::json;
use std::path::{Path, PathBuf};

/// `mps assemble`.
#[derive(Args, Debug)]
pub struct AssembleArgs {
    /// The plan (.mpsplan); several plans need --out-dir and --format.
    #[arg(required = true, value_name = "PLAN")]
    pub plan: Vec<PathBuf>,
    /// The motion graph the plan was made on (.mpsgraph).
    #[arg(long)]
    pub graph: PathBuf,
    /// Outputs: .bvh, .glb, .svg or .html (an animated viewer page), by extension; may repeat.
    #[arg(short, long, required_unless_present = "out_dir", conflicts_with = "out_dir")]
    pub output: Vec<PathBuf>,
    /// Many plans: write OUT_DIR/STEM.EXT for every plan and every --format.
    #[arg(long, requires = "format")]
    pub out_dir: Option<PathBuf>,
    /// With --out-dir: the output kinds, by extension, comma-separated (bvh,glb,svg).
    #[arg(long, value_delimiter = ',', requires = "out_dir")]
    pub format: Vec<String>,
    #[command(flatten)]
    pub knobs: AssembleKnobs,
    #[command(flatten)]
    pub preset: crate::args::Preset,
}

/// The assembly flags (shared with `mps run`).
#[derive(Args, Debug, Clone)]
pub struct AssembleKnobs {
    /// Pin the pelvis to the route as the paper does, instead of keeping its natural sway.
    #[arg(long)]
    pub no_sway: bool,
    /// Keep the paper's sliding feet instead of locking planted feet with leg IK.
    #[arg(long)]
    pub no_foot_lock: bool,
    /// Half-width T_b of the Gaussian smoothing window at each junction, frames.
    #[arg(long, default_value_t = Config::default().smooth_frames)]
    pub smooth_frames: usize,
    /// σ of the smoothing Gaussian, frames (the paper's standard normal is 1).
    #[arg(long, default_value_t = Config::default().smooth_sigma)]
    pub smooth_sigma: f64,
    /// Smooth as the paper does: at every step boundary, natural continuations included,
    /// each frame of a window a mean of the window's frames only (instead of only at jumps,
    /// each frame a mean of the frames around it).
    #[arg(long)]
    pub paper_smoothing: bool,
    /// The fewest frames over which a released foot lock eases back onto the source motion.
    #[arg(long, default_value_t = Config::default().lock_blend)]
    pub lock_blend: usize,
    /// Stop where the plan's last primitive ends (anywhere within the end tolerance), as the
    /// paper does, instead of playing its clip on or trimming it to end at the route's end.
    #[arg(long)]
    pub no_finish: bool,
}

impl AssembleKnobs {
    /// The assembly configuration.
    pub fn config(&self) -> Config {
        Config {
            sway: !self.no_sway,
            foot_lock: !self.no_foot_lock,
            smooth_frames: self.smooth_frames,
            smooth_sigma: self.smooth_sigma,
            paper_smoothing: self.paper_smoothing,
            lock_blend: self.lock_blend,
            finish: !self.no_finish,
        }
    }
}

/// The kinds of output, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutKind {
    /// BVH.
    Bvh,
    /// GLB.
    Glb,
    /// SVG preview.
    Svg,
    /// The animated viewer page (HTML, self-contained).
    Html,
}

/// The kind of each output path, or a bad-input failure naming the first unknown one.
pub fn output_kinds(outputs: &[PathBuf]) -> Result<Vec<OutKind>> {
    outputs
        .iter()
        .map(|p| match p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
            Some("bvh") => Ok(OutKind::Bvh),
            Some("glb") => Ok(OutKind::Glb),
            Some("svg") => Ok(OutKind::Svg),
            Some("html") => Ok(OutKind::Html),
            _ => Err(bad(format!("{}: unknown output format: expected .bvh, .glb, .svg or .html", p.display()))),
        })
        .collect()
}

/// One output, ready to write: its bytes, or BVH text, which is formatted as it is
/// written (a long motion's text is several times the size of its GLB).
pub enum Rendered<'a> {
    /// The whole file.
    Bytes(Vec<u8>),
    /// This motion as BVH.
    Bvh(&'a mps_model::Clip),
}

/// Every output, computed before any is written (BVH formatting cannot fail).
pub fn render<'a>(out: &'a Assembled, graph: &GraphFile, kinds: &[OutKind], title: &str) -> Vec<Rendered<'a>> {
    kinds
        .iter()
        .map(|k| match k {
            OutKind::Bvh => Rendered::Bvh(&out.clip),
            OutKind::Glb => Rendered::Bytes(mps_io::gltf::write_glb(&out.clip, 1.0)),
            OutKind::Svg => Rendered::Bytes(mps_assemble::preview_svg(out, graph, title).into_bytes()),
            OutKind::Html => Rendered::Bytes(html_page(out, graph, title).into_bytes()),
        })
        .collect()
}

/// The viewer page around the GLB of the motion (the same bytes a `.glb` output gets).
fn html_page(out: &Assembled, graph: &GraphFile, title: &str) -> String {
    let glb = mps_io::gltf::write_glb(&out.clip, 1.0);
    mps_assemble::html::render_html(&mps_assemble::html::HtmlInput {
        glb: &glb,
        motion: &out.clip,
        route: Some(&out.route),
        feet: graph.body.feet.map(|f| [f[0] as usize, f[1] as usize]),
        contacts: &out.contacts,
        title,
    })
}

/// Writes every output atomically (all were computed first, so a bad input writes none).
pub fn write_all(outputs: &[PathBuf], rendered: &[Rendered]) -> Result<()> {
    for (p, r) in outputs.iter().zip(rendered) {
        match r {
            Rendered::Bytes(b) => mps_model::artifact::write_atomic(p, b),
            Rendered::Bvh(clip) => mps_model::artifact::write_atomic_with(p, &mut |w| mps_io::bvh::write_bvh(clip, w)),
        }
        .map_err(|e| bad(format!("{}: cannot write: {e}", p.display())))?;
    }
    Ok(())
}

/// Loads the plan and graph and assembles.
pub fn assemble_files(plan_path: &Path, graph_path: &Path, cfg: &Config) -> Result<(Assembled, GraphFile)> {
    let (_, plan) = PlanFile::load(plan_path).map_err(bad)?;
    // Only the frames of the clips the plan uses are read.
    let vertices: Vec<u32> = plan.steps.iter().map(|s| s.vertex).collect();
    let (gh, graph) = GraphFile::load_for_assembly(graph_path, &vertices).map_err(bad)?;
    let out = mps_assemble::assemble(&graph, &gh.fingerprint, &plan, cfg)
        .map_err(|e| bad(format!("{}: {e}", plan_path.display())))?;
    Ok((out, graph))
}

/// Runs `mps assemble`.
pub fn run(a: &AssembleArgs, out: &Output) -> Result<()> {
    if let Some(dir) = &a.out_dir {
        return super::assemble_batch::run(a, dir, out);
    }
    if !a.format.is_empty() {
        return Err(bad("--format chooses the outputs of --out-dir; with -o the outputs' extensions choose"));
    }
    let [plan] = a.plan.as_slice() else {
        return Err(bad("several plans: give --out-dir DIR and --format bvh[,glb,svg] instead of -o"));
    };
    let kinds = output_kinds(&a.output)?;
    let (assembled, graph) = assemble_files(plan, &a.graph, &a.preset.apply(a.knobs.config()))?;
    let title = plan.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let bytes = render(&assembled, &graph, &kinds, &title);
    write_all(&a.output, &bytes)?;
    out.warn_if_glb_imprecise(&assembled.clip, &kinds);
    let clip = &assembled.clip;
    let summary = json!({
        "outputs": a.output.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "frames": clip.frames(),
        "duration_s": clip.duration_s(),
        "route": assembled.route.spec(),
    });
    let human = format!(
        "{}: {} frames ({:.2} s) along {}",
        a.output.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "),
        clip.frames(),
        clip.duration_s(),
        super::short_spec(&assembled.route)
    );
    out.emit(&summary, &human)
}
