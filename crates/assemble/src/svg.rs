//! The SVG preview of a synthesized motion (SPEC §4 "Output"): one self-contained picture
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
//! is drawn counter-clockwise, as SPEC §3 calls it. The caption under the view says so.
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
    /// SPEC §5's rule.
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

// ---------------------------------------------------------------------------------------
// The body's ground track.

/// Per frame: the hips' ground position, the body's facing and the feet's world positions.
struct Track {
    hips: Vec<DVec2>,
    heading_rad: Vec<f64>,
    feet: Option<Vec<[DVec3; 2]>>,
}

impl Track {
    fn new(motion: &Clip, feet: Option<[usize; 2]>) -> Track {
        let sk = &motion.skeleton;
        let hips_joint = sk.hips();
        let feet = feet.filter(|f| f[0] < sk.len() && f[1] < sk.len());
        let hip_joints = feet.and_then(|f| sk.hip_joints(hips_joint, f));
        let n = motion.frames();
        let (mut hips, mut yaw, mut facing) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        let mut feet_pos = feet.map(|_| Vec::with_capacity(n));
        for f in 0..n {
            let xf = motion.world_transforms(f);
            let (q, p) = xf[hips_joint];
            hips.push(DVec2::new(p.x, p.z));
            yaw.push(yaw_of(q));
            // forward = (left − right) × up, on the ground: (−lateral.z, lateral.x).
            facing.push(hip_joints.and_then(|[l, r]| {
                let lateral = xf[l].1 - xf[r].1;
                let fwd = lateral.cross(DVec3::Y);
                (fwd.x.hypot(fwd.z) > 1e-9).then(|| fwd.x.atan2(fwd.z))
            }));
            if let (Some(v), Some([l, r])) = (feet_pos.as_mut(), feet) {
                v.push([xf[l].1, xf[r].1]);
            }
        }
        let heading_rad = if facing.iter().all(Option::is_some) {
            facing.into_iter().flatten().collect()
        } else {
            let offset = travel_offset(&hips, &yaw, motion.fps());
            yaw.iter().map(|y| wrap_angle(y + offset)).collect()
        };
        Track { hips, heading_rad, feet: feet_pos }
    }

    fn frames(&self) -> usize {
        self.hips.len()
    }
}

/// The angle to add to the hips' yaw to get the direction of travel: the circular mean,
/// over frames where the hips move at least 10 cm within ±0.5 s, of travel direction
/// minus yaw. 0 if the body never travels.
fn travel_offset(hips: &[DVec2], yaw: &[f64], fps: f64) -> f64 {
    let w = ((0.5 * fps).round() as usize).max(1);
    let (mut s, mut c) = (0.0, 0.0);
    for f in 0..hips.len() {
        let d = hips[(f + w).min(hips.len() - 1)] - hips[f.saturating_sub(w)];
        if d.length() >= 0.1 {
            let a = wrap_angle(d.x.atan2(d.y) - yaw[f]);
            s += a.sin();
            c += a.cos();
        }
    }
    if s.hypot(c) > 1e-9 {
        s.atan2(c)
    } else {
        0.0
    }
}

/// A footprint: where a contact run of one foot starts.
struct Footprint {
    at: DVec2,
    heading_rad: f64,
    left: bool,
}

/// The footprints: for each foot, every frame where its contact bit is set and was not in
/// the previous frame. Without contacts they are derived from the feet's heights.
fn footprints(track: &Track, contacts: &[u8]) -> Vec<Footprint> {
    let Some(feet) = &track.feet else {
        return Vec::new();
    };
    let derived;
    let contacts = if contacts.is_empty() {
        derived = derive_contacts(feet);
        &derived
    } else {
        contacts
    };
    let mut out = Vec::new();
    for f in 0..track.frames().min(contacts.len()) {
        for (side, bit) in [(0, 1u8), (1, 2u8)] {
            let on = contacts[f] & bit != 0;
            let before = f > 0 && contacts[f - 1] & bit != 0;
            if on && !before {
                let p = feet[f][side];
                out.push(Footprint { at: DVec2::new(p.x, p.z), heading_rad: track.heading_rad[f], left: side == 0 });
            }
        }
    }
    out
}

/// The hips' ground path and the footprints (ground position, heading from +z towards +x,
/// left foot?) as this preview places them, for the other views of a motion (the HTML page).
pub(crate) fn ground_marks(
    motion: &Clip,
    feet: Option<[usize; 2]>,
    contacts: &[u8],
) -> (Vec<DVec2>, Vec<(DVec2, f64, bool)>) {
    let track = Track::new(motion, feet);
    let prints = footprints(&track, contacts).into_iter().map(|p| (p.at, p.heading_rad, p.left)).collect();
    (track.hips, prints)
}

/// SPEC §5's contact rule per foot ([`mps_model::contact::planted`]) as contact bits.
fn derive_contacts(feet: &[[DVec3; 2]]) -> Vec<u8> {
    let mut out = vec![0u8; feet.len()];
    for side in 0..2 {
        let heights: Vec<f64> = feet.iter().map(|p| p[side].y).collect();
        for (f, planted) in mps_model::contact::planted(&heights).into_iter().enumerate() {
            if planted {
                out[f] |= 1 << side;
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------------------
// Top view.

/// The mapping from the ground plane to the page: `px = ox ± (x − x0)·s`,
/// `py = oy + (z1 − z)·s`, at `s` pixels per metre.
struct TopView {
    x0: f64,
    x1: f64,
    z0: f64,
    z1: f64,
    s: f64,
    ox: f64,
    oy: f64,
    w: f64,
    h: f64,
}

impl TopView {
    /// Fits the bounding box of the route, the hips' path and the footprints, with a
    /// margin of 6 % of its larger side (at least 0.5 m) and at least 2 m per side.
    fn fit(route: Option<&Route>, track: &Track, prints: &[Footprint]) -> TopView {
        let route_pts = route.map_or(&[][..], |r| r.polyline());
        let pts = route_pts.iter().chain(&track.hips).chain(prints.iter().map(|p| &p.at));
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for p in pts.filter(|p| p.is_finite()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if !(lo.is_finite() && hi.is_finite()) {
            (lo, hi) = (DVec2::ZERO, DVec2::ZERO);
        }
        let margin = (0.06 * (hi - lo).max_element()).max(0.5);
        let (mut lo, mut hi) = (lo - margin, hi + margin);
        let (c, half) = ((lo + hi) / 2.0, ((hi - lo) / 2.0).max(DVec2::ONE));
        (lo, hi) = (c - half, c + half);
        let ext = hi - lo;
        let s = (PLOT_MAX_PX / ext.x).min(PLOT_MAX_PX / ext.y);
        let (w, h) = (ext.x * s, ext.y * s);
        let ox = PAD_PX;
        TopView { x0: lo.x, x1: hi.x, z0: lo.y, z1: hi.y, s, ox, oy: TITLE_H_PX, w, h }
    }

    /// The page position of ground point `p`.
    fn page(&self, p: DVec2) -> (f64, f64) {
        let px = if X_TO_THE_LEFT { self.ox + (self.x1 - p.x) * self.s } else { self.ox + (p.x - self.x0) * self.s };
        (px, self.oy + (self.z1 - p.y) * self.s)
    }

    /// The page direction (unit, y down) of a ground direction.
    fn page_dir(&self, d: DVec2) -> (f64, f64) {
        let (dx, dy) = (if X_TO_THE_LEFT { -d.x } else { d.x }, -d.y);
        let len = dx.hypot(dy);
        if len > 1e-12 {
            (dx / len, dy / len)
        } else {
            (0.0, -1.0)
        }
    }

    fn write(&self, out: &mut String, input: &SvgInput, track: &Track, prints: &[Footprint]) -> fmt::Result {
        writeln!(out, r#"<g id="top-view">"#)?;
        self.write_grid(out)?;
        if let Some(route) = input.route {
            self.write_route(out, route)?;
        }
        self.write_path(out, input.segments, track)?;
        self.write_footprints(out, prints)?;
        self.write_junctions(out, input.segments, track)?;
        if let Some(first) = track.hips.first() {
            let (x, y) = self.page(*first);
            writeln!(
                out,
                r##"<circle cx="{}" cy="{}" r="4" fill="#ffffff" stroke="{TEXT}" stroke-width="1.6"><title>first frame</title></circle>"##,
                Num(x),
                Num(y)
            )?;
        }
        writeln!(
            out,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#bdbdbd"/>"##,
            Num(self.ox),
            Num(self.oy),
            Num(self.w),
            Num(self.h)
        )?;
        self.write_caption(out)?;
        writeln!(out, "</g>")
    }

    /// A grid line every `step` metres (1 m unless that would be more than 40 lines; none
    /// beyond 500 km), the lines through the origin darker.
    fn write_grid(&self, out: &mut String) -> fmt::Result {
        let extent = (self.x1 - self.x0).max(self.z1 - self.z0);
        let Some(step) = nice_steps().find(|s| *s >= 1.0 && extent / s <= 40.0) else {
            return Ok(());
        };
        let (mut d, mut axes) = (String::new(), String::new());
        let lines = |lo: f64, hi: f64| {
            let first = (lo / step).ceil();
            (0..=((hi / step).floor() - first).max(-1.0) as i64).map(move |i| first + i as f64)
        };
        for k in lines(self.x0, self.x1) {
            let (px, _) = self.page(DVec2::new(k * step, 0.0));
            let target = if k == 0.0 { &mut axes } else { &mut d };
            write!(target, "M{} {}V{}", Num(px), Num(self.oy), Num(self.oy + self.h))?;
        }
        for k in lines(self.z0, self.z1) {
            let (_, py) = self.page(DVec2::new(0.0, k * step));
            let target = if k == 0.0 { &mut axes } else { &mut d };
            write!(target, "M{} {}H{}", Num(self.ox), Num(py), Num(self.ox + self.w))?;
        }
        for (path, colour) in [(d, "#ececec"), (axes, "#cfcfcf")] {
            if !path.is_empty() {
                writeln!(out, r#"<path d="{path}" stroke="{colour}" stroke-width="1" fill="none"/>"#)?;
            }
        }
        Ok(())
    }

    /// Width of the route band, pixels.
    fn route_px(&self) -> f64 {
        (0.3 * self.s).clamp(6.0, 16.0)
    }

    fn write_route(&self, out: &mut String, route: &Route) -> fmt::Result {
        let pts = thin(route.polyline().iter().map(|p| self.page(*p)));
        let w = self.route_px();
        writeln!(
            out,
            r#"<polyline class="route" points="{}" fill="none" stroke="{ROUTE}" stroke-width="{}" stroke-linecap="round" stroke-linejoin="round"><title>route {}</title></polyline>"#,
            Points(&pts),
            Num(w),
            escape(route.spec())
        )?;
        let length = route.length_m();
        if length > 0.0 {
            for k in 1..=3 {
                let s_m = length * k as f64 / 4.0;
                let (cx, cy) = self.page(route.point_at(s_m));
                let (dx, dy) = self.page_dir(route.tangent_at(s_m));
                write_arrow(out, cx, cy, dx, dy, 0.75 * w, ROUTE_MARK)?;
            }
        }
        let (ex, ey) = self.page(route.end());
        let side = 1.5 * w;
        writeln!(
            out,
            r##"<rect x="{}" y="{}" width="{s}" height="{s}" fill="#ffffff" stroke="{ROUTE_MARK}" stroke-width="2"><title>route end</title></rect>"##,
            Num(ex - side / 2.0),
            Num(ey - side / 2.0),
            s = Num(side)
        )?;
        let (sx, sy) = self.page(route.start());
        writeln!(
            out,
            r##"<circle cx="{}" cy="{}" r="{}" fill="{ROUTE_MARK}" stroke="#ffffff" stroke-width="1.5"><title>route start</title></circle>"##,
            Num(sx),
            Num(sy),
            Num(0.55 * w)
        )
    }

    fn write_footprints(&self, out: &mut String, prints: &[Footprint]) -> fmt::Result {
        if prints.is_empty() {
            return Ok(());
        }
        let len = (0.24 * self.s).clamp(6.0, 16.0);
        writeln!(out, r##"<g class="footprints" stroke="#ffffff" stroke-width="0.6">"##)?;
        for p in prints {
            let (cx, cy) = self.page(p.at);
            let (dx, dy) = self.page_dir(DVec2::new(p.heading_rad.sin(), p.heading_rad.cos()));
            let angle = dy.atan2(dx).to_degrees();
            writeln!(
                out,
                r#"<ellipse class="{}" cx="{x}" cy="{y}" rx="{}" ry="{}" transform="rotate({} {x} {y})" fill="{}"/>"#,
                if p.left { "foot-l" } else { "foot-r" },
                Num(len / 2.0),
                Num(len * 0.21),
                Num(angle),
                if p.left { LEFT_FOOT } else { RIGHT_FOOT },
                x = Num(cx),
                y = Num(cy)
            )?;
        }
        writeln!(out, "</g>")
    }

    /// The hips' ground path: thin grey under everything (so frames no segment covers
    /// still show), then one polyline per segment in its clip's colour, each running on
    /// to the next segment's first frame so the pieces join.
    fn write_path(&self, out: &mut String, segments: &[SvgSegment], track: &Track) -> fmt::Result {
        let n = track.frames();
        let page = |f: usize| self.page(track.hips[f]);
        if segments.is_empty() {
            let pts = thin((0..n).map(page));
            return writeln!(
                out,
                r#"<polyline class="root" points="{}" fill="none" stroke="{NEUTRAL}" stroke-width="2.2" stroke-linejoin="round"/>"#,
                Points(&pts)
            );
        }
        let pts = thin((0..n).map(page));
        writeln!(
            out,
            r##"<polyline class="root" points="{}" fill="none" stroke="#9e9e9e" stroke-width="1" stroke-dasharray="3 2"/>"##,
            Points(&pts)
        )?;
        for s in segments {
            let (a, b) = (s.start_frame.min(n), (s.end_frame + 1).min(n));
            let pts = thin((a..b.max(a)).map(page));
            writeln!(
                out,
                r#"<polyline class="seg" points="{}" fill="none" stroke="{}" stroke-width="2.6" stroke-linejoin="round" stroke-linecap="round"><title>{} (frames {}–{})</title></polyline>"#,
                Points(&pts),
                clip_colour(s.clip),
                escape(&s.clip_name),
                s.start_frame,
                s.end_frame
            )?;
        }
        Ok(())
    }

    /// A tick across the path at the first frame of every segment after the first.
    fn write_junctions(&self, out: &mut String, segments: &[SvgSegment], track: &Track) -> fmt::Result {
        let n = track.frames();
        let mut d = String::new();
        for s in segments.iter().skip(1).filter(|s| s.start_frame < n) {
            let f = s.start_frame;
            let along = track.hips[(f + 1).min(n - 1)] - track.hips[f.saturating_sub(1)];
            let along = if along.length() > 1e-6 {
                along
            } else {
                DVec2::new(track.heading_rad[f].sin(), track.heading_rad[f].cos())
            };
            let (dx, dy) = self.page_dir(along);
            let (cx, cy) = self.page(track.hips[f]);
            let h = 6.0;
            write!(d, "M{} {}L{} {}", Num(cx - dy * h), Num(cy + dx * h), Num(cx + dy * h), Num(cy - dx * h))?;
        }
        if d.is_empty() {
            return Ok(());
        }
        writeln!(
            out,
            r#"<path class="junctions" d="{d}" stroke="{TEXT}" stroke-width="1.6" stroke-linecap="round" fill="none"/>"#
        )
    }

    /// Under the view: a scale bar on the left, the axis glyph on the right.
    fn write_caption(&self, out: &mut String) -> fmt::Result {
        let y = self.oy + self.h + 22.0;
        let bar_m = nice_steps().take_while(|m| m * self.s <= 150.0).last().unwrap_or(0.1);
        let (x, w) = (self.ox, bar_m * self.s);
        writeln!(
            out,
            r#"<path d="M{x} {y0}V{y}H{x1}V{y0}" stroke="{TEXT}" stroke-width="1.5" fill="none"/><text x="{xt}" y="{yt}" font-size="11">{m} m</text>"#,
            x = Num(x),
            y0 = Num(y - 5.0),
            y = Num(y),
            x1 = Num(x + w),
            xt = Num(x + w + 6.0),
            yt = Num(y + 1.0),
            m = Num(bar_m)
        )?;
        let label = if X_TO_THE_LEFT {
            "seen from above (y up): z ↑ up the page, x ← to the left"
        } else {
            "seen from below (y down): z ↑ up the page, x → to the right"
        };
        writeln!(
            out,
            r#"<text x="{}" y="{}" font-size="11" fill="{MUTED}">{label}</text>"#,
            Num(x + w + 60.0),
            Num(y + 1.0)
        )
    }
}

/// A filled triangle pointing along the unit page direction `(dx, dy)`, centred on
/// `(cx, cy)`, of half-length `a`.
fn write_arrow(out: &mut String, cx: f64, cy: f64, dx: f64, dy: f64, a: f64, fill: &str) -> fmt::Result {
    let (tx, ty) = (cx + dx * a, cy + dy * a);
    let (bx, by) = (cx - dx * a * 0.7, cy - dy * a * 0.7);
    let (nx, ny) = (-dy * a * 0.8, dx * a * 0.8);
    writeln!(
        out,
        r#"<path d="M{} {}L{} {}L{} {}Z" fill="{fill}"/>"#,
        Num(tx),
        Num(ty),
        Num(bx + nx),
        Num(by + ny),
        Num(bx - nx),
        Num(by - ny)
    )
}

/// 0.1, 0.2, 0.5, 1, 2, 5, … 500,000: round lengths for grids and scale bars.
fn nice_steps() -> impl Iterator<Item = f64> {
    (-1..6).flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
}

// ---------------------------------------------------------------------------------------
// Legend.

struct Legend {
    rows: Vec<LegendRow>,
}

enum LegendRow {
    Heading(String),
    Note(String),
    Route,
    StartEnd,
    Direction,
    FirstFrame,
    Foot(bool),
    Junction,
    Path(&'static str, String),
}

impl Legend {
    fn new(input: &SvgInput) -> Legend {
        let mut rows = vec![LegendRow::Heading("Top view".into())];
        if let Some(r) = input.route {
            rows.push(LegendRow::Route);
            let spec: Vec<char> = r.spec().chars().collect();
            for (k, line) in spec.chunks(40).take(2).enumerate() {
                let line: String = line.iter().collect();
                let more = k == 1 && spec.len() > 80;
                rows.push(LegendRow::Note(if more { truncate(&line, 39) } else { line }));
            }
            rows.push(LegendRow::Note(format!("{} m long", Num(r.length_m()))));
            rows.push(LegendRow::StartEnd);
            rows.push(LegendRow::Direction);
        }
        rows.push(LegendRow::FirstFrame);
        if input.feet.is_some() {
            rows.push(LegendRow::Foot(true));
            rows.push(LegendRow::Foot(false));
        }
        if input.segments.is_empty() {
            rows.push(LegendRow::Path(NEUTRAL, "root path (hips on the ground)".into()));
            return Legend { rows };
        }
        rows.push(LegendRow::Junction);
        rows.push(LegendRow::Heading(format!("Source clips ({} segments)", input.segments.len())));
        // Clips in order of first appearance, each with its segment count.
        let mut clips: Vec<(usize, &str, usize)> = Vec::new();
        for s in input.segments {
            match clips.iter_mut().find(|c| c.0 == s.clip) {
                Some(c) => c.2 += 1,
                None => clips.push((s.clip, &s.clip_name, 1)),
            }
        }
        let room = ((PLOT_MAX_PX / LEGEND_ROW_PX) as usize).saturating_sub(rows.len() + 1);
        for (i, (clip, name, count)) in clips.iter().enumerate() {
            if i + 1 == room && clips.len() > room {
                rows.push(LegendRow::Note(format!("… and {} more clips", clips.len() - i)));
                break;
            }
            rows.push(LegendRow::Path(clip_colour(*clip), format!("{} ×{count}", truncate(name, 30))));
        }
        Legend { rows }
    }

    fn height(&self) -> f64 {
        self.rows.len() as f64 * LEGEND_ROW_PX + 8.0
    }

    fn write(&self, out: &mut String) -> fmt::Result {
        writeln!(out, r#"<g id="legend">"#)?;
        let x = LEGEND_X_PX;
        let tx = x + 30.0;
        for (i, row) in self.rows.iter().enumerate() {
            let y = TITLE_H_PX + 12.0 + i as f64 * LEGEND_ROW_PX;
            let (xs, ys, tx, ty) = (Num(x), Num(y - 4.0), Num(tx), Num(y));
            match row {
                LegendRow::Heading(t) => {
                    writeln!(out, r#"<text x="{xs}" y="{ty}" font-weight="bold">{}</text>"#, escape(t))?
                }
                LegendRow::Note(t) => {
                    writeln!(out, r#"<text x="{tx}" y="{ty}" font-size="10.5" fill="{MUTED}">{}</text>"#, escape(t))?
                }
                LegendRow::Route => writeln!(
                    out,
                    r#"<path d="M{xs} {ys}h22" stroke="{ROUTE}" stroke-width="8" stroke-linecap="round"/><text x="{tx}" y="{ty}">route</text>"#
                )?,
                LegendRow::StartEnd => writeln!(
                    out,
                    r##"<circle cx="{}" cy="{ys}" r="4.5" fill="{ROUTE_MARK}"/><rect x="{}" y="{}" width="9" height="9" fill="#ffffff" stroke="{ROUTE_MARK}" stroke-width="2"/><text x="{tx}" y="{ty}">route start, end</text>"##,
                    Num(x + 4.0),
                    Num(x + 13.0),
                    Num(y - 8.5)
                )?,
                LegendRow::Direction => {
                    write_arrow(out, x + 11.0, y - 4.0, 1.0, 0.0, 6.0, ROUTE_MARK)?;
                    writeln!(out, r#"<text x="{tx}" y="{ty}">route direction</text>"#)?
                }
                LegendRow::FirstFrame => writeln!(
                    out,
                    r##"<circle cx="{}" cy="{ys}" r="4" fill="#ffffff" stroke="{TEXT}" stroke-width="1.6"/><text x="{tx}" y="{ty}">first frame of the motion</text>"##,
                    Num(x + 11.0)
                )?,
                LegendRow::Foot(left) => writeln!(
                    out,
                    r#"<ellipse cx="{}" cy="{ys}" rx="7" ry="3" fill="{}"/><text x="{tx}" y="{ty}">{} footprint (contact starts)</text>"#,
                    Num(x + 11.0),
                    if *left { LEFT_FOOT } else { RIGHT_FOOT },
                    if *left { "left" } else { "right" }
                )?,
                LegendRow::Junction => writeln!(
                    out,
                    r#"<path d="M{xs} {ys}h22M{} {}v12" stroke="{MUTED}" stroke-width="2.6"/><path d="M{} {}v12" stroke="{TEXT}" stroke-width="1.6"/><text x="{tx}" y="{ty}">junction (a jump)</text>"#,
                    Num(x + 11.0),
                    Num(y - 10.0),
                    Num(x + 11.0),
                    Num(y - 10.0)
                )?,
                LegendRow::Path(colour, t) => writeln!(
                    out,
                    r#"<path d="M{xs} {ys}h22" stroke="{colour}" stroke-width="4" stroke-linecap="round"/><text x="{tx}" y="{ty}">{}</text>"#,
                    escape(t)
                )?,
            }
        }
        writeln!(out, "</g>")
    }
}

// ---------------------------------------------------------------------------------------
// Side view.

/// The side strip's layout: frames `0, every, 2·every, …` drawn at `x(f)`, a linear map
/// of the frame number onto the strip, at `s` pixels per metre.
struct SideView {
    frames: Vec<usize>,
    every: usize,
    figures: Vec<Figure>,
    /// Page x of frame 0 and pixels per frame.
    x_first: f64,
    px_per_frame: f64,
    s: f64,
    /// Page y of the strip's top and of the ground line.
    top: f64,
    ground: f64,
}

/// One stick figure in its facing frame: bones as (forward, up) pairs in metres with the
/// bone's depth towards the viewer (the body's right side).
struct Figure {
    bones: Vec<([f64; 2], [f64; 2], f64)>,
    /// The head as a circle: centre (forward, up) and radius, metres.
    head: Option<([f64; 2], f64)>,
}

impl SideView {
    fn plan(motion: &Clip, track: &Track, top: f64) -> SideView {
        let n = motion.frames();
        let every = n.div_ceil(FIGURES_MAX).max((n as f64 / FIGURES_AIM as f64).round() as usize).max(1);
        let frames: Vec<usize> = (0..n).step_by(every).collect();
        let head = head_end_site(motion, &frames);
        let figures: Vec<Figure> = frames.iter().map(|&f| Figure::new(motion, track, f, head)).collect();
        // Lay frames 0..n−1 out linearly so the figures sit at their time, with half a
        // figure's spacing free at either end.
        let span = (n.max(2) - 1) as f64;
        let strip_w = WIDTH_PX - 2.0 * PAD_PX;
        let inner_w = strip_w / (1.0 + every as f64 / span);
        let px_per_frame = inner_w / span;
        let spacing = every as f64 * px_per_frame;
        let x_first = PAD_PX + spacing / 2.0;
        // Scale: the widest reach fills 120 % of the spacing (a stride may overlap its
        // neighbour's), the tallest figure is at most FIGURE_MAX_H_PX.
        let (mut reach, mut y_lo, mut y_hi) = (0.05f64, 0.0f64, 0.1f64);
        for b in figures.iter().flat_map(|f| &f.bones) {
            reach = reach.max(b.0[0].abs()).max(b.1[0].abs());
            y_lo = y_lo.min(b.0[1]).min(b.1[1]);
            y_hi = y_hi.max(b.0[1]).max(b.1[1]);
        }
        let s = (1.2 * spacing / (2.0 * reach)).min(FIGURE_MAX_H_PX / (y_hi - y_lo));
        let ground = top + 40.0 + y_hi * s;
        SideView { frames, every, figures, x_first, px_per_frame, s, top, ground: ground.max(top + 40.0) }
    }

    fn height(&self) -> f64 {
        self.ground - self.top + 48.0
    }

    fn x(&self, f: f64) -> f64 {
        self.x_first + f * self.px_per_frame
    }

    fn write(&self, out: &mut String, input: &SvgInput) -> fmt::Result {
        let fps = input.motion.fps();
        writeln!(out, r#"<g id="side-view">"#)?;
        writeln!(
            out,
            r#"<text x="{}" y="{}"><tspan font-weight="bold">Side view</tspan><tspan dx="10" font-size="11" fill="{MUTED}">every {} ({} s), each figure seen from its right in its own facing, walking →</tspan></text>"#,
            Num(PAD_PX),
            Num(self.top + 12.0),
            if self.every == 1 { "frame".to_string() } else { frames(self.every) },
            Num(self.every as f64 / fps)
        )?;
        writeln!(
            out,
            r##"<path d="M{} {g}H{}" stroke="#9e9e9e" stroke-width="1"/>"##,
            Num(PAD_PX),
            Num(WIDTH_PX - PAD_PX),
            g = Num(self.ground)
        )?;
        for (&f, fig) in self.frames.iter().zip(&self.figures) {
            let colour = segment_of(input.segments, f).map_or(NEUTRAL, |s| clip_colour(s.clip));
            self.write_figure(out, fig, self.x(f as f64), colour)?;
            writeln!(
                out,
                r#"<text x="{}" y="{}" font-size="10" fill="{MUTED}" text-anchor="middle">{f}</text>"#,
                Num(self.x(f as f64)),
                Num(self.ground + 30.0)
            )?;
        }
        self.write_timeline(out, input)?;
        writeln!(out, "</g>")
    }

    /// Far bones (the body's left) first and faded, near bones over them.
    fn write_figure(&self, out: &mut String, fig: &Figure, cx: f64, colour: &str) -> fmt::Result {
        let (mut far, mut near) = (String::new(), String::new());
        for (a, b, depth) in &fig.bones {
            let d = if *depth < -0.03 { &mut far } else { &mut near };
            write!(
                d,
                "M{} {}L{} {}",
                Num(cx + a[0] * self.s),
                Num(self.ground - a[1] * self.s),
                Num(cx + b[0] * self.s),
                Num(self.ground - b[1] * self.s)
            )?;
        }
        for (d, opacity) in [(far, 0.4), (near, 1.0)] {
            if !d.is_empty() {
                writeln!(
                    out,
                    r#"<path class="figure" d="{d}" stroke="{colour}" stroke-opacity="{}" stroke-width="1.8" stroke-linecap="round" fill="none"/>"#,
                    Num(opacity)
                )?;
            }
        }
        if let Some((c, r)) = fig.head {
            writeln!(
                out,
                r##"<circle cx="{}" cy="{}" r="{}" fill="#ffffff" stroke="{colour}" stroke-width="1.8"/>"##,
                Num(cx + c[0] * self.s),
                Num(self.ground - c[1] * self.s),
                Num(r * self.s)
            )?;
        }
        Ok(())
    }

    /// A bar under the ground line, one piece per segment, with ticks at junctions.
    fn write_timeline(&self, out: &mut String, input: &SvgInput) -> fmt::Result {
        let n = input.motion.frames();
        let y = self.ground + 8.0;
        let last = n.saturating_sub(1) as f64;
        for s in input.segments.iter().filter(|s| s.start_frame < n && s.end_frame > s.start_frame) {
            let (a, b) = (self.x(s.start_frame as f64), self.x((s.end_frame as f64).min(last)));
            writeln!(
                out,
                r#"<rect class="timeline" x="{}" y="{}" width="{}" height="6" fill="{}"/>"#,
                Num(a),
                Num(y),
                Num((b - a).max(1.0)),
                clip_colour(s.clip)
            )?;
        }
        let mut d = String::new();
        for s in input.segments.iter().skip(1).filter(|s| s.start_frame < n) {
            write!(d, "M{} {}v10", Num(self.x(s.start_frame as f64)), Num(y - 2.0))?;
        }
        if !d.is_empty() {
            writeln!(out, r#"<path d="{d}" stroke="{TEXT}" stroke-width="1.2"/>"#)?;
        }
        Ok(())
    }
}

impl Figure {
    /// The bones of frame `f` (joint to parent, end site to its joint) inside the hips'
    /// subtree, in the facing frame: `forward = (sin h, cos h)`, depth along the body's
    /// right `forward × up = (−cos h, sin h)`, both relative to the hips' ground point.
    /// `head` (joint, point index) is drawn as a circle instead of a bone.
    fn new(motion: &Clip, track: &Track, f: usize, head: Option<(usize, usize)>) -> Figure {
        let sk = &motion.skeleton;
        let hips = sk.hips();
        let pts = motion.world_points(f);
        let (sin, cos) = track.heading_rad[f].sin_cos();
        let origin = track.hips[f];
        let local = |p: DVec3| {
            let (x, z) = (p.x - origin.x, p.z - origin.y);
            ([x * sin + z * cos, p.y], -x * cos + z * sin)
        };
        let bone = |a: usize, b: usize| {
            let ((a, da), (b, db)) = (local(pts[a]), local(pts[b]));
            (a, b, (da + db) / 2.0)
        };
        let mut bones = Vec::new();
        let mut end = sk.len();
        for (i, j) in sk.joints().iter().enumerate() {
            let inside = sk.is_in_subtree(i, hips);
            if let Some(p) = j.parent.filter(|_| inside && i != hips) {
                bones.push(bone(p, i));
            }
            if j.end_site.is_some() {
                if inside && head.is_none_or(|h| h.1 != end) {
                    bones.push(bone(i, end));
                }
                end += 1;
            }
        }
        // The head circle spans the head bone, at least 8 cm and at most 12 cm in radius.
        let head = head.map(|(j, e)| {
            let (a, b) = (local(pts[j]).0, local(pts[e]).0);
            let r = (0.5 * (b[0] - a[0]).hypot(b[1] - a[1])).clamp(0.08, 0.12);
            ([(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0], r)
        });
        Figure { bones, head }
    }
}

/// The head's end site, as (its joint, its index in [`Clip::world_points`]): the end site
/// of a joint named like "head", else the end site highest above the hips on average over
/// `frames`. Only end sites in the hips' subtree count.
fn head_end_site(motion: &Clip, frames: &[usize]) -> Option<(usize, usize)> {
    let sk = &motion.skeleton;
    let hips = sk.hips();
    let with_end = sk.joints().iter().enumerate().filter(|(_, j)| j.end_site.is_some());
    let ends: Vec<(usize, usize)> = with_end
        .enumerate()
        .map(|(k, (i, _))| (i, sk.len() + k))
        .filter(|(i, _)| sk.is_in_subtree(*i, hips) && *i != hips)
        .collect();
    if let Some(e) = ends.iter().find(|(i, _)| sk.joints()[*i].name.to_ascii_lowercase().contains("head")) {
        return Some(*e);
    }
    let mut height = vec![0.0; ends.len()];
    for &f in frames {
        let pts = motion.world_points(f);
        for (h, (_, e)) in height.iter_mut().zip(&ends) {
            *h += pts[*e].y - pts[hips].y;
        }
    }
    let best = (0..ends.len()).max_by(|&a, &b| height[a].total_cmp(&height[b]).then(b.cmp(&a)))?;
    (height[best] > 0.0).then_some(ends[best])
}

// ---------------------------------------------------------------------------------------
// Text helpers.

/// A number with at most two decimals, no trailing zeros, never `-0` (non-finite → 0).
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = (self.0 * 100.0).round() / 100.0;
        if !r.is_finite() || r == 0.0 {
            return f.write_str("0");
        }
        let s = format!("{r:.2}");
        f.write_str(s.trim_end_matches('0').trim_end_matches('.'))
    }
}

/// Page points as `x,y x,y …`.
struct Points<'a>(&'a [(f64, f64)]);

impl fmt::Display for Points<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (x, y)) in self.0.iter().enumerate() {
            write!(f, "{}{},{}", if i == 0 { "" } else { " " }, Num(*x), Num(*y))?;
        }
        Ok(())
    }
}

/// Drops points closer than [`MIN_STEP_PX`](crate::svg::MIN_STEP_PX) to the previous kept one; the last point is
/// always kept (it replaces a near kept one).
fn thin(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut pending = None;
    for p in points {
        match out.last() {
            Some(q) if (p.0 - q.0).hypot(p.1 - q.1) < MIN_STEP_PX => pending = Some(p),
            _ => {
                out.push(p);
                pending = None;
            }
        }
    }
    if let Some(p) = pending {
        if out.len() > 1 {
            out.pop();
        }
        out.push(p);
    }
    out
}

/// `s` with `&`, `<`, `>`, `"` and `'` escaped for XML text and attributes.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// "1 frame", "2 frames".
fn frames(n: usize) -> String {
    format!("{n} frame{}", if n == 1 { "" } else { "s" })
}

/// `s` cut to at most `max` characters, with an ellipsis if cut.
fn truncate(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(max.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::rotation::Axis;
    use mps_model::{Channel, DQuat, Joint, Skeleton};
    use std::f64::consts::TAU;

    const RADIUS_M: f64 = 3.0;
    const FRAMES: usize = 120;

    /// Hips with two legs (hip → foot, toe end site pointing forward) and a chest with a
    /// head.
    fn skeleton() -> Skeleton {
        let j = |name: &str, parent: Option<usize>, offset: DVec3, end_site: Option<DVec3>| Joint {
            name: name.into(),
            parent,
            offset,
            channels: vec![Channel::Rotation(Axis::Z), Channel::Rotation(Axis::X), Channel::Rotation(Axis::Y)],
            end_site,
        };
        let toe = Some(DVec3::new(0.0, 0.0, 0.15));
        Skeleton::new(vec![
            j("hips", None, DVec3::new(0.0, 0.9, 0.0), None),
            j("hip_l", Some(0), DVec3::new(0.1, 0.0, 0.0), None),
            j("foot_l", Some(1), DVec3::new(0.0, -0.9, 0.0), toe),
            j("hip_r", Some(0), DVec3::new(-0.1, 0.0, 0.0), None),
            j("foot_r", Some(3), DVec3::new(0.0, -0.9, 0.0), toe),
            j("chest", Some(0), DVec3::new(0.0, 0.5, 0.0), None),
            j("head", Some(5), DVec3::new(0.0, 0.15, 0.0), Some(DVec3::new(0.0, 0.2, 0.0))),
        ])
        .unwrap()
    }

    /// One turn of the default `circle:radius=3` (centre (3, 0), starting at the origin
    /// heading +z), facing along it, feet lifting 10 cm in turn, one stride a second.
    fn circle_walk(frames: usize) -> Clip {
        let sk = skeleton();
        let (mut t, mut r) = (Vec::new(), Vec::new());
        for f in 0..frames {
            let theta = TAU * f as f64 / (frames.max(2) - 1) as f64;
            let phase = (TAU * f as f64 / 30.0).sin();
            let (lift_l, lift_r) = (0.1 * phase.max(0.0), 0.1 * (-phase).max(0.0));
            for (i, j) in sk.joints().iter().enumerate() {
                t.push(match i {
                    0 => DVec3::new(RADIUS_M - RADIUS_M * theta.cos(), 0.9, RADIUS_M * theta.sin()),
                    2 => j.offset + DVec3::Y * lift_l,
                    4 => j.offset + DVec3::Y * lift_r,
                    _ => j.offset,
                });
                r.push(if i == 0 { DQuat::from_rotation_y(theta) } else { DQuat::IDENTITY });
            }
        }
        Clip::new("circle walk", sk, 1.0 / 30.0, t, r).unwrap()
    }

    fn segments() -> Vec<SvgSegment> {
        let names = ["walk_normal", "walk_feminine", "walk_normal", "a&b <c> \"d\""];
        let clips = [0, 1, 0, 12];
        (0..4)
            .map(|k| SvgSegment {
                start_frame: k * 30,
                end_frame: (k + 1) * 30,
                clip: clips[k],
                clip_name: names[k].to_string(),
            })
            .collect()
    }

    fn render(motion: &Clip, route: Option<&Route>, contacts: &[u8], segments: &[SvgSegment]) -> String {
        let feet = [motion.skeleton.find("foot_l"), motion.skeleton.find("foot_r")];
        let feet = feet[0].zip(feet[1]).map(|(l, r)| [l, r]);
        render_svg(&SvgInput { motion, route, feet, contacts, segments, title: "test & <title>" })
    }

    /// Checks that every tag is closed in order, attributes are quoted, `&` starts an
    /// entity and there is one root element. Returns the element names in order.
    fn check_xml(svg: &str) -> Vec<String> {
        let mut stack: Vec<String> = Vec::new();
        let mut names = Vec::new();
        let mut rest = svg.trim();
        let mut roots = 0;
        while let Some(open) = rest.find('<') {
            check_text(&rest[..open]);
            let close = rest[open..].find('>').expect("unterminated tag") + open;
            let tag = &rest[open + 1..close];
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop().as_deref(), Some(name.trim()), "mismatched </{name}>");
            } else {
                let self_closing = tag.ends_with('/');
                let body = tag.trim_end_matches('/');
                let name: String = body.chars().take_while(|c| !c.is_whitespace()).collect();
                assert!(!name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric()), "bad tag <{tag}>");
                assert_eq!(body.matches('"').count() % 2, 0, "unbalanced quotes in <{tag}>");
                check_text(body);
                if stack.is_empty() {
                    roots += 1;
                }
                names.push(name.clone());
                if !self_closing {
                    stack.push(name);
                }
            }
            rest = &rest[close + 1..];
        }
        assert!(stack.is_empty(), "unclosed {stack:?}");
        assert_eq!(roots, 1);
        assert!(rest.trim().is_empty());
        names
    }

    fn check_text(text: &str) {
        assert!(!text.contains('<') && !text.contains('>'), "raw bracket in {text:?}");
        for (i, _) in text.match_indices('&') {
            let entity = &text[i..text[i..].find(';').map_or(text.len(), |k| i + k + 1)];
            assert!(["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"].contains(&entity), "raw & in {text:?}");
        }
    }

    /// Runs `xmllint --noout` on the SVG when xmllint is installed.
    fn xmllint(svg: &str, tag: &str) {
        let path = std::env::temp_dir().join(format!("mps-svg-test-{}-{tag}.svg", std::process::id()));
        std::fs::write(&path, svg).unwrap();
        if let Ok(out) = std::process::Command::new("xmllint").arg("--noout").arg(&path).output() {
            assert!(out.status.success(), "xmllint: {}", String::from_utf8_lossy(&out.stderr));
        }
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn circle_walk_draws_every_part() {
        let motion = circle_walk(FRAMES);
        let route = Route::parse("circle:radius=3").unwrap();
        let segs = segments();
        let svg = render(&motion, Some(&route), &[], &segs);
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        let names = check_xml(&svg);
        xmllint(&svg, "circle");
        assert!(names.contains(&"polyline".to_string()) && names.contains(&"ellipse".to_string()));
        // One polyline per segment, in order, in its clip's colour (clip 12 cycles to 2).
        let seg_lines: Vec<&str> = svg.lines().filter(|l| l.contains(r#"class="seg""#)).collect();
        assert_eq!(seg_lines.len(), 4);
        for (line, colour) in seg_lines.iter().zip(["#1f77b4", "#ff7f0e", "#1f77b4", "#2ca02c"]) {
            assert!(line.contains(&format!(r#"stroke="{colour}""#)), "{line}");
        }
        // Four strides: footprints of both feet from the derived contacts.
        let (left, right) = (svg.matches(r#"class="foot-l""#).count(), svg.matches(r#"class="foot-r""#).count());
        assert!((3..=5).contains(&left) && (3..=5).contains(&right), "{left} left, {right} right");
        // Junctions, the route, its markers, the legend with escaped names, the title.
        assert_eq!(svg.matches(r#"class="junctions""#).count(), 1);
        assert_eq!(svg.matches(r#"class="route""#).count(), 1);
        assert!(svg.contains("a&amp;b &lt;c&gt; &quot;d&quot; ×1"));
        assert!(svg.contains("walk_normal ×2"));
        assert!(svg.contains("test &amp; &lt;title&gt;") && svg.contains("120 frames · 4 s at 30 fps"));
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        // Side view: about 13 figures, each labelled with its frame.
        let figures = svg.matches(r#"class="figure""#).count();
        assert!((12..=40).contains(&figures), "{figures} figure paths");
        assert!(svg.contains(">108</text>"));
        assert!(svg.len() < 60_000, "{} bytes", svg.len());
        assert_eq!(svg, render(&motion, Some(&route), &[], &segs), "not deterministic");
    }

    #[test]
    fn given_contacts_place_one_footprint_per_run() {
        let motion = circle_walk(FRAMES);
        // Left planted in frames 0–9 and 40–49, right in 20–29; both at 100–119.
        let contacts: Vec<u8> = (0..FRAMES)
            .map(|f| match f {
                0..=9 | 40..=49 => 1,
                20..=29 => 2,
                100.. => 3,
                _ => 0,
            })
            .collect();
        let svg = render(&motion, None, &contacts, &segments());
        assert_eq!(svg.matches(r#"class="foot-l""#).count(), 3);
        assert_eq!(svg.matches(r#"class="foot-r""#).count(), 2);
        check_xml(&svg);
    }

    #[test]
    fn degenerate_inputs_render() {
        let one = circle_walk(1);
        let sk = skeleton();
        let still = Clip::new(
            "still",
            sk.clone(),
            0.1,
            sk.joints().iter().map(|j| j.offset).cycle().take(sk.len() * 5).collect(),
            vec![DQuat::IDENTITY; sk.len() * 5],
        )
        .unwrap();
        let empty = Clip::new("empty", sk, 0.1, vec![], vec![]).unwrap();
        let bad_segments =
            [SvgSegment { start_frame: 3, end_frame: 1_000, clip: usize::MAX, clip_name: String::new() }];
        for (tag, motion) in [("one", &one), ("still", &still), ("empty", &empty)] {
            for segs in [&[][..], &bad_segments[..]] {
                for feet in [None, Some([2, 4]), Some([99, 4])] {
                    let input = SvgInput { motion, route: None, feet, contacts: &[1], segments: segs, title: "" };
                    let svg = render_svg(&input);
                    check_xml(&svg);
                    assert!(!svg.contains("NaN") && !svg.contains("inf"), "{tag}");
                }
            }
        }
        let svg = render(&still, None, &[], &[]);
        xmllint(&svg, "still");
        assert!(svg.contains(r#"class="root""#) && svg.contains("root path (hips on the ground)"));
    }

    #[test]
    fn top_view_is_seen_from_above() {
        // The default circle turns left (towards +x from +z): counter-clockwise from
        // above, so its quarter point (3, 3) is left of its start on the page.
        let route = Route::parse("circle:radius=3").unwrap();
        let track = Track::new(&circle_walk(10), None);
        let view = TopView::fit(Some(&route), &track, &[]);
        let (start, quarter) = (view.page(route.start()), view.page(route.point_at(route.length_m() / 4.0)));
        assert!(quarter.0 < start.0 && quarter.1 < start.1, "{start:?} {quarter:?}");
        // 1:1 aspect and the whole route inside the plot.
        assert!((view.w / (view.x1 - view.x0) - view.h / (view.z1 - view.z0)).abs() < 1e-9);
        for p in route.polyline() {
            let (x, y) = view.page(*p);
            assert!(x > view.ox && x < view.ox + view.w && y > view.oy && y < view.oy + view.h);
        }
    }

    #[test]
    fn figures_face_forward_and_left_prints_lie_left() {
        let motion = circle_walk(FRAMES);
        let feet = Some([2, 4]);
        let track = Track::new(&motion, feet);
        for f in (0..FRAMES).step_by(7) {
            // The toes (end sites 0 and 1) point forward of the feet in the facing frame.
            let fig = Figure::new(&motion, &track, f, head_end_site(&motion, &[f]));
            let toes: Vec<_> = fig.bones.iter().filter(|b| (b.1[0] - b.0[0] - 0.15).abs() < 1e-9).collect();
            assert_eq!(toes.len(), 2, "frame {f}");
            // The left leg is away from the viewer, the right towards.
            assert!(toes.iter().any(|b| b.2 < -0.05) && toes.iter().any(|b| b.2 > 0.05));
            assert!(fig.head.is_some());
            let expected = TAU * f as f64 / (FRAMES - 1) as f64;
            assert!(wrap_angle(track.heading_rad[f] - expected).abs() < 1e-9, "frame {f}");
        }
        // On a left turn the left foot is inside the circle (nearer its centre (3, 0)).
        let prints = footprints(&track, &[]);
        let centre = DVec2::new(RADIUS_M, 0.0);
        for p in &prints {
            let d = p.at.distance(centre);
            assert!(if p.left { d < RADIUS_M } else { d > RADIUS_M }, "{d}");
        }
    }

    #[test]
    fn helpers() {
        let cases = [(0.0, "0"), (-0.001, "0"), (2.5, "2.5"), (3.0, "3"), (-1.234, "-1.23"), (f64::NAN, "0")];
        for (v, text) in cases {
            assert_eq!(Num(v).to_string(), text);
        }
        let pts = thin([(0.0, 0.0), (0.5, 0.0), (2.0, 0.0), (2.3, 0.0), (2.6, 0.0)].into_iter());
        assert_eq!(pts, vec![(0.0, 0.0), (2.6, 0.0)]);
        assert_eq!(thin([(1.0, 1.0)].into_iter()), vec![(1.0, 1.0)]);
        assert_eq!(escape("a&b<c>\"d'"), "a&amp;b&lt;c&gt;&quot;d&apos;");
        assert_eq!(truncate("abcdef", 4), "abc…");
        // Left low in frames 0–1 (a pair), right low in 0 and 2 (never two in a row).
        let feet = [[DVec3::ZERO, DVec3::ZERO], [DVec3::ZERO, DVec3::Y], [DVec3::Y * 0.5, DVec3::ZERO]];
        assert_eq!(derive_contacts(&feet), vec![1, 1, 0]);
    }
}
