//! Every output of both models against a reference that shares no code with the crate: the
//! paper's equations (1)–(3) and the passive car's two equations typed again here, with the
//! paper's Table 1 numbers typed again here (not read from the crate), integrated by classic RK4
//! at 1/800 of the run's step (1/12000 at 1/60 s); and closed forms (the road step's impulse).
//! Then the README's step and sine tables, recomputed through the public API and pinned to the
//! digits the README prints.
//!
//! The road the exact solver integrates is the road sampled on its grid and joined linearly
//! (first-order hold), with the c2·ẋ term taking the slope of each segment, and a step as a jump
//! (impulse c2·Δx on the wheel). The reference integrates that same road, so what is left is
//! rounding (RK4's truncation is ~1e-15 at that step): the bounds below are 1.5× what was
//! measured (1e-13 to 6e-13 of each output's peak), nine orders below what a 1 % parameter
//! error, a flipped damper_force sign or a lost c2·ẋ term make. Each of those was made in a
//! copy of the crate and failed here. The bounds sit at rounding level: a change of the
//! solver's arithmetic may need them re-measured, which is the point.

use suspension::road::{Road, Sine, Step};
use suspension::{
    simulate, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, Outputs,
    PassiveModel, PassiveParams, RunOptions, SolverKind, Trajectory, OUTPUT_NAMES,
};

// Table 1, typed from the paper.
const M1: f64 = 200.0;
const M2: f64 = 12.0;
const M3: f64 = 1.0;
const M4: f64 = 37.5;
const K1: f64 = 5190.0;
const K2: f64 = 49050.0;
const K3: f64 = 365600.0;
const K5: f64 = 270800.0;
const C2: f64 = 100.0;
const C4: f64 = 1697.0;
// Table 2, typed from the paper.
const C1_AT: [(u32, f64); 5] = [
    (2, 2239.2128),
    (4, 1700.0),
    (6, 1000.0),
    (8, 550.0),
    (10, 330.0),
];
const AMPLITUDE: f64 = 0.01;

/// The CS car's parameters as the reference sees them.
#[derive(Clone, Copy)]
struct Cs {
    m1: f64,
    m2: f64,
    m3: f64,
    k1: f64,
    k2: f64,
    k3: f64,
    c2: f64,
}

const CS: Cs = Cs {
    m1: M1,
    m2: M2,
    m3: M3,
    k1: K1,
    k2: K2,
    k3: K3,
    c2: C2,
};

/// The passive car's parameters as the reference sees them.
#[derive(Clone, Copy)]
struct Passive {
    m1: f64,
    m4: f64,
    ks: f64,
    c4: f64,
    k5: f64,
    ct: f64,
}

const PASSIVE: Passive = Passive {
    m1: M1,
    m4: M4,
    ks: K1, // the project's documented assumption ks = k1 (the paper gives no ks)
    c4: C4,
    k5: K5,
    ct: 0.0, // assumed: no tyre damping on the passive car
};

/// A reference model: its right-hand side, impulse of a road jump on the state, and outputs, all
/// typed here from the equations.
trait Reference<const N: usize> {
    fn rhs(&self, c: f64, s: &[f64; N], x: f64, xd: f64) -> [f64; N];
    /// The state change of a road jump Δx: the tyre damping's impulse on the wheel.
    fn jump(&self, s: &mut [f64; N], dx: f64);
    /// The 12 outputs in the README's order (NaN where the model has no such quantity).
    fn outputs(&self, c: f64, s: &[f64; N], x: f64, xd: f64) -> [f64; 12];
    /// At rest over a flat road at height x0.
    fn rest(&self, x0: f64) -> [f64; N];
}

impl Reference<6> for Cs {
    fn rhs(&self, c1: f64, s: &[f64; 6], x: f64, xd: f64) -> [f64; 6] {
        let [z, zd, z1, z1d, y, yd] = *s;
        // (1)          m1·z̈  = −k1(z − y) − k2(z − z1)
        // (2)          m3·z̈1 = −c1(ż1 − ẏ) + k2(z − z1)
        // (3), fixed:  m2·ÿ  =  k1(z − y) − k3(y − x) − c2(ẏ − ẋ) + c1(ż1 − ẏ)
        let zdd = (-self.k1 * (z - y) - self.k2 * (z - z1)) / self.m1;
        let z1dd = (-c1 * (z1d - yd) + self.k2 * (z - z1)) / self.m3;
        let ydd = (self.k1 * (z - y) - self.k3 * (y - x) - self.c2 * (yd - xd) + c1 * (z1d - yd))
            / self.m2;
        [zd, zdd, z1d, z1dd, yd, ydd]
    }
    fn jump(&self, s: &mut [f64; 6], dx: f64) {
        // ∫ c2·ẋ dt over the jump = c2·Δx: the wheel's momentum changes by that at once.
        s[5] += self.c2 * dx / self.m2;
    }
    fn outputs(&self, c1: f64, s: &[f64; 6], x: f64, xd: f64) -> [f64; 12] {
        let [z, zd, z1, z1d, y, yd] = *s;
        [
            z,
            zd,
            (-self.k1 * (z - y) - self.k2 * (z - z1)) / self.m1,
            y,
            yd,
            z1,
            z1d,
            z - y,
            c1 * (z1d - yd),
            self.k1 * (z - y),
            self.k2 * (z - z1),
            self.k3 * (y - x) + self.c2 * (yd - xd),
        ]
    }
    fn rest(&self, x0: f64) -> [f64; 6] {
        [x0, 0.0, x0, 0.0, x0, 0.0]
    }
}

impl Reference<4> for Passive {
    fn rhs(&self, c4: f64, s: &[f64; 4], x: f64, xd: f64) -> [f64; 4] {
        let [z, zd, y, yd] = *s;
        // m1·z̈ = −ks(z − y) − c4(ż − ẏ);  m4·ÿ = ks(z − y) + c4(ż − ẏ) − k5(y − x) − ct(ẏ − ẋ)
        let zdd = (-self.ks * (z - y) - c4 * (zd - yd)) / self.m1;
        let ydd = (self.ks * (z - y) + c4 * (zd - yd) - self.k5 * (y - x) - self.ct * (yd - xd))
            / self.m4;
        [zd, zdd, yd, ydd]
    }
    fn jump(&self, s: &mut [f64; 4], dx: f64) {
        s[3] += self.ct * dx / self.m4;
    }
    fn outputs(&self, c4: f64, s: &[f64; 4], x: f64, xd: f64) -> [f64; 12] {
        let [z, zd, y, yd] = *s;
        [
            z,
            zd,
            (-self.ks * (z - y) - c4 * (zd - yd)) / self.m1,
            y,
            yd,
            f64::NAN,
            f64::NAN,
            z - y,
            c4 * (zd - yd),
            self.ks * (z - y),
            f64::NAN,
            self.k5 * (y - x) + self.ct * (yd - xd),
        ]
    }
    fn rest(&self, x0: f64) -> [f64; 4] {
        [x0, 0.0, x0, 0.0]
    }
}

/// The road as the reference sees it: a jump of `jump` at `jump_time` (a step), or the sine
/// A·sin(2πft) from t = 0; and its reported velocity.
#[derive(Clone, Copy)]
enum RefRoad {
    Step { height: f64, at: f64 },
    Sine { amp: f64, f: f64 },
}

impl RefRoad {
    /// x(t), right-continuous.
    fn x(&self, t: f64) -> f64 {
        match *self {
            Self::Step { height, at } => {
                if t >= at {
                    height
                } else {
                    0.0
                }
            }
            Self::Sine { amp, f } => {
                if t < 0.0 {
                    0.0
                } else {
                    amp * (2.0 * std::f64::consts::PI * f * t).sin()
                }
            }
        }
    }
    /// x just before t.
    fn x_left(&self, t: f64) -> f64 {
        match *self {
            Self::Step { at, .. } if t <= at => 0.0,
            _ => self.x(t),
        }
    }
    /// The road velocity the outputs report at t (0 on a step: its jump is the impulse).
    fn x_dot(&self, t: f64) -> f64 {
        match *self {
            Self::Step { .. } => 0.0,
            Self::Sine { amp, f } => {
                let w = 2.0 * std::f64::consts::PI * f;
                if t < 0.0 {
                    0.0
                } else {
                    amp * w * (w * t).cos()
                }
            }
        }
    }
    /// A jump strictly inside (t0, t1).
    fn jump_in(&self, t0: f64, t1: f64) -> Option<f64> {
        match *self {
            Self::Step { at, .. } if at > t0 && at < t1 => Some(at),
            _ => None,
        }
    }
}

fn add<const N: usize>(a: &[f64; N], b: &[f64; N], h: f64) -> [f64; N] {
    std::array::from_fn(|i| a[i] + h * b[i])
}

/// RK4 over [0, len] from `s`, `n` steps, with the road x0 + slope·τ (and ẋ = slope).
fn rk4_segment<const N: usize, R: Reference<N>>(
    r: &R,
    c: f64,
    s: &mut [f64; N],
    len: f64,
    x0: f64,
    slope: f64,
    n: usize,
) {
    let h = len / n as f64;
    for i in 0..n {
        let tau = i as f64 * h;
        let f = |s: &[f64; N], tau: f64| r.rhs(c, s, x0 + slope * tau, slope);
        let k1 = f(s, tau);
        let k2 = f(&add(s, &k1, h / 2.0), tau + h / 2.0);
        let k3 = f(&add(s, &k2, h / 2.0), tau + h / 2.0);
        let k4 = f(&add(s, &k3, h), tau + h);
        for j in 0..N {
            s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
}

/// The reference run: outputs at t = k·dt, k = 0..=n, with the damper `damper(t)` held over each
/// output interval. `sub` RK4 steps per interval.
fn reference_run<const N: usize, R: Reference<N>>(
    r: &R,
    road: RefRoad,
    damper: &dyn Fn(f64) -> f64,
    dt: f64,
    t_end: f64,
    sub: usize,
) -> Vec<[f64; 12]> {
    let n = (t_end / dt).round() as usize;
    let mut s = r.rest(road.x_left(0.0));
    // A jump at t = 0 acts at once.
    r.jump(&mut s, road.x(0.0) - road.x_left(0.0));
    let mut out = vec![r.outputs(damper(0.0), &s, road.x(0.0), road.x_dot(0.0))];
    for k in 0..n {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let c = damper(t0);
        match road.jump_in(t0, t1) {
            Some(tj) => {
                // Flat before and after the jump (a step road): split the interval there.
                let n1 = ((tj - t0) / dt * sub as f64).round().max(1.0) as usize;
                rk4_segment(r, c, &mut s, tj - t0, road.x_left(tj), 0.0, n1);
                r.jump(&mut s, road.x(tj) - road.x_left(tj));
                let n2 = sub.saturating_sub(n1).max(1);
                rk4_segment(r, c, &mut s, t1 - tj, road.x(tj), 0.0, n2);
            }
            None => {
                let (x0, x1) = (road.x(t0), road.x_left(t1));
                rk4_segment(r, c, &mut s, dt, x0, (x1 - x0) / dt, sub);
            }
        }
        out.push(r.outputs(c, &s, road.x(t1), road.x_dot(t1)));
    }
    out
}

/// The outputs by field name (not through the crate's ordering), in the README's order.
fn by_field(o: &Outputs) -> [f64; 12] {
    [
        o.z,
        o.z_dot,
        o.z_ddot,
        o.y,
        o.y_dot,
        o.z1,
        o.z1_dot,
        o.travel,
        o.damper_force,
        o.spring1_force,
        o.spring2_force,
        o.tire_force,
    ]
}

const NAMES: [&str; 12] = [
    "z",
    "z_dot",
    "z_ddot",
    "y",
    "y_dot",
    "z1",
    "z1_dot",
    "travel",
    "damper_force",
    "spring1_force",
    "spring2_force",
    "tire_force",
];

/// max |api − ref| / peak |ref| for each output (NaN outputs must be NaN on both sides).
fn relative_errors(traj: &Trajectory, reference: &[[f64; 12]]) -> [f64; 12] {
    assert_eq!(traj.outputs.len(), reference.len(), "sample count");
    let mut err = [0.0f64; 12];
    let mut peak = [0.0f64; 12];
    for (o, r) in traj.outputs.iter().zip(reference) {
        let a = by_field(o);
        for i in 0..12 {
            if r[i].is_nan() {
                assert!(a[i].is_nan(), "{} must be NaN, got {}", NAMES[i], a[i]);
                continue;
            }
            err[i] = err[i].max((a[i] - r[i]).abs());
            peak[i] = peak[i].max(r[i].abs());
        }
    }
    std::array::from_fn(|i| if peak[i] > 0.0 { err[i] / peak[i] } else { 0.0 })
}

/// Asserts every output's relative error is below `bound`; prints them (the measured figures).
fn check(what: &str, err: &[f64; 12], bound: f64) {
    let worst = err.iter().copied().fold(0.0, f64::max);
    eprintln!("{what}: worst {worst:.2e} (bound {bound:.1e})");
    for (name, e) in NAMES.iter().zip(err) {
        eprintln!("  {name:>14}: {e:.2e}");
        assert!(
            *e <= bound,
            "{what}: {name} off by {e:e} of its peak (bound {bound:e})"
        );
    }
}

/// RK4 steps per 1 ms output interval (1.25 µs): the reference's truncation error on the fast m3
/// mode (|λ| ≈ 2240 rad/s at 2 openings) is then ~1e-15, below the rounding of either side. At
/// 200 per interval it was 8.5e-12 of the peak damper force, which would set the floor.
const SUB: usize = 800;

fn cs_params(c1: f64) -> ChangingStiffnessParams {
    ChangingStiffnessParams {
        m1: M1,
        m2: M2,
        m3: M3,
        k1: K1,
        k2: K2,
        k3: K3,
        c1,
        c2: C2,
    }
}

fn run_cs(
    model: &ChangingStiffnessModel,
    road: &dyn Road,
    dt: f64,
    t_end: f64,
    damper: DamperControl,
) -> Trajectory {
    let opts = RunOptions {
        t_end,
        dt,
        solver: SolverKind::Exact,
    };
    simulate(model, road, &opts, damper, None).unwrap()
}

/// Table 1 itself is pinned in `pins.rs`; here the crate's defaults must be the numbers the
/// reference was typed with, or every comparison below would compare two different cars.
#[test]
fn crate_defaults_are_the_reference_numbers() {
    assert_eq!(ChangingStiffnessParams::default(), cs_params(2239.2128));
    let p = PassiveParams::default();
    assert_eq!(
        (p.m1, p.m4, p.ks, p.c4, p.k5, p.c_tire),
        (PASSIVE.m1, PASSIVE.m4, PASSIVE.ks, PASSIVE.c4, PASSIVE.k5, PASSIVE.ct)
    );
}

#[test]
fn outputs_are_named_consistently() {
    // The CSV columns, the FMU's value references and `get` use `values()`; they must be the
    // named fields in the README's order.
    assert_eq!(OUTPUT_NAMES, NAMES);
    let o = Outputs {
        z: 1.0,
        z_dot: 2.0,
        z_ddot: 3.0,
        y: 4.0,
        y_dot: 5.0,
        z1: 6.0,
        z1_dot: 7.0,
        travel: 8.0,
        damper_force: 9.0,
        spring1_force: 10.0,
        spring2_force: 11.0,
        tire_force: 12.0,
    };
    assert_eq!(o.values(), by_field(&o));
    for (i, n) in NAMES.iter().enumerate() {
        assert_eq!(o.get(n), Some((i + 1) as f64), "{n}");
    }
}

#[test]
fn road_step_at_t0_gives_the_closed_form_first_sample() {
    // At t = 0⁺ after a 0.01 m step nothing has moved yet except the wheel's velocity, which the
    // tyre damping's impulse c2·Δx sets to c2·Δx/m2 (0.0833 m/s). Every output then follows in
    // closed form. Rounding only: 8 ulps of each value.
    for (_, c1) in C1_AT {
        let model = ChangingStiffnessModel::new(cs_params(c1));
        let traj = run_cs(
            &model.with_damper(c1),
            &Step::default(),
            1e-3,
            1e-3,
            DamperControl::Fixed,
        );
        let o = by_field(&traj.outputs[0]);
        let yd = C2 * AMPLITUDE / M2;
        let expect = [
            0.0,
            0.0,
            0.0,
            0.0,
            yd,
            0.0,
            0.0,
            0.0,
            -c1 * yd, // damper c1·(ż1 − ẏ): the wheel moves up, m3 not yet: negative
            0.0,
            0.0,
            K3 * (0.0 - AMPLITUDE) + C2 * yd, // k3·(y − x) + c2·(ẏ − ẋ), ẋ = 0 after the jump
        ];
        for i in 0..12 {
            let tol = 8.0 * f64::EPSILON * expect[i].abs().max(1e-300);
            assert!(
                (o[i] - expect[i]).abs() <= tol,
                "c1 = {c1}: {} = {} at t = 0⁺, closed form {}",
                NAMES[i],
                o[i],
                expect[i]
            );
        }
    }
}

#[test]
fn passive_road_step_impulse_with_tyre_damping() {
    // The passive car has no tyre damping by default (no impulse); with one, the same closed form.
    let ct = 150.0;
    let model = PassiveModel::new(PassiveParams {
        c_tire: ct,
        ..PassiveParams::default()
    });
    let opts = RunOptions {
        t_end: 1e-3,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let traj = simulate(
        &model.with_damper(C4),
        &Step::default(),
        &opts,
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    let o = &traj.outputs[0];
    let yd = ct * AMPLITUDE / M4;
    assert!(
        (o.y_dot - yd).abs() <= 8.0 * f64::EPSILON * yd,
        "{}",
        o.y_dot
    );
    assert!((o.damper_force + C4 * yd).abs() <= 8.0 * f64::EPSILON * C4 * yd);
    assert!((o.z_ddot - C4 * yd / M1).abs() <= 8.0 * f64::EPSILON * C4 * yd / M1);
    let tire = -K5 * AMPLITUDE + ct * yd;
    assert!((o.tire_force - tire).abs() <= 8.0 * f64::EPSILON * tire.abs());
}

// ---- every output against RK4 of the re-typed equations -------------------------------------

#[test]
fn cs_step_every_output_every_opening_at_1ms() {
    // Measured: worst 5.4e-13 of the peak (z at 2 openings; z1 5.2e-13, travel 4.1e-13): the
    // rounding of the matrix exponential and of RK4's 3 million steps. Bound 1.5×.
    let mut worst = [0.0f64; 12];
    for (n, c1) in C1_AT {
        let model = ChangingStiffnessModel::new(cs_params(c1));
        let traj = run_cs(
            &model.with_damper(c1),
            &Step::default(),
            1e-3,
            3.0,
            DamperControl::Fixed,
        );
        let r = reference_run(
            &CS,
            RefRoad::Step {
                height: AMPLITUDE,
                at: 0.0,
            },
            &|_| c1,
            1e-3,
            3.0,
            SUB,
        );
        let e = relative_errors(&traj, &r);
        check(&format!("cs-{n} step"), &e, STEP_BOUND);
        for i in 0..12 {
            worst[i] = worst[i].max(e[i]);
        }
    }
    eprintln!("worst over openings: {worst:?}");
}
const STEP_BOUND: f64 = 8.2e-13;

#[test]
fn cs_step_every_output_at_a_coarse_60hz_step() {
    // The exact solver is exact at any step: 1/60 s, 14× the step at which RK4 itself turns
    // unstable. Measured: worst 2.4e-13 (z). Bound 1.5×.
    let dt = 1.0 / 60.0;
    let c1 = C1_AT[0].1;
    let model = ChangingStiffnessModel::new(cs_params(c1));
    let traj = run_cs(
        &model.with_damper(c1),
        &Step::default(),
        dt,
        3.0,
        DamperControl::Fixed,
    );
    let road = RefRoad::Step {
        height: AMPLITUDE,
        at: 0.0,
    };
    let r = reference_run(&CS, road, &|_| c1, dt, 3.0, 12_000);
    check(
        "cs-2 step, dt = 1/60 s",
        &relative_errors(&traj, &r),
        3.6e-13,
    );
}

#[test]
fn cs_step_inside_a_solver_step_is_split_there() {
    // A step at 10.5 ms with 1 ms samples: the solver must cut its step at the jump.
    // Measured: 1.3e-13. Bound 1.5×.
    let c1 = C1_AT[1].1;
    let model = ChangingStiffnessModel::new(cs_params(c1));
    let road = Step {
        amplitude: AMPLITUDE,
        time: 0.0105,
    };
    let traj = run_cs(
        &model.with_damper(c1),
        &road,
        1e-3,
        2.0,
        DamperControl::Fixed,
    );
    let r = reference_run(
        &CS,
        RefRoad::Step {
            height: AMPLITUDE,
            at: 0.0105,
        },
        &|_| c1,
        1e-3,
        2.0,
        SUB,
    );
    check("cs-4 step at 10.5 ms", &relative_errors(&traj, &r), 2.0e-13);
}

#[test]
fn cs_sine_every_output_at_several_frequencies() {
    // 0.01 m sines at 1, 5 and 10 Hz (the README's range), 2 s, with the c2·ẋ term the only
    // way the road's velocity enters. Measured: worst 5.8e-13 (tire_force, cs-10 at 1 Hz).
    // Bound 1.5×.
    for f in [1.0, 5.0, 10.0] {
        for (n, c1) in [C1_AT[0], C1_AT[4]] {
            let model = ChangingStiffnessModel::new(cs_params(c1));
            let road = Sine {
                amplitude: AMPLITUDE,
                frequency: f,
            };
            let traj = run_cs(
                &model.with_damper(c1),
                &road,
                1e-3,
                2.0,
                DamperControl::Fixed,
            );
            let r = reference_run(
                &CS,
                RefRoad::Sine { amp: AMPLITUDE, f },
                &|_| c1,
                1e-3,
                2.0,
                SUB,
            );
            check(
                &format!("cs-{n} sine {f} Hz"),
                &relative_errors(&traj, &r),
                8.7e-13,
            );
        }
    }
}

#[test]
fn cs_damper_schedule_every_output() {
    // c1 switched 2 → 8 → 4 openings during the step response. Measured: 3.0e-13. Bound 1.5×.
    let schedule = vec![(0.0, C1_AT[0].1), (0.3, C1_AT[3].1), (0.7, C1_AT[1].1)];
    let model = ChangingStiffnessModel::new(cs_params(C1_AT[0].1));
    let traj = run_cs(
        &model,
        &Step::default(),
        1e-3,
        2.0,
        DamperControl::Schedule(schedule),
    );
    let damper = |t: f64| {
        // from 0.3 s and from 0.7 s (on the grid: compare with a margin of half a sample)
        if t > 0.7 - 5e-4 {
            1700.0
        } else if t > 0.3 - 5e-4 {
            550.0
        } else {
            2239.2128
        }
    };
    let road = RefRoad::Step {
        height: AMPLITUDE,
        at: 0.0,
    };
    let r = reference_run(&CS, road, &damper, 1e-3, 2.0, SUB);
    check("cs schedule 2→8→4", &relative_errors(&traj, &r), 4.5e-13);
    // The trajectory reports the damper in force after each sample.
    assert_eq!(traj.damper[0], 2239.2128);
    assert_eq!(
        traj.damper[300], 2239.2128,
        "the step into 0.3 s ran at 2 openings"
    );
    assert_eq!(traj.damper[301], 550.0);
    assert_eq!(traj.damper[2000], 1700.0);
}

#[test]
fn cs_non_default_parameters_every_output() {
    // Every parameter moved away from Table 1, by different factors, so that a swapped or
    // ignored parameter shows. Measured: 1.3e-13. Bound 1.5×.
    let r_params = Cs {
        m1: 260.0,
        m2: 15.0,
        m3: 2.5,
        k1: 7000.0,
        k2: 30000.0,
        k3: 300000.0,
        c2: 400.0,
    };
    let p = ChangingStiffnessParams {
        m1: 260.0,
        m2: 15.0,
        m3: 2.5,
        k1: 7000.0,
        k2: 30000.0,
        k3: 300000.0,
        c1: 800.0,
        c2: 400.0,
    };
    let model = ChangingStiffnessModel::new(p);
    for (road, rr) in [
        (
            Box::new(Step::default()) as Box<dyn Road>,
            RefRoad::Step {
                height: AMPLITUDE,
                at: 0.0,
            },
        ),
        (
            Box::new(Sine {
                amplitude: AMPLITUDE,
                frequency: 3.0,
            }),
            RefRoad::Sine {
                amp: AMPLITUDE,
                f: 3.0,
            },
        ),
    ] {
        let traj = run_cs(
            &model.with_damper(800.0),
            road.as_ref(),
            1e-3,
            2.0,
            DamperControl::Fixed,
        );
        let r = reference_run(&r_params, rr, &|_| 800.0, 1e-3, 2.0, SUB);
        check(
            &format!("cs non-default, {}", road.describe()),
            &relative_errors(&traj, &r),
            1.9e-13,
        );
    }
}

#[test]
fn passive_every_output_step_and_sine_both_springs() {
    // Measured: worst 1.3e-13 (ks = k1, no tyre damping, step). Bound 1.5×.
    for ks in [K1, K1 + K2] {
        for ct in [0.0, 150.0] {
            let p = PassiveParams {
                m1: M1,
                m4: M4,
                ks,
                c4: C4,
                k5: K5,
                c_tire: ct,
            };
            let reference = Passive { ks, ct, ..PASSIVE };
            let model = PassiveModel::new(p);
            for (road, rr) in [
                (
                    Box::new(Step::default()) as Box<dyn Road>,
                    RefRoad::Step {
                        height: AMPLITUDE,
                        at: 0.0,
                    },
                ),
                (
                    Box::new(Sine {
                        amplitude: AMPLITUDE,
                        frequency: 5.0,
                    }),
                    RefRoad::Sine {
                        amp: AMPLITUDE,
                        f: 5.0,
                    },
                ),
            ] {
                let opts = RunOptions {
                    t_end: 2.0,
                    dt: 1e-3,
                    solver: SolverKind::Exact,
                };
                let traj = simulate(
                    &model.with_damper(C4),
                    road.as_ref(),
                    &opts,
                    DamperControl::Fixed,
                    None,
                )
                .unwrap();
                let r = reference_run(&reference, rr, &|_| C4, 1e-3, 2.0, SUB);
                check(
                    &format!("passive ks = {ks}, c_tire = {ct}, {}", road.describe()),
                    &relative_errors(&traj, &r),
                    1.9e-13,
                );
            }
        }
    }
}

// ---- the README's tables, through the public API --------------------------------------------

/// One README step row: overshoot [%], 2 % settling [s], peak ż, peak z̈, peak damper force.
type StepRow = (&'static str, f64, f64, f64, f64, f64);

/// The README's "Step, 0.01 m" table, as printed.
const README_STEP: [StepRow; 7] = [
    ("cs-2", 25.49, 1.025, 0.0904, 3.942, 442.9),
    ("cs-4", 24.16, 0.927, 0.0810, 3.801, 415.9),
    ("cs-6", 33.88, 1.412, 0.0639, 3.461, 353.9),
    ("cs-8", 50.44, 2.646, 0.0502, 2.971, 272.0),
    ("cs-10", 64.34, 4.503, 0.0480, 2.503, 216.3),
    ("passive-k1", 18.19, 0.994, 0.1111, 4.809, 933.2),
    ("passive-k1+k2", 61.51, 1.285, 0.1526, 5.920, 877.3),
];
/// Decimals printed in each column of the step table.
const STEP_DECIMALS: [i32; 5] = [2, 3, 4, 3, 1];

/// The README's sine table, |z|/A at 0.5, 1, 2, 5, 8, 10 Hz, as printed (3 decimals), except
/// the cells of [`README_SINE_ERRATA`], which hold the value the model gives.
const README_SINE: [(&str, [f64; 6]); 7] = [
    ("cs-2", [1.154, 1.238, 1.100, 0.257, 0.104, 0.069]),
    ("cs-4", [1.212, 1.261, 0.867, 0.227, 0.099, 0.067]),
    ("cs-6", [1.357, 1.345, 0.546, 0.163, 0.084, 0.060]),
    ("cs-8", [1.508, 1.508, 0.343, 0.101, 0.059, 0.046]),
    ("cs-10", [1.581, 1.653, 0.258, 0.066, 0.040, 0.033]),
    ("passive-k1", [1.207, 1.111, 0.682, 0.315, 0.244, 0.235]),
    ("passive-k1+k2", [1.047, 1.210, 2.403, 0.466, 0.248, 0.215]),
];
const SINE_HZ: [f64; 6] = [0.5, 1.0, 2.0, 5.0, 8.0, 10.0];

/// Cells the README prints wrongly: (configuration, frequency, README's value, the model's).
/// Empty: cs-6 at 5 Hz printed 0.164 (the 30 s run gives 0.163453, the analytic |Z/X| 0.163472)
/// and was corrected.
const README_SINE_ERRATA: [(&str, f64, f64, f64); 0] = [];

/// The seven configurations, run through `simulate` with the numbers typed here.
fn run_config(label: &str, road: &dyn Road, t_end: f64) -> Trajectory {
    let opts = RunOptions {
        t_end,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let passive = |ks: f64| {
        let model = PassiveModel::new(PassiveParams {
            m1: M1,
            m4: M4,
            ks,
            c4: C4,
            k5: K5,
            c_tire: 0.0,
        });
        simulate(
            &model.with_damper(C4),
            road,
            &opts,
            DamperControl::Fixed,
            None,
        )
        .unwrap()
    };
    match label {
        "passive-k1" => passive(K1),
        "passive-k1+k2" => passive(K1 + K2),
        cs => {
            let n: u32 = cs.trim_start_matches("cs-").parse().unwrap();
            let c1 = C1_AT.iter().find(|r| r.0 == n).unwrap().1;
            let model = ChangingStiffnessModel::new(cs_params(c1));
            simulate(
                &model.with_damper(c1),
                road,
                &opts,
                DamperControl::Fixed,
                None,
            )
            .unwrap()
        }
    }
}

fn peak(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Asserts `value` prints as `printed` with `decimals` decimals, and returns where it sits in
/// the rounding interval (0 = at its centre, 1 = at its edge).
fn assert_prints_as(what: &str, value: f64, printed: f64, decimals: i32) -> f64 {
    let half = 0.5 * 10f64.powi(-decimals);
    let off = (value - printed).abs() / half;
    assert!(
        off < 1.0,
        "{what}: computed {value}, the README prints {printed} ({decimals} decimals)"
    );
    off
}

#[test]
fn readme_step_table_to_its_printed_digits() {
    // 10 s at 1 ms (the study's run). The overshoot is (max z − A)/A; the 2 % settling time is the
    // sample after the last one outside ±2 % of A; peaks are of |value|.
    // Measured: the value closest to a rounding edge is cs-6's peak z̈, 3.4605003 against the
    // edge 3.4605 (0.9995 of the half-interval): 7.7e-8 relative from flipping, 1e5× the
    // 5e-13 the solver's rounding moves it (see the RK4 tests above), so not a one-ulp pass.
    // A 1 % k2 error moves most cells by many units of their last digit.
    for (label, os, settle, zd, zdd, fd) in README_STEP {
        let traj = run_config(label, &Step::default(), 10.0);
        let z: Vec<f64> = traj.outputs.iter().map(|o| o.z).collect();
        let max = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let overshoot = (max - AMPLITUDE) / AMPLITUDE * 100.0;
        let last_out = z
            .iter()
            .rposition(|v| (v - AMPLITUDE).abs() > 0.02 * AMPLITUDE)
            .expect("it leaves the band");
        let settling = traj.time[last_out + 1];
        let got = [
            overshoot,
            settling,
            peak(traj.outputs.iter().map(|o| o.z_dot)),
            peak(traj.outputs.iter().map(|o| o.z_ddot)),
            peak(traj.outputs.iter().map(|o| o.damper_force)),
        ];
        let want = [os, settle, zd, zdd, fd];
        for (i, col) in [
            "overshoot",
            "settling",
            "peak z_dot",
            "peak z_ddot",
            "peak damper",
        ]
        .iter()
        .enumerate()
        {
            let what = format!("{label} {col}");
            let off = assert_prints_as(&what, got[i], want[i], STEP_DECIMALS[i]);
            eprintln!("{what:>28}: {:.7} ({off:.4} of the half-interval)", got[i]);
        }
    }
}

#[test]
fn readme_sine_table_to_its_printed_digits() {
    // 30 s at 1 ms, steady-state |z| read as the peak over t ≥ 20 s, over the 0.01 m amplitude.
    // Measured: closest to a rounding edge, passive-k1 at 1 Hz, 1.1105001 against the edge
    // 1.1105 (1.2e-7 relative from flipping: 2e5× the solver's rounding).
    for (label, row) in README_SINE {
        for (f, printed) in SINE_HZ.iter().zip(row) {
            let road = Sine {
                amplitude: AMPLITUDE,
                frequency: *f,
            };
            let traj = run_config(label, &road, 30.0);
            let steady = traj
                .time
                .iter()
                .zip(&traj.outputs)
                .filter(|(t, _)| **t >= 20.0)
                .map(|(_, o)| o.z);
            let ratio = peak(steady) / AMPLITUDE;
            let what = format!("{label} {f} Hz");
            let off = assert_prints_as(&what, ratio, printed, 3);
            eprintln!("{what:>20}: {ratio:.7} ({off:.4} of the half-interval)");
        }
    }
}

/// The cells of the README table that follows the line starting with `heading`: label → numbers.
fn readme_table(readme: &str, heading: &str) -> Vec<(String, Vec<f64>)> {
    let at = readme
        .find(heading)
        .unwrap_or_else(|| panic!("README has no `{heading}`"));
    readme[at..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .filter_map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split('|').map(str::trim).collect();
            let nums: Option<Vec<f64>> = cells[1..].iter().map(|c| c.parse().ok()).collect();
            Some((cells[0].to_string(), nums?))
        })
        .collect()
}

#[test]
fn readme_prints_the_tables_pinned_here() {
    // The tables above are copies of the README's: the README must still print them (an edit of
    // either side shows here), apart from the listed errata, which may be fixed in the README.
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let step = readme_table(&readme, "**Step, 0.01 m**");
    let want: Vec<(String, Vec<f64>)> = README_STEP
        .iter()
        .map(|r| (r.0.to_string(), vec![r.1, r.2, r.3, r.4, r.5]))
        .collect();
    assert_eq!(step, want, "README step table");
    let sine = readme_table(&readme, "**Sine, 0.01 m, steady-state");
    assert_eq!(sine.len(), README_SINE.len(), "README sine table rows");
    for ((label, cells), (want_label, want)) in sine.iter().zip(README_SINE) {
        assert_eq!(label, want_label);
        for ((got, want), f) in cells.iter().zip(want).zip(SINE_HZ) {
            match README_SINE_ERRATA.iter().find(|e| e.0 == label && e.1 == f) {
                Some(&(_, _, wrong, right)) => {
                    assert_eq!(want, right);
                    assert!(*got == wrong || *got == right, "{label} {f} Hz: {got}");
                    if *got == wrong {
                        eprintln!(
                            "README erratum: {label} at {f} Hz prints {wrong}, the model gives \
                             {right}"
                        );
                    }
                }
                None => assert_eq!(*got, want, "README sine table, {label} at {f} Hz"),
            }
        }
    }
}

// ---- the shock element alone, and the models' other functions, against closed forms ---------
//
// The element (src/shock.rs) is what the plugin and the Shock FMU run; the models' energy, tyre
// spring force, airborne dynamics and static load drive the energy checks and the slack tyre.
// Each is compared here with its equation typed again. (Mutation testing found these unchecked.)

use suspension::params::GRAVITY;
use suspension::shock::{ChangingStiffnessShock, MountMotion, PassiveStrut, ShockParams};
use suspension::{QuarterCarModel, SolverError};

/// A shock that is not Table 1's, with m3 ≠ 1 (so that dividing by m3 and multiplying by it
/// differ) and a preload.
const SHOCK: ShockParams = ShockParams {
    m3: 2.5,
    k1: 7000.0,
    k2: 30000.0,
    preload: 300.0,
};

/// Mount motion at t: chassis 0.01·sin(2π·3t), wheel 0.003 + 0.02·sin(2π·7t), with velocities.
fn mounts_at(t: f64) -> MountMotion {
    let (w1, w2) = (
        2.0 * std::f64::consts::PI * 3.0,
        2.0 * std::f64::consts::PI * 7.0,
    );
    MountMotion {
        x_chassis: 0.01 * (w1 * t).sin(),
        v_chassis: 0.01 * w1 * (w1 * t).cos(),
        x_wheel: 0.003 + 0.02 * (w2 * t).sin(),
        v_wheel: 0.02 * w2 * (w2 * t).cos(),
    }
}

/// (f_chassis, f_wheel, z1, ż1, damper force, travel, stored energy) from the element's
/// equations: f_chassis = −k1(z − y) − k2(z − z1) + preload, f_wheel = k1(z − y) + c1(ż1 − ẏ) −
/// preload, energy ½k1(z − y)² + ½k2(z − z1)² + ½m3·ż1².
fn shock_reference_outputs(p: &ShockParams, c1: f64, m: &MountMotion, s: [f64; 2]) -> [f64; 7] {
    let (z, y, yd) = (m.x_chassis, m.x_wheel, m.v_wheel);
    let [z1, z1d] = s;
    [
        -p.k1 * (z - y) - p.k2 * (z - z1) + p.preload,
        p.k1 * (z - y) + c1 * (z1d - yd) - p.preload,
        z1,
        z1d,
        c1 * (z1d - yd),
        z - y,
        0.5 * p.k1 * (z - y).powi(2) + 0.5 * p.k2 * (z - z1).powi(2) + 0.5 * p.m3 * z1d * z1d,
    ]
}

#[test]
fn shock_element_against_rk4_with_non_default_parameters() {
    // The element advances m3 exactly for mounts whose z and ẏ are linear over the step; the
    // reference integrates m3·z̈1 = −c1(ż1 − ẏ) + k2(z − z1) with the same linear mounts by RK4
    // at h/800, c1 switching from 800 to 1700 N·s/m at 0.15 s.
    // Measured: worst 3.7e-14 of the peak (energy; damper force 2.6e-14, z1 2.4e-14, travel 0).
    // Bound 1.5×.
    let h = 1e-3;
    let p = SHOCK;
    let mut shock = ChangingStiffnessShock::new(p, 800.0).unwrap();
    assert_eq!(*shock.params(), p);
    shock.set_mounts(mounts_at(0.0)).unwrap();
    shock.settle();
    let m0 = mounts_at(0.0);
    assert_eq!(shock.mounts(), m0);
    // Settled: z1 = z, ż1 = ż (spring 2 relaxed, moving with the chassis).
    let mut s = [m0.x_chassis, m0.v_chassis];
    assert_eq!((shock.state()[0], shock.state()[1]), (s[0], s[1]));
    let mut err = [0.0f64; 7];
    let mut peak = [0.0f64; 7];
    for k in 0..400 {
        let c1 = if k >= 150 { 1700.0 } else { 800.0 };
        if k == 150 {
            shock.set_c1(c1).unwrap();
        }
        assert_eq!(shock.c1(), c1);
        let (a, b) = (mounts_at(k as f64 * h), mounts_at((k + 1) as f64 * h));
        shock.advance(h, b).unwrap();
        let n = 800;
        let hh = h / n as f64;
        let f = |s: &[f64; 2], tau: f64| {
            let z = a.x_chassis + (b.x_chassis - a.x_chassis) * tau / h;
            let yd = a.v_wheel + (b.v_wheel - a.v_wheel) * tau / h;
            [s[1], (-c1 * (s[1] - yd) + p.k2 * (z - s[0])) / p.m3]
        };
        for i in 0..n {
            let tau = i as f64 * hh;
            let k1 = f(&s, tau);
            let k2 = f(&add(&s, &k1, hh / 2.0), tau + hh / 2.0);
            let k3 = f(&add(&s, &k2, hh / 2.0), tau + hh / 2.0);
            let k4 = f(&add(&s, &k3, hh), tau + hh);
            for j in 0..2 {
                s[j] += hh / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        let o = shock.outputs();
        let got = [
            o.f_chassis,
            o.f_wheel,
            o.z1,
            o.z1_dot,
            o.damper_force,
            o.travel,
            shock.energy(),
        ];
        let want = shock_reference_outputs(&p, c1, &b, s);
        for i in 0..7 {
            err[i] = err[i].max((got[i] - want[i]).abs());
            peak[i] = peak[i].max(want[i].abs());
        }
        assert_eq!(shock.mounts(), b);
        let t = (k + 1) as f64 * h;
        assert!(
            (shock.time() - t).abs() <= 1e-12,
            "time {} at step {k}",
            shock.time()
        );
    }
    let names = [
        "f_chassis",
        "f_wheel",
        "z1",
        "z1_dot",
        "damper_force",
        "travel",
        "energy",
    ];
    let rel: Vec<f64> = err.iter().zip(&peak).map(|(e, p)| e / p).collect();
    eprintln!("shock element vs RK4: {rel:?}");
    for (n, r) in names.iter().zip(&rel) {
        assert!(*r <= 5.5e-14, "{n}: {r:e} of its peak");
    }
}

#[test]
fn shock_element_refuses_bad_values_and_changes_nothing() {
    let mut shock = ChangingStiffnessShock::new(SHOCK, 800.0).unwrap();
    shock.set_mounts(mounts_at(0.01)).unwrap();
    shock.settle();
    shock.advance(1e-3, mounts_at(0.011)).unwrap();
    let before = shock.snapshot();
    let good = mounts_at(0.012);
    let spoilt = |i: usize, v: f64| {
        let mut m = good;
        match i {
            0 => m.x_chassis = v,
            1 => m.v_chassis = v,
            2 => m.x_wheel = v,
            _ => m.v_wheel = v,
        }
        m
    };
    for i in 0..4 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(
                shock.set_mounts(spoilt(i, bad)).is_err(),
                "mount {i} = {bad}"
            );
            assert!(
                shock.advance(1e-3, spoilt(i, bad)).is_err(),
                "end {i} = {bad}"
            );
            let mut snap = before;
            snap.mounts = spoilt(i, bad);
            assert!(shock.restore(&snap).is_err(), "snapshot mount {i} = {bad}");
            let mut snap = before;
            snap.state[i % 2] = bad;
            assert!(shock.restore(&snap).is_err(), "snapshot state = {bad}");
            let mut snap = before;
            snap.time = bad;
            assert!(shock.restore(&snap).is_err(), "snapshot time = {bad}");
            assert_eq!(shock.snapshot(), before);
        }
    }
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(shock.advance(h, good).is_err(), "h = {h}");
    }
    for c1 in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(shock.set_c1(c1).is_err(), "c1 = {c1}");
        let mut snap = before;
        snap.c1 = c1;
        assert!(shock.restore(&snap).is_err(), "snapshot c1 = {c1}");
        assert!(ChangingStiffnessShock::new(SHOCK, c1).is_err());
    }
    assert_eq!(
        shock.snapshot(),
        before,
        "a refused call changed the element"
    );
    // Finite values outside their domains (the quarter car's: |x| ≤ 1e4 m, |v| ≤ 1e4 m/s,
    // 0 < h ≤ 10 s, 0 ≤ c1 ≤ 1e6 N·s/m): refused the same way, nothing changed.
    for i in 0..4 {
        for bad in [1e308, -1e308, 1.0001e4, -1.0001e4] {
            assert!(
                matches!(
                    shock.set_mounts(spoilt(i, bad)),
                    Err(SolverError::InvalidRoad(..))
                ),
                "mount {i} = {bad}"
            );
            assert!(
                shock.advance(1e-3, spoilt(i, bad)).is_err(),
                "end {i} = {bad}"
            );
        }
    }
    for h in [10.001, 1e300] {
        assert_eq!(shock.advance(h, good), Err(SolverError::InvalidStep(h)));
    }
    for c1 in [1.0001e6, 1e80] {
        assert_eq!(shock.set_c1(c1), Err(SolverError::InvalidDamper(c1)));
        assert!(ChangingStiffnessShock::new(SHOCK, c1).is_err());
    }
    assert_eq!(
        shock.snapshot(),
        before,
        "a refused call changed the element"
    );
    // In the domain, m3's state can still run away: with k2 = 0 nothing holds z1, and a
    // wheel mount reported at 1e4 m/s drags it along at that speed through c1 (z1 → 1e7 m,
    // the state bound, after ~1,000 s). Refused at the step's end time, nothing changed.
    let mut free = ChangingStiffnessShock::new(ShockParams { k2: 0.0, ..SHOCK }, 1e3).unwrap();
    let dragging = MountMotion {
        x_chassis: 0.0,
        v_chassis: 0.0,
        x_wheel: 0.0,
        v_wheel: 1e4,
    };
    free.set_mounts(dragging).unwrap();
    let (kept, err) = loop {
        let kept = free.snapshot();
        if let Err(e) = free.advance(10.0, dragging) {
            break (kept, e);
        }
        assert!(
            free.time() < 2e3,
            "z1 = {} never left the bound",
            free.state()[0]
        );
    };
    assert_eq!(err, SolverError::NonFinite(kept.time + 10.0));
    assert!(kept.time > 900.0, "left the bound at {} s", kept.time);
    assert_eq!(
        free.snapshot(),
        kept,
        "the refused step changed the element"
    );
    // The edges of the domains are accepted.
    let edge = MountMotion {
        x_chassis: 1e4,
        v_chassis: -1e4,
        x_wheel: -1e4,
        v_wheel: 1e4,
    };
    let mut at_edge = ChangingStiffnessShock::new(SHOCK, 1e6).unwrap();
    at_edge.set_mounts(edge).unwrap();
    at_edge.advance(10.0, edge).unwrap();
    assert!(at_edge.state().iter().all(|v| v.is_finite()));
    // Parameters.
    assert!(SHOCK.validate().is_ok());
    assert!(ShockParams::default().validate().is_ok());
    for bad in [
        ShockParams { m3: 0.0, ..SHOCK },
        ShockParams { m3: -1.0, ..SHOCK },
        ShockParams {
            m3: f64::NAN,
            ..SHOCK
        },
        ShockParams { k1: -1.0, ..SHOCK },
        ShockParams { k2: -1.0, ..SHOCK },
        ShockParams {
            k2: f64::INFINITY,
            ..SHOCK
        },
        ShockParams {
            preload: f64::NAN,
            ..SHOCK
        },
        ShockParams {
            preload: f64::INFINITY,
            ..SHOCK
        },
    ] {
        assert!(bad.validate().is_err(), "{bad:?} must be refused");
        assert!(
            matches!(
                ChangingStiffnessShock::new(bad, 800.0),
                Err(SolverError::Param(..))
            ),
            "the element refuses {bad:?}"
        );
    }
}

#[test]
fn shock_element_restores_and_resets() {
    let run = |shock: &mut ChangingStiffnessShock, from: usize| -> Vec<[f64; 6]> {
        (from..from + 50)
            .map(|k| {
                shock
                    .advance(1e-3, mounts_at((k + 1) as f64 * 1e-3))
                    .unwrap();
                let o = shock.outputs();
                [
                    o.f_chassis,
                    o.f_wheel,
                    o.z1,
                    o.z1_dot,
                    o.damper_force,
                    o.travel,
                ]
            })
            .collect()
    };
    let mut shock = ChangingStiffnessShock::new(SHOCK, 800.0).unwrap();
    shock.set_mounts(mounts_at(0.0)).unwrap();
    shock.settle();
    run(&mut shock, 0);
    let snap = shock.snapshot();
    let first = run(&mut shock, 50);
    shock.set_c1(330.0).unwrap();
    assert_eq!(shock.restore(&snap), Ok(()));
    assert_eq!(shock.snapshot(), snap);
    assert_eq!(run(&mut shock, 50), first, "resumed run differs");
    shock.reset();
    assert_eq!(shock.time(), 0.0);
    assert_eq!(shock.mounts(), MountMotion::default());
    assert_eq!((shock.state()[0], shock.state()[1]), (0.0, 0.0));
    assert_eq!(shock.c1(), 800.0, "reset keeps the damper");
    let fresh = ChangingStiffnessShock::new(SHOCK, 800.0).unwrap();
    assert_eq!(shock.snapshot(), fresh.snapshot());
}

#[test]
fn link_forces_are_the_equations() {
    // At an arbitrary local state [z, ż, z1, ż1, y, ẏ].
    let s = [0.013, -0.21, 0.007, 0.35, -0.004, 0.12];
    let [z, zd, z1, z1d, y, yd] = s;
    let c1 = 1234.5;
    let f = SHOCK.forms(c1);
    let tight = |a: f64, b: f64| (a - b).abs() <= 8.0 * f64::EPSILON * b.abs().max(1.0);
    assert!(tight(
        f.chassis_force(&s),
        -SHOCK.k1 * (z - y) - SHOCK.k2 * (z - z1)
    ));
    assert!(tight(f.m3_force(&s), SHOCK.k2 * (z - z1) - c1 * (z1d - yd)));
    assert!(tight(
        f.wheel_force(&s),
        SHOCK.k1 * (z - y) + c1 * (z1d - yd)
    ));
    let strut = PassiveStrut {
        k: 5190.0,
        c: 1697.0,
    }
    .forms();
    let fs = -5190.0 * (z - y) - 1697.0 * (zd - yd);
    assert!(tight(strut.chassis_force(&s), fs));
    assert!(tight(strut.wheel_force(&s), -fs));
    assert_eq!(strut.m3_force(&s), 0.0, "a strut has no m3");
}

#[test]
fn models_energy_tyre_spring_static_load_and_airborne_dynamics() {
    let tight = |a: f64, b: f64| (a - b).abs() <= 8.0 * f64::EPSILON * b.abs().max(1e-12);
    let g = 9.80665; // standard gravity
    assert_eq!(GRAVITY, g);
    // CS, every parameter away from Table 1.
    let p = ChangingStiffnessParams {
        m1: 260.0,
        m2: 15.0,
        m3: 2.5,
        k1: 7000.0,
        k2: 30000.0,
        k3: 300000.0,
        c1: 800.0,
        c2: 400.0,
    };
    let cs = ChangingStiffnessModel::new(p);
    assert_eq!(cs.name(), "cs");
    assert_eq!(cs.nominal_damper(), 800.0);
    assert!(tight(cs.static_tire_load(), (260.0 + 15.0 + 2.5) * g));
    let s = nalgebra::SVector::<f64, 6>::from([0.013, -0.21, 0.007, 0.35, -0.004, 0.12]);
    let x = 0.0025;
    let [z, zd, z1, z1d, y, yd] = [s[0], s[1], s[2], s[3], s[4], s[5]];
    let energy = 0.5 * (260.0 * zd * zd + 2.5 * z1d * z1d + 15.0 * yd * yd)
        + 0.5 * 7000.0 * (z - y).powi(2)
        + 0.5 * 30000.0 * (z - z1).powi(2)
        + 0.5 * 300000.0 * (y - x).powi(2);
    assert!(tight(cs.energy(&s, x), energy), "{}", cs.energy(&s, x));
    assert!(tight(cs.tire_spring_force(&s, x), 300000.0 * (y - x)));
    // Airborne: no tyre terms, and the input is a force on the wheel.
    let air = cs.airborne_model(800.0);
    let on_road = cs.linear_model(800.0);
    for i in 0..6 {
        for j in 0..6 {
            let mut want = on_road.a[(i, j)];
            if (i, j) == (Y_DOT_CS, Y_CS) {
                want += 300000.0 / 15.0;
            }
            if (i, j) == (Y_DOT_CS, Y_DOT_CS) {
                want += 400.0 / 15.0;
            }
            assert!(
                (air.a[(i, j)] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "airborne A[{i}][{j}] = {}, want {want}",
                air.a[(i, j)]
            );
        }
        let b = if i == Y_DOT_CS { 1.0 / 15.0 } else { 0.0 };
        assert!(tight(air.b[i], b), "airborne b[{i}] = {}", air.b[i]);
        assert_eq!(air.e[i], 0.0, "airborne e[{i}]");
    }
    // Passive, with tyre damping.
    let pp = PassiveParams {
        m1: 260.0,
        m4: 40.0,
        ks: 9000.0,
        c4: 1500.0,
        k5: 250000.0,
        c_tire: 150.0,
    };
    let pm = PassiveModel::new(pp);
    assert_eq!(pm.name(), "passive");
    assert_eq!(pm.nominal_damper(), 1500.0);
    assert!(tight(pm.static_tire_load(), (260.0 + 40.0) * g));
    let ride =
        (9000.0 * 250000.0 / (9000.0 + 250000.0) / 260.0f64).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        tight(pm.ride_frequency_hz(), ride),
        "{}",
        pm.ride_frequency_hz()
    );
    let sp = nalgebra::SVector::<f64, 4>::from([0.013, -0.21, -0.004, 0.12]);
    let [z, zd, y, yd] = [sp[0], sp[1], sp[2], sp[3]];
    let energy = 0.5 * (260.0 * zd * zd + 40.0 * yd * yd)
        + 0.5 * 9000.0 * (z - y).powi(2)
        + 0.5 * 250000.0 * (y - x).powi(2);
    assert!(tight(pm.energy(&sp, x), energy), "{}", pm.energy(&sp, x));
    assert!(tight(pm.tire_spring_force(&sp, x), 250000.0 * (y - x)));
    let air = pm.airborne_model(1500.0);
    let on_road = pm.linear_model(1500.0);
    for i in 0..4 {
        for j in 0..4 {
            let mut want = on_road.a[(i, j)];
            if (i, j) == (3, 2) {
                want += 250000.0 / 40.0;
            }
            if (i, j) == (3, 3) {
                want += 150.0 / 40.0;
            }
            assert!(
                (air.a[(i, j)] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "passive airborne A[{i}][{j}] = {}, want {want}",
                air.a[(i, j)]
            );
        }
        let b = if i == 3 { 1.0 / 40.0 } else { 0.0 };
        assert!(tight(air.b[i], b), "passive airborne b[{i}] = {}", air.b[i]);
        assert_eq!(air.e[i], 0.0);
    }
}

/// The CS state's wheel indices, typed (the order [z, ż, z1, ż1, y, ẏ] is the README's).
const Y_CS: usize = 4;
const Y_DOT_CS: usize = 5;
