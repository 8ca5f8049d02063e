#![cfg(feature = "nonlinear")]
//! The nonlinear car (damper table, travel stops, stiff solver) against references that share
//! none of its code: the equations re-typed here and integrated by classic RK4 at a 1 µs step
//! (stable: RK4's limit is ≈ 1.16 ms), the exact linear solver for a linear table, and the run
//! without stops where the stops never engage.

use std::time::Instant;
use suspension::damper::{DamperLaw, DamperTable, TravelStops};
use suspension::nonlinear::{
    simulate_nonlinear, NonlinearCar, NonlinearError, State, StiffMethod, StiffSettings,
};
use suspension::road::{Road, SampledRoad, Step};
use suspension::{
    simulate, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, ParamError,
    RunOptions, Trajectory,
};

/// The issue's example table (asymmetric: compression −1900 N at −1.5 m/s, rebound 1100 N).
fn table() -> DamperTable {
    DamperTable {
        velocity: vec![-1.5, -0.3, 0.0, 0.3, 1.5],
        force: vec![-1900.0, -700.0, 0.0, 300.0, 1100.0],
    }
}

const STOPS: TravelStops = TravelStops {
    compression: 0.03,
    rebound: 0.025,
    stiffness: 2.0e5,
};

/// A piecewise-linear road with kinks: a 8 cm ramp up and down, a 5 cm dip, a small ramp,
/// at road velocities up to 1.6 m/s. Kinks on multiples of 1 µs (the reference's step).
fn kinked_road() -> SampledRoad {
    SampledRoad::new(
        vec![0.0, 0.1, 0.15, 0.25, 0.3, 1.2, 1.25, 1.4, 2.5, 2.8, 5.0],
        vec![0.0, 0.0, 0.08, 0.08, 0.0, 0.0, -0.05, 0.0, 0.0, 0.02, 0.02],
        "kinked",
    )
    .unwrap()
}

// ---- the independent reference -------------------------------------------------------------

/// Piecewise-linear table lookup with linear extrapolation, written out again.
fn table_force(v: f64) -> f64 {
    let vt = [-1.5, -0.3, 0.0, 0.3, 1.5];
    let ft = [-1900.0, -700.0, 0.0, 300.0, 1100.0];
    let mut i = 0;
    while i + 2 < vt.len() && v >= vt[i + 1] {
        i += 1;
    }
    ft[i] + (ft[i + 1] - ft[i]) / (vt[i + 1] - vt[i]) * (v - vt[i])
}

/// Stop force (tension positive) on travel d = z − y, written out again.
fn stop_force(st: &TravelStops, d: f64) -> f64 {
    if d < -st.compression {
        st.stiffness * (d + st.compression)
    } else if d > st.rebound {
        st.stiffness * (d - st.rebound)
    } else {
        0.0
    }
}

/// The paper's (1)–(3) with f(ż1 − ẏ) for c1(ż1 − ẏ) and the stop force g(z − y).
fn rhs(
    p: &ChangingStiffnessParams,
    stops: Option<&TravelStops>,
    s: &[f64; 6],
    x: f64,
    xd: f64,
) -> [f64; 6] {
    let [z, zd, z1, z1d, y, yd] = *s;
    let f = table_force(z1d - yd);
    let g = stops.map_or(0.0, |st| stop_force(st, z - y));
    let zdd = (-p.k1 * (z - y) - p.k2 * (z - z1) - g) / p.m1;
    let z1dd = (-f + p.k2 * (z - z1)) / p.m3;
    let ydd = (p.k1 * (z - y) - p.k3 * (y - x) - p.c2 * (yd - xd) + f + g) / p.m2;
    [zd, zdd, z1d, z1dd, yd, ydd]
}

/// Classic RK4 at step `h` from rest, sampled every `dt`: rows [z, ż, z1, ż1, y, ẏ]. For a
/// piecewise-linear road with kinks on multiples of `h`.
fn rk4(
    p: &ChangingStiffnessParams,
    stops: Option<&TravelStops>,
    road: &dyn Road,
    t_end: f64,
    dt: f64,
    h: f64,
) -> Vec<[f64; 6]> {
    let n = (t_end / h).round() as usize;
    let every = (dt / h).round() as usize;
    let mut s = [0.0; 6];
    let mut out = vec![s];
    let add = |a: &[f64; 6], b: &[f64; 6], c: f64| -> [f64; 6] {
        std::array::from_fn(|i| a[i] + b[i] * c)
    };
    for k in 0..n {
        let t = k as f64 * h;
        // The road is linear over every step (its kinks are on multiples of h): its slope is
        // the one at the step's middle, never a neighbour's through rounding of k·h.
        let xd = road.x_dot(t + h / 2.0);
        let f = |s: &[f64; 6], t: f64| rhs(p, stops, s, road.x(t), xd);
        let k1 = f(&s, t);
        let k2 = f(&add(&s, &k1, h / 2.0), t + h / 2.0);
        let k3 = f(&add(&s, &k2, h / 2.0), t + h / 2.0);
        let k4 = f(&add(&s, &k3, h), t + h);
        for i in 0..6 {
            s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if (k + 1) % every == 0 {
            out.push(s);
        }
    }
    out
}

/// Rows [z, ż, z1, ż1, y, ẏ] of a trajectory.
fn states(t: &Trajectory) -> Vec<[f64; 6]> {
    t.outputs
        .iter()
        .map(|o| [o.z, o.z_dot, o.z1, o.z1_dot, o.y, o.y_dot])
        .collect()
}

/// Largest error of each state over the run, relative to that state's peak |value| in `reference`.
fn relative_errors(run: &[[f64; 6]], reference: &[[f64; 6]]) -> [f64; 6] {
    assert_eq!(run.len(), reference.len());
    std::array::from_fn(|i| {
        let peak = reference.iter().map(|r| r[i].abs()).fold(0.0, f64::max);
        let err = run
            .iter()
            .zip(reference)
            .map(|(a, b)| (a[i] - b[i]).abs())
            .fold(0.0, f64::max);
        err / peak
    })
}

fn sci(e: &[f64; 6]) -> String {
    let parts: Vec<String> = e.iter().map(|v| format!("{v:.1e}")).collect();
    format!("[{}]", parts.join(" "))
}

fn worst(e: &[f64; 6]) -> f64 {
    e.iter().copied().fold(0.0, f64::max)
}

fn opts(t_end: f64) -> RunOptions {
    RunOptions {
        t_end,
        dt: 1e-3,
        ..RunOptions::default()
    }
}

// ---- (a) against the independent reference ---------------------------------------------------

#[test]
fn table_and_stops_match_an_independent_rk4_reference() {
    let p = ChangingStiffnessParams::default();
    let road = kinked_road();
    let t_end = 5.0;
    let reference = rk4(&p, Some(&STOPS), &road, t_end, 1e-3, 1e-6);
    // Converged: halving the step from 2 µs to 1 µs changes the reference by 5.9e-9 of a
    // state's peak at worst, and from 1 µs to 0.5 µs by 5.7e-10 (measured; the order is ≈ 3,
    // between RK4's 4 and the 2 the damper and stop kinks leave), so the 1 µs reference is
    // within ~1e-9 of the exact solution: far under the 1e-6 asked of the solver. Checked on
    // the 2 µs → 1 µs halving (any order ≥ 1 puts the fine run's error below the change).
    let coarse = rk4(&p, Some(&STOPS), &road, t_end, 1e-3, 2e-6);
    let halving = worst(&relative_errors(&coarse, &reference));
    assert!(halving < 1e-8, "reference not converged: {halving:e}");

    // The run exercises what it tests: the stops engage and the table's end segments are used.
    let travel = reference.iter().map(|s| s[0] - s[4]);
    let (lo, hi) = travel.fold((0.0f64, 0.0f64), |(lo, hi), d| (lo.min(d), hi.max(d)));
    assert!(
        lo < -STOPS.compression && hi > STOPS.rebound,
        "travel {lo} … {hi}"
    );
    let v = reference.iter().map(|s| s[3] - s[5]);
    let (vlo, vhi) = v.fold((0.0f64, 0.0f64), |(lo, hi), d| (lo.min(d), hi.max(d)));
    assert!(vlo < -0.3 && vhi > 0.3, "damper velocity {vlo} … {vhi}");

    let start = Instant::now();
    let run = simulate_nonlinear(
        &p,
        Some(&table()),
        Some(&STOPS),
        &road,
        &opts(t_end),
        &StiffSettings::default(),
    )
    .unwrap();
    let elapsed = start.elapsed();
    let err = relative_errors(&states(&run), &reference);
    eprintln!(
        "defaults (BDF, rtol 1e-9): 5 s in {elapsed:?}, errors / peak [z ż z1 ż1 y ẏ] = {}",
        sci(&err)
    );
    // Measured: 1.2e-7 of peak at worst (ẏ), 3e-8 for the positions.
    assert!(worst(&err) < 1e-6, "{}", sci(&err));
    assert_eq!(run.time.len(), 5001);
    assert_eq!(run.time[1234], 1234.0 * 1e-3);

    // The one-step method, at a tighter tolerance (it is less accurate per tolerance than BDF:
    // 6.8e-7 at worst at rtol 1e-9, measured), agrees too.
    let settings = StiffSettings {
        method: StiffMethod::Esdirk34,
        rtol: 1e-10,
        atol: 1e-13,
        ..StiffSettings::default()
    };
    let esdirk = simulate_nonlinear(
        &p,
        Some(&table()),
        Some(&STOPS),
        &road,
        &opts(t_end),
        &settings,
    )
    .unwrap();
    let err = relative_errors(&states(&esdirk), &reference);
    eprintln!("ESDIRK34 rtol 1e-10: errors / peak = {}", sci(&err));
    assert!(worst(&err) < 1e-6, "{}", sci(&err));

    // damper_force is the table's force at ż1 − ẏ; z_ddot includes the stop force.
    for o in run.outputs.iter().step_by(97) {
        let f = table_force(o.z1_dot - o.y_dot);
        assert!((o.damper_force - f).abs() <= 1e-9 * (1.0 + f.abs()));
        let zdd = rhs(
            &p,
            Some(&STOPS),
            &[o.z, o.z_dot, o.z1, o.z1_dot, o.y, o.y_dot],
            0.0,
            0.0,
        )[1];
        assert!(
            (o.z_ddot - zdd).abs() <= 1e-9 * (1.0 + zdd.abs()),
            "{} {}",
            o.z_ddot,
            zdd
        );
    }
}

#[test]
fn a_road_sampled_every_millisecond_restarts_accurately() {
    // A rough road from 1 kHz samples (a deterministic random walk, up to ±9 cm): a kink every
    // millisecond, so 2000 restarts in 2 s; the stops and the table's end segments engage.
    let p = ChangingStiffnessParams::default();
    let (mut x, mut seed) = (0.0f64, 12345u64);
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for i in 0..2001 {
        times.push(i as f64 * 1e-3);
        values.push(x);
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let r = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        x = 0.995 * x + 0.01 * r;
    }
    let road = SampledRoad::new(times, values, "rough").unwrap();
    let reference = rk4(&p, Some(&STOPS), &road, 2.0, 1e-3, 1e-6);
    let car = NonlinearCar::new(&p, Some(&table()), Some(&STOPS)).unwrap();
    let start = Instant::now();
    let (run, stats) = car
        .simulate(&road, &opts(2.0), &StiffSettings::default())
        .unwrap();
    let elapsed = start.elapsed();
    let err = relative_errors(&states(&run), &reference);
    eprintln!(
        "1 kHz road, 2 s: {elapsed:?}, {stats:?}, errors / peak = {}",
        sci(&err)
    );
    assert_eq!(stats.restarts, 2000);
    // Measured: 1.2e-8 of peak at worst (ż1), 68 ms.
    assert!(worst(&err) < 1e-6, "{}", sci(&err));
}

// ---- (b) a linear table is the exact linear solver -----------------------------------------------

#[test]
fn linear_table_reproduces_the_exact_linear_solver() {
    let p = ChangingStiffnessParams::default();
    let law = DamperTable {
        velocity: vec![-1.0, 1.0],
        force: vec![-p.c1, p.c1],
    };
    let settings = StiffSettings {
        rtol: 1e-11,
        atol: 1e-14,
        ..StiffSettings::default()
    };
    let roads: [(&str, Box<dyn Road>); 2] = [
        ("kinked", Box::new(kinked_road())),
        ("step 0.01 m at 0", Box::new(Step::default())),
    ];
    for (name, road) in roads {
        let o = opts(3.0);
        let exact = simulate(
            &ChangingStiffnessModel::new(p),
            road.as_ref(),
            &o,
            DamperControl::Fixed,
            None,
        )
        .unwrap();
        let run = simulate_nonlinear(&p, Some(&law), None, road.as_ref(), &o, &settings).unwrap();
        let err = relative_errors(&states(&run), &states(&exact));
        eprintln!(
            "linear table vs exact, {name}: errors / peak = {}",
            sci(&err)
        );
        // Measured: 3.0e-9 of peak at worst (ż1; the step's impulse included).
        assert!(worst(&err) < 1e-8, "{name}: {}", sci(&err));
        // The linear damper itself (no table: the parameters' c1) gives the same run.
        let lin = simulate_nonlinear(&p, None, None, road.as_ref(), &o, &settings).unwrap();
        assert!(worst(&relative_errors(&states(&lin), &states(&exact))) < 1e-8);
        // Every reported output follows the exact solver's (forces, tyre, travel).
        for (a, b) in run.outputs.iter().zip(&exact.outputs).step_by(50) {
            for (va, vb) in a.values().iter().zip(b.values()) {
                assert!(
                    (va - vb).abs() <= 1e-6 * (1.0 + vb.abs()),
                    "{name}: {a:?} {b:?}"
                );
            }
        }
    }
}

// ---- (c) the stops ----------------------------------------------------------------------------

#[test]
fn stops_act_only_beyond_the_clearances() {
    let p = ChangingStiffnessParams::default();
    let road = Step::default(); // 1 cm: travel stays within a few mm
    let wide = TravelStops {
        compression: 0.05,
        rebound: 0.05,
        stiffness: 1e6,
    };
    let o = opts(2.0);
    let s = StiffSettings::default();
    let free = simulate_nonlinear(&p, Some(&table()), None, &road, &o, &s).unwrap();
    let stopped = simulate_nonlinear(&p, Some(&table()), Some(&wide), &road, &o, &s).unwrap();
    let max_travel = free
        .series("travel")
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(max_travel < 0.05, "{max_travel}");
    // Within the clearances the stop force and its slope are exactly zero: the same run, bit
    // for bit.
    assert_eq!(free.outputs, stopped.outputs);
    assert_eq!(free.energy, stopped.energy);
}

#[test]
fn stops_limit_the_travel_on_a_large_bump() {
    let p = ChangingStiffnessParams::default();
    // A 10 cm ramp up at 1 m/s, held, and down.
    let road = SampledRoad::new(
        vec![0.0, 0.1, 0.2, 0.6, 0.7, 2.0],
        vec![0.0, 0.0, 0.1, 0.1, 0.0, 0.0],
        "bump",
    )
    .unwrap();
    let stops = TravelStops {
        compression: 0.04,
        rebound: 0.04,
        stiffness: 5e6,
    };
    let o = opts(2.0);
    let s = StiffSettings::default();
    let free = simulate_nonlinear(&p, Some(&table()), None, &road, &o, &s).unwrap();
    let stopped = simulate_nonlinear(&p, Some(&table()), Some(&stops), &road, &o, &s).unwrap();
    let range = |t: &Trajectory| {
        t.series("travel")
            .iter()
            .fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(*v), hi.max(*v)))
    };
    let (free_lo, free_hi) = range(&free);
    let (lo, hi) = range(&stopped);
    eprintln!("travel without stops {free_lo:.4} … {free_hi:.4} m, with {lo:.4} … {hi:.4} m");
    // Measured: without stops −0.076 … 0.127 m; with ±4 cm stops at 5e6 N/m −0.048 … 0.045 m.
    // Without stops the travel goes well past both clearances; with them it passes them (the
    // stops are elastic) by less than a quarter of that.
    let (pen_free_c, pen_free_r) = (-stops.compression - free_lo, free_hi - stops.rebound);
    let (pen_c, pen_r) = (-stops.compression - lo, hi - stops.rebound);
    assert!(
        pen_free_c > 0.03 && pen_free_r > 0.03,
        "{free_lo} {free_hi}"
    );
    assert!(pen_c > 0.0 && pen_c < 0.25 * pen_free_c, "{lo}");
    assert!(pen_r > 0.0 && pen_r < 0.25 * pen_free_r, "{hi}");
    // The stops' stored energy is part of the reported energy (finite, never negative).
    assert!(stopped.energy.iter().all(|e| e.is_finite() && *e >= 0.0));
}

// ---- (d) validation ----------------------------------------------------------------------------

fn field_of(e: ParamError) -> String {
    match e {
        ParamError::Invalid { field, .. } => field,
        other => panic!("not a field error: {other}"),
    }
}

#[test]
fn invalid_tables_are_refused_with_the_field_name() {
    let t = |velocity: Vec<f64>, force: Vec<f64>| DamperLaw::Table(DamperTable { velocity, force });
    let cases = [
        (t(vec![0.0, 0.0, 1.0], vec![0.0, 1.0, 2.0]), "velocity"), // not increasing
        (t(vec![0.0, -1.0], vec![0.0, 1.0]), "velocity"),          // decreasing
        (t(vec![0.0, f64::NAN], vec![0.0, 1.0]), "velocity"),      // NaN
        (t(vec![0.0, 1.0], vec![0.0, f64::INFINITY]), "force"),    // infinite
        (t(vec![0.0, 1.0, 2.0], vec![0.0, 1.0]), "force"),         // length mismatch
        (t(vec![0.0], vec![0.0]), "velocity"),                     // 1 point
        (t(vec![], vec![]), "velocity"),                           // none
        (t(vec![0.0, 1e-12], vec![0.0, 1.0]), "force"),            // slope 1e12 N·s/m
        (DamperLaw::linear(-1.0), "c1"),
        (DamperLaw::linear(f64::NAN), "c1"),
    ];
    let p = ChangingStiffnessParams::default();
    for (law, field) in cases {
        let want = format!("changing_stiffness.damper.{field}");
        let e = law.validate().unwrap_err();
        assert_eq!(field_of(e.clone()), want, "{law:?}: {e}");
        // A run refuses it too, with the same error (a linear law's c1 is the parameters').
        let (run_p, want_run) = match law.linear_coefficient() {
            Some(c1) => (
                ChangingStiffnessParams { c1, ..p },
                ParamError::Invalid {
                    field: "changing_stiffness.c1".into(),
                    reason: match &e {
                        ParamError::Invalid { reason, .. } => reason.clone(),
                        other => panic!("{other:?}"),
                    },
                },
            ),
            None => (p, e.clone()),
        };
        match simulate_nonlinear(
            &run_p,
            law.table(),
            None,
            &Step::default(),
            &opts(0.1),
            &StiffSettings::default(),
        ) {
            Err(NonlinearError::Param(e2)) => assert_eq!(e2, want_run),
            other => panic!("{law:?}: {other:?}"),
        }
    }
    // Elsewhere in a file (a full car's corner), under its own prefix.
    assert!(table().validate_as("car.front.damper.").is_ok());
    let one = t(vec![0.0], vec![0.0]);
    assert_eq!(
        field_of(one.validate_as("car.front.damper.").unwrap_err()),
        "car.front.damper.velocity"
    );
}

#[test]
fn invalid_stops_settings_and_roads_are_refused() {
    let p = ChangingStiffnessParams::default();
    for (stops, field) in [
        (
            TravelStops {
                compression: 0.0,
                ..STOPS
            },
            "compression",
        ),
        (
            TravelStops {
                rebound: f64::NAN,
                ..STOPS
            },
            "rebound",
        ),
        (
            TravelStops {
                stiffness: -1.0,
                ..STOPS
            },
            "stiffness",
        ),
    ] {
        assert_eq!(
            field_of(stops.validate().unwrap_err()),
            format!("changing_stiffness.stops.{field}")
        );
    }
    let bad_params = ChangingStiffnessParams { m3: f64::NAN, ..p };
    assert!(matches!(
        NonlinearCar::new(&bad_params, Some(&table()), None),
        Err(ParamError::Invalid { field, .. }) if field == "changing_stiffness.m3"
    ));
    for settings in [
        StiffSettings {
            rtol: f64::NAN,
            ..StiffSettings::default()
        },
        StiffSettings {
            atol: 0.0,
            ..StiffSettings::default()
        },
        StiffSettings {
            max_steps: 0,
            ..StiffSettings::default()
        },
    ] {
        let r = simulate_nonlinear(
            &p,
            Some(&table()),
            None,
            &Step::default(),
            &opts(0.1),
            &settings,
        );
        assert!(matches!(r, Err(NonlinearError::Param(_))), "{r:?}");
    }
    for o in [
        RunOptions {
            dt: f64::NAN,
            ..opts(1.0)
        },
        RunOptions {
            dt: 0.0,
            ..opts(1.0)
        },
        RunOptions {
            t_end: f64::INFINITY,
            ..opts(1.0)
        },
    ] {
        let r = simulate_nonlinear(
            &p,
            Some(&table()),
            None,
            &Step::default(),
            &o,
            &StiffSettings::default(),
        );
        assert!(r.is_err(), "{o:?}");
    }
    // A road that turns non-finite mid-run.
    struct Broken;
    impl Road for Broken {
        fn x(&self, t: f64) -> f64 {
            if t > 0.5 {
                f64::NAN
            } else {
                0.01
            }
        }
        fn x_dot(&self, _t: f64) -> f64 {
            0.0
        }
        fn describe(&self) -> String {
            "broken".into()
        }
    }
    let r = simulate_nonlinear(
        &p,
        Some(&table()),
        None,
        &Broken,
        &opts(1.0),
        &StiffSettings::default(),
    );
    assert!(r.is_err(), "{r:?}");
}

#[test]
fn the_work_is_bounded() {
    let p = ChangingStiffnessParams::default();
    let settings = StiffSettings {
        max_steps: 2000,
        ..StiffSettings::default()
    };
    let r = simulate_nonlinear(
        &p,
        Some(&table()),
        Some(&STOPS),
        &kinked_road(),
        &opts(5.0),
        &settings,
    );
    assert!(
        matches!(
            r,
            Err(NonlinearError::TooManySteps {
                max_steps: 2000,
                ..
            })
        ),
        "{r:?}"
    );
}

#[test]
fn a_gas_force_starts_from_its_static_equilibrium() {
    // f(0) = 100 N: at rest the springs hold it, and nothing moves on a flat road.
    let p = ChangingStiffnessParams::default();
    let law = DamperTable {
        velocity: vec![-1.0, 0.0, 1.0],
        force: vec![-900.0, 100.0, 1100.0],
    };
    let flat = SampledRoad::new(vec![0.0, 1.0], vec![0.0, 0.0], "flat").unwrap();
    let run = simulate_nonlinear(
        &p,
        Some(&law),
        Some(&STOPS),
        &flat,
        &opts(0.5),
        &StiffSettings::default(),
    )
    .unwrap();
    let first = run.outputs[0];
    assert!((first.damper_force - 100.0).abs() < 1e-9);
    assert!(
        first.travel < 0.0,
        "the gas force compresses the main spring"
    );
    for o in &run.outputs {
        assert!(
            (o.z - first.z).abs() < 1e-12 && o.z_dot.abs() < 1e-12,
            "{o:?}"
        );
    }
}

// ---- (e) the parameter file section -----------------------------------------------------------

#[cfg(feature = "io")]
#[test]
fn the_parameter_file_sections_parse() {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Section {
        damper: DamperLaw,
        stops: Option<TravelStops>,
    }
    #[derive(serde::Deserialize)]
    struct File {
        changing_stiffness: Section,
    }
    let text = r#"
        [changing_stiffness.damper]
        law = "table"
        velocity = [-1.5, -0.3, 0.0, 0.3, 1.5]   # ż1 − ẏ [m/s]
        force = [-1900.0, -700.0, 0.0, 300.0, 1100.0]  # damper_force [N]

        [changing_stiffness.stops]
        compression = 0.03
        rebound = 0.025
        stiffness = 2.0e5
    "#;
    let f: File = toml::from_str(text).unwrap();
    assert_eq!(f.changing_stiffness.damper, DamperLaw::Table(table()));
    assert_eq!(f.changing_stiffness.stops, Some(STOPS));
    f.changing_stiffness.damper.validate().unwrap();

    let linear: File =
        toml::from_str("[changing_stiffness.damper]\nlaw = \"linear\"\nc1 = 1500.0\n").unwrap();
    assert_eq!(linear.changing_stiffness.damper, DamperLaw::linear(1500.0));
    assert!(linear.changing_stiffness.stops.is_none());
    assert!(linear.changing_stiffness.damper.is_linear());
    assert!(!DamperLaw::Table(table()).is_linear());

    // Unknown fields and laws are refused by name.
    for bad in [
        "[changing_stiffness.damper]\nlaw = \"table\"\nvelocity = [0.0, 1.0]\nforce = [0.0, 1.0]\nc1 = 3.0\n",
        "[changing_stiffness.damper]\nlaw = \"linear\"\nc1 = 1.0\nvelocity = [0.0]\n",
        "[changing_stiffness.damper]\nlaw = \"cubic\"\n",
        "[changing_stiffness.damper]\nc1 = 1.0\n",
        "[changing_stiffness.damper]\nlaw = \"linear\"\nc1 = 1.0\n[changing_stiffness.stops]\ncompression = 0.1\nrebound = 0.1\nstiffness = 1.0\ngap = 2.0\n",
    ] {
        let e = toml::from_str::<File>(bad).err().unwrap_or_else(|| panic!("accepted {bad}"));
        eprintln!("refused: {}", e.message());
    }
    // Serialised back with the tag.
    let back = toml::to_string(&DamperLaw::Table(table())).unwrap();
    assert!(back.contains("law = \"table\""), "{back}");
}

#[test]
fn the_law_and_stops_evaluate_as_documented() {
    let law = table();
    assert_eq!(law.force(0.0), 0.0);
    assert_eq!(law.force(0.3), 300.0);
    assert!((law.force(0.15) - 150.0).abs() < 1e-12);
    assert!((law.force(-0.9) - -1300.0).abs() < 1e-9);
    // Linear beyond the ends with the end segments' slopes.
    assert!((law.force(2.5) - (1100.0 + 1.0 * 800.0 / 1.2)).abs() < 1e-9);
    assert!((law.force(-2.5) - (-1900.0 - 1.0 * 1200.0 / 1.2)).abs() < 1e-9);
    assert!((law.slope(-2.5) - 1000.0).abs() < 1e-9);
    assert!((law.slope(0.1) - 1000.0).abs() < 1e-9);
    assert!((law.slope(0.3) - 800.0 / 1.2).abs() < 1e-9); // right segment at a point
    let lin = DamperLaw::linear(2000.0);
    assert_eq!(lin.force(-0.5), -1000.0);
    assert_eq!(lin.slope(3.0), 2000.0);
    assert_eq!(DamperLaw::default().linear_coefficient(), Some(2239.2128));

    assert_eq!(STOPS.force(0.0), 0.0);
    assert_eq!(STOPS.force(-0.03), 0.0);
    assert!((STOPS.force(-0.04) - -2000.0).abs() < 1e-9); // pushes apart
    assert!((STOPS.force(0.035) - 2000.0).abs() < 1e-9); // pulls together
    assert_eq!(STOPS.slope(0.0), 0.0);
    assert_eq!(STOPS.slope(0.03), 2.0e5);
    assert!((STOPS.energy(0.035) - 0.5 * 2.0e5 * 1e-4).abs() < 1e-12);
}

/// The parameter file carries the damper law and stops; `simulate --model cs` runs them on the
/// stiff solver and writes what the library computes, bit for bit; c1 is given once.
#[test]
fn parameter_file_and_cli_run_the_table_law() {
    use suspension::road::Bump;
    use suspension::ParameterFile;
    let text = "[changing_stiffness.damper]\nlaw = \"table\"\nvelocity = [-1.5, -0.3, 0.0, 0.3, 1.5]\nforce = [-1900.0, -700.0, 0.0, 300.0, 1100.0]\n\n[changing_stiffness.stops]\ncompression = 0.03\nrebound = 0.04\nstiffness = 2e5\n";
    let file = ParameterFile::from_toml_str(text).unwrap();
    assert!(file.is_nonlinear());
    assert!(suspension::ParameterSet::from_toml_str(text).is_err());
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("p.toml");
    std::fs::write(&params, text).unwrap();
    let out = dir.path().join("run.csv");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_suspension"))
        .args(["simulate", "--params", params.to_str().unwrap()])
        .args(["--road", "bump:0.1:1:10", "--t-end", "2", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let road = Bump {
        height: 0.1,
        length: 1.0,
        speed: 10.0,
        ..Bump::default()
    };
    let traj = simulate_nonlinear(
        file.changing_stiffness(),
        file.damper_table(),
        file.stops(),
        &road,
        &RunOptions {
            t_end: 2.0,
            ..RunOptions::default()
        },
        &StiffSettings::default(),
    )
    .unwrap();
    let mut expected = Vec::new();
    traj.write_csv(&mut expected).unwrap();
    assert!(std::fs::read(&out).unwrap() == expected);
    // The stops engage on this bump (travel beyond the 3 cm clearance without them).
    assert!(traj.series("travel").iter().any(|t| *t < -0.03));

    // c1 has one home: flat and law c1 must agree; a table has none.
    let both =
        "[changing_stiffness]\nc1 = 500\n[changing_stiffness.damper]\nlaw = \"linear\"\nc1 = 600\n";
    let e = ParameterFile::from_toml_str(both).unwrap_err().to_string();
    assert!(e.contains("changing_stiffness.damper.c1"), "{e}");
    let same =
        "[changing_stiffness]\nc1 = 600\n[changing_stiffness.damper]\nlaw = \"linear\"\nc1 = 600\n";
    let f = ParameterFile::from_toml_str(same).unwrap();
    assert_eq!(f.damper(), suspension::damper::DamperLaw::linear(600.0));
    assert_eq!(f.changing_stiffness().c1, 600.0);
    assert!(!f.is_nonlinear());
    let law_only = "[changing_stiffness.damper]\nlaw = \"linear\"\nc1 = 700\n";
    let f = suspension::ParameterSet::from_toml_str(law_only).unwrap();
    assert_eq!(f.changing_stiffness.c1, 700.0);
    let table_and_c1 = format!("[changing_stiffness]\nc1 = 500\n{text}");
    let e = ParameterFile::from_toml_str(&table_and_c1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("changing_stiffness.c1"), "{e}");
}

/// `ParameterFile` holds c1 once: the law is read back as set; a linear law is the CS
/// parameters' c1 (what the linear solver API reads), a table replaces it and a linear law
/// replaces the table; a refused law or stops change nothing; a file with a table or stops
/// has no linear parameter set.
#[test]
fn parameter_file_holds_c1_once() {
    use suspension::{ParameterFile, ParameterSet};
    let mut set = ParameterSet::default();
    set.changing_stiffness.c1 = 1234.0;
    let mut f = ParameterFile::from_set(set).unwrap();
    assert_eq!(f.damper(), DamperLaw::linear(1234.0));
    assert!(!f.is_nonlinear());
    f.set_damper(DamperLaw::Table(table())).unwrap();
    assert_eq!(f.damper(), DamperLaw::Table(table()));
    assert_eq!(f.damper_table(), Some(&table()));
    assert!(f.is_nonlinear());
    assert!(f.clone().linear_set().is_err());
    f.set_damper(DamperLaw::linear(800.0)).unwrap();
    assert_eq!(f.damper(), DamperLaw::linear(800.0));
    assert_eq!(f.changing_stiffness().c1, 800.0);
    assert_eq!(f.clone().linear_set().unwrap().changing_stiffness.c1, 800.0);
    // Refused: nothing changes.
    let before = f.clone();
    let e = f.set_damper(DamperLaw::linear(f64::NAN)).unwrap_err();
    assert!(
        e.to_string().contains("changing_stiffness.damper.c1"),
        "{e}"
    );
    let bad_table = DamperLaw::Table(DamperTable {
        velocity: vec![0.0, 0.0],
        force: vec![0.0, 1.0],
    });
    assert!(f.set_damper(bad_table).is_err());
    let bad_stops = TravelStops {
        compression: -1.0,
        ..STOPS
    };
    assert!(f.set_stops(Some(bad_stops)).is_err());
    assert_eq!(f, before);
    f.set_stops(Some(STOPS)).unwrap();
    assert_eq!(f.stops(), Some(&STOPS));
    assert!(f.is_nonlinear() && f.clone().linear_set().is_err());
    f.set_stops(None).unwrap();
    assert_eq!(f, before);
    // A set that is not valid is refused at construction.
    let mut bad = ParameterSet::default();
    bad.passive.m4 = -1.0;
    assert!(ParameterFile::from_set(bad).is_err());
    assert_eq!(ParameterFile::default().damper(), DamperLaw::default());
    assert_eq!(
        *ParameterFile::default().passive(),
        ParameterSet::default().passive
    );
    assert_eq!(
        *ParameterFile::default().full_car(),
        ParameterSet::default().full_car
    );
}

/// The nonlinear API's domain: absurd spans, times, states, tolerances, step limits and road
/// values are refused before any integrator step with one error naming what is wrong (the
/// variants below are returned before the integrator is built), and a run whose work cannot be
/// known beforehand (a 10⁷ s run at dt = 10 s) stops at its step limit. The car is `&self`
/// throughout and is compared whole afterwards: a refused call changes nothing.
#[test]
fn the_nonlinear_api_refuses_absurd_inputs_before_work() {
    let p = ChangingStiffnessParams::default();
    let car = NonlinearCar::new(&p, Some(&table()), Some(&STOPS)).unwrap();
    let before = car.clone();
    let q = car.shifted_state(&[0.0; 6], 0.0);
    let s = StiffSettings::default();
    let road = Step::default();
    let invalid_step = |r: Result<(State, usize), NonlinearError>| {
        matches!(
            r,
            Err(NonlinearError::Solver(
                suspension::SolverError::InvalidStep(_)
            ))
        )
    };
    // Spans: 1e300, 1e7 s, longer than a 10 s step, empty, backwards.
    for (ta, tb) in [
        (0.0, 1e300),
        (0.0, 1e7),
        (0.0, 10.5),
        (1.0, 1.0),
        (1.0, 0.5),
    ] {
        let r = car.advance(&q, &road, ta, tb, &s);
        let refused = invalid_step(r.clone())
            || matches!(&r, Err(NonlinearError::Param(ParamError::Invalid { field, .. })) if field == "tb");
        assert!(refused, "[{ta}, {tb}]: {r:?}");
    }
    // Times outside ±1e9 s, non-finite: named.
    for (ta, tb, field) in [
        (f64::NAN, 1.0, "ta"),
        (-f64::INFINITY, 1.0, "ta"),
        (2e9, 2e9 + 1.0, "ta"),
        (0.0, f64::NAN, "tb"),
    ] {
        match car.advance(&q, &road, ta, tb, &s) {
            Err(NonlinearError::Param(e)) => assert_eq!(field_of(e), field),
            other => panic!("[{ta}, {tb}]: {other:?}"),
        }
    }
    // A state that is not finite or beyond 10⁷.
    for bad in [f64::NAN, f64::INFINITY, 1e308] {
        let mut qb = q;
        qb[2] = bad;
        let r = car.advance(&qb, &road, 0.0, 0.1, &s);
        assert!(
            matches!(
                r,
                Err(NonlinearError::Solver(suspension::SolverError::NonFinite(
                    _
                )))
            ),
            "{bad}: {r:?}"
        );
    }
    // Tolerances tighter than f64 or too loose to mean anything, step limits 0 and beyond 10⁷.
    for (settings, field) in [
        (StiffSettings { rtol: 1e-16, ..s }, "rtol"),
        (StiffSettings { rtol: 1e-300, ..s }, "rtol"),
        (StiffSettings { rtol: 0.5, ..s }, "rtol"),
        (
            StiffSettings {
                rtol: f64::INFINITY,
                ..s
            },
            "rtol",
        ),
        (StiffSettings { atol: 1e-300, ..s }, "atol"),
        (StiffSettings { atol: 0.9, ..s }, "atol"),
        (StiffSettings { max_steps: 0, ..s }, "max_steps"),
        (
            StiffSettings {
                max_steps: usize::MAX,
                ..s
            },
            "max_steps",
        ),
    ] {
        match car.advance(&q, &road, 0.0, 0.1, &settings) {
            Err(NonlinearError::Param(e)) => assert_eq!(field_of(e.clone()), field, "{e}"),
            other => panic!("{settings:?}: {other:?}"),
        }
        let r = car.simulate(&road, &opts(1.0), &settings);
        assert!(matches!(r, Err(NonlinearError::Param(_))), "{settings:?}");
    }
    // The accepted ends work (the range's ends are inclusive).
    let (lo, hi) = StiffSettings::RTOL_RANGE;
    for rtol in [lo, hi] {
        assert!(car
            .advance(&q, &road, 0.0, 0.05, &StiffSettings { rtol, ..s })
            .is_ok());
    }
    // Road values: NaN or 1e308 where a piece starts or ends, and a static position of 1e308.
    struct Flat(f64);
    impl Road for Flat {
        fn x(&self, _t: f64) -> f64 {
            self.0
        }
        fn x_dot(&self, _t: f64) -> f64 {
            0.0
        }
        fn describe(&self) -> String {
            "flat".into()
        }
    }
    for x in [f64::NAN, 1e308, -f64::INFINITY] {
        let r = car.advance(&q, &Flat(x), 0.0, 0.1, &s);
        assert!(
            matches!(
                r,
                Err(NonlinearError::Solver(
                    suspension::SolverError::InvalidRoad(..)
                ))
            ),
            "{x}: {r:?}"
        );
        assert!(car.simulate(&Flat(x), &opts(0.1), &s).is_err(), "{x}");
        assert!(matches!(
            car.static_equilibrium(x),
            Err(NonlinearError::Solver(
                suspension::SolverError::InvalidRoad(..)
            ))
        ));
    }
    // t_end = 1e7 s: refused at dt = 1 ms (10¹⁰ outputs); at dt = 10 s (10⁶ outputs) its work
    // is not known beforehand, and the step limit stops it.
    let long = RunOptions {
        t_end: 1e7,
        ..opts(1.0)
    };
    assert!(matches!(
        car.simulate(&road, &long, &s),
        Err(NonlinearError::Solver(_))
    ));
    let coarse = RunOptions {
        t_end: 1e7,
        dt: 10.0,
        ..opts(1.0)
    };
    let limited = StiffSettings {
        max_steps: 5_000,
        ..s
    };
    assert!(matches!(
        car.simulate(&road, &coarse, &limited),
        Err(NonlinearError::TooManySteps {
            max_steps: 5_000,
            ..
        })
    ));
    assert_eq!(car, before);
}

/// With travel stops and the linear damper, `--c1` and `--openings` set that damper's c1 (its
/// one home, the parameters) and the CLI writes what `simulate_nonlinear` computes with it, bit
/// for bit; `--c1-schedule` is refused with one line, and so is `--c1` beside a table.
#[test]
fn cli_c1_and_openings_set_the_stopped_cars_linear_damper() {
    use suspension::road::Bump;
    use suspension::ParameterFile;
    let text = "[changing_stiffness.stops]\ncompression = 0.03\nrebound = 0.04\nstiffness = 2e5\n";
    let file = ParameterFile::from_toml_str(text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("p.toml");
    std::fs::write(&params, text).unwrap();
    let road = Bump {
        height: 0.1,
        length: 1.0,
        speed: 10.0,
        ..Bump::default()
    };
    let run_cli = |extra: &[&str]| {
        let out = dir.path().join("run.csv");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_suspension"))
            .args(["simulate", "--params", params.to_str().unwrap()])
            .args(["--road", "bump:0.1:1:10", "--t-end", "1", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        (
            o.status.success(),
            std::fs::read(&out).unwrap_or_default(),
            o.stderr,
        )
    };
    let c1_of_4 = suspension::c1_for_openings(4).unwrap();
    for (extra, c1) in [
        (&["--c1", "600"][..], 600.0),
        (&["--openings", "4"][..], c1_of_4),
    ] {
        let (ok, csv, err) = run_cli(extra);
        assert!(ok, "{extra:?}: {}", String::from_utf8_lossy(&err));
        let p = ChangingStiffnessParams {
            c1,
            ..*file.changing_stiffness()
        };
        let traj = simulate_nonlinear(
            &p,
            None,
            file.stops(),
            &road,
            &opts(1.0),
            &StiffSettings::default(),
        )
        .unwrap();
        let mut expected = Vec::new();
        traj.write_csv(&mut expected).unwrap();
        assert!(csv == expected, "{extra:?}");
    }
    let (ok, _, err) = run_cli(&["--c1-schedule", "0:500,0.5:900"]);
    let err = String::from_utf8_lossy(&err);
    assert!(!ok && err.contains("--c1-schedule"), "{err}");
}
