//! Road profiles and ride metrics against closed forms and the standards' own numbers.

use std::f64::consts::PI;
use suspension::metrics::{overshoot_percent, rms, settling_time, vdv};
use suspension::road::{Bump, Chirp, IsoClass, IsoRoad, Road, SampledRoad, Sine, Step};
use suspension::weighting::{wk_filter, wk_gain};

#[test]
fn wk_gain_matches_iso_2631_table() {
    // ISO 2631-1 Table 3 weighting factors (×1000) for Wk.
    for (f, want) in [
        (0.5, 0.418),
        (1.0, 0.482),
        (2.0, 0.531),
        (4.0, 0.967),
        (5.0, 1.039),
        (8.0, 1.036),
        (16.0, 0.768),
    ] {
        let g = wk_gain(f);
        assert!((g - want).abs() / want < 3e-3, "{f} Hz: {g} vs {want}");
    }
}

#[test]
fn wk_filter_in_time_scales_a_sine_by_the_gain() {
    let dt = 1e-3;
    for f in [1.0, 5.0, 16.0] {
        let n = 40_000;
        let s: Vec<f64> = (0..n)
            .map(|k| (2.0 * PI * f * k as f64 * dt).sin())
            .collect();
        let out = wk_filter(&s, dt).unwrap();
        // Skip the start-up transient (the 0.4 Hz high-pass settles in a few seconds).
        let ratio = rms(&out[20_000..]) / rms(&s[20_000..]);
        let g = wk_gain(f);
        assert!((ratio - g).abs() / g < 2e-3, "{f} Hz: {ratio} vs {g}");
    }
}

#[test]
fn overshoot_and_settling_of_a_known_second_order_response() {
    // Unit step of ωn = 2π, ζ = 0.5: overshoot e^{-πζ/√(1-ζ²)} = 16.303 %; the 2 % envelope
    // e^{-ζωn t}/√(1-ζ²) = 0.02 bounds the settling time from above.
    let (wn, zeta) = (2.0 * PI, 0.5_f64);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let t: Vec<f64> = (0..20_000).map(|k| k as f64 * 1e-4).collect();
    let v: Vec<f64> = t
        .iter()
        .map(|t| {
            1.0 - (-zeta * wn * t).exp()
                * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
        })
        .collect();
    let os = overshoot_percent(&v, 1.0);
    let want = 100.0 * (-PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    assert!((os - want).abs() < 1e-3, "{os} vs {want}");
    let ts = settling_time(&t, &v, 1.0, 0.02).unwrap();
    let bound = -(0.02 * (1.0 - zeta * zeta).sqrt()).ln() / (zeta * wn);
    assert!(ts <= bound && ts > 0.7 * bound, "{ts} vs bound {bound}");
    assert_eq!(settling_time(&t, &vec![0.0; t.len()], 1.0, 0.02), None);
}

#[test]
fn vdv_of_a_sine() {
    // ∫ sin⁴ over whole periods = 3T/8.
    let dt = 1e-4;
    let n = 100_000;
    let a: Vec<f64> = (0..n).map(|k| (2.0 * PI * k as f64 * dt).sin()).collect();
    let want = (3.0 * (n as f64 * dt) / 8.0).powf(0.25);
    assert!((vdv(&a, dt).unwrap() - want).abs() < 1e-6);
}

#[test]
fn iso_road_variance_is_the_standards_integral() {
    for class in [IsoClass::A, IsoClass::C, IsoClass::E] {
        let road = IsoRoad::new(class, 20.0, 7).unwrap();
        // The synthesis puts exactly ∫Gd dn of each sub-band into its component.
        let (lo, hi) = road.band;
        let integral = class.gd_n0() * 0.01 * (1.0 / lo - 1.0 / hi);
        assert!((road.expected_variance() - integral).abs() < 1e-15);
        // Sampled over a long distance, the RMS approaches it (random phases: a few %).
        let dt = 2e-3;
        let xs: Vec<f64> = (0..100_000).map(|k| road.x(k as f64 * dt)).collect();
        let r = rms(&xs);
        let want = integral.sqrt();
        assert!(
            (r - want).abs() / want < 0.05,
            "{class:?}: rms {r} vs {want}"
        );
    }
    // Classes step by a factor 4 in Gd, 2 in RMS.
    assert_eq!(IsoClass::D.gd_n0() / IsoClass::C.gd_n0(), 4.0);
    assert_eq!(IsoClass::A.gd_n0(), 16e-6);
    assert_eq!(IsoClass::H.gd_n0(), 262144e-6);
}

#[test]
fn iso_road_velocity_is_the_derivative_of_its_displacement() {
    let road = IsoRoad::new(IsoClass::C, 15.0, 3).unwrap();
    for t in [0.1, 1.3, 7.7] {
        let h = 1e-6;
        let fd = (road.x(t + h) - road.x(t - h)) / (2.0 * h);
        assert!((fd - road.x_dot(t)).abs() < 1e-5 * road.x_dot(t).abs().max(1e-3));
    }
    // Same seed, same road; another seed, another road.
    assert_eq!(
        IsoRoad::new(IsoClass::C, 15.0, 3).unwrap().x(2.0),
        road.x(2.0)
    );
    assert_ne!(
        IsoRoad::new(IsoClass::C, 15.0, 4).unwrap().x(2.0),
        road.x(2.0)
    );
}

#[test]
fn profiles_give_their_closed_forms() {
    let s = Step::default();
    assert_eq!((s.x_left(0.0), s.x(0.0), s.x(1.0)), (0.0, 0.01, 0.01));
    let sine = Sine {
        amplitude: 0.01,
        frequency: 2.0,
    };
    assert!((sine.x(0.125) - 0.01).abs() < 1e-15);
    assert!((sine.x_dot(0.0) - 0.01 * 4.0 * PI).abs() < 1e-15);
    let b = Bump {
        height: 0.05,
        length: 1.0,
        speed: 10.0,
        start: 0.0,
    };
    assert!((b.x(0.05) - 0.05).abs() < 1e-15);
    assert_eq!((b.x(0.2), b.x_dot(0.2)), (0.0, 0.0));
    let c = Chirp {
        amplitude: 0.01,
        f0: 1.0,
        f1: 3.0,
        duration: 2.0,
    };
    let h = 1e-7;
    let fd = (c.x(1.0 + h) - c.x(1.0 - h)) / (2.0 * h);
    assert!((fd - c.x_dot(1.0)).abs() < 1e-6);
    let r = SampledRoad::new(vec![0.0, 1.0, 3.0], vec![0.0, 0.02, 0.0], "t").unwrap();
    assert_eq!(
        (r.x(0.5), r.x_dot(0.5), r.x(2.0), r.x_dot(2.0)),
        (0.01, 0.02, 0.01, -0.01)
    );
    assert_eq!(r.breakpoints(0.0, 3.0), vec![1.0]);
    assert_eq!(r.x(10.0), 0.0);
}
