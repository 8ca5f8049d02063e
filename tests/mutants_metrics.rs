//! Ride metrics (`src/metrics.rs`), the ISO 2631-1 Wk weighting (`src/weighting.rs`) and the
//! named outputs (`src/outputs.rs`) against their definitions typed again here, written to kill
//! the mutants `cargo mutants` leaves in those files (docs/mutants-core.md).

use nalgebra::Complex;
use std::f64::consts::{PI, SQRT_2};
use suspension::metrics::{overshoot_percent, peak, ride_metrics, rms, settling_time, vdv};
use suspension::weighting::{wk_filter, wk_gain};
use suspension::{Outputs, Trajectory, OUTPUT_NAMES};

#[test]
fn rms_peak_overshoot_settling_vdv_of_small_series() {
    assert_eq!(rms(&[]), 0.0);
    assert_eq!(rms(&[3.0, -4.0]), 12.5f64.sqrt());
    assert_eq!(rms(&[2.0, 2.0, 2.0, -2.0]), 2.0);
    assert_eq!(peak(&[]), 0.0);
    assert_eq!(peak(&[0.5, -3.0, 2.0]), 3.0);
    assert_eq!(peak(&[0.25, -0.5]), 0.5);
    // Overshoot over the final value, in %, of its magnitude; 0 if never above it.
    assert_eq!(overshoot_percent(&[0.0, 1.25, 0.5, 1.0], 1.0), 25.0);
    assert_eq!(overshoot_percent(&[-3.0, -1.5, -2.0], -2.0), 25.0);
    assert_eq!(overshoot_percent(&[0.0, 0.5, 0.9], 1.0), 0.0);
    assert_eq!(overshoot_percent(&[0.0, 4.0, 2.0], 2.0), 100.0);
    // Settling: first time after the last sample outside band·|final|.
    let t = [0.0, 0.1, 0.2, 0.3, 0.4];
    assert_eq!(
        settling_time(&t, &[1.0, 1.01, 0.99, 1.0, 1.0], 1.0, 0.02),
        Some(0.0)
    );
    assert_eq!(
        settling_time(&t, &[0.0, 1.5, 1.03, 1.0, 1.01], 1.0, 0.02),
        Some(0.3)
    );
    assert_eq!(
        settling_time(&t, &[0.0, 1.5, 1.0, 1.0, 1.05], 1.0, 0.02),
        None
    );
    assert_eq!(
        settling_time(&t, &[0.0, 0.0, 0.0, -2.05, -2.0], -2.0, 0.02),
        Some(0.4)
    );
    assert_eq!(
        settling_time(&t, &[0.0, 0.0, 0.0, -2.03, -2.0], -2.0, 0.02),
        Some(0.3)
    );
    assert_eq!(
        settling_time(&t, &[0.0, 0.0, 0.0, -1.98, -2.0], -2.0, 0.02),
        Some(0.3)
    );
    assert_eq!(settling_time(&[], &[], 1.0, 0.02), None);
    // On the band's edge is inside it (0.25 and 1.25 are exact in binary).
    assert_eq!(
        settling_time(&t, &[0.0, 1.25, 1.0, 1.0, 1.0], 1.0, 0.25),
        Some(0.1)
    );
    assert_eq!(
        settling_time(&t, &[0.0, 1.25, 0.75, 1.0, 1.0], 1.0, 0.25),
        Some(0.1)
    );
    // VDV = (Σ aᵢ⁴ Δt)^¼.
    assert_eq!(vdv(&[1.0, -2.0], 0.5), Ok(8.5f64.powf(0.25)));
    assert_eq!(vdv(&[2.0; 4], 0.25), Ok(2.0));
}

#[test]
fn vdv_refuses_a_step_outside_the_domain_and_a_dose_that_is_not_finite() {
    use suspension::solver::SolverError;
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY, 1e308] {
        assert!(
            matches!(vdv(&[1.0, 2.0], dt), Err(SolverError::InvalidStep(_))),
            "dt = {dt}"
        );
    }
    // The first sample whose a⁴ makes the sum non-finite names its time k·dt.
    assert_eq!(
        vdv(&[1.0, 2.0, f64::NAN, 3.0], 0.5),
        Err(SolverError::NonFinite(1.0))
    );
    assert_eq!(vdv(&[0.0, 1e78], 0.25), Err(SolverError::NonFinite(0.25)));
    // 1e77⁴ = 1e308 is still finite: a dose, not an error.
    assert!(vdv(&[1e77], 1e-3).unwrap().is_finite());
}

/// ISO 2631-1 (1997) eq. A.1–A.4 for Wk, with p = j2πf, typed in the standard's own form.
fn iso_wk(f: f64) -> Complex<f64> {
    let p = Complex::new(0.0, 2.0 * PI * f);
    let w = |hz: f64| 2.0 * PI * hz;
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    let (q4, q5, q6) = (0.63, 0.91, 0.91);
    let one = Complex::new(1.0, 0.0);
    let hh = one / (one + SQRT_2 * w1 / p + (w1 / p).powi(2));
    let hl = one / (one + SQRT_2 * p / w2 + (p / w2).powi(2));
    let ht = (one + p / w3) / (one + p / (q4 * w4) + (p / w4).powi(2));
    let hs = (one + p / (q5 * w5) + (p / w5).powi(2)) / (one + p / (q6 * w6) + (p / w6).powi(2))
        * (w5 / w6).powi(2);
    hh * hl * ht * hs
}

#[test]
fn wk_gain_is_the_standards_formula() {
    let mut f = 0.05;
    while f < 500.0 {
        let want = iso_wk(f).norm();
        // Same transfer function in another algebraic form: measured ≤ 1.0e-15 relative.
        assert!(
            (wk_gain(f) - want).abs() < 1e-13 * want,
            "{f} Hz: {} vs {want}",
            wk_gain(f)
        );
        f *= 1.17;
    }
}

#[test]
fn wk_filter_steady_state_is_gain_and_phase_of_the_standard() {
    // A sampled sine through the exact (first-order-hold) discretisation: after the 0.4 Hz
    // high-pass has settled (e^{−1.78·10} ≈ 2e-8), every sample is |Wk|·sin(ωt + ∠Wk) up to
    // the hold's own error, ≈ (ωΔt)²/12 of the amplitude.
    let dt = 1e-4;
    let n = 120_000;
    for (f, tol) in [(0.8, 1e-7), (5.0, 3e-6), (16.0, 2e-5)] {
        let w = 2.0 * PI * f;
        let u: Vec<f64> = (0..n).map(|k| (w * k as f64 * dt).sin()).collect();
        let y = wk_filter(&u, dt).unwrap();
        assert_eq!(y.len(), n);
        let h = iso_wk(f);
        let worst = (100_000..n)
            .map(|k| (y[k] - h.norm() * (w * k as f64 * dt + h.arg()).sin()).abs())
            .fold(0.0f64, f64::max);
        // Measured: 1.4e-8 (0.8 Hz), 8.5e-7 (5 Hz), 6.5e-6 (16 Hz) of the unit amplitude.
        assert!(worst < tol, "{f} Hz: {worst:e}");
    }
    // From rest, with no feed-through (Wk → 0 at high frequency): the first sample is 0.
    let y = wk_filter(&[1.0, 1.0, 1.0], 1e-3).unwrap();
    assert_eq!(y[0], 0.0);
    assert!(y[1] != 0.0 && y[2] != y[1]);
    assert_eq!(wk_filter(&[], 1e-3).unwrap(), Vec::<f64>::new());
    assert!(wk_filter(&[1.0], 0.0).is_err());
    assert!(wk_filter(&[1.0], f64::NAN).is_err());
}

fn outputs_at(k: usize) -> Outputs {
    let x = k as f64;
    Outputs {
        z: 1.0 + x,
        z_dot: -2.0 * x,
        z_ddot: (37.0 * x * 1e-3).sin() * 3.0,
        y: 4.0 - x,
        y_dot: 5.0 * x,
        z1: 6.0 + 0.5 * x,
        z1_dot: -7.0,
        travel: 0.01 * (x - 3.0),
        damper_force: 9.0 * x,
        spring1_force: 10.0 + x,
        spring2_force: -11.0 * x,
        tire_force: 100.0 + x,
    }
}

fn trajectory(n: usize, t0: f64, dt: f64, airborne: Vec<bool>) -> Trajectory {
    Trajectory {
        time: (0..n).map(|k| t0 + k as f64 * dt).collect(),
        outputs: (0..n).map(outputs_at).collect(),
        road: vec![0.0; n],
        damper: vec![0.0; n],
        energy: vec![0.0; n],
        airborne,
    }
}

#[test]
fn ride_metrics_are_their_definitions() {
    let n = 500;
    let traj = trajectory(n, 5.0, 2e-3, vec![false; n]);
    let static_load = 1000.0;
    let m = ride_metrics(&traj, static_load).unwrap();
    // The sample step is the first interval (5.002 − 5.0, not the time itself).
    let dt = traj.time[1] - traj.time[0];
    let acc: Vec<f64> = (0..n).map(|k| outputs_at(k).z_ddot).collect();
    let wk = wk_filter(&acc, dt).unwrap();
    let rms_of = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    assert_eq!(m.wk_rms, rms_of(&wk));
    assert!(m.wk_rms > 0.1);
    let want_vdv = (wk.iter().map(|a| a.powi(4)).sum::<f64>() * dt).powf(0.25);
    assert!((m.vdv - want_vdv).abs() < 1e-15 * want_vdv);
    let travel: Vec<f64> = (0..n).map(|k| outputs_at(k).travel).collect();
    assert_eq!(m.travel_rms, rms_of(&travel));
    assert!((m.travel_peak - 0.01 * 496.0).abs() < 1e-12);
    let tire: Vec<f64> = (0..n).map(|k| outputs_at(k).tire_force).collect();
    assert_eq!(m.tire_load_ratio, rms_of(&tire) / static_load);
    assert!(!m.lift_off);
    assert_eq!(m.airborne_fraction, 0.0);
    assert_eq!(m.peak.len(), 12);
    assert_eq!(m.rms.len(), 12);
    for (i, name) in OUTPUT_NAMES.iter().enumerate() {
        let s: Vec<f64> = (0..n).map(|k| outputs_at(k).values()[i]).collect();
        let pk = s.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        assert_eq!(m.peak[*name], pk, "{name}");
        assert_eq!(m.rms[*name], rms_of(&s), "{name}");
    }
    assert_eq!(m.peak["spring2_force"], 11.0 * 499.0);
    assert_eq!(m.peak["z1_dot"], 7.0);
}

#[test]
fn ride_metrics_lift_off_and_airborne_fraction() {
    let n = 10;
    // tire_force = 100 + k: the largest is 109.
    let mut air = vec![false; n];
    let m = ride_metrics(&trajectory(n, 0.0, 1e-3, air.clone()), 109.0).unwrap();
    assert!(!m.lift_off, "equal to the static load is not lift-off");
    let m = ride_metrics(&trajectory(n, 0.0, 1e-3, air.clone()), 108.5).unwrap();
    assert!(m.lift_off, "above the static load is");
    assert_eq!(m.airborne_fraction, 0.0);
    air[2] = true;
    air[7] = true;
    air[8] = true;
    let m = ride_metrics(&trajectory(n, 0.0, 1e-3, air), 200.0).unwrap();
    assert!(m.lift_off, "flying is lift-off");
    assert_eq!(m.airborne_fraction, 0.3);
    let m = ride_metrics(&trajectory(n, 0.0, 1e-3, vec![]), 200.0).unwrap();
    assert_eq!((m.lift_off, m.airborne_fraction), (false, 0.0));
    // One sample: the filter runs at a nominal 1 s step (and the weighted signal is 0).
    let m = ride_metrics(&trajectory(1, 0.0, 1e-3, vec![true]), 200.0).unwrap();
    assert_eq!((m.wk_rms, m.vdv, m.airborne_fraction), (0.0, 0.0, 1.0));
    // A step the Wk discretisation refuses.
    assert!(ride_metrics(&trajectory(3, 0.0, 0.0, vec![]), 1.0).is_err());
}

#[test]
fn outputs_by_name_in_column_order() {
    let o = outputs_at(3);
    let want = [
        4.0,
        -6.0,
        (37.0 * 3.0 * 1e-3f64).sin() * 3.0,
        1.0,
        15.0,
        7.5,
        -7.0,
        0.0,
        27.0,
        13.0,
        -33.0,
        103.0,
    ];
    assert_eq!(o.values(), want);
    let names = [
        "z",
        "z_dot",
        "z_ddot",
        "y",
        "y_dot",
        "z1",
        "z1_dot",
        "travel",
        "damper_force",
        "spring1_force",
        "spring2_force",
        "tire_force",
    ];
    assert_eq!(OUTPUT_NAMES, names);
    for (name, v) in names.iter().zip(want) {
        assert_eq!(o.get(name), Some(v), "{name}");
    }
    assert_eq!(o.get("zz"), None);
    assert_eq!(o.get(""), None);
}
