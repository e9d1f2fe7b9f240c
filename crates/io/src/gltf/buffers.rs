//! The bytes behind a glTF document: the GLB container check, buffers (GLB `BIN` chunk,
//! base64 `data:` URIs, files beside the document) and accessors read from them.
//!
//! Every size a file claims (accessor counts, offsets, strides, buffer lengths) is
//! checked against the bytes that are really there, in 64-bit arithmetic without
//! overflow, before anything is allocated for it.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gltf_json as json;
use json::accessor::{ComponentType, Type};
use json::validation::Checked;
use std::path::Path;

/// The most values (elements × components) one accessor may hold: 16 M, 128 MB as f64
/// (an hour of 120 fps rotations is 1.7 M). Accessors in a buffer also need the bytes to
/// be there; this bounds the ones without a buffer view, which are all zeros.
const MAX_ACCESSOR_VALUES: u64 = 1 << 24;

/// Checks the GLB header before the `gltf` crate reads it: the crate trusts the header's
/// length field, so a file shorter than its header claims, or a length under 12, must be
/// refused here. Bytes that do not start with `glTF` are left to the JSON parser.
pub(super) fn check_glb_header(bytes: &[u8]) -> Result<(), String> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let word = |i: usize| bytes.get(i..i + 4).and_then(|b| b.try_into().ok()).map(u32::from_le_bytes);
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err("truncated GLB: the 12-byte header is cut short".into());
    };
    if version != 2 {
        return Err(format!("GLB version {version}: only glTF 2.0 is read"));
    }
    if (length as usize) < 20 || length as usize > bytes.len() {
        return Err(format!("truncated or corrupt GLB: the header says {length} bytes, the file has {}", bytes.len()));
    }
    Ok(())
}

/// The document's buffers, loaded when an accessor first needs them.
pub(super) struct Buffers<'a> {
    path: &'a Path,
    root: &'a json::Root,
    blob: Option<Vec<u8>>,
    loaded: Vec<Option<Vec<u8>>>,
}

impl<'a> Buffers<'a> {
    /// Buffers of `root`, read from `path`'s folder, `blob` being the GLB `BIN` chunk.
    pub(super) fn new(path: &'a Path, root: &'a json::Root, blob: Option<Vec<u8>>) -> Self {
        let loaded = root.buffers.iter().map(|_| None).collect();
        Buffers { path, root, blob, loaded }
    }

    /// The bytes of buffer `index`, at least as many as its `byteLength`.
    fn get(&mut self, index: usize) -> Result<&[u8], String> {
        if self.loaded.get(index).is_some_and(Option::is_none) {
            let data = self.load(index)?;
            if let Some(slot) = self.loaded.get_mut(index) {
                *slot = Some(data);
            }
        }
        match self.loaded.get(index) {
            Some(Some(data)) => Ok(data),
            _ => Err(format!("buffer {index} does not exist")),
        }
    }

    /// Reads buffer `index` from wherever it lives and checks its length.
    fn load(&mut self, index: usize) -> Result<Vec<u8>, String> {
        let buffer = self.root.buffers.get(index).ok_or_else(|| format!("buffer {index} does not exist"))?;
        let data = match buffer.uri.as_deref() {
            None => self
                .blob
                .take()
                .ok_or_else(|| format!("buffer {index} is missing: it has no uri and the file has no GLB BIN chunk"))?,
            Some(uri) if uri.starts_with("data:") => {
                decode_data_uri(uri).ok_or_else(|| format!("buffer {index} has a data URI that is not base64"))?
            }
            Some(uri) => self.load_file(index, uri)?,
        };
        let claimed = buffer.byte_length.0;
        if (data.len() as u64) < claimed {
            return Err(format!(
                "buffer {index} is missing data: byteLength is {claimed} but it holds {} bytes",
                data.len()
            ));
        }
        Ok(data)
    }

    /// A buffer in a file named by a relative URI, beside the document.
    fn load_file(&self, index: usize, uri: &str) -> Result<Vec<u8>, String> {
        if uri.contains("://") || uri.starts_with('/') {
            return Err(format!("buffer {index} refers to {uri:?}: only relative paths and data URIs are read"));
        }
        let file = self.path.parent().unwrap_or(Path::new("")).join(percent_decode(uri));
        std::fs::read(&file).map_err(|e| format!("buffer {index} is missing: cannot read {}: {e}", file.display()))
    }

    /// The values of accessor `index` as f64, `components` per element, checking that it
    /// has glTF type `kind`. Components are f32, or with `normalized_ints` also the
    /// normalised integer types glTF allows for rotations.
    pub(super) fn read(&mut self, index: usize, kind: Type, normalized_ints: bool) -> Result<Vec<f64>, String> {
        let root = self.root;
        let acc = root.accessors.get(index).ok_or_else(|| format!("accessor {index} does not exist"))?;
        let layout = Layout::of(index, acc, kind, normalized_ints)?;
        let values = match acc.buffer_view {
            // An accessor without a buffer view is all zeros (glTF 2.0 §3.6.2.1).
            None => vec![0.0; layout.values()? as usize],
            Some(view) => self.read_view(index, view.value(), &layout)?,
        };
        if values.iter().any(|v| !v.is_finite()) {
            return Err(format!("accessor {index} holds a NaN or infinite value"));
        }
        Ok(values)
    }

    /// Reads an accessor's elements out of its buffer view, after checking that every
    /// byte it names exists.
    fn read_view(&mut self, index: usize, view: usize, layout: &Layout) -> Result<Vec<f64>, String> {
        let root = self.root;
        let view_json = root
            .buffer_views
            .get(view)
            .ok_or_else(|| format!("accessor {index} uses buffer view {view}, which does not exist"))?;
        let (start, stride) = layout.span_in_view(index, view_json)?;
        let buffer = view_json.buffer.value();
        let data = self.get(buffer)?;
        let view_end = view_json.byte_offset.map_or(0, |o| o.0).saturating_add(view_json.byte_length.0);
        if view_end > data.len() as u64 {
            return Err(format!(
                "buffer view {view} is out of range: it ends at byte {view_end} of buffer {buffer}, which holds {}",
                data.len()
            ));
        }
        layout.decode(data, start, stride)
    }
}

/// How one accessor's elements sit in its buffer view.
struct Layout {
    count: u64,
    components: u64,
    component: ComponentType,
    byte_offset: u64,
}

/// The value of a `Checked` field, if it parsed.
fn valid<T: Copy>(c: &Checked<T>) -> Option<T> {
    match c {
        Checked::Valid(v) => Some(*v),
        Checked::Invalid => None,
    }
}

impl Layout {
    /// Checks type, component type and sparseness of accessor `index`.
    fn of(index: usize, acc: &json::Accessor, kind: Type, ints: bool) -> Result<Layout, String> {
        if acc.sparse.is_some() {
            return Err(format!("accessor {index} is sparse, which mps does not read"));
        }
        let found = valid(&acc.type_).ok_or_else(|| format!("accessor {index} has an invalid type"))?;
        if found != kind {
            return Err(format!("accessor {index} is {found:?}, expected {kind:?}"));
        }
        let component =
            valid(&acc.component_type).ok_or_else(|| format!("accessor {index} has an invalid component type"))?.0;
        let small_int =
            matches!(component, ComponentType::I8 | ComponentType::U8 | ComponentType::I16 | ComponentType::U16);
        if component != ComponentType::F32 && !(ints && acc.normalized && small_int) {
            return Err(format!("accessor {index} has {component:?} components, expected 32-bit floats"));
        }
        Ok(Layout {
            count: acc.count.0,
            components: kind.multiplicity() as u64,
            component,
            byte_offset: acc.byte_offset.map_or(0, |o| o.0),
        })
    }

    /// Number of values, refused above [`MAX_ACCESSOR_VALUES`].
    fn values(&self) -> Result<u64, String> {
        match self.count.checked_mul(self.components) {
            Some(n) if n <= MAX_ACCESSOR_VALUES => Ok(n),
            _ => Err(format!("an accessor claims {} elements: too many", self.count)),
        }
    }

    fn element_bytes(&self) -> u64 {
        self.components * self.component.size() as u64
    }

    /// Checks that the accessor's elements lie inside the view; returns the first
    /// element's byte position in the buffer and the stride between elements. The last
    /// element ends at `offset + stride · (count − 1) + element size`, which must not pass
    /// the view's end.
    fn span_in_view(&self, index: usize, view: &json::buffer::View) -> Result<(u64, u64), String> {
        self.values()?;
        let stride = view.byte_stride.map_or(self.element_bytes(), |s| s.0 as u64);
        if stride < self.element_bytes() {
            return Err(format!("accessor {index} has a byte stride of {stride}, smaller than its elements"));
        }
        let end = match self.count {
            0 => Some(self.byte_offset),
            n => (n - 1)
                .checked_mul(stride)
                .and_then(|b| b.checked_add(self.byte_offset))
                .and_then(|b| b.checked_add(self.element_bytes())),
        };
        match end {
            Some(end) if end <= view.byte_length.0 => {
                let view_start = view.byte_offset.map_or(0, |o| o.0);
                Ok((view_start.saturating_add(self.byte_offset), stride))
            }
            _ => Err(format!(
                "accessor {index} is out of range: {} elements from byte {} do not fit in its buffer view of {} bytes",
                self.count, self.byte_offset, view.byte_length.0
            )),
        }
    }

    /// The elements' values, read from `data` starting at byte `start`, `stride` bytes
    /// apart; the caller has checked the range, and a short slice still gives an error
    /// rather than a panic.
    fn decode(&self, data: &[u8], start: u64, stride: u64) -> Result<Vec<f64>, String> {
        let size = self.component.size();
        let mut out = Vec::with_capacity(self.values()? as usize);
        for e in 0..self.count {
            for c in 0..self.components as usize {
                let at = (start + e * stride) as usize + c * size;
                let bytes = data.get(at..at + size).ok_or("an accessor runs past the end of its buffer")?;
                out.push(self.component_value(bytes));
            }
        }
        Ok(out)
    }

    /// One component's value from its `size()` bytes; normalised integers map to
    /// [−1, 1] or [0, 1] as glTF 2.0 §3.11 says (`max(c / 127, −1)` for signed bytes,
    /// `c / 255` for unsigned ones, and the same with 32767 and 65535 for shorts).
    /// (`b` holds `size()` bytes; a shorter slice reads as NaN, which the caller refuses.)
    fn component_value(&self, b: &[u8]) -> f64 {
        let one = b.first().copied();
        let two = b.first_chunk::<2>().copied();
        let four = b.first_chunk::<4>().copied();
        let value = match self.component {
            ComponentType::I8 => one.map(|c| (c as i8 as f64 / 127.0).max(-1.0)),
            ComponentType::U8 => one.map(|c| c as f64 / 255.0),
            ComponentType::I16 => two.map(|c| (i16::from_le_bytes(c) as f64 / 32767.0).max(-1.0)),
            ComponentType::U16 => two.map(|c| u16::from_le_bytes(c) as f64 / 65535.0),
            _ => four.map(|c| f32::from_le_bytes(c) as f64),
        };
        value.unwrap_or(f64::NAN)
    }
}

/// The bytes of a `data:[<type>][;base64],<data>` URI, if it is base64.
fn decode_data_uri(uri: &str) -> Option<Vec<u8>> {
    let (head, data) = uri.split_once(',')?;
    if !head.ends_with(";base64") {
        return None;
    }
    base64_decode(data)
}

/// Decodes standard or URL-safe base64 (padding optional); `None` on any other byte.
/// Each character carries 6 bits; they are collected in an accumulator and a byte is
/// emitted whenever 8 bits are there.
pub(super) fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let text = text.trim_end_matches('=');
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in text.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// Decodes `%XX` escapes in a URI path (glTF URIs are percent-encoded); a malformed
/// escape is kept as it is.
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&byte) = bytes.get(i) {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (byte, hex) {
            (b'%', Some(v)) => {
                out.push(v);
                i += 3;
            }
            (b, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}
