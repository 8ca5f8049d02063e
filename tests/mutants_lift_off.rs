//! The slack tyre (`src/lift_off.rs`) against a reference typed here, written to kill the
//! mutants `cargo mutants --file src/lift_off.rs` leaves (docs/mutants-core.md).
//!
//! The reference integrates the CS car's equations (1)–(3) by RK4 at 1.25 µs, with the wheel's
//! equation switched between contact, m2·ÿ = k1(z − y) − k3(y − x) − c2(ẏ − ẋ) + c1(ż1 − ẏ),
//! and flight, m2·ÿ = k1(z − y) + c1(ż1 − ẏ) − W (W = (m1 + m2 + m3)·g, the static load the tyre
//! no longer carries). It lifts when the tyre force k3(y − x) + c2(ẏ − ẋ) would exceed W and
//! lands when k3(y − x), having risen above W, falls back to it, each instant found by bisection
//! on the RK4 step to 1e-15 s. A road jump Δx in contact changes ẏ by c2·Δx/m2 (the tyre
//! damping's impulse).
//!
//! At lift-off the tyre spring alone still carries W − c2(ẏ − ẋ) < W: the wheel is off by the
//! force criterion but not yet by the spring's. With Table 1's c2 = 100 N·s/m that lasts
//! c2/k3 ≈ 0.27 ms, long enough for the solver's end-of-step test to see it on some steps; the
//! flight test therefore uses c2 = 0.3 N·s/m (0.8 µs, under the reference's RK4 step), which
//! keeps the ẋ terms of the criterion without that ambiguity.

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::SVector;
use suspension::lift_off::{simulate_with_contact, SlackTire, TireContact};
use suspension::road::{Bump, Road, SampledRoad, Step};
use suspension::{
    simulate, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, Outputs, RunOptions,
    SolverKind, Trajectory,
};

// Table 1, typed again.
const M1: f64 = 200.0;
const M2: f64 = 12.0;
const M3: f64 = 1.0;
const K1: f64 = 5190.0;
const K2: f64 = 49050.0;
const K3: f64 = 365_600.0;
const C2: f64 = 100.0;
/// The flight test's tyre damping.
const C2_FLIGHT: f64 = 0.3;
const C1: f64 = 2239.2128;
const W: f64 = (M1 + M2 + M3) * 9.80665;

/// State [z, ż, z1, ż1, y, ẏ] relative to the static equilibrium.
type S = [f64; 6];

fn rhs(c2: f64, air: bool, s: &S, x: f64, xd: f64) -> S {
    let [z, zd, z1, z1d, y, yd] = *s;
    let zdd = (-K1 * (z - y) - K2 * (z - z1)) / M1;
    let z1dd = (-C1 * (z1d - yd) + K2 * (z - z1)) / M3;
    let tyre = if air {
        W
    } else {
        K3 * (y - x) + c2 * (yd - xd)
    };
    let ydd = (K1 * (z - y) - tyre + C1 * (z1d - yd)) / M2;
    [zd, zdd, z1d, z1dd, yd, ydd]
}

/// One RK4 step of length h from τ over the road x0 + v·τ.
fn rk4(c2: f64, air: bool, s: &S, tau: f64, h: f64, x0: f64, v: f64) -> S {
    let f = |s: &S, t: f64| rhs(c2, air, s, x0 + v * t, v);
    let add = |a: &S, b: &S, k: f64| -> S { std::array::from_fn(|i| a[i] + k * b[i]) };
    let k1 = f(s, tau);
    let k2 = f(&add(s, &k1, h / 2.0), tau + h / 2.0);
    let k3 = f(&add(s, &k2, h / 2.0), tau + h / 2.0);
    let k4 = f(&add(s, &k3, h), tau + h);
    std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// > 0 while the mode holds.
fn margin(c2: f64, air: bool, s: &S, x: f64, xd: f64) -> f64 {
    if air {
        K3 * (s[4] - x) - W
    } else {
        W - (K3 * (s[4] - x) + c2 * (s[5] - xd))
    }
}

fn outputs(c2: f64, air: bool, s: &S, x: f64, xd: f64) -> [f64; 12] {
    let [z, zd, z1, z1d, y, yd] = *s;
    [
        z,
        zd,
        (-K1 * (z - y) - K2 * (z - z1)) / M1,
        y,
        yd,
        z1,
        z1d,
        z - y,
        C1 * (z1d - yd),
        K1 * (z - y),
        K2 * (z - z1),
        if air {
            W
        } else {
            K3 * (y - x) + c2 * (yd - xd)
        },
    ]
}

/// The reference's mode: in the air, whether the spring has risen above W yet (landing is only
/// looked for after that).
struct Mode {
    air: bool,
    armed: bool,
}

/// Integrates over [0, len] of one road piece x0 + v·τ, switching modes where the margin
/// crosses zero.
fn piece(c2: f64, m: &mut Mode, s: &mut S, len: f64, x0: f64, v: f64, flips: &mut usize) {
    let n = (len / 1.25e-6).ceil().max(1.0) as usize;
    let h = len / n as f64;
    let mut tau = 0.0;
    for i in 1..=n {
        let end = i as f64 * h;
        loop {
            let next = rk4(c2, m.air, s, tau, end - tau, x0, v);
            let g = margin(c2, m.air, &next, x0 + v * end, v);
            if g >= 0.0 || (m.air && !m.armed) {
                m.armed |= g > 0.0;
                *s = next;
                tau = end;
                break;
            }
            let (mut lo, mut hi) = (0.0, end - tau);
            while hi - lo > 1e-15 {
                let mid = 0.5 * (lo + hi);
                let sm = rk4(c2, m.air, s, tau, mid, x0, v);
                if margin(c2, m.air, &sm, x0 + v * (tau + mid), v) >= 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            *s = rk4(c2, m.air, s, tau, hi, x0, v);
            tau += hi;
            m.air = !m.air;
            m.armed = false;
            *flips += 1;
        }
    }
}

/// Reference run over a road linear between the grid nodes k·dt except for jumps at `jumps`
/// (flat on both sides); outputs and flight flags at the nodes, and the number of switches.
fn reference(
    c2: f64,
    road: &dyn Road,
    dt: f64,
    n: usize,
    jumps: &[f64],
) -> (Vec<[f64; 12]>, Vec<bool>, usize) {
    let x0 = road.x_left(0.0);
    let mut s: S = [x0, 0.0, x0, 0.0, x0, 0.0];
    let mut m = Mode {
        air: false,
        armed: false,
    };
    let mut flips = 0;
    let mut out = vec![outputs(c2, false, &s, road.x(0.0), road.x_dot(0.0))];
    let mut flying = vec![false];
    for k in 0..n {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let mut a = t0;
        for tj in jumps
            .iter()
            .copied()
            .filter(|t| *t > t0 && *t < t1)
            .chain([t1])
        {
            let (xa, xb) = (road.x(a), road.x_left(tj));
            piece(
                c2,
                &mut m,
                &mut s,
                tj - a,
                xa,
                (xb - xa) / (tj - a),
                &mut flips,
            );
            if tj < t1 && !m.air {
                s[5] += c2 * (road.x(tj) - road.x_left(tj)) / M2;
            }
            a = tj;
        }
        out.push(outputs(c2, m.air, &s, road.x(t1), road.x_dot(t1)));
        flying.push(m.air);
    }
    (out, flying, flips)
}

fn fields(o: &Outputs) -> [f64; 12] {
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

/// Largest error of each output over the run, relative to the output's peak.
fn errors(traj: &Trajectory, reference: &[[f64; 12]]) -> [f64; 12] {
    assert_eq!(traj.outputs.len(), reference.len());
    std::array::from_fn(|j| {
        let peak = reference.iter().fold(0.0f64, |m, r| m.max(r[j].abs()));
        let worst = traj
            .outputs
            .iter()
            .zip(reference)
            .fold(0.0f64, |m, (o, r)| m.max((fields(o)[j] - r[j]).abs()));
        worst / peak
    })
}

fn opts(t_end: f64) -> RunOptions {
    RunOptions {
        t_end,
        dt: 1e-3,
        solver: SolverKind::Exact,
    }
}

fn slack(c2: f64, road: &dyn Road, t_end: f64) -> Trajectory {
    let model = ChangingStiffnessModel {
        params: ChangingStiffnessParams {
            c2,
            ..ChangingStiffnessParams::default()
        },
    };
    simulate_with_contact(
        &model.with_damper(C1),
        road,
        &opts(t_end),
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap()
}

#[test]
fn reference_parameters_are_table_1() {
    let p = ChangingStiffnessModel::default().params;
    assert_eq!(
        (p.m1, p.m2, p.m3, p.k1, p.k2, p.k3, p.c1, p.c2),
        (M1, M2, M3, K1, K2, K3, C1, C2)
    );
}

#[test]
fn a_sharp_bump_flies_and_lands_as_the_reference() {
    // A 6 cm raised-cosine bump of 20 ms from t = 0.1 s, sampled on the 1 ms grid (so the road
    // is linear over each step, as the solver takes it, and its slope is ẋ exactly).
    let times: Vec<f64> = (0..=600).map(|k| k as f64 * 1e-3).collect();
    let xs: Vec<f64> = times
        .iter()
        .map(|t| {
            let tau = (t - 0.1) / 0.02;
            if (0.0..=1.0).contains(&tau) {
                0.03 * (1.0 - (2.0 * std::f64::consts::PI * tau).cos())
            } else {
                0.0
            }
        })
        .collect();
    let road = SampledRoad::new(times, xs, "bump").unwrap();
    let traj = slack(C2_FLIGHT, &road, 0.6);
    let (r, flying, flips) = reference(C2_FLIGHT, &road, 1e-3, 600, &[]);
    // The wheel leaves the road and lands again (more than once), as in the reference.
    assert!(flips >= 2, "{flips} switches");
    let airborne = flying.iter().filter(|a| **a).count();
    assert!(airborne > 10, "{airborne} samples in the air");
    assert_eq!(traj.airborne, flying);
    let e = errors(&traj, &r);
    // Measured ≤ 3.6e-13 of each output's peak (the switching instants agree to the rounding).
    for (j, e) in e.iter().enumerate() {
        assert!(*e < 2e-12, "output {j}: {e:e}");
    }
    for (o, air) in traj.outputs.iter().zip(&traj.airborne) {
        if *air {
            assert_eq!(o.tire_force, W);
        }
    }
}

#[test]
fn a_jump_inside_a_step_acts_through_the_tyre_damping() {
    // An upward 2 mm step at 50.5 ms: the step [50, 51] ms is split there, the wheel stays on
    // the road (k3·2 mm = 731 N < W), ẏ jumps by c2·Δx/m2.
    let road = Step {
        amplitude: 0.002,
        time: 0.0505,
    };
    let traj = slack(C2, &road, 0.3);
    let (r, flying, flips) = reference(C2, &road, 1e-3, 300, &[0.0505]);
    assert_eq!(flips, 0);
    assert!(flying.iter().all(|a| !a));
    assert_eq!(traj.airborne, flying);
    let e = errors(&traj, &r);
    // Measured ≤ 1.7e-13 of each output's peak.
    for (j, e) in e.iter().enumerate() {
        assert!(*e < 2e-12, "output {j}: {e:e}");
    }
}

#[test]
fn starts_at_rest_over_the_roads_height() {
    // Over a flat road 2 cm up, every body rests 2 cm up for ever.
    let road = SampledRoad::new(vec![0.0, 1.0], vec![0.02, 0.02], "flat").unwrap();
    let traj = slack(C2, &road, 0.05);
    for o in &traj.outputs {
        for (v, want) in [(o.z, 0.02), (o.y, 0.02), (o.z1, 0.02)] {
            assert!((v - want).abs() < 1e-15, "{v}");
        }
        for v in [o.z_dot, o.y_dot, o.z1_dot, o.z_ddot, o.travel, o.tire_force] {
            assert!(v.abs() < 1e-9, "{v}");
        }
    }
    // From rest over the flat road at 0: the first sample is +0 everywhere (not −0).
    let road = SampledRoad::new(vec![0.0, 1.0], vec![0.0, 0.0], "zero").unwrap();
    let traj = slack(C2, &road, 0.01);
    for v in fields(&traj.outputs[0]) {
        assert_eq!(v.to_bits(), 0, "{v}");
    }
    assert_eq!(traj.time.len(), 11);
    assert_eq!(traj.time[10], 10.0 * 1e-3);
    assert!(traj.energy.iter().all(|e| e.abs() < 1e-12));
    assert_eq!(traj.damper, vec![C1; 11]);
    assert_eq!(traj.road, vec![0.0; 11]);
}

#[test]
fn a_bonded_tyre_is_the_plain_simulation() {
    let model = ChangingStiffnessModel::default();
    let road = Step {
        amplitude: 0.01,
        time: 0.0505,
    };
    let a = simulate_with_contact(
        &model.with_damper(C1),
        &road,
        &opts(0.2),
        DamperControl::Fixed,
        TireContact::Bonded,
    )
    .unwrap();
    let b = simulate(
        &model.with_damper(C1),
        &road,
        &opts(0.2),
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    assert_eq!(TireContact::default(), TireContact::Bonded);
    assert_eq!(a.time, b.time);
    assert_eq!(a.outputs, b.outputs);
    assert_eq!(a.energy, b.energy);
}

#[test]
fn chattering_switches_inside_a_step_end_and_never_pull() {
    // With Table 1's c2 the force criterion lifts the wheel up to 0.27 ms before the spring
    // lets go (see the top of this file): on a step whose lift-off falls that close to its end,
    // the solver switches back and forth and ends the step after a few switches (its guard)
    // instead of chattering for ever. Bumps started at 0.1 ms offsets put the lift-off at every
    // phase of the 1 ms step; every run ends, lands again and never pulls.
    let model = ChangingStiffnessModel::default();
    for k in 0..10 {
        let road = Bump {
            height: 0.06,
            length: 0.3,
            speed: 15.0,
            start: 0.1 + k as f64 * 1e-4,
        };
        let traj = simulate_with_contact(
            &model.with_damper(C1),
            &road,
            &opts(1.0),
            DamperControl::Fixed,
            TireContact::Slack,
        )
        .unwrap();
        assert!(traj.airborne.iter().any(|a| *a), "start {}", road.start);
        assert!(!traj.airborne.last().unwrap());
        for f in traj.series("tire_force") {
            assert!(f <= W * (1.0 + 1e-9), "tyre pulls: {f} > {W}");
        }
    }
}

/// The slack tyre's margin (`SlackTire::contact_margin`, the FMU's event indicator) against the
/// clipped Kelvin–Voigt contact typed again: with F = k3(y − x) + c2(ẏ − ẋ) the tyre force
/// (tension-positive, from the static load W), in contact W − F; in the air
/// max(k3(y − x) − W, F − W). The states put each branch of the max on top, both signs of each
/// margin, and a road moving both ways.
#[test]
fn the_contact_margin_is_the_clipped_kelvin_voigt_margin() {
    let st = SlackTire::new(ChangingStiffnessModel::default().with_damper(C1));
    assert_eq!(st.static_load(), W);
    let mut worst = 0.0f64;
    let mut tops = [0usize; 2];
    for (y, yd, x, xd) in [
        (0.004, 0.3, -0.001, 0.1),
        (0.004, -0.3, -0.001, 0.1),
        (-0.002, 0.5, 0.003, -0.2),
        (-0.002, -0.5, 0.003, -0.2),
        (0.0072, 0.01, 0.0015, 0.2),
        (0.0072, 0.4, 0.0015, 0.2),
        (0.001, 0.0, 0.0, 0.0),
    ] {
        let s = SVector::<f64, 6>::from([0.01, 0.2, -0.003, 0.5, y, yd]);
        let spring = K3 * (y - x);
        let force = spring + C2 * (yd - xd);
        let contact = W - force;
        let air = (spring - W).max(force - W);
        tops[usize::from(force > spring)] += 1;
        for (airborne, want) in [(false, contact), (true, air)] {
            let got = st.contact_margin(airborne, C1, &s, x, xd);
            worst = worst.max((got - want).abs() / W);
        }
    }
    // Both branches of the air margin are the larger in some case.
    assert!(tops[0] > 0 && tops[1] > 0, "{tops:?}");
    // Measured 0 (the same operations up to their order); bound 1e-14 of W, a few ulps.
    assert!(worst < 1e-14, "{worst:e}");
}

/// A flat road at 0 that counts the instants it is read at (`x_and_x_dot`, the slack tyre's one
/// read per instant): a switch search's sub-steps each read the road once.
struct Counted(AtomicUsize);

impl Road for Counted {
    fn x(&self, _t: f64) -> f64 {
        0.0
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.0
    }
    fn x_and_x_dot(&self, _t: f64) -> (f64, f64) {
        self.0.fetch_add(1, Ordering::Relaxed);
        (0.0, 0.0)
    }
    fn describe(&self) -> String {
        "flat, counted".into()
    }
}

/// One road piece [0, h] of a flat road at 0 from the physical state `s0` (airborne or not), by
/// `SlackTire::advance_piece` and by the reference (`piece`, the landing armed at once: the
/// wheel is placed on the road): the solver's state, mode and road reads, the reference's state,
/// mode and switches.
fn one_piece(c2: f64, air: bool, s0: S, h: f64) -> (S, bool, usize, S, bool, usize) {
    let model = ChangingStiffnessModel {
        params: ChangingStiffnessParams {
            c2,
            ..ChangingStiffnessParams::default()
        },
    };
    let mut st = SlackTire::new(model.with_damper(C1));
    let road = Counted(AtomicUsize::new(0));
    let (mut s, mut airborne) = (SVector::<f64, 6>::from(s0), air);
    st.advance_piece(&road, &mut airborne, C1, &mut s, 0.0, h, None)
        .unwrap();
    let mut m = Mode { air, armed: true };
    let (mut r, mut flips) = (s0, 0);
    piece(c2, &mut m, &mut r, h, 0.0, 0.0, &mut flips);
    (s.into(), airborne, road.0.into_inner(), r, m.air, flips)
}

/// A piece that starts with its mode's margin at or just below 0 switches at once only if the
/// margin is falling there (its rate, `SlackTire::margin_rate`, decides); otherwise the mode
/// holds until the margin, having risen, falls through 0 again. Each state below starts a
/// piece whose margin, followed in the starting mode, is ≥ 0 at mid-piece and < 0 at its end,
/// so a wrong decision finds that late crossing instead of the instant 0 (or the reverse),
/// which the reference (RK4 at 1.25 µs, each switch bisected to 1e-15 s) tells apart; and the
/// searches take fewer sub-steps than a bisection would (the road is read once per sub-step:
/// `Counted`). W/k3 is
/// the wheel's height above equilibrium at which the tyre carries nothing; the road is at 0.
/// (Table 1 but c2 = 0.3 N·s/m, as in the flight test above.)
#[test]
fn a_piece_starting_at_its_margins_zero_switches_at_once_only_if_it_falls() {
    let y0 = W / K3;
    let cases: [(&str, bool, S, f64, usize); 3] = [
        // In contact, the tyre just pulling and pulling harder (rising): off at once, lands,
        // lifts again.
        (
            "contact, falling",
            false,
            [0.0, 0.0, 0.0, 0.0, y0 + 1e-7, 1.0],
            0.04,
            62,
        ),
        // In contact, the tyre just pulling but letting go (margin rising): stays on the road
        // until the wheel-hop brings the pull back near the end.
        (
            "contact, rising",
            false,
            [0.0, 0.0, 0.0, 0.0, y0 + 1e-6, -1.0],
            0.03,
            29,
        ),
        // In the air, touching the road but moving away (the damper branch of the air margin
        // on top, rising): flies on and lands in the second half.
        (
            "air, rising",
            true,
            [y0, 0.1, y0, 0.1, y0 - 1e-7, 0.1],
            0.002,
            21,
        ),
    ];
    for (name, air, s0, h, max_reads) in cases {
        let (s, airborne, reads, r, r_air, flips) = one_piece(C2_FLIGHT, air, s0, h);
        // Each state component's error relative to its size (1 mm or 1 mm/s at least).
        let e = (0..6)
            .map(|i| (s[i] - r[i]).abs() / r[i].abs().max(1e-3))
            .fold(0.0, f64::max);
        println!(
            "{name}: {flips} switches, airborne {r_air}/{airborne}, {reads} reads, error {e:.1e}"
        );
        assert_eq!(airborne, r_air, "{name}");
        // Measured 8.1e-14, 2.1e-13, 8.2e-15 (contact falling, rising, air); bound 3.2e-13.
        assert!(e < 3.2e-13, "{name}: {e:e}");
        // The searches are superlinear: measured 41, 19 and 14 reads (the two ends, the
        // samples and every sub-step of the 3, 1, 1 searches; a bisection takes 41 sub-steps
        // a switch); bound ≈ 1.5× each.
        assert!(reads <= max_reads, "{name}: {reads} reads");
    }
}
