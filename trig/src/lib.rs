//! The sine and cosine of the generated kernels: one branch-free `sincos`, for one value and
//! for `N` lanes.
//!
//! Why not `f64::sin` and `f64::cos`: a kernel needs both of each angle, the libm calls cost
//! about 48 instructions each (callgrind: 193 per inverse evaluation, over half of what the
//! kernel spends outside its own arithmetic), and a batch's lanes call them one lane at a time
//! where everything else runs four lanes to an instruction. This is the textbook method,
//! written so that every lane does the same operations and the compiler can vectorise it:
//!
//! 1. `k = round(x 2/pi)` by the 1.5 * 2^52 rounding constant; its low two bits are the
//!    quadrant.
//! 2. `r = x - k pi/2` in three steps (Cody and Waite) with the split of pi/2 of fdlibm:
//!    the first two products are exact while `|k| < 2^20`, that is for `|x| <= MAX_ABS`.
//! 3. `sin r` and `cos r` on `|r| <= pi/4` by the minimax polynomials of fdlibm's
//!    `__kernel_sin` and `__kernel_cos` (errors below 2^-58 on the interval), evaluated by
//!    pairs of terms (Estrin's scheme), which shortens the chain of dependent operations at
//!    the top of every kernel.
//! 4. The quadrant swaps the two and sets their signs, with integer masks, not branches.
//!
//! Finite `|x| > MAX_ABS` (over 250,000 turns: no robot angle) gives NaN, as do NaN and the
//! infinities, so a kernel's outputs are NaN there and the callers' finiteness checks refuse
//! them. The results are within one ulp of std's `f64::sin`/`f64::cos` for |x| <= 20 (all
//! robot angles) and within two up to `MAX_ABS` (the tests count the ulps); `sin(-0)` is +0.
//!
//! The C kernels (`generated/c/rps3_kernels.c`) carry the same function, printed by the C
//! emitter with these constants: both languages give the same bits (tested through the
//! kernels). No operation is contracted into an FMA (Rust never does; the C file is compiled
//! with `-ffp-contract=off` by the tests, and says so for callers).

#![no_std]
#![forbid(unsafe_code)]

/// 2/pi, rounded.
pub const FRAC_2_PI: f64 = 6.366_197_723_675_814e-1;
/// 1.5 * 2^52: adding it rounds a value of magnitude below 2^51 to an integer, which then
/// sits in the low bits of the sum's mantissa.
pub const ROUND: f64 = 6_755_399_441_055_744.0;
/// pi/2 in three parts: the first 33 bits, the next 33, and the rest (fdlibm's `pio2_1`,
/// `pio2_2`, `pio2_2t`).
pub const PIO2: [f64; 3] = [1.570_796_326_734_125_6, 6.077_100_506_303_966e-11, 2.022_266_248_795_950_6e-21];
/// The largest |x| reduced accurately: `k` stays below 2^20, so `k * PIO2[0]` and
/// `k * PIO2[1]` are exact.
pub const MAX_ABS: f64 = 1.6e6;
/// `sin r = r + r^3 (S[0] + r^2 (S[1] + ...))` on |r| <= pi/4 (fdlibm `__kernel_sin`).
pub const S: [f64; 6] = [
    -1.666_666_666_666_663_2e-1,
    8.333_333_333_322_49e-3,
    -1.984_126_982_985_795e-4,
    2.755_731_370_707_006_8e-6,
    -2.505_076_025_340_686_3e-8,
    1.589_690_995_211_55e-10,
];
/// `cos r = 1 - r^2/2 + r^4 (C[0] + r^2 (C[1] + ...))` on |r| <= pi/4 (fdlibm `__kernel_cos`).
pub const C: [f64; 6] = [
    4.166_666_666_666_660_2e-2,
    -1.388_888_888_887_411e-3,
    2.480_158_728_947_673e-5,
    -2.755_731_435_139_066_3e-7,
    2.087_572_321_298_175e-9,
    -1.135_964_755_778_819_5e-11,
];

/// `(sin x, cos x)`: within an ulp of std for |x| <= 20, two up to `MAX_ABS`, NaN beyond it and for NaN and the
/// infinities. Branch-free.
#[inline(always)]
pub fn sincos(x: f64) -> (f64, f64) {
    let t = x * FRAC_2_PI + ROUND;
    let k = t - ROUND;
    let r = ((x - k * PIO2[0]) - k * PIO2[1]) - k * PIO2[2];
    // The polynomials in z = r^2 by pairs (Estrin): the same number of operations as
    // Horner's rule, a third of its dependency chain.
    let z = r * r;
    let w = z * z;
    let sin_p = (S[0] + S[1] * z) + w * ((S[2] + S[3] * z) + w * (S[4] + S[5] * z));
    let sin_r = r + (z * r) * sin_p;
    let tail = z * ((C[0] + C[1] * z) + w * C[2]) + (w * w) * ((C[3] + C[4] * z) + w * C[5]);
    let hz = 0.5 * z;
    let one_hz = 1.0 - hz;
    let cos_r = one_hz + (((1.0 - one_hz) - hz) + z * tail);
    // Quadrant q = k mod 4: sin x = (s, c, -s, -c)[q], cos x = (c, -s, -c, s)[q].
    let q = t.to_bits();
    let swap = (q & 1).wrapping_neg();
    let (sb, cb) = (sin_r.to_bits(), cos_r.to_bits());
    let sin_x = (sb & !swap) | (cb & swap);
    let cos_x = (cb & !swap) | (sb & swap);
    let sin_sign = (q & 2) << 62;
    let cos_sign = (q.wrapping_add(1) & 2) << 62;
    // All bits set (a NaN) where |x| is beyond MAX_ABS.
    let far = ((x.abs() > MAX_ABS) as u64).wrapping_neg();
    (f64::from_bits((sin_x ^ sin_sign) | far), f64::from_bits((cos_x ^ cos_sign) | far))
}

/// [`sincos`] of each lane: lane `l` gives exactly `sincos(x[l])`. (Inlined into a lane
/// kernel, the compiler packs the lanes' operations into vector instructions; written
/// instead operation by operation over the lanes, it measured slower: 658 against 544
/// instructions per state in the batch's AVX2 loop.)
#[inline(always)]
pub fn sincos_lanes<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    for l in 0..N {
        (s[l], c[l]) = sincos(x[l]);
    }
    (s, c)
}

/// [`sincos`] of two angles, for the scalar kernels (their beta and gamma): lane `l` gives
/// exactly `sincos(x_l)`. Not inlined: as a function of its own the two angles' operations
/// are paired into two-lane vector instructions, which they are not once inlined into a
/// kernel of hundreds of statements. The angles come as two values, which the calling
/// convention passes in registers (an array is copied to the stack and passed by address:
/// 4 instructions more per call, callgrind, in the Rust inverse kernel).
#[inline(never)]
pub fn sincos2(x0: f64, x1: f64) -> ([f64; 2], [f64; 2]) {
    sincos_lanes([x0, x1])
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// Distance in ulps between two finite values of the same sign region.
    fn ulps(a: f64, b: f64) -> u64 {
        let key = |v: f64| {
            let b = v.to_bits() as i64;
            if b < 0 { i64::MIN - b } else { b }
        };
        key(a).abs_diff(key(b))
    }

    /// The largest ulp distance to std's sin and cos over `n` points of `[lo, hi]`.
    fn worst(lo: f64, hi: f64, n: usize) -> (u64, u64) {
        let (mut ws, mut wc) = (0, 0);
        for i in 0..=n {
            let x = lo + (hi - lo) * (i as f64 / n as f64);
            let (s, c) = sincos(x);
            ws = ws.max(ulps(s, x.sin()));
            wc = wc.max(ulps(c, x.cos()));
        }
        (ws, wc)
    }

    #[test]
    fn within_an_ulp_of_std_over_the_robot_angles_two_far_beyond() {
        // The workspace's tilts and several turns: one ulp; large arguments up to MAX_ABS
        // (where the reduced argument's own rounding shows): two.
        for (lo, hi, n, max) in [(-1.0, 1.0, 400_000, 1), (-20.0, 20.0, 400_000, 1), (-MAX_ABS, MAX_ABS, 400_000, 2)] {
            let (ws, wc) = worst(lo, hi, n);
            assert!(ws <= max && wc <= max, "[{lo}, {hi}]: {ws} ulp (sin), {wc} ulp (cos)");
        }
    }

    #[test]
    fn near_the_multiples_of_half_pi_the_reduction_keeps_its_accuracy() {
        // Where r is tiny the relative error of a poor reduction shows; compare with std
        // at the representable neighbours of k pi/2.
        for k in [1.0, 2.0, 3.0, 4.0, 7.0, 100.0, 12_345.0, 1_000_000.0] {
            let centre = k * core::f64::consts::FRAC_PI_2;
            let mut x = centre;
            for _ in 0..64 {
                let (s, c) = sincos(x);
                assert!(ulps(s, x.sin()) <= 1 && ulps(c, x.cos()) <= 1, "x = {x:e}: {s:e} {c:e}");
                x = f64::from_bits(x.to_bits() + 1);
            }
        }
    }

    #[test]
    fn exact_values_and_signs_at_zero() {
        assert_eq!(sincos(0.0), (0.0, 1.0));
        // (sin -0 is +0 here: no branch for the sign of a zero.)
        assert_eq!(sincos(-0.0), (0.0, 1.0));
        // Tiny arguments: sin x = x, cos x = 1.
        for x in [1e-300, -1e-300, 1e-20, -3e-9] {
            assert_eq!(sincos(x), (x, 1.0));
        }
    }

    #[test]
    fn nan_beyond_the_accurate_range_and_for_non_finite_input() {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1.7e6, -1e300, f64::MAX] {
            let (s, c) = sincos(x);
            assert!(s.is_nan() && c.is_nan(), "x = {x}: {s} {c}");
        }
        let (s, c) = sincos(MAX_ABS);
        assert!(s.is_finite() && c.is_finite());
    }

    #[test]
    fn lanes_give_the_scalar_bits() {
        let special = [0.3, -2.0, 1e5, f64::NAN, -0.0, 7.5, 0.78539816, 3.0, 1.7e6, f64::INFINITY, 0.0, -1e-300];
        let spread = (0..4_000).map(|i| (i as f64 - 2_000.0) * 0.01337);
        let values: std::vec::Vec<f64> = special.into_iter().chain(spread).collect();
        for x in values.chunks_exact(4) {
            let x: [f64; 4] = x.try_into().unwrap();
            let (s, c) = sincos_lanes(x);
            for l in 0..4 {
                let (s1, c1) = sincos(x[l]);
                assert_eq!((s[l].to_bits(), c[l].to_bits()), (s1.to_bits(), c1.to_bits()), "x = {:e}", x[l]);
            }
        }
    }
}
