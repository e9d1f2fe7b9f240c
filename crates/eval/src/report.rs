//! The report: one flat record of every figure, as JSON or as a short table.

/// Every figure `evaluate` measures, in SI units. Serialises to one flat JSON object;
/// figures that could not be measured (route metrics without a route, foot metrics
/// without feet) are `null`, and `notes` says why.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Report {
    /// The clip's name.
    pub name: String,
    /// Frames measured: the clip's frames less the `skipped_frames` rest-pose frames.
    pub frames: usize,
    /// Frames per second.
    pub fps: f64,
    /// The measured frames × frame time, seconds.
    pub duration_s: f64,
    /// Leading rest-pose frames left out of every figure (the file has `frames +
    /// skipped_frames` frames).
    pub skipped_frames: usize,
    /// Metres per unit of the clip, as used.
    pub scale: f64,
    /// The unit's name (`m`, `cm`, `in`, `cmu`, …, or `custom` for an explicit scale that
    /// is none of them).
    pub unit: String,
    /// Standing height of the figure, metres.
    pub height_m: f64,
    /// The joint whose trajectory the root metrics follow.
    pub root_joint: String,
    /// Ground distance travelled by the root (sum of its per-frame ground steps).
    pub root_path_m: f64,
    /// Ground distance from the root's first position to its last.
    pub root_displacement_m: f64,
    /// `root_path_m` over the time from the first frame to the last.
    pub mean_speed_m_per_s: f64,
    /// Total signed heading change of the root (left turns positive).
    pub heading_change_rad: f64,
    /// Largest per-frame 3-D root displacement (a teleport shows here), or the pelvis' where
    /// the root is a joint above it (such as a ground point that follows it) and the
    /// pelvis' step is the larger.
    pub max_root_step_m: f64,
    /// The frame that makes that step (from the frame before).
    pub max_root_step_frame: usize,
    /// Largest per-frame change of any joint's local rotation.
    pub max_joint_jump_rad: f64,
    /// The joint that makes it.
    pub max_joint_jump_joint: String,
    /// The frame that makes it (from the frame before).
    pub max_joint_jump_frame: usize,
    /// The joints used as the feet, `[left, right]`.
    pub feet: Option<[String; 2]>,
    /// Fraction of foot-frames (steps of either foot) in contact.
    pub contact_fraction: Option<f64>,
    /// Mean horizontal speed of a foot in contact.
    pub foot_skate_m_per_s: Option<f64>,
    /// Fraction of frames in which a foot in contact moves faster than the threshold.
    pub foot_skate_ratio: Option<f64>,
    /// The route's canonical spec.
    pub route: Option<String>,
    /// The route's length.
    pub route_length_m: Option<f64>,
    /// Mean distance from the root's ground point to the route.
    pub route_mean_m: Option<f64>,
    /// Mean distance from the pelvis' ground point to the route: `route_mean_m` where the
    /// root is the pelvis; where the root is a joint above it that follows the route (a
    /// trajectory, as `mps assemble` writes one), this shows the pelvis' own sway about it.
    pub pelvis_route_mean_m: Option<f64>,
    /// 95th percentile of the root's distance to the route.
    pub route_p95_m: Option<f64>,
    /// Maximum of that distance.
    pub route_max_m: Option<f64>,
    /// Distance from the last frame's root to the route's end point.
    pub route_end_m: Option<f64>,
    /// Share of the route's length covered, 0 to 1.
    pub route_coverage: Option<f64>,
    /// Why a figure is missing, or what was assumed.
    pub notes: Vec<String>,
}

impl Report {
    /// The report as one line of JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// A short aligned table of key, value and unit, then the notes.
    pub fn to_table(&self) -> String {
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        let f3 = |v: f64| format!("{v:.3}");
        let mut rows: Vec<(&str, String, &str)> = vec![
            ("clip", self.name.clone(), ""),
            ("frames", self.frames.to_string(), ""),
            ("fps", format!("{:.2}", self.fps), "1/s"),
            ("duration", f3(self.duration_s), "s"),
            ("skipped frames", self.skipped_frames.to_string(), ""),
            ("scale", format!("{} ({})", self.scale, self.unit), "m/unit"),
            ("height", f3(self.height_m), "m"),
            ("root joint", self.root_joint.clone(), ""),
            ("root path", f3(self.root_path_m), "m"),
            ("root displacement", f3(self.root_displacement_m), "m"),
            ("mean speed", f3(self.mean_speed_m_per_s), "m/s"),
            ("heading change", f3(self.heading_change_rad), "rad"),
            ("max root step", format!("{:.3} (frame {})", self.max_root_step_m, self.max_root_step_frame), "m"),
            (
                "max joint jump",
                format!(
                    "{:.3} ({}, frame {})",
                    self.max_joint_jump_rad, self.max_joint_jump_joint, self.max_joint_jump_frame
                ),
                "rad",
            ),
            ("feet", self.feet.as_ref().map_or("-".into(), |f| f.join(", ")), ""),
            ("contact fraction", opt(self.contact_fraction), ""),
            ("foot skate", opt(self.foot_skate_m_per_s), "m/s"),
            ("foot skate ratio", opt(self.foot_skate_ratio), ""),
        ];
        if let Some(route) = &self.route {
            rows.extend([
                ("route", route.clone(), ""),
                ("route length", opt(self.route_length_m), "m"),
                ("route mean", opt(self.route_mean_m), "m"),
                ("pelvis route mean", opt(self.pelvis_route_mean_m), "m"),
                ("route p95", opt(self.route_p95_m), "m"),
                ("route max", opt(self.route_max_m), "m"),
                ("route end", opt(self.route_end_m), "m"),
                ("route coverage", opt(self.route_coverage), ""),
            ]);
        }
        let key_w = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
        // Long values (names, route specs) do not widen the unit column of every row.
        let val_w = rows.iter().map(|r| r.1.chars().count()).filter(|&w| w <= 24).max().unwrap_or(0);
        let mut out = String::new();
        for (key, value, unit) in rows {
            let line = format!("{key:<key_w$}  {value:<val_w$}  {unit}");
            out.push_str(line.trim_end());
            out.push('\n');
        }
        for note in &self.notes {
            out.push_str(&format!("note: {note}\n"));
        }
        out
    }
}
