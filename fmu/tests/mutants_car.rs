//! `fmu/src/car.rs`' road over one communication step (`StepRoad`, what the slack tyre's
//! stepper reads inside a step) against its documented closed form: the first-order hold
//! x0 + (x1 − x0)·(t − t0)/h inside the step, x0 before it, x1 from its end, ẋ constant.
//! Then `LinearCar` itself through the `Model` trait (the survivors of cargo-mutants on
//! `fmu/src/car.rs`, see docs/mutants-fmu.md): the slack tyre's contact, lift-off, outputs,
//! derivatives, saved state and reconfiguration; an unconfigured car's messages.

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

// ---- `LinearCar` through the `Model` trait (cargo-mutants on fmu/src/car.rs, see
// docs/mutants-fmu.md). The passive car (`PassiveFmu = LinearCar<PassiveSpec, 4>`) stands for
// every car: the code under test is written once over `CarSpec`. References: the FMU's
// documented behaviour (a refused call's message, an unconfigured model's NaN outputs), a
// free-fall bound for the lift-off, and a fresh car configured the same way (for "a
// reconfigured or restored car is the car it claims to be", bit for bit).

use suspension::lift_off::TireContact;
use suspension_fmu::model::Model;
use suspension_fmu::passive::{self, PassiveFmu};

/// Index of the parameter `c_tire` in the passive car's values.
const VR_C_TIRE: usize = passive::VR_FIRST_PARAMETER as usize + 5;
const VR_K5: usize = passive::VR_FIRST_PARAMETER as usize + 4;
const VR_Y: u32 = passive::VR_FIRST_OUTPUT + 3;
const VR_Y_DOT: u32 = passive::VR_FIRST_OUTPUT + 4;
const X: usize = passive::VR_X as usize;

/// The passive car's start values, with tyre contact `contact` and tyre damping `c_tire`.
fn values(contact: TireContact, c_tire: f64) -> Vec<f64> {
    let mut v: Vec<f64> = passive::VARIABLES
        .iter()
        .map(|v| v.start.unwrap_or(0.0))
        .collect();
    v[passive::VR_TIRE_CONTACT as usize] = contact.code();
    v[VR_C_TIRE] = c_tire;
    v
}

fn configured(v: &[f64]) -> PassiveFmu {
    let mut car = PassiveFmu::default();
    car.configure(v).unwrap();
    car
}

/// Every output of `car`, as bits.
fn outputs(car: &PassiveFmu) -> Vec<u64> {
    (passive::VR_FIRST_OUTPUT..passive::VR_FIRST_OUTPUT + 9)
        .map(|vr| car.output(vr).to_bits())
        .collect()
}

/// A step of 1 ms with the road going to `x` at `x_dot`.
fn step(car: &mut PassiveFmu, v: &[f64], x: f64, x_dot: f64) -> Result<(), String> {
    let mut end = v.to_vec();
    let mut der = vec![0.0; v.len()];
    end[X] = x;
    der[X] = x_dot;
    car.step(1e-3, &end, &der)
}

/// The road drops 5 cm in 1 ms (50 m/s): the wheel, at rest on its 8.6 mm static tyre
/// deflection ((200 + 37.5)·9.81/270 800, Table 1's passive car), falls at most
/// g·t²/2 + (spring and damper pull)·… — far less than 5 cm in 1 ms (its whole acceleration is
/// bounded by (k5·0.0086 + …)/m4 < 100 m/s², 0.05 mm in 1 ms), so it is in the air.
fn lifted(v: &[f64]) -> PassiveFmu {
    let mut car = configured(v);
    step(&mut car, v, -0.05, -50.0).unwrap();
    car
}

#[test]
fn an_unconfigured_car_says_so_and_a_cleared_one_is_unconfigured() {
    let v = values(TireContact::Bonded, 0.0);
    let mut car = PassiveFmu::default();
    assert_eq!(format!("{car:?}"), "LinearCar { model: None }");
    for e in [
        step(&mut car, &v, 0.0, 0.0).unwrap_err(),
        car.set_input(passive::VR_X, 0.01, 0.0).unwrap_err(),
        car.held_step(1e-3).unwrap_err().to_string(),
        car.set_states(&[0.0; 4]).unwrap_err(),
    ] {
        assert_eq!(e, "model not configured");
    }
    assert!(car.output(passive::VR_FIRST_OUTPUT).is_nan());
    assert!(car.save().is_empty());
    // Configured, then cleared through an empty saved state: unconfigured again.
    let mut car = configured(&v);
    assert!(format!("{car:?}").starts_with("LinearCar { model: Some("));
    assert!(!car.save().is_empty());
    car.load(&v, &[]).unwrap();
    assert!(car.snapshot().is_none() && car.save().is_empty());
    assert_eq!(
        step(&mut car, &v, 0.0, 0.0).unwrap_err(),
        "model not configured"
    );
    assert!(car.output(passive::VR_FIRST_OUTPUT).is_nan());
}

#[test]
fn a_step_the_core_refuses_reports_the_cores_reason() {
    let v = values(TireContact::Bonded, 0.0);
    let mut car = configured(&v);
    let mut end = v.clone();
    end[X] = 0.0;
    let der = vec![0.0; v.len()];
    let e = car.step(-1e-3, &end, &der).unwrap_err();
    // The core's SolverError::InvalidStep, typed from its documented message.
    assert_eq!(e, "step size must be positive and finite, got -0.001");
}

#[test]
fn the_slack_tyre_reports_its_contact_and_lifts_off_when_the_road_drops_away() {
    let bonded = values(TireContact::Bonded, 0.0);
    let slack = values(TireContact::Slack, 0.0);
    assert_eq!(configured(&bonded).contact(), TireContact::Bonded);
    assert_eq!(configured(&slack).contact(), TireContact::Slack);
    let car = lifted(&slack);
    assert!(car.airborne());
    // The wheel is above the road by nearly the whole drop (see `lifted`): y − x > 4 cm.
    assert!(
        car.output(VR_Y) - (-0.05) > 0.04,
        "y = {}",
        car.output(VR_Y)
    );
    // The bonded tyre never flies.
    assert!(!lifted(&bonded).airborne());
}

#[test]
fn in_the_air_a_road_jump_does_not_reach_the_wheel() {
    // With tyre damping c_tire = 500 N·s/m a road jump Δx moves the bonded wheel's velocity
    // by (c_tire/m4)·Δx at once (the shifted state); in the air the wheel's state is kept.
    let v = values(TireContact::Slack, 500.0);
    let mut car = lifted(&v);
    assert!(car.airborne());
    let before = outputs(&car);
    car.set_input(passive::VR_X, -0.07, 0.0).unwrap();
    let after = outputs(&car);
    for vr in [
        VR_Y,
        VR_Y_DOT,
        passive::VR_FIRST_OUTPUT,
        passive::VR_FIRST_OUTPUT + 1,
    ] {
        let i = (vr - passive::VR_FIRST_OUTPUT) as usize;
        assert_eq!(after[i], before[i], "output {vr}");
    }
}

#[test]
fn a_reconfigured_slack_car_is_a_fresh_one_on_the_road() {
    // Airborne, then configured again with the same parameters: on the road, like a fresh car;
    // then with another tyre stiffness: the new tyre's dynamics, not the old one's.
    let v = values(TireContact::Slack, 0.0);
    let mut car = lifted(&v);
    assert!(car.airborne());
    car.configure(&v).unwrap();
    assert!(!car.airborne());
    let mut fresh = configured(&v);
    for car in [&mut car, &mut fresh] {
        step(car, &v, 0.01, 10.0).unwrap();
    }
    assert_eq!(outputs(&car), outputs(&fresh));
    let mut stiff = v.clone();
    stiff[VR_K5] = 4e5;
    car.configure(&stiff).unwrap();
    let mut fresh = configured(&stiff);
    for car in [&mut car, &mut fresh] {
        step(car, &stiff, 0.01, 10.0).unwrap();
        step(car, &stiff, -0.05, -50.0).unwrap();
    }
    assert_eq!(outputs(&car), outputs(&fresh));
}

#[test]
fn a_slack_step_advances_the_saved_time_by_the_step() {
    // Saved numbers of the passive car: q (4), x, ẋ, t, then the contact (no damper input).
    let v = values(TireContact::Slack, 0.0);
    let mut car = configured(&v);
    assert_eq!(car.save().len(), 8);
    assert_eq!(car.save()[6], 0.0);
    step(&mut car, &v, 0.0, 0.0).unwrap();
    assert_eq!(car.save()[6], 1e-3);
    step(&mut car, &v, -0.05, -50.0).unwrap();
    assert_eq!(car.save()[6], 2e-3);
    // In the air (the last number 1); a held step moves time on too.
    assert_eq!(car.save()[7], 1.0);
    car.held_step(1e-3).unwrap();
    assert_eq!(car.save()[6], 3e-3);
}

#[test]
fn with_the_slack_tyre_parameters_have_no_output_and_derivatives_are_the_current_modes() {
    // c_tire = 500 N·s/m: the shifted state y_dot_shifted = y_dot − (c_tire/m4)·x moves with
    // the road's ẋ, so each mode's derivative carries −(c_tire/m4)·ẋ.
    let c = 500.0;
    let v = values(TireContact::Slack, c);
    let mut car = configured(&v);
    step(&mut car, &v, 0.004, 4.0).unwrap();
    // Value references of parameters (10–15) and of tire_contact (21): NaN, not a panic.
    for vr in
        (passive::VR_FIRST_PARAMETER..passive::VR_Y_DOT_SHIFTED).chain([passive::VR_TIRE_CONTACT])
    {
        assert!(car.output(vr).is_nan(), "vr {vr}");
    }
    // The derivatives der(z), der(z_dot), der(y), der(y_dot_shifted) against the passive
    // car's equations typed here (Table 1: m1 = 200, m4 = 37.5, ks = 5190, c4 = 1697,
    // k5 = 270 800): in contact the tyre force −k5·(y − x) − c_tire·(ẏ − ẋ); in the air
    // −(m1 + m4)·g (the static load gone, g = 9.80665) and the states physical.
    let (m1, m4, ks, c4, k5, g) = (200.0, 37.5, 5190.0, 1697.0, 270_800.0, 9.80665);
    let check = |car: &PassiveFmu, x: f64, x_dot: f64, air: bool| {
        let o = |k: u32| car.output(passive::VR_FIRST_OUTPUT + k);
        let (z, z_dot, y, y_dot) = (o(0), o(1), o(3), o(4));
        let spring = ks * (z - y) + c4 * (z_dot - y_dot);
        let tyre = if air {
            -(m1 + m4) * g
        } else {
            -k5 * (y - x) - c * (y_dot - x_dot)
        };
        let want = [
            z_dot,
            -spring / m1,
            y_dot,
            // On the road the state is the shifted ẏ − (c/m4)·x (its rate takes −(c/m4)·ẋ);
            // in the air it is ẏ itself (Model Exchange's physical state there).
            (spring + tyre) / m4 - if air { 0.0 } else { c / m4 * x_dot },
        ];
        let scale = [
            spring.abs(),
            tyre.abs(),
            k5 * (y - x).abs(),
            c * x_dot.abs(),
        ]
        .into_iter()
        .fold(1.0, f64::max);
        for (k, w) in want.into_iter().enumerate() {
            let got = car.output(passive::VR_Y_DOT_SHIFTED + 1 + k as u32);
            // Rounding of the re-typed sums, relative to the largest force over m4: measured
            // 1.75e-16 (der(y_dot_shifted) in contact; 0 in the air), bound 1.5× that.
            assert!(
                (got - w).abs() <= 2.6e-16 * scale / m4,
                "der {k}: {got} vs {w} (air {air})"
            );
        }
    };
    assert!(!car.airborne());
    check(&car, 0.004, 4.0, false);
    step(&mut car, &v, -0.05, -50.0).unwrap();
    assert!(car.airborne());
    check(&car, -0.05, -50.0, true);
}

#[test]
fn a_saved_slack_state_restores_its_contact_and_a_bad_contact_is_refused() {
    let v = values(TireContact::Slack, 0.0);
    for air in [false, true] {
        let mut car = configured(&v);
        let (x, x_dot) = if air { (-0.05, -50.0) } else { (0.01, 10.0) };
        step(&mut car, &v, x, x_dot).unwrap();
        assert_eq!(car.airborne(), air);
        let saved = car.save();
        assert_eq!(saved[7], f64::from(u8::from(air)));
        let mut w = v.clone();
        w[X] = x;
        // Into a fresh car, whose own contact is the other one: the saved one wins.
        let mut other = configured(&w);
        if !air {
            step(&mut other, &w, -0.05, -50.0).unwrap();
            assert!(other.airborne());
        }
        other.load(&w, &saved).unwrap();
        assert_eq!(other.airborne(), air);
        assert_eq!(other.save(), saved);
        for car in [&mut car, &mut other] {
            step(car, &w, x, 0.0).unwrap();
        }
        assert_eq!(outputs(&other), outputs(&car));
        // A contact that is neither 0 nor 1 is refused by name, the car unchanged.
        for bad in [0.5, 2.0, -1.0, f64::NAN] {
            let mut forged = saved.clone();
            forged[7] = bad;
            let before = other.save();
            let e = other.load(&w, &forged).unwrap_err();
            assert!(
                e.contains("tyre contact") && e.contains("neither 0 nor 1"),
                "{e}"
            );
            assert_eq!(other.save(), before);
        }
    }
}

#[test]
fn the_jacobians_row_of_the_local_y_dot_shifted_is_the_last_state() {
    // y_dot_shifted is the fourth state itself: its row is (0, 0, 0, 1) over the states and
    // 0 for x, exactly.
    let v = values(TireContact::Bonded, 500.0);
    let mut car = configured(&v);
    step(&mut car, &v, 0.01, 10.0).unwrap();
    let j = car.jacobian();
    assert_eq!(j.ncols(), 5, "four states and x");
    let r = passive::VR_Y_DOT_SHIFTED as usize;
    let row: Vec<f64> = (0..5).map(|k| j[(r, k)]).collect();
    assert_eq!(row, [0.0, 0.0, 0.0, 1.0, 0.0]);
}

#[test]
fn the_slack_tyre_has_model_exchange_derivatives_but_no_jacobian() {
    // Model Exchange runs the slack tyre with state events (fmu/tests/slack_events.rs checks the
    // trajectories), so a configured slack car has finite derivatives; its Jacobian changes at
    // the contact switches, so directional derivatives are refused with that reason. The bonded
    // car has both.
    let mut dx = [0.0; 4];
    let slack = configured(&values(TireContact::Slack, 0.0));
    slack.derivatives(&mut dx);
    assert!(dx.iter().all(|d| d.is_finite()), "{dx:?}");
    assert_eq!(
        slack.linearizable().unwrap_err(),
        suspension_fmu::car::SLACK_HAS_NO_JACOBIAN
    );
    let bonded = configured(&values(TireContact::Bonded, 0.0));
    bonded.derivatives(&mut dx);
    assert!(dx.iter().all(|d| d.is_finite()), "{dx:?}");
    assert!(bonded.linearizable().is_ok());
}
