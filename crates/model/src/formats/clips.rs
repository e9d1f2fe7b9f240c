//! The clip sections that the library (v2) and the graph (v3) share.
//!
//! - `clip`: bincode of every [`ClipFile`] record without its per-frame arrays (name,
//!   source, frame count, facts, and whatever else a clip record holds);
//! - `fram` #i, one per clip i: its per-frame arrays as little-endian values, in this
//!   order: translations (frames × joints × 3 f32), rotations (frames × joints × 4 f32,
//!   x y z w), the ground track (frames × 4 f32: x, z, heading, height) and the contact
//!   bits (frames × u8).
//!
//! One section per clip lets a reader verify and read only the clips it uses: `mps
//! assemble` reads the frames of the clips in its plan, `mps plan` none.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use super::library::{ClipFile, GroundFrame};
use crate::artifact::ArtifactError;
use crate::sections::{le_f32s, write_le, SectionSink, SectionedFile, Tag};
use std::io::Write;

const RECORDS: Tag = Tag::one(*b"clip");

/// The tag of clip `i`'s frames.
pub fn frames_tag(i: usize) -> Tag {
    Tag::nth(*b"fram", i as u32)
}

/// How many sections [`write`] adds.
pub fn section_count(clips: &[ClipFile]) -> usize {
    1 + clips.len()
}

/// A clip's record without the per-frame arrays. Every field is named (no `..`), so a
/// field added to [`ClipFile`] must be placed here: in the record or in the frames.
fn record(c: &ClipFile) -> ClipFile {
    let ClipFile {
        name,
        source_fingerprint,
        source_frames,
        skipped_frames,
        source_fps,
        metres_per_unit,
        frames,
        translations: _,
        rotations: _,
        ground: _,
        contacts: _,
        facts,
        labels,
    } = c;
    ClipFile {
        name: name.clone(),
        source_fingerprint: *source_fingerprint,
        source_frames: *source_frames,
        skipped_frames: *skipped_frames,
        source_fps: *source_fps,
        metres_per_unit: *metres_per_unit,
        frames: *frames,
        translations: Vec::new(),
        rotations: Vec::new(),
        ground: Vec::new(),
        contacts: Vec::new(),
        facts: *facts,
        labels: labels.clone(),
    }
}

/// Adds the `clip` section and one `fram` section per clip.
pub fn write(s: &mut SectionSink, clips: &[ClipFile]) -> std::io::Result<()> {
    let records: Vec<ClipFile> = clips.iter().map(record).collect();
    s.bincode(RECORDS, &records)?;
    for (i, c) in clips.iter().enumerate() {
        s.section(frames_tag(i), |w: &mut dyn Write| {
            write_le(w, c.translations.iter().flatten().copied(), f32::to_le_bytes)?;
            write_le(w, c.rotations.iter().flatten().copied(), f32::to_le_bytes)?;
            let ground = c.ground.iter().flat_map(|g| [g.x, g.z, g.heading_rad, g.height_m]);
            write_le(w, ground, f32::to_le_bytes)?;
            w.write_all(&c.contacts)
        })?;
    }
    Ok(())
}

/// Reads the clip records and the frames of the clips `load_frames` says (the others keep
/// empty per-frame arrays); `joints` is the skeleton's joint count.
pub fn read(
    file: &SectionedFile,
    joints: usize,
    load_frames: &dyn Fn(usize) -> bool,
) -> Result<Vec<ClipFile>, ArtifactError> {
    let mut clips: Vec<ClipFile> = file.decode(RECORDS)?;
    for (i, c) in clips.iter_mut().enumerate() {
        if load_frames(i) {
            read_frames(file, i, joints, c)?;
        }
    }
    Ok(clips)
}

/// Fills in clip `i`'s per-frame arrays from its `fram` section.
fn read_frames(file: &SectionedFile, i: usize, joints: usize, c: &mut ClipFile) -> Result<(), ArtifactError> {
    let tag = frames_tag(i);
    let bytes = file.section(tag)?;
    let n = c.frames as usize;
    let sizes = [n * joints * 12, n * joints * 16, n * 16, n];
    let mut rest = bytes;
    let mut parts: [&[u8]; 4] = [&[]; 4];
    for (part, size) in parts.iter_mut().zip(sizes) {
        let Some((a, b)) = rest.split_at_checked(size) else {
            return Err(file.invalid(format!("section {tag} of clip {i} ({}) is shorter than {n} frames", c.name)));
        };
        *part = a;
        rest = b;
    }
    if !rest.is_empty() {
        return Err(file.invalid(format!("section {tag} of clip {i} ({}) is longer than {n} frames", c.name)));
    }
    let [t, r, g, contacts] = parts;
    c.translations = le_f32s(t).chunks_exact(3).filter_map(|v| v.try_into().ok()).collect();
    c.rotations = le_f32s(r).chunks_exact(4).filter_map(|v| v.try_into().ok()).collect();
    c.ground = le_f32s(g)
        .chunks_exact(4)
        .filter_map(|v| <[f32; 4]>::try_from(v).ok())
        .map(|[x, z, heading_rad, height_m]| GroundFrame { x, z, heading_rad, height_m })
        .collect();
    c.contacts = contacts.to_vec();
    Ok(())
}
