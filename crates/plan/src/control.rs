//! What a user asks of the motion besides the route: a style (a clip label) and a mean
//! speed, for the whole route (`--style`, `--speed`) or per stretch (a JSON route's
//! `"segments"`, [`mps_model::route::Segment`]; a stretch's missing field inherits the
//! command line's).
//!
//! The searches see it through the cost model, as a filter and extra cost terms:
//!
//! - **Filter.** Where every stretch names a style, only the vertices of clips carrying
//!   one of those labels take part ([`Control::allowed`], applied with
//!   [`PlanGraph::restrict`]); with one style for the whole route that is the whole
//!   constraint.
//! - **Style per stretch.** A vertex placed over `[s, s + a]` pays `off_style_per_m`
//!   (`--off-style-cost`, 10 per metre: a tenfold drop in fitness every 10 cm) for each
//!   metre of that interval lying in a stretch whose style its clip lacks, except within
//!   `style_window_m` (`--style-window`, 1 m) of a boundary with a neighbouring stretch
//!   whose style it has. So the change of style can happen anywhere in a 2 m window
//!   around the boundary, at the junction the transition costs find smoothest, and
//!   practically nowhere else.
//! - **Speed.** A vertex pays `speed_per_m · ℓ · |ln(v / V)|` (`--speed-cost`, 15) for the
//!   ℓ metres it covers in a stretch with target V, v its measured mean forward speed:
//!   per metre of route ([`crate::view`]), so a whole route at 10 % off
//!   the target costs about 1.4 factors of ten per metre.
//!
//! All terms are ≥ 0 and added to the fitness. Their least value wherever a vertex is
//! placed ([`Control::floor`]: the speed term at the nearest stretch target) is added to
//! the heuristic's fitness lower bounds ([`crate::heuristic`], through
//! [`PlanGraph::step_floor`]), so those stay lower bounds and A* stays optimal. A target speed outside
//! what the allowed clips do (the least and greatest of their mean forward speeds over
//! their moving vertices) is refused before any search, naming the range.

use crate::view::PlanGraph;
use mps_model::formats::graph::GraphFile;
use mps_model::route::Route;

/// Why a control request cannot be met.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A style no clip carries (bad input).
    #[error("{origin}: no clip is labelled {style:?}; the graph's labels are {}", known.join(", "))]
    UnknownStyle {
        /// Where it was asked for: `--style` or `route segment K`.
        origin: String,
        /// The label asked for.
        style: String,
        /// Every label of the graph's clips.
        known: Vec<String>,
    },
    /// A target speed the clips cannot do (no result).
    #[error("{origin}: a mean speed of {target} m/s is outside what the {which} can do: {lo:.2} to {hi:.2} m/s (their clips' mean forward speeds, 5 % either side allowed)")]
    SpeedOutOfRange {
        /// Where it was asked for.
        origin: String,
        /// The target, m/s.
        target: f64,
        /// Which clips: `graph's clips` or `clips labelled "x"`.
        which: String,
        /// Slowest clip, m/s.
        lo: f64,
        /// Fastest clip, m/s.
        hi: f64,
    },
    /// More distinct styles than [`MAX_STYLES`] (bad input).
    #[error("the route's segments ask for {count} different styles; at most 64 are supported")]
    TooManyStyles {
        /// How many.
        count: usize,
    },
    /// Clips with the style exist, but none moves forward.
    #[error("{origin}: no clip labelled {style:?} moves forward in the graph, so it cannot follow a route")]
    NoMovingClip {
        /// Where it was asked for.
        origin: String,
        /// The label.
        style: String,
    },
}

/// Relative slack of the speed range check: a target within 5 % of what the clips do is
/// planned (the speed term is a cost, so the plan comes as near as the clips allow). With
/// one clip of a style the range is a single speed, and half a percent refused a target
/// of 0.6 m/s for a clip at 0.598 (outside probe).
pub const SPEED_SLACK: f64 = 0.05;

/// Most distinct styles one route may ask for (a bit each per vertex).
pub const MAX_STYLES: usize = 64;

/// One stretch as asked for: the segment's own fields or the command line's, and where
/// each came from (for messages).
struct Asked {
    from_m: f64,
    to_m: f64,
    style: Option<String>,
    speed_m_per_s: Option<f64>,
    style_origin: String,
    speed_origin: String,
}

/// One stretch of the route, resolved: `[from_m, to_m)` with its style (an index into
/// [`Control::styles`]) and target speed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Stretch {
    from_m: f64,
    to_m: f64,
    style: Option<usize>,
    speed_m_per_s: Option<f64>,
}

/// The weights of the control terms (part of the plan's [`crate::Config`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Cost per metre placed in a stretch of another style.
    pub off_style_per_m: f64,
    /// Half-width of the window around a style boundary where either style is free, m.
    pub style_window_m: f64,
    /// Cost per metre per unit of |ln(speed / target)|.
    pub speed_per_m: f64,
}

/// A control request resolved against one graph and route (see the module docs).
#[derive(Debug, Clone)]
pub struct Control {
    stretches: Vec<Stretch>,
    /// The distinct styles asked for.
    styles: Vec<String>,
    /// Per vertex, bit k set if its clip carries `styles[k]` (at most 64 styles).
    has: Vec<u64>,
    /// Per vertex, ln of its speed (−∞ for a vertex that does not move).
    ln_speed: Vec<f64>,
    weights: Weights,
}

impl Control {
    /// Resolves `--style` / `--speed` (`style`, `speed_m_per_s`) and the route's segments
    /// on `graph` (whose planner view is `pg`). `None` when nothing is asked.
    pub fn new(
        graph: &GraphFile,
        pg: &PlanGraph,
        route: &Route,
        style: Option<&str>,
        speed_m_per_s: Option<f64>,
        weights: Weights,
    ) -> Result<Option<Control>, ControlError> {
        let style = style.map(str::to_lowercase);
        let mut asked: Vec<Asked> = Vec::new();
        let mut from_m = 0.0;
        for (i, seg) in route.segments().iter().enumerate() {
            let here = format!("route segment {}", i + 1);
            let origin = |own: bool, flag: &str| if own { here.clone() } else { flag.to_string() };
            asked.push(Asked {
                from_m,
                to_m: seg.to_m,
                style: seg.style.clone().or_else(|| style.clone()),
                speed_m_per_s: seg.speed_m_per_s.or(speed_m_per_s),
                style_origin: origin(seg.style.is_some(), "--style"),
                speed_origin: origin(seg.speed_m_per_s.is_some(), "--speed"),
            });
            from_m = seg.to_m;
        }
        if from_m < route.length_m() || asked.is_empty() {
            asked.push(Asked {
                from_m,
                to_m: route.length_m(),
                style: style.clone(),
                speed_m_per_s,
                style_origin: "--style".into(),
                speed_origin: "--speed".into(),
            });
        }
        if asked.iter().all(|a| a.style.is_none() && a.speed_m_per_s.is_none()) {
            return Ok(None);
        }
        let known: Vec<String> = {
            let mut k: Vec<String> = graph.clips.iter().flat_map(|c| c.labels.iter().cloned()).collect();
            k.sort();
            k.dedup();
            k
        };
        let mut styles: Vec<String> = Vec::new();
        for a in &asked {
            if let Some(s) = &a.style {
                if !known.contains(s) {
                    return Err(ControlError::UnknownStyle { origin: a.style_origin.clone(), style: s.clone(), known });
                }
                if !styles.contains(s) {
                    styles.push(s.clone());
                }
            }
        }
        if styles.len() > MAX_STYLES {
            return Err(ControlError::TooManyStyles { count: styles.len() });
        }
        let clip_has: Vec<u64> = graph
            .clips
            .iter()
            .map(|c| styles.iter().enumerate().filter(|(_, s)| c.labels.contains(s)).fold(0, |m, (k, _)| m | 1 << k))
            .collect();
        let has: Vec<u64> = (0..pg.len()).map(|v| clip_has[pg.clip[v] as usize]).collect();
        let clip_speeds = clip_speeds(graph, pg);
        let mut stretches = Vec::with_capacity(asked.len());
        for Asked { from_m, to_m, style: s, speed_m_per_s: speed, style_origin, speed_origin } in asked {
            let k = s.as_ref().and_then(|s| styles.iter().position(|x| x == s));
            let speeds: Vec<f64> = clip_speeds
                .iter()
                .enumerate()
                .filter(|&(c, v)| v.is_some() && k.is_none_or(|k| clip_has[c] & (1 << k) != 0))
                .filter_map(|(_, v)| *v)
                .collect();
            if let (Some(s), true) = (&s, speeds.is_empty()) {
                return Err(ControlError::NoMovingClip { origin: style_origin, style: s.clone() });
            }
            if let Some(target) = speed {
                let lo = speeds.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                // [`SPEED_SLACK`]: a target near the clips' range is planned as near as
                // they allow.
                if !(target >= lo * (1.0 - SPEED_SLACK) && target <= hi * (1.0 + SPEED_SLACK)) {
                    let which = s.as_ref().map_or("graph's clips".to_string(), |s| format!("clips labelled {s:?}"));
                    return Err(ControlError::SpeedOutOfRange { origin: speed_origin, target, which, lo, hi });
                }
            }
            stretches.push(Stretch { from_m, to_m, style: k, speed_m_per_s: speed });
        }
        let ln_speed = pg.speed_m_per_s.iter().map(|s| if *s > 0.0 { s.ln() } else { f64::NEG_INFINITY }).collect();
        Ok(Some(Control { stretches, styles, has, ln_speed, weights }))
    }

    /// The styles asked for, in order of first use.
    pub fn styles(&self) -> &[String] {
        &self.styles
    }

    /// The vertices that may take part: `None` unless every stretch names a style, else
    /// those whose clip carries one of the styles.
    pub fn allowed(&self) -> Option<Vec<bool>> {
        if self.stretches.iter().any(|s| s.style.is_none()) {
            return None;
        }
        Some(self.has.iter().map(|&m| m != 0).collect())
    }

    /// True if the only control is one style over the whole route (the filter is then
    /// the whole constraint and no cost term applies).
    pub fn is_filter_only(&self) -> bool {
        self.stretches.iter().all(|s| s.speed_m_per_s.is_none()) && self.styles.len() <= 1 && self.allowed().is_some()
    }

    /// The control cost of vertex `v` covering the route from `s_m` to `s_m + advance_m`.
    pub fn cost(&self, v: usize, s_m: f64, advance_m: f64) -> f64 {
        let (a, b) = (s_m, s_m + advance_m.max(0.0));
        let last = self.stretches.len() - 1;
        let mut total = 0.0;
        for (i, st) in self.stretches.iter().enumerate() {
            // The first stretch reaches back before the start and the last past the end.
            let lo = if i == 0 { f64::NEG_INFINITY } else { st.from_m };
            let hi = if i == last { f64::INFINITY } else { st.to_m };
            let overlap = b.min(hi) - a.max(lo);
            if overlap <= 0.0 {
                continue;
            }
            if let Some(target) = st.speed_m_per_s {
                total += self.weights.speed_per_m * overlap * (self.ln_speed[v] - target.ln()).abs().min(10.0);
            }
            if let Some(k) = st.style {
                if self.has[v] & (1 << k) == 0 {
                    // Shrink the charged part by the window at a boundary whose neighbour's
                    // style this vertex has (or that has no style).
                    let w = self.weights.style_window_m;
                    let free_near = |j: usize| self.stretches[j].style.is_none_or(|n| self.has[v] & (1 << n) != 0);
                    let lo = if i > 0 && free_near(i - 1) { lo + w } else { lo };
                    let hi = if i < last && free_near(i + 1) { hi - w } else { hi };
                    let charged = b.min(hi) - a.max(lo);
                    if charged > 0.0 {
                        total += self.weights.off_style_per_m * charged;
                    }
                }
            }
        }
        total
    }

    /// A lower bound on [`Control::cost`] of vertex `v` advancing `advance_m`, wherever
    /// it is placed: its speed term at the stretch target nearest its pace (0 if a stretch
    /// has no target); the style term's least is 0 (the window, or its own stretch).
    pub fn floor(&self, v: usize, advance_m: f64) -> f64 {
        let mut least = f64::INFINITY;
        for st in &self.stretches {
            let Some(target) = st.speed_m_per_s else { return 0.0 };
            least = least.min((self.ln_speed[v] - target.ln()).abs().min(10.0));
        }
        if least.is_finite() {
            self.weights.speed_per_m * advance_m.max(0.0) * least
        } else {
            0.0
        }
    }

    /// True if any stretch asks for a speed.
    pub fn has_speed(&self) -> bool {
        self.stretches.iter().any(|s| s.speed_m_per_s.is_some())
    }

    /// The stretches as text for the plan's parameters: `0-12:normal@-;12-24:feminine@1.2`.
    pub fn describe(&self) -> String {
        let parts: Vec<String> = self
            .stretches
            .iter()
            .map(|s| {
                let style = s.style.map_or("-", |k| self.styles[k].as_str());
                let speed = s.speed_m_per_s.map_or("-".to_string(), |v| v.to_string());
                format!("{}-{}:{style}@{speed}", s.from_m, s.to_m)
            })
            .collect();
        parts.join(";")
    }
}

/// Each clip's mean forward speed over its vertices that move forward (time-weighted:
/// their advance over their duration), `None` for a clip without any.
pub fn clip_speeds(graph: &GraphFile, pg: &PlanGraph) -> Vec<Option<f64>> {
    let mut sum = vec![(0.0f64, 0.0f64); graph.clips.len()];
    for v in (0..pg.len()).filter(|&v| pg.advance_m[v] > 1e-4) {
        let c = &mut sum[pg.clip[v] as usize];
        c.0 += pg.advance_m[v];
        c.1 += pg.added_frames[v] as f64 / graph.body.fps;
    }
    sum.into_iter().map(|(d, t)| (t > 0.0).then(|| d / t)).collect()
}
