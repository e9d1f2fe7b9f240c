//! The side view: a strip of stick figures in each frame's facing frame, and the timeline.

use super::*;

/// The side strip's layout: frames `0, every, 2·every, …` drawn at `x(f)`, a linear map
/// of the frame number onto the strip, at `s` pixels per metre.
pub(super) struct SideView {
    pub(super) frames: Vec<usize>,
    pub(super) every: usize,
    pub(super) figures: Vec<Figure>,
    /// Page x of frame 0 and pixels per frame.
    pub(super) x_first: f64,
    pub(super) px_per_frame: f64,
    pub(super) s: f64,
    /// Page y of the strip's top and of the ground line.
    pub(super) top: f64,
    pub(super) ground: f64,
}

/// One stick figure in its facing frame: bones as (forward, up) pairs in metres with the
/// bone's depth towards the viewer (the body's right side).
pub(super) struct Figure {
    pub(super) bones: Vec<([f64; 2], [f64; 2], f64)>,
    /// The head as a circle: centre (forward, up) and radius, metres.
    pub(super) head: Option<([f64; 2], f64)>,
}

impl SideView {
    pub(super) fn plan(motion: &Clip, track: &Track, top: f64) -> SideView {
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

    pub(super) fn height(&self) -> f64 {
        self.ground - self.top + 48.0
    }

    pub(super) fn x(&self, f: f64) -> f64 {
        self.x_first + f * self.px_per_frame
    }

    pub(super) fn write(&self, out: &mut String, input: &SvgInput) -> fmt::Result {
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
    pub(super) fn write_figure(&self, out: &mut String, fig: &Figure, cx: f64, colour: &str) -> fmt::Result {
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
    pub(super) fn write_timeline(&self, out: &mut String, input: &SvgInput) -> fmt::Result {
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
    pub(super) fn new(motion: &Clip, track: &Track, f: usize, head: Option<(usize, usize)>) -> Figure {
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
pub(super) fn head_end_site(motion: &Clip, frames: &[usize]) -> Option<(usize, usize)> {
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
