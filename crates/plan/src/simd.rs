//! Hot loops compiled twice: for the baseline target and for AVX2, chosen at run time.
//!
//! The baseline x86-64 target has 2-wide SSE2 vectors only; the loops the compiler
//! vectorises (the per-level fitness bounds, the table's first pass) run faster compiled
//! for AVX2. Neither build forms fused multiply-adds (Rust does not contract `a * b + c`),
//! so both give the same results to the bit.

/// Defines `fn $name(args) -> ret` calling `$body` (an `#[inline(always)]` function of the
/// same arguments) compiled for AVX2 where the CPU has it (detected at run time, cached
/// by the standard library) and as it is elsewhere.
macro_rules! with_avx2 {
    ($(#[$meta:meta])* $vis:vis fn $name:ident $(<const $c:ident: usize>)? ($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty = $body:ident;) => {
        $(#[$meta])*
        $vis fn $name $(<const $c: usize>)? ($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                unsafe fn avx2 $(<const $c: usize>)? ($($arg: $ty),*) -> $ret {
                    $body $(::<$c>)? ($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2 (checked just above).
                    return unsafe { avx2 $(::<$c>)? ($($arg),*) };
                }
            }
            $body $(::<$c>)? ($($arg),*)
        }
    };
}

pub(crate) use with_avx2;
