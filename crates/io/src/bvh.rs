//! BVH (Biovision hierarchy) reading and writing.
//!
//! What the reader accepts (docs/CLI.md#mps-extract): any channel order per joint, 0 to 6
//! channels per joint (a joint without a `CHANNELS` line has none), position channels on
//! any joint (they replace that component of the joint's offset, as in Bandai Namco's
//! files, where every joint has six), `End Site` blocks, LF or CRLF line ends, tabs, a
//! UTF-8 byte-order mark, numbers such as `.0083333`, `-0` and `5.1e-06`.
//!
//! What it refuses, each with the file and line: a missing or misspelt keyword, unknown
//! channel names, a channel or rotation axis listed twice, a second `ROOT`, unbalanced
//! braces, more than [`MAX_JOINTS`] joints, a frame line with too few or too many numbers,
//! more or fewer frame lines than `Frames:` says, NaN or infinite numbers, a frame time
//! that is not a positive number. A header that claims 10⁹ frames costs nothing: storage
//! grows with the numbers actually present, never with the claim.
//!
//! Speed: the motion section is scanned once, byte by byte, without allocating per number.
//! Numbers with at most 19 significant digits and a small exponent are converted exactly
//! by Clinger's fast path (an integer mantissa times or divided by an exact power of ten
//! is correctly rounded); anything else goes to the standard library's parser.
//!
//! Rotation channels `Za Xb Yc` mean `R = Rz(a)·Rx(b)·Ry(c)` in degrees (see
//! [`mps_model::rotation`]). The writer emits each joint's own channel layout and Euler
//! order, so reading, writing and reading again gives the same world positions.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use crate::Error;
use mps_model::rotation::{euler_to_quat, quat_to_euler};
use mps_model::skeleton::{Channel, Joint, Skeleton};
use mps_model::{Clip, DVec3};
use std::io::Write as _;
use std::path::Path;

/// The most joints a BVH file may declare.
pub const MAX_JOINTS: usize = 10_000;

/// Reads a BVH file.
pub fn read_bvh(path: &Path) -> Result<Clip, Error> {
    let bytes = crate::read_bytes(path)?;
    parse_bvh(path, &bytes)
}

/// Parses BVH text; `path` names the clip and appears in messages.
pub fn parse_bvh(path: &Path, text: &[u8]) -> Result<Clip, Error> {
    let text = text.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(text);
    let mut cur = Cursor { path, bytes: text, pos: 0, line: 1 };
    let header = parse_hierarchy(&mut cur)?;
    let motion = parse_motion_header(&mut cur)?;
    let values = parse_frames(&mut cur, header.channel_count, motion.frames)?;
    check_clip_size(&cur, &header, values.len(), text.len())?;
    build_clip(path, header, motion.frame_time_s, &values)
}

/// Joint-frames a file may describe beyond one per byte of its text (see
/// [`check_clip_size`]).
const FREE_JOINT_FRAMES: usize = 1 << 16;

/// The clip stores a translation and a rotation (56 bytes) for every joint in every
/// frame, channels or not, so a short file listing thousands of channel-less joints over
/// many one-number frames would ask for gigabytes. A real frame spends several bytes of
/// text per joint; refuse a file that would describe more joint-frames than it has bytes
/// (beyond [`FREE_JOINT_FRAMES`]), before anything is allocated for them.
fn check_clip_size(cur: &Cursor, h: &Hierarchy, values: usize, text_len: usize) -> Result<(), Error> {
    let frames = values.checked_div(h.channel_count).unwrap_or(0);
    let joint_frames = frames.saturating_mul(h.joints.len());
    if joint_frames > text_len.saturating_add(FREE_JOINT_FRAMES) {
        return Err(cur.err(format!(
            "{frames} frames of {} joints ({} with channels) are more than a {text_len}-byte file can describe",
            h.joints.len(),
            h.joints.iter().filter(|j| !j.channels.is_empty()).count()
        )));
    }
    Ok(())
}

/// The raw hierarchy: joints in file order and the line each was declared on.
struct Hierarchy {
    joints: Vec<Joint>,
    channel_count: usize,
}

struct MotionHeader {
    frames: u64,
    frame_time_s: f64,
}

/// A position in the text with its 1-based line number.
struct Cursor<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Cursor<'a> {
    fn err(&self, message: impl Into<String>) -> Error {
        Error { path: self.path.to_path_buf(), line: Some(self.line), message: message.into() }
    }

    /// Skips spaces, tabs and line ends, counting lines.
    fn skip_ws(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            match b {
                b'\n' => self.line += 1,
                b' ' | b'\t' | b'\r' | b'\x0c' | b'\x0b' => {}
                _ => break,
            }
            self.pos += 1;
        }
    }

    /// The next whitespace-delimited token, or `None` at the end of the text.
    fn token(&mut self) -> Option<&'a [u8]> {
        self.skip_ws();
        let start = self.pos;
        while let Some(&b) = self.bytes.get(self.pos) {
            if b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        self.bytes.get(start..self.pos).filter(|t| !t.is_empty())
    }

    /// The next token, which must exist (`what` says what was expected).
    fn expect_token(&mut self, what: &str) -> Result<&'a [u8], Error> {
        self.token().ok_or_else(|| self.err(format!("file ends where {what} was expected (truncated?)")))
    }

    /// The rest of the current line, trimmed (for joint names, which may hold spaces).
    fn rest_of_line(&mut self) -> &'a [u8] {
        let start = self.pos;
        while let Some(&b) = self.bytes.get(self.pos) {
            if b == b'\n' {
                break;
            }
            self.pos += 1;
        }
        self.bytes.get(start..self.pos).unwrap_or_default().trim_ascii()
    }

    fn number(&mut self, what: &str) -> Result<f64, Error> {
        let tok = self.expect_token(what)?;
        let x = parse_f64(tok).ok_or_else(|| self.err(format!("expected {what}, found {:?}", show(tok))))?;
        if !x.is_finite() {
            return Err(self.err(format!("{what} is not a finite number: {:?}", show(tok))));
        }
        Ok(x)
    }
}

/// A token for messages: lossy UTF-8, at most 40 characters.
fn show(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(tok);
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.into_owned()
    }
}

/// One open `{` of the hierarchy: a joint, or an End Site of a joint.
enum Open {
    Joint(usize),
    EndSite,
}

fn parse_hierarchy(cur: &mut Cursor) -> Result<Hierarchy, Error> {
    match cur.token() {
        Some(b"HIERARCHY") => {}
        Some(t) => return Err(cur.err(format!("expected HIERARCHY at the start of a BVH file, found {:?}", show(t)))),
        None => return Err(cur.err("empty file: expected a BVH HIERARCHY")),
    }
    let mut joints: Vec<Joint> = Vec::new();
    let mut stack: Vec<Open> = Vec::new();
    let mut channel_count = 0usize;
    loop {
        let tok = cur.expect_token(if stack.is_empty() { "ROOT or MOTION" } else { "a joint entry or }" })?;
        match tok {
            b"ROOT" | b"JOINT" => {
                let is_root = tok == b"ROOT";
                if is_root && !joints.is_empty() {
                    return Err(cur.err("a second ROOT: files with several skeletons are not supported"));
                }
                if !is_root && stack.is_empty() {
                    return Err(cur.err("JOINT outside of any ROOT"));
                }
                let parent = match stack.last() {
                    Some(Open::Joint(p)) => Some(*p),
                    Some(Open::EndSite) => return Err(cur.err("JOINT inside an End Site")),
                    None => None,
                };
                if joints.len() >= MAX_JOINTS {
                    return Err(cur.err(format!("more than {MAX_JOINTS} joints")));
                }
                let name = std::str::from_utf8(cur.rest_of_line())
                    .map_err(|_| cur.err("joint name is not valid UTF-8"))?
                    .to_string();
                if name.is_empty() || name == "{" {
                    return Err(cur.err("joint without a name"));
                }
                if joints.iter().any(|j| j.name == name) {
                    return Err(cur.err(format!("joint name {name:?} is used twice")));
                }
                expect_open(cur)?;
                let offset = parse_offset(cur)?;
                let channels = parse_channels(cur)?;
                channel_count += channels.len();
                joints.push(Joint { name, parent, offset, channels, end_site: None });
                stack.push(Open::Joint(joints.len() - 1));
            }
            b"End" => {
                let Some(Open::Joint(j)) = stack.last() else {
                    return Err(cur.err("End Site outside of a joint"));
                };
                let j = *j;
                match cur.token() {
                    Some(b"Site") => {}
                    _ => return Err(cur.err("expected `End Site`")),
                }
                expect_open(cur)?;
                let offset = parse_offset(cur)?;
                // `j` was pushed as the index of a joint that exists.
                let Some(joint) = joints.get_mut(j) else {
                    return Err(cur.err("End Site outside of a joint"));
                };
                if joint.end_site.is_some() {
                    return Err(cur.err(format!("joint {:?} has two End Sites", joint.name)));
                }
                joint.end_site = Some(offset);
                stack.push(Open::EndSite);
            }
            b"}" => {
                if stack.pop().is_none() {
                    return Err(cur.err("unbalanced `}`"));
                }
            }
            b"MOTION" => {
                if !stack.is_empty() {
                    return Err(
                        cur.err(format!("MOTION before the hierarchy is closed ({} `}}` missing)", stack.len()))
                    );
                }
                if joints.is_empty() {
                    return Err(cur.err("the hierarchy has no ROOT"));
                }
                break;
            }
            other => {
                return Err(cur.err(format!("unexpected {:?} in the hierarchy", show(other))));
            }
        }
    }
    Ok(Hierarchy { joints, channel_count })
}

fn expect_open(cur: &mut Cursor) -> Result<(), Error> {
    match cur.token() {
        Some(b"{") => Ok(()),
        Some(t) => Err(cur.err(format!("expected `{{`, found {:?}", show(t)))),
        None => Err(cur.err("file ends where `{` was expected (truncated?)")),
    }
}

fn parse_offset(cur: &mut Cursor) -> Result<DVec3, Error> {
    match cur.token() {
        Some(b"OFFSET") => {}
        Some(t) => return Err(cur.err(format!("expected OFFSET, found {:?}", show(t)))),
        None => return Err(cur.err("file ends where OFFSET was expected (truncated?)")),
    }
    let x = cur.number("an OFFSET number")?;
    let y = cur.number("an OFFSET number")?;
    let z = cur.number("an OFFSET number")?;
    Ok(DVec3::new(x, y, z))
}

/// An optional `CHANNELS n name…` line.
fn parse_channels(cur: &mut Cursor) -> Result<Vec<Channel>, Error> {
    let save = (cur.pos, cur.line);
    if cur.token() != Some(b"CHANNELS") {
        (cur.pos, cur.line) = save;
        return Ok(Vec::new());
    }
    let tok = cur.expect_token("the channel count")?;
    let n: usize = std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| cur.err(format!("expected a channel count, found {:?}", show(tok))))?;
    if n > 6 {
        return Err(cur.err(format!("CHANNELS {n}: a joint has at most 6 channels")));
    }
    let mut channels = Vec::with_capacity(n);
    for _ in 0..n {
        let tok = cur.expect_token("a channel name")?;
        let ch = std::str::from_utf8(tok)
            .ok()
            .and_then(Channel::parse)
            .ok_or_else(|| cur.err(format!("unknown channel {:?} (expected Xposition … Zrotation)", show(tok))))?;
        if channels.contains(&ch) {
            return Err(cur.err(format!("channel {} is listed twice", ch.name())));
        }
        channels.push(ch);
    }
    Ok(channels)
}

fn parse_motion_header(cur: &mut Cursor) -> Result<MotionHeader, Error> {
    // `Frames: N` (also `Frames N` and `Frames : N`).
    match cur.token() {
        Some(b"Frames:") => {}
        Some(b"Frames") => {
            let save = (cur.pos, cur.line);
            if cur.token() != Some(b":") {
                (cur.pos, cur.line) = save;
            }
        }
        Some(t) => return Err(cur.err(format!("expected `Frames:`, found {:?}", show(t)))),
        None => return Err(cur.err("file ends where `Frames:` was expected (truncated?)")),
    }
    let tok = cur.expect_token("the frame count")?;
    let frames: u64 = std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| cur.err(format!("expected a frame count, found {:?}", show(tok))))?;
    match (cur.token(), cur.token()) {
        (Some(b"Frame"), Some(b"Time:")) => {}
        _ => return Err(cur.err("expected `Frame Time:`")),
    }
    let frame_time_s = cur.number("the frame time")?;
    if frame_time_s <= 0.0 {
        return Err(cur.err(format!("frame time must be positive, got {frame_time_s}")));
    }
    Ok(MotionHeader { frames, frame_time_s })
}

/// Reads the frame lines: each must hold exactly `channels` numbers. Blank lines are
/// skipped. Storage grows with what is read, never with the `Frames:` claim.
fn parse_frames(cur: &mut Cursor, channels: usize, frames: u64) -> Result<Vec<f64>, Error> {
    // Move to the start of the first frame line.
    while let Some(&b) = cur.bytes.get(cur.pos) {
        cur.pos += 1;
        if b == b'\n' {
            cur.line += 1;
            break;
        }
        if !b.is_ascii_whitespace() {
            return Err(cur.err("unexpected text after the frame time"));
        }
    }
    let remaining = cur.bytes.len().saturating_sub(cur.pos);
    // Every number takes at least two bytes (a digit and a separator).
    let cap = (frames as usize).saturating_mul(channels).min(remaining / 2 + 1);
    let mut values = Vec::with_capacity(cap);
    let mut frames_read: u64 = 0;
    let bytes = cur.bytes;
    let mut pos = cur.pos;
    while pos < bytes.len() {
        // One line: numbers separated by spaces or tabs.
        let line_start_len = values.len();
        loop {
            while matches!(bytes.get(pos), Some(b' ' | b'\t' | b'\r')) {
                pos += 1;
            }
            if matches!(bytes.get(pos), None | Some(b'\n')) {
                break;
            }
            let start = pos;
            while !matches!(bytes.get(pos), None | Some(b' ' | b'\t' | b'\r' | b'\n')) {
                pos += 1;
            }
            let tok = bytes.get(start..pos).unwrap_or_default();
            match parse_f64(tok) {
                Some(x) if x.is_finite() => values.push(x),
                Some(_) => {
                    cur.pos = pos;
                    return Err(cur.err(format!("frame {}: non-finite number {:?}", frames_read + 1, show(tok))));
                }
                None => {
                    cur.pos = pos;
                    return Err(cur.err(format!(
                        "frame {}: expected a number, found {:?}",
                        frames_read + 1,
                        show(tok)
                    )));
                }
            }
        }
        let n = values.len() - line_start_len;
        if n > 0 {
            frames_read += 1;
            if frames_read > frames {
                return Err(cur.err(format!("more frame lines than the header's `Frames: {frames}`")));
            }
            if n != channels {
                return Err(cur.err(format!(
                    "frame {frames_read} has {n} numbers, but the hierarchy declares {channels} channels"
                )));
            }
        }
        if pos < bytes.len() {
            pos += 1; // the '\n'
            cur.line += 1;
        }
    }
    cur.pos = pos;
    if frames_read < frames {
        return Err(cur.err(format!("truncated: the header says {frames} frames, the file has {frames_read}")));
    }
    if channels == 0 && frames > 0 {
        return Err(cur.err("the hierarchy declares no channels, so the frames cannot be read"));
    }
    Ok(values)
}

/// Parses a decimal number: Clinger's exact fast path for plain decimals, the standard
/// library otherwise (which also reads `inf` and `NaN`; the caller refuses those).
pub fn parse_f64(tok: &[u8]) -> Option<f64> {
    fast_f64(tok).or_else(|| std::str::from_utf8(tok).ok()?.parse().ok())
}

/// Exact powers of ten representable in an f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// Appends the run of decimal digits at `tok[*i..]` to `mantissa` (moving `i` past it,
/// counting in `digits` those from the first non-zero one on): how many were read, or
/// `None` when the mantissa overflows.
fn mantissa_digits(tok: &[u8], i: &mut usize, mantissa: &mut u64, digits: &mut u32) -> Option<usize> {
    let start = *i;
    while let Some(&b) = tok.get(*i).filter(|b| b.is_ascii_digit()) {
        *mantissa = mantissa.checked_mul(10)?.checked_add(u64::from(b - b'0'))?;
        if *mantissa > 0 {
            *digits += 1;
        }
        *i += 1;
    }
    Some(*i - start)
}

/// `[sign] digits [. digits] [e [sign] digits]` with a mantissa below 2⁵³ and a decimal
/// exponent within ±22: then `m · 10^e` (or `m / 10^−e`) is one correctly rounded
/// operation on exact operands, so the result equals the standard parser's.
fn fast_f64(tok: &[u8]) -> Option<f64> {
    let mut i = 0;
    let neg = match tok.first()? {
        b'-' => {
            i = 1;
            true
        }
        b'+' => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut mantissa: u64 = 0;
    let mut digits = 0u32;
    let mut exp: i32 = 0;
    let whole = mantissa_digits(tok, &mut i, &mut mantissa, &mut digits)?;
    let mut fraction = 0;
    if tok.get(i) == Some(&b'.') {
        i += 1;
        fraction = mantissa_digits(tok, &mut i, &mut mantissa, &mut digits)?;
        exp -= fraction as i32;
    }
    if whole + fraction == 0 {
        return None;
    }
    if let Some(b'e' | b'E') = tok.get(i) {
        i += 1;
        let eneg = match tok.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let mut e: i32 = 0;
        let start = i;
        while let Some(&b) = tok.get(i) {
            if !b.is_ascii_digit() {
                break;
            }
            e = e.checked_mul(10)?.checked_add(i32::from(b - b'0'))?;
            i += 1;
        }
        if i == start {
            return None;
        }
        exp += if eneg { -e } else { e };
    }
    if i != tok.len() || digits > 19 || mantissa >= (1u64 << 53) || !(-22..=22).contains(&exp) {
        return None;
    }
    let m = mantissa as f64;
    let p = *POW10.get(exp.unsigned_abs() as usize)?;
    let v = if exp >= 0 { m * p } else { m / p };
    Some(if neg { -v } else { v })
}

/// Turns channel values into local translations and rotations.
fn build_clip(path: &Path, h: Hierarchy, frame_time_s: f64, values: &[f64]) -> Result<Clip, Error> {
    let skeleton = Skeleton::new(h.joints).map_err(|e| Error::file(path, e.to_string()))?;
    let nj = skeleton.len();
    let frames = values.len().checked_div(h.channel_count).unwrap_or(0);
    let mut translations = Vec::with_capacity(frames * nj);
    let mut rotations = Vec::with_capacity(frames * nj);
    // The Euler order of each joint, computed once.
    let orders: Vec<_> = skeleton.joints().iter().map(|j| j.rotation_order()).collect();
    // Each frame's numbers are the joints' channels in order (their counts sum to
    // `channel_count`); a joint has at most three rotation channels (no axis twice).
    for frame in values.chunks_exact(h.channel_count.max(1)).take(frames) {
        let mut numbers = frame.iter().copied();
        for (joint, order) in skeleton.joints().iter().zip(&orders) {
            let mut t = joint.offset;
            let mut angles = [0.0f64; 3];
            let mut rotation_slots = angles.iter_mut();
            for (ch, v) in joint.channels.iter().zip(numbers.by_ref()) {
                match ch {
                    Channel::Position(a) => t[a.index()] = v,
                    Channel::Rotation(_) => {
                        if let Some(slot) = rotation_slots.next() {
                            *slot = v.to_radians();
                        }
                    }
                }
            }
            translations.push(t);
            rotations.push(euler_to_quat(*order, angles));
        }
    }
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    Clip::new(name, skeleton, frame_time_s, translations, rotations).map_err(|e| Error::file(path, e.to_string()))
}

/// The joints in depth-first order (the order BVH lists them and their channels in).
// Writer side: the indices are a validated skeleton's own (parents exist and come first).
#[allow(clippy::indexing_slicing)]
fn depth_first(skeleton: &Skeleton) -> Vec<usize> {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); skeleton.len()];
    for (i, j) in skeleton.joints().iter().enumerate() {
        if let Some(p) = j.parent {
            children[p].push(i);
        }
    }
    let mut order = Vec::with_capacity(skeleton.len());
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        order.push(i);
        stack.extend(children[i].iter().rev());
    }
    order
}

/// Formats a number with at most 6 decimals, trailing zeros removed (`-0` as `0`).
///
/// Fast path (the BVH writer's hot loop, docs/BENCHMARKS.md): `x·10⁶` rounded to an
/// integer and printed with integer arithmetic. It gives exactly what `{x:.6}` gives
/// whenever the rounding cannot go the other way: |x·10⁶| < 2³³, where the product is
/// within 2⁻¹⁹ of the exact decimal value, and a fraction at least 10⁻³ away from ½
/// (so rounding is truncation plus one past ½, no call to `round`). Everything else
/// takes `{x:.6}`.
fn push_num(out: &mut Vec<u8>, x: f64) {
    let m = x * 1e6;
    if m.abs() < 8.0e9 {
        let t = m as i64;
        let frac = m - t as f64;
        if (frac.abs() - 0.5).abs() > 1e-3 {
            let r = if frac >= 0.5 {
                t + 1
            } else if frac <= -0.5 {
                t - 1
            } else {
                t
            };
            push_micros(out, r);
            return;
        }
    }
    push_num_fmt(out, x)
}

/// The two-digit strings 00 to 99, back to back.
const PAIRS: &[u8; 200] = b"\
0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// The two digits of `n < 100`.
#[allow(clippy::indexing_slicing)] // Writer only: 2·n + 1 < 200 for n < 100.
fn pair(n: u64) -> [u8; 2] {
    let i = 2 * (n % 100) as usize;
    [PAIRS[i], PAIRS[i + 1]]
}

/// Writes `micros`·10⁻⁶ (|micros| < 8·10⁹) with trailing zeros removed, `0` for zero.
/// The digits go into a fixed buffer that is appended whole and then cut back: a copy
/// of fixed length is a few moves, where one of variable length is a call.
#[allow(clippy::indexing_slicing)] // Writer only: at most 1 + 4 + 1 + 6 = 12 of 16 bytes.
fn push_micros(out: &mut Vec<u8>, micros: i64) {
    let u = micros.unsigned_abs();
    let (mut int, frac) = (u / 1_000_000, u % 1_000_000);
    let mut buf = [0u8; 16];
    let mut len = 0;
    if micros < 0 {
        buf[0] = b'-';
        len = 1;
    }
    // The integer part, at most 4 digits (u < 8·10⁹), most significant first.
    let digits = match int {
        0..=9 => 1,
        10..=99 => 2,
        100..=999 => 3,
        _ => 4,
    };
    for k in (0..digits).rev() {
        buf[len + k] = b'0' + (int % 10) as u8;
        int /= 10;
    }
    len += digits;
    if frac != 0 {
        buf[len] = b'.';
        buf[len + 1..len + 3].copy_from_slice(&pair(frac / 10_000));
        buf[len + 3..len + 5].copy_from_slice(&pair(frac / 100));
        buf[len + 5..len + 7].copy_from_slice(&pair(frac));
        len += 7;
        while buf[len - 1] == b'0' {
            len -= 1;
        }
    }
    let at = out.len();
    out.extend_from_slice(&buf);
    out.truncate(at + len);
}

/// The general form of [`push_num`].
fn push_num_fmt(out: &mut Vec<u8>, x: f64) {
    let text = format!("{x:.6}");
    let mut text = text.as_str();
    if text.contains('.') {
        text = text.trim_end_matches('0').trim_end_matches('.');
    }
    out.extend_from_slice(if text == "-0" { b"0" } else { text.as_bytes() });
}

/// Frames of BVH text formatted as one piece of work (about 64 KB: the pieces are still
/// in cache when they are handed to the kernel).
const FRAMES_PER_CHUNK: usize = 64;
/// Chunks formatted ahead of the writer.
const CHUNKS_IN_FLIGHT: usize = 4;

/// The BVH text of a clip, in the clip's units, with its skeleton's channel layout and
/// Euler orders.
pub fn write_bvh_string(clip: &Clip) -> String {
    let mut out: Vec<u8> =
        Vec::with_capacity(64 * clip.skeleton.len() + clip.frames() * clip.skeleton.channel_count() * 16);
    // Writing to a Vec cannot fail.
    let _ = write_bvh(clip, &mut out);
    // ASCII but for joint names, which came from strings: always valid UTF-8.
    String::from_utf8(out).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

/// Writes the BVH text of a clip (as [`write_bvh_string`]) to `w` as it is formatted, in
/// chunks of frames (a long motion is never held as text in memory; its chunks are
/// formatted on a second thread while this one writes).
// Writer side: joint indices of a validated clip; at most three rotation channels a joint.
#[allow(clippy::indexing_slicing)]
pub fn write_bvh(clip: &Clip, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let sk = &clip.skeleton;
    let order = depth_first(sk);
    let mut head: Vec<u8> = Vec::with_capacity(256 * sk.len());
    head.extend_from_slice(b"HIERARCHY\n");
    write_hierarchy(sk, &order, &mut head);
    head.extend_from_slice(b"MOTION\n");
    writeln!(head, "Frames: {}", clip.frames())?;
    // The frame time needs more digits than the 6 decimals of the frame values.
    writeln!(head, "Frame Time: {}", clip.frame_time_s)?;
    w.write_all(&head)?;
    let rot_orders: Vec<_> = sk.joints().iter().map(|j| j.rotation_order()).collect();
    let frame_lines = |frames: std::ops::Range<usize>, out: &mut Vec<u8>| {
        for f in frames {
            let (ts, qs) = (clip.translations(f), clip.rotations(f));
            let mut first = true;
            for &j in &order {
                let joint = &sk.joints()[j];
                let angles = quat_to_euler(rot_orders[j], qs[j]);
                let mut n_rot = 0;
                for ch in &joint.channels {
                    if !first {
                        out.push(b' ');
                    }
                    first = false;
                    let v = match ch {
                        Channel::Position(a) => ts[j][a.index()],
                        Channel::Rotation(_) => {
                            n_rot += 1;
                            angles[n_rot - 1].to_degrees()
                        }
                    };
                    push_num(out, v);
                }
            }
            out.push(b'\n');
        }
    };
    let frames = clip.frames();
    let chunk = |c: usize, text: &mut Vec<u8>| {
        text.clear();
        frame_lines(c * FRAMES_PER_CHUNK..((c + 1) * FRAMES_PER_CHUNK).min(frames), text);
    };
    let chunks = frames.div_ceil(FRAMES_PER_CHUNK);
    if chunks < 2 * CHUNKS_IN_FLIGHT {
        let mut text = Vec::new();
        for c in 0..chunks {
            chunk(c, &mut text);
            w.write_all(&text)?;
        }
        return Ok(());
    }
    // A long motion: one thread formats chunks while this one hands them to `w`, a few
    // in flight, their buffers passed back for reuse.
    std::thread::scope(|scope| {
        let (full_tx, full_rx) = std::sync::mpsc::sync_channel::<Vec<u8>>(CHUNKS_IN_FLIGHT);
        let (empty_tx, empty_rx) = std::sync::mpsc::channel::<Vec<u8>>();
        scope.spawn(move || {
            for c in 0..chunks {
                let mut text = empty_rx.try_recv().unwrap_or_default();
                chunk(c, &mut text);
                // The writer stopped (a failed write): so does this.
                if full_tx.send(text).is_err() {
                    return;
                }
            }
        });
        for text in full_rx {
            w.write_all(&text)?;
            let _ = empty_tx.send(text);
        }
        Ok(())
    })
}

// Writer side: joint indices of a validated skeleton.
#[allow(clippy::indexing_slicing)]
fn write_hierarchy(sk: &Skeleton, order: &[usize], out: &mut Vec<u8>) {
    // Depth of each joint, for indentation and for closing braces.
    let depth = |mut i: usize| {
        let mut d = 0;
        while let Some(p) = sk.joints()[i].parent {
            d += 1;
            i = p;
        }
        d
    };
    let mut open: Vec<usize> = Vec::new(); // depths of open joints
    for &j in order {
        let joint = &sk.joints()[j];
        let d = depth(j);
        while open.last().is_some_and(|&od| od >= d) {
            let od = open.pop().unwrap_or(0);
            close_brace(out, od);
        }
        let indent = "\t".repeat(d);
        let kw = if joint.parent.is_none() { "ROOT" } else { "JOINT" };
        let _ = writeln!(out, "{indent}{kw} {}", joint.name);
        let _ = writeln!(out, "{indent}{{");
        let _ = write!(out, "{indent}\tOFFSET");
        for c in 0..3 {
            out.push(b' ');
            push_num(out, joint.offset[c]);
        }
        out.push(b'\n');
        // (`CHANNELS 0` for a joint without any: readers such as three.js's expect the line.)
        let _ = write!(out, "{indent}\tCHANNELS {}", joint.channels.len());
        for ch in &joint.channels {
            let _ = write!(out, " {}", ch.name());
        }
        out.push(b'\n');
        if let Some(e) = joint.end_site {
            let _ = writeln!(out, "{indent}\tEnd Site\n{indent}\t{{");
            let _ = write!(out, "{indent}\t\tOFFSET");
            for c in 0..3 {
                out.push(b' ');
                push_num(out, e[c]);
            }
            let _ = writeln!(out, "\n{indent}\t}}");
        }
        open.push(d);
    }
    while let Some(od) = open.pop() {
        close_brace(out, od);
    }
}

fn close_brace(out: &mut Vec<u8>, depth: usize) {
    let _ = writeln!(out, "{}}}", "\t".repeat(depth));
}

#[cfg(test)]
mod number_tests {
    use super::{push_num, push_num_fmt};
    use proptest::prelude::*;

    fn both(x: f64) -> (String, String) {
        let (mut fast, mut slow) = (Vec::new(), Vec::new());
        push_num(&mut fast, x);
        push_num_fmt(&mut slow, x);
        (String::from_utf8_lossy(&fast).into_owned(), String::from_utf8_lossy(&slow).into_owned())
    }

    #[test]
    fn the_fast_path_writes_what_fmt_writes() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            1e-7,
            -4e-7,
            5e-7,
            0.0000015,
            123.456789,
            -179.9999996,
            8000.25,
            1e12,
            0.1,
            90.0,
        ] {
            let (fast, slow) = both(x);
            assert_eq!(fast, slow, "{x}");
        }
    }

    proptest! {
        #[test]
        fn the_fast_path_agrees_everywhere(x in -20_000.0f64..20_000.0, scale in 0i32..8) {
            let x = x / 10f64.powi(scale);
            let (fast, slow) = both(x);
            prop_assert_eq!(fast, slow);
        }
    }
}
