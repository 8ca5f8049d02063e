//! The slack tyre in Model Exchange: its contact switches are state events of the one event
//! indicator `tire_margin`, handled by `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`.
//!
//! An event loop written here drives the FMU through the C ABI: classic RK4 on
//! `fmi2GetDerivatives` at 50 µs, the indicator read after every step, a sign change located by
//! bisection (to 1e-14 s) and the event handled at the far side of the root (as CVode does);
//! `valuesOfContinuousStatesChanged` re-reads the states. Reference: the core's
//! `simulate_with_contact(.., TireContact::Slack)` at 1 ms on the same piecewise-linear road
//! (a 6 cm, 20 ms bump sampled every 1 ms), which locates its switches inside each exact step.
//! Compared: every output at every 1 ms sample (tolerance from the measured figure, stated at
//! the assertion), the airborne samples, and each lift-off instant against one located
//! independently from the core's bonded exact solver (bisection on its sub-steps from the last
//! sample in contact).

mod common;

use common::fmi3::{Fmi3, Fmu3, OK3};
use common::{Fmi2, Fmu, OK};
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::models::QuarterCarModel;
use suspension::road::{Road, SampledRoad, Step};
use suspension::{
    ChangingStiffnessModel, DamperControl, PassiveModel, QuarterCarSolver, RunOptions, SolverKind,
    Trajectory,
};
use suspension_fmu::variables::ModelInfo;

const H: f64 = 1e-3;
const STEPS: usize = 400;
/// RK4 sub-steps per sample.
const SUB: usize = 20;

/// One car FMU's names.
struct Car {
    info: &'static ModelInfo,
    guid: String,
    n: usize,
}

impl Car {
    fn vr(&self, name: &str) -> u32 {
        self.info.vr(name).unwrap_or_else(|| panic!("no {name}"))
    }
}

fn cs() -> Car {
    Car {
        info: &suspension_fmu::quarter_car::INFO,
        guid: suspension_fmu::guids().0.clone(),
        n: 6,
    }
}

fn passive() -> Car {
    Car {
        info: &suspension_fmu::passive::INFO,
        guid: suspension_fmu::guids().2.clone(),
        n: 4,
    }
}

/// What the event loop calls, in FMI 2.0 and FMI 3.0 (each call asserted OK).
trait Me {
    fn set_time(&self, t: f64);
    fn set_x(&self, vr: u32, x: f64);
    fn set_states(&self, q: &[f64]);
    fn states(&self, n: usize) -> Vec<f64>;
    fn derivatives(&self, n: usize) -> Vec<f64>;
    fn get(&self, vrs: &[u32]) -> Vec<f64>;
    /// The one event indicator.
    fn indicator(&self) -> f64;
    /// Event mode, the event update, back to continuous time: whether the states changed.
    fn event(&self) -> bool;
}

impl Me for Fmu<'_> {
    fn set_time(&self, t: f64) {
        assert_eq!(Fmu::set_time(self, t), OK);
    }
    fn set_x(&self, vr: u32, x: f64) {
        assert_eq!(self.set(&[vr], &[x]), OK);
    }
    fn set_states(&self, q: &[f64]) {
        assert_eq!(Fmu::set_states(self, q), OK);
    }
    fn states(&self, n: usize) -> Vec<f64> {
        let (s, q) = Fmu::states(self, n);
        assert_eq!(s, OK);
        q
    }
    fn derivatives(&self, n: usize) -> Vec<f64> {
        let (s, dq) = Fmu::derivatives(self, n);
        assert_eq!(s, OK, "{:?}", self.errors());
        dq
    }
    fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let (s, v) = Fmu::get(self, vrs);
        assert_eq!(s, OK);
        v
    }
    fn indicator(&self) -> f64 {
        let mut z = [f64::NAN];
        // SAFETY: one writable element, a live instance.
        let s = unsafe { (self.api.fmi2GetEventIndicators)(self.c, z.as_mut_ptr(), 1) };
        assert_eq!(s, OK, "{:?}", self.errors());
        z[0]
    }
    fn event(&self) -> bool {
        let mut info = suspension_fmu::fmi2::Fmi2EventInfo::default();
        // SAFETY: a live instance, a writable event info.
        unsafe {
            assert_eq!((self.api.fmi2EnterEventMode)(self.c), OK);
            assert_eq!((self.api.fmi2NewDiscreteStates)(self.c, &mut info), OK);
            assert_eq!((self.api.fmi2EnterContinuousTimeMode)(self.c), OK);
        }
        assert_eq!(info.new_discrete_states_needed, 0);
        info.values_of_continuous_states_changed != 0
    }
}

impl Me for Fmu3<'_> {
    fn set_time(&self, t: f64) {
        assert_eq!(Fmu3::set_time(self, t), OK3);
    }
    fn set_x(&self, vr: u32, x: f64) {
        assert_eq!(self.set(&[vr], &[x]), OK3);
    }
    fn set_states(&self, q: &[f64]) {
        assert_eq!(Fmu3::set_states(self, q), OK3);
    }
    fn states(&self, n: usize) -> Vec<f64> {
        let (s, q) = Fmu3::states(self, n);
        assert_eq!(s, OK3);
        q
    }
    fn derivatives(&self, n: usize) -> Vec<f64> {
        let (s, dq) = Fmu3::derivatives(self, n);
        assert_eq!(s, OK3, "{:?}", self.errors());
        dq
    }
    fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let (s, v) = Fmu3::get(self, vrs);
        assert_eq!(s, OK3);
        v
    }
    fn indicator(&self) -> f64 {
        let mut z = [f64::NAN];
        // SAFETY: one writable element, a live instance.
        let s = unsafe { (self.api.fmi3GetEventIndicators)(self.c, z.as_mut_ptr(), 1) };
        assert_eq!(s, OK3, "{:?}", self.errors());
        z[0]
    }
    fn event(&self) -> bool {
        let mut f = [true; 5];
        let mut t = -1.0;
        let [a, b, c, d, e] = &mut f;
        // SAFETY: a live instance, writable out pointers.
        unsafe {
            assert_eq!((self.api.fmi3EnterEventMode)(self.c), OK3);
            assert_eq!(
                (self.api.fmi3UpdateDiscreteStates)(self.c, a, b, c, d, e, &mut t),
                OK3
            );
            assert_eq!((self.api.fmi3EnterContinuousTimeMode)(self.c), OK3);
        }
        // discreteStatesNeedUpdate, terminate, nominals changed, next event time defined.
        assert_eq!([f[0], f[1], f[2], f[4]], [false; 4]);
        f[3]
    }
}

/// What the event loop saw: the outputs at each sample, and each contact switch (time, now
/// airborne).
struct Run {
    rows: Vec<Vec<f64>>,
    switches: Vec<(f64, bool)>,
    events: usize,
}

/// Classic RK4 from `q` at `t` over `h` on the FMU's derivatives, the road at each stage set
/// from `road` (its value at the start, its left limit at the end: a jump at either end of
/// the step acts outside it, through the shifted state); leaves the FMU at `t + h` with the
/// result.
fn rk4(f: &dyn Me, vr_x: u32, road: &dyn Road, t: f64, q: &[f64], h: f64) -> Vec<f64> {
    let n = q.len();
    let deriv = |t: f64, x: f64, q: &[f64]| {
        f.set_time(t);
        f.set_x(vr_x, x);
        f.set_states(q);
        f.derivatives(n)
    };
    let add = |q: &[f64], k: &[f64], a: f64| -> Vec<f64> {
        q.iter().zip(k).map(|(q, k)| q + a * k).collect()
    };
    let (mid, end) = (road.x(t + h / 2.0), road.x_left(t + h));
    let k1 = deriv(t, road.x(t), q);
    let k2 = deriv(t + h / 2.0, mid, &add(q, &k1, h / 2.0));
    let k3 = deriv(t + h / 2.0, mid, &add(q, &k2, h / 2.0));
    let k4 = deriv(t + h, end, &add(q, &k3, h));
    let next: Vec<f64> = (0..n)
        .map(|i| q[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect();
    f.set_time(t + h);
    f.set_x(vr_x, end);
    f.set_states(&next);
    next
}

/// Drives the FMU `car` in Model Exchange with the slack tyre over `road` (its value only: Model
/// Exchange has no input derivatives).
fn event_loop(f: &dyn Me, car: &Car, road: &dyn Road) -> Run {
    let vr_x = car.vr("x");
    let outs: Vec<u32> = car
        .info
        .with_causality(suspension_fmu::variables::Causality::Output);
    let mut q = f.states(car.n);
    let (mut rows, mut switches, mut events) = (Vec::new(), Vec::new(), 0);
    let mut airborne = false;
    let h = H / SUB as f64;
    let mut z = f.indicator();
    for k in 0..=STEPS {
        // At a sample the road's value (a jump acts here, through the shifted state).
        f.set_time(k as f64 * H);
        f.set_x(vr_x, road.x(k as f64 * H));
        f.set_states(&q);
        rows.push(f.get(&outs));
        if k == STEPS {
            break;
        }
        for j in 0..SUB {
            // The last sub-step ends on the next sample exactly.
            let t_end = if j + 1 == SUB {
                (k + 1) as f64 * H
            } else {
                k as f64 * H + (j + 1) as f64 * h
            };
            let mut t = k as f64 * H + j as f64 * h;
            // Events inside this sub-step: step to its end, locate a sign change, handle it
            // at the root's far side, go on from there.
            while t < t_end {
                let q0 = q.clone();
                let next = rk4(f, vr_x, road, t, &q0, t_end - t);
                let z1 = f.indicator();
                if (z > 0.0) == (z1 > 0.0) {
                    (q, z, t) = (next, z1, t_end);
                    continue;
                }
                let (mut lo, mut hi) = (0.0, t_end - t);
                while hi - lo > 1e-14 {
                    let mid = 0.5 * (lo + hi);
                    rk4(f, vr_x, road, t, &q0, mid);
                    if (f.indicator() > 0.0) == (z > 0.0) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                q = rk4(f, vr_x, road, t, &q0, hi);
                t += hi;
                events += 1;
                if f.event() {
                    airborne = !airborne;
                    switches.push((t, airborne));
                    q = f.states(car.n);
                }
                z = f.indicator();
            }
        }
    }
    Run {
        rows,
        switches,
        events,
    }
}

/// The core's slack run over `road`.
fn core_run<M: QuarterCarModel<N> + Clone, const N: usize>(
    model: &M,
    road: &dyn Road,
) -> Trajectory {
    let opts = RunOptions {
        t_end: STEPS as f64 * H,
        dt: H,
        solver: SolverKind::Exact,
    };
    simulate_with_contact(model, road, &opts, DamperControl::Fixed, TireContact::Slack).unwrap()
}

/// Largest |FMU − core| / peak |core| over the outputs and the samples, but those at a road
/// jump: there the core records the state before the jump's impulse (it acts at the start of
/// the next step) with the road after it, the FMU the state after it.
fn worst(car: &Car, road: &dyn Road, rows: &[Vec<f64>], core: &Trajectory) -> (f64, &'static str) {
    let names: Vec<&'static str> = car
        .info
        .with_causality(suspension_fmu::variables::Causality::Output)
        .iter()
        .map(|&vr| car.info.variables[vr as usize].name)
        .collect();
    let mut worst = (0.0f64, "");
    for (i, name) in names.iter().enumerate() {
        let ci = suspension::OUTPUT_NAMES
            .iter()
            .position(|n| n == name)
            .unwrap();
        let peak = core
            .outputs
            .iter()
            .fold(0.0f64, |m, o| m.max(o.values()[ci].abs()));
        for (k, (a, b)) in rows.iter().zip(&core.outputs).enumerate() {
            let t = k as f64 * H;
            if road.x(t) != road.x_left(t) {
                continue;
            }
            let e = (a[i] - b.values()[ci]).abs() / peak;
            if e > worst.0 {
                worst = (e, name);
            }
        }
    }
    worst
}

/// The lift-off instant after sample `k − 1` (in contact) located with the core's bonded exact
/// solver: bisection on the sub-step τ at which the tyre's compressive force reaches zero.
fn core_lift_off<M: QuarterCarModel<N> + Copy, const N: usize>(
    model: &M,
    core: &Trajectory,
    road: &dyn Road,
    k: usize,
    state: impl Fn(&suspension::Outputs) -> [f64; N],
) -> f64 {
    let w = model.static_tire_load();
    let s0 = nalgebra::SVector::<f64, N>::from(state(&core.outputs[k - 1]));
    let t0 = (k - 1) as f64 * H;
    // Linear over the sample interval (both roads here are).
    let (x0, slope) = (road.x(t0), (road.x_left(t0 + H) - road.x(t0)) / H);
    let margin = |tau: f64| {
        let mut s = QuarterCarSolver::new(*model, SolverKind::Exact).unwrap();
        s.set_road(x0, slope).unwrap();
        s.set_state(&s0);
        s.advance(tau, x0 + slope * tau, slope).unwrap();
        w - s.outputs().tire_force
    };
    assert!(margin(1e-15) > 0.0 && margin(H) < 0.0);
    let (mut lo, mut hi) = (1e-15, H);
    while hi - lo > 1e-14 {
        let mid = 0.5 * (lo + hi);
        if margin(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    t0 + hi
}

/// The event loop on `car` against the core's slack run of `model`: outputs within `tol` of
/// each one's peak, the same airborne samples, lift-offs within `tol_t` of the core's.
fn check<M: QuarterCarModel<N> + Copy, const N: usize>(
    car: &Car,
    road: &dyn Road,
    model: &M,
    state: impl Fn(&suspension::Outputs) -> [f64; N],
    (tol, tol_t): (f64, f64),
    fmi3: bool,
) {
    let core = core_run(model, road);
    let run = if fmi3 {
        let api = Fmi3::load();
        let token = suspension_fmu::models()
            .into_iter()
            .zip(suspension_fmu::fmi3::tokens())
            .find(|(info, _)| info.identifier == car.info.identifier)
            .unwrap()
            .1;
        let f = Fmu3::new(&api, token, true);
        assert_eq!(f.set(&[car.vr("tire_contact")], &[1.0]), OK3);
        f.init();
        event_loop(&f, car, road)
    } else {
        let api = Fmi2::load();
        let f = Fmu::model_exchange(&api, &car.guid, "slack-me");
        assert_eq!(f.set(&[car.vr("tire_contact")], &[1.0]), OK);
        f.init_me();
        event_loop(&f, car, road)
    };
    let (e, name) = worst(car, road, &run.rows, &core);
    let ups: Vec<usize> = (1..core.airborne.len())
        .filter(|&k| core.airborne[k] && !core.airborne[k - 1])
        .collect();
    let downs = (1..core.airborne.len())
        .filter(|&k| !core.airborne[k] && core.airborne[k - 1])
        .count();
    eprintln!(
        "{} (FMI {}): ME events vs core: {e:.2e} of peak ({name}); {} events, {} switches; core: {} \
         lift-offs, {downs} landings",
        car.info.identifier,
        if fmi3 { "3.0" } else { "2.0" },
        run.events,
        run.switches.len(),
        ups.len()
    );
    assert!(e <= tol, "{e:e} ({name})");
    // The same airborne samples: the mode at each sample from the switches.
    let fmu_air: Vec<bool> = (0..=STEPS)
        .map(|k| {
            let ts = k as f64 * H;
            run.switches
                .iter()
                .rev()
                .find(|(te, _)| *te <= ts)
                .is_some_and(|s| s.1)
        })
        .collect();
    assert_eq!(fmu_air, core.airborne, "airborne samples");
    // Each lift-off instant against the core's bonded solver's.
    let lift: Vec<f64> = run.switches.iter().filter(|s| s.1).map(|s| s.0).collect();
    assert_eq!(lift.len(), ups.len());
    let mut worst_t = 0.0f64;
    for (&tf, &k) in lift.iter().zip(&ups) {
        let tc = core_lift_off(model, &core, road, k, &state);
        worst_t = worst_t.max((tf - tc).abs());
    }
    eprintln!("  lift-off instants: worst |FMU − core| = {worst_t:.2e} s");
    assert!(worst_t <= tol_t, "{worst_t:e} s");
}

/// The bump of the other slack tests: 6 cm, 20 ms at 15 m/s, sampled every 1 ms.
fn bump() -> SampledRoad {
    let (t, x) = common::bump_samples(STEPS, H);
    SampledRoad::new(t, x, "bump samples").unwrap()
}

/// A 5 cm road step at 0.1 s: the tyre's compression throws the wheel.
const STEP: Step = Step {
    amplitude: 0.05,
    time: 0.1,
};

/// The core's state order [z, ż, z1, ż1, y, ẏ] of the changing-stiffness car.
fn cs_state(o: &suspension::Outputs) -> [f64; 6] {
    [o.z, o.z_dot, o.z1, o.z1_dot, o.y, o.y_dot]
}

/// The passive car's [z, ż, y, ẏ].
fn passive_state(o: &suspension::Outputs) -> [f64; 4] {
    [o.z, o.z_dot, o.y, o.y_dot]
}

#[test]
fn quarter_car_model_exchange_with_the_slack_tyre_switches_at_state_events_as_the_core() {
    // A step: the road's velocity is 0 but at the jump (the exact impulse of the shifted
    // state), so Model Exchange sees everything the core sees. Measured (FMI 2.0 and 3.0
    // alike): 5.6e-8 of peak (damper_force; RK4's truncation at 50 µs), lift-offs 6.4e-12 s
    // from the core's bonded solver's; bounds ≈ 1.5×.
    for fmi3 in [false, true] {
        let model = ChangingStiffnessModel::default();
        check(&cs(), &STEP, &model, cs_state, (8.5e-8, 1e-11), fmi3);
    }
}

#[test]
fn passive_model_exchange_with_the_slack_tyre_switches_at_state_events_as_the_core() {
    // No tyre damping in the passive car (c_tire = 0): the road's velocity does not enter the
    // tyre force, so the bump is exact in Model Exchange too. Measured: bump 4.4e-12 of peak,
    // lift-off 1.4e-14 s; step 7.7e-12, 1.6e-15 s (the bisections' 1e-14 s); bounds ≈ 1.5×.
    for fmi3 in [false, true] {
        let model = PassiveModel::default();
        check(
            &passive(),
            &bump(),
            &model,
            passive_state,
            (6.6e-12, 2.2e-14),
            fmi3,
        );
        check(
            &passive(),
            &STEP,
            &model,
            passive_state,
            (1.2e-11, 2.5e-15),
            fmi3,
        );
    }
}

#[test]
fn model_exchange_misses_only_the_tyre_dampings_share_of_a_moving_road() {
    // Model Exchange has no input derivatives: on the bump (ẋ up to 1.5 m/s) the
    // changing-stiffness car's tire_force and indicator lack c2·ẋ, the tyre damping's share of
    // the road's velocity. Measured: 6.0e-2 of peak tire_force, lift-offs up to 1.41e-4 s
    // late; bounds ≈ 1.5× (the README states the limit; Co-Simulation has it exactly).
    let model = ChangingStiffnessModel::default();
    check(&cs(), &bump(), &model, cs_state, (9e-2, 2.1e-4), false);
}

#[test]
fn the_bonded_tyres_indicator_is_the_static_load_and_never_switches() {
    // On the step the bonded tyre pulls (tire_force above the static load), and its indicator
    // stays the static load: no event, nothing switches.
    let api = Fmi2::load();
    let car = cs();
    let f = Fmu::model_exchange(&api, &car.guid, "bonded-me");
    f.init_me();
    let w = ChangingStiffnessModel::default().static_tire_load();
    let run = event_loop(&f, &car, &STEP);
    assert_eq!((run.events, run.switches.len()), (0, 0));
    let i_tire = car
        .info
        .with_causality(suspension_fmu::variables::Causality::Output)
        .iter()
        .position(|&vr| car.info.variables[vr as usize].name == "tire_force")
        .unwrap();
    assert!(run.rows.iter().any(|o| o[i_tire] > 1.2 * w), "bonded pulls");
    assert_eq!(Me::indicator(&f), w);
    // A Model-Exchange event update with the bonded tyre changes nothing.
    assert!(!f.event());
}

#[test]
fn a_wheel_lands_on_a_rising_road_while_still_moving_up() {
    // The passive car (no tyre damping: Model Exchange sees everything) thrown by a 4 cm rise
    // in 4 ms, then a ramp rising at 1.2 m/s: the road catches the wheel on its way up
    // (0 < ẏ < ẋ at the landing). A landing rule asking for ẏ < ẋ, with ẋ read as 0 in Model
    // Exchange, never landed it and let it fly inside the road. Measured (FMI 2.0 and 3.0):
    // 4.3e-12 of peak (damper_force), the lift-off 3.7e-13 s from the core's bonded solver's
    // (on the ramp's 1 ms pieces); bounds ≈ 1.5×. With the old rule: one switch, the wheel
    // never landed, 2.4 of peak spring1_force off.
    let mut t = vec![0.0, 0.1, 0.104];
    let mut x = vec![0.0, 0.0, 0.04];
    for k in 1..=296 {
        t.push(0.104 + k as f64 * 1e-3);
        x.push(0.04 + 1.2 * k as f64 * 1e-3);
    }
    let road = SampledRoad::new(t, x, "throw and ramp").unwrap();
    let model = PassiveModel::default();
    let core = core_run(&model, &road);
    let landings: Vec<usize> = (1..core.airborne.len())
        .filter(|&k| !core.airborne[k] && core.airborne[k - 1])
        .collect();
    // The core lands the wheel once, on the ramp, while it still rises (ẏ > 0 just before).
    assert_eq!(landings.len(), 1, "{landings:?}");
    let rising = core.outputs[landings[0] - 1].y_dot;
    assert!(
        rising > 0.0 && rising < 1.2,
        "ẏ {rising} before the landing"
    );
    for fmi3 in [false, true] {
        check(
            &passive(),
            &road,
            &model,
            passive_state,
            (6.5e-12, 5.5e-13),
            fmi3,
        );
    }
}
