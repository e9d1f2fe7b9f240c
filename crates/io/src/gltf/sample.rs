//! Keyframe tracks and the uniform time grid a clip is sampled on.
//!
//! A clip has one frame time, but glTF samplers may each have their own key times. The
//! grid runs from the earliest first key to the latest last key, with the finest step
//! that any sampler uses: each sampler's step is the lower median of its key intervals
//! (robust to a few irregular keys), the grid step is the smallest of those, rounded so
//! that a whole number of steps spans the time range. When every sampler has the same
//! regular keys, as in the files mps writes, the grid times are those keys.
//!
//! A track is sampled at a grid time by finding the keys around it: `LINEAR` lerps
//! translations and slerps rotations (the second quaternion first flipped into the first
//! one's hemisphere, so that the short way is taken), `STEP` holds the earlier key.
//! `CUBICSPLINE` tracks keep only their keyframe values and are sampled like `LINEAR`.
//! Before the first key and after the last the end values hold. A grid time within a
//! millionth of an interval of a key counts as that key, so that rounding in the f32 key
//! times never makes `STEP` pick the previous key.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use mps_model::rotation::align_hemisphere;
use mps_model::{DQuat, DVec3};

/// Frame time used when no sampler has two keys to measure one from.
pub(super) const DEFAULT_FRAME_TIME_S: f64 = 1.0 / 30.0;

/// How a track is interpolated between keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Interpolation {
    /// Lerp or slerp.
    Linear,
    /// Hold the earlier key.
    Step,
}

/// One animated property: key times and values (`width` numbers per key).
#[derive(Debug, Clone)]
pub(super) struct Track {
    times: Vec<f64>,
    values: Vec<f64>,
    width: usize,
    interpolation: Interpolation,
}

impl Track {
    /// A track after checking that it has keys, that the times strictly increase and that
    /// there are `width` values per key. Rotations (`width` 4) are normalised, and one
    /// that has no length is refused.
    pub(super) fn new(
        times: Vec<f64>,
        mut values: Vec<f64>,
        width: usize,
        interpolation: Interpolation,
    ) -> Result<Track, String> {
        if times.is_empty() {
            return Err("has no keyframes".into());
        }
        if let Some(k) = times.windows(2).position(|w| matches!(w, [a, b] if b <= a)) {
            return Err(format!("key times do not increase at key {}", k + 1));
        }
        if values.len() != times.len() * width {
            return Err(format!(
                "has {} key times but {} values of {width} numbers",
                times.len(),
                values.len() as f64 / width as f64
            ));
        }
        if width == 4 {
            normalise_quaternions(&mut values)?;
        }
        Ok(Track { times, values, width, interpolation })
    }

    /// The key `i` and the fraction of the way to key `i + 1` at time `t`.
    // In bounds: a track has at least one key (checked in `new`), and `i + 1 < n` where
    // `i` is used with a fraction (`n ≥ 2`, `i ≤ n − 2`).
    #[allow(clippy::indexing_slicing)]
    fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.times.len();
        if n == 1 || t <= self.times[0] {
            return (0, 0.0);
        }
        if t >= self.times[n - 1] {
            return (n - 1, 0.0);
        }
        let i = self.times.partition_point(|&x| x <= t).saturating_sub(1).min(n - 2);
        let (a, b) = (self.times[i], self.times[i + 1]);
        let u = ((t - a) / (b - a)).clamp(0.0, 1.0);
        const SNAP: f64 = 1e-6;
        if u > 1.0 - SNAP {
            (i + 1, 0.0)
        } else if u < SNAP || self.interpolation == Interpolation::Step {
            (i, 0.0)
        } else {
            (i, u)
        }
    }

    /// The values of key `i` (`width` of them; `new` checked there are `width` per key).
    fn key(&self, i: usize) -> &[f64] {
        const ZEROS: [f64; 4] = [0.0; 4];
        let zeros = ZEROS.get(..self.width).unwrap_or(&ZEROS);
        self.values.get(i * self.width..(i + 1) * self.width).unwrap_or(zeros)
    }

    /// A translation track's value at time `t`.
    pub(super) fn vec3_at(&self, t: f64) -> DVec3 {
        let v = |i: usize| DVec3::from_slice(self.key(i));
        match self.locate(t) {
            (i, u) if u > 0.0 => v(i).lerp(v(i + 1), u),
            (i, _) => v(i),
        }
    }

    /// A rotation track's value at time `t`.
    pub(super) fn quat_at(&self, t: f64) -> DQuat {
        let q = |i: usize| DQuat::from_slice(self.key(i));
        match self.locate(t) {
            (i, u) if u > 0.0 => q(i).slerp(align_hemisphere(q(i), q(i + 1)), u),
            (i, _) => q(i),
        }
    }
}

/// Normalises each `x, y, z, w` quaternion in place.
fn normalise_quaternions(values: &mut [f64]) -> Result<(), String> {
    for (k, q) in values.chunks_exact_mut(4).enumerate() {
        let len = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        if len < 1e-6 {
            return Err(format!("key {k} is not a rotation (a quaternion of length {len})"));
        }
        q.iter_mut().for_each(|c| *c /= len);
    }
    Ok(())
}

/// The uniform frames a clip is sampled at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Grid {
    /// Time of frame 0, seconds.
    pub start_s: f64,
    /// Seconds per frame.
    pub step_s: f64,
    /// Number of frames.
    pub frames: usize,
}

impl Grid {
    /// The time of frame `k`.
    pub(super) fn time(&self, k: usize) -> f64 {
        self.start_s + k as f64 * self.step_s
    }
}

/// Frames a grid may have beyond [`KEYS_PER_FRAME_LIMIT`] per keyframe.
const FREE_FRAMES: usize = 1024;
/// Most grid frames per keyframe in the file: samplers with shared regular keys give one
/// frame per key of the finest sampler; a grid far finer than the keys (a short sampler
/// with a tiny step beside one spanning hours) would allocate far more than the file holds.
const KEYS_PER_FRAME_LIMIT: usize = 4;

/// The grid for `tracks` (see the module docs), refusing one of more than `max_frames`
/// frames, or of more than [`KEYS_PER_FRAME_LIMIT`] frames per keyframe (beyond
/// [`FREE_FRAMES`]), before anything is allocated for it.
pub(super) fn grid(tracks: &[&Track], max_frames: usize) -> Result<Grid, String> {
    let keys: usize = tracks.iter().map(|t| t.times.len()).sum();
    let max_frames = max_frames.min(keys.saturating_mul(KEYS_PER_FRAME_LIMIT).saturating_add(FREE_FRAMES));
    let first = tracks.iter().filter_map(|t| t.times.first().copied()).fold(f64::INFINITY, f64::min);
    let last = tracks.iter().filter_map(|t| t.times.last().copied()).fold(f64::NEG_INFINITY, f64::max);
    if !first.is_finite() {
        return Err("the animation has no keyframes".into());
    }
    let finest = tracks.iter().filter_map(|t| median_step(&t.times)).fold(f64::INFINITY, f64::min);
    if !finest.is_finite() || last <= first {
        return Ok(Grid { start_s: first, step_s: DEFAULT_FRAME_TIME_S, frames: 1 });
    }
    let intervals = ((last - first) / finest).round().max(1.0);
    if intervals >= max_frames as f64 {
        return Err(format!(
            "the animation would take {intervals} frames ({:.3} s at a step of {finest} s) from {keys} keyframes: too many",
            last - first
        ));
    }
    Ok(Grid { start_s: first, step_s: (last - first) / intervals, frames: intervals as usize + 1 })
}

/// The lower median of the intervals between consecutive keys, if there are two keys.
fn median_step(times: &[f64]) -> Option<f64> {
    let mut steps: Vec<f64> = times.windows(2).filter_map(|w| Some(w.get(1)? - w.first()?)).collect();
    steps.sort_by(f64::total_cmp);
    steps.get(steps.len().checked_sub(1)? / 2).copied()
}
