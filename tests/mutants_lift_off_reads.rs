//! The slack tyre's road reads, its state derivative and its piece stepping
//! (`src/lift_off.rs`: `Reads`, `SlackTire::derivative`, `SlackTire::advance_piece`), written to
//! kill the mutants `cargo mutants --file src/lift_off.rs` leaves there (docs/mutants-core.md,
//! `mut9a-work`). The references are the CS car's equations (1)–(3) typed again, the road
//! contract (one read an instant, left limits only at breakpoints) and the grid's rule that an
//! unsplit step has exactly the grid's length.

use std::sync::Mutex;

use nalgebra::SVector;
use suspension::lift_off::{simulate_with_contact, SlackTire, TireContact};
use suspension::road::{Road, Step};
use suspension::{
    simulate, ChangingStiffnessModel, DamperControl, RunOptions, SolverKind, Trajectory,
};

// Table 1, typed again.
const M1: f64 = 200.0;
const M2: f64 = 12.0;
const M3: f64 = 1.0;
const K1: f64 = 5190.0;
const K2: f64 = 49050.0;
const K3: f64 = 365_600.0;
const C2: f64 = 100.0;
const W: f64 = (M1 + M2 + M3) * 9.80665;

/// ṡ of the state [z, ż, z1, ż1, y, ẏ] (from the static equilibrium) by Newton's law on each
/// mass, the damper at `c1`: the tyre pushes k3(y − x) + c2(ẏ − ẋ) from its static load on the
/// road; in the air it carries nothing, so the wheel loses the static load W it held.
fn newton(c1: f64, air: bool, s: &[f64; 6], x: f64, xd: f64) -> [f64; 6] {
    let [z, zd, z1, z1d, y, yd] = *s;
    let spring1 = K1 * (z - y);
    let spring2 = K2 * (z - z1);
    let damper = c1 * (z1d - yd);
    let tyre = if air {
        W
    } else {
        K3 * (y - x) + C2 * (yd - xd)
    };
    [
        zd,
        (-spring1 - spring2) / M1,
        z1d,
        (spring2 - damper) / M3,
        yd,
        (spring1 + damper - tyre) / M2,
    ]
}

/// `SlackTire::derivative` in both modes against Newton's law typed again, at states with every
/// component non-zero and both signs, two damper coefficients (the one the model was built with
/// and another: the argument, not the model's own, is used) and roads moving both ways.
#[test]
fn the_derivative_is_newtons_law_in_contact_and_in_the_air() {
    let st = SlackTire::new(ChangingStiffnessModel::default());
    let states = [
        [0.01, 0.2, -0.003, 0.5, 0.004, 0.3],
        [-0.02, -0.4, 0.006, -0.1, -0.002, 0.7],
        [0.003, -0.05, 0.012, 0.9, 0.0072, -0.25],
    ];
    let mut worst = 0.0f64;
    for c1 in [2239.2128, 850.0] {
        for s in states {
            for (x, xd) in [(0.0015, 0.2), (-0.003, -0.6)] {
                for air in [false, true] {
                    let got = st.derivative(air, c1, &SVector::from(s), x, xd);
                    let want = newton(c1, air, &s, x, xd);
                    for i in 0..6 {
                        // Relative to the component's size (at least 1 m/s or 1 m/s²).
                        let e = (got[i] - want[i]).abs() / want[i].abs().max(1.0);
                        worst = worst.max(e);
                    }
                }
            }
        }
    }
    // Measured 6.6e-16 (the same sums in another order); bound 1e-15 ≈ 1.5×, a few ulps of the
    // largest force over a mass (a wrong sign or a lost term is off by ≥ 1e-2).
    assert!(worst < 1e-15, "{worst:e}");
}

/// Which of a road's methods were called, and at which times.
#[derive(Default)]
struct Calls {
    x: usize,
    x_dot: usize,
    both: Vec<f64>,
    x_left: Vec<f64>,
    x_dot_left: Vec<f64>,
}

/// A road that records its reads.
struct Recorded<R> {
    road: R,
    calls: Mutex<Calls>,
}

impl<R: Road> Road for Recorded<R> {
    fn x(&self, t: f64) -> f64 {
        self.calls.lock().unwrap().x += 1;
        self.road.x(t)
    }
    fn x_left(&self, t: f64) -> f64 {
        self.calls.lock().unwrap().x_left.push(t);
        self.road.x_left(t)
    }
    fn x_dot(&self, t: f64) -> f64 {
        self.calls.lock().unwrap().x_dot += 1;
        self.road.x_dot(t)
    }
    fn x_dot_left(&self, t: f64) -> f64 {
        self.calls.lock().unwrap().x_dot_left.push(t);
        self.road.x_dot_left(t)
    }
    fn x_and_x_dot(&self, t: f64) -> (f64, f64) {
        self.calls.lock().unwrap().both.push(t);
        self.road.x_and_x_dot(t)
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.road.breakpoints(t0, t1)
    }
    fn describe(&self) -> String {
        format!("recorded {}", self.road.describe())
    }
}

/// Table 1's car over `road` for `t_end` at dt = 1 ms, slack tyre; the wheel must never lift.
fn slack_on_the_road(road: &dyn Road, t_end: f64) -> Trajectory {
    let traj = simulate_with_contact(
        &ChangingStiffnessModel::default(),
        road,
        &grid(t_end),
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap();
    assert!(traj.airborne.iter().all(|a| !a), "the wheel flew");
    traj
}

/// The exact solver at dt = 1 ms.
fn grid(t_end: f64) -> RunOptions {
    RunOptions {
        t_end,
        dt: 1e-3,
        solver: SolverKind::Exact,
    }
}

/// A slack run whose wheel never leaves the road (a 2 mm step at 0.25 s: the wheel's velocity
/// jumps by c2·Δx/m2 = 17 mm/s, the tyre load moves by a few per cent) reads the road once at
/// each grid node, through `x_and_x_dot` only, and its left limits only at the step, where
/// they differ from the road's values (and once at the run's start, x(0⁻), the equilibrium's
/// height): a left limit elsewhere is the value itself, read once with it (`Reads`).
#[test]
fn a_slack_run_reads_the_road_once_a_node_and_its_left_limits_only_at_the_jump() {
    let jump = 0.25;
    let road = Recorded {
        road: Step {
            amplitude: 0.002,
            time: jump,
        },
        calls: Mutex::new(Calls::default()),
    };
    slack_on_the_road(&road, 0.5);
    let calls = road.calls.into_inner().unwrap();
    assert_eq!((calls.x, calls.x_dot), (0, 0), "x or x_dot called alone");
    // One read at each of the 501 nodes k·dt, in order, none twice.
    assert_eq!(calls.both.len(), 501, "{} reads", calls.both.len());
    for (k, t) in calls.both.iter().enumerate() {
        assert!(
            (t - k as f64 * 1e-3).abs() < 1e-15,
            "read {k} at {t}, not at its node"
        );
    }
    assert!(calls.x_left.contains(&jump) && calls.x_dot_left.contains(&jump));
    // Besides the jump, x_left once: the run's own x(0⁻) for the equilibrium.
    let elsewhere: Vec<f64> = calls
        .x_left
        .iter()
        .copied()
        .filter(|t| *t != jump)
        .collect();
    assert_eq!(elsewhere, [0.0], "x_left away from the jump");
    for t in &calls.x_dot_left {
        assert!(*t == jump, "x_dot_left at {t}");
    }
}

/// A flat road at height 0.
struct Flat;

impl Road for Flat {
    fn x(&self, _t: f64) -> f64 {
        0.0
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.0
    }
    fn describe(&self) -> String {
        "flat".into()
    }
}

/// An unsplit step (`full` = Some(dt)) has exactly the grid's length dt wherever it lies on the
/// grid, not the rounded b − a of its ends: on a flat road the step [k·dt, (k + 1)·dt] from a
/// state is the step [0, dt] from it, bit for bit (the dynamics are time-invariant; one
/// discretisation serves the whole run). The k below are those where (k + 1)·dt − k·dt ≠ dt in
/// floating point, checked.
#[test]
fn an_unsplit_step_has_the_grids_length_wherever_it_lies() {
    let dt = 1e-3;
    let model = ChangingStiffnessModel::default();
    let s0 = SVector::<f64, 6>::from([0.01, 0.2, -0.003, 0.5, 0.001, 0.1]);
    let step = |a: f64, b: f64| {
        let mut st = SlackTire::new(model);
        let (mut s, mut airborne) = (s0, false);
        st.advance_piece(&Flat, &mut airborne, 2239.2128, &mut s, a, b, Some(dt))
            .unwrap();
        assert!(!airborne);
        s
    };
    let at_0 = step(0.0, dt);
    let mut tried = 0;
    for k in [3usize, 7, 123, 1234, 98_765] {
        let (a, b) = (k as f64 * dt, (k + 1) as f64 * dt);
        if b - a == dt {
            continue;
        }
        tried += 1;
        assert_eq!(step(a, b), at_0, "k = {k}");
    }
    assert!(tried >= 3, "only {tried} steps with b − a ≠ dt");
}

/// A road jump at t = 0 (the paper's step input, here 2 mm so that the wheel never lifts) acts
/// through the tyre damping at the run's first instant, as one anywhere else does: the slack
/// run is the bonded run (`simulate`, whose step response the README's tables pin), whether the
/// jump is at 0 or at 0.1 s. Without the impulse c2·Δx/m2 at 0 the wheel's velocity after the
/// first step is off by ≈ 0.08 m/s.
#[test]
fn a_jump_at_the_start_acts_through_the_tyre_damping_as_in_the_bonded_run() {
    let opts = grid(0.3);
    for time in [0.0, 0.1] {
        let road = Step {
            amplitude: 0.002,
            time,
        };
        let model = ChangingStiffnessModel::default();
        let bonded = simulate(&model, &road, &opts, DamperControl::Fixed, None).unwrap();
        let slack = slack_on_the_road(&road, opts.t_end);
        let mut worst = 0.0f64;
        for name in ["z", "y_dot", "tire_force"] {
            let (b, s) = (bonded.series(name), slack.series(name));
            let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            // Every sample, the one at the jump too: both runs report the state after it (the
            // slack run reported the wheel's velocity before the impulse there, beside the road
            // after it, until the jump moved ahead of the node's sample).
            let e = b
                .iter()
                .zip(&s)
                .fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
            worst = worst.max(e / peak);
        }
        println!("step at {time}: worst {worst:e}");
        // Measured 1.0e-15 for both (the two paths' rounding); bound 1.5e-15; a lost impulse
        // is off by > 1e-2 of the peak.
        assert!(worst < 1.5e-15, "step at {time}: {worst:e}");
    }
}

/// A road rising at `v` from `x0`.
struct Ramp {
    x0: f64,
    v: f64,
}

impl Road for Ramp {
    fn x(&self, t: f64) -> f64 {
        self.x0 + self.v * t
    }
    fn x_dot(&self, _t: f64) -> f64 {
        self.v
    }
    fn describe(&self) -> String {
        "ramp".into()
    }
}

/// A piece that starts with the tyre just pulling (margin −1 mN) but the road rising into the
/// wheel faster than the wheel rises (v = 0.5 > ẏ = 0.1 m/s) holds contact: the margin rises
/// at ≈ k3·(v − ẏ); only the slope tells that, without it the rate is ≈ −k3·ẏ and the wheel
/// would lift at once. With m3 pushing the wheel up (ż1 = 10 m/s) it lifts 1.07 ms in and flies
/// to the piece's end (2.5 ms). Reference: Newton's law (`newton`, c2 = 0.3 N·s/m as in
/// tests/mutants_lift_off.rs's flight test) by RK4 at 1 µs, the lift-off bisected to 1e-15 s
/// once the margin has risen, the air margin checked > 0 after it (no landing). The road starts
/// at −1 cm, so a slope computed from the sum of the ends is wrong too.
#[test]
fn a_piece_starting_at_zero_margin_on_a_rising_road_holds_until_the_later_crossing() {
    let c2 = 0.3;
    let (x0, v, u, h) = (-0.01, 0.5, 0.1, 2.5e-3);
    let y0 = x0 + (W + 1e-3 - c2 * (u - v)) / K3;
    let start = [y0, 0.0, y0, 10.0, y0, u];
    let model = ChangingStiffnessModel {
        params: suspension::ChangingStiffnessParams {
            c2,
            ..Default::default()
        },
    }
    .with_damper(2239.2128);
    let c1 = 2239.2128;
    let mut st = SlackTire::new(model);
    let (mut s, mut airborne) = (SVector::<f64, 6>::from(start), false);
    let road = Ramp { x0, v };
    st.advance_piece(&road, &mut airborne, c1, &mut s, 0.0, h, None)
        .unwrap();
    // The reference.
    let f = |air: bool, s: &[f64; 6], t: f64| {
        let mut d = newton(c1, air, s, x0 + v * t, v);
        if !air {
            // newton's tyre damping is Table 1's; this piece's is c2.
            d[5] += (C2 - c2) * (s[5] - v) / M2;
        }
        d
    };
    let rk4 = |air: bool, s: &[f64; 6], t: f64, dt: f64| {
        let add = |a: &[f64; 6], b: &[f64; 6], k: f64| -> [f64; 6] {
            std::array::from_fn(|i| a[i] + k * b[i])
        };
        let k1 = f(air, s, t);
        let k2 = f(air, &add(s, &k1, dt / 2.0), t + dt / 2.0);
        let k3 = f(air, &add(s, &k2, dt / 2.0), t + dt / 2.0);
        let k4 = f(air, &add(s, &k3, dt), t + dt);
        std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    let contact = |s: &[f64; 6], t: f64| W - (K3 * (s[4] - x0 - v * t) + c2 * (s[5] - v));
    let air = |s: &[f64; 6], t: f64| {
        let spring = K3 * (s[4] - x0 - v * t);
        (spring - W).max(spring + c2 * (s[5] - v) - W)
    };
    let n = 2500;
    let dt = h / n as f64;
    let (mut r, mut flying, mut armed, mut lift) = (start, false, false, f64::NAN);
    for i in 0..n {
        let t = i as f64 * dt;
        let next = rk4(flying, &r, t, dt);
        if !flying && armed && contact(&next, t + dt) < 0.0 {
            let (mut lo, mut hi) = (0.0, dt);
            while hi - lo > 1e-15 {
                let mid = 0.5 * (lo + hi);
                if contact(&rk4(false, &r, t, mid), t + mid) >= 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let at = rk4(false, &r, t, hi);
            r = rk4(true, &at, t + hi, dt - hi);
            (flying, lift) = (true, t + hi);
        } else {
            r = next;
        }
        armed |= contact(&r, t + dt) > 0.0;
        if flying {
            assert!(air(&r, t + dt) > 0.0, "the reference wheel lands at {t}");
        }
    }
    let e = (0..6)
        .map(|i| (s[i] - r[i]).abs() / r[i].abs().max(1e-3))
        .fold(0.0, f64::max);
    println!("lift-off at {lift:e} s, airborne {airborne}, error {e:e}");
    assert!(flying && airborne && lift > 0.2e-3 && lift < h, "{lift}");
    // Measured 9.0e-14; bound 1.4e-13 ≈ 1.5×; lifting at once flies the whole piece instead.
    assert!(e < 1.4e-13, "{e:e}");
}
