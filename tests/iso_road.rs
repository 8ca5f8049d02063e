//! The ISO 8608 road's vectorised evaluation (`suspension::trig`) against the direct sum with
//! the standard library's `sin_cos`, term by term and summed.

use suspension::road::{IsoClass, IsoRoad, Road};
use suspension::trig::{sin_cos, sinusoid_sum, sinusoid_sum_portable, REDUCED_LIMIT};

/// A small deterministic sequence in [0, 1) (a reference that shares nothing with the road's).
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// Each sin and cos within 1.7e-16 (absolute: what a sum sees) of the standard library's over
/// the reduced range: small and large arguments, both signs, and arguments next to multiples of
/// π/2 (where the reduction cancels). Measured: 1.11e-16 (half an ulp of 1).
#[test]
fn sin_cos_matches_the_standard_library() {
    let mut state = 1u64;
    let mut worst = 0.0f64;
    let mut check = |a: f64| {
        let (s, c) = sin_cos(a);
        let (s0, c0) = a.sin_cos();
        worst = worst.max((s - s0).abs()).max((c - c0).abs());
    };
    for _ in 0..200_000 {
        let u = lcg(&mut state);
        let sign = if lcg(&mut state) < 0.5 { -1.0 } else { 1.0 };
        // Log-uniform over 1e-6 … REDUCED_LIMIT.
        let a = sign * 1e-6 * (REDUCED_LIMIT / 1e-6).powf(u);
        check(a);
        // Next to k·π/2.
        let k = (a * std::f64::consts::FRAC_2_PI).round();
        let near = k * std::f64::consts::FRAC_PI_2;
        for d in [-2.0, -1.0, 0.0, 1.0, 2.0] {
            let b = near + d * f64::EPSILON * near.abs().max(1.0);
            if b.abs() <= REDUCED_LIMIT {
                check(b);
            }
        }
    }
    for a in [
        0.0,
        -0.0,
        REDUCED_LIMIT,
        -REDUCED_LIMIT,
        1.0,
        0.5,
        0.785,
        2.356,
    ] {
        check(a);
    }
    eprintln!("max |sin_cos − std| = {worst:e}");
    assert!(worst <= 1.7e-16, "{worst:e}");
    // Beyond the reduced range and for non-finite arguments: the standard library's, bit for bit.
    for a in [
        REDUCED_LIMIT * 1.0001,
        -1e7,
        3.5e9,
        1e300,
        f64::INFINITY,
        f64::NAN,
    ] {
        let (s, c) = sin_cos(a);
        let (s0, c0) = a.sin_cos();
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (s0.to_bits(), c0.to_bits()),
            "{a}"
        );
    }
}

/// x and ẋ of an ISO road against the direct sum over its components with `f64::sin_cos`,
/// relative to Σ|aᵢ| and Σ|aᵢωᵢ| (the sums' scales): measured 1.8e-16 (x) and 8.5e-17 (ẋ)
/// over 0–200 s and at long times where the reduction falls back (the direct sum's own rounding
/// is of that order: 2,000 terms summed in another order), bounds 2.7e-16 and 1.3e-16. x() and
/// x_dot() are x_and_x_dot()'s, bit for bit; the AVX2 build gives the portable build's bits.
#[test]
fn iso_road_matches_the_direct_sum() {
    let (mut worst_x, mut worst_v) = (0.0f64, 0.0f64);
    for (class, speed, seed) in [
        (IsoClass::C, 20.0, 1),
        (IsoClass::H, 120.0, 9),
        (IsoClass::A, 2.0, 4),
    ] {
        let road = IsoRoad::new(class, speed, seed).unwrap();
        let comps: Vec<_> = road.components().collect();
        assert_eq!(comps.len(), IsoRoad::COMPONENTS);
        let scale: f64 = comps.iter().map(|c| c.0.abs()).sum();
        let scale_v: f64 = comps.iter().map(|c| (c.0 * c.1).abs()).sum();
        let mut state = seed;
        let times = (0..400)
            .map(|k| k as f64 * 0.5 + 1e-3 * lcg(&mut state))
            .chain([0.0, -3.25, 5e3, 1e4, 1e5, 3.3e5]);
        for t in times {
            let (mut x0, mut v0) = (0.0, 0.0);
            for (a, w, p) in &comps {
                let (s, c) = (w * t + p).sin_cos();
                x0 += a * c;
                v0 -= a * w * s;
            }
            let (x, v) = road.x_and_x_dot(t);
            worst_x = worst_x.max((x - x0).abs() / scale);
            worst_v = worst_v.max((v - v0).abs() / scale_v);
            assert_eq!(road.x(t).to_bits(), x.to_bits());
            assert_eq!(road.x_dot(t).to_bits(), v.to_bits());
            let (a, w, p): (Vec<f64>, Vec<f64>, Vec<f64>) = (
                comps.iter().map(|c| c.0).collect(),
                comps.iter().map(|c| c.1).collect(),
                comps.iter().map(|c| c.2).collect(),
            );
            let (xd, vd) = sinusoid_sum(&a, &w, &p, t);
            let (xp, vp) = sinusoid_sum_portable(&a, &w, &p, t);
            assert_eq!((xd.to_bits(), vd.to_bits()), (x.to_bits(), v.to_bits()));
            assert_eq!(
                (xp.to_bits(), vp.to_bits()),
                (x.to_bits(), v.to_bits()),
                "portable at {t}"
            );
            // A length that is not a multiple of the chunk: the tail goes through the same terms.
            let (xt, vt) = sinusoid_sum(&a[..1995], &w[..1995], &p[..1995], t);
            let (mut x1, mut v1) = (0.0, 0.0);
            for (a, w, p) in &comps[..1995] {
                let (s, c) = (w * t + p).sin_cos();
                x1 += a * c;
                v1 -= a * w * s;
            }
            assert!((xt - x1).abs() <= 2.7e-16 * scale && (vt - v1).abs() <= 1.3e-16 * scale_v);
        }
    }
    eprintln!("x: {worst_x:e} of Σ|a|, ẋ: {worst_v:e} of Σ|aω|");
    assert!(worst_x <= 2.7e-16, "x {worst_x:e}");
    assert!(worst_v <= 1.3e-16, "ẋ {worst_v:e}");
}

/// The library's ISO road owns its domain: a speed outside 1e-3 … 200 m/s or a band outside
/// 1e-6 ≤ lo < hi ≤ 1e3 cycles/m is refused naming what is wrong, before any sinusoid is
/// drawn (a NaN speed used to give a road of NaN that failed only when a solver read it).
#[test]
fn speeds_and_bands_outside_the_domain_are_refused() {
    for speed in [f64::NAN, f64::INFINITY, -1.0, 0.0, 1e-4, 200.5, 1e308] {
        let e = IsoRoad::new(IsoClass::C, speed, 1).unwrap_err().to_string();
        assert!(e.contains("speed"), "{speed}: {e}");
    }
    for speed in [1e-3, 200.0] {
        let road = IsoRoad::new(IsoClass::H, speed, 7).unwrap();
        assert!(road.x(3.0).is_finite() && road.x_dot(3.0).is_finite());
    }
    let bands = [
        (f64::NAN, 2.83),
        (0.011, f64::NAN),
        (0.0, 2.83),
        (-0.011, 2.83),
        (1e-7, 2.83),
        (2.83, 0.011),
        (0.5, 0.5),
        (0.011, 1e3 * 1.001),
        (0.011, f64::INFINITY),
    ];
    for band in bands {
        let e = IsoRoad::with_band(IsoClass::C, 20.0, 1, band)
            .unwrap_err()
            .to_string();
        assert!(e.contains("band"), "{band:?}: {e}");
    }
    // The edges of the band's domain give finite roads (class H, the largest amplitudes).
    let wide = IsoRoad::with_band(IsoClass::H, 200.0, 3, (1e-6, 1e3)).unwrap();
    assert!(wide.x(0.25).is_finite() && wide.x_dot(0.25).is_finite());
}
