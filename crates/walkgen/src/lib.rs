//! A procedural walk generator: parametric walks and runs on a plausible human skeleton.
//!
//! It makes motion with known properties, for three uses: the embedded demo library
//! (`make demo` needs no real data), motion libraries of any size for benchmarks, and
//! tests that need a walk whose speed, turn, contacts and skeleton are known exactly.
//!
//! - [`skeleton`]: a 21-joint adult, 1.75 m tall walking, in metres, y up, facing +z, with
//!   CMU/Mixamo joint names (`Hips`, `Spine`, `LeftUpLeg`, `LeftToeBase`, …).
//! - [`GaitParams`] and [`Style`]: speed, turn rate, step length, body language, frame rate,
//!   duration, seed; `GaitParams::default()` is a 1.3 m/s walk at 30 fps.
//! - [`generate`]: one clip. The root follows a straight line or an arc; the feet are
//!   planned as footholds along it and stay planted through each stance (heel rocker, flat
//!   foot, forefoot rocker), with two-bone IK for the legs; the pelvis bounces, sways,
//!   rolls and turns, the chest counter-rotates, the arms swing against the legs.
//! - [`library`] and [`demo_library`]: many clips with varied speeds, turns and styles.
//! - [`tile`]: tiled libraries of real clips, slightly varied copies of each (per-joint
//!   rotation offsets and a time warp), the way repeated takes look.
//!
//! Everything is deterministic: the same parameters give the same clip, bit for bit.
//!
//! ```
//! use mps_walkgen::{generate, GaitParams};
//!
//! // A gentle left arc (radius 1.3 / 0.3 ≈ 4.3 m) for two seconds.
//! let params = GaitParams {
//!     turn_rate_rad_per_s: 0.3,
//!     duration_s: 2.0,
//!     ..GaitParams::default()
//! };
//! let clip = generate(&params);
//! assert_eq!(clip.frames(), 60);
//! assert_eq!(clip.skeleton.joints()[0].name, "Hips");
//! let height = mps_model::units::standing_height(&clip);
//! assert!((height - 1.75).abs() < 0.05);
//! ```
//!
//! The gait maths is explained where it is done: the clock and the path in `path`, the
//! feet in `feet`, the leg IK in `ik`, the pelvis and upper body in `body`, and how they
//! are put together in `generate`.
#![deny(missing_docs)]

mod body;
mod feet;
mod generate;
mod ik;
mod library;
mod params;
mod path;
mod rng;
mod skeleton;
pub mod tile;

#[cfg(test)]
mod tests;

pub use generate::{generate, try_generate};
pub use library::{demo_library, demo_params, library, library_clip, library_iter, library_params, LibrarySpec};
pub use params::{Gait, GaitError, GaitParams, Style};
pub use skeleton::{skeleton, ANKLE_HEIGHT_M, REST_ROOT_HEIGHT_M, SHIN_M, THIGH_M, TOE_HEIGHT_M};
