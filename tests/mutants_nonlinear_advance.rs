#![cfg(feature = "nonlinear")]
//! Mutation-testing kills for `src/nonlinear.rs` (see `docs/mutants-core.md`):
//! `NonlinearCar::advance` (the FMUs' one-piece entry: its span checks and its time resolution),
//! c1's one home in the nonlinear car (`with_damper`, `table`, `law`, `damper_force`,
//! `damper_slope` without a table), the shifted-state helpers, and the loop after
//! `simulate`'s pieces. The references are typed here: the paper's (1)–(3) with the linear
//! damper c1·(ż1 − ẏ) integrated by classic RK4, the shift e = (0, 0, 0, 0, 0, c2/m2) that
//! takes the road velocity out of ẏ's row, and the documented rules' numbers.

use suspension::damper::{DamperLaw, DamperTable};
use suspension::nonlinear::{NonlinearCar, NonlinearError, State, StiffSettings};
use suspension::road::{Road, Step};
use suspension::{ChangingStiffnessParams, ParamError, RunOptions, SolverError};

/// Table 1's car (m3 = 1 kg, c2 = 100 N·s/m) with c1 = 1500 N·s/m set through `with_damper`.
const C1: f64 = 1500.0;

/// A flat road at height 0 (a step of 0 m): the shifted state is the physical one and the
/// equations are autonomous, so a piece at any time is the same motion.
const FLAT: Step = Step {
    amplitude: 0.0,
    time: 0.0,
};

/// A road recorded until `.0` s (a sine of 1 cm), NaN after it: a run asked for a sample past
/// its end fails at once, so a run loop that would not stop fails fast instead of growing
/// its trajectory until memory runs out.
struct Ends(f64);

impl Road for Ends {
    fn x(&self, t: f64) -> f64 {
        if t <= self.0 {
            0.01 * (20.0 * t).sin()
        } else {
            f64::NAN
        }
    }
    fn x_dot(&self, t: f64) -> f64 {
        if t <= self.0 {
            0.2 * (20.0 * t).cos()
        } else {
            f64::NAN
        }
    }
    fn describe(&self) -> String {
        format!("a sine recorded until {} s", self.0)
    }
}

/// The paper's (1)–(3) with the linear damper c1·(ż1 − ẏ), no stops, road (x, ẋ); typed again.
fn rhs(p: &ChangingStiffnessParams, s: &State, x: f64, xd: f64) -> State {
    let [z, zd, z1, z1d, y, yd] = *s;
    let f = p.c1 * (z1d - yd);
    let zdd = (-p.k1 * (z - y) - p.k2 * (z - z1)) / p.m1;
    let z1dd = (p.k2 * (z - z1) - f) / p.m3;
    let ydd = (p.k1 * (z - y) + f - p.k3 * (y - x) - p.c2 * (yd - xd)) / p.m2;
    [zd, zdd, z1d, z1dd, yd, ydd]
}

/// Classic RK4 of `rhs` on the flat road over `span` in `n` steps.
fn rk4(p: &ChangingStiffnessParams, s0: &State, span: f64, n: usize) -> State {
    let h = span / n as f64;
    let add = |a: &State, k: &State, c: f64| -> State { std::array::from_fn(|i| a[i] + c * k[i]) };
    let mut s = *s0;
    for _ in 0..n {
        let k1 = rhs(p, &s, 0.0, 0.0);
        let k2 = rhs(p, &add(&s, &k1, h / 2.0), 0.0, 0.0);
        let k3 = rhs(p, &add(&s, &k2, h / 2.0), 0.0, 0.0);
        let k4 = rhs(p, &add(&s, &k3, h), 0.0, 0.0);
        s = std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    s
}

/// A moving state: every position and velocity non-zero, the damper at ż1 − ẏ = −0.8 m/s.
const S0: State = [0.01, 0.2, 0.004, -0.3, 0.002, 0.5];

fn params() -> ChangingStiffnessParams {
    ChangingStiffnessParams {
        c1: C1,
        ..ChangingStiffnessParams::default()
    }
}

fn linear_car() -> NonlinearCar {
    NonlinearCar::new(&ChangingStiffnessParams::default(), None, None)
        .unwrap()
        .with_damper(C1)
        .unwrap()
}

/// Per component, the largest |position| (z, z1, y) or |velocity| of the two states.
fn scale(a: &State, b: &State) -> State {
    let largest = |first: usize| {
        [first, first + 2, first + 4]
            .iter()
            .map(|&i| a[i].abs().max(b[i].abs()))
            .fold(0.0, f64::max)
    };
    let (pos, vel) = (largest(0), largest(1));
    std::array::from_fn(|i| if i % 2 == 0 { pos } else { vel })
}

/// One piece from the moving state S0 on the flat road, at several times and spans (among
/// them a negative start and spans at t = 10⁶ s), against RK4 of the equations typed above
/// (RK4's own error, measured against twice the steps: ≤ 4e-14). Errors are relative to the
/// larger |position| (z, z1, y) or |velocity| of start and end. The stiff solver's error at
/// rtol 1e-9, atol 1e-12, measured: 7.53e-8 at worst up to t = 20.5 s (ż1 over 0.1 s; 6.5e-11
/// for 1 µs), bound 1.2e-7; 5.92e-7 at worst at t = 10⁶ s, where times are resolved to
/// 1.16e-10 s and the solver's step ends are rounded to that, bound 9e-7. A piece that did no
/// work would be off by the motion itself, which the test checks is ≥ 1e-4 of that scale in
/// some component (measured ≥ 3.0e-3: the 1 µs span).
#[test]
fn one_piece_is_the_linear_equations_integrated() {
    let car = linear_car();
    let p = params();
    let settings = StiffSettings::default();
    for (ta, tb, n) in [
        (0.0, 0.1, 20_000),
        (0.0, 1e-6, 100),
        (-3.0, -2.9, 20_000),
        (20.0, 20.5, 100_000),
        (1e6, 1e6 + 1e-3, 1000),
        (1e6, 1e6 + 4e-6, 100),
    ] {
        let (q, steps) = car.advance(&S0, &FLAT, ta, tb, &settings).unwrap();
        let want = rk4(&p, &S0, tb - ta, n);
        let sc = scale(&S0, &want);
        let err = (0..6)
            .map(|i| (q[i] - want[i]).abs() / sc[i])
            .fold(0.0, f64::max);
        let moved = (0..6)
            .map(|i| (want[i] - S0[i]).abs() / sc[i])
            .fold(0.0, f64::max);
        let bound = if ta < 1e6 { 1.2e-7 } else { 9e-7 };
        assert!(err <= bound, "[{ta}, {tb}]: {q:?} vs {want:?} ({err:e})");
        assert!(
            moved >= 1e-4,
            "[{ta}, {tb}]: the motion {moved:e} proves nothing"
        );
        assert!(steps >= 1, "[{ta}, {tb}]: {steps} steps");
    }
}

/// A span shorter than the time resolution the run loop gives times, 1e-9·(tb − ta) +
/// 1e4·ε·max(|ta|, |tb|) (2.2204e-6 s at t = 10⁶ s, typed here), is one time: the state comes
/// back bit for bit with no step taken. Just above it the piece does work (4 µs: the previous
/// test compares it with RK4).
#[test]
fn a_span_within_the_time_resolution_is_no_work() {
    let car = linear_car();
    let settings = StiffSettings::default();
    let ta = 1e6;
    for span in [1e-6, 2e-6] {
        let tb = ta + span;
        let resolution = 1e-9 * (tb - ta) + 1e4 * f64::EPSILON * tb;
        assert!(tb - ta < resolution, "{span}: {resolution:e}");
        let (q, steps) = car.advance(&S0, &FLAT, ta, tb, &settings).unwrap();
        assert_eq!((q, steps), (S0, 0), "{span}");
    }
    let tb = ta + 4e-6;
    assert!(tb - ta > 1e-9 * (tb - ta) + 1e4 * f64::EPSILON * tb);
    let (q, steps) = car.advance(&S0, &FLAT, ta, tb, &settings).unwrap();
    assert!(steps >= 1 && q != S0, "{steps} steps");
}

/// Spans not in (0, 10 s] are `InvalidStep(tb − ta)` with the span itself (exact differences
/// of the numbers below), wherever the times are; 10 s exactly is a step. The step limit is
/// small so that a span let through by mistake ends fast.
#[test]
fn a_span_beyond_ten_seconds_is_refused_with_its_length() {
    let car = linear_car();
    let settings = StiffSettings {
        max_steps: 2000,
        ..StiffSettings::default()
    };
    for (ta, tb, span) in [
        (5.0, 16.0, 11.0),
        (-30.0, -15.0, 15.0),
        (1.0, 0.5, -0.5),
        (0.0, 10.5, 10.5),
        (2.0, 2.0, 0.0),
    ] {
        match car.advance(&S0, &FLAT, ta, tb, &settings) {
            Err(NonlinearError::Solver(SolverError::InvalidStep(got))) => {
                assert_eq!(got, span, "[{ta}, {tb}]")
            }
            other => panic!("[{ta}, {tb}]: {other:?}"),
        }
    }
    // From rest on the flat road the solver's steps grow at once: a 10 s span is a few steps.
    let (q, _) = car.advance(&[0.0; 6], &FLAT, 3.0, 13.0, &settings).unwrap();
    assert_eq!(q, [0.0; 6]);
}

/// c1's one home: without a table the damper is `params().c1`, as `with_damper` sets it
/// (f = c1·v and df/dv = c1 exactly; the law a file would state is linear with that c1); a
/// refused c1 is named and builds nothing; under a table c1 does not act and the table stays.
#[test]
fn without_a_table_the_damper_is_the_parameters_c1() {
    let base = NonlinearCar::new(&ChangingStiffnessParams::default(), None, None).unwrap();
    let c1_default = ChangingStiffnessParams::default().c1;
    let car = base.with_damper(C1).unwrap();
    assert_eq!(car.params(), &params());
    assert_eq!(car.table(), None);
    assert_eq!(car.law(), DamperLaw::linear(C1));
    assert_eq!(base.law(), DamperLaw::linear(c1_default));
    for v in [-1.3, -0.2, 0.0, 0.37, 2.5] {
        assert_eq!(car.damper_force(v), C1 * v, "{v}");
        assert_eq!(car.damper_slope(v), C1, "{v}");
        assert_eq!(base.damper_force(v), c1_default * v, "{v}");
    }
    for bad in [f64::NAN, -1.0, 2e6, f64::INFINITY] {
        match base.with_damper(bad) {
            Err(ParamError::Invalid { field, .. }) => assert_eq!(field, "changing_stiffness.c1"),
            other => panic!("{bad}: {other:?}"),
        }
    }
    assert_eq!(base.law(), DamperLaw::linear(c1_default));

    // Under a table: f and df/dv are the table's (−700 N at −0.3 m/s, 300 N at 0.3 m/s).
    let t = DamperTable {
        velocity: vec![-0.3, 0.0, 0.3],
        force: vec![-700.0, 0.0, 300.0],
    };
    let tabled = NonlinearCar::new(&ChangingStiffnessParams::default(), Some(&t), None)
        .unwrap()
        .with_damper(C1)
        .unwrap();
    assert_eq!(tabled.params().c1, C1);
    assert_eq!(tabled.table(), Some(&t));
    assert_eq!(tabled.law(), DamperLaw::Table(t.clone()));
    for (v, f, slope) in [(-0.15, -350.0, 700.0 / 0.3), (0.15, 150.0, 1000.0)] {
        let rel = (tabled.damper_force(v) - f).abs() / f.abs();
        assert!(rel <= 1e-15, "{v}: {}", tabled.damper_force(v));
        let rel = (tabled.damper_slope(v) - slope).abs() / slope;
        assert!(rel <= 1e-15, "{v}: {}", tabled.damper_slope(v));
    }
}

/// The linear damper acts in the equations with `with_damper`'s c1: ṡ, the Jacobian (the
/// equations are linear, so J·v is ṡ of v on a road at 0), the damper force output and the
/// recorded df/dv, against the equations typed above (≤ 1e-13 of the largest term c1·|v|/m3,
/// rounding; measured ≤ 2e-16).
#[test]
fn the_linear_damper_acts_with_its_c1() {
    let car = linear_car();
    let p = params();
    let big = C1 * 1.0 / p.m3 + p.k3 * 0.01 / p.m2;
    for (s, x, xd) in [
        (S0, 0.0, 0.0),
        ([-0.02, 0.1, -0.01, 0.9, 0.003, -0.4], 0.006, -0.3),
    ] {
        let got = car.derivative(&s, x, xd);
        let want = rhs(&p, &s, x, xd);
        let jv = car.jacobian_times(&S0, &s);
        let jwant = rhs(&p, &s, 0.0, 0.0);
        for i in 0..6 {
            assert!((got[i] - want[i]).abs() <= 1e-13 * big, "ṡ[{i}] {got:?}");
            assert!((jv[i] - jwant[i]).abs() <= 1e-13 * big, "J·v[{i}] {jv:?}");
        }
        let o = car.outputs(&s, x, xd);
        assert!((o.damper_force - C1 * (s[3] - s[5])).abs() <= 1e-13 * C1);
    }
    let opts = RunOptions {
        t_end: 0.01,
        dt: 1e-3,
        ..RunOptions::default()
    };
    let (traj, _) = car
        .simulate(&Ends(0.01 + 5e-4), &opts, &StiffSettings::default())
        .unwrap();
    assert_eq!(traj.damper.len(), 11);
    assert!(traj.damper.iter().all(|&d| d == C1), "{:?}", traj.damper);
}

/// The shifted state q = s − e·x, e = (0, 0, 0, 0, 0, c2/m2), and back; q̇ is ṡ of s = q + e·x
/// less e·ẋ, i.e. the equations with the road velocity left out (≤ 1e-13 of the largest term,
/// rounding).
#[test]
fn the_shifted_state_takes_the_road_velocity_out() {
    let car = linear_car();
    let p = params();
    let e5 = p.c2 / p.m2;
    let big = C1 * 1.0 / p.m3 + p.k3 * 0.01 / p.m2;
    let s = [-0.02, 0.1, -0.01, 0.9, 0.003, -0.4];
    for x in [0.0, 0.012, -0.03] {
        let q = car.shifted_state(&s, x);
        let mut want = s;
        want[5] -= e5 * x;
        for i in 0..6 {
            assert!((q[i] - want[i]).abs() <= 1e-15, "q[{i}] at {x}: {q:?}");
        }
        let back = car.physical_state(&q, x);
        for i in 0..6 {
            assert!((back[i] - s[i]).abs() <= 1e-15, "s[{i}] at {x}: {back:?}");
        }
        let qd = car.shifted_q_dot(&q, x);
        let xd = 0.7;
        let mut want = rhs(&p, &back, x, xd);
        want[5] -= e5 * xd;
        for i in 0..6 {
            assert!(
                (qd[i] - want[i]).abs() <= 1e-13 * big,
                "q̇[{i}] at {x}: {qd:?}"
            );
        }
    }
}

/// A road given only up to the run's end (a measured record that stops there: NaN after it)
/// is never asked beyond it, and the run has exactly round(t_end/dt) + 1 samples at k·dt.
#[test]
fn a_run_asks_the_road_for_nothing_past_its_end() {
    let car = linear_car();
    for (t_end, dt, n) in [(0.05, 1e-3, 50), (0.3, 0.1, 3)] {
        let opts = RunOptions {
            t_end,
            dt,
            ..RunOptions::default()
        };
        // Half a step of slack: the last output time n·dt may round a little past t_end.
        let (traj, _) = car
            .simulate(&Ends(t_end + dt / 2.0), &opts, &StiffSettings::default())
            .unwrap();
        assert_eq!(traj.time.len(), n + 1, "{t_end}");
        assert_eq!(traj.outputs.len(), n + 1);
        for (k, t) in traj.time.iter().enumerate() {
            assert!((t - k as f64 * dt).abs() <= 1e-15, "{k}: {t}");
        }
    }
}
