//! The SVG preview of a synthesized motion (docs/CLI.md#outputs): one self-contained picture
//! with a title line, a top view, a legend and a side-view strip.
//!
//! - **Top view.** The ground plane seen from above, at 1:1 aspect, fitted to the route
//!   and the root's path with a margin, over a metre grid with a scale bar. The route is a
//!   thick light-grey band (start ●, end ■, arrows along its direction); the root's path
//!   is the hips' ground projection, drawn one polyline per primitive segment in its
//!   source clip's colour, with a tick across the path at every junction (a jump, not a natural continuation: the caller merges those into one segment); footprints
//!   mark where each foot's contact runs start, oriented along the body's facing.
//! - **Side view.** Stick figures every N frames (N chosen for 12–20 figures), each in
//!   its own facing frame: the hips' ground position is subtracted and the figure rotated
//!   by its heading, so forward is to the right and the body's right side faces the
//!   viewer even on a curved route. A timeline under the ground line shows which
//!   primitive each frame comes from.
//!
//! # Which way is up
//!
//! mps' axes are right-handed with y up. Seen from above (from +y), with z up the page,
//! +x points to the **left** of the page; drawing +x to the right would be a view from
//! below, a mirror image in which a left turn looks like a right turn and the left foot's
//! prints fall on the walker's right. [`X_TO_THE_LEFT`](crate::svg::X_TO_THE_LEFT) keeps
//! the true view from above: the default `circle:radius=R` (centre (R, 0), a left turn)
//! is drawn counter-clockwise, as docs/CLI.md#routes calls it. The caption under the view says so.
//!
//! The body's facing is `forward = (left hip − right hip) × up` from the hip joints on
//! the chains from the hips to the two feet (the facing extract uses); without feet, the
//! hips' world yaw, turned by the mean angle between it and the direction of travel.
//!
//! Output is deterministic: the same input gives the same string. Numbers carry at most
//! two decimals; names are XML-escaped; path points closer than
//! [`MIN_STEP_PX`](crate::svg::MIN_STEP_PX) to the previous kept point are skipped.

use mps_model::rotation::{wrap_angle, yaw_of};
use mps_model::route::{DVec2, Route};
use mps_model::{Clip, DVec3};
use std::fmt::{self, Write};

mod legend;
mod side;
mod text;
mod top;
mod track;

use legend::*;
use side::*;
use text::*;
use top::*;
pub(crate) use track::ground_marks;
use track::*;

/// One primitive of the assembled motion: output frames `start_frame..end_frame` were
/// taken from source clip `clip`.
#[derive(Debug, Clone, PartialEq)]
pub struct SvgSegment {
    /// First output frame of the segment.
    pub start_frame: usize,
    /// One past the last output frame of the segment.
    pub end_frame: usize,
    /// Index of the source clip (picks the colour: the same index, the same colour).
    pub clip: usize,
    /// The source clip's name, for the legend.
    pub clip_name: String,
}

/// What [`render_svg`] draws.
#[derive(Debug, Clone, Copy)]
pub struct SvgInput<'a> {
    /// The synthesized motion: metres, y up, ground plane (x, z).
    pub motion: &'a Clip,
    /// The route the motion follows, if any.
    pub route: Option<&'a Route>,
    /// Left and right foot joint indices (toe or foot joints).
    pub feet: Option<[usize; 2]>,
    /// Per frame: bit 1 = left foot planted, bit 2 = right. Empty: derived from `feet` by
    /// The rule of docs/CLI.md#metrics.
    pub contacts: &'a [u8],
    /// The primitives the motion was assembled from, in order (may be empty).
    pub segments: &'a [SvgSegment],
    /// The title line's text.
    pub title: &'a str,
}

/// True view from above: with z up the page, +x points left (see the module docs).
pub const X_TO_THE_LEFT: bool = true;
/// Path points closer than this to the previous kept point are skipped.
pub const MIN_STEP_PX: f64 = 1.0;
/// The qualitative palette for source clips (d3's category10), cycled by clip index.
const PALETTE: [&str; 10] =
    ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
/// Colour of frames no segment covers (and of the whole path without segments).
const NEUTRAL: &str = "#444444";
const LEFT_FOOT: &str = "#2b2b2b";
const RIGHT_FOOT: &str = "#a8a8a8";
const ROUTE: &str = "#d4d4d4";
const ROUTE_MARK: &str = "#7d7d7d";
const TEXT: &str = "#222222";
const MUTED: &str = "#6b6b6b";

const WIDTH_PX: f64 = 1000.0;
const PAD_PX: f64 = 20.0;
const TITLE_H_PX: f64 = 52.0;
/// The top view's largest plot side; the legend takes the column to its right.
const PLOT_MAX_PX: f64 = 680.0;
const LEGEND_X_PX: f64 = 730.0;
const LEGEND_ROW_PX: f64 = 19.0;
/// The caption row under the top view (scale bar, axis glyph).
const CAPTION_H_PX: f64 = 40.0;
/// Tallest stick figure.
const FIGURE_MAX_H_PX: f64 = 150.0;
/// Figures aimed for in the side strip (at most [`FIGURES_MAX`]).
const FIGURES_AIM: usize = 13;
const FIGURES_MAX: usize = 20;

/// Renders the preview (see the module docs).
#[must_use]
pub fn render_svg(input: &SvgInput) -> String {
    let mut out = String::with_capacity(64 * 1024);
    // Writing into a String cannot fail.
    let _ = write_svg(&mut out, input);
    out
}

fn write_svg(out: &mut String, input: &SvgInput) -> fmt::Result {
    let motion = input.motion;
    let track = Track::new(motion, input.feet);
    let prints = footprints(&track, input.contacts);
    let view = TopView::fit(input.route, &track, &prints);
    let legend = Legend::new(input);
    let top_h = view.h.max(legend.height());
    let side_y = TITLE_H_PX + top_h + CAPTION_H_PX + 16.0;
    let side = SideView::plan(motion, &track, side_y);
    let height = side_y + side.height() + PAD_PX;

    writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="12" fill="{TEXT}">"#,
        w = Num(WIDTH_PX),
        h = Num(height)
    )?;
    writeln!(out, r##"<rect width="{}" height="{}" fill="#ffffff"/>"##, Num(WIDTH_PX), Num(height))?;
    write_title(out, input)?;
    view.write(out, input, &track, &prints)?;
    legend.write(out)?;
    side.write(out, input)?;
    out.push_str("</svg>\n");
    Ok(())
}

fn write_title(out: &mut String, input: &SvgInput) -> fmt::Result {
    let m = input.motion;
    writeln!(
        out,
        r#"<text x="{}" y="32"><tspan font-size="18" font-weight="bold">{}</tspan><tspan dx="14" font-size="13" fill="{MUTED}">{} · {} s at {} fps</tspan></text>"#,
        Num(PAD_PX),
        escape(&truncate(input.title, 70)),
        frames(m.frames()),
        Num(m.duration_s()),
        Num(m.fps())
    )
}

/// The colour of a source clip.
fn clip_colour(clip: usize) -> &'static str {
    PALETTE[clip % PALETTE.len()]
}

/// The segment that holds frame `f`, if any.
fn segment_of(segments: &[SvgSegment], f: usize) -> Option<&SvgSegment> {
    segments.iter().find(|s| s.start_frame <= f && f < s.end_frame)
}

#[cfg(test)]
mod tests;
