//! Shared helpers of the validation tests.
#![allow(dead_code)]

pub mod reference;

use std::sync::Arc;
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::road::Road;
use suspension::{
    ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, RunOptions, SolverKind,
};
use suspension_rapier::{NativeShock, QuarterCarRig, RigOptions, RigSample, RoadProfile};

/// The rig with the native backend on `road` at step `dt`.
pub fn native_rig<R: Road + 'static>(road: R, dt: f64) -> QuarterCarRig {
    native_rig_with(ChangingStiffnessParams::default(), road, dt)
}

/// The rig with parameters `p` and the native backend on `road` at step `dt`.
pub fn native_rig_with<R: Road + 'static>(
    p: ChangingStiffnessParams,
    road: R,
    dt: f64,
) -> QuarterCarRig {
    let opts = RigOptions {
        dt,
        ..RigOptions::default()
    };
    let backend = NativeShock::new(QuarterCarRig::shock_params(&p, opts.gravity), p.c1).unwrap();
    QuarterCarRig::new(&p, Box::new(backend), Arc::new(RoadProfile(road)), opts).unwrap()
}

/// The core's standalone quarter car's z on the same grid.
pub fn core_z(road: &dyn Road, dt: f64, t_end: f64) -> Vec<f64> {
    let p = ChangingStiffnessParams::default();
    core_series_with(p, road, dt, t_end, "z")
}

/// The core's standalone quarter car with parameters `p`: the series `name` on the grid. Its
/// tyre goes slack instead of pulling (`TireContact::Slack`), like the rig's: on the 0.01 m
/// step the wheel flies for about 20 ms.
pub fn core_series_with(
    p: ChangingStiffnessParams,
    road: &dyn Road,
    dt: f64,
    t_end: f64,
    name: &str,
) -> Vec<f64> {
    let model = ChangingStiffnessModel::new(p);
    let traj = simulate_with_contact(
        &model.with_damper(p.c1),
        road,
        &RunOptions {
            t_end,
            dt,
            solver: SolverKind::Exact,
        },
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap();
    traj.series(name)
}

/// RMS of the difference of the rig's z and `reference`, and the reference's peak |z|.
pub fn rms_error(rig: &[RigSample], reference: &[f64]) -> (f64, f64) {
    assert_eq!(rig.len(), reference.len(), "grids differ");
    let n = rig.len() as f64;
    let rms = (rig
        .iter()
        .zip(reference)
        .map(|(s, r)| (s.z - r).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    let peak = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (rms, peak)
}

/// The project's Shock FMU, or a panic telling how to build it.
pub fn shock_fmu_path() -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let p = suspension_rapier::FmuShock::default_path(&root);
    assert!(
        p.is_file(),
        "{} is missing: build it first with `cargo run --release -p suspension-fmu --bin package-fmu`",
        p.display()
    );
    p
}

/// The rig with the FMU backend on `road` at step `dt`.
pub fn fmu_rig<R: Road + 'static>(road: R, dt: f64) -> QuarterCarRig {
    fmu_rig_with(ChangingStiffnessParams::default(), road, dt)
}

/// The rig with parameters `p` and the FMU backend on `road` at step `dt`.
pub fn fmu_rig_with<R: Road + 'static>(
    p: ChangingStiffnessParams,
    road: R,
    dt: f64,
) -> QuarterCarRig {
    let opts = RigOptions {
        dt,
        ..RigOptions::default()
    };
    let backend = suspension_rapier::FmuShock::load(
        &shock_fmu_path(),
        QuarterCarRig::shock_params(&p, opts.gravity),
        p.c1,
        &suspension_rapier::FmuShockOptions::default(),
    )
    .unwrap();
    QuarterCarRig::new(&p, Box::new(backend), Arc::new(RoadProfile(road)), opts).unwrap()
}

/// A Table 1 corner of a car whose sprung mass is `sprung` (a quarter on each corner) with a
/// shock of mass `m3`: the shock, its preload what it carries at rest, (m1 + m3)·g, and the
/// vertical tyre, its static load (m1 + m2 + m3)·g.
pub fn table1_corner(sprung: f64, m3: f64) -> (NativeShock, suspension_rapier::TyreParams) {
    let p = ChangingStiffnessParams::default();
    let g = suspension_rapier::GRAVITY;
    let shock = NativeShock::new(
        suspension_rapier::ShockParams {
            m3,
            k1: p.k1,
            k2: p.k2,
            preload: (sprung / 4.0 + m3) * g,
        },
        p.c1,
    )
    .unwrap();
    let tyre = suspension_rapier::TyreParams {
        stiffness: p.k3,
        damping: p.c2,
        static_load: (sprung / 4.0 + p.m2 + m3) * g,
    };
    (shock, tyre)
}
