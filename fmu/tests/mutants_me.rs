//! Through the C ABI (mostly Model Exchange), for the survivors of cargo-mutants on the FMU code written
//! since docs/mutants-fmu.md (see that file): the slack tyre's locals `tire_margin` and
//! `y_dot_shifted` read through fmi2GetReal in both contact modes, the zero-margin rule, the
//! out-pointer messages, states of the other interface's modes, the Shock's Jacobian with a
//! preload and the nonlinear quarter car's bound on stiff-solver steps.
//!
//! References: closed forms typed here from the documented margins (the module docs of
//! `fmu/src/car.rs` and `SlackTire::contact_margin`) with Table 1's passive parameters read
//! from the variable table's start values; and the other C-ABI function that reports the same
//! quantity (fmi2GetEventIndicators for `tire_margin`, fmi2GetContinuousStates for
//! `y_dot_shifted`, the output `y_dot` in the air where the state is physical).

mod common;

use common::{Fmi2, Fmu, OK};
use suspension_fmu::passive;

const GRAVITY: f64 = 9.80665;

fn vr(name: &str) -> u32 {
    passive::INFO
        .vr(name)
        .unwrap_or_else(|| panic!("no {name}"))
}

fn start(name: &str) -> f64 {
    passive::VARIABLES[vr(name) as usize].start.unwrap()
}

/// The one event indicator through fmi2GetEventIndicators.
fn indicator(f: &Fmu) -> f64 {
    let mut z = [f64::NAN];
    // SAFETY: one writable element, a live instance.
    let s = unsafe { (f.api.fmi2GetEventIndicators)(f.c, z.as_mut_ptr(), 1) };
    assert_eq!(s, OK, "{:?}", f.errors());
    z[0]
}

/// Event mode, fmi2NewDiscreteStates, continuous-time mode: whether the states changed.
fn event(f: &Fmu) -> bool {
    let mut info = suspension_fmu::fmi2::Fmi2EventInfo::default();
    // SAFETY: a live instance, a writable event info.
    unsafe {
        assert_eq!((f.api.fmi2EnterEventMode)(f.c), OK);
        assert_eq!((f.api.fmi2NewDiscreteStates)(f.c, &mut info), OK);
        assert_eq!((f.api.fmi2EnterContinuousTimeMode)(f.c), OK);
    }
    info.values_of_continuous_states_changed != 0
}

fn get(f: &Fmu, name: &str) -> f64 {
    let (s, v) = f.get(&[vr(name)]);
    assert_eq!(s, OK, "{:?}", f.errors());
    v[0]
}

/// The passive car in Model Exchange with the slack tyre and tyre damping `c_tire` = 500 N·s/m.
fn slack_me(api: &Fmi2) -> Fmu<'_> {
    let f = Fmu::model_exchange(api, &suspension_fmu::guids().2, "slack-me");
    assert_eq!(
        f.set(&[vr("tire_contact"), vr("c_tire")], &[1.0, 500.0]),
        OK
    );
    f.init_me();
    f
}

/// `tire_margin` through fmi2GetReal is the event indicator in both modes, and the documented
/// margin: on the road the compressive force W + k5·δ + c·δ̇ (W = (m1 + m4)·g, δ = x − y the
/// compression beyond the static one); in the air max(−(W + k5·δ), −(W + k5·δ + c·δ̇)) (ẋ reads
/// 0 in Model Exchange). `y_dot_shifted` through fmi2GetReal is the last continuous state in
/// both modes; in the air (physical state) it is ẏ itself, the output `y_dot`, while on the
/// road with x ≠ 0 it is ẏ − (c/m4)·x.
#[test]
fn the_slack_tyres_locals_are_its_margin_and_last_state_in_both_modes() {
    let api = Fmi2::load();
    let f = slack_me(&api);
    let (m1, m4, k5, c) = (start("m1"), start("m4"), start("k5"), 500.0);
    let w = (m1 + m4) * GRAVITY;
    // Tolerance for the re-typed margins: 4 ulps of the largest term (W ≈ 2.3 kN: 2e-12 N), a
    // few roundings in another order (measured: 0, the same sums to the bit; 1.5× of 0 is no
    // bound, so the rounding allowance stands).
    let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(w);

    // On the road, x = 0 (shifted state = physical state): the wheel 2 mm up at 0.1 m/s.
    let (y, y_dot) = (0.002, 0.1);
    assert_eq!(f.set_states(&[0.0, 0.0, y, y_dot]), OK);
    let margin = get(&f, "tire_margin");
    let road = w - k5 * y - c * y_dot;
    assert!(close(margin, road), "on the road: {margin} vs {road}");
    assert_eq!(margin.to_bits(), indicator(&f).to_bits());
    let (_, q) = f.states(4);
    assert_eq!(get(&f, "y_dot_shifted").to_bits(), q[3].to_bits());

    // The road at 1 cm on the road: the shifted state's last entry is ẏ − (c/m4)·x.
    let x = 0.01;
    assert_eq!(f.set(&[vr("x")], &[x]), OK);
    assert_eq!(f.set_states(&[0.0, 0.0, y, y_dot]), OK);
    let (_, q) = f.states(4);
    assert_eq!(get(&f, "y_dot_shifted").to_bits(), q[3].to_bits());
    let on_road = get(&f, "y_dot");
    // The physical ẏ = q₄ + (c/m4)·x on the road (0.1 + 500/37.5·0.01 = 0.233 m/s).
    // 4 ulps of 0.233 m/s (2.2e-16; measured 0).
    assert!(
        (on_road - (y_dot + c / m4 * x)).abs() <= 4.0 * f64::EPSILON * on_road.abs(),
        "y_dot on the road {on_road}"
    );
    let margin = get(&f, "tire_margin");
    let road = w + k5 * (x - y) + c * (0.0 - on_road);
    assert!(
        close(margin, road),
        "on the road, x = 1 cm: {margin} vs {road}"
    );
    assert_eq!(margin.to_bits(), indicator(&f).to_bits());

    // The wheel 5 cm up pulls: the margin is negative, the event lifts it off.
    assert_eq!(f.set(&[vr("x")], &[0.0]), OK);
    assert_eq!(f.set_states(&[0.0, 0.0, 0.05, 0.3]), OK);
    assert!(indicator(&f) < 0.0);
    assert!(event(&f), "a lift-off changes the states' form");
    // In the air, the road at 1 cm: the states are physical, y_dot_shifted is ẏ.
    assert_eq!(f.set(&[vr("x")], &[x]), OK);
    let (y, y_dot) = (0.05, 0.3);
    assert_eq!(f.set_states(&[0.0, 0.0, y, y_dot]), OK);
    let (_, q) = f.states(4);
    assert_eq!(q[3], y_dot);
    assert_eq!(get(&f, "y_dot_shifted"), y_dot);
    assert_eq!(get(&f, "y_dot"), y_dot);
    let margin = get(&f, "tire_margin");
    let delta = x - y;
    let air = (-(w + k5 * delta)).max(-(w + k5 * delta + c * (0.0 - y_dot)));
    assert!(
        margin > 0.0 && close(margin, air),
        "in the air: {margin} vs {air}"
    );
    assert_eq!(margin.to_bits(), indicator(&f).to_bits());
}

/// A margin of exactly zero does not switch the contact (the documented rule: on the road the
/// wheel leaves when the compressive force is negative; in the air it lands when the margin is
/// negative), one ulp beyond it does. The exact zero is searched for at run time among the
/// ulps of y = W/k5 (the wheel raised by the static deflection, at rest, x = 0).
#[test]
fn a_margin_of_exactly_zero_keeps_the_contact() {
    let api = Fmi2::load();
    let f = slack_me(&api);
    let w = (start("m1") + start("m4")) * GRAVITY;
    let y0 = w / start("k5");
    let at = |y: f64| {
        assert_eq!(f.set_states(&[0.0, 0.0, y, 0.0]), OK);
        indicator(&f)
    };
    // From y0 downwards until the margin is positive, then upwards ulp by ulp to the first
    // y whose margin is not positive.
    let mut y = y0;
    while at(y) <= 0.0 {
        y = f64::from_bits(y.to_bits() - 1);
    }
    while at(y) > 0.0 {
        y = f64::from_bits(y.to_bits() + 1);
    }
    assert!((y - y0).abs() <= 1e-15, "{y} far from {y0}");
    assert_eq!(
        at(y),
        0.0,
        "no exact zero of the margin next to y = W/k5 (y = {y})"
    );
    assert!(!event(&f), "a zero margin on the road lifted the wheel off");
    let (_, q) = f.states(4);
    assert_eq!(q, [0.0, 0.0, y, 0.0], "nothing changed");
    // One ulp higher the tyre pulls: the wheel leaves.
    let up = f64::from_bits(y.to_bits() + 1);
    assert!(at(up) < 0.0);
    assert!(
        event(&f),
        "a negative margin on the road must lift the wheel off"
    );
}

/// A NULL or misaligned out pointer is refused with a message naming the argument and which
/// it is (fmi2CompletedIntegratorStep's flags, fmi2NewDiscreteStates' event info), and the
/// flag that was given is not written.
#[test]
fn a_null_or_misaligned_out_pointer_is_refused_by_name() {
    let api = Fmi2::load();
    let f = slack_me(&api);
    let mut terminate = 7;
    // An Fmi2Boolean (4 bytes) one byte into an aligned buffer: misaligned.
    let mut buf = [0u32; 2];
    let misaligned = unsafe { (buf.as_mut_ptr() as *mut u8).add(1) } as *mut i32;
    unsafe {
        assert_eq!(
            (api.fmi2CompletedIntegratorStep)(f.c, 1, std::ptr::null_mut(), &mut terminate),
            common::ERR
        );
        f.assert_error("enterEventMode pointer is NULL");
        assert_eq!(terminate, 7);
        assert_eq!(
            (api.fmi2CompletedIntegratorStep)(f.c, 1, misaligned, &mut terminate),
            common::ERR
        );
        f.assert_error("enterEventMode pointer is misaligned");
        assert_eq!((terminate, buf), (7, [0, 0]));
        assert_eq!((api.fmi2EnterEventMode)(f.c), OK);
        assert_eq!(
            (api.fmi2NewDiscreteStates)(f.c, std::ptr::null_mut()),
            common::ERR
        );
        f.assert_error("fmi2EventInfo pointer is NULL");
    }
}

/// A state saved in one interface's modes does not restore into an instance of the other
/// interface (FMI 2.0: an FMU state belongs to the interface's state machine): a Model
/// Exchange state (continuous-time or event mode) into a Co-Simulation instance and a
/// Co-Simulation state (step complete) into a Model Exchange instance are refused as
/// inconsistent, and the receiving instance is unchanged; each restores into its own.
#[test]
fn a_state_of_the_other_interfaces_modes_is_refused() {
    let api = Fmi2::load();
    let guid = &suspension_fmu::guids().2;
    let me = Fmu::model_exchange(&api, guid, "me");
    me.init_me();
    let continuous = me.serialize();
    unsafe { assert_eq!((api.fmi2EnterEventMode)(me.c), OK) };
    let event_mode = me.serialize();
    let cs = Fmu::new(&api, guid, "cs");
    cs.init();
    let step_complete = cs.serialize();
    for (name, bytes) in [("continuous-time", &continuous), ("event", &event_mode)] {
        assert_eq!(
            cs.restore(bytes),
            common::ERR,
            "{name} mode into Co-Simulation"
        );
        cs.assert_error("serialized state is inconsistent");
        assert_eq!(
            cs.serialize(),
            step_complete,
            "{name}: the instance changed"
        );
    }
    assert_eq!(me.restore(&step_complete), common::ERR);
    me.assert_error("serialized state is inconsistent");
    assert_eq!(me.serialize(), event_mode, "the instance changed");
    // Each into its own interface.
    assert_eq!(me.restore(&continuous), OK, "{:?}", me.errors());
    assert_eq!(me.serialize(), continuous);
    assert_eq!(cs.restore(&step_complete), OK, "{:?}", cs.errors());
}

/// The Shock's directional derivatives with a preload: its outputs are affine in the mounts
/// (the preload a constant), so the partial derivatives are the documented equations'
/// coefficients, f_chassis = −k1·travel − k2·(x_chassis − z1) + preload and f_wheel =
/// k1·travel + c1·(z1_dot − v_wheel) − preload (travel = x_chassis − x_wheel), with no trace
/// of the preload, in both interfaces.
#[test]
fn the_shocks_directional_derivatives_do_not_carry_its_preload() {
    let api = Fmi2::load();
    let info = &suspension_fmu::shock::INFO;
    let s = |name: &str| info.vr(name).unwrap();
    let k = |name: &str| info.variables[s(name) as usize].start.unwrap();
    let (k1, k2, c1) = (k("k1"), k("k2"), 1800.0);
    for me in [false, true] {
        let f = if me {
            Fmu::model_exchange(&api, &suspension_fmu::guids().1, "shock-me")
        } else {
            Fmu::shock(&api)
        };
        assert_eq!(f.set(&[s("preload"), s("c1")], &[800.0, c1]), OK);
        if me {
            f.init_me();
        } else {
            f.init();
        }
        let unknown = [s("f_chassis"), s("f_wheel")];
        for (known, want) in [
            ("x_chassis", [-k1 - k2, k1]),
            ("x_wheel", [k1, -k1]),
            ("v_wheel", [0.0, -c1]),
            ("v_chassis", [0.0, 0.0]),
        ] {
            let (st, d) = f.directional(&unknown, &[s(known)], &[1.0]);
            assert_eq!(st, OK, "{:?}", f.errors());
            // One rounding of a sum of two stiffnesses: 4 ulps (measured: exact).
            for (d, w) in d.iter().zip(want) {
                assert!(
                    (d - w).abs() <= 4.0 * f64::EPSILON * w.abs(),
                    "me = {me}: d/d{known} = {d}, want {w}"
                );
            }
        }
    }
}

/// The quarter car's stiff solver (the nonlinear car: a table or stops) is bounded at 10⁵
/// integrator steps per communication step (`fmu/src/quarter_car.rs`' `stiff_settings`, the
/// core's default being 2·10⁶): a 10 s step of an undamped car (c1 = c2 = 0, m3 = 0.01 kg, so
/// m3 on k2 rings at √(k2/m3)/2π ≈ 350 Hz and BDF at rtol 1e-9 needs more than 10⁵ steps for
/// it) is refused with the bound's message and changes nothing. Measured: refused after
/// 0.26 s; with the core's 2·10⁶ the same step is taken (the test then fails in 0.9 s).
#[test]
fn a_nonlinear_step_needing_more_than_the_step_bound_is_refused() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    let q = |name: &str| suspension_fmu::quarter_car::INFO.vr(name).unwrap();
    for (name, v) in [("stops", 1.0), ("c2", 0.0), ("m3", 0.01), ("c1", 0.0)] {
        assert_eq!(f.set(&[q(name)], &[v]), OK, "{name}: {:?}", f.errors());
    }
    f.init();
    // A 5 cm road ramp over 1 ms rings every mode.
    assert_eq!(f.set(&[q("x")], &[0.05]), OK);
    assert_eq!(f.der(&[q("x")], &[50.0]), OK);
    assert_eq!(f.step(0.0, 1e-3), OK, "{:?}", f.errors());
    assert_eq!(f.der(&[q("x")], &[0.0]), OK);
    let before = f.serialize();
    assert_eq!(f.step(1e-3, 10.0), common::ERR);
    f.assert_error("more than 100000 integrator steps");
    assert_eq!(f.serialize(), before, "a refused step changed the instance");
}
