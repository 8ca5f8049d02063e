//! Model Exchange and directional derivatives through the C ABI: the FMU's derivatives driven by
//! an independent integrator (classic RK4, written here) against the core's exact solution,
//! the ME state machine, and fmi2GetDirectionalDerivative against central finite differences.

mod common;

use common::{Fmi2, Fmu, ERR, OK};

/// RK4 on the FMU's ODE with the inputs as they are.
fn rk4_step(f: &Fmu, t: f64, x: &[f64], h: f64) -> Vec<f64> {
    common::rk4_step(f, t, x, h, |_| {})
}
use suspension::params::TABLE_1_CS;
use suspension::shock::{ChangingStiffnessShock, MountMotion, TABLE_1_SHOCK};
use suspension::{ChangingStiffnessModel, QuarterCarModel, QuarterCarSolver, SolverKind};
use suspension_fmu::quarter_car::{self, VR_C1, VR_FIRST_OUTPUT, VR_X};
use suspension_fmu::shock;
use suspension_fmu::variables::{Causality, ModelInfo};

/// Largest |a − b| over the run relative to b's peak, per column.
fn max_rel(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<f64> {
    (0..b[0].len())
        .map(|j| {
            let peak = b.iter().map(|r| r[j].abs()).fold(0.0, f64::max).max(1e-300);
            a.iter()
                .zip(b)
                .map(|(x, y)| (x[j] - y[j]).abs())
                .fold(0.0, f64::max)
                / peak
        })
        .collect()
}

/// The worst error of `run(sub)` (RK4 with `sub` steps per millisecond) and the ratio of the
/// errors at `sub` and `2·sub`: 16 for a fourth-order method whose only error is its own
/// truncation, i.e. when the FMU's derivatives are exactly the core's ODE.
fn rk4_convergence(run: impl Fn(usize) -> Vec<f64>, sub: usize) -> (f64, f64) {
    let worst = |e: Vec<f64>| e.into_iter().fold(0.0, f64::max);
    let (coarse, fine) = (worst(run(sub)), worst(run(2 * sub)));
    (fine, coarse / fine)
}

#[test]
fn quarter_car_model_exchange_integrated_by_rk4_is_the_core_exact_solution() {
    // A 1 cm road step at t = 0, then 1 s. The FMU's states are the core's shifted state, so
    // the step is the exact c2 impulse on the wheel; RK4 (stable below 1.16 ms: the fast m3
    // mode has |λ| ≈ 2400 rad/s) against the core's matrix exponential at 1 ms.
    let api = Fmi2::load();
    let run = |sub: usize| {
        let f = Fmu::model_exchange(&api, &suspension_fmu::guids().0, "me");
        f.init_me();
        let n = quarter_car::STATES.len();
        let (s, mut x) = f.states(n);
        assert_eq!(s, OK);
        assert!(x.iter().all(|v| *v == 0.0), "at rest over x = 0: {x:?}");
        assert_eq!(f.set(&[VR_X], &[0.01]), OK);
        let mut core =
            QuarterCarSolver::new(ChangingStiffnessModel::new(TABLE_1_CS), SolverKind::Exact)
                .unwrap();
        core.settle_on(0.0).unwrap();
        core.set_road(0.01, 0.0).unwrap();
        let out_vrs: Vec<u32> = (VR_FIRST_OUTPUT..VR_FIRST_OUTPUT + 12).collect();
        // Just after the jump: the same impulse (ẏ = c2·Δx/m2) as the core's.
        let (s, o) = f.get(&out_vrs);
        assert_eq!(s, OK);
        assert_eq!(o, core.outputs().values().to_vec());
        let impulse = TABLE_1_CS.c2 * 0.01 / TABLE_1_CS.m2;
        assert!(
            (o[4] - impulse).abs() <= 2.0 * f64::EPSILON * impulse,
            "{}",
            o[4]
        );
        let h = 1e-3 / sub as f64;
        let (mut fmu, mut reference) = (Vec::new(), Vec::new());
        for k in 0..1000 {
            for j in 0..sub {
                x = rk4_step(&f, (k * sub + j) as f64 * h, &x, h);
            }
            core.advance(1e-3, 0.01, 0.0).unwrap();
            let (s, o) = f.get(&out_vrs);
            assert_eq!(s, OK);
            fmu.push(o);
            reference.push(core.outputs().values().to_vec());
        }
        let errs = max_rel(&fmu, &reference);
        println!("ME + RK4 ({h:e} s) vs core exact, max |err| / peak per output: {errs:?}");
        errs
    };
    let (worst, ratio) = rk4_convergence(run, 10);
    // Measured (damper_force, the worst output): 1.6e-6 at 0.1 ms, 9.3e-8 at 50 µs, ratio 17.7.
    assert!(worst < 1.4e-7, "{worst:e}");
    assert!(
        (12.0..20.0).contains(&ratio),
        "error ratio {ratio} is not RK4's 16"
    );
}

#[test]
fn shock_model_exchange_integrated_by_rk4_is_the_core_element() {
    // Mounts moved at once and held: m3 relaxes; RK4 against the element's exact step with
    // held mounts (the m3 branch alone has a fast real mode near −c1/m3).
    let api = Fmi2::load();
    let vr = |n: &str| shock::INFO.vr(n).unwrap();
    let m = MountMotion {
        x_chassis: 0.01,
        v_chassis: 0.0,
        x_wheel: 0.002,
        v_wheel: 0.05,
    };
    let run = |sub: usize| {
        let f = Fmu::model_exchange(&api, &suspension_fmu::guids().1, "me-shock");
        f.init_me();
        assert_eq!(
            f.set(
                &[
                    vr("x_chassis"),
                    vr("v_chassis"),
                    vr("x_wheel"),
                    vr("v_wheel")
                ],
                &[m.x_chassis, m.v_chassis, m.x_wheel, m.v_wheel]
            ),
            OK
        );
        let c1 = shock::VARIABLES[shock::VR_C1 as usize].start.unwrap();
        let mut core = ChangingStiffnessShock::new(TABLE_1_SHOCK, c1).unwrap();
        core.set_mounts(MountMotion::default()).unwrap();
        core.settle();
        core.set_mounts(m).unwrap();
        let (_, mut x) = f.states(2);
        let names = ["f_chassis", "f_wheel", "z1", "z1_dot", "damper_force"];
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let h = 1e-3 / sub as f64;
        let (mut fmu, mut reference) = (Vec::new(), Vec::new());
        for k in 0..200 {
            for j in 0..sub {
                x = rk4_step(&f, (k * sub + j) as f64 * h, &x, h);
            }
            core.advance(1e-3, m).unwrap();
            let (s, o) = f.get(&vrs);
            assert_eq!(s, OK);
            fmu.push(o);
            let c = core.outputs();
            reference.push(vec![c.f_chassis, c.f_wheel, c.z1, c.z1_dot, c.damper_force]);
        }
        let errs = max_rel(&fmu, &reference);
        println!("shock ME + RK4 ({h:e} s) vs core, max |err| / peak: {errs:?}");
        errs
    };
    let (worst, ratio) = rk4_convergence(run, 20);
    // Measured (damper_force): 4.4e-7 at 50 µs, 2.6e-8 at 25 µs, ratio 16.8.
    assert!(worst < 4e-8, "{worst:e}");
    assert!(
        (12.0..20.0).contains(&ratio),
        "error ratio {ratio} is not RK4's 16"
    );
}

#[test]
fn the_model_exchange_state_machine_refuses_what_the_standard_refuses() {
    let api = Fmi2::load();
    let f = Fmu::model_exchange(&api, &suspension_fmu::guids().0, "sm");
    let n = quarter_car::STATES.len();
    // Instantiated: only the nominals (and setters, state functions) are allowed.
    unsafe {
        let mut nominal = vec![0.0; n];
        assert_eq!(
            (api.fmi2GetNominalsOfContinuousStates)(f.c, nominal.as_mut_ptr(), n),
            OK
        );
        assert_eq!(nominal, vec![1.0; n]);
    }
    assert_eq!(f.derivatives(n).0, ERR);
    f.assert_error("Illegal call sequence");
    assert_eq!(f.set_time(0.0), ERR);
    assert_eq!(f.setup(0.0, Some(1.0)), OK);
    assert_eq!(f.enter(), OK);
    // Initialization mode: states readable, not settable; no time, no derivatives yet.
    assert_eq!(f.states(n).0, OK);
    assert_eq!(f.set_states(&vec![0.0; n]), ERR);
    assert_eq!(f.derivatives(n).0, ERR);
    assert_eq!(f.exit(), OK);
    // Event mode: time and derivatives, but no states (only in continuous-time mode).
    assert_eq!(f.set_time(0.0), OK);
    assert_eq!(f.derivatives(n).0, OK);
    assert_eq!(f.set_states(&vec![0.0; n]), ERR);
    f.assert_error("Illegal call sequence");
    // Co-Simulation functions are not Model Exchange's.
    assert_eq!(f.step(0.0, 1e-3), ERR);
    f.assert_error("not a function of the ModelExchange interface");
    assert_eq!(f.der(&[VR_X], &[0.1]), ERR);
    unsafe {
        assert_eq!((api.fmi2EnterContinuousTimeMode)(f.c), OK);
        let (mut event, mut terminate) = (7, 7);
        assert_eq!(
            (api.fmi2CompletedIntegratorStep)(f.c, 1, &mut event, &mut terminate),
            OK
        );
        assert_eq!((event, terminate), (0, 0));
        assert_eq!(
            (api.fmi2CompletedIntegratorStep)(f.c, 1, std::ptr::null_mut(), &mut terminate),
            ERR
        );
        // One event indicator (the slack tyre's margin; bonded: the static load): ni must be 1.
        let mut z = [0.0; 2];
        assert_eq!((api.fmi2GetEventIndicators)(f.c, z.as_mut_ptr(), 0), ERR);
        assert_eq!((api.fmi2GetEventIndicators)(f.c, z.as_mut_ptr(), 2), ERR);
        assert_eq!((api.fmi2GetEventIndicators)(f.c, z.as_mut_ptr(), 1), OK);
        let w = ChangingStiffnessModel::new(TABLE_1_CS).static_tire_load();
        assert_eq!(z[0], w);
    }
    let before = f.serialize();
    // Wrong lengths, non-finite states, a state beyond the core's bound, a fixed parameter:
    // refused, nothing changed.
    assert_eq!(f.set_states(&vec![0.0; n - 1]), ERR);
    f.assert_error("continuous states");
    assert_eq!(f.derivatives(n + 1).0, ERR);
    let mut bad = vec![0.0; n];
    bad[3] = f64::NAN;
    assert_eq!(f.set_states(&bad), ERR);
    bad[3] = 1e300;
    assert_eq!(f.set_states(&bad), ERR);
    assert_eq!(f.set(&[quarter_car::VR_FIRST_PARAMETER], &[300.0]), ERR);
    f.assert_error("fixed parameter");
    assert_eq!(f.set_time(f64::INFINITY), ERR);
    assert_eq!(f.serialize(), before);
    // Integrators overshoot the stop time and interpolate back: allowed.
    assert_eq!(f.set_time(1.003), OK);
    let state = f.serialize();
    assert_eq!(f.restore(&state), OK, "{:?}", f.errors());
    assert_eq!(unsafe { (api.fmi2EnterEventMode)(f.c) }, OK);
    assert_eq!(unsafe { (api.fmi2Terminate)(f.c) }, OK);
    assert_eq!(f.derivatives(n).0, OK);
    // A Model-Exchange state is not a Co-Simulation instance's.
    let cs = Fmu::quarter_car(&api);
    assert_eq!(cs.restore(&state), ERR);
}

/// A point with every state, input and c1 away from zero, in the given interface.
/// `extra` parameters are set before initialisation.
fn generic_point<'a>(api: &'a Fmi2, info: &ModelInfo, me: bool, extra: &[(&str, f64)]) -> Fmu<'a> {
    let guid = suspension_fmu::guid_of(info);
    let f = if me {
        Fmu::model_exchange(api, &guid, "dd")
    } else {
        Fmu::new(api, &guid, "dd")
    };
    // The passive car's tyre damping is 0 by default: nonzero here, so that the road's
    // direct effect through it (declared in the ModelStructure) shows in the Jacobian.
    if let Some(vr) = info.vr("c_tire") {
        assert_eq!(f.set(&[vr], &[80.0]), OK);
    }
    for (name, v) in extra {
        assert_eq!(f.set(&[info.vr(name).unwrap()], &[*v]), OK);
    }
    if me {
        f.init_me();
    } else {
        f.init();
    }
    let inputs = info.with_causality(Causality::Input);
    let values: Vec<f64> = inputs
        .iter()
        .enumerate()
        .map(|(k, &vr)| {
            let v = &info.variables[vr as usize];
            if v.name == "c1" {
                1500.0
            } else {
                0.004 * (k as f64 + 1.0) * if k % 2 == 0 { 1.0 } else { -1.0 }
            }
        })
        .collect();
    if me {
        assert_eq!(f.set(&inputs, &values), OK);
        let x: Vec<f64> = (0..info.states.len())
            .map(|k| 0.003 * (k as f64 + 1.0) * if k % 3 == 0 { -1.0 } else { 1.0 })
            .collect();
        assert_eq!(f.set_states(&x), OK);
    } else {
        // Steps on the way there, so that the state is not at rest.
        for k in 0..20 {
            let scale = (k + 1) as f64 / 20.0;
            let v: Vec<f64> = values
                .iter()
                .zip(&inputs)
                .map(|(v, &vr)| {
                    if info.variables[vr as usize].name == "c1" {
                        *v
                    } else {
                        v * scale
                    }
                })
                .collect();
            assert_eq!(f.set(&inputs, &v), OK);
            assert_eq!(f.step(k as f64 * 1e-3, 1e-3), OK);
        }
    }
    f
}

/// `unknown` read back (fmi2GetReal: outputs and the `der(…)` locals).
fn read(f: &Fmu, unknown: &[u32]) -> Vec<f64> {
    let (s, v) = f.get(unknown);
    assert_eq!(s, OK);
    v
}

/// Central difference of `unknown` with respect to `known` (an input or a state) at the
/// current point, step δ; the instance is put back after each side.
fn central(f: &Fmu, info: &ModelInfo, unknown: &[u32], known: u32, delta: f64) -> Vec<f64> {
    let base = f.serialize();
    let states = info.state_vrs();
    let side = |d: f64| {
        if let Some(k) = states.iter().position(|&s| s == known) {
            let (s, mut x) = f.states(states.len());
            assert_eq!(s, OK);
            x[k] += d;
            assert_eq!(f.set_states(&x), OK);
        } else {
            let (s, v) = f.get(&[known]);
            assert_eq!(s, OK);
            assert_eq!(f.set(&[known], &[v[0] + d]), OK, "{:?}", f.errors());
        }
        let out = read(f, unknown);
        assert_eq!(f.restore(&base), OK, "{:?} known {known} d {d}", f.errors());
        out
    };
    let (plus, minus) = (side(delta), side(-delta));
    plus.iter()
        .zip(&minus)
        .map(|(p, m)| (p - m) / (2.0 * delta))
        .collect()
}

#[test]
fn directional_derivatives_are_the_central_differences_and_the_declared_structure() {
    // The models are affine in the states and in every input but c1, and bilinear in c1: a
    // central difference has no truncation error, only rounding (≈ ε·|value|/δ). Every
    // (unknown, known) pair, in both interfaces, at a point where nothing is zero.
    let api = Fmi2::load();
    //
    // The quarter car with a damper table (kink at 0) and engaged travel stops as well: it is
    // piecewise affine, and the point is far from every kink (damper velocity ≈ 0.03 m/s,
    // travel ≈ −0.018 m, compression stop at 0.01 m), so the same holds there.
    let nonlinear: &[(&str, f64)] = &[
        ("damper_points", 3.0),
        ("damper_velocity_1", -1.0),
        ("damper_velocity_2", 0.0),
        ("damper_velocity_3", 1.0),
        ("damper_force_1", -900.0),
        ("damper_force_2", 20.0),
        ("damper_force_3", 1800.0),
        ("stops", 1.0),
        ("stop_compression", 0.01),
        ("stop_rebound", 0.01),
    ];
    let mut worst: f64 = 0.0;
    let configs = suspension_fmu::models()
        .map(|info| (info, &[][..]))
        .into_iter()
        .chain([(&quarter_car::INFO, nonlinear)]);
    for (info, extra) in configs {
        for me in [false, true] {
            let f = generic_point(&api, info, me, extra);
            let before = f.serialize();
            let mut unknown = info.with_causality(Causality::Output);
            let mut known = info.with_causality(Causality::Input);
            if me {
                unknown.extend(info.derivative_vrs());
                known.extend(info.state_vrs());
            }
            for &k in &known {
                let (s, v) = f.get(&[k]);
                assert_eq!(s, OK);
                let delta = 1e-6 * v[0].abs().max(1e-2);
                let (s, dd) = f.directional(&unknown, &[k], &[1.0]);
                assert_eq!(s, OK, "{:?}", f.errors());
                let fd = central(&f, info, &unknown, k, delta);
                for ((&u, d), c) in unknown.iter().zip(&dd).zip(&fd) {
                    // Rounding of the difference: ε·|value of u|/δ (and of the Jacobian entry).
                    let value = read(&f, &[u])[0].abs();
                    let scale = d.abs() + value / delta * f64::EPSILON * 4.0 + 1e-300;
                    let rel = (d - c).abs() / scale;
                    worst = worst.max(rel);
                    // Measured: worst 3.5e-8 (the rounding allowance above is 4 ε·|value|/δ).
                    assert!(
                        rel < 5e-8,
                        "{} me={me}: d {} / d {} = {d}, central difference {c}",
                        info.identifier,
                        info.variables[u as usize].name,
                        info.variables[k as usize].name
                    );
                    // The declared ModelStructure is the Jacobian's sparsity (in Model
                    // Exchange, where states are knowns); with the table c1 is ignored, so
                    // the structure is only an upper bound there.
                    if me {
                        let var = &info.variables[u as usize];
                        let kn = info.variables[k as usize].name;
                        let declared =
                            var.depends_on.contains(&kn) || var.depends_on_states.contains(&kn);
                        let ignored = !extra.is_empty() && kn == "c1";
                        assert_eq!(
                            *d != 0.0,
                            declared && !ignored,
                            "{}: {} on {kn} declared {declared}, ∂ = {d}",
                            info.identifier,
                            var.name
                        );
                    }
                }
            }
            // Several knowns at once: the seeds' combination of the columns.
            let seeds: Vec<f64> = (0..known.len()).map(|i| 0.5 - i as f64 * 0.3).collect();
            let (s, all) = f.directional(&unknown, &known, &seeds);
            assert_eq!(s, OK);
            for (i, &u) in unknown.iter().enumerate() {
                let sum: f64 = known
                    .iter()
                    .zip(&seeds)
                    .map(|(&k, &sd)| f.directional(&[u], &[k], &[1.0]).1[0] * sd)
                    .sum();
                assert!((all[i] - sum).abs() <= 1e-12 * (sum.abs() + all[i].abs() + 1e-300));
            }
            assert_eq!(
                f.serialize(),
                before,
                "directional derivatives changed the instance"
            );
        }
    }
    println!("worst |directional − central| / scale: {worst:e}");
}

#[test]
fn directional_derivatives_refuse_what_the_standard_refuses() {
    let api = Fmi2::load();
    let info = &quarter_car::INFO;
    let (z, z_ddot, der_z) = (
        info.vr("z").unwrap(),
        info.vr("z_ddot").unwrap(),
        info.vr("der(z)").unwrap(),
    );
    // Before initialisation: out of sequence.
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.directional(&[z], &[VR_X], &[1.0]).0, ERR);
    f.assert_error("Illegal call sequence");
    for me in [false, true] {
        let f = generic_point(&api, info, me, &[]);
        let before = f.serialize();
        // Unknowns: outputs, and state derivatives in ME only; knowns: inputs, and states in
        // ME only.
        assert_eq!(
            f.directional(&[der_z], &[VR_X], &[1.0]).0,
            if me { OK } else { ERR }
        );
        assert_eq!(
            f.directional(&[z], &[z], &[1.0]).0,
            if me { OK } else { ERR }
        );
        assert_eq!(f.directional(&[VR_X], &[VR_C1], &[1.0]).0, ERR);
        f.assert_error("is not an output");
        assert_eq!(f.directional(&[z], &[z_ddot], &[1.0]).0, ERR);
        f.assert_error("is not an input");
        assert_eq!(f.directional(&[z], &[1000], &[1.0]).0, ERR);
        f.assert_error("unknown value reference 1000");
        assert_eq!(f.directional(&[z], &[VR_X], &[f64::NAN]).0, ERR);
        assert_eq!(f.directional(&[z], &[VR_X], &[1e308]).0, OK);
        unsafe {
            // NULL arrays with a length: refused; empty arrays may be NULL.
            let null = std::ptr::null::<u32>();
            let nullf = std::ptr::null::<f64>();
            assert_eq!(
                (api.fmi2GetDirectionalDerivative)(
                    f.c,
                    [z].as_ptr(),
                    1,
                    [VR_X].as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    std::ptr::null_mut()
                ),
                ERR
            );
            f.assert_error("NULL array pointer");
            assert_eq!(
                (api.fmi2GetDirectionalDerivative)(
                    f.c,
                    [z].as_ptr(),
                    1,
                    null,
                    1,
                    [1.0].as_ptr(),
                    [0.0].as_mut_ptr()
                ),
                ERR
            );
            let mut out = [7.0];
            assert_eq!(
                (api.fmi2GetDirectionalDerivative)(
                    f.c,
                    [z].as_ptr(),
                    1,
                    null,
                    0,
                    nullf,
                    out.as_mut_ptr()
                ),
                OK
            );
            assert_eq!(out, [0.0], "no knowns: a zero derivative");
            assert_eq!(
                (api.fmi2GetDirectionalDerivative)(
                    f.c,
                    null,
                    0,
                    null,
                    0,
                    nullf,
                    std::ptr::null_mut()
                ),
                OK
            );
        }
        assert_eq!(f.serialize(), before);
    }
}
