//! Through the C ABI, for the mutants of `fmu/src` left unrun or unkilled by the earlier runs
//! (see docs/mutants-fmu.md, the section of `mut9d`): the quarter car's delegations to the
//! linear car's slack tyre (`linearizable`), the model's snapshot put back after a refused step
//! that changed it half-way (`restore`), and `Instance::deserialize`'s checks on forged states.
//!
//! References: the standard's rules (a refused call returns fmi2Error / fmi3Error and changes
//! nothing: the serialized state byte for byte as before), a twin instance that never saw the
//! refused call, and states forged with the documented layout of `Instance::serialize` (the
//! checksum, FNV-1a 128, typed here from its published constants, not the crate's).

mod common;

use common::fmi3::{tokens, Fmu3, ERR3, OK3};
use common::quarter_car::{outputs, ringing_car, vr};
use common::state::{derivative_slot, forge};
use common::{Fmi2, Fmu, ERR, OK};
use suspension_fmu::quarter_car::VR_X;

// ---------------------------------------------------------------------------------------------
// quarter_car.rs: the slack tyre's directional derivatives
// ---------------------------------------------------------------------------------------------

#[test]
fn the_slack_quarter_car_refuses_directional_derivatives_and_the_bonded_one_gives_them() {
    // The slack tyre's Jacobian changes at the contact switches: fmi2GetDirectionalDerivative is
    // refused with fmi2Error, the reason named, the instance unchanged. The bonded car (the
    // same calls) gives finite numbers, so the refusal is the tyre's.
    let api = Fmi2::load();
    let (unknown, known) = ([vr("tire_force"), vr("z")], [VR_X]);
    for contact in [0.0, 1.0] {
        let f = Fmu::model_exchange(&api, &suspension_fmu::guids().0, "dd");
        assert_eq!(f.set(&[vr("tire_contact")], &[contact]), OK);
        f.init_me();
        let before = f.serialize();
        f.errors();
        let (s, d) = f.directional(&unknown, &known, &[1.0]);
        if contact == 0.0 {
            assert_eq!(s, OK, "{:?}", f.errors());
            // The tyre force depends on the road: a nonzero number (its value is the Jacobian
            // tests' business, tests/model_exchange.rs).
            assert!(d.iter().all(|v| v.is_finite()) && d[0] != 0.0, "{d:?}");
        } else {
            assert_eq!(s, ERR);
            f.assert_error("has no directional derivatives");
        }
        assert_eq!(f.serialize(), before, "tire_contact = {contact}");
    }
}

// ---------------------------------------------------------------------------------------------
// quarter_car.rs: restore after a refused step that changed the model half-way
// ---------------------------------------------------------------------------------------------

#[test]
fn a_refused_step_with_c1_moving_puts_the_damper_back() {
    // With c1 moving (an input derivative), a step first sets the model's damper to c1's
    // mid-step value, then integrates: when the integration is refused (here more than 10⁵
    // stiff steps), the model's snapshot must be put back, or the damper stays at the mid-step
    // value. The instance does not roll the model back itself on a step: the model's snapshot
    // is the only undo. The serialized state (which carries the damper) must be byte for byte
    // as before, and the instance must then run as a twin that never saw the refused step.
    let api = Fmi2::load();
    let f = ringing_car(&api);
    let twin = ringing_car(&api);
    // The road held, c1 from 0 at 1e-4 N·s/m per s: 5e-4 N·s/m mid-step over 10 s, still
    // undamped enough to need more than 10⁵ steps.
    for g in [&f, &twin] {
        assert_eq!(
            g.der(&[VR_X, vr("c1")], &[0.0, 1e-4]),
            OK,
            "{:?}",
            g.errors()
        );
    }
    assert_eq!(f.serialize(), twin.serialize());
    let before = f.serialize();
    assert_eq!(f.step(1e-3, 10.0), ERR);
    f.assert_error("more than 100000 integrator steps");
    assert_eq!(
        f.serialize(),
        before,
        "the refused step changed the instance"
    );
    // Both on by 20 steps of 1 ms with c1 still moving: the same to the bit.
    for k in 0..20 {
        let t = 1e-3 + k as f64 * 1e-3;
        for g in [&f, &twin] {
            assert_eq!(g.step(t, 1e-3), OK, "{:?}", g.errors());
        }
        let (a, b) = (outputs(&f), outputs(&twin));
        assert_eq!(
            a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "step {k}: {a:?} vs {b:?}"
        );
    }
    assert_eq!(f.serialize(), twin.serialize());
}

// ---------------------------------------------------------------------------------------------
// instance.rs: deserialize's checks on the input derivatives
// ---------------------------------------------------------------------------------------------

#[test]
fn an_fmi2_state_restores_its_input_derivative_and_refuses_a_forged_one() {
    // FMI 2.0 has input derivatives: a state taken while the road moves holds ẋ and restores
    // it bit for bit (and then steps as the instance it came from). A derivative slot of a
    // parameter or an output must hold 0, and an input's derivative must be finite and in
    // its domain: forged states breaking either are refused with fmi2Error, the instance as
    // before.
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    assert_eq!(f.der(&[VR_X], &[0.5]), OK);
    assert_eq!(f.step(0.0, 1e-3), OK, "{:?}", f.errors());
    let moving = f.serialize();
    let dx = derivative_slot(&moving, VR_X);
    assert_eq!(
        forge(&moving, |_| {}),
        moving,
        "the forging itself is sound"
    );
    assert_eq!(
        f64::from_le_bytes(moving[32 + 8 * dx..32 + 8 * dx + 8].try_into().unwrap()),
        0.5,
        "the state holds ẋ"
    );
    // Restored into a fresh instance (whose ẋ is 0): it steps as the original.
    let g = Fmu::quarter_car(&api);
    g.init();
    assert_eq!(g.restore(&moving), OK, "{:?}", g.errors());
    assert_eq!(g.serialize(), moving);
    for g in [&f, &g] {
        assert_eq!(g.step(1e-3, 1e-3), OK, "{:?}", g.errors());
    }
    assert_eq!(g.serialize(), f.serialize());
    assert_eq!(g.get(&[VR_X]).1, [1e-3], "x moved at ẋ = 0.5 m/s over 2 ms");
    // Forged derivatives.
    let now = f.serialize();
    let cases: [(&str, usize, f64, &str); 4] = [
        (
            "a parameter's",
            derivative_slot(&now, vr("m1")),
            1.0,
            "inconsistent",
        ),
        (
            "an output's",
            derivative_slot(&now, vr("tire_force")),
            1.0,
            "inconsistent",
        ),
        (
            "a NaN ẋ",
            derivative_slot(&now, VR_X),
            f64::NAN,
            "derivative of `x` = NaN",
        ),
        (
            "an infinite ẋ",
            derivative_slot(&now, VR_X),
            f64::INFINITY,
            "derivative of `x`",
        ),
    ];
    for (what, at, v, needle) in cases {
        let forged = forge(&now, |n| n[at] = v);
        f.errors();
        assert_eq!(f.restore(&forged), ERR, "{what}");
        f.assert_error(needle);
        assert_eq!(f.serialize(), now, "{what} changed the instance");
    }
}

#[test]
fn an_fmi3_state_with_an_input_derivative_is_refused() {
    // FMI 3.0 has no input derivatives: an FMI 3.0 instance's state holds 0 in every
    // derivative slot, and a forged one with ẋ ≠ 0 (which would move the road over every step,
    // unseen and unsettable) is refused with fmi3Error, the instance unchanged. The same
    // derivative in range is accepted from an FMI 2.0 state (test above).
    let api = common::fmi3::Fmi3::load();
    let f = Fmu3::new(&api, &tokens().0, false);
    f.init();
    assert_eq!(f.set(&[VR_X], &[0.01]), OK3);
    assert_eq!(f.step(0.0, 1e-3).0, OK3);
    let now = f.serialize();
    assert_eq!(
        f.restore(&forge(&now, |_| {})),
        OK3,
        "the forging itself is sound"
    );
    let dx = derivative_slot(&now, VR_X);
    for v in [0.5, 1e-3] {
        let forged = forge(&now, |n| n[dx] = v);
        f.errors();
        assert_eq!(f.restore(&forged), ERR3, "ẋ = {v}");
        f.assert_error("serialized state is inconsistent");
        assert_eq!(f.serialize(), now, "ẋ = {v} changed the instance");
    }
}
