//! Semi-active controllers on c1 against independent references: each law's closed form on
//! hand-computed readings, the bounds and rate limit exactly, a closed loop against an RK4
//! integration written here, and what skyhook does on an ISO road.

use suspension::control::{SemiActive, Sensors, C1_MAX, C1_MIN, MAX_RATE_LIMIT};
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::metrics::ride_metrics;
use suspension::road::{IsoClass, IsoRoad, Road, Sine};
use suspension::{
    simulate, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, Outputs,
    PassiveModel, QuarterCarModel, RunOptions, SolverKind,
};

mod common;
use common::{once, sensors};

// Readings below are dyadic (exact in binary) so the closed forms are exact: equality is the
// tolerance.

#[test]
fn skyhook_on_off_switches_on_the_sign_of_z_dot_times_v() {
    let c = SemiActive::skyhook_on_off();
    assert_eq!(once(&c, sensors(0.25, 0.0, 0.5, 0.0)), C1_MAX);
    assert_eq!(once(&c, sensors(-0.25, 0.0, -0.5, 0.0)), C1_MAX);
    assert_eq!(once(&c, sensors(0.25, 0.0, -0.5, 0.0)), C1_MIN);
    assert_eq!(once(&c, sensors(-0.25, 0.0, 0.5, 0.0)), C1_MIN);
    // No relative motion, or a body at rest: nothing to do.
    assert_eq!(once(&c, sensors(0.25, 0.0, 0.0, 0.0)), C1_MIN);
    assert_eq!(once(&c, sensors(0.0, 0.0, 0.5, 0.0)), C1_MIN);
}

#[test]
fn continuous_skyhook_is_c_sky_z_dot_over_v_clipped() {
    let c = SemiActive::skyhook(2000.0).unwrap();
    // 2000 · 0.125 / 0.5 = 500.
    assert_eq!(once(&c, sensors(0.125, 0.0, 0.5, 0.0)), 500.0);
    assert_eq!(once(&c, sensors(-0.125, 3.0, -0.5, 9.0)), 500.0);
    // 2000 · 0.5 / 0.25 = 4000 → c_max; 2000 · 0.0625 / 0.5 = 250 → c_min.
    assert_eq!(once(&c, sensors(0.5, 0.0, 0.25, 0.0)), C1_MAX);
    assert_eq!(once(&c, sensors(0.0625, 0.0, 0.5, 0.0)), C1_MIN);
    // The damper would have to push: c_min.
    assert_eq!(once(&c, sensors(0.125, 0.0, -0.5, 0.0)), C1_MIN);
    // A vanishing v with the body moving: the ratio is huge, clipped (never NaN or ∞).
    assert_eq!(once(&c, sensors(0.125, 0.0, 1e-300, 0.0)), C1_MAX);
    // Custom bounds: 500 clipped into [600, 700].
    let narrow = c.with_bounds(600.0, 700.0).unwrap();
    assert_eq!(once(&narrow, sensors(0.125, 0.0, 0.5, 0.0)), 600.0);
}

#[test]
fn groundhook_is_minus_c_gnd_y_dot_over_v_clipped() {
    let c = SemiActive::groundhook(3000.0).unwrap();
    // −3000 · (−0.25) / 0.75 = 1000 (0.75 is dyadic: exact).
    assert_eq!(once(&c, sensors(9.0, -0.25, 0.75, 0.0)), 1000.0);
    assert_eq!(once(&c, sensors(9.0, 0.25, -0.75, 0.0)), 1000.0);
    // The wheel's force would have to push it along ẏ: c_min.
    assert_eq!(once(&c, sensors(0.0, 0.25, 0.75, 0.0)), C1_MIN);
    assert_eq!(once(&c, sensors(0.0, 0.0, 0.75, 0.0)), C1_MIN);
}

#[test]
fn hybrid_blends_the_two_and_reduces_to_each_at_its_ends() {
    let c = SemiActive::hybrid(4000.0, 0.25).unwrap();
    // Both active: 4000 · (0.25·0.125 + 0.75·0.25) / 0.5 = 4000 · 0.21875 / 0.5 = 1750.
    assert_eq!(once(&c, sensors(0.125, -0.25, 0.5, 0.0)), 1750.0);
    // Skyhook part only (ẏ·v > 0): 4000 · 0.25·0.5 / 0.5 = 1000.
    assert_eq!(once(&c, sensors(0.5, 0.25, 0.5, 0.0)), 1000.0);
    // Groundhook part only (ż·v < 0): 4000 · 0.75·0.25 / 0.5 = 1500.
    assert_eq!(once(&c, sensors(-0.5, -0.25, 0.5, 0.0)), 1500.0);
    // Neither: c_min.
    assert_eq!(once(&c, sensors(-0.5, 0.25, 0.5, 0.0)), C1_MIN);
    // α = 1 is skyhook with c_sky = G, α = 0 groundhook with c_gnd = G, on every reading of a
    // grid (exact: the same arithmetic with the other term multiplied by 0).
    let sky = SemiActive::skyhook(1500.0).unwrap();
    let gnd = SemiActive::groundhook(1500.0).unwrap();
    let h1 = SemiActive::hybrid(1500.0, 1.0).unwrap();
    let h0 = SemiActive::hybrid(1500.0, 0.0).unwrap();
    let grid = [-0.7, -0.3, -0.01, 0.0, 0.02, 0.4, 1.1];
    for &zd in &grid {
        for &yd in &grid {
            for &v in &grid {
                let s = sensors(zd, yd, v, 0.0);
                assert_eq!(h1.demand(&s), sky.demand(&s), "{s:?}");
                assert_eq!(h0.demand(&s), gnd.demand(&s), "{s:?}");
            }
        }
    }
}

#[test]
fn add_switches_on_the_sign_of_z_ddot_times_v() {
    let c = SemiActive::add();
    assert_eq!(once(&c, sensors(0.0, 0.0, 0.5, 2.0)), C1_MAX);
    assert_eq!(once(&c, sensors(0.0, 0.0, -0.5, -2.0)), C1_MAX);
    assert_eq!(once(&c, sensors(5.0, 5.0, -0.5, 2.0)), C1_MIN);
    assert_eq!(once(&c, sensors(0.0, 0.0, 0.5, 0.0)), C1_MIN);
}

#[test]
fn every_law_stays_inside_its_bounds_on_any_reading() {
    let laws = [
        SemiActive::skyhook_on_off(),
        SemiActive::skyhook(1e6).unwrap(),
        SemiActive::groundhook(1e6).unwrap(),
        SemiActive::hybrid(1e6, 0.5).unwrap(),
        SemiActive::add(),
        SemiActive::skyhook(0.0).unwrap(),
    ];
    let grid = [-1e4, -3.0, -1e-9, -5e-324, 0.0, 5e-324, 1e-9, 2.0, 1e4];
    for law in &laws {
        for b in [(C1_MIN, C1_MAX), (0.0, 0.0), (0.0, 1e6), (700.0, 900.0)] {
            let c = law.clone().with_bounds(b.0, b.1).unwrap();
            for &zd in &grid {
                for &yd in &grid {
                    for &v in &grid {
                        for a in [-1e300, 0.0, 1e300] {
                            let out = c.demand(&sensors(zd, yd, v, a));
                            assert!(out >= b.0 && out <= b.1, "{:?} {b:?}: {out}", c.law());
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn the_rate_limit_moves_at_most_rate_dt_per_update_and_lands_on_the_demand() {
    // 1e5 N·s/m per s at dt = 1 ms: 100 N·s/m per update. On-off skyhook alternates between
    // the bounds; the limited output ramps 330, 430, … (each step exact in binary: integers).
    let mut c = SemiActive::skyhook_on_off().with_rate_limit(1e5).unwrap();
    let up = sensors(0.5, 0.0, 0.5, 0.0);
    let down = sensors(-0.5, 0.0, 0.5, 0.0);
    assert_eq!(c.update(1e-3, &down).unwrap(), C1_MIN); // the first is not limited
    let mut last = C1_MIN;
    let mut n = 0;
    while last < C1_MAX {
        let next = c.update(1e-3, &up).unwrap();
        n += 1;
        let expected = (C1_MIN + 100.0 * n as f64).min(C1_MAX);
        // 100 · 1e-3 · 1e5 rounds to 100 within 1 ulp of the sum: 1e-12 N·s/m bounds it.
        assert!((next - expected).abs() < 1e-12, "{n}: {next} vs {expected}");
        last = next;
    }
    assert_eq!(last, C1_MAX, "lands exactly on the demand");
    // (2239.2128 − 330)/100 = 19.09: 20 updates.
    assert_eq!(n, 20);
    // dt = 0 (the same instant) allows no change.
    assert_eq!(c.update(0.0, &down).unwrap(), C1_MAX);
    // Reset forgets: the next update is not limited.
    c.reset();
    assert_eq!(c.update(1e-3, &down).unwrap(), C1_MIN);
    // A long step allows the whole range.
    assert_eq!(c.update(1.0, &up).unwrap(), C1_MAX);
}

#[test]
fn parameters_and_readings_out_of_range_are_refused_by_name() {
    let bad = [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e308, -1.0];
    for v in bad {
        for (what, r) in [
            ("c_sky", SemiActive::skyhook(v).map(|_| ())),
            ("c_gnd", SemiActive::groundhook(v).map(|_| ())),
            ("gain", SemiActive::hybrid(v, 0.5).map(|_| ())),
            ("alpha", SemiActive::hybrid(1000.0, v).map(|_| ())),
            (
                "c1_min",
                SemiActive::add().with_bounds(v, 1000.0).map(|_| ()),
            ),
            ("c1_max", SemiActive::add().with_bounds(0.0, v).map(|_| ())),
            (
                "rate_limit",
                SemiActive::add().with_rate_limit(v).map(|_| ()),
            ),
        ] {
            let e = r.expect_err(what).to_string();
            assert!(e.contains(what), "{what} = {v}: {e}");
        }
    }
    for (what, r) in [
        ("alpha", SemiActive::hybrid(1000.0, 1.5).map(|_| ())),
        (
            "c1_min",
            SemiActive::add().with_bounds(900.0, 800.0).map(|_| ()),
        ),
        (
            "rate_limit",
            SemiActive::add().with_rate_limit(0.0).map(|_| ()),
        ),
        (
            "rate_limit",
            SemiActive::add()
                .with_rate_limit(MAX_RATE_LIMIT * 2.0)
                .map(|_| ()),
        ),
    ] {
        let e = r.expect_err(what).to_string();
        assert!(e.contains(what), "{what}: {e}");
    }
    assert!(SemiActive::hybrid(0.0, 0.0).is_ok() && SemiActive::hybrid(1e6, 1.0).is_ok());
    assert!(SemiActive::add().with_rate_limit(MAX_RATE_LIMIT).is_ok());
    let mut c = SemiActive::skyhook(1000.0).unwrap();
    let ok = sensors(0.1, 0.0, 0.2, 0.0);
    for (what, s) in [
        ("z_dot", sensors(f64::NAN, 0.0, 0.2, 0.0)),
        ("y_dot", sensors(0.1, 1e308, 0.2, 0.0)),
        ("damper_velocity", sensors(0.1, 0.0, -f64::INFINITY, 0.0)),
        ("z_ddot", sensors(0.1, 0.0, 0.2, f64::NAN)),
    ] {
        let e = c.update(1e-3, &s).unwrap_err().to_string();
        assert!(e.contains(what), "{e}");
    }
    for dt in [f64::NAN, -1e-3, 11.0, f64::INFINITY] {
        let e = c.update(dt, &ok).unwrap_err().to_string();
        assert!(e.contains("dt"), "{e}");
    }
    assert_eq!(c.last(), None, "refused calls change nothing");
    // Time going back is refused, and changes nothing either.
    let o = Outputs::default();
    c.update_at(1.0, &o).unwrap();
    let before = c.clone();
    assert!(c.update_at(0.5, &o).is_err());
    assert_eq!(c, before);
}

#[test]
fn sensors_read_the_damper_across_m3_and_the_wheel_or_the_strut_without_m3() {
    let o = Outputs {
        z_dot: 0.5,
        y_dot: 0.25,
        z1_dot: -1.0,
        z_ddot: 3.0,
        ..Outputs::default()
    };
    assert_eq!(Sensors::from_outputs(&o), sensors(0.5, 0.25, -1.25, 3.0));
    let passive = Outputs {
        z1_dot: f64::NAN,
        ..o
    };
    assert_eq!(Sensors::from_outputs(&passive).damper_velocity, 0.25);
}

// ---------------------------------------------------------------------------------------------
// Closed loop against an independent integration.

/// The CS car's right-hand side, written here from the paper's equations (1)–(3), state
/// [z, ż, z1, ż1, y, ẏ], road x and ẋ.
fn cs_rhs(p: &ChangingStiffnessParams, c1: f64, s: &[f64; 6], x: f64, xd: f64) -> [f64; 6] {
    let [z, zd, z1, z1d, y, yd] = *s;
    let zdd = (-p.k1 * (z - y) - p.k2 * (z - z1)) / p.m1;
    let z1dd = (-c1 * (z1d - yd) + p.k2 * (z - z1)) / p.m3;
    let ydd = (p.k1 * (z - y) - p.k3 * (y - x) - p.c2 * (yd - xd) + c1 * (z1d - yd)) / p.m2;
    [zd, zdd, z1d, z1dd, yd, ydd]
}

/// Continuous skyhook written from Karnopp's law (not the library's): c_sky·ż/v clipped to
/// Table 2's range where ż·v > 0, its lower end otherwise.
fn skyhook_here(c_sky: f64, zd: f64, v: f64) -> f64 {
    if zd * v > 0.0 {
        (c_sky * zd / v).clamp(330.0, 2239.2128)
    } else {
        330.0
    }
}

#[test]
fn closed_loop_skyhook_agrees_with_rk4_over_the_same_sampled_law() {
    let p = ChangingStiffnessParams::default();
    let model = ChangingStiffnessModel::new(p);
    let road = Sine {
        amplitude: 0.01,
        frequency: 1.5,
    };
    let dt = 1e-3;
    let opts = RunOptions {
        t_end: 3.0,
        dt,
        solver: SolverKind::Exact,
    };
    let c_sky = 2500.0;
    let traj = simulate(
        &model,
        &road,
        &opts,
        SemiActive::skyhook(c_sky).unwrap().into(),
        None,
    )
    .unwrap();
    // The reference: RK4 with 200 substeps of 5 µs per control step (|λ|·h ≤ 0.012 for the
    // fastest mode), the road linear between its samples on the grid (the exact solver's
    // first-order hold), c1 held over each step from the state at its start.
    let sub = 200;
    let h = dt / sub as f64;
    let mut s = [0.0; 6];
    let mut worst = 0.0f64;
    let mut worst_c1 = 0.0f64;
    let steps = 3000;
    for k in 0..steps {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let (x0, x1) = (road.x(t0), road.x(t1));
        let slope = (x1 - x0) / dt;
        let c1 = skyhook_here(c_sky, s[1], s[3] - s[5]);
        worst_c1 = worst_c1.max((c1 - traj.damper[k + 1]).abs());
        for j in 0..sub {
            let tau = j as f64 * h;
            let xa = |u: f64| x0 + slope * u;
            let f = |st: &[f64; 6], u: f64| cs_rhs(&p, c1, st, xa(u), slope);
            let add = |a: &[f64; 6], b: &[f64; 6], w: f64| -> [f64; 6] {
                std::array::from_fn(|i| a[i] + w * b[i])
            };
            let k1 = f(&s, tau);
            let k2 = f(&add(&s, &k1, h / 2.0), tau + h / 2.0);
            let k3 = f(&add(&s, &k2, h / 2.0), tau + h / 2.0);
            let k4 = f(&add(&s, &k3, h), tau + h);
            s = std::array::from_fn(|i| {
                s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        let o = &traj.outputs[k + 1];
        worst = worst.max((o.z - s[0]).abs()).max((o.y - s[4]).abs());
    }
    let peak_z = traj.series("z").iter().fold(0.0f64, |m, v| m.max(v.abs()));
    eprintln!(
        "closed loop vs RK4: max |Δz|,|Δy| = {worst:.3e} m (peak z {peak_z:.4} m), max |Δc1| = {worst_c1:.3e} N·s/m"
    );
    // Measured: 1.9e-15 m (round-off: RK4's own error at 5 µs is below it) and |Δc1| 1.9e-8
    // N·s/m (the law's ratio amplifies the states' round-off where v is small). Bounds ≈ 1.5×.
    // Sampling the law one step late in the reference moves z or y by 1.7e-4 m (measured).
    assert!(worst < 3e-15, "{worst:e}");
    assert!(worst_c1 < 3e-8, "{worst_c1:e}");
}

#[test]
fn runs_use_the_controller_once_per_step_bonded_and_slack_alike() {
    let model = ChangingStiffnessModel::default();
    let road = Sine {
        amplitude: 0.01,
        frequency: 2.0,
    };
    let opts = RunOptions {
        t_end: 2.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let ctl = || {
        SemiActive::skyhook(2500.0)
            .unwrap()
            .with_rate_limit(2e5)
            .unwrap()
    };
    let bonded = simulate(&model, &road, &opts, ctl().into(), None).unwrap();
    // Every step's coefficient is the law's on the outputs at the step's start, limited to
    // 200 N·s/m per 1 ms step from the one before: replayed here on the recorded outputs.
    let mut replay = ctl();
    let mut prev = replay.update_at(0.0, &Outputs::default()).unwrap();
    assert_eq!(bonded.damper[0], prev);
    for k in 0..bonded.time.len() - 1 {
        let c = replay
            .update_at(bonded.time[k], &bonded.outputs[k])
            .unwrap();
        assert_eq!(bonded.damper[k + 1], c, "step {k}");
        // 2e5 · 1e-3 = 200 N·s/m per step; the grid's dt is 1e-3 within an ulp or so.
        assert!((c - prev).abs() <= 200.0 * (1.0 + 1e-9), "step {k}");
        prev = c;
    }
    let used: std::collections::BTreeSet<u64> = bonded.damper.iter().map(|c| c.to_bits()).collect();
    assert!(
        used.len() > 100,
        "a continuous law takes many values: {}",
        used.len()
    );
    // The slack tyre (no lift-off on this road) runs the same loop: same coefficients and
    // states up to the two code paths' rounding (1e-13 m, as tests/lift_off.rs measures for
    // fixed c1).
    let slack =
        simulate_with_contact(&model, &road, &opts, ctl().into(), TireContact::Slack).unwrap();
    assert!(slack.airborne.iter().all(|a| !a));
    let dz = bonded
        .series("z")
        .iter()
        .zip(slack.series("z"))
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(dz < 1e-12, "{dz:e}");
    // The passive car runs a controller too (its damper c4 across the strut, v = ż − ẏ).
    let passive = PassiveModel::default();
    let t = simulate(&passive, &road, &opts, ctl().into(), None).unwrap();
    assert!(t.damper.iter().all(|c| (C1_MIN..=C1_MAX).contains(c)));
    assert!(t.damper.iter().any(|c| *c > C1_MIN));
    // A used controller starts afresh in every run: its last time (5 s) and coefficient are
    // forgotten, or the run would refuse time going back to 0.
    let mut used = ctl();
    used.update_at(5.0, &bonded.outputs[100]).unwrap();
    let again = simulate(&model, &road, &opts, used.into(), None).unwrap();
    assert_eq!(again.damper, bonded.damper);
}

// ---------------------------------------------------------------------------------------------
// On an ISO road.

/// Continuous skyhook (c_sky = 2000 N·s/m) on ISO 8608 class B roads at 20 m/s, 10 s, two
/// seeds, against the car fixed at either end of Table 2. Nothing here is guaranteed by physics
/// (a semi-active law is not optimal); the assertions are measured figures with margin:
/// skyhook's Wk RMS is at most 0.7× the hardest setting's (measured 0.624 and 0.642), and its
/// working space (RMS travel) at most 0.85× the softest setting's (measured 0.758 and 0.784),
/// while the softest setting stays the most comfortable one, skyhook above it by under 5 %
/// (measured 1.8 % and 2.6 %).
#[test]
fn skyhook_on_an_iso_road_is_as_comfortable_as_the_softest_setting_with_less_travel() {
    let model = ChangingStiffnessModel::default();
    let w = model.static_tire_load();
    let opts = RunOptions {
        t_end: 10.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    for seed in 1..=2 {
        let road = IsoRoad::new(IsoClass::B, 20.0, seed).unwrap();
        let run = |c: DamperControl| {
            let t = simulate(&model, &road, &opts, c, None).unwrap();
            ride_metrics(&t, w).unwrap()
        };
        let hard = run(DamperControl::Fixed);
        let soft = run(DamperControl::Schedule(vec![(0.0, C1_MIN)]));
        let sky = run(SemiActive::skyhook(2000.0).unwrap().into());
        let wk_hard = sky.wk_rms / hard.wk_rms;
        let wk_soft = sky.wk_rms / soft.wk_rms;
        let travel_soft = sky.travel_rms / soft.travel_rms;
        eprintln!(
            "seed {seed}: Wk RMS skyhook/hard {wk_hard:.4}, skyhook/soft {wk_soft:.4}; \
             travel skyhook/soft {travel_soft:.4}; tyre load skyhook {:.4}, hard {:.4}, soft {:.4}",
            sky.tire_load_ratio, hard.tire_load_ratio, soft.tire_load_ratio
        );
        assert!(wk_hard < 0.7, "{wk_hard}");
        assert!(wk_soft > 1.0 && wk_soft < 1.05, "{wk_soft}");
        assert!(travel_soft < 0.85, "{travel_soft}");
    }
}

/// The run's first step reads the real outputs with no memory of the coefficient at rest: a
/// rate limit too fast to bind (1e9 N·s/m per s: Table 2's range in 2 µs, a step is 1 ms)
/// gives the run without a limit, bit for bit, bonded and slack. Before, the probe at rest
/// (also at t = 0) held the first step at c_min (dt = 0 allowed no change).
#[test]
fn a_rate_limit_that_cannot_bind_changes_nothing_from_the_first_step() {
    use suspension::road::Step;
    let model = suspension::ChangingStiffnessModel::default();
    let opts = suspension::RunOptions {
        t_end: 0.05,
        dt: 1e-3,
        solver: suspension::SolverKind::Exact,
    };
    let road = Step::default();
    for contact in [TireContact::Bonded, TireContact::Slack] {
        let run = |c: SemiActive| {
            simulate_with_contact(&model, &road, &opts, DamperControl::Controller(c), contact)
                .unwrap()
        };
        let free = run(SemiActive::groundhook(2000.0).unwrap());
        let limited = run(SemiActive::groundhook(2000.0)
            .unwrap()
            .with_rate_limit(1e9)
            .unwrap());
        assert_eq!(free.damper, limited.damper, "{contact:?}");
        assert_eq!(free.outputs, limited.outputs, "{contact:?}");
        // Bonded, the t = 0 sample is taken after the step's impulse at 0⁺ (the wheel moves):
        // the law acts on the first step, not held at the bound it started from. (The slack
        // tyre's t = 0 sample is before the impulse, at rest: c_min there.)
        if contact == TireContact::Bonded {
            assert_ne!(free.damper[1], free.damper[0], "{:?}", &free.damper[..3]);
        }
    }
}
