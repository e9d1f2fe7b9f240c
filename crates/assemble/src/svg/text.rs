//! Text helpers: numbers, point lists, thinning, escaping.

use super::*;

/// A number with at most two decimals, no trailing zeros, never `-0` (non-finite → 0).
pub(super) struct Num(pub(super) f64);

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
pub(super) struct Points<'a>(pub(super) &'a [(f64, f64)]);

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
pub(super) fn thin(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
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

/// `s` with `&`, `<`, `>`, `"` and `'` escaped for XML text and attributes, and control
/// characters as spaces.
pub(super) fn escape(s: &str) -> String {
    crate::html::escape_markup(s, "&apos;", Some(' '))
}

/// "1 frame", "2 frames".
pub(super) fn frames(n: usize) -> String {
    format!("{n} frame{}", if n == 1 { "" } else { "s" })
}

/// `s` cut to at most `max` characters, with an ellipsis if cut.
pub(super) fn truncate(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(max.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}
