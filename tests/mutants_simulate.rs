//! Mutation-testing kills for `src/simulate.rs` (see `docs/mutants-rest.md`): the damper
//! schedule's switching rule, the run's sample grid and progress reports, and the trajectory's
//! accessors and CSV, each against values stated here, not computed by the code checked.

use suspension::road::Step;
use suspension::{
    simulate, ChangingStiffnessModel, DamperControl, Outputs, PassiveModel, RunOptions, SolverKind,
    Trajectory, OUTPUT_NAMES,
};

fn opts(t_end: f64, dt: f64) -> RunOptions {
    RunOptions {
        t_end,
        dt,
        solver: SolverKind::Exact,
    }
}

/// A schedule applies the entry whose "from" time has come; a time short of it by less than
/// 1e-12 s (a grid time k·dt off by rounding) counts as come; before the first entry, the
/// model's own coefficient. Fixed is the model's coefficient, a callback what it returns.
#[test]
fn damper_control_values_follow_the_documented_rule() {
    let out = Outputs::default();
    let own = 777.0;
    let mut s = DamperControl::Schedule(vec![(0.25, 1000.0), (0.5, 2000.0)]);
    for (t, want) in [
        (0.0, own),
        (0.25 - 2e-12, own),
        (0.25 - 0.5e-12, 1000.0),
        (0.25, 1000.0),
        (0.4999, 1000.0),
        // 2e-12 s early: not yet.
        (0.5 - 2e-12, 1000.0),
        // 0.5e-12 s early: within the rounding allowance.
        (0.5 - 0.5e-12, 2000.0),
        (0.5, 2000.0),
        (3.0, 2000.0),
    ] {
        assert_eq!(
            s.value_at(own, t, &out).unwrap(),
            want,
            "schedule at t = {t:e}"
        );
    }
    assert_eq!(
        DamperControl::Fixed.value_at(1234.5, 7.0, &out).unwrap(),
        1234.5
    );
    let mut cb = DamperControl::Callback(Box::new(|t, o| 100.0 * t + o.z));
    let o = Outputs {
        z: 3.0,
        ..Outputs::default()
    };
    assert_eq!(cb.value_at(own, 2.0, &o).unwrap(), 203.0);
}

/// A semi-active controller's refusal of its readings is `value_at`'s error (not a NaN the
/// caller must check), naming the reading and the time; a good reading after it still works.
#[test]
fn a_controllers_refusal_is_an_error_naming_the_reading_and_the_time() {
    use suspension::control::SemiActive;
    let mut c = DamperControl::from(SemiActive::skyhook(2000.0).unwrap());
    let bad = Outputs {
        z_dot: f64::NAN,
        ..Outputs::default()
    };
    let e = c.value_at(777.0, 2.5, &bad).unwrap_err().to_string();
    assert!(
        e.contains("sensors.z_dot") && e.contains("t = 2.5 s"),
        "{e}"
    );
    let e = c.coefficient_at(777.0, 2.5, &bad).unwrap_err().to_string();
    assert!(
        e.contains("sensors.z_dot") && e.contains("t = 2.5 s"),
        "{e}"
    );
    // At rest skyhook asks for its floor, Table 2's least c1.
    assert_eq!(
        c.value_at(777.0, 2.5, &Outputs::default()).unwrap(),
        suspension::control::C1_MIN
    );
}

/// A run of n steps has n + 1 samples at k·dt (to rounding, ≤ 1 ulp of t measured 0), starting
/// from static equilibrium on x(0⁻); bad settings are refused before any work.
#[test]
fn samples_lie_on_the_grid_and_bad_settings_are_refused() {
    let model = PassiveModel::default();
    let road = Step {
        amplitude: 0.02,
        time: 0.0105,
    };
    let traj = simulate(&model, &road, &opts(0.05, 1e-3), DamperControl::Fixed, None).unwrap();
    assert_eq!(traj.time.len(), 51);
    for series in [
        traj.outputs.len(),
        traj.road.len(),
        traj.damper.len(),
        traj.energy.len(),
        traj.airborne.len(),
    ] {
        assert_eq!(series, 51);
    }
    for (k, t) in traj.time.iter().enumerate() {
        assert!((t - k as f64 * 1e-3).abs() <= 1e-17, "t[{k}] = {t}");
    }
    // At rest before the step (t < 10.5 ms): every body on the road at 0.
    for k in 0..=10 {
        let o = &traj.outputs[k];
        assert_eq!((o.z, o.y, traj.road[k]), (0.0, 0.0, 0.0), "sample {k}");
    }
    assert_eq!(traj.road[11], 0.02);
    assert!(traj.outputs[50].y > 0.0);
    assert!(traj.damper.iter().all(|&c| c == model.params.c4));
    for bad in [opts(0.05, 0.0), opts(0.05, 0.1), opts(-1.0, 1e-3)] {
        assert!(simulate(&model, &road, &bad, DamperControl::Fixed, None).is_err());
    }
}

/// A schedule (or a callback) changes the damper from its time on: until then the run is the
/// constant run bit for bit, afterwards it is not.
#[test]
fn a_schedule_takes_effect_at_its_time() {
    let model = ChangingStiffnessModel::default().with_damper(2000.0);
    let road = Step::default();
    let o = opts(0.5, 1e-3);
    let constant = simulate(&model, &road, &o, DamperControl::Fixed, None).unwrap();
    let sched = simulate(
        &model,
        &road,
        &o,
        DamperControl::Schedule(vec![(0.0, 2000.0), (0.2, 300.0)]),
        None,
    )
    .unwrap();
    let cb = simulate(
        &model,
        &road,
        &o,
        DamperControl::Callback(Box::new(|t, _| if t < 0.2 - 1e-9 { 2000.0 } else { 300.0 })),
        None,
    )
    .unwrap();
    for run in [&sched, &cb] {
        for k in 0..=200 {
            assert_eq!(run.outputs[k], constant.outputs[k], "sample {k}");
        }
        assert_eq!(run.damper[150], 2000.0);
        assert_eq!(run.damper[300], 300.0);
        // c1 from 2000 to 300 N·s/m for 0.3 s changes z by far more than rounding.
        assert!((run.outputs[500].z - constant.outputs[500].z).abs() > 1e-6);
    }
}

/// About a hundred reports, at k/n for k a multiple of max(n/100, 1), the last 1.
#[test]
fn progress_reports_a_hundred_fractions() {
    let model = PassiveModel::default();
    for (t_end, steps, every) in [(1.0, 1000usize, 10usize), (0.05, 50, 1), (0.25, 250, 2)] {
        let mut seen = Vec::new();
        let mut p = |f: f64| seen.push(f);
        simulate(
            &model,
            &Step::default(),
            &opts(t_end, 1e-3),
            DamperControl::Fixed,
            Some(&mut p),
        )
        .unwrap();
        let want: Vec<f64> = (1..=steps / every)
            .map(|i| (i * every) as f64 / steps as f64)
            .collect();
        assert_eq!(seen, want, "{steps} steps");
        assert_eq!(*seen.last().unwrap(), 1.0);
    }
}

/// `reserve` makes room in every series; `series` is the named output's column.
#[test]
fn trajectory_reserve_and_series() {
    let mut t = Trajectory::default();
    t.reserve(37);
    assert!(t.time.capacity() >= 37);
    assert!(t.outputs.capacity() >= 37);
    assert!(t.road.capacity() >= 37);
    assert!(t.damper.capacity() >= 37);
    assert!(t.energy.capacity() >= 37);
    assert!(t.airborne.capacity() >= 37);
    let traj = simulate(
        &ChangingStiffnessModel::default().with_damper(1000.0),
        &Step::default(),
        &opts(0.02, 1e-3),
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    for (j, name) in OUTPUT_NAMES.iter().enumerate() {
        let s = traj.series(name);
        assert_eq!(s.len(), traj.outputs.len());
        for (k, v) in s.iter().enumerate() {
            assert_eq!(
                v.to_bits(),
                traj.outputs[k].values()[j].to_bits(),
                "{name}[{k}]"
            );
        }
    }
    // Column by column the outputs differ (so a wrong column is seen).
    assert_ne!(traj.series("z"), traj.series("y"));
    assert_eq!(traj.series("z")[20], traj.outputs[20].z);
    assert_eq!(traj.series("tire_force")[20], traj.outputs[20].tire_force);
}

#[test]
#[should_panic(expected = "no output named wheel")]
fn series_of_an_unknown_name_panics() {
    Trajectory::default().series("wheel");
}

/// The CSV: a header `time,<outputs>`, one row per sample, times to 1e-9 s, every value
/// exactly (shortest round trip), −0 written as 0.
#[test]
fn csv_holds_every_sample_exactly() {
    let traj = simulate(
        &ChangingStiffnessModel::default().with_damper(1500.0),
        &Step::default(),
        &opts(0.03, 1e-3),
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    let mut buf = Vec::new();
    traj.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert_eq!(header, format!("time,{}", OUTPUT_NAMES.join(",")));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), traj.time.len());
    for (k, row) in rows.iter().enumerate() {
        let cells: Vec<f64> = row.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(cells.len(), 13);
        assert!((cells[0] - traj.time[k]).abs() <= 5e-10);
        for (j, v) in traj.outputs[k].values().iter().enumerate() {
            assert_eq!(cells[j + 1], *v, "row {k} column {}", OUTPUT_NAMES[j]);
        }
    }
    let zero = Trajectory {
        time: vec![0.0],
        outputs: vec![Outputs {
            z: -0.0,
            ..Outputs::default()
        }],
        ..Trajectory::default()
    };
    let mut buf = Vec::new();
    zero.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    assert!(!text.contains('-'), "{text}");
}

/// A road constant from t = 0 holds the car at rest: every sample the static equilibrium on
/// it (the step at 0 acts on a car already standing on it only if x(0⁻) differs).
#[test]
fn a_level_road_keeps_the_car_at_rest() {
    let model = ChangingStiffnessModel::default().with_damper(800.0);
    let road = Step {
        amplitude: 0.0,
        time: 0.0,
    };
    let traj = simulate(&model, &road, &opts(0.1, 1e-3), DamperControl::Fixed, None).unwrap();
    for o in &traj.outputs {
        assert_eq!((o.z, o.y, o.z1, o.z_dot), (0.0, 0.0, 0.0, 0.0));
    }
    assert!(traj.energy.iter().all(|&e| e == traj.energy[0]));
}

/// `T:C,T:C,…` parsed to the pairs typed here (spaces around items allowed); each malformed schedule refused with a message naming the option and the reason.
#[test]
fn schedules_parse_to_their_pairs_and_bad_ones_are_refused() {
    use suspension::simulate::parse_schedule;
    assert_eq!(
        parse_schedule("0:100, 0.5:2000 ,2.5:7").unwrap(),
        vec![(0.0, 100.0), (0.5, 2000.0), (2.5, 7.0)]
    );
    assert_eq!(parse_schedule("1.5:330").unwrap(), vec![(1.5, 330.0)]);
    for (bad, why) in [
        ("0:100,0:50", "times must increase"),
        ("0:100,0.2:5,0.1:9", "times must increase"),
        ("5", "is not T:C"),
        ("", "is not T:C"),
        ("nan:1", "c1-schedule"),
        ("0:1e80", "c1-schedule"),
        ("2e9:100", "c1-schedule"),
        ("0:-5", "c1-schedule"),
    ] {
        let err = parse_schedule(bad).unwrap_err();
        assert!(
            err.starts_with("c1-schedule") && err.contains(why),
            "{bad}: {err}"
        );
    }
}

/// A schedule handed to the library (not parsed) is checked as the CLI's is, before any work:
/// a NaN or negative coefficient, a time out of range, times that do not increase. A refused
/// run leaves the caller's trajectory as it was; the slack-tyre run refuses the same.
#[test]
fn a_library_schedule_is_checked_before_any_work() {
    use suspension::lift_off::{simulate_with_contact, TireContact};
    use suspension::road::Step;
    use suspension::simulate::simulate_into;
    use suspension::{ChangingStiffnessModel, DamperControl, RunOptions, SolverError, SolverKind};
    let model = ChangingStiffnessModel::default();
    let opts = RunOptions {
        t_end: 0.5,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let road = Step::default();
    let mut traj = suspension::simulate(&model, &road, &opts, DamperControl::Fixed, None).unwrap();
    let kept = traj.clone();
    for (bad, why) in [
        (vec![(0.0, f64::NAN)], "coefficient"),
        (vec![(0.0, -5.0)], "coefficient"),
        (vec![(0.0, 500.0), (f64::INFINITY, 600.0)], "time"),
        (vec![(0.2, 500.0), (0.1, 600.0)], "times must increase"),
        (vec![(0.2, 500.0), (0.2, 600.0)], "times must increase"),
    ] {
        for contact in [TireContact::Bonded, TireContact::Slack] {
            let e = simulate_with_contact(
                &model,
                &road,
                &opts,
                DamperControl::Schedule(bad.clone()),
                contact,
            )
            .unwrap_err();
            assert!(
                matches!(&e, SolverError::Param(_)) && e.to_string().contains(why),
                "{bad:?}: {e}"
            );
        }
        let e = simulate_into(
            &model,
            &road,
            &opts,
            DamperControl::Schedule(bad.clone()),
            None,
            &mut traj,
        )
        .unwrap_err();
        assert!(e.to_string().contains("c1_schedule"), "{e}");
        assert_eq!(traj.time, kept.time, "{bad:?}");
        assert_eq!(traj.outputs, kept.outputs, "{bad:?}");
    }
    // An empty schedule is the model's own coefficient, as documented.
    let empty =
        suspension::simulate(&model, &road, &opts, DamperControl::Schedule(vec![]), None).unwrap();
    assert_eq!(empty.outputs, kept.outputs);
}

/// `value_at` owns the damper domain, as the full car's `FullCarDamper::value_at` does: a
/// callback's or a schedule's value outside it (NaN, negative, beyond 1e6) is an error there,
/// not only in `coefficient_at` (before, `value_at` returned it unchecked).
#[test]
fn value_at_refuses_a_damper_outside_its_domain() {
    let out = Outputs::default();
    for bad in [f64::NAN, -1.0, f64::INFINITY, 1e80] {
        let mut cb = DamperControl::Callback(Box::new(move |_, _| bad));
        assert!(
            matches!(
                cb.value_at(1000.0, 0.0, &out),
                Err(suspension::SolverError::InvalidDamper(_))
            ),
            "{bad}"
        );
        assert!(cb.coefficient_at(1000.0, 0.0, &out).is_err(), "{bad}");
    }
    assert!(matches!(
        DamperControl::Fixed.value_at(-5.0, 0.0, &out),
        Err(suspension::SolverError::InvalidDamper(_))
    ));
}
