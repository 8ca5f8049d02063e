//! The native and FMU backends give the same rig trajectories.

mod common;

use common::{fmu_rig, native_rig};
use suspension::road::{Bump, Sine, Step};
use suspension_rapier::{
    FmuError, FmuShock, FmuShockOptions, MountMotion, NativeShock, PluginError, RigSample,
    ShockBackend, ShockParams,
};

/// Runs one road with both backends at a step.
type Pair = dyn Fn(f64) -> (Vec<RigSample>, Vec<RigSample>);

fn max_diff(a: &[RigSample], b: &[RigSample]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            [
                (x.z - y.z).abs(),
                (x.y - y.y).abs(),
                (x.z1 - y.z1).abs(),
                (x.travel - y.travel).abs(),
            ]
            .into_iter()
            .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn same_trajectories_to_1e_9() {
    for dt in [1e-3, 1.0 / 60.0] {
        let cases: Vec<(&str, Box<Pair>)> = vec![
            (
                "step",
                Box::new(|dt| {
                    (
                        native_rig(Step::default(), dt).run(2.0).unwrap(),
                        fmu_rig(Step::default(), dt).run(2.0).unwrap(),
                    )
                }),
            ),
            (
                "sine 8 Hz",
                Box::new(|dt| {
                    let s = Sine {
                        amplitude: 0.01,
                        frequency: 8.0,
                    };
                    (
                        native_rig(s, dt).run(2.0).unwrap(),
                        fmu_rig(s, dt).run(2.0).unwrap(),
                    )
                }),
            ),
            (
                "bump (lift-off)",
                Box::new(|dt| {
                    (
                        native_rig(Bump::default(), dt).run(2.0).unwrap(),
                        fmu_rig(Bump::default(), dt).run(2.0).unwrap(),
                    )
                }),
            ),
        ];
        for (name, run) in cases {
            let (a, b) = run(dt);
            assert_eq!(a.len(), b.len());
            let d = max_diff(&a, &b);
            println!("{name} dt={dt:.6}: max |native − FMU| = {d:.3e} m");
            assert!(
                d <= 1e-9,
                "{name} dt={dt}: native and FMU differ by {d:e} m"
            );
        }
    }
}

#[test]
fn damper_changes_at_run_time_in_both_backends() {
    let mut a = native_rig(Step::default(), 1e-3);
    let mut b = fmu_rig(Step::default(), 1e-3);
    let mut c = native_rig(Step::default(), 1e-3);
    let c1 = suspension::c1_for_openings(4).unwrap();
    let (mut backends, mut effect) = (0.0f64, 0.0f64);
    for k in 0..1000 {
        if k == 200 {
            a.set_c1(c1).unwrap();
            b.set_c1(c1).unwrap();
        }
        a.step().unwrap();
        b.step().unwrap();
        c.step().unwrap();
        let (sa, sb, sc) = (a.sample(), b.sample(), c.sample());
        backends = backends.max((sa.z - sb.z).abs());
        effect = effect.max((sa.z - sc.z).abs());
    }
    println!("c1 → {c1}: native vs FMU {backends:.3e} m, effect on z {effect:.3e} m");
    assert!(
        backends < 1e-9,
        "backends differ after a c1 change by {backends:e} m"
    );
    assert!(effect > 1e-5, "changing c1 had no effect");
}

/// An fmi2Error is propagated with the FMU's logged message, and the instance is refused from
/// then on (FMI 2.0). A strut checks a c1 before its backend sees it (`Strut::set_c1`: a
/// refused change changes nothing), so the FMU is called directly for the error; through the
/// rig the same c1 is refused by the core's check and the rig goes on.
#[test]
fn fmi2_error_is_propagated_with_the_logged_message() {
    let mut shock = load_shock();
    let err = shock.set_c1(-1.0).unwrap_err().to_string();
    println!("{err}");
    assert!(err.contains("fmi2SetReal returned fmi2Error: "), "{err}");
    // The FMU's own logged message, category and reason.
    assert!(
        err.contains("logStatusError") && err.contains("`c1` = -1") && err.contains("outside"),
        "no logged message: {err}"
    );
    // FMI 2.0: after fmi2Error only fmi2SetFMUstate, fmi2Reset or fmi2FreeInstance: refused
    // from now on, and dropped cleanly.
    let m = moved(shock.mounts(), 1e-4);
    let err = shock.advance(1e-3, m).unwrap_err();
    assert!(
        matches!(err, PluginError::Fmu(FmuError::Terminated)),
        "after fmi2Error: {err}"
    );
    let mut rig = fmu_rig(Step::default(), 1e-3);
    let err = rig.set_c1(-1.0).unwrap_err().to_string();
    assert!(err.contains("damper coefficient"), "{err}");
    rig.step().unwrap();
}

fn load_shock() -> FmuShock {
    FmuShock::load(
        &common::shock_fmu_path(),
        ShockParams::default(),
        2239.2128,
        &FmuShockOptions::default(),
    )
    .unwrap()
}

fn moved(m: MountMotion, dx: f64) -> MountMotion {
    MountMotion {
        x_wheel: m.x_wheel + dx,
        v_wheel: dx / 1e-3,
        ..m
    }
}

#[test]
fn fmi2_do_step_error_is_propagated_and_the_instance_recovers_by_restore_or_reset() {
    let mut shock = load_shock();
    let mut native = NativeShock::new(ShockParams::default(), 2239.2128).unwrap();
    for b in [&mut shock as &mut dyn ShockBackend, &mut native] {
        let m = moved(b.mounts(), 1e-4);
        b.advance(1e-3, m).unwrap();
        b.save().unwrap();
    }
    // A step backwards in time: the inputs are accepted, fmi2DoStep refuses.
    let before = (shock.outputs(), shock.time());
    let err = shock
        .advance(-1e-3, shock.mounts())
        .unwrap_err()
        .to_string();
    println!("{err}");
    assert!(err.contains("fmi2DoStep returned fmi2Error: "), "{err}");
    assert!(
        err.contains("logStatusError") && err.contains("communicationStepSize -0.001"),
        "no logged message: {err}"
    );
    assert!(shock.failed());
    // What the backend reports is what it was before the failed call.
    assert_eq!((shock.outputs(), shock.time()), before);
    let next = moved(shock.mounts(), 1e-4);
    for r in [
        shock.advance(1e-3, next),
        shock.set_c1(1000.0),
        shock.save(),
    ] {
        assert!(
            matches!(r, Err(PluginError::Fmu(FmuError::Terminated))),
            "{r:?}"
        );
    }
    // fmi2SetFMUstate recovers: the FMU continues exactly like the native backend.
    shock.restore().unwrap();
    native.restore().unwrap();
    assert!(!shock.failed());
    for b in [&mut shock as &mut dyn ShockBackend, &mut native] {
        b.advance(1e-3, next).unwrap();
    }
    let (a, b) = (shock.outputs(), native.outputs());
    assert!(
        (a.f_wheel - b.f_wheel).abs() < 1e-9 && (a.z1 - b.z1).abs() < 1e-15,
        "{a:?} vs {b:?}"
    );

    // A NaN mount is refused with the FMU's reason, and fmi2Reset recovers.
    let mut bad = shock.mounts();
    bad.v_wheel = f64::NAN;
    let err = shock.advance(1e-3, bad).unwrap_err().to_string();
    println!("{err}");
    assert!(
        err.contains("returned fmi2Error: ")
            && err.contains("logStatusError")
            && err.contains("NaN"),
        "{err}"
    );
    assert!(shock.failed());
    shock.reset(2239.2128).unwrap();
    assert!(!shock.failed());
    assert_eq!(shock.time(), 0.0);
    let fresh = load_shock();
    assert_eq!(shock.outputs(), fresh.outputs());
    shock.advance(1e-3, moved(shock.mounts(), 1e-4)).unwrap();
}

/// A 2 kg wheel makes the strut stiff for it at 1/60 s (with Table 1 the strut's stiffness
/// number stays below 1 and it runs explicit): its implicit motor path (θ > 0, probing the
/// end-of-step force every step) is used, stable, and the same in both backends.
#[test]
fn light_wheel_uses_the_implicit_strut_in_both_backends() {
    let p = suspension::ChangingStiffnessParams {
        m2: 2.0,
        ..suspension::ChangingStiffnessParams::default()
    };
    for dt in [1e-3, 1.0 / 60.0] {
        let mut a = common::native_rig_with(p, Step::default(), dt);
        let mut b = common::fmu_rig_with(p, Step::default(), dt);
        let (sa, sb) = (a.run(2.0).unwrap(), b.run(2.0).unwrap());
        let theta = a.set.strut(a.strut()).unwrap().implicitness();
        let d = max_diff(&sa, &sb);
        let reference = common::core_series_with(p, &Step::default(), dt, 2.0, "z");
        let (rms, peak) = common::rms_error(&sa, &reference);
        println!(
            "m2 = 2 kg, dt {dt:.6}: strut θ = {theta:.3}, native vs FMU {d:.3e} m, \
             RMS error vs core {:.3} % of peak",
            100.0 * rms / peak
        );
        assert!(d <= 1e-9, "dt {dt}: backends differ by {d:e} m");
        assert!(rms / peak < 0.2, "dt {dt}: unstable or far off ({rms} m)");
        if dt > 0.01 {
            assert!(theta > 0.0, "the strut stayed explicit at 1/60 s");
        }
    }
}
