//! No energy is created: with c1 and the tyre damping zero, the rig's total mechanical energy
//! does not grow over 60 s at 1/60 s.

use std::sync::Arc;
use suspension::road::Step;
use suspension::ChangingStiffnessParams;
use suspension_rapier::{NativeShock, QuarterCarRig, RigOptions, RoadProfile};

#[test]
fn energy_does_not_grow_without_damping() {
    for dt in [1.0 / 60.0, 1e-3] {
        let p = ChangingStiffnessParams {
            c1: 0.0,
            c2: 0.0,
            ..ChangingStiffnessParams::default()
        };
        let opts = RigOptions {
            dt,
            ..RigOptions::default()
        };
        let backend = NativeShock::new(QuarterCarRig::shock_params(&p, opts.gravity), 0.0).unwrap();
        // A 1 cm step puts energy in; afterwards the road is flat.
        let road = Step {
            amplitude: 0.01,
            time: 0.0,
        };
        let mut rig =
            QuarterCarRig::new(&p, Box::new(backend), Arc::new(RoadProfile(road)), opts).unwrap();
        rig.step().unwrap();
        rig.step().unwrap();
        let e0 = rig.sample().energy;
        let samples = rig.run(60.0).unwrap();
        let e_max = samples.iter().map(|s| s.energy).fold(f64::MIN, f64::max);
        let e_end = samples.last().unwrap().energy;
        let mean = |w: &[suspension_rapier::RigSample]| {
            w.iter().map(|s| s.energy).sum::<f64>() / w.len() as f64
        };
        let n = samples.len();
        let (first, last) = (mean(&samples[..n / 6]), mean(&samples[n - n / 6..]));
        println!(
            "dt {dt:.6}: energy after the step {e0:.4} J, max {e_max:.4} J, at 60 s {e_end:.4} J, \
             mean of the first 10 s {first:.4} J, of the last 10 s {last:.4} J"
        );
        assert!(e0 > 0.1, "the step put no energy in");
        if dt > 0.01 {
            // 1/60 s: the implicit coupling never adds energy, step by step.
            assert!(
                e_max <= e0 * (1.0 + 1e-9),
                "dt {dt}: energy grew from {e0} to {e_max} J"
            );
        } else {
            // 1 ms: nearly explicit coupling: the measured energy oscillates with the wheel hop
            // within a step, so the test compares 10 s means; it must not grow.
            assert!(
                last <= first,
                "dt {dt}: energy grew from {first} to {last} J (10 s means)"
            );
        }
    }
}
