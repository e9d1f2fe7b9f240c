//! The top view: the ground plane from above, route, path, junction ticks, footprints.

use super::*;

/// The mapping from the ground plane to the page: `px = ox ± (x − x0)·s`,
/// `py = oy + (z1 − z)·s`, at `s` pixels per metre.
pub(super) struct TopView {
    pub(super) x0: f64,
    pub(super) x1: f64,
    pub(super) z0: f64,
    pub(super) z1: f64,
    pub(super) s: f64,
    pub(super) ox: f64,
    pub(super) oy: f64,
    pub(super) w: f64,
    pub(super) h: f64,
}

impl TopView {
    /// Fits the bounding box of the route, the hips' path and the footprints, with a
    /// margin of 6 % of its larger side (at least 0.5 m) and at least 2 m per side.
    pub(super) fn fit(route: Option<&Route>, track: &Track, prints: &[Footprint]) -> TopView {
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
    pub(super) fn page(&self, p: DVec2) -> (f64, f64) {
        let px = if X_TO_THE_LEFT { self.ox + (self.x1 - p.x) * self.s } else { self.ox + (p.x - self.x0) * self.s };
        (px, self.oy + (self.z1 - p.y) * self.s)
    }

    /// The page direction (unit, y down) of a ground direction.
    pub(super) fn page_dir(&self, d: DVec2) -> (f64, f64) {
        let (dx, dy) = (if X_TO_THE_LEFT { -d.x } else { d.x }, -d.y);
        let len = dx.hypot(dy);
        if len > 1e-12 {
            (dx / len, dy / len)
        } else {
            (0.0, -1.0)
        }
    }

    pub(super) fn write(&self, out: &mut String, input: &SvgInput, track: &Track, prints: &[Footprint]) -> fmt::Result {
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
    pub(super) fn write_grid(&self, out: &mut String) -> fmt::Result {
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
    pub(super) fn route_px(&self) -> f64 {
        (0.3 * self.s).clamp(6.0, 16.0)
    }

    pub(super) fn write_route(&self, out: &mut String, route: &Route) -> fmt::Result {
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

    pub(super) fn write_footprints(&self, out: &mut String, prints: &[Footprint]) -> fmt::Result {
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
    pub(super) fn write_path(&self, out: &mut String, segments: &[SvgSegment], track: &Track) -> fmt::Result {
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
    pub(super) fn write_junctions(&self, out: &mut String, segments: &[SvgSegment], track: &Track) -> fmt::Result {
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
    pub(super) fn write_caption(&self, out: &mut String) -> fmt::Result {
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
pub(super) fn write_arrow(out: &mut String, cx: f64, cy: f64, dx: f64, dy: f64, a: f64, fill: &str) -> fmt::Result {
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
pub(super) fn nice_steps() -> impl Iterator<Item = f64> {
    (-1..6).flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
}
