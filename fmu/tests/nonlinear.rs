//! The quarter-car FMU's damper table (`damper_points`, `damper_velocity_i`, `damper_force_i`)
//! and travel stops (`stops`, `stop_compression`, `stop_rebound`, `stop_stiffness`) through the
//! C ABI of the built library:
//!
//! - against the core's `simulate_nonlinear` (the `table` law and `[changing_stiffness.stops]`
//!   of a parameter file) on the same piecewise-linear road (samples every 1 ms, given to the
//!   FMU as values and input derivatives): both run the core's stiff solver (BDF, rtol 1e-9),
//!   the FMU restarted at every communication step as the core restarts at every road sample;
//! - a table of the 16 start points is the paper's linear damper: against the exact linear
//!   solver (matrix exponential, an independent method) to the stiff solver's tolerance;
//! - Model Exchange with the table and the stops: the FMU's derivatives integrated by RK4
//!   (written here) against the core's stiff solver at rtol 1e-12;
//! - what is refused (and changes nothing).

mod common;

use common::quarter_car::{outputs, vr, worst, OUTPUTS};
use common::{Fmi2, Fmu, ERR, OK};
use suspension::damper::{DamperTable, TravelStops};
use suspension::nonlinear::{simulate_nonlinear, StiffSettings};
use suspension::road::{Bump, Road, SampledRoad};
use suspension::{
    simulate, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, RunOptions,
    SolverKind,
};
use suspension_fmu::quarter_car::VR_X;

const H: f64 = 1e-3;

/// A 4 cm bump over 40 ms sampled every 1 ms.
fn samples(steps: usize) -> (Vec<f64>, Vec<f64>) {
    let bump = Bump {
        height: 0.04,
        length: 0.4,
        speed: 10.0,
        start: 0.05,
    };
    let t: Vec<f64> = (0..=steps + 1).map(|k| k as f64 * H).collect();
    let x = t.iter().map(|&t| bump.x(t)).collect();
    (t, x)
}

fn drive(f: &Fmu, t: &[f64], x: &[f64], steps: usize) -> Vec<Vec<f64>> {
    let mut rows = Vec::new();
    for k in 0..=steps {
        assert_eq!(f.set(&[VR_X], &[x[k]]), OK);
        assert_eq!(f.der(&[VR_X], &[(x[k + 1] - x[k]) / (t[k + 1] - t[k])]), OK);
        rows.push(outputs(f));
        if k < steps {
            assert_eq!(f.step(t[k], H), OK, "step {k}: {:?}", f.errors());
        }
    }
    rows
}

fn opts(steps: usize) -> RunOptions {
    RunOptions {
        t_end: steps as f64 * H,
        dt: H,
        solver: SolverKind::Exact,
    }
}

/// Sets the table `(velocity, force)` and the stops on a fresh instance.
fn configure<'a>(api: &'a Fmi2, law: &[(f64, f64)], stops: Option<TravelStops>) -> Fmu<'a> {
    let f = Fmu::quarter_car(api);
    set_law(&f, law, stops);
    f
}

/// Sets the table `(velocity, force)` and the stops on `f` before initialisation.
fn set_law(f: &Fmu, law: &[(f64, f64)], stops: Option<TravelStops>) {
    assert_eq!(f.set(&[vr("damper_points")], &[law.len() as f64]), OK);
    for (i, (v, force)) in law.iter().enumerate() {
        let n = i + 1;
        assert_eq!(f.set(&[vr(&format!("damper_velocity_{n}"))], &[*v]), OK);
        assert_eq!(f.set(&[vr(&format!("damper_force_{n}"))], &[*force]), OK);
    }
    if let Some(s) = stops {
        let names = [
            "stops",
            "stop_compression",
            "stop_rebound",
            "stop_stiffness",
        ];
        let vals = [1.0, s.compression, s.rebound, s.stiffness];
        for (n, v) in names.iter().zip(vals) {
            assert_eq!(f.set(&[vr(n)], &[v]), OK);
        }
    }
}

/// A digressive and asymmetric table (rebound stronger, a gas force at rest) and stops 1.5 cm
/// off, as points and as the core's law.
fn table_and_stops() -> ([(f64, f64); 5], TravelStops, DamperTable) {
    let table = [
        (-1.0, -900.0),
        (-0.1, -300.0),
        (0.0, 20.0),
        (0.1, 500.0),
        (1.0, 1800.0),
    ];
    let stops = TravelStops {
        compression: 0.015,
        rebound: 0.015,
        stiffness: 2e5,
    };
    let law = DamperTable {
        velocity: table.iter().map(|p| p.0).collect(),
        force: table.iter().map(|p| p.1).collect(),
    };
    (table, stops, law)
}

#[test]
fn a_table_with_stops_is_the_cores_nonlinear_run() {
    let steps = 500;
    let (t, x) = samples(steps);
    let road = SampledRoad::new(t.clone(), x.clone(), "bump samples").unwrap();
    let (table, stops, law) = table_and_stops();
    let core = simulate_nonlinear(
        &ChangingStiffnessParams::default(),
        Some(&law),
        Some(&stops),
        &road,
        &opts(steps),
        &StiffSettings::default(),
    )
    .unwrap();
    let api = Fmi2::load();
    let f = configure(&api, &table, Some(stops));
    f.init();
    let rows = drive(&f, &t, &x, steps);
    let (e, name) = worst(&rows, &core.outputs);
    eprintln!("table + stops vs core: {e:e} of peak ({name})");
    // The same solver on the same pieces; the FMU interpolates the road as x0 + Δx·τ/h on its
    // own clock (t accumulated as t + h), the sampled road its own way, and the error control
    // (rtol 1e-9) amplifies those roundings. Measured 2.2e-9 of peak (damper_force); bound
    // 1.5× that.
    assert!(e <= 3.3e-9, "{e:e} ({name})");
    // The stops engaged and the table's asymmetry shows (the run is not the linear one).
    let i_travel = OUTPUTS.iter().position(|n| *n == "travel").unwrap();
    assert!(rows.iter().any(|r| r[i_travel].abs() > stops.compression));
    let linear = simulate(
        &ChangingStiffnessModel::default(),
        &road,
        &opts(steps),
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    assert!(worst(&rows, &linear.outputs).0 > 1e-2);
}

#[test]
fn the_start_table_is_the_linear_damper_to_the_solvers_tolerance() {
    // The 16 start points lie on f = c1·v (Table 1's c1): the table law is the linear damper,
    // solved by the stiff solver; the reference is the exact linear solver.
    let steps = 400;
    let (t, x) = samples(steps);
    let road = SampledRoad::new(t.clone(), x.clone(), "bump samples").unwrap();
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[vr("damper_points")], &[16.0]), OK);
    f.init();
    let rows = drive(&f, &t, &x, steps);
    let exact = simulate(
        &ChangingStiffnessModel::default(),
        &road,
        &opts(steps),
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    let (e, name) = worst(&rows, &exact.outputs);
    eprintln!("start table vs exact linear: {e:e} of peak ({name})");
    // Measured 1.8e-8 of peak (damper_force: the stiff solver at rtol 1e-9 against the
    // matrix exponential); bound 1.5× that.
    assert!(e <= 2.7e-8, "{e:e} ({name})");
    // And the linear default is the exact solver itself (to rounding: the road's
    // interpolation; as in tests/openings_contact.rs).
    let g = Fmu::quarter_car(&api);
    g.init();
    let (e, name) = worst(&drive(&g, &t, &x, steps), &exact.outputs);
    assert!(e <= 1e-12, "linear default {e:e} ({name})");
}

#[test]
fn refused_tables_and_stops_change_nothing() {
    let api = Fmi2::load();
    // Velocities not increasing over the points used: refused at initialisation.
    let f = configure(&api, &[(0.5, 10.0), (0.1, 20.0)], None);
    assert_eq!(f.enter(), ERR);
    f.assert_error("velocity");
    // A table and openings exclude each other.
    let f = configure(&api, &[(-1.0, -1.0), (1.0, 1.0)], None);
    assert_eq!(f.set(&[vr("openings")], &[4.0]), OK);
    assert_eq!(f.enter(), ERR);
    f.assert_error("exclude each other");
    // Stops need positive clearances.
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[vr("stops"), vr("stop_rebound")], &[1.0, 0.0]), OK);
    assert_eq!(f.enter(), ERR);
    f.assert_error("rebound");
    // damper_points between the allowed values, or beyond 16: refused when set.
    let f = Fmu::quarter_car(&api);
    let before = f.serialize();
    for v in [1.0, 2.5, 17.0, -2.0] {
        assert_eq!(f.set(&[vr("damper_points")], &[v]), ERR, "{v}");
        assert_eq!(f.serialize(), before);
    }
}

#[test]
fn model_exchange_with_a_table_and_stops_integrated_by_rk4_is_the_cores_nonlinear_run() {
    // The table and the stops make the right-hand side continuous with kinks (no events: see
    // fmu/README.md): an independent integrator (RK4, written here) on the FMU's derivatives
    // against the core's stiff solver at tight settings (rtol 1e-12) on the same smooth bump.
    let steps = 300;
    let bump = Bump {
        height: 0.04,
        length: 0.4,
        speed: 10.0,
        start: 0.05,
    };
    let (table, stops, law) = table_and_stops();
    let tight = StiffSettings {
        rtol: 1e-12,
        atol: 1e-15,
        ..StiffSettings::default()
    };
    let mut core = simulate_nonlinear(
        &ChangingStiffnessParams::default(),
        Some(&law),
        Some(&stops),
        &bump,
        &opts(steps),
        &tight,
    )
    .unwrap();
    // In Model Exchange the FMU has no road velocity: its tyre force lacks the core's −c2·ẋ.
    let c2 = ChangingStiffnessParams::default().c2;
    for (k, o) in core.outputs.iter_mut().enumerate() {
        o.tire_force += c2 * bump.x_dot(k as f64 * H);
    }
    let api = Fmi2::load();
    let run = |sub: usize| {
        let f = Fmu::model_exchange(&api, &suspension_fmu::guids().0, "me");
        set_law(&f, &table, Some(stops));
        f.init_me();
        let (s, mut q) = f.states(6);
        assert_eq!(s, OK);
        let h = H / sub as f64;
        let mut rows = vec![outputs(&f)];
        for k in 0..steps {
            for j in 0..sub {
                q = common::rk4_step(&f, (k * sub + j) as f64 * h, &q, h, |t| {
                    assert_eq!(f.set(&[VR_X], &[bump.x(t)]), OK)
                });
            }
            rows.push(outputs(&f));
        }
        let (e, name) = worst(&rows, &core.outputs);
        eprintln!("ME + RK4 at {h:e} s vs core (rtol 1e-12): {e:e} of peak ({name})");
        (e, rows)
    };
    let (coarse, _) = run(40);
    let (fine, rows) = run(80);
    // Measured (damper_force, the worst output): 2.7e-6 at 25 µs, 4.6e-7 at 12.5 µs (ratio
    // 6.0: RK4's truncation, of lower order on the steps that cross a kink of the table or a
    // stop); bound 1.5× the 12.5 µs figure, and the error must keep converging.
    assert!(fine <= 1.5 * MEASURED_ME_RK4, "{fine:e}");
    assert!(coarse / fine > 4.0, "{coarse:e} → {fine:e}");
    // The stops engaged and the table's asymmetry shows (the run is not the linear one).
    let i_travel = OUTPUTS.iter().position(|n| *n == "travel").unwrap();
    assert!(rows.iter().any(|r| r[i_travel].abs() > stops.compression));
}

/// Worst relative error of RK4 at 12.5 µs against the core in the test above.
const MEASURED_ME_RK4: f64 = 4.56e-7;

#[test]
fn with_a_table_a_changed_c1_is_ignored_and_the_state_still_restores() {
    // The table rules the damper; c1 set between steps must change nothing in the run, and
    // the state taken after it must restore (it did not: the solver kept the old c1 and the
    // restore refused the state as disagreeing with the input).
    let api = Fmi2::load();
    let table = [(-1.0, -900.0), (0.0, 20.0), (1.0, 1800.0)];
    let (t, x) = samples(60);
    let run = |c1: Option<f64>| {
        let f = configure(&api, &table, None);
        f.init();
        if let Some(c1) = c1 {
            assert_eq!(f.set(&[vr("c1")], &[c1]), OK);
        }
        let saved = f.serialize();
        assert_eq!(f.restore(&saved), OK, "{:?}", f.errors());
        assert_eq!(f.serialize(), saved);
        drive(&f, &t, &x, 60)
    };
    assert_eq!(run(Some(1500.0)), run(None));
}
