//! The legend: the clips' colours and the marks.

use super::*;

pub(super) struct Legend {
    pub(super) rows: Vec<LegendRow>,
}

pub(super) enum LegendRow {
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
    pub(super) fn new(input: &SvgInput) -> Legend {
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

    pub(super) fn height(&self) -> f64 {
        self.rows.len() as f64 * LEGEND_ROW_PX + 8.0
    }

    pub(super) fn write(&self, out: &mut String) -> fmt::Result {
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
