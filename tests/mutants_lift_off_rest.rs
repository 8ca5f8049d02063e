//! The slack tyre's small public items (`src/lift_off.rs`: `TireContact::code`/`from_code`,
//! `SlackTire::model`, `static_load`, `outputs`, `jump`, which the FMU calls one by one) and a
//! landing with Table 1's tyre damping, written to kill the mutants of them that
//! `tests/lift_off.rs`, `tests/mutants_lift_off.rs` and `tests/mutants_lift_off_switch.rs` leave
//! (docs/mutants-core.md, the `mut9e-work` section).
//!
//! The references are the CS car's equations (1)–(3) typed again (relative to the static
//! equilibrium): m1·z̈ = −k1(z − y) − k2(z − z1), m3·z̈1 = k2(z − z1) − c1(ż1 − ẏ),
//! m2·ÿ = k1(z − y) + c1(ż1 − ẏ) − F, with the tyre force F = k3(y − x) + c2(ẏ − ẋ) on the road
//! and F = W (the static load (m1 + m2 + m3)·g, no longer carried) in the air. The tyre is a
//! clipped Kelvin–Voigt contact: the wheel lifts where F rises through W and lands where
//! max(k3(y − x), F) falls back through W (the tyre compressed again and the whole force
//! pushing), which `tests/mutants_lift_off.rs`'s reference (landing on the spring alone, valid
//! there because it takes c2 = 0.3 N·s/m) does not check with c2 = 100 N·s/m.

use nalgebra::SVector;
use suspension::lift_off::{simulate_with_contact, SlackTire, TireContact};
use suspension::road::{Road, SampledRoad};
use suspension::{
    ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, Outputs, RunOptions, SolverKind,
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
const G: f64 = 9.80665;
const W: f64 = (M1 + M2 + M3) * G;

/// [z, ż, z1, ż1, y, ẏ] relative to the static equilibrium.
type S = [f64; 6];

/// The tyre force F = k3(y − x) + c2(ẏ − ẋ) (tension-positive, from the static load).
fn tyre(s: &S, x: f64, xd: f64) -> f64 {
    K3 * (s[4] - x) + C2 * (s[5] - xd)
}

/// The 12 outputs in `Outputs::values` order: z, ż, z̈, y, ẏ, z1, ż1, z − y, c1(ż1 − ẏ),
/// k1(z − y), k2(z − z1), and the tyre force (W in the air).
fn outputs(air: bool, s: &S, x: f64, xd: f64) -> [f64; 12] {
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
        if air { W } else { tyre(s, x, xd) },
    ]
}

fn stepper() -> SlackTire<ChangingStiffnessModel, 6> {
    SlackTire::new(ChangingStiffnessModel::default().with_damper(C1))
}

#[test]
fn the_contact_code_is_0_bonded_and_1_slack() {
    assert_eq!(TireContact::Bonded.code(), 0.0);
    assert_eq!(TireContact::Slack.code(), 1.0);
    assert_eq!(TireContact::from_code(0.0), Some(TireContact::Bonded));
    assert_eq!(TireContact::from_code(1.0), Some(TireContact::Slack));
    for v in [
        0.5,
        2.0,
        -1.0,
        1.0 + f64::EPSILON,
        1e-300,
        f64::NAN,
        f64::INFINITY,
    ] {
        assert_eq!(TireContact::from_code(v), None, "{v}");
    }
}

#[test]
fn the_stepper_keeps_its_model_and_static_load() {
    // Not Table 1 (so a default model is told apart): m1 = 250 kg, c2 = 0.3 N·s/m, c1 = 1500.
    let model = ChangingStiffnessModel {
        params: ChangingStiffnessParams {
            m1: 250.0,
            c2: 0.3,
            ..ChangingStiffnessParams::default()
        },
    }
    .with_damper(1500.0);
    let st = SlackTire::new(model);
    assert_eq!(st.model(), &model);
    let w = (250.0 + M2 + M3) * G;
    // The same sum (measured 0); bound 1e-15 of W, four ulps.
    assert!(
        (st.static_load() - w).abs() < 1e-15 * w,
        "{}",
        st.static_load()
    );
}

/// States with the wheel above and below the road, moving both ways, and a road moving both ways.
const STATES: [(S, f64, f64); 4] = [
    ([0.01, 0.2, -0.003, 0.5, 0.004, 0.3], -0.001, 0.1),
    ([-0.02, -0.1, 0.004, -0.7, -0.002, 0.5], 0.003, -0.2),
    ([0.005, 0.0, 0.001, 0.2, 0.0072, -0.4], 0.0015, 0.2),
    ([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0.0, 0.0),
];

#[test]
fn outputs_are_the_cars_but_the_airborne_tyre_carries_the_static_load() {
    let st = stepper();
    let mut worst = 0.0f64;
    for (s, x, xd) in STATES {
        let sv = SVector::<f64, 6>::from(s);
        for air in [false, true] {
            let got = st.outputs(air, C1, &sv, x, xd).values();
            let want = outputs(air, &s, x, xd);
            for (j, (g, w)) in got.iter().zip(want).enumerate() {
                // Relative to the output's size, 1 (m, m/s, N) at least.
                worst = worst.max((g - w).abs() / w.abs().max(1.0));
                assert!(g.is_finite(), "output {j}");
            }
            if air {
                assert_eq!(got[11], W);
            }
        }
    }
    // Measured 0 (the same operations); bound 1e-15, a few ulps of each output.
    assert!(worst < 1e-15, "{worst:e}");
    // The all-zero state has all-zero outputs on the road: not only the airborne W above.
    let o: Outputs = st.outputs(false, C1, &SVector::zeros(), 0.0, 0.0);
    assert_eq!(o, Outputs::default());
}

#[test]
fn a_road_jump_acts_through_the_tyre_damping_only_on_the_road() {
    let st = stepper();
    let mut worst = 0.0f64;
    for (s, x, _) in STATES {
        for dx in [0.002, -0.005] {
            // On the road: the tyre damping's impulse c2·Δx changes ẏ by c2·Δx/m2, nothing else.
            let mut sv = SVector::<f64, 6>::from(s);
            st.jump(false, C1, &mut sv, x, x + dx);
            let mut want = s;
            want[5] += C2 * dx / M2;
            for i in 0..6 {
                worst = worst.max((sv[i] - want[i]).abs());
            }
            // In the air: nothing at all.
            let mut sv = SVector::<f64, 6>::from(s);
            st.jump(true, C1, &mut sv, x, x + dx);
            assert_eq!(<[f64; 6]>::from(sv), s);
        }
    }
    // Measured 1.1e-16 m/s (one ulp of ẏ ≤ 0.8 m/s: the shift by c2·x/m2 and back); bound
    // 3.4e-16, three ulps, against jumps of ẏ of 1.7e-2 and 4.2e-2 m/s.
    assert!(worst < 3.4e-16, "{worst:e}");
}

// ---- A landing with c2 = 100 N·s/m against an RK4 reference of the clipped contact ----

fn rate(air: bool, s: &S, x: f64, xd: f64) -> S {
    let [z, zd, z1, z1d, y, yd] = *s;
    let f = if air { W } else { tyre(s, x, xd) };
    [
        zd,
        (-K1 * (z - y) - K2 * (z - z1)) / M1,
        z1d,
        (K2 * (z - z1) - C1 * (z1d - yd)) / M3,
        yd,
        (K1 * (z - y) + C1 * (z1d - yd) - f) / M2,
    ]
}

/// RK4 over h from τ, the road x0 + v·τ.
fn rk4(air: bool, s: &S, tau: f64, h: f64, x0: f64, v: f64) -> S {
    let f = |s: &S, t: f64| rate(air, s, x0 + v * t, v);
    let add = |a: &S, b: &S, k: f64| -> S { std::array::from_fn(|i| a[i] + k * b[i]) };
    let k1 = f(s, tau);
    let k2 = f(&add(s, &k1, h / 2.0), tau + h / 2.0);
    let k3 = f(&add(s, &k2, h / 2.0), tau + h / 2.0);
    let k4 = f(&add(s, &k3, h), tau + h);
    std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// ≥ 0 while the mode holds: W − F on the road, max(k3(y − x), F) − W in the air.
fn hold(air: bool, s: &S, x: f64, xd: f64) -> f64 {
    if air {
        (K3 * (s[4] - x)).max(tyre(s, x, xd)) - W
    } else {
        W - tyre(s, x, xd)
    }
}

/// One road piece x0 + v·τ, τ in [0, len], by RK4 at ≤ 1.25 µs, each switch bisected to
/// 1e-15 s; returns the switches.
fn piece(air: &mut bool, s: &mut S, len: f64, x0: f64, v: f64) -> usize {
    let n = (len / 1.25e-6).ceil() as usize;
    let h = len / n as f64;
    let (mut tau, mut flips) = (0.0, 0);
    for i in 1..=n {
        let end = i as f64 * h;
        loop {
            let next = rk4(*air, s, tau, end - tau, x0, v);
            if hold(*air, &next, x0 + v * end, v) >= 0.0 {
                *s = next;
                tau = end;
                break;
            }
            let (mut lo, mut hi) = (0.0, end - tau);
            while hi - lo > 1e-15 {
                let mid = 0.5 * (lo + hi);
                let sm = rk4(*air, s, tau, mid, x0, v);
                if hold(*air, &sm, x0 + v * (tau + mid), v) >= 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            *s = rk4(*air, s, tau, hi, x0, v);
            tau += hi;
            *air = !*air;
            flips += 1;
        }
    }
    flips
}

#[test]
fn a_landing_with_table_1s_tyre_damping_is_the_clipped_contacts() {
    // A 6 cm raised-cosine bump of 20 ms from t = 0.1 s sampled on the 1 ms grid (the road
    // linear over each step, as the solver takes it, its slope ẋ exactly).
    let (dt, n) = (1e-3, 600);
    let times: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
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
    let traj = simulate_with_contact(
        &ChangingStiffnessModel::default().with_damper(C1),
        &road,
        &RunOptions {
            t_end: n as f64 * dt,
            dt,
            solver: SolverKind::Exact,
        },
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap();

    let (mut s, mut air, mut flips) = ([0.0; 6], false, 0);
    let mut want = vec![outputs(false, &s, road.x(0.0), road.x_dot(0.0))];
    let mut flying = vec![false];
    for k in 0..n {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let (xa, xb) = (road.x(t0), road.x(t1));
        flips += piece(&mut air, &mut s, dt, xa, (xb - xa) / dt);
        want.push(outputs(air, &s, road.x(t1), road.x_dot(t1)));
        flying.push(air);
    }
    // The wheel flies and lands again, in the same samples as the reference (measured: 19
    // switches, 306 of the 601 samples in the air).
    let airborne = flying.iter().filter(|a| **a).count();
    assert!(flips >= 2, "{flips} switches");
    assert!(airborne > 10, "{airborne} samples in the air");
    assert_eq!(traj.airborne, flying);
    assert_eq!(traj.outputs.len(), want.len());
    for j in 0..12 {
        let peak = want.iter().fold(0.0f64, |m, r| m.max(r[j].abs()));
        let worst = traj
            .outputs
            .iter()
            .zip(&want)
            .fold(0.0f64, |m, (o, r)| m.max((o.values()[j] - r[j]).abs()));
        // Measured ≤ 1.14e-13 of the peak (ż1, ẏ, the tyre force; the switching instants agree
        // to the rounding); bound 1.7e-13.
        assert!(worst < 1.7e-13 * peak, "output {j}: {:e}", worst / peak);
    }
}
