//! `fmu/src/car.rs`' road over one communication step (`StepRoad`, what the slack tyre's
//! stepper reads inside a step) against its documented closed form: the first-order hold
//! x0 + (x1 − x0)·(t − t0)/h inside the step, x0 before it, x1 from its end, ẋ constant.

use suspension::road::Road;
use suspension_fmu::car::StepRoad;

#[test]
fn a_step_road_is_the_first_order_hold_between_its_ends() {
    // Dyadic values: every closed form below is exact, so equality is the tolerance.
    let road = StepRoad {
        t0: 2.0,
        x0: 0.25,
        x1: -0.75,
        x_dot: 3.5,
        h: 0.5,
    };
    // Inside: 0.25 + (−1)·τ/0.5.
    for (t, x) in [(2.125, 0.0), (2.25, -0.25), (2.375, -0.5)] {
        assert_eq!(road.x(t), x, "t = {t}");
    }
    // Held before the start and from the end on (the end exactly x1, not x0 + (x1 − x0)·1).
    for t in [0.0, 1.5, 2.0] {
        assert_eq!(road.x(t), 0.25, "t = {t}");
    }
    for t in [2.5, 2.75, 1e6] {
        assert_eq!(road.x(t), -0.75, "t = {t}");
    }
    // The end held to the bit where x0 + (x1 − x0)·1 rounds elsewhere: 0.2 + (0.9 − 0.2).
    let r = StepRoad {
        t0: 0.0,
        x0: 0.2,
        x1: 0.9,
        x_dot: 0.0,
        h: 1.0,
    };
    assert_ne!(r.x0 + (r.x1 - r.x0), r.x1, "the case must round");
    assert_eq!(r.x(1.0).to_bits(), 0.9f64.to_bits());
    // ẋ is the input derivative everywhere, not the chord's slope (−2).
    for t in [0.0, 2.0, 2.25, 3.0] {
        assert_eq!(road.x_dot(t), 3.5);
    }
    assert_eq!(road.describe(), "one communication step");
}
