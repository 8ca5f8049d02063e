//! How `simulate_with_contact` (`src/lift_off.rs`) cuts a run into pieces for the slack tyre,
//! written to kill the mutants of its piece loop that `tests/lift_off.rs` and
//! `tests/mutants_lift_off.rs` leave (docs/mutants-core.md, the `locate_switch` and
//! `simulate_with_contact` run): a step split by a road breakpoint is advanced piece by piece,
//! each over its own length; an unsplit step is the one cached exponential of exactly dt.
//!
//! The reference integrates the CS car's equations (1)–(3) with the tyre on the road,
//! m1·z̈ = −k1(z − y) − k2(z − z1), m3·z̈1 = k2(z − z1) − c1(ż1 − ẏ),
//! m2·ÿ = k1(z − y) − k3(y − x) − c2(ẏ − ẋ) + c1(ż1 − ẏ) (relative to the static equilibrium),
//! by RK4 at ≤ 1.25 µs, its sub-steps ending on every road node and every output time, so the
//! road is linear inside each.

use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::road::SampledRoad;
use suspension::{
    ChangingStiffnessModel, DamperControl, Outputs, QuarterCarModel, RunOptions, SolverKind,
    Trajectory,
};

// Table 1, typed again.
const M1: f64 = 200.0;
const M2: f64 = 12.0;
const M3: f64 = 1.0;
const K1: f64 = 5190.0;
const K2: f64 = 49050.0;
const K3: f64 = 365_600.0;
const C2: f64 = 100.0;
const C1: f64 = 2239.2128;

const DT: f64 = 1e-3;

/// [z, ż, z1, ż1, y, ẏ] relative to the static equilibrium.
type State = [f64; 6];

/// The bonded car's time derivative over the road at `x` rising at `xd`.
fn bonded_rate(s: &State, x: f64, xd: f64) -> State {
    let [z, zd, z1, z1d, y, yd] = *s;
    let travel = z - y;
    let damper = C1 * (z1d - yd);
    let tyre = K3 * (y - x) + C2 * (yd - xd);
    [
        zd,
        (-K1 * travel - K2 * (z - z1)) / M1,
        z1d,
        (K2 * (z - z1) - damper) / M3,
        yd,
        (K1 * travel + damper - tyre) / M2,
    ]
}

/// RK4 from `s` over `len`, the road going linearly from `xa` at rate `v`.
fn rk4_over(s: &mut State, len: f64, xa: f64, v: f64) {
    let n = (len / 1.25e-6).ceil().max(1.0) as usize;
    let h = len / n as f64;
    for i in 0..n {
        let t = i as f64 * h;
        let at = |s: &State, dt: f64| bonded_rate(s, xa + v * (t + dt), v);
        let step =
            |s: &State, k: &State, f: f64| -> State { std::array::from_fn(|j| s[j] + f * k[j]) };
        let k1 = at(s, 0.0);
        let k2 = at(&step(s, &k1, h / 2.0), h / 2.0);
        let k3 = at(&step(s, &k2, h / 2.0), h / 2.0);
        let k4 = at(&step(s, &k3, h), h);
        *s = std::array::from_fn(|j| s[j] + h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]));
    }
}

/// The reference's state at t = k·DT, k = 0..=n, over the piecewise linear road through
/// (`times`, `xs`) (flat at xs[0] = 0 before, held after), from rest.
fn reference(times: &[f64], xs: &[f64], n: usize) -> Vec<State> {
    let road = |t: f64| -> f64 {
        match times.iter().position(|u| *u > t) {
            Some(0) => xs[0],
            Some(i) => {
                xs[i - 1] + (xs[i] - xs[i - 1]) * (t - times[i - 1]) / (times[i] - times[i - 1])
            }
            None => xs[xs.len() - 1],
        }
    };
    // The output times (true) and the road nodes between them (a node within 1e-9 s of an
    // output time is taken at it).
    let on_grid = |t: f64| (t / DT - (t / DT).round()).abs() < 1e-6;
    let mut cuts: Vec<(f64, bool)> = (0..=n)
        .map(|k| (k as f64 * DT, true))
        .chain(times.iter().filter(|t| !on_grid(**t)).map(|t| (*t, false)))
        .filter(|(t, _)| *t <= n as f64 * DT)
        .collect();
    cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut s = [0.0; 6];
    let mut out = vec![s];
    for w in cuts.windows(2) {
        let ((a, _), (b, output)) = (w[0], w[1]);
        let (xa, xb) = (road(a), road(b));
        rk4_over(&mut s, b - a, xa, (xb - xa) / (b - a));
        if output {
            out.push(s);
        }
    }
    assert_eq!(out.len(), n + 1);
    out
}

fn state_of(o: &Outputs) -> State {
    [o.z, o.z_dot, o.z1, o.z1_dot, o.y, o.y_dot]
}

fn slack_run(road: &SampledRoad, t_end: f64) -> Trajectory {
    let model = ChangingStiffnessModel::default();
    let p = model.params;
    assert_eq!(
        (p.m1, p.m2, p.m3, p.k1, p.k2, p.k3, p.c1, p.c2),
        (M1, M2, M3, K1, K2, K3, C1, C2)
    );
    let opts = RunOptions {
        t_end,
        dt: DT,
        solver: SolverKind::Exact,
    };
    let run = simulate_with_contact(
        &model,
        road,
        &opts,
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap();
    // Neither road lifts the wheel: each piece is one bonded advance.
    assert!(run.airborne.iter().all(|a| !a));
    let w = model.static_tire_load();
    assert!(run.series("tire_force").iter().all(|f| *f < 0.9 * w));
    run
}

/// Road nodes every 2.3 ms from 50 ms (so most fall inside a 1 ms step and split it), zig-zag
/// ±1 mm, while the car is already moving from the earlier nodes.
#[test]
fn a_step_split_by_the_road_is_advanced_piece_by_piece() {
    let mut times = vec![0.0];
    let mut xs = vec![0.0];
    for j in 0..60 {
        times.push(0.05 + j as f64 * 2.3e-3);
        xs.push(if j % 2 == 0 { 0.001 } else { -0.001 } * (1.0 + 0.1 * (j % 3) as f64));
    }
    times.push(0.2);
    xs.push(0.0);
    let road = SampledRoad::new(times.clone(), xs.clone(), "zig-zag").unwrap();
    let n = 250;
    let run = slack_run(&road, n as f64 * DT);
    let want = reference(&times, &xs, n);
    let split = (0..n)
        .filter(|k| {
            times
                .iter()
                .any(|t| *t > *k as f64 * DT + 1e-9 && *t < (*k + 1) as f64 * DT - 1e-9)
        })
        .count();
    // 54: the nodes 0.05 + j·2.3 ms off the grid (j not a multiple of 10), one to a step.
    assert!(split > 50, "{split} split steps");
    let mut worst = 0.0f64;
    for j in 0..6 {
        let peak = want.iter().fold(0.0f64, |m, s| m.max(s[j].abs()));
        for (o, r) in run.outputs.iter().zip(&want) {
            worst = worst.max((state_of(o)[j] - r[j]).abs() / peak);
        }
    }
    // Each state component's error relative to its peak over the run: measured 2.44e-13 (the
    // reference's RK4 and rounding); bound ≈ 1.5×.
    assert!(worst < 3.7e-13, "{worst:e}");
}

/// The car is time-invariant and the slack tyre advances every unsplit step by the one cached
/// exponential of exactly dt, so the same road shifted by whole steps gives the same states, bit
/// for bit, shifted (the road is read at its nodes only, which hold the same bits). A step
/// advanced by t1 − t0 instead (k·dt rounded, a few ulps off dt) would not.
#[test]
fn an_unsplit_step_is_exactly_dt_wherever_it_falls() {
    let bump: Vec<f64> = (0..40)
        .map(|i| 0.002 * (std::f64::consts::PI * i as f64 / 39.0).sin().powi(2))
        .collect();
    let run = |shift: usize| {
        let n = shift + 200;
        let times: Vec<f64> = (0..=n).map(|k| k as f64 * DT).collect();
        let xs: Vec<f64> = (0..=n)
            .map(|k| {
                k.checked_sub(shift + 10)
                    .and_then(|i| bump.get(i))
                    .copied()
                    .unwrap_or(0.0)
            })
            .collect();
        let road = SampledRoad::new(times, xs, "bump").unwrap();
        slack_run(&road, n as f64 * DT)
    };
    let a = run(0);
    let moving = a.outputs.iter().filter(|o| o.y_dot.abs() > 1e-3).count();
    assert!(moving > 50, "{moving} samples moving");
    for shift in [37, 411, 1290] {
        let b = run(shift);
        for (k, o) in a.outputs.iter().enumerate() {
            let (sa, sb) = (state_of(o), state_of(&b.outputs[k + shift]));
            assert_eq!(
                sa.map(f64::to_bits),
                sb.map(f64::to_bits),
                "shift {shift}, sample {k}: {sa:?} vs {sb:?}"
            );
        }
    }
}
