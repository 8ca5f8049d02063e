//! Every way an importer sets the damper c1 of the quarter-car FMU, through the C ABI of the
//! built library: before initialisation (before and after fmi2SetupExperiment), during
//! initialisation, between steps, and as a schedule of several changes; each run compared,
//! output by output (looked up by name), with the core's `suspension::simulate` given the same
//! c1 schedule on the same 0.01 m road step. Then the misuse of c1: each refused call must return
//! fmi2Error and leave the instance unchanged, byte for byte in its serialized state, and the run
//! must go on as if it had not been made.
//!
//! Tolerance: 1e-12 of each output's peak. The FMU steps the core's own solver, so the runs
//! agree bit for bit (measured: 0 difference in every run here); the bound leaves room for a
//! different order of the same floating-point operations (rounding, ~1e-16 per step over 600
//! steps) and is nine orders below what an ignored c1 changes (2239 against 550 N·s/m changes
//! z by ~30 % of its peak).

mod common;

use common::{Fmi2, Fmu, ERR, OK};
use suspension::road::Step;
use suspension::{
    simulate, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, Outputs, RunOptions,
    SolverKind, Trajectory,
};
use suspension_fmu::fmi2::Fmi2Status;
use suspension_fmu::quarter_car::{VARIABLES, VR_C1, VR_FIRST_PARAMETER, VR_X};

const H: f64 = 1e-3;
const STEPS: usize = 600;
const TOL: f64 = 1e-12;
/// Table 2, typed from the paper.
const C1_2: f64 = 2239.2128;
const C1_4: f64 = 1700.0;
const C1_6: f64 = 1000.0;
const C1_8: f64 = 550.0;
const C1_10: f64 = 330.0;

/// The value reference of the variable called `name`.
fn vr(name: &str) -> u32 {
    VARIABLES
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("the quarter-car FMU has no variable {name}")) as u32
}

/// The outputs by name, from the core's named fields.
fn named(o: &Outputs) -> [(&'static str, f64); 12] {
    [
        ("z", o.z),
        ("z_dot", o.z_dot),
        ("z_ddot", o.z_ddot),
        ("y", o.y),
        ("y_dot", o.y_dot),
        ("z1", o.z1),
        ("z1_dot", o.z1_dot),
        ("travel", o.travel),
        ("damper_force", o.damper_force),
        ("spring1_force", o.spring1_force),
        ("spring2_force", o.spring2_force),
        ("tire_force", o.tire_force),
    ]
}

fn fmu_outputs(f: &Fmu) -> Vec<(&'static str, f64)> {
    let names = named(&Outputs::default()).map(|(n, _)| n);
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let (s, v) = f.get(&vrs);
    assert_eq!(s, OK, "fmi2GetReal of the outputs");
    names.into_iter().zip(v).collect()
}

/// The core's run: Table 1 with `params` and the c1 `schedule` over a 0.01 m step at t = 0.
fn core(params: ChangingStiffnessParams, schedule: &[(f64, f64)]) -> Trajectory {
    let opts = RunOptions {
        t_end: STEPS as f64 * H,
        dt: H,
        solver: SolverKind::Exact,
    };
    let model = ChangingStiffnessModel::new(params);
    simulate(
        &model,
        &Step::default(),
        &opts,
        DamperControl::Schedule(schedule.to_vec()),
        None,
    )
    .unwrap()
}

/// Records the FMU's outputs at every sample, like a [`Trajectory`].
struct Recorder {
    rows: Vec<Vec<(&'static str, f64)>>,
}

/// Drives an initialised FMU over the road step: x = 0.01 from t = 0 (set once, before the first
/// step), `before_step(k)` called before each step k, outputs recorded at t = 0 and after each
/// step.
fn drive(f: &Fmu, mut before_step: impl FnMut(usize)) -> Recorder {
    assert_eq!(f.set(&[VR_X], &[0.01]), OK, "road step");
    let mut rows = vec![fmu_outputs(f)];
    for k in 0..STEPS {
        before_step(k);
        assert_eq!(f.step(k as f64 * H, H), OK, "step {k}");
        rows.push(fmu_outputs(f));
    }
    Recorder { rows }
}

/// Largest |FMU − core| / peak |core| over the run, per output.
fn compare(what: &str, got: &Recorder, want: &Trajectory) -> f64 {
    assert_eq!(got.rows.len(), want.outputs.len(), "{what}: samples");
    let mut err = [0.0f64; 12];
    let mut peak = [0.0f64; 12];
    for (row, o) in got.rows.iter().zip(&want.outputs) {
        for (i, ((n, a), (m, b))) in row.iter().zip(named(o)).enumerate() {
            assert_eq!(*n, m);
            err[i] = err[i].max((a - b).abs());
            peak[i] = peak[i].max(b.abs());
        }
    }
    let mut worst: f64 = 0.0;
    for (i, (n, _)) in named(&want.outputs[0]).iter().enumerate() {
        let e = err[i] / peak[i].max(f64::MIN_POSITIVE);
        assert!(
            e <= TOL,
            "{what}: {n} differs from the core by {e:e} of its peak (bound {TOL:e})"
        );
        worst = worst.max(e);
    }
    eprintln!("{what}: worst {worst:e}");
    worst
}

/// The runs of the core with a constant c1 differ enough for every check here to be meaningful.
#[test]
fn the_settings_compared_really_differ() {
    let a = core(ChangingStiffnessParams::default(), &[(0.0, C1_2)]);
    let b = core(ChangingStiffnessParams::default(), &[(0.0, C1_8)]);
    let za = a.series("z");
    let zb = b.series("z");
    let peak = za.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = za
        .iter()
        .zip(&zb)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(diff > 0.05 * peak, "2 vs 8 openings: {diff:e} of {peak:e}");
}

#[test]
fn c1_set_before_setup_experiment() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[VR_C1], &[C1_8]), OK);
    f.init();
    assert_eq!(f.get(&[VR_C1]).1, vec![C1_8]);
    let run = drive(&f, |_| {});
    compare(
        "c1 = 550 before setup",
        &run,
        &core(Default::default(), &[(0.0, C1_8)]),
    );
}

#[test]
fn c1_set_after_setup_before_initialisation() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.set(&[VR_C1], &[C1_10]), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    let run = drive(&f, |_| {});
    compare(
        "c1 = 330 after setup",
        &run,
        &core(Default::default(), &[(0.0, C1_10)]),
    );
}

#[test]
fn c1_set_during_initialisation() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.set(&[VR_C1], &[C1_6]), OK);
    assert_eq!(f.get(&[VR_C1]).1, vec![C1_6]);
    assert_eq!(f.exit(), OK);
    let run = drive(&f, |_| {});
    compare(
        "c1 = 1000 during initialisation",
        &run,
        &core(Default::default(), &[(0.0, C1_6)]),
    );
}

#[test]
fn c1_set_before_and_changed_during_initialisation_the_last_wins() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[VR_C1], &[C1_10]), OK);
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.set(&[VR_C1], &[C1_4]), OK);
    assert_eq!(f.exit(), OK);
    let run = drive(&f, |_| {});
    compare(
        "c1 330 then 1700",
        &run,
        &core(Default::default(), &[(0.0, C1_4)]),
    );
}

#[test]
fn c1_and_every_parameter_set_before_initialisation() {
    // Non-default parameters, each moved by a different factor, and c1 with them.
    let p = ChangingStiffnessParams {
        m1: 260.0,
        m2: 15.0,
        m3: 2.5,
        k1: 7000.0,
        k2: 30000.0,
        k3: 300000.0,
        c1: 800.0,
        c2: 400.0,
    };
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    let names = ["m1", "m2", "m3", "k1", "k2", "k3", "c2", "c1"];
    let vals = [p.m1, p.m2, p.m3, p.k1, p.k2, p.k3, p.c2, p.c1];
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    assert_eq!(f.set(&vrs, &vals), OK);
    f.init();
    assert_eq!(f.get(&vrs).1, vals.to_vec());
    let run = drive(&f, |_| {});
    compare("all parameters and c1", &run, &core(p, &[(0.0, p.c1)]));
}

#[test]
fn c1_and_parameters_set_during_initialisation() {
    let p = ChangingStiffnessParams {
        k2: 49050.0 * 1.01,
        c1: C1_4,
        ..Default::default()
    };
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.set(&[vr("k2"), VR_C1], &[p.k2, p.c1]), OK);
    assert_eq!(f.exit(), OK);
    let run = drive(&f, |_| {});
    compare("k2 × 1.01 and c1 in init", &run, &core(p, &[(0.0, p.c1)]));
}

#[test]
fn c1_set_between_steps() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    let run = drive(&f, |k| {
        if k == 200 {
            assert_eq!(f.set(&[VR_C1], &[C1_10]), OK);
        }
    });
    compare(
        "c1 → 330 at 0.2 s",
        &run,
        &core(Default::default(), &[(0.0, C1_2), (0.2, C1_10)]),
    );
}

#[test]
fn c1_as_a_schedule_of_changes() {
    // Set before initialisation, then changed five times between steps, the last back to the
    // first value, one change on two consecutive steps.
    let schedule = [
        (0.0, C1_4),
        (0.05, C1_8),
        (0.051, C1_10),
        (0.15, C1_2),
        (0.3, C1_6),
        (0.45, C1_4),
    ];
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[VR_C1], &[schedule[0].1]), OK);
    f.init();
    let run = drive(&f, |k| {
        if let Some(&(_, c)) = schedule[1..]
            .iter()
            .find(|(t, _)| (t / H).round() as usize == k)
        {
            assert_eq!(f.set(&[VR_C1], &[c]), OK);
        }
    });
    compare("c1 schedule", &run, &core(Default::default(), &schedule));
}

#[test]
fn c1_set_between_steps_survives_a_state_round_trip() {
    // An importer that rolls back: the c1 in force is part of the FMU state.
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    let mut saved = Vec::new();
    let run = drive(&f, |k| {
        if k == 100 {
            assert_eq!(f.set(&[VR_C1], &[C1_8]), OK);
            saved = f.serialize();
        }
        if k == 300 {
            // Change it, then go back to the state saved at 0.1 s (c1 = 550) and replay to here.
            assert_eq!(f.set(&[VR_C1], &[C1_2]), OK);
            assert_eq!(f.restore(&saved), OK);
            assert_eq!(f.get(&[VR_C1]).1, vec![C1_8]);
            for j in 100..300 {
                assert_eq!(f.step(j as f64 * H, H), OK);
            }
        }
    });
    compare(
        "c1 → 550 at 0.1 s, restored",
        &run,
        &core(Default::default(), &[(0.0, C1_2), (0.1, C1_8)]),
    );
}

// ---- misuse: refused, and nothing changes ------------------------------------------------

/// Asserts a refused call: fmi2Error, a logged reason containing `needle`, and the serialized
/// state byte for byte as it was.
fn refused(f: &Fmu, what: &str, status: Fmi2Status, needle: &str, before: &[u8]) {
    assert_eq!(status, ERR, "{what}: must be refused");
    f.assert_error(needle);
    assert_eq!(f.serialize(), before, "{what}: the instance changed");
}

/// c1 values an importer must not be able to set: negative (even the smallest), not a number,
/// infinite. (Whether c1 = 0 is allowed is the model description's choice, not tested here.)
const BAD_C1: [f64; 5] = [-1.0, -1e-300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

#[test]
fn bad_c1_between_steps_is_refused_and_the_run_goes_on_unchanged() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    let k2 = vr("k2");
    let run = drive(&f, |k| {
        if k == 150 {
            assert_eq!(f.set(&[VR_C1], &[C1_8]), OK);
        }
        if k == 250 {
            let before = f.serialize();
            for bad in BAD_C1 {
                let s = f.set(&[VR_C1], &[bad]);
                refused(&f, &format!("c1 = {bad}"), s, "`c1`", &before);
            }
            // A good c1 in the same call as a bad value, an unknown reference, an output or a
            // fixed parameter: nothing of the call is applied.
            let s = f.set(&[VR_C1, VR_X], &[C1_10, f64::NAN]);
            refused(&f, "c1 with x = NaN", s, "`x`", &before);
            let s = f.set(&[VR_C1, 99], &[C1_10, 0.0]);
            refused(
                &f,
                "c1 with vr 99",
                s,
                "unknown value reference 99",
                &before,
            );
            let s = f.set(&[VR_C1, vr("z")], &[C1_10, 0.0]);
            refused(&f, "c1 with the output z", s, "is an output", &before);
            let s = f.set(&[VR_C1, k2], &[C1_10, 50000.0]);
            refused(&f, "c1 with k2 after init", s, "fixed parameter", &before);
            let s = f.set(&[k2, VR_C1], &[50000.0, C1_10]);
            refused(&f, "k2 then c1 after init", s, "fixed parameter", &before);
            // A c1 derivative that would take c1 through zero within the step: the step is
            // refused (the derivative itself is accepted) and nothing changes.
            let d = f.der(&[VR_C1], &[-1e7]);
            assert_eq!(d, OK);
            let with_der = f.serialize();
            let s = f.step(k as f64 * H, H);
            refused(&f, "step with c1 ramping below 0", s, "c1", &with_der);
            assert_eq!(f.der(&[VR_C1], &[0.0]), OK);
            assert_eq!(f.serialize(), before, "derivative back to 0");
        }
    });
    compare(
        "c1 550 at 0.15 s, refused calls at 0.25 s",
        &run,
        &core(Default::default(), &[(0.0, C1_2), (0.15, C1_8)]),
    );
}

#[test]
fn bad_c1_before_and_during_initialisation_is_refused_and_changes_nothing() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    // Before setup.
    assert_eq!(f.set(&[VR_C1], &[C1_6]), OK);
    let before = f.serialize();
    for bad in BAD_C1 {
        let s = f.set(&[VR_C1], &[bad]);
        refused(&f, &format!("c1 = {bad} before setup"), s, "`c1`", &before);
    }
    let s = f.set(&[VR_C1, vr("m1")], &[C1_10, 0.0]);
    refused(&f, "c1 with m1 = 0 before setup", s, "`m1`", &before);
    // During initialisation.
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter(), OK);
    let before = f.serialize();
    for bad in BAD_C1 {
        let s = f.set(&[VR_C1], &[bad]);
        refused(&f, &format!("c1 = {bad} in init"), s, "`c1`", &before);
    }
    let s = f.set(&[VR_C1, vr("k3")], &[C1_10, -1.0]);
    refused(&f, "c1 with k3 < 0 in init", s, "`k3`", &before);
    let s = f.set(&[VR_C1, 99], &[C1_10, 1.0]);
    refused(
        &f,
        "c1 with vr 99 in init",
        s,
        "unknown value reference 99",
        &before,
    );
    assert_eq!(f.exit(), OK);
    let run = drive(&f, |_| {});
    compare(
        "c1 = 1000 kept through refused calls",
        &run,
        &core(Default::default(), &[(0.0, C1_6)]),
    );
}

#[test]
fn c1_cannot_be_set_after_terminate_and_nothing_changes() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    drive(&f, |k| {
        if k == 10 {
            assert_eq!(f.set(&[VR_C1], &[C1_8]), OK);
        }
    });
    unsafe { assert_eq!((api.fmi2Terminate)(f.c), OK) };
    let before = f.serialize();
    let s = f.set(&[VR_C1], &[C1_10]);
    refused(
        &f,
        "c1 after terminate",
        s,
        "Illegal call sequence",
        &before,
    );
    let s = f.der(&[VR_C1], &[1.0]);
    refused(
        &f,
        "c1 derivative after terminate",
        s,
        "Illegal call sequence",
        &before,
    );
    assert_eq!(f.get(&[VR_C1]).1, vec![C1_8]);
}

#[test]
fn first_parameter_reference_is_m1() {
    // The value references this file looks up by name agree with the crate's constants.
    assert_eq!(vr("m1"), VR_FIRST_PARAMETER);
    assert_eq!(vr("c1"), VR_C1);
    assert_eq!(vr("x"), VR_X);
}
