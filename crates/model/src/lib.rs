//! The shared motion model of mps.
//!
//! Every stage of the pipeline (extract → graph-build → plan → assemble) and every
//! reader and writer speaks in the types of this crate:
//!
//! - [`rotation`]: Euler angles in any order, quaternions, rotation vectors (kept
//!   continuous over time) and matrices, with conversions between them.
//! - [`skeleton`]: the joint hierarchy with offsets and per-joint channel layouts.
//! - [`clip`]: a motion: per-frame local translations and rotations, and forward
//!   kinematics.
//! - [`units`]: unit detection from a skeleton's standing height.
//! - [`contact`]: the foot-contact rule of docs/CLI.md#metrics.
//! - [`artifact`] and [`codec`]: the versioned, checksummed on-disk container and the one
//!   place that knows bincode; [`sections`]: the sectioned, memory-mapped form of
//!   libraries and graphs; [`cache`]: the content-addressed artifact cache of `mps run`.
//! - [`body`]: the feet, the facing and the contact bits of a skeleton's motion.
//! - [`labels`] and [`style`]: clips' labels (styles) from their names or a labels file.
//! - [`locomotion`]: per-frame forward progress, turning and sway along a clip.
//! - [`formats`]: the artifact payload types (library, graph, plan).
//! - [`progress`]: how library code reports progress without printing.
//! - [`route`]: routes on the ground (line, circle, sine, polyline, JSON), arc-length
//!   parametrised.
//!
//! This crate knows nothing about files of any motion format, command lines or
//! progress bars.
//!
//! ```
//! use mps_model::rotation::{EulerOrder, euler_to_quat, quat_to_euler};
//! let order = EulerOrder::parse("ZXY").unwrap();
//! let q = euler_to_quat(order, [0.3, -0.2, 1.1]);
//! let back = quat_to_euler(order, q);
//! assert!((back[2] - 1.1).abs() < 1e-12);
//! ```
#![deny(missing_docs)]

pub mod artifact;
pub mod body;
pub mod build;
pub mod cache;
pub mod clip;
pub mod codec;
pub mod contact;
pub mod ease;
pub mod fingerprint;
pub mod formats;
pub mod labels;
pub mod locomotion;
pub mod progress;
pub mod rotation;
pub mod route;
pub mod sections;
pub mod skeleton;
pub mod style;
pub mod units;

pub use clip::Clip;
pub use glam::{DMat3, DQuat, DVec3};
pub use skeleton::{Channel, Joint, Skeleton};
