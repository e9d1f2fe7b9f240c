//! Deterministic randomness without a dependency: splitmix64.
//!
//! Two flavours. [`SplitMix64`] is a sequential generator, used where a library draws
//! one clip's parameters after another. [`noise_at`] is random access: a hash of
//! (seed, stream, index) gives the same number for the same step of the same clip in
//! whatever order the frames ask for it, so per-step jitter needs no stored table.
//! [`value_noise`] interpolates those numbers smoothly between integer positions.
//!
//! splitmix64 is Steele, Lea & Flood's mixer ("Fast splittable pseudorandom number
//! generators", OOPSLA 2014), as used to seed xoshiro.

/// The splitmix64 finaliser: a bijective mix of the 64 bits of `x`.
pub(crate) fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform number in `[0, 1)` from the top 53 bits of `bits`.
fn unit_f64(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// A sequential splitmix64 generator.
#[derive(Debug, Clone)]
pub(crate) struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub(crate) fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        splitmix64(self.state)
    }

    /// A uniform number in `[lo, hi)`.
    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * unit_f64(self.next_u64())
    }

    /// True with probability `p`.
    pub(crate) fn chance(&mut self, p: f64) -> bool {
        unit_f64(self.next_u64()) < p
    }
}

/// Named streams of per-step noise, so that different jitters are independent.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Stream {
    /// Progress along the path (per-step speed).
    Progress = 1,
    /// Sideways foot placement.
    FootLateral = 2,
    /// Foot yaw.
    FootYaw = 3,
    /// Arm swing amplitude.
    ArmSwing = 4,
}

/// A uniform number in `[-1, 1)`, a pure function of (seed, stream, index).
pub(crate) fn noise_at(seed: u64, stream: Stream, salt: u64, k: i64) -> f64 {
    let key = splitmix64(seed ^ splitmix64((stream as u64) << 32 ^ salt)) ^ (k as u64);
    2.0 * unit_f64(splitmix64(key)) - 1.0
}

/// Smooth noise in `[-1, 1]`: [`noise_at`] at the integers, joined by smoothstep, so
/// its slope is at most 3 and zero at every integer.
pub(crate) fn value_noise(seed: u64, stream: Stream, salt: u64, x: f64) -> f64 {
    let k = x.floor();
    let a = noise_at(seed, stream, salt, k as i64);
    let b = noise_at(seed, stream, salt, k as i64 + 1);
    a + (b - a) * smoothstep(x - k)
}

pub(crate) use mps_model::ease::smoothstep;

/// The minimum-jerk ease `10x³ − 15x⁴ + 6x⁵` on `[0, 1]`, clamped outside: zero velocity
/// and acceleration at both ends (Flash & Hogan 1985), the classic profile of a
/// reaching limb.
pub(crate) fn minimum_jerk(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_a_pure_function_in_range() {
        for k in -50..50 {
            let a = noise_at(7, Stream::FootYaw, 1, k);
            assert_eq!(a, noise_at(7, Stream::FootYaw, 1, k));
            assert!((-1.0..1.0).contains(&a));
        }
        assert_ne!(noise_at(7, Stream::FootYaw, 0, 3), noise_at(7, Stream::FootLateral, 0, 3));
        assert_ne!(noise_at(7, Stream::FootYaw, 0, 3), noise_at(8, Stream::FootYaw, 0, 3));
    }

    #[test]
    fn value_noise_is_continuous() {
        let mut prev = value_noise(1, Stream::Progress, 0, -3.0);
        for i in 1..2000 {
            let v = value_noise(1, Stream::Progress, 0, -3.0 + i as f64 * 0.005);
            assert!((v - prev).abs() <= 3.0 * 0.005 + 1e-12);
            prev = v;
        }
    }

    #[test]
    fn generator_ranges() {
        let mut g = SplitMix64::new(42);
        for _ in 0..1000 {
            let x = g.range(2.0, 3.0);
            assert!((2.0..3.0).contains(&x));
        }
        assert_eq!(minimum_jerk(0.5), 0.5);
        assert_eq!(smoothstep(2.0), 1.0);
    }
}
