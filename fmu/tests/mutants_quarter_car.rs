//! Through the C ABI, for the survivors of cargo-mutants on `fmu/src/quarter_car.rs`' code
//! changed since `3e6421a` beyond its nonlinear Model Exchange (see docs/mutants-fmu.md): a
//! nonlinear car's serialized state restored into an instance configured with other
//! parameters, another damper table or other stops runs as the instance it came from.
//!
//! References: the instance the state was taken from, stepped on from the same state (a state
//! must restore whatever the receiving instance was configured with: the serialized state
//! carries the parameters); and where the run must differ, the differently configured instance
//! run from the same state without the restore.

mod common;

use common::quarter_car::{outputs, vr};
use common::{Fmi2, Fmu, OK};
use suspension_fmu::quarter_car::VR_X;

const H: f64 = 1e-3;

/// The nonlinear configuration of an instance: m1, the table `(velocity, force)`, stops
/// (compression, rebound, stiffness) or none.
#[derive(Clone, Copy)]
struct Law {
    m1: f64,
    table: &'static [(f64, f64)],
    stops: Option<(f64, f64, f64)>,
}

/// A digressive, asymmetric table with a gas force at rest.
const TABLE_A: &[(f64, f64)] = &[(-1.0, -900.0), (-0.1, -300.0), (0.0, 20.0), (1.0, 1800.0)];
/// Another table (softer in rebound).
const TABLE_B: &[(f64, f64)] = &[(-1.0, -1500.0), (0.0, 0.0), (0.1, 400.0), (1.0, 1200.0)];

/// A fresh quarter car configured with `law` and initialised.
fn car<'a>(api: &'a Fmi2, law: Law) -> Fmu<'a> {
    let f = Fmu::quarter_car(api);
    assert_eq!(f.set(&[vr("m1")], &[law.m1]), OK);
    assert_eq!(f.set(&[vr("damper_points")], &[law.table.len() as f64]), OK);
    for (i, (v, force)) in law.table.iter().enumerate() {
        let n = i + 1;
        assert_eq!(f.set(&[vr(&format!("damper_velocity_{n}"))], &[*v]), OK);
        assert_eq!(f.set(&[vr(&format!("damper_force_{n}"))], &[*force]), OK);
    }
    if let Some((c, r, k)) = law.stops {
        let names = [
            "stops",
            "stop_compression",
            "stop_rebound",
            "stop_stiffness",
        ];
        for (n, v) in names.iter().zip([1.0, c, r, k]) {
            assert_eq!(f.set(&[vr(n)], &[v]), OK);
        }
    }
    f.init();
    f
}

/// 40 steps of 1 ms over a 3 cm road ramp from the instance's time `t0`: the outputs after each.
fn run(f: &Fmu, t0: f64) -> Vec<Vec<f64>> {
    (0..40)
        .map(|k| {
            let t = t0 + k as f64 * H;
            let x = (0.03 * (k + 1) as f64 / 10.0).min(0.03);
            assert_eq!(f.set(&[VR_X], &[x]), OK);
            assert_eq!(f.step(t, H), OK, "step {k}: {:?}", f.errors());
            outputs(f)
        })
        .collect()
}

#[test]
fn a_nonlinear_state_restored_into_an_instance_configured_otherwise_runs_as_its_own() {
    let api = Fmi2::load();
    let a = Law {
        m1: 250.0,
        table: TABLE_A,
        stops: Some((0.015, 0.015, 2e5)),
    };
    // Each variant differs from `a` in one of the three things the kept core car is compared
    // on (parameters, table, stops), so that a car kept on any one wrong comparison shows.
    let variants = [
        ("m1", Law { m1: 320.0, ..a }),
        (
            "table",
            Law {
                table: TABLE_B,
                ..a
            },
        ),
        (
            "stops",
            Law {
                stops: Some((0.01, 0.02, 5e4)),
                ..a
            },
        ),
        ("no stops", Law { stops: None, ..a }),
    ];
    let src = car(&api, a);
    run(&src, 0.0);
    let saved = src.serialize();
    let own = run(&src, 0.04);
    for (what, law) in variants {
        let other = car(&api, law);
        run(&other, 0.0);
        assert_eq!(other.restore(&saved), OK, "{what}: {:?}", other.errors());
        // Deterministic, the same code from the same state: equal to the bit.
        assert_eq!(
            run(&other, 0.04),
            own,
            "{what}: restored state runs otherwise"
        );
    }
}

/// Largest |a − b| / peak |b| over the outputs and samples, and the output's index.
fn worst(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, usize) {
    let mut w = (0.0f64, 0);
    for i in 0..b[0].len() {
        let peak = b
            .iter()
            .fold(0.0f64, |m, r| m.max(r[i].abs()))
            .max(f64::MIN_POSITIVE);
        for (ra, rb) in a.iter().zip(b) {
            let e = (ra[i] - rb[i]).abs() / peak;
            if e > w.0 {
                w = (e, i);
            }
        }
    }
    w
}

/// 60 steps of 1 ms over a 3 cm road ramp: the first 20 with the road held at each step
/// (fmi2DoStep's held step), then with its rate given as an input derivative, c1 set to 2500
/// N·s/m at step 20 and 900 at step 40 if `c1_path`: the outputs after each.
fn drive_with_c1(f: &Fmu, c1_path: bool) -> Vec<Vec<f64>> {
    let x = |k: usize| (0.03 * k as f64 / 10.0).min(0.03);
    (0..60)
        .map(|k| {
            match k {
                _ if !c1_path => {}
                20 => assert_eq!(f.set(&[vr("c1")], &[2500.0]), OK, "{:?}", f.errors()),
                40 => assert_eq!(f.set(&[vr("c1")], &[900.0]), OK, "{:?}", f.errors()),
                _ => {}
            }
            assert_eq!(f.set(&[VR_X], &[x(k)]), OK);
            if k >= 20 {
                assert_eq!(f.der(&[VR_X], &[(x(k + 1) - x(k)) / H]), OK);
            }
            assert_eq!(f.step(k as f64 * H, H), OK, "step {k}: {:?}", f.errors());
            outputs(f)
        })
        .collect()
}

#[test]
fn stops_never_reached_are_the_linear_car_with_its_c1_path_and_openings() {
    // Stops 1 m away are never reached: the car is the linear damper run by the core's stiff
    // solver (BDF, rtol 1e-9), against the linear car's exact solver (matrix exponential), both
    // with c1 changed between steps (which the nonlinear car must follow), and with openings
    // set (Table 2's c1 rules: the input c1 must be ignored by both).
    let api = Fmi2::load();
    for openings in [0.0, 6.0] {
        let build = |stops: bool, c1_path: bool| {
            let f = Fmu::quarter_car(&api);
            assert_eq!(f.set(&[vr("openings")], &[openings]), OK);
            if stops {
                let names = [
                    "stops",
                    "stop_compression",
                    "stop_rebound",
                    "stop_stiffness",
                ];
                for (n, v) in names.iter().zip([1.0, 1.0, 1.0, 1e5]) {
                    assert_eq!(f.set(&[vr(n)], &[v]), OK);
                }
            }
            f.init();
            drive_with_c1(&f, c1_path)
        };
        let linear = build(false, true);
        let nonlinear = build(true, true);
        if openings != 0.0 {
            // Table 2's c1 rules: the c1 path changes nothing, to the bit.
            assert_eq!(linear, build(false, false), "linear car followed c1");
            assert_eq!(nonlinear, build(true, false), "far stops followed c1");
        }
        let (e, i) = worst(&nonlinear, &linear);
        eprintln!("openings {openings}: far stops vs linear {e:e} of peak (output {i})");
        // Measured 1.54e-8 of peak (openings 0) and 4.5e-9 (openings 6), damper_force: the
        // stiff solver at rtol 1e-9 against the matrix exponential; bound 1.5× the larger.
        assert!(
            e <= 2.3e-8,
            "openings {openings}: {e:e} of peak (output {i})"
        );
    }
}

#[test]
fn held_steps_of_the_start_table_are_the_linear_damper() {
    // The 16 start points lie on Table 1's f = c1·v: the table is the linear damper, run by
    // the stiff solver over held steps (no input derivative), against the linear car's exact
    // held steps. A held step that does nothing leaves the car at rest on a raised road.
    let api = Fmi2::load();
    let build = |points: f64| {
        let f = Fmu::quarter_car(&api);
        assert_eq!(f.set(&[vr("damper_points")], &[points]), OK);
        f.init();
        run(&f, 0.0)
    };
    let linear = build(0.0);
    let (e, i) = worst(&build(16.0), &linear);
    eprintln!("start table, held steps, vs linear {e:e} of peak (output {i})");
    // Measured 1.55e-8 of peak (damper_force; as tests/nonlinear.rs' moving road, 1.8e-8);
    // bound 1.5× that.
    assert!(e <= 2.4e-8, "{e:e} of peak (output {i})");
}

#[test]
fn a_refused_moving_nonlinear_step_changes_nothing() {
    // As tests/mutants_me.rs' held step beyond the stiff solver's 10⁵ steps, but with the road
    // moving (an input derivative): that step runs on a snapshot of the model (configuration
    // and solver) and must put it back when refused.
    let api = Fmi2::load();
    // A 5 cm road ramp over 1 ms rings every mode.
    let f = common::quarter_car::ringing_car(&api);
    assert_eq!(f.der(&[VR_X], &[1e-3]), OK);
    let before = f.serialize();
    assert_eq!(f.step(1e-3, 10.0), common::ERR);
    f.assert_error("more than 100000 integrator steps");
    assert_eq!(f.serialize(), before, "a refused step changed the instance");
    // And it still steps.
    assert_eq!(f.step(1e-3, 1e-3), OK, "{:?}", f.errors());
}

/// The last number of the model's part of a serialized state (before the 16-byte checksum):
/// the quarter car's solver clock (`fmu/src/car.rs`' saved numbers q, x, ẋ, damper, t; no
/// tyre contact number with the bonded tyre).
fn solver_clock(state: &[u8]) -> f64 {
    let n = state.len() - 16;
    f64::from_le_bytes(state[n - 8..n].try_into().unwrap())
}

#[test]
fn the_nonlinear_cars_clock_advances_as_the_linear_cars() {
    // The serialized state carries the solver's clock: after the same steps a nonlinear car
    // (a table) and the linear car must carry the same one, the instance's time 0.04 s (the
    // same additions of h: equal to the bit).
    let api = Fmi2::load();
    let clock = |points: f64| {
        let f = Fmu::quarter_car(&api);
        assert_eq!(f.set(&[vr("damper_points")], &[points]), OK);
        f.init();
        run(&f, 0.0);
        solver_clock(&f.serialize())
    };
    let linear = clock(0.0);
    assert!((linear - 0.04).abs() <= 1e-15, "linear clock {linear}");
    assert_eq!(clock(16.0).to_bits(), linear.to_bits());
}

#[test]
fn the_nonlinear_cars_model_exchange_locals_are_its_states_and_derivatives() {
    // Model Exchange, a table and stops: `y_dot_shifted` (vr 21) through fmi2GetReal is the
    // last continuous state, and der(z) … der(y_dot_shifted) (vr 22..27) are
    // fmi2GetDerivatives, to the bit, at rest and on a moved state.
    let api = Fmi2::load();
    let f = Fmu::model_exchange(&api, &suspension_fmu::guids().0, "nl-me");
    for (i, (v, force)) in TABLE_A.iter().enumerate() {
        let n = i + 1;
        assert_eq!(f.set(&[vr(&format!("damper_velocity_{n}"))], &[*v]), OK);
        assert_eq!(f.set(&[vr(&format!("damper_force_{n}"))], &[*force]), OK);
    }
    assert_eq!(f.set(&[vr("damper_points")], &[TABLE_A.len() as f64]), OK);
    assert_eq!(f.set(&[vr("stops")], &[1.0]), OK);
    f.init_me();
    let check = |what: &str| {
        let (s, x) = f.states(6);
        assert_eq!(s, OK);
        let (s, dx) = f.derivatives(6);
        assert_eq!(s, OK);
        let vrs: Vec<u32> = (21..28).collect();
        let (s, v) = f.get(&vrs);
        assert_eq!(s, OK, "{:?}", f.errors());
        assert_eq!(v[0].to_bits(), x[5].to_bits(), "{what}: y_dot_shifted");
        for i in 0..6 {
            assert_eq!(
                v[1 + i].to_bits(),
                dx[i].to_bits(),
                "{what}: derivative {i}"
            );
        }
        dx
    };
    check("at rest");
    let (_, mut x) = f.states(6);
    for (i, d) in x.iter_mut().enumerate() {
        *d += 0.01 * (i + 1) as f64;
    }
    assert_eq!(f.set_states(&x), OK);
    let dx = check("moved");
    assert!(dx.iter().all(|d| d.abs() > 0.0), "{dx:?}");
}
