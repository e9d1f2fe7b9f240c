//! The animated viewer page: one self-contained HTML file that plays a synthesized motion
//! in the browser, offline from `file://`, with no network request.
//!
//! The page holds, inline:
//!
//! - **the motion as the GLB** the tool writes (base64), so the page shows exactly what
//!   the GLB holds: the viewer samples the GLB's own animation channels at their key times
//!   and reads world positions from three.js' node transforms;
//! - **ground marks** as JSON: the route's polyline, the hips' ground path, the footprints
//!   (where each contact run of a foot starts, as the SVG preview places them), one contact
//!   digit per frame (bit 1 left, bit 2 right) and the foot joints' names;
//! - **the renderer**: three.js (npm `three`, MIT licence in `vendor/three/THREE-LICENSE`
//!   at the repository root), the classes the page uses bundled once into
//!   `vendor/three/three.min.js` by `scripts/viewer-bundle/bundle.sh` (pinned by its
//!   package-lock.json) and committed: third-party code, kept apart from the crates;
//! - **the page's own code**, `assets/viewer/viewer.js` and the template `page.html`:
//!   the skeleton's bones and joints, the route band, the footprints and a 1 m grid;
//!   play/pause, a frame scrubber, playback speed, orbit and follow camera, whole-route
//!   view; title, frame and time.
//!
//! For tests the page sets `window.mpsViewer = {ready, frames, fps, seek(frame) → Promise,
//! joints() → {name: [x, y, z]}}` (world positions in metres); `scripts/viewer-test`
//! drives it in headless Chromium.
//!
//! Output is deterministic. Ground coordinates are written to the millimetre; the title is
//! escaped for HTML and, inside the JSON, `<`, `>` and `&` are written as `\u` escapes so
//! no text can close a `<script>` element.

use crate::svg::ground_marks;
use mps_model::route::{DVec2, Route};
use mps_model::Clip;
use std::fmt::Write;

/// The page template: `{{NAME}}` marks where each part goes.
const TEMPLATE: &str = include_str!("../assets/viewer/page.html");
/// three.js, bundled (see the module docs).
pub const THREE_JS: &str = include_str!("../../../vendor/three/three.min.js");
/// The page's own script.
pub const VIEWER_JS: &str = include_str!("../assets/viewer/viewer.js");

/// What [`render_html`] puts in the page.
#[derive(Debug, Clone, Copy)]
pub struct HtmlInput<'a> {
    /// The motion as GLB bytes (`mps_io::gltf::write_glb` of `motion`, in metres).
    pub glb: &'a [u8],
    /// The same motion, for the ground marks (hips' path, footprints) and frame rate.
    pub motion: &'a Clip,
    /// The route the motion follows, if any.
    pub route: Option<&'a Route>,
    /// Left and right foot joint indices.
    pub feet: Option<[usize; 2]>,
    /// Per frame: bit 1 = left foot planted, bit 2 = right; empty: derived from `feet`.
    pub contacts: &'a [u8],
    /// The page's title.
    pub title: &'a str,
}

/// The size of everything in a page but the motion: template, renderer and viewer code.
#[must_use]
pub fn page_code_bytes() -> usize {
    TEMPLATE.len() + THREE_JS.len() + VIEWER_JS.len()
}

/// Renders the page (see the module docs).
#[must_use]
pub fn render_html(input: &HtmlInput) -> String {
    let data = page_data(input);
    let glb = base64(input.glb);
    let title = escape_html(input.title);
    let mut out = String::with_capacity(page_code_bytes() + data.len() + glb.len() + 256);
    let mut rest = TEMPLATE;
    while let Some(start) = rest.find("{{") {
        let Some(len) = rest[start..].find("}}") else { break };
        out.push_str(&rest[..start]);
        match &rest[start + 2..start + len] {
            "TITLE" => out.push_str(&title),
            "DATA" => out.push_str(&data),
            "GLB" => out.push_str(&glb),
            "THREE" => out.push_str(THREE_JS),
            "VIEWER" => out.push_str(VIEWER_JS),
            other => unreachable!("unknown template slot {other}"),
        }
        rest = &rest[start + len + 2..];
    }
    out.push_str(rest);
    out
}

/// The page's JSON: title, fps, frames, route, hips' path, footprints, contacts, feet, hips.
fn page_data(input: &HtmlInput) -> String {
    let motion = input.motion;
    let (hips, prints) = ground_marks(motion, input.feet, input.contacts);
    let route = input.route.map_or(&[][..], |r| r.polyline());
    let mut s = String::with_capacity(64 * 1024);
    // Writing into a String cannot fail.
    let _ = write!(s, r#"{{"title":{},"fps":{},"frames":{},"#, json_string(input.title), motion.fps(), motion.frames());
    s.push_str(r#""route":"#);
    points(&mut s, route.iter());
    s.push_str(r#","path":"#);
    points(&mut s, thin(&hips, 0.01).iter());
    s.push_str(r#","footprints":["#);
    for (i, (at, heading, left)) in prints.iter().enumerate() {
        let sep = if i > 0 { "," } else { "" };
        let _ = write!(s, "{sep}[{},{},{},{}]", mm(at.x), mm(at.y), round(*heading, 4), u8::from(*left));
    }
    let contacts: String = input.contacts.iter().map(|c| char::from(b'0' + (c & 3))).collect();
    let _ = write!(s, r#"],"contacts":"{contacts}","feet":["#);
    if let Some(feet) = input.feet.filter(|f| f.iter().all(|&j| j < motion.skeleton.len())) {
        let names = feet.map(|j| json_string(&motion.skeleton.joints()[j].name));
        let _ = write!(s, "{},{}", names[0], names[1]);
    }
    // The body's root for the viewer: joints above it (a ground root, a static root) are
    // not drawn, and the follow camera tracks it.
    let _ = write!(s, r#"],"hips":{}}}"#, json_string(&motion.skeleton.joints()[motion.skeleton.hips()].name));
    s
}

/// `[[x,z],…]` to the millimetre.
fn points<'a>(s: &mut String, pts: impl Iterator<Item = &'a DVec2>) {
    s.push('[');
    for (i, p) in pts.enumerate() {
        let sep = if i > 0 { "," } else { "" };
        let _ = write!(s, "{sep}[{},{}]", mm(p.x), mm(p.y));
    }
    s.push(']');
}

/// The points, less each one closer than `min_m` to the previous kept one (the last kept).
fn thin(pts: &[DVec2], min_m: f64) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(pts.len());
    for (i, &p) in pts.iter().enumerate() {
        let far = out.last().is_none_or(|q: &DVec2| q.distance(p) >= min_m);
        if far || i + 1 == pts.len() {
            out.push(p);
        }
    }
    out
}

fn mm(v: f64) -> f64 {
    round(v, 3)
}

/// `v` to `digits` decimals; non-finite values as 0 (JSON has no NaN).
fn round(v: f64, digits: i32) -> f64 {
    let k = 10f64.powi(digits);
    let r = (v * k).round() / k;
    if r.is_finite() && r != 0.0 {
        r
    } else {
        0.0
    }
}

/// A JSON string literal that is also safe inside a `<script>` element.
fn json_string(text: &str) -> String {
    let mut s = String::with_capacity(text.len() + 2);
    s.push('"');
    for c in text.chars() {
        match c {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            '<' | '>' | '&' | '\u{2028}' | '\u{2029}' => {
                let _ = write!(s, "\\u{:04x}", c as u32);
            }
            c if (c as u32) < 0x20 => {
                let _ = write!(s, "\\u{:04x}", c as u32);
            }
            c => s.push(c),
        }
    }
    s.push('"');
    s
}

fn escape_html(text: &str) -> String {
    escape_markup(text, "&#39;", None)
}

/// `text` with `&`, `<`, `>`, `"` and `'` (as `apostrophe`) escaped for markup text and
/// attributes, and each control character replaced by `control` if that is given.
pub(crate) fn escape_markup(text: &str, apostrophe: &str, control: Option<char>) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str(apostrophe),
            c => match control {
                Some(r) if c.is_control() => s.push(r),
                _ => s.push(c),
            },
        }
    }
    s
}

/// Standard base64 with padding (RFC 4648 §4).
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                s.push(char::from(ABC[((n >> (18 - 6 * k)) & 63) as usize]));
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        let cases =
            [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foob", "Zm9vYg=="), ("fooba", "Zm9vYmE=")];
        for (plain, coded) in cases {
            assert_eq!(base64(plain.as_bytes()), coded);
        }
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn strings_cannot_close_the_script() {
        assert_eq!(json_string("a</script>\"\\\n"), r#""a\u003c/script\u003e\"\\\u000a""#);
        assert_eq!(escape_html("<b>&'\""), "&lt;b&gt;&amp;&#39;&quot;");
    }

    #[test]
    fn the_embedded_code_is_under_2_mb_and_cannot_close_its_script() {
        assert!(page_code_bytes() < 2_000_000, "{} bytes", page_code_bytes());
        for code in [THREE_JS, VIEWER_JS] {
            assert!(!code.to_ascii_lowercase().contains("</script"));
            assert!(!code.contains("<!--"));
        }
        for slot in ["TITLE", "DATA", "GLB", "THREE", "VIEWER"] {
            assert!(TEMPLATE.contains(&format!("{{{{{slot}}}}}")), "{slot}");
        }
    }

    #[test]
    fn thinning_keeps_the_ends() {
        let pts: Vec<DVec2> = (0..=100).map(|i| DVec2::new(f64::from(i) * 0.001, 0.0)).collect();
        let kept = thin(&pts, 0.01);
        assert_eq!(kept.first(), pts.first());
        assert_eq!(kept.last(), pts.last());
        assert_eq!(kept.len(), 11);
    }
}
