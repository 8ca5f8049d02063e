//! The quarter-car FMU's parameters `openings` (Table 2 instead of c1) and `tire_contact`
//! (bonded or slack), through the C ABI of the built library, against the core.
//!
//! - `openings` = n runs with Table 2's c1 for n (typed here from the paper), whatever the
//!   input c1 says; `openings` = 0 (the default) runs with the input c1. Compared with the
//!   core's `simulate` on a 0.01 m road step; tolerance 1e-12 of each output's peak (the FMU
//!   steps the core's solver: measured 0).
//! - Refused values of `openings` and `tire_contact` (between Table 2's counts, outside
//!   [min, max], not finite, after initialisation) return fmi2Error and leave the instance
//!   byte for byte as it was.
//! - `tire_contact` = 1 over a road that lifts the wheel off (a 6 cm, 20 ms bump sampled every
//!   1 ms, given to the FMU as values and input derivatives, i.e. the same piecewise-linear
//!   road) against the core's `simulate_with_contact(.., TireContact::Slack)` on the same
//!   samples: tolerance 1e-9 of each output's peak (measured: see the test's message).

mod common;

use common::quarter_car::{outputs, vr, worst, OUTPUTS};
use common::{Fmi2, Fmu, ERR, OK};
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::road::{SampledRoad, Step};
use suspension::{
    simulate, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, QuarterCarModel,
    RunOptions, SolverKind, Trajectory,
};
use suspension_fmu::quarter_car::{VARIABLES, VR_C1, VR_X};

const H: f64 = 1e-3;
/// Table 2, typed from the paper.
const TABLE_2: [(f64, f64); 5] = [
    (2.0, 2239.2128),
    (4.0, 1700.0),
    (6.0, 1000.0),
    (8.0, 550.0),
    (10.0, 330.0),
];

fn core_step(c1: f64, steps: usize) -> Trajectory {
    let opts = RunOptions {
        t_end: steps as f64 * H,
        dt: H,
        solver: SolverKind::Exact,
    };
    let model = ChangingStiffnessModel::new(ChangingStiffnessParams {
        c1,
        ..Default::default()
    });
    simulate(&model, &Step::default(), &opts, DamperControl::Fixed, None).unwrap()
}

/// Over the 0.01 m step, with the input c1 set to `c1_input` before and changed between steps.
fn fmu_step(f: &Fmu, c1_input: f64, steps: usize) -> Vec<Vec<f64>> {
    assert_eq!(f.set(&[VR_X], &[0.01]), OK);
    let mut rows = vec![outputs(f)];
    for k in 0..steps {
        if k == steps / 2 {
            assert_eq!(f.set(&[VR_C1], &[c1_input * 0.5]), OK);
        }
        assert_eq!(f.step(k as f64 * H, H), OK);
        rows.push(outputs(f));
    }
    rows
}

#[test]
fn openings_sets_table_2_c1_and_the_input_is_ignored() {
    let api = Fmi2::load();
    let steps = 400;
    for (n, c1) in TABLE_2 {
        let f = Fmu::quarter_car(&api);
        // An input c1 far from Table 2's (and changed mid-run): ignored.
        assert_eq!(f.set(&[VR_C1], &[50.0]), OK);
        assert_eq!(f.set(&[vr("openings")], &[n]), OK);
        f.init();
        let run = fmu_step(&f, 50.0, steps);
        let e = worst(&run, &core_step(c1, steps).outputs).0;
        eprintln!("openings {n}: {e:e}");
        assert!(e <= 1e-12, "openings {n}: {e:e}");
        // damper_force = c1·(ż1 − ẏ): Table 2's c1, not the input's.
        let core = core_step(50.0, steps);
        assert!(
            worst(&run, &core.outputs).0 > 1e-2,
            "the input c1 would differ"
        );
    }
}

#[test]
fn openings_zero_is_the_input_c1() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[VR_C1], &[550.0]), OK);
    f.init();
    assert_eq!(f.get(&[vr("openings")]).1, vec![0.0], "the default");
    let steps = 200;
    // Changed mid-run to 275 (the input is used); the core with that schedule.
    let run = fmu_step(&f, 550.0, steps);
    let opts = RunOptions {
        t_end: steps as f64 * H,
        dt: H,
        solver: SolverKind::Exact,
    };
    let core = simulate(
        &ChangingStiffnessModel::default(),
        &Step::default(),
        &opts,
        DamperControl::Schedule(vec![(0.0, 550.0), ((steps / 2) as f64 * H, 275.0)]),
        None,
    )
    .unwrap();
    let e = worst(&run, &core.outputs).0;
    assert!(e <= 1e-12, "{e:e}");
}

#[test]
fn refused_openings_and_contact_change_nothing() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    let (o, t) = (vr("openings"), vr("tire_contact"));
    assert_eq!(f.set(&[o], &[4.0]), OK);
    let before = f.serialize();
    for v in [
        1.0,
        3.0,
        5.0,
        2.5,
        12.0,
        -2.0,
        f64::NAN,
        f64::INFINITY,
        1e308,
    ] {
        assert_eq!(f.set(&[o], &[v]), ERR, "openings = {v}");
        assert_eq!(f.serialize(), before, "openings = {v} changed the instance");
    }
    f.assert_error("`openings` = 3 must be one of 0, 2, 4, 6, 8, 10");
    for v in [0.5, 2.0, -1.0, f64::NAN, 1e308] {
        assert_eq!(f.set(&[t], &[v]), ERR, "tire_contact = {v}");
        assert_eq!(
            f.serialize(),
            before,
            "tire_contact = {v} changed the instance"
        );
    }
    f.assert_error("`tire_contact` = 0.5 must be one of 0, 1");
    f.init();
    let before = f.serialize();
    assert_eq!(
        f.set(&[o], &[6.0]),
        ERR,
        "a fixed parameter after initialisation"
    );
    assert_eq!(
        f.set(&[t], &[1.0]),
        ERR,
        "a fixed parameter after initialisation"
    );
    assert_eq!(f.serialize(), before);
    // The declared interval is the core's.
    for (name, q) in [
        ("openings", suspension::domain::Quantity::Openings),
        ("tire_contact", suspension::domain::Quantity::Switch),
    ] {
        assert_eq!(VARIABLES[vr(name) as usize].bounds(), Some(q.bounds()));
    }
}

/// The bump samples as the core's sampled road.
fn bump_road(t: &[f64], x: &[f64]) -> SampledRoad {
    SampledRoad::new(t.to_vec(), x.to_vec(), "bump samples").unwrap()
}

/// The core's exact run over `steps` samples.
fn bump_opts(steps: usize) -> RunOptions {
    RunOptions {
        t_end: steps as f64 * H,
        dt: H,
        solver: SolverKind::Exact,
    }
}

#[test]
fn slack_tyre_lifts_off_as_the_core_does() {
    let steps = 400;
    let (t, x) = common::bump_samples(steps, H);
    let (road, opts) = (bump_road(&t, &x), bump_opts(steps));
    let model = ChangingStiffnessModel::default();
    let w = model.static_tire_load();
    let core = simulate_with_contact(
        &model,
        &road,
        &opts,
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap();
    let flying = core.airborne.iter().filter(|a| **a).count();
    assert!(
        flying > 5,
        "the road must lift the wheel off ({flying} samples)"
    );

    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[vr("tire_contact")], &[1.0]), OK);
    f.init();
    let slack = common::on_samples(&f, VR_X, (&t, &x), steps, outputs);
    let e = worst(&slack, &core.outputs).0;
    eprintln!("slack FMU vs core: {e:e} of peak, {flying} samples airborne");
    // Measured 1.5e-14 of peak with 217 of 401 samples airborne (the same core stepper; the
    // FMU interpolates the road as x0 + Δx·τ/h, the sampled road its own way, so the
    // bisections round differently); 1e-9 leaves room for rounding and nothing else.
    assert!(e <= 1e-9, "{e:e}");
    let i_tire = OUTPUTS.iter().position(|n| *n == "tire_force").unwrap();
    assert!(
        slack.iter().all(|o| o[i_tire] <= w * (1.0 + 1e-12)),
        "the slack tyre never pulls"
    );

    // The bonded default on the same road pulls (so the comparison above means something),
    // and is the core's bonded run.
    let g = Fmu::quarter_car(&api);
    g.init();
    let bonded = common::on_samples(&g, VR_X, (&t, &x), steps, outputs);
    assert!(bonded.iter().any(|o| o[i_tire] > 1.2 * w), "bonded pulls");
    let core_bonded = simulate(&model, &road, &opts, DamperControl::Fixed, None).unwrap();
    let e = worst(&bonded, &core_bonded.outputs).0;
    assert!(e <= 1e-12, "bonded {e:e}");
}

#[test]
fn a_slack_state_in_the_air_restores_bit_for_bit() {
    let steps = 400;
    let (t, x) = common::bump_samples(steps, H);
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[vr("tire_contact")], &[1.0]), OK);
    f.init();
    let model = ChangingStiffnessModel::default();
    let w = model.static_tire_load();
    let i_tire = OUTPUTS.iter().position(|n| *n == "tire_force").unwrap();
    // A few samples after the core's wheel left the road (before, the test saved at rest,
    // where tire_force is the static load too).
    let (road, opts) = (bump_road(&t, &x), bump_opts(steps));
    let core = simulate_with_contact(
        &model,
        &road,
        &opts,
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap();
    let up = core.airborne.iter().position(|a| *a).unwrap() + 3;
    common::assert_restores_in_the_air(&f, VR_X, (&t, &x), up, outputs, (i_tire, w));
}

#[test]
fn slack_model_exchange_has_derivatives_and_refuses_only_directional_derivatives() {
    // The contact switches are state events (tests/slack_events.rs); the Jacobian switches
    // with them, so directional derivatives are refused with a reason.
    let api = Fmi2::load();
    let f = Fmu::model_exchange(&api, &suspension_fmu::guids().0, "me");
    assert_eq!(f.set(&[vr("tire_contact")], &[1.0]), OK);
    f.init_me();
    let (s, dx) = f.derivatives(6);
    assert_eq!(s, OK);
    assert!(dx.iter().all(|v| *v == 0.0), "at rest: {dx:?}");
    let (s, _) = f.directional(&[vr("z")], &[VR_X], &[1.0]);
    assert_eq!(s, ERR);
    f.assert_error("directional derivatives");
}

/// The shock FMU on 3 Hz / 6 Hz mount motion (values and input derivatives) for 200 steps,
/// with the input c1 at `c1_input` (changed to 275 half-way), against the core element with
/// damper `c1` the whole run: the largest |FMU − core| over the six outputs relative to each
/// one's peak.
fn shock_against_core(f: &Fmu, c1_input: f64, c1: f64) -> f64 {
    use suspension::shock::{ChangingStiffnessShock, MountMotion, ShockParams};
    use suspension_fmu::shock::{VR_C1 as SHOCK_C1, VR_FIRST_OUTPUT};
    assert_eq!(f.set(&[SHOCK_C1], &[c1_input]), OK);
    let mut core = ChangingStiffnessShock::new(ShockParams::default(), c1).unwrap();
    core.settle();
    let (mut fmu, mut reference) = (Vec::new(), Vec::new());
    let w = 2.0 * std::f64::consts::PI * 3.0;
    for k in 0..200 {
        if k == 100 {
            assert_eq!(f.set(&[SHOCK_C1], &[275.0]), OK);
        }
        let t = k as f64 * H;
        let m = MountMotion {
            x_chassis: 0.01 * (w * t).sin(),
            v_chassis: 0.01 * w * (w * t).cos(),
            x_wheel: 0.02 * (2.0 * w * t).sin(),
            v_wheel: 0.04 * w * (2.0 * w * t).cos(),
        };
        let vrs = [1, 2, 3, 4];
        assert_eq!(
            f.set(&vrs, &[m.x_chassis, m.v_chassis, m.x_wheel, m.v_wheel]),
            OK
        );
        core.set_mounts(m).unwrap();
        assert_eq!(f.step(t, H), OK, "{:?}", f.errors());
        core.advance(H, m).unwrap();
        let (s, o) = f.get(&(VR_FIRST_OUTPUT..VR_FIRST_OUTPUT + 6).collect::<Vec<_>>());
        assert_eq!(s, OK);
        fmu.push(o);
        let c = core.outputs();
        reference.push([
            c.f_chassis,
            c.f_wheel,
            c.z1,
            c.z1_dot,
            c.damper_force,
            c.travel,
        ]);
    }
    (0..6)
        .map(|j| {
            let peak = reference.iter().fold(0.0f64, |p, r| p.max(r[j].abs()));
            fmu.iter()
                .zip(&reference)
                .fold(0.0f64, |e, (a, b)| e.max((a[j] - b[j]).abs()))
                / peak.max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max)
}

#[test]
fn shock_openings_sets_table_2_c1_and_the_input_is_ignored() {
    // The Shock FMU's `openings` as the quarter car's: Table 2's c1 (typed from the paper)
    // for the whole run, whatever the input c1 says; 0 (the default) is the input. The FMU
    // steps the core element itself: tolerance 1e-12 of each output's peak (measured 0).
    let api = Fmi2::load();
    let vr_openings = suspension_fmu::shock::VR_OPENINGS;
    for (n, c1) in TABLE_2 {
        let f = Fmu::shock(&api);
        assert_eq!(f.set(&[vr_openings], &[n]), OK);
        f.init();
        let e = shock_against_core(&f, 50.0, c1);
        assert!(e <= 1e-12, "openings {n}: {e:e}");
        // And the input's c1 would differ: the comparison can fail.
        let g = Fmu::shock(&api);
        g.init();
        assert!(shock_against_core(&g, 50.0, c1) > 1e-3, "openings {n}");
        // Nothing depends on the ignored input: its directional derivatives are 0 (and not
        // without openings).
        use suspension_fmu::shock::{VR_C1 as SHOCK_C1, VR_FIRST_OUTPUT};
        let outs: Vec<u32> = (VR_FIRST_OUTPUT..VR_FIRST_OUTPUT + 6).collect();
        let (s, d) = f.directional(&outs, &[SHOCK_C1], &[1.0]);
        assert_eq!(s, OK);
        assert!(d.iter().all(|v| *v == 0.0), "{d:?}");
        let (s, d) = g.directional(&outs, &[SHOCK_C1], &[1.0]);
        assert_eq!(s, OK);
        assert!(d.iter().any(|v| *v != 0.0), "{d:?}");
        // A state taken with openings restores to the same run.
        let saved = f.serialize();
        assert_eq!(f.restore(&saved), OK, "{:?}", f.errors());
        assert_eq!(f.serialize(), saved);
    }
    // Not a Table 2 count, or after initialisation: refused, nothing changed.
    let f = Fmu::shock(&api);
    let before = f.serialize();
    for v in [3.0, 2.5, 12.0, f64::NAN] {
        assert_eq!(f.set(&[vr_openings], &[v]), ERR, "{v}");
        assert_eq!(f.serialize(), before);
    }
    f.init();
    let before = f.serialize();
    assert_eq!(f.set(&[vr_openings], &[4.0]), ERR);
    assert_eq!(f.serialize(), before);
}
