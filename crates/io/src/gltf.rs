//! glTF 2.0 / GLB reading and writing.
//!
//! # What [`write_glb`] writes
//!
//! One binary glTF (GLB) file, everything in metres (lengths are multiplied by the
//! caller's `metres_per_unit`):
//!
//! - **Nodes.** Node `j` is joint `j` of the skeleton, in the skeleton's order, with the
//!   joint's name, its offset as the node's rest `translation` and no rest rotation. Each
//!   BVH `End Site` becomes one more leaf node, named `<joint>_end`, after all the joints.
//!   Node `extras` carry what glTF has no place for: `{"mps_channels": "Xposition …"}`,
//!   the joint's BVH channel layout (so that GLB → BVH restores it exactly), and
//!   `{"mps_end_site": true}` on end-site nodes.
//! - **Scene.** One scene whose only root node is the skeleton's root (node 0).
//! - **Skin.** One skin over all the nodes (end sites too, so that tools that make bones
//!   of skin joints, as Blender does, give every bone a tail), `skeleton` = node 0, with
//!   the inverse bind matrices of the rest pose. No mesh uses it (the validator notes
//!   that as information, not as a warning).
//! - **Animation.** One animation named after the clip. Every sampler shares one input
//!   accessor, the frame times `k · frame_time_s` (with `min`/`max`, as glTF requires),
//!   and interpolates `LINEAR`. Channels: the root's translation, every joint's rotation
//!   (unit quaternions `x, y, z, w`, each frame's in the same hemisphere as the previous
//!   one, so that slerp takes the short way), and the translation of every other joint
//!   that has position channels (BVH files that put six channels on every joint, as
//!   Bandai Namco's do, animate those translations in place of the offsets).
//! - **Asset extras.** `{"mps_metres_per_unit": 0.01, "mps_unit": "cm"}`: the source's
//!   unit, so that reading back can report it ([`GltfMeta`]).
//!
//! A clip with no frames is written without an animation.
//!
//! # What [`parse_gltf`] reads
//!
//! A `.glb` or a `.gltf` whose buffers are the GLB `BIN` chunk, base64 `data:` URIs or
//! files beside it (relative URIs, percent-decoded). The clip comes back in the file's
//! units, metres for glTF.
//!
//! - **Animation.** The first one in the file is the motion; its translation and
//!   rotation channels are read, scale and morph weights ignored.
//! - **Skeleton.** The skin that the animation drives (the one with most animated
//!   joints): its joints, the top-most being the root. Without a skin, the node tree
//!   under the animated nodes' lowest common ancestor, less unanimated mesh and camera
//!   nodes. Joints are listed depth first, children in the file's order, so parents come
//!   before children. Transforms of nodes above the root (an "Armature" node) are folded
//!   into the root's motion, a uniform scale included; a joint node's own `scale` is
//!   ignored (the clip has no scale).
//! - **Joints.** Offsets are the nodes' rest translations, names the node names (made
//!   unique), channel layouts the `mps_channels` extras or, for other files,
//!   `Xposition Yposition Zposition Zrotation Xrotation Yrotation` on the root and
//!   `Zrotation Xrotation Yrotation` elsewhere, with position channels added wherever
//!   the translation is animated. Nodes marked `mps_end_site` become end sites.
//! - **Frames.** One uniform time grid from the earliest key to the latest, at the finest
//!   step any sampler uses (the lower median of its key intervals); files whose samplers
//!   share regular keys, as mps writes them, come back with exactly those frames. At each
//!   frame a joint's translation is its sampled one if a channel targets it, else the
//!   node's rest `translation`; the same for rotation. `LINEAR` lerps translations and
//!   slerps rotations (the short way round), `STEP` holds the earlier key, `CUBICSPLINE`
//!   keeps the keyframe values and ignores the tangents.
//!
//! Every failure is an [`Error`] naming the file; bad input never panics: counts that a
//! file claims are checked against the bytes it holds before anything is allocated.
//!
//! ```no_run
//! use std::path::Path;
//! let clip = mps_io::gltf::read_gltf(Path::new("walk.glb"))?;
//! let glb = mps_io::gltf::write_glb(&clip, 1.0);
//! std::fs::write("copy.glb", glb).unwrap();
//! # Ok::<(), mps_io::Error>(())
//! ```

mod buffers;
mod read;
mod sample;
mod skeleton;
mod write;

use crate::Error;
use mps_model::Clip;
use std::path::Path;

/// Node extras key: the joint's BVH channel layout, channel names separated by spaces.
pub const EXTRAS_CHANNELS: &str = "mps_channels";
/// Node extras key: `true` on nodes that stand for a BVH `End Site`.
pub const EXTRAS_END_SITE: &str = "mps_end_site";
/// Asset extras key: metres per unit of the clip the file was written from.
pub const EXTRAS_METRES_PER_UNIT: &str = "mps_metres_per_unit";
/// Asset extras key: the name of that unit (`"cm"`, `"cmu"`, …), when it is a known one.
pub const EXTRAS_UNIT: &str = "mps_unit";

/// What a glTF file says about itself beyond the motion.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GltfMeta {
    /// Metres per unit of the clip the file was made from, if an mps writer recorded it
    /// (`asset.extras.mps_metres_per_unit`); divide lengths by it to get the source units
    /// back.
    pub source_metres_per_unit: Option<f64>,
    /// The name of that unit, if recorded.
    pub source_unit: Option<String>,
    /// The name of the animation that was read, if it has one.
    pub animation: Option<String>,
}

/// The GLB bytes of `clip`, with every length multiplied by `metres_per_unit` (see the
/// module docs for the layout). A `metres_per_unit` that is not a positive finite number
/// is taken as 1.
pub fn write_glb(clip: &Clip, metres_per_unit: f64) -> Vec<u8> {
    let m = if metres_per_unit.is_finite() && metres_per_unit > 0.0 { metres_per_unit } else { 1.0 };
    write::glb(clip, m)
}

/// Reads a .gltf or .glb file.
pub fn read_gltf(path: &Path) -> Result<Clip, Error> {
    let bytes = crate::read_bytes(path)?;
    parse_gltf(path, &bytes)
}

/// Parses the bytes of a .gltf or .glb file; `path` names the file in messages, gives the
/// clip its name (the file stem) and locates external buffers.
pub fn parse_gltf(path: &Path, bytes: &[u8]) -> Result<Clip, Error> {
    parse_gltf_with_meta(path, bytes).map(|(clip, _)| clip)
}

/// [`parse_gltf`], also returning what the file records about its source ([`GltfMeta`]).
pub fn parse_gltf_with_meta(path: &Path, bytes: &[u8]) -> Result<(Clip, GltfMeta), Error> {
    read::parse(path, bytes).map_err(|message| Error::file(path, message))
}

#[cfg(test)]
mod tests;
