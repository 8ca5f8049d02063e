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
//! - what is refused (and changes nothing).

mod common;

use common::{Fmi2, Fmu, ERR, OK};
use suspension::damper::{DamperTable, TravelStops};
use suspension::nonlinear::{simulate_nonlinear, StiffSettings};
use suspension::road::{Bump, Road, SampledRoad};
use suspension::{
    simulate, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, Outputs, RunOptions,
    SolverKind,
};
use suspension_fmu::quarter_car::{VARIABLES, VR_X};

const H: f64 = 1e-3;

fn vr(name: &str) -> u32 {
    VARIABLES
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}")) as u32
}

const OUTPUTS: [&str; 12] = [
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

fn outputs(f: &Fmu) -> Vec<f64> {
    let vrs: Vec<u32> = OUTPUTS.iter().map(|n| vr(n)).collect();
    let (s, v) = f.get(&vrs);
    assert_eq!(s, OK, "{:?}", f.errors());
    v
}

/// Largest |FMU − core| / peak |core| over all outputs and samples, and the output.
fn worst(fmu: &[Vec<f64>], core: &[Outputs]) -> (f64, &'static str) {
    assert_eq!(fmu.len(), core.len());
    let mut worst = (0.0f64, "");
    for (i, name) in OUTPUTS.iter().enumerate() {
        let peak = core
            .iter()
            .fold(0.0f64, |m, o| m.max(o.values()[i].abs()))
            .max(f64::MIN_POSITIVE);
        for (a, b) in fmu.iter().zip(core) {
            let e = (a[i] - b.values()[i]).abs() / peak;
            if e > worst.0 {
                worst = (e, name);
            }
        }
    }
    worst
}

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
    f
}

#[test]
fn a_table_with_stops_is_the_cores_nonlinear_run() {
    let steps = 500;
    let (t, x) = samples(steps);
    let road = SampledRoad::new(t.clone(), x.clone(), "bump samples").unwrap();
    // Digressive and asymmetric (rebound stronger), a gas force at rest; stops 1.5 cm off.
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
    // No linear model: Model Exchange and directional derivatives refuse with the reason.
    let g = Fmu::model_exchange(&api, &suspension_fmu::guids().0, "me");
    assert_eq!(g.set(&[vr("stops")], &[1.0]), OK);
    g.init_me();
    assert_eq!(g.derivatives(6).0, ERR);
    g.assert_error("Co-Simulation only");
}
