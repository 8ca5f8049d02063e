//! How many PGS sweeps the rig needs (one wheel on two motors, the strut's and the tyre's):
//! its sprung displacement against the core's standalone quarter car (as `rig_vs_core.rs`)
//! with 1, 2, 4 and 8 sweeps, at 1 ms and 1/60 s.

mod common;

use common::{core_z, rms_error};
use std::sync::Arc;
use suspension::road::{Bump, Road, Sine, Step};
use suspension::ChangingStiffnessParams;
use suspension_rapier::{NativeShock, QuarterCarRig, RigOptions, RoadProfile};

/// RMS z error against the core as a share of the reference's peak.
fn error<R: Road + Clone + 'static>(road: R, dt: f64, t_end: f64, sweeps: usize) -> f64 {
    let p = ChangingStiffnessParams::default();
    let opts = RigOptions {
        dt,
        pgs_iterations: sweeps,
        ..RigOptions::default()
    };
    let backend = NativeShock::new(QuarterCarRig::shock_params(&p, opts.gravity), p.c1).unwrap();
    let mut rig = QuarterCarRig::new(
        &p,
        Box::new(backend),
        Arc::new(RoadProfile(road.clone())),
        opts,
    )
    .unwrap();
    let samples = rig.run(t_end).unwrap();
    let (rms, peak) = rms_error(&samples, &core_z(&road, dt, t_end));
    rms / peak
}

/// Measured (plg5, % of peak; step / 8 Hz sine / bump):
/// - 1 ms: 8, 4 and 2 sweeps 0.14749 / 0.04233 / 0.00161, 1 sweep 0.14716 / 0.04229 / 0.00161
///   (at most 2.2e-3 relative from 8 sweeps, and smaller);
/// - 1/60 s: 8 sweeps 1.94691 / 10.58275 / 1.47458, 4 sweeps 1.96219 / 10.64627 (7.8e-3 off),
///   2 sweeps 2.41078 / 12.34825, 1 sweep 4.96943 / 21.20154 (2.6× and 2.0× of 8 sweeps'); the
///   bump, where the wheel never leaves the road and the tyre's motor carries little, 1.47458
///   at every count.
///
/// Unlike the vehicle (`rapier-demo/tests/pgs_iterations.rs`: 1 sweep as accurate as 8 to
/// 2e-5), the rig needs its sweeps at 1/60 s, most likely because its chassis is held on a
/// vertical prismatic joint to the ground, a third joint in the chain the sweeps must converge
/// (not isolated). So `RigOptions::pgs_iterations` stays 8. Asserted: at 1 ms every count within
/// 0.5 % (relative) of 8 sweeps' error; at 1/60 s 4 sweeps within 1.2 % (≈ 1.5× the 0.78 %
/// measured) and 1 sweep at least 1.5× 8 sweeps' error on the step and the 8 Hz sine (measured
/// 2.6× and 2.0×: if that stops being so, the default can come down).
#[test]
fn the_rig_needs_its_sweeps_at_a_sixtieth_of_a_second() {
    let bump = Bump {
        height: 0.02,
        length: 2.0,
        speed: 10.0,
        start: 0.1,
    };
    let sine = Sine {
        amplitude: 0.01,
        frequency: 8.0,
    };
    let mut failures = Vec::new();
    for dt in [1e-3, 1.0 / 60.0] {
        let errors: Vec<[f64; 3]> = [1, 2, 4, 8]
            .into_iter()
            .map(|n| {
                [
                    error(Step::default(), dt, 3.0, n),
                    error(sine, dt, 3.0, n),
                    error(bump, dt, 3.0, n),
                ]
            })
            .collect();
        let eight = errors[3];
        let off = |e: &[f64; 3]| {
            e.iter()
                .zip(&eight)
                .fold(0.0f64, |m, (a, b)| m.max((a / b - 1.0).abs()))
        };
        for (n, e) in [1, 2, 4, 8].iter().zip(&errors) {
            println!(
                "dt {dt:.5}, {n} sweeps: step {:.5} %, sine 8 Hz {:.5} %, bump {:.5} %; at most {:.1e} off 8 sweeps'",
                100.0 * e[0],
                100.0 * e[1],
                100.0 * e[2],
                off(e)
            );
        }
        if dt == 1e-3 {
            for (n, e) in [1, 2, 4].iter().zip(&errors) {
                if off(e) > 5e-3 {
                    failures.push(format!("1 ms, {n} sweeps: {:.1e} off 8 sweeps'", off(e)));
                }
            }
        } else {
            if off(&errors[2]) > 0.012 {
                failures.push(format!("1/60 s, 4 sweeps: {:.1e} off", off(&errors[2])));
            }
            for k in [0, 1] {
                if errors[0][k] < 1.5 * eight[k] {
                    failures.push(format!(
                        "1/60 s, 1 sweep: road {k} only {:.2}× 8 sweeps' error",
                        errors[0][k] / eight[k]
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
