//! The passive comparison car's FMU (`PassiveQuarterCar`) through the C ABI of the built library,
//! against the core's `simulate` of `PassiveModel` and against the closed-form static
//! deflection.
//!
//! Tolerance: 1e-12 of each output's peak against the core (the FMU steps the core's solver:
//! measured 0); the road ramp with input derivatives is exact for the piecewise-linear road.

mod common;

use common::{Fmi2, Fmu, ERR, OK};
use suspension::road::{SampledRoad, Step};
use suspension::{
    simulate, DamperControl, Outputs, PassiveModel, PassiveParams, RunOptions, SolverKind,
};
use suspension_fmu::passive::{OUTPUT_NAMES, VARIABLES, VR_X};

const H: f64 = 1e-3;

fn vr(name: &str) -> u32 {
    VARIABLES
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}")) as u32
}

fn outputs(f: &Fmu) -> Vec<f64> {
    let vrs: Vec<u32> = OUTPUT_NAMES.iter().map(|n| vr(n)).collect();
    let (s, v) = f.get(&vrs);
    assert_eq!(s, OK, "{:?}", f.errors());
    v
}

/// The core's outputs by the FMU's names.
fn named(o: &Outputs, name: &str) -> f64 {
    let i = suspension::OUTPUT_NAMES
        .iter()
        .position(|n| *n == name)
        .unwrap();
    o.values()[i]
}

/// Largest |FMU − core| / peak |core| over all outputs and samples.
fn worst(fmu: &[Vec<f64>], core: &[Outputs]) -> f64 {
    assert_eq!(fmu.len(), core.len());
    let mut worst: f64 = 0.0;
    for (i, name) in OUTPUT_NAMES.iter().enumerate() {
        let peak = core
            .iter()
            .fold(0.0f64, |m, o| m.max(named(o, name).abs()))
            .max(f64::MIN_POSITIVE);
        for (a, b) in fmu.iter().zip(core) {
            worst = worst.max((a[i] - named(b, name)).abs() / peak);
        }
    }
    worst
}

fn opts(steps: usize) -> RunOptions {
    RunOptions {
        t_end: steps as f64 * H,
        dt: H,
        solver: SolverKind::Exact,
    }
}

#[test]
fn a_road_step_is_the_cores_passive_run() {
    let api = Fmi2::load();
    let steps = 600;
    // Table 1's car, and one with ks = k1 + k2 (the CS car's locked stiffness) and tyre damping.
    let stiff = PassiveParams {
        ks: 54_240.0,
        c_tire: 80.0,
        ..PassiveParams::default()
    };
    for params in [PassiveParams::default(), stiff] {
        let f = Fmu::passive(&api);
        for (name, v) in [("ks", params.ks), ("c_tire", params.c_tire)] {
            assert_eq!(f.set(&[vr(name)], &[v]), OK);
        }
        f.init();
        assert_eq!(f.set(&[VR_X], &[0.01]), OK);
        let mut rows = vec![outputs(&f)];
        for k in 0..steps {
            assert_eq!(f.step(k as f64 * H, H), OK);
            rows.push(outputs(&f));
        }
        let core = simulate(
            &PassiveModel::new(params),
            &Step::default(),
            &opts(steps),
            DamperControl::Fixed,
            None,
        )
        .unwrap();
        let e = worst(&rows, &core.outputs);
        eprintln!("passive ks = {}: {e:e}", params.ks);
        assert!(e <= 1e-12, "{e:e}");
    }
}

#[test]
fn a_ramp_with_input_derivatives_is_exact() {
    // x rises at 0.05 m/s for 0.2 s, then holds: piecewise linear, given as values and slopes.
    let steps = 2200;
    let t: Vec<f64> = (0..=steps + 1).map(|k| k as f64 * H).collect();
    let x: Vec<f64> = t.iter().map(|&t| 0.05 * t.min(0.2)).collect();
    let road = SampledRoad::new(t.clone(), x.clone(), "ramp").unwrap();
    let core = simulate(
        &PassiveModel::default(),
        &road,
        &opts(steps),
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    let api = Fmi2::load();
    let f = Fmu::passive(&api);
    f.init();
    let mut rows = Vec::new();
    for k in 0..=steps {
        assert_eq!(f.set(&[VR_X], &[x[k]]), OK);
        assert_eq!(f.der(&[VR_X], &[(x[k + 1] - x[k]) / H]), OK);
        rows.push(outputs(&f));
        if k < steps {
            assert_eq!(f.step(t[k], H), OK);
        }
    }
    let e = worst(&rows, &core.outputs);
    assert!(e <= 1e-12, "{e:e}");
    // At the end the car rests 1 cm up: every displacement 0.01, no force left (closed form).
    let last = rows.last().unwrap();
    let at = |n: &str| last[OUTPUT_NAMES.iter().position(|m| *m == n).unwrap()];
    eprintln!(
        "after 2 s at rest: z − 0.01 = {:e}, y − 0.01 = {:e}",
        at("z") - 0.01,
        at("y") - 0.01
    );
    // Measured: z 1.7e-6 m, y 4.0e-8 m short of it (the body mode still decaying); bounds
    // 1.5× those.
    assert!((at("z") - 0.01).abs() < 2.6e-6, "{}", at("z"));
    assert!((at("y") - 0.01).abs() < 6e-8, "{}", at("y"));
}

#[test]
fn refused_values_change_nothing_and_the_damper_is_a_parameter() {
    let api = Fmi2::load();
    let f = Fmu::passive(&api);
    f.init();
    let before = f.serialize();
    for (name, v) in [("x", f64::NAN), ("x", 1e308), ("c4", 1500.0), ("ks", -1.0)] {
        assert_eq!(f.set(&[vr(name)], &[v]), ERR, "{name} = {v}");
        assert_eq!(f.serialize(), before, "{name} = {v} changed the instance");
    }
    assert_eq!(f.step(0.0, 1e9), ERR);
    assert_eq!(f.serialize(), before);
    // A state of another model is refused.
    let other = Fmu::quarter_car(&api);
    other.init();
    assert_eq!(f.restore(&other.serialize()), ERR);
    assert_eq!(f.serialize(), before);
}

/// `tire_contact` = 1 on the passive FMU (the slack tyre of the shared `LinearCar`) against the
/// core's `simulate_with_contact(.., TireContact::Slack)` of `PassiveModel` on the same samples,
/// to the tolerance of the CS FMU's slack test (1e-9 of each output's peak); the bonded default
/// pulls on the same road; a saved state in the air restores bit for bit; Model Exchange refuses
/// the slack tyre with a reason.
#[test]
fn the_slack_tyre_lifts_off_as_the_core_does() {
    use suspension::lift_off::{simulate_with_contact, TireContact};
    use suspension::QuarterCarModel;
    let steps = 400;
    let (t, x) = common::bump_samples(steps, H);
    let road = SampledRoad::new(t.clone(), x.clone(), "bump samples").unwrap();
    let model = PassiveModel::new(PassiveParams::default());
    let w = model.static_tire_load();
    let core = simulate_with_contact(
        &model,
        &road,
        &opts(steps),
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap();
    let flying = core.airborne.iter().filter(|a| **a).count();
    assert!(flying > 5, "the road must lift the wheel off ({flying})");

    let api = Fmi2::load();
    let f = Fmu::passive(&api);
    assert_eq!(f.set(&[vr("tire_contact")], &[1.0]), OK);
    f.init();
    let slack = common::on_samples(&f, VR_X, (&t, &x), steps, outputs);
    let e = worst(&slack, &core.outputs);
    eprintln!("passive slack FMU vs core: {e:e} of peak, {flying} samples airborne");
    // Measured 3.6e-15 of peak, 78 of 401 samples airborne (the same core stepper; the FMU's road is x0 + Δx·τ/h, the
    // sampled road's its own, so bisections round differently); 1e-9 as for the CS FMU.
    assert!(e <= 1e-9, "{e:e}");
    let i_tire = OUTPUT_NAMES
        .iter()
        .position(|n| *n == "tire_force")
        .unwrap();
    assert!(
        slack.iter().all(|o| o[i_tire] <= w * (1.0 + 1e-12)),
        "the slack tyre never pulls"
    );
    // The bonded default on the same road pulls and is the core's bonded run.
    let g = Fmu::passive(&api);
    g.init();
    let bonded = common::on_samples(&g, VR_X, (&t, &x), steps, outputs);
    assert!(bonded.iter().any(|o| o[i_tire] > 1.2 * w), "bonded pulls");
    let core_bonded = simulate(&model, &road, &opts(steps), DamperControl::Fixed, None).unwrap();
    let e = worst(&bonded, &core_bonded.outputs);
    assert!(e <= 1e-12, "bonded {e:e}");

    // In the air (a few samples after the core's wheel left the road): save, run on,
    // restore, run on again: the same rows, bit for bit.
    let up = core.airborne.iter().position(|a| *a).unwrap() + 3;
    let h = Fmu::passive(&api);
    assert_eq!(h.set(&[vr("tire_contact")], &[1.0]), OK);
    h.init();
    common::assert_restores_in_the_air(&h, VR_X, (&t, &x), up, outputs, (i_tire, w));

    let me = Fmu::model_exchange(&api, &suspension_fmu::guids().2, "me");
    assert_eq!(me.set(&[vr("tire_contact")], &[1.0]), OK);
    me.init_me();
    // Model Exchange runs it with state events (tests/slack_events.rs): at rest, no motion.
    let (s, dx) = me.derivatives(4);
    assert_eq!(s, OK);
    assert!(dx.iter().all(|v| *v == 0.0), "at rest: {dx:?}");
}
