//! sin and cos of many arguments at once, for sums of sinusoids (the ISO 8608 road).
//!
//! The arguments are reduced by Cody–Waite with π/2 in three 33-bit parts (fdlibm's
//! `__ieee754_rem_pio2` medium path, exact products for a quotient below 2²⁰) and evaluated by
//! fdlibm's minimax kernels on [−π/4, π/4]; the quadrant is chosen without branches, so that
//! the compiler vectorises a whole chunk of [`LANES`] arguments. Beyond [`REDUCED_LIMIT`] (or
//! for a non-finite argument) a chunk falls back to the standard library's `sin_cos`.
//!
//! Accuracy (`tests/iso_road.rs`, against `f64::sin_cos`, |a| ≤ [`REDUCED_LIMIT`]): within
//! 1.11e-16 absolute of each value (half an ulp of 1; the test's bound is 1.7e-16), which is
//! what a sum of sinusoids sees. Relative to the value itself this is not an ulp bound: near a
//! multiple of π/2, where the value is close to 0 and the reduction cancels, the error is up to
//! ~1e5 ulp of the value (5.2e-26 absolute, measured last session); away from there a few ulp.
//! Every operation is IEEE double without fused multiply-adds, so a
//! given argument gives the same bits on every machine and in every build.

/// Arguments per chunk (and partial sums per accumulation): a fixed number, independent of the
/// machine's vector width, so that results do not depend on it.
pub const LANES: usize = 8;

/// Largest |argument| reduced here \[rad\]: 2¹⁹·π/2, quotients below 2²⁰ keep n·(π/2 part) exact.
pub const REDUCED_LIMIT: f64 = 823_549.659_953_294_3;

const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
// π/2 = PIO2_1 + PIO2_2 + PIO2_3 + …, each part 33 bits (fdlibm's pio2_1, pio2_2, pio2_3).
const PIO2_1: f64 = 1.570_796_326_734_125_6;
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_5e-21;
// 1.5·2⁵²: adding it rounds to an integer held in the low mantissa bits.
const ROUND: f64 = 6_755_399_441_055_744.0;

const S1: f64 = -1.666_666_666_666_663_2e-1;
const S2: f64 = 8.333_333_333_322_49e-3;
const S3: f64 = -1.984_126_982_985_795e-4;
const S4: f64 = 2.755_731_370_707_006_8e-6;
const S5: f64 = -2.505_076_025_340_686_3e-8;
const S6: f64 = 1.589_690_995_211_55e-10;
const C1: f64 = 4.166_666_666_666_66e-2;
const C2: f64 = -1.388_888_888_887_411e-3;
const C3: f64 = 2.480_158_728_947_673e-5;
const C4: f64 = -2.755_731_435_139_066_3e-7;
const C5: f64 = 2.087_572_321_298_175e-9;
const C6: f64 = -1.135_964_755_778_819_5e-11;

/// sin and cos of `a`, |a| ≤ [`REDUCED_LIMIT`] (larger or non-finite: garbage, check first).
#[inline(always)]
fn sin_cos_reduced(a: f64) -> (f64, f64) {
    let shifted = a * TWO_OVER_PI + ROUND;
    let n = shifted - ROUND;
    let quadrant = shifted.to_bits();
    let r = ((a - n * PIO2_1) - n * PIO2_2) - n * PIO2_3;
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c =
        w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    // Quadrant q: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s).
    let swap = quadrant & 1 != 0;
    let (sv, cv) = if swap { (c, s) } else { (s, c) };
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(sv.to_bits() ^ sin_sign),
        f64::from_bits(cv.to_bits() ^ cos_sign),
    )
}

/// Σ aᵢ·cos(ωᵢt + φᵢ) and −Σ aᵢωᵢ·sin(ωᵢt + φᵢ) over the components (`amplitude`, `omega`,
/// `phase`, of one length; panics otherwise): x and ẋ of a sum of sinusoids at `t`.
///
/// The terms are summed in [`LANES`] partial sums (term i into sum i mod [`LANES`]), then the
/// partial sums in order. Built for AVX2 where the processor has it (runtime dispatch, as
/// [`crate::batch::LaneKernel`]), the portable (SSE2) build elsewhere: the same operations in
/// the same order, so the same bits ([`sinusoid_sum_portable`]; `tests/iso_road.rs`).
#[inline]
pub fn sinusoid_sum(amplitude: &[f64], omega: &[f64], phase: &[f64], t: f64) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor reported AVX2, the one requirement of calling a function built
        // with `target_feature(enable = "avx2")`.
        return unsafe { sum_avx2(amplitude, omega, phase, t) };
    }
    sum(amplitude, omega, phase, t)
}

/// [`sinusoid_sum`] in the portable build, whatever the processor (for tests and benches).
pub fn sinusoid_sum_portable(
    amplitude: &[f64],
    omega: &[f64],
    phase: &[f64],
    t: f64,
) -> (f64, f64) {
    sum(amplitude, omega, phase, t)
}

/// The sum compiled for AVX2 (the same source as the portable one).
///
/// # Safety
/// The processor must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sum_avx2(amplitude: &[f64], omega: &[f64], phase: &[f64], t: f64) -> (f64, f64) {
    sum(amplitude, omega, phase, t)
}

#[inline(always)]
fn sum(amplitude: &[f64], omega: &[f64], phase: &[f64], t: f64) -> (f64, f64) {
    let n = amplitude.len();
    assert!(omega.len() == n && phase.len() == n);
    let mut xs = [0.0; LANES];
    let mut vs = [0.0; LANES];
    let full = n - n % LANES;
    for start in (0..full).step_by(LANES) {
        let a: &[f64; LANES] = amplitude[start..start + LANES].try_into().unwrap();
        let w: &[f64; LANES] = omega[start..start + LANES].try_into().unwrap();
        let p: &[f64; LANES] = phase[start..start + LANES].try_into().unwrap();
        let mut arg = [0.0; LANES];
        let mut inside = true;
        for j in 0..LANES {
            arg[j] = w[j] * t + p[j];
            inside &= arg[j].abs() <= REDUCED_LIMIT;
        }
        let (mut sin, mut cos) = ([0.0; LANES], [0.0; LANES]);
        if inside {
            for j in 0..LANES {
                (sin[j], cos[j]) = sin_cos_reduced(arg[j]);
            }
        } else {
            for j in 0..LANES {
                (sin[j], cos[j]) = arg[j].sin_cos();
            }
        }
        for j in 0..LANES {
            xs[j] += a[j] * cos[j];
            vs[j] -= a[j] * w[j] * sin[j];
        }
    }
    for (j, i) in (full..n).enumerate() {
        let arg = omega[i] * t + phase[i];
        let (s, c) = if arg.abs() <= REDUCED_LIMIT {
            sin_cos_reduced(arg)
        } else {
            arg.sin_cos()
        };
        xs[j] += amplitude[i] * c;
        vs[j] -= amplitude[i] * omega[i] * s;
    }
    let (mut x, mut v) = (0.0, 0.0);
    for j in 0..LANES {
        x += xs[j];
        v += vs[j];
    }
    (x, v)
}

/// sin and cos of `a` by this module's reduction and kernels (the standard library's beyond
/// [`REDUCED_LIMIT`] or for a non-finite `a`): what [`sinusoid_sum`] uses for each term.
pub fn sin_cos(a: f64) -> (f64, f64) {
    if a.abs() <= REDUCED_LIMIT {
        sin_cos_reduced(a)
    } else {
        a.sin_cos()
    }
}
