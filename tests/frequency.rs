//! Steady-state sine runs of the exact solver against the analytic frequency response, and the
//! closed-form limits of that response.

use std::f64::consts::PI;
use suspension::frequency::{eigenvalues, frequency_response};
use suspension::road::Sine;
use suspension::{
    simulate, ChangingStiffnessModel, DamperControl, PassiveModel, RunOptions, SolverKind,
    OUTPUT_NAMES,
};

/// Least-squares fit of a·sin(ωt) + b·cos(ωt) to samples.
fn fit(t: &[f64], v: &[f64], w: f64) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut vs, mut vc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (ti, vi) in t.iter().zip(v) {
        let (s, c) = (w * ti).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        vs += vi * s;
        vc += vi * c;
    }
    let det = ss * cc - sc * sc;
    ((vs * cc - vc * sc) / det, (vc * ss - vs * sc) / det)
}

#[test]
fn steady_sine_matches_analytic_gain_and_phase_of_every_output() {
    let model = ChangingStiffnessModel::default();
    let c1 = model.params.c1;
    for f in [0.5, 1.0, 2.0, 5.0, 10.0] {
        let road = Sine {
            amplitude: 0.01,
            frequency: f,
        };
        // dt = 0.1 ms: the first-order hold's error on a sine is ~(ωdt)²/12 ≤ 3.3e-6 relative.
        let opts = RunOptions {
            t_end: 12.0,
            dt: 1e-4,
            solver: SolverKind::Exact,
        };
        let traj = simulate(
            &model.with_damper(c1),
            &road,
            &opts,
            DamperControl::Fixed,
            None,
        )
        .unwrap();
        let h = frequency_response(&model.with_damper(c1), f).unwrap();
        let from = traj.time.iter().position(|t| *t >= 8.0).unwrap();
        let w = 2.0 * PI * f;
        for name in OUTPUT_NAMES {
            let v = traj.series(name);
            let (a, b) = fit(&traj.time[from..], &v[from..], w);
            // x = A sin ωt ⇒ output = A|H| sin(ωt + φ) = A(Re H sin ωt + Im H cos ωt).
            let g = h.gain(name);
            let want = (0.01 * g.re, 0.01 * g.im);
            let scale = 0.01 * g.norm();
            let err = ((a - want.0).powi(2) + (b - want.1).powi(2)).sqrt();
            // tire_force = k3(y − x) + …: at 10 Hz y and x are each ~24× their difference, so
            // the hold's relative error on y is amplified by that cancellation.
            let tol = if name == "tire_force" { 2e-4 } else { 1e-5 };
            assert!(
                err < tol * scale + 1e-12,
                "{name} at {f} Hz: fitted ({a:e}, {b:e}), analytic ({:e}, {:e})",
                want.0,
                want.1
            );
        }
    }
}

#[test]
fn transmissibility_matches_published_recomputation() {
    // Independently recomputed values (shared/FIELD-NOTES.md), 2 openings.
    let model = ChangingStiffnessModel::default();
    for (f, want) in [
        (0.5, 1.154),
        (1.0, 1.238),
        (2.0, 1.100),
        (5.0, 0.257),
        (10.0, 0.069),
    ] {
        let got = frequency_response(&model.with_damper(2239.2128), f)
            .unwrap()
            .magnitude("z");
        assert!((got - want).abs() < 6e-4, "{f} Hz: {got} vs {want}");
    }
}

#[test]
fn static_gain_is_one() {
    let cs = ChangingStiffnessModel::default();
    let passive = PassiveModel::default();
    for name in ["z", "y", "z1"] {
        let g = frequency_response(&cs.with_damper(2239.2128), 1e-7)
            .unwrap()
            .gain(name);
        assert!((g.norm() - 1.0).abs() < 1e-9, "cs {name}: {g}");
    }
    for name in ["z", "y"] {
        let g = frequency_response(&passive.with_damper(1697.0), 1e-7)
            .unwrap()
            .gain(name);
        assert!((g.norm() - 1.0).abs() < 1e-9, "passive {name}: {g}");
    }
    // Travel and forces vanish at DC (the whole car rides up with the road).
    let t = frequency_response(&cs.with_damper(2239.2128), 1e-7)
        .unwrap()
        .magnitude("travel");
    assert!(t < 1e-9);
}

#[test]
fn passive_body_mode_is_gillespies_ride_frequency() {
    // Undamped passive car: the body mode is close to √(K_ride/m1)/2π, K_ride = ks·k5/(ks+k5)
    // (Gillespie); the unsprung mass shifts it by a fraction of a percent.
    let mut p = PassiveModel::default();
    p.params.c4 = 0.0;
    let eig = eigenvalues(&p.with_damper(0.0)).expect("eigenvalues");
    let body = eig
        .iter()
        .map(|l| l.im.abs() / (2.0 * PI))
        .filter(|f| *f > 0.0)
        .fold(f64::INFINITY, f64::min);
    let ride = p.ride_frequency_hz();
    assert!(
        (body - ride).abs() / ride < 0.01,
        "body {body} Hz vs ride {ride} Hz"
    );
    // And the exact solver rings at the body mode: count zero crossings over 20 s.
    let opts = RunOptions {
        t_end: 20.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let mut m = p;
    m.params.c_tire = 0.0;
    let traj = simulate(
        &m.with_damper(0.0),
        &suspension::road::Step::default(),
        &opts,
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    // z oscillates about the step height; the wheel hop is filtered by the body.
    let z: Vec<f64> = traj.series("z").iter().map(|v| v - 0.01).collect();
    let crossings: Vec<f64> = (1..z.len())
        .filter(|k| z[k - 1] < 0.0 && z[*k] >= 0.0)
        .map(|k| traj.time[k])
        .collect();
    let period = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
    assert!(
        (1.0 / period - body).abs() / body < 2e-3,
        "measured {} Hz vs {body}",
        1.0 / period
    );
}

#[test]
fn cubic_hold_matches_analytic_response_at_1_ms() {
    let model = ChangingStiffnessModel::default();
    let c1 = model.params.c1;
    for f in [1.0, 5.0, 10.0] {
        let road = Sine {
            amplitude: 0.01,
            frequency: f,
        };
        let opts = RunOptions {
            t_end: 12.0,
            dt: 1e-3,
            solver: SolverKind::ExactCubic,
        };
        let traj = simulate(
            &model.with_damper(c1),
            &road,
            &opts,
            DamperControl::Fixed,
            None,
        )
        .unwrap();
        let g = frequency_response(&model.with_damper(c1), f)
            .unwrap()
            .gain("z");
        let from = traj.time.iter().position(|t| *t >= 8.0).unwrap();
        let (a, b) = fit(&traj.time[from..], &traj.series("z")[from..], 2.0 * PI * f);
        let err = ((a - 0.01 * g.re).powi(2) + (b - 0.01 * g.im).powi(2)).sqrt();
        // O(dt⁴): (ωdt)⁴/720 ≈ 2e-8 relative at 10 Hz.
        assert!(err < 1e-7 * 0.01 * g.norm(), "{f} Hz: error {err:e}");
    }
}

/// The frequency's domain: NaN, ±∞, negative and beyond 10⁴ Hz are refused with an error naming
/// `frequency` (they used to give NaN gains, or a panic where jωI − A is singular); 0 (the
/// static gain) and 10⁴ Hz are accepted and finite.
#[test]
fn absurd_frequencies_are_refused() {
    let model = suspension::ChangingStiffnessModel::default();
    for f in [
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
        -1.0,
        1e4 * (1.0 + 1e-15),
        1e308,
    ] {
        match frequency_response(&model, f) {
            Err(suspension::SolverError::Param(suspension::ParamError::Invalid {
                field, ..
            })) => {
                assert_eq!(field, "frequency", "{f}")
            }
            other => panic!("{f}: {other:?}"),
        }
    }
    for f in [0.0, 1e4] {
        let h = frequency_response(&model, f).unwrap();
        assert!(
            h.gains.iter().all(|g| g.re.is_finite() && g.im.is_finite()),
            "{f}"
        );
    }
    // The static gain of z to the road is 1 (the car follows a constant road height).
    let z0 = frequency_response(&model, 0.0).unwrap().magnitude("z");
    assert!((z0 - 1.0).abs() < 1e-12, "{z0}");
}

/// The eigenvalues own their input domain: a model with a NaN, infinite or out-of-range
/// parameter is refused at once (nalgebra's unbounded iteration spins forever on a NaN
/// entry, measured), a matrix it cannot take gives no eigenvalues and RK4's radius NaN, and
/// the domain's corners (masses 1e-3 kg, rates 1e8 N/m, damping 0 and 1e6 N·s/m) converge.
#[test]
fn eigenvalues_refuse_bad_models_and_never_hang() {
    use suspension::solver::rk4_spectral_radius;
    use suspension::state_space::eigenvalues_of;
    use suspension::{ChangingStiffnessParams, SolverError};
    let base = ChangingStiffnessParams::default();
    for bad in [
        ChangingStiffnessParams {
            m2: f64::NAN,
            ..base
        },
        ChangingStiffnessParams { k2: 1e300, ..base },
        ChangingStiffnessParams {
            m1: f64::INFINITY,
            ..base
        },
        ChangingStiffnessParams { k1: -1.0, ..base },
    ] {
        let r = eigenvalues(&ChangingStiffnessModel::new(bad));
        assert!(matches!(r, Err(SolverError::Param(_))), "{bad:?}: {r:?}");
    }
    let mut nan = nalgebra::SMatrix::<f64, 6, 6>::identity();
    nan[(2, 3)] = f64::NAN;
    assert!(eigenvalues_of(&nan).is_none());
    assert!(rk4_spectral_radius(&nan, 1e-3).is_nan());
    for (m, k, c) in [
        (1e-3, 1e8, 0.0),
        (1e-3, 1e8, 1e6),
        (1e5, 0.0, 1e6),
        (1e-3, 1.0, 0.0),
    ] {
        let p = ChangingStiffnessParams {
            m1: m,
            m2: m,
            m3: m,
            k1: k,
            k2: k,
            k3: k,
            c1: c,
            c2: c,
        };
        let ev = eigenvalues(&ChangingStiffnessModel::new(p)).expect("a model in the domain");
        assert_eq!(ev.len(), 6);
        assert!(
            ev.iter().all(|l| l.re.is_finite() && l.im.is_finite()),
            "{p:?}"
        );
    }
}
