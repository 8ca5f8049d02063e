#![cfg(feature = "nonlinear")]
//! Mutation-testing kills for `src/nonlinear.rs` (see `docs/mutants-rest.md`): the car's
//! public evaluations (ṡ, its Jacobian, outputs, energy, static equilibrium, accessors) against the paper's
//! (1)–(3) with a damper table and travel stops typed again here, at states where every term
//! acts (non-default parameters, so m3 ≠ 1 and no two coefficients coincide).

use suspension::damper::{DamperTable, TravelStops};
use suspension::nonlinear::{NonlinearCar, State, StiffSettings};
use suspension::{ChangingStiffnessModel, ChangingStiffnessParams, QuarterCarModel};

const VT: [f64; 5] = [-1.5, -0.3, 0.0, 0.3, 1.5];
const FT: [f64; 5] = [-1900.0, -700.0, 0.0, 300.0, 1100.0];

const STOPS: TravelStops = TravelStops {
    compression: 0.03,
    rebound: 0.025,
    stiffness: 2.0e5,
};

fn table(offset: f64) -> DamperTable {
    DamperTable {
        velocity: VT.to_vec(),
        force: FT.iter().map(|f| f + offset).collect(),
    }
}

fn params() -> ChangingStiffnessParams {
    ChangingStiffnessParams {
        m1: 310.0,
        m2: 41.0,
        m3: 2.5,
        k1: 6100.0,
        k2: 16_500.0,
        k3: 250_000.0,
        c2: 420.0,
        ..ChangingStiffnessParams::default()
    }
}

/// Piecewise-linear through (VT, FT + offset), extrapolated linearly, written out again.
fn table_force(v: f64, offset: f64) -> f64 {
    let mut i = 0;
    while i + 2 < VT.len() && v >= VT[i + 1] {
        i += 1;
    }
    offset + FT[i] + (FT[i + 1] - FT[i]) / (VT[i + 1] - VT[i]) * (v - VT[i])
}

/// Stop force (tension positive) on travel d = z − y.
fn stop_force(d: f64) -> f64 {
    if d < -STOPS.compression {
        STOPS.stiffness * (d + STOPS.compression)
    } else if d > STOPS.rebound {
        STOPS.stiffness * (d - STOPS.rebound)
    } else {
        0.0
    }
}

/// The paper's (1)–(3), f(ż1 − ẏ) for c1(ż1 − ẏ), the stop force g(z − y); s = [z, ż, z1, ż1, y, ẏ].
fn rhs(p: &ChangingStiffnessParams, stops: bool, off: f64, s: &State, x: f64, xd: f64) -> State {
    let [z, zd, z1, z1d, y, yd] = *s;
    let f = table_force(z1d - yd, off);
    let g = if stops { stop_force(z - y) } else { 0.0 };
    let zdd = (-p.k1 * (z - y) - p.k2 * (z - z1) - g) / p.m1;
    let z1dd = (-f + p.k2 * (z - z1)) / p.m3;
    let ydd = (p.k1 * (z - y) - p.k3 * (y - x) - p.c2 * (yd - xd) + f + g) / p.m2;
    [zd, zdd, z1d, z1dd, yd, ydd]
}

/// States with the damper on every table segment (and beyond the ends) and the travel inside
/// the clearances, beyond the compression stop and beyond the rebound stop.
fn states() -> Vec<State> {
    vec![
        [0.012, 0.4, 0.007, 0.9, 0.004, -0.2],
        [-0.05, -0.3, -0.02, -1.1, 0.001, 0.6],
        [0.06, 0.1, 0.03, 0.05, 0.02, 0.3],
        [0.031, 1.2, 0.02, 2.2, -0.004, 0.1],
        [-0.02, 0.0, -0.01, -0.25, 0.015, 0.2],
    ]
}

fn close(got: f64, want: f64, scale: f64, tol: f64, what: &str) {
    let err = (got - want).abs() / scale;
    assert!(err <= tol, "{what}: {got} vs {want} ({err:e} of {scale:e})");
}

#[test]
fn accessors_return_what_the_car_was_built_from() {
    let p = params();
    let law = table(0.0);
    let car = NonlinearCar::new(&p, Some(&law), Some(&STOPS)).unwrap();
    assert_eq!(car.params(), &p);
    assert_eq!(car.table(), Some(&law));
    assert_eq!(car.stops(), Some(&STOPS));
    assert_eq!(
        NonlinearCar::new(&p, Some(&law), None).unwrap().stops(),
        None
    );
}

/// ṡ, the damper velocity, the travel and the stop force against the equations typed again
/// (≤ 1e-13 of each row's largest term; rounding, measured ≤ 3e-16).
#[test]
fn derivative_is_the_paper_equations_with_table_and_stops() {
    let p = params();
    for (stops, off) in [(true, 0.0), (false, 0.0), (true, 150.0)] {
        let law = table(off);
        let car = NonlinearCar::new(&p, Some(&law), stops.then_some(&STOPS)).unwrap();
        for s in states() {
            let (x, xd) = (0.011, -0.7);
            let got = car.derivative(&s, x, xd);
            let want = rhs(&p, stops, off, &s, x, xd);
            // The largest term of the acceleration rows: the tyre spring k3·|y − x| and the
            // stop force, over m2.
            let scale = (p.k3 * 0.05 + STOPS.stiffness * 0.05) / p.m3;
            for i in 0..6 {
                close(got[i], want[i], scale, 1e-13, &format!("ṡ[{i}] at {s:?}"));
            }
            assert_eq!(car.damper_velocity(&s), s[3] - s[5]);
            assert_eq!(car.travel(&s), s[0] - s[4]);
            let g = if stops { stop_force(s[0] - s[4]) } else { 0.0 };
            close(car.stop_force(&s), g, 1e4, 1e-13, "stop force");
        }
    }
}

/// The outputs: positions and velocities as they are, ż̈ from (1), the damper force from the
/// table, travel z − y; for the linear law without stops, the linear model's outputs
/// (springs, tyre) to rounding (≤ 1e-13 of the force scale, measured ≤ 1e-16).
#[test]
fn outputs_are_the_equations() {
    let p = params();
    let car = NonlinearCar::new(&p, Some(&table(0.0)), Some(&STOPS)).unwrap();
    for s in states() {
        let (x, xd) = (-0.008, 0.35);
        let o = car.outputs(&s, x, xd);
        assert_eq!([o.z, o.z_dot, o.z1, o.z1_dot, o.y, o.y_dot], s);
        let want = rhs(&p, true, 0.0, &s, x, xd);
        close(o.z_ddot, want[1], 1e4 / p.m1, 1e-13, "z_ddot");
        close(
            o.damper_force,
            table_force(s[3] - s[5], 0.0),
            1e3,
            1e-13,
            "damper force",
        );
        assert_eq!(o.travel, s[0] - s[4]);
    }
    let lin = ChangingStiffnessModel::new(p);
    let car = NonlinearCar::new(&ChangingStiffnessParams { c1: 1700.0, ..p }, None, None).unwrap();
    for s in states() {
        let (x, xd) = (0.013, -0.4);
        let o = car.outputs(&s, x, xd);
        let sv = nalgebra::SVector::<f64, 6>::from_column_slice(&s);
        let w = lin.outputs(1700.0, &sv, x, xd);
        for (name, a, b) in [
            ("z_ddot", o.z_ddot, w.z_ddot),
            ("damper_force", o.damper_force, w.damper_force),
            ("spring1_force", o.spring1_force, w.spring1_force),
            ("spring2_force", o.spring2_force, w.spring2_force),
            ("tire_force", o.tire_force, w.tire_force),
        ] {
            close(a, b, 1e4, 1e-13, name);
        }
    }
}

/// Energy: the linear car's plus ½k·(overlap)² of an engaged stop (≤ 1e-13 relative).
#[test]
fn energy_adds_the_stops_elastic_energy() {
    let p = params();
    let car = NonlinearCar::new(&p, Some(&table(0.0)), Some(&STOPS)).unwrap();
    let free = NonlinearCar::new(&p, Some(&table(0.0)), None).unwrap();
    let lin = ChangingStiffnessModel::new(p);
    for s in states() {
        let x = 0.004;
        let d = s[0] - s[4];
        let over = if d < -STOPS.compression {
            d + STOPS.compression
        } else if d > STOPS.rebound {
            d - STOPS.rebound
        } else {
            0.0
        };
        let sv = nalgebra::SVector::<f64, 6>::from_column_slice(&s);
        let e_lin = lin.energy(&sv, x);
        let want = e_lin + 0.5 * STOPS.stiffness * over * over;
        close(
            car.energy(&s, x),
            want,
            want.abs(),
            1e-13,
            "energy with stops",
        );
        close(
            free.energy(&s, x),
            e_lin,
            e_lin.abs(),
            1e-13,
            "energy without stops",
        );
    }
}

/// Static equilibrium over a road at x0: every body at x0 when f(0) = 0; with a gas force
/// f(0) ≠ 0 the state where (1)–(3) typed again give ṡ = 0 (≤ 1e-9 of the force scale over a
/// mass, measured ≤ 1e-12), inside the clearances or on a stop as f(0) asks.
#[test]
fn static_equilibrium_is_where_the_equations_are_at_rest() {
    let p = params();
    let car = NonlinearCar::new(&p, Some(&table(0.0)), Some(&STOPS)).unwrap();
    let s = car.static_equilibrium(0.02).unwrap();
    assert_eq!(s, [0.02, 0.0, 0.02, 0.0, 0.02, 0.0]);
    assert!(car.static_equilibrium(f64::NAN).is_err());
    // f(0) = 150 N: the stops stay clear (travel −150/k1 ≈ −2.5 cm > −3 cm); f(0) = 400 N and
    // −400 N put the travel beyond the compression and rebound clearances.
    for (off, stops) in [(150.0, true), (150.0, false), (400.0, true), (-400.0, true)] {
        let law = table(off);
        let car = NonlinearCar::new(&p, Some(&law), stops.then_some(&STOPS)).unwrap();
        let x0 = -0.01;
        let s = car.static_equilibrium(x0).unwrap();
        assert_eq!([s[1], s[3], s[5]], [0.0; 3]);
        let d = rhs(&p, stops, off, &s, x0, 0.0);
        for (i, v) in d.iter().enumerate() {
            assert!(
                v.abs() <= 1e-9 * 1e3 / p.m3,
                "ṡ[{i}] = {v:e} at {s:?} (f0 = {off})"
            );
        }
        let travel = s[0] - s[4];
        if stops && off.abs() > 300.0 {
            assert!(
                !(-STOPS.compression..=STOPS.rebound).contains(&travel),
                "travel {travel} (f0 = {off})"
            );
        }
    }
}

/// Tolerances lie in the closed ranges `RTOL_RANGE`, `ATOL_RANGE`: their ends are accepted,
/// the next float beyond either end is refused, for both.
#[test]
fn tolerances_beyond_their_ranges_are_refused() {
    let d = StiffSettings::default();
    let (r, a) = (StiffSettings::RTOL_RANGE, StiffSettings::ATOL_RANGE);
    let next_up = |v: f64| f64::from_bits(v.to_bits() + 1);
    let next_down = |v: f64| f64::from_bits(v.to_bits() - 1);
    for (rtol, atol, ok) in [
        (r.0, a.0, true),
        (r.1, a.1, true),
        (next_down(r.0), a.0, false),
        (next_up(r.1), a.0, false),
        (r.0, next_down(a.0), false),
        (r.0, next_up(a.1), false),
    ] {
        let s = StiffSettings { rtol, atol, ..d };
        assert_eq!(s.validate().is_ok(), ok, "{s:?}");
    }
    let max = StiffSettings {
        max_steps: StiffSettings::MAX_STEPS,
        ..d
    };
    assert!(max.validate().is_ok());
    let beyond = StiffSettings {
        max_steps: StiffSettings::MAX_STEPS + 1,
        ..d
    };
    assert!(beyond.validate().is_err());
}

/// The Jacobian the Newton iterations use, column by column, against central differences of
/// the equations typed again here (`rhs`): piecewise linear in the state, so at states off
/// every kink of the table and the stops the difference quotient is exact up to rounding
/// (≤ 5e-10 of the column's largest entry, measured 3.2e-10 at h = 1e-6). With and without stops, a table
/// with a preload force, at the five states (every table segment, both stops engaged and not).
#[test]
fn jacobian_is_the_derivative_of_the_equations() {
    let p = params();
    let mut worst: f64 = 0.0;
    for (stops, off) in [(true, 0.0), (false, 0.0), (true, 150.0)] {
        let law = table(off);
        let car = NonlinearCar::new(&p, Some(&law), stops.then_some(&STOPS)).unwrap();
        for s in states() {
            let (x, xd) = (0.011, -0.7);
            let h = 1e-6;
            for j in 0..6 {
                let mut e = [0.0; 6];
                e[j] = 1.0;
                let got = car.jacobian_times(&s, &e);
                let (mut sp, mut sm) = (s, s);
                sp[j] += h;
                sm[j] -= h;
                let (fp, fm) = (
                    rhs(&p, stops, off, &sp, x, xd),
                    rhs(&p, stops, off, &sm, x, xd),
                );
                let want: [f64; 6] = std::array::from_fn(|i| (fp[i] - fm[i]) / (2.0 * h));
                let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                for i in 0..6 {
                    let err = (got[i] - want[i]).abs() / scale;
                    worst = worst.max(err);
                    assert!(
                        err <= 5e-10,
                        "J[{i}][{j}] = {} vs {} at {s:?} (stops {stops}, f0 {off})",
                        got[i],
                        want[i]
                    );
                }
            }
            // Linear in v: a general direction is the sum of the columns.
            let v = [0.3, -1.2, 0.7, 2.0, -0.4, 0.9];
            let got = car.jacobian_times(&s, &v);
            let mut want = [0.0; 6];
            for (j, vj) in v.iter().enumerate() {
                let mut e = [0.0; 6];
                e[j] = 1.0;
                let col = car.jacobian_times(&s, &e);
                for i in 0..6 {
                    want[i] += col[i] * vj;
                }
            }
            for i in 0..6 {
                assert!((got[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1e3));
            }
        }
    }
    assert!(worst > 0.0, "rounding is never exactly zero here");
}

/// A gas force that puts the static travel exactly on a stop's edge: with g = 0 there, the
/// typed statics give k2(z − z1) = f0 and k1(z − y) = −f0, so f0 = c·k1 puts the travel at −c,
/// the compression edge (and f0 = −r·k1 at +r, the rebound edge). The equilibrium is found
/// (the two regimes meeting there agree) at travel −c (or +r) to 1e-12 relative (rounding of
/// the 3 × 3 solve, measured ≤ 4e-16), for clearances small and large (the slack on the edge
/// test grows with the travel).
#[test]
fn an_equilibrium_on_a_stop_edge_is_found() {
    let p = params();
    for (compression, rebound) in [(0.03, 0.025), (2.0, 3.0), (37.5, 1.25), (1000.0, 750.0)] {
        let stops = TravelStops {
            compression,
            rebound,
            stiffness: 2.0e5,
        };
        for edge in [-compression, rebound] {
            let f0 = -edge * p.k1;
            let law = DamperTable {
                velocity: vec![-1.0, 1.0],
                force: vec![f0 - 1000.0, f0 + 1000.0],
            };
            let car = NonlinearCar::new(&p, Some(&law), Some(&stops)).unwrap();
            let x0 = 0.004;
            let s = car
                .static_equilibrium(x0)
                .unwrap_or_else(|e| panic!("edge {edge}: {e}"));
            let travel = s[0] - s[4];
            assert!(
                (travel - edge).abs() <= 1e-12 * edge.abs(),
                "travel {travel} vs edge {edge}"
            );
            assert!(((s[0] - s[2]) - f0 / p.k2).abs() <= 1e-12 * (f0 / p.k2).abs());
            assert_eq!([s[1], s[3], s[5]], [0.0; 3]);
        }
    }
}
