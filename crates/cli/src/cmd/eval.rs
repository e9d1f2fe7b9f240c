//! `mps eval`: the quality metrics of docs/CLI.md#metrics for one motion, source clip or synthesized.

use crate::args::EvalArgs;
use crate::cmd::Output;
use crate::failure::{bad, Result};
use mps_model::route::Route;

/// Runs `mps eval`.
pub fn run(a: &EvalArgs, out: &Output) -> Result<()> {
    let route = a.route.as_deref().map(Route::parse).transpose().map_err(|e| bad(format!("--route: {e}")))?;
    let feet = a.feet.as_deref().map(crate::args::parse_feet).transpose().map_err(bad)?;
    if let Some(fps) = a.fps.filter(|f| !(f.is_finite() && *f > 0.0 && *f <= 1000.0)) {
        return Err(bad(format!("--fps must be in (0, 1000], got {fps}")));
    }
    let clip = mps_io::read_clip(&a.motion).map_err(bad)?;
    let clip = match a.fps {
        Some(fps) => mps_extract::canon::resample(&clip, fps),
        None => clip,
    };
    let cfg = mps_eval::EvalConfig { scale: a.scale, up: a.up.into(), feet, ..Default::default() };
    let report =
        mps_eval::evaluate(&clip, route.as_ref(), &cfg).map_err(|e| bad(format!("{}: {e}", a.motion.display())))?;
    let json = serde_json::to_value(&report).map_err(bad)?;
    out.emit(&json, &report.to_table())
}
