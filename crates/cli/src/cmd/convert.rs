//! `mps convert`: one clip to another format. Only the format changes: every frame (a
//! synthetic T-pose frame included), every joint and every name stays. BVH output keeps
//! the input's units unless `--scale` is given (then it is in metres) and the input's
//! axes; GLB is in metres and y up (glTF's convention): a z-up input (detected, or `--up
//! z`) is turned at its root joint.

use crate::args::{ConvertArgs, Scale};
use crate::cmd::Output;
use crate::failure::{bad, Result};
use mps_io::Format;
use mps_model::units;

/// Runs `mps convert`.
pub fn run(a: &ConvertArgs, out: &Output) -> Result<()> {
    let format = Format::of_path(&a.output)
        .filter(|f| *f != Format::Gltf)
        .ok_or_else(|| bad(format!("{}: unknown output format: expected .bvh or .glb", a.output.display())))?;
    let clip = mps_io::read_clip(&a.input).map_err(bad)?;
    let detected = || units::detect_unit(units::standing_height(&clip)).0;
    // The input's metres per unit, and the factor applied to lengths on output.
    let (metres_per_unit, factor) = match (a.scale, format) {
        (Some(Scale::MetresPerUnit(s)), _) => (s, s),
        (Some(Scale::Auto), _) => (detected(), detected()),
        (None, Format::Bvh) => (1.0, 1.0),
        (None, _) => (detected(), 1.0),
    };
    let bytes = match format {
        Format::Bvh => {
            let clip = if factor == 1.0 { clip.clone() } else { clip.scaled(factor) };
            mps_io::bvh::write_bvh_string(&clip).into_bytes()
        }
        _ if units::is_z_up(&clip, a.up.into()) => {
            let mut clip = clip.clone();
            units::turn_z_up_to_y_up(&mut clip);
            mps_io::gltf::write_glb(&clip, metres_per_unit)
        }
        _ => mps_io::gltf::write_glb(&clip, metres_per_unit),
    };
    mps_model::artifact::write_atomic(&a.output, &bytes)
        .map_err(|e| bad(format!("{}: cannot write: {e}", a.output.display())))?;
    let json = serde_json::json!({
        "input": a.input.display().to_string(),
        "output": a.output.display().to_string(),
        "frames": clip.frames(),
        "joints": clip.skeleton.len(),
        "fps": clip.fps(),
        "metres_per_unit": metres_per_unit,
    });
    let human = format!(
        "{} → {}: {} frames, {} joints",
        a.input.display(),
        a.output.display(),
        clip.frames(),
        clip.skeleton.len()
    );
    out.emit(&json, &human)
}
