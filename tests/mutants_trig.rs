//! `suspension::trig` in ulps of the standard library's `sin_cos` (found by cargo-mutants where
//! `tests/iso_road.rs`' absolute bound of 1.7e-16 is loose: small values, the cancellation near
//! multiples of π/2, the fallback beyond `REDUCED_LIMIT`), and `sinusoid_sum` against the
//! direct sum typed here, on every count of terms modulo `LANES`, each path of a chunk.

use suspension::trig::{sin_cos, sinusoid_sum, sinusoid_sum_portable, LANES, REDUCED_LIMIT};

/// A small deterministic sequence in [0, 1).
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// The spacing of doubles at |y| (the smallest subnormal at 0).
fn ulp(y: f64) -> f64 {
    let a = y.abs();
    f64::from_bits(a.to_bits() + 1) - a
}

/// |ours − std| in ulps of std's value.
fn ulps(ours: f64, reference: f64) -> f64 {
    (ours - reference).abs() / ulp(reference)
}

#[test]
fn sin_cos_is_within_ulps_of_the_standard_library() {
    let mut state = 7u64;
    let (mut worst, mut worst_near, mut worst_abs) = (0.0f64, 0.0f64, 0.0f64);
    let mut args = Vec::new();
    for _ in 0..100_000 {
        let u = lcg(&mut state);
        let sign = if lcg(&mut state) < 0.5 { -1.0 } else { 1.0 };
        // Log-uniform over 1e-300 … REDUCED_LIMIT: the kernels' small-argument end too.
        args.push(sign * 1e-300 * (REDUCED_LIMIT / 1e-300).powf(u));
        // Uniform over [−8, 8]: every quadrant of the first turns, values of every size.
        args.push(16.0 * lcg(&mut state) - 8.0);
    }
    for &a in &args {
        let (s, c) = sin_cos(a);
        let (s0, c0) = a.sin_cos();
        worst = worst.max(ulps(s, s0)).max(ulps(c, c0));
    }
    // Next to k·π/2, where sin or cos is small and the reduction cancels: k up to 2^19.
    for k in (1..=524_288i64)
        .step_by(97)
        .chain([1, 2, 3, 4, 524_287, 524_288])
    {
        for sign in [-1.0, 1.0] {
            let near = sign * k as f64 * std::f64::consts::FRAC_PI_2;
            for d in -3i64..=3 {
                let b = f64::from_bits((near.to_bits() as i64 + d) as u64);
                if b.abs() > REDUCED_LIMIT {
                    continue;
                }
                let (s, c) = sin_cos(b);
                let (s0, c0) = b.sin_cos();
                worst_near = worst_near.max(ulps(s, s0)).max(ulps(c, c0));
                worst_abs = worst_abs.max((s - s0).abs()).max((c - c0).abs());
            }
        }
    }
    eprintln!(
        "sin_cos: {worst} ulp in general, {worst_near} ulp ({worst_abs:e} absolute) next to k·π/2"
    );
    // Measured: 2.0 ulp in general, the module's promise (deterministic: fixed arguments and no
    // fused multiply-add, so no flake at the bound; a mutant that adds an ulp fails it).
    assert!(worst <= 2.0, "{worst} ulp");
    // Next to k·π/2 the promise does not hold in ulps of the value: measured 1.0e5 ulp of a
    // value near 0, 5.2e-26 absolute (the three-part π/2 leaves n·2⁻¹⁰⁰-sized terms): bound
    // 8e-26 absolute (1.5×).
    assert!(
        worst_abs <= 8e-26,
        "{worst_abs:e} next to k·π/2 ({worst_near} ulp)"
    );
    // Tiny arguments: sin a = a and cos a = 1 exactly (a² below half an ulp of 1).
    for a in [1e-300, -1e-300, 5e-324, 1e-10, -3e-9] {
        assert_eq!(sin_cos(a), (a, 1.0), "{a}");
    }
    // Zero (sin(−0) comes out +0 here, −0 from std: not promised, and no sum can see it).
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
    assert_eq!(sin_cos(-0.0), (0.0, 1.0));
    // The range's ends: within the bound at ±REDUCED_LIMIT (reduced here), the standard
    // library's bits beyond it and for non-finite arguments.
    for a in [REDUCED_LIMIT, -REDUCED_LIMIT] {
        let ((s, c), (s0, c0)) = (sin_cos(a), a.sin_cos());
        assert!(ulps(s, s0) <= 1.5 && ulps(c, c0) <= 1.5, "{a}");
    }
    let beyond = f64::from_bits(REDUCED_LIMIT.to_bits() + 1);
    for a in [beyond, -beyond, 1e6, -3e7, 1e300, f64::INFINITY, f64::NAN] {
        let ((s, c), (s0, c0)) = (sin_cos(a), a.sin_cos());
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (s0.to_bits(), c0.to_bits()),
            "{a}"
        );
    }
}

/// The direct sum with the standard library: Σ aᵢ·cos(ωᵢt + φᵢ), −Σ aᵢωᵢ·sin(ωᵢt + φᵢ).
fn direct(a: &[f64], w: &[f64], p: &[f64], t: f64) -> (f64, f64) {
    let (mut x, mut v) = (0.0, 0.0);
    for i in 0..a.len() {
        let (s, c) = (w[i] * t + p[i]).sin_cos();
        x += a[i] * c;
        v -= a[i] * w[i] * s;
    }
    (x, v)
}

/// The documented order with this module's `sin_cos` for each term: term i into partial sum
/// i mod LANES, then the partial sums in order (what `sinusoid_sum` promises bit for bit).
fn in_documented_order(a: &[f64], w: &[f64], p: &[f64], t: f64) -> (f64, f64) {
    let (mut xs, mut vs) = ([0.0; LANES], [0.0; LANES]);
    for i in 0..a.len() {
        let (s, c) = sin_cos(w[i] * t + p[i]);
        xs[i % LANES] += a[i] * c;
        vs[i % LANES] -= a[i] * w[i] * s;
    }
    let (mut x, mut v) = (0.0, 0.0);
    for j in 0..LANES {
        x += xs[j];
        v += vs[j];
    }
    (x, v)
}

#[test]
fn sinusoid_sums_are_the_direct_sum_for_every_count_and_path() {
    assert_eq!(LANES, 8);
    let mut state = 3u64;
    for n in [0usize, 1, 2, 7, 8, 9, 15, 16, 17, 23, 24, 41] {
        let a: Vec<f64> = (0..n).map(|_| 0.01 * (lcg(&mut state) + 0.5)).collect();
        let w: Vec<f64> = (0..n).map(|_| 1.0 + 300.0 * lcg(&mut state)).collect();
        let p: Vec<f64> = (0..n).map(|_| 6.0 * lcg(&mut state)).collect();
        let scale_x: f64 = a.iter().sum();
        let scale_v: f64 = a.iter().zip(&w).map(|(a, w)| a * w).sum();
        for t in [0.0, 0.37, 12.5, 2000.0] {
            let (x, v) = sinusoid_sum(&a, &w, &p, t);
            let (xd, vd) = direct(&a, &w, &p, t);
            // Each term within 1 ulp of its value (above), summed in another order: measured
            // 1.4e-17 of Σ|aᵢ| and 1.2e-17 of Σ|aᵢωᵢ| (n = 41); bound 2.5e-16 (the road's doc).
            assert!(
                (x - xd).abs() <= 2.5e-16 * scale_x,
                "n {n} t {t}: x {x} vs {xd}"
            );
            assert!(
                (v - vd).abs() <= 2.5e-16 * scale_v,
                "n {n} t {t}: v {v} vs {vd}"
            );
            let bits = |(x, v): (f64, f64)| (x.to_bits(), v.to_bits());
            assert_eq!(
                bits((x, v)),
                bits(in_documented_order(&a, &w, &p, t)),
                "n {n}"
            );
            assert_eq!(bits((x, v)), bits(sinusoid_sum_portable(&a, &w, &p, t)));
        }
    }
    // A chunk with one argument beyond REDUCED_LIMIT takes the standard library's sin_cos
    // for all eight; so does a tail term beyond it (the same as `sin_cos` per term).
    let a = [1.0, 0.5, 0.25, 2.0, 1.5, 0.75, 3.0, 1.25, 0.5, 0.125];
    let w = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
    for big in [2.0e6, REDUCED_LIMIT * 1.5, -1e9] {
        for at in [3usize, 9] {
            let mut p = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];
            p[at] = big;
            let t = 0.25;
            let (x, v) = sinusoid_sum(&a, &w, &p, t);
            let (xd, vd) = direct(&a, &w, &p, t);
            let scale_v: f64 = a.iter().zip(&w).map(|(a, w)| a * w).sum();
            assert!(
                (x - xd).abs() <= 2.5e-16 * 12.875,
                "{big} at {at}: {x} vs {xd}"
            );
            assert!(
                (v - vd).abs() <= 2.5e-16 * scale_v,
                "{big} at {at}: {v} vs {vd}"
            );
            // The chunk holding the big argument is the standard library's bit for bit.
            let (mut xs, mut vs) = ([0.0; LANES], [0.0; LANES]);
            for i in 0..a.len() {
                let arg = w[i] * t + p[i];
                let (s, c) = if i < LANES && at < LANES {
                    arg.sin_cos()
                } else {
                    sin_cos(arg)
                };
                xs[i % LANES] += a[i] * c;
                vs[i % LANES] -= a[i] * w[i] * s;
            }
            let (mut xe, mut ve) = (0.0, 0.0);
            for j in 0..LANES {
                xe += xs[j];
                ve += vs[j];
            }
            assert_eq!((x.to_bits(), v.to_bits()), (xe.to_bits(), ve.to_bits()));
        }
    }
    // Unequal lengths panic (the documented contract).
    let r = std::panic::catch_unwind(|| sinusoid_sum(&[1.0, 2.0], &[1.0], &[0.0, 0.0], 0.0));
    assert!(r.is_err());
    let r = std::panic::catch_unwind(|| sinusoid_sum(&[1.0], &[1.0], &[0.0, 0.0], 0.0));
    assert!(r.is_err());
}

/// The kernels' extra-precise cos (fdlibm's w = 1 − z/2 plus the rounding error of w): on a
/// grid of 200 000 points over [−π/4, π/4] (quadrant 0, no reduction) at most 5.3 % of the
/// cosines differ from the standard library's (all by at most an ulp). Measured 7094 (3.5 %);
/// with w = 1 + z/2, the same formula to rounding but without the correction's precision,
/// 27 615 (13.8 %), also within an ulp each. Bound 10 641 (1.5× the measured count).
#[test]
fn the_cosine_kernel_keeps_its_extra_precision() {
    let (mut off, mut worst) = (0usize, 0.0f64);
    for i in 0..200_000 {
        let a = -0.785 + 1.57 * (i as f64) / 200_000.0;
        let (_, c) = sin_cos(a);
        let e = ulps(c, a.cos());
        worst = worst.max(e);
        if e >= 1.0 {
            off += 1;
        }
    }
    eprintln!("{off} of 200000 cosines off the standard library's, worst {worst} ulp");
    assert!(worst <= 1.0, "{worst} ulp");
    assert!(off <= 10_641, "{off} cosines off");
}
