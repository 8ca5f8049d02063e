//! Mutation-testing kills for `src/full_car.rs` (see `docs/mutants-rest.md`): the derived
//! quantities of the parameters against their definitions evaluated by hand here.

use suspension::full_car::FullCarParams;

/// The dynamic indices of a car that is not the default (whose indices are both 1): pitch
/// I_pitch/(m·a·b), roll I_roll/(m·(t/2)²) with t the mean track, from numbers worked out by
/// hand: m = 1000 kg, a = 1.2 m, L = 2.8 m (b = 1.6 m, m·a·b = 1920 kg·m²), I_pitch = 1600
/// kg·m² → 5/6; tracks 1.6 and 1.4 m (t/2 = 0.75 m, m·(t/2)² = 562.5 kg·m²), I_roll = 675
/// kg·m² → 1.2; the rear delay at 14 m/s is 0.2 s (rounding only, ≤ 4 ulp).
#[test]
fn dynamic_indices_and_rear_delay_are_their_definitions() {
    let p = FullCarParams {
        sprung_mass: 1000.0,
        pitch_inertia: 1600.0,
        roll_inertia: 675.0,
        wheelbase: 2.8,
        front_track: 1.6,
        rear_track: 1.4,
        cg_to_front_axle: 1.2,
        ..FullCarParams::default()
    };
    p.validate().unwrap();
    let close = |got: f64, want: f64| (got - want).abs() <= 4.0 * f64::EPSILON * want;
    assert!(close(p.cg_to_rear_axle(), 1.6), "{}", p.cg_to_rear_axle());
    assert!(
        close(p.pitch_dynamic_index(), 5.0 / 6.0),
        "{}",
        p.pitch_dynamic_index()
    );
    assert!(
        close(p.roll_dynamic_index(), 1.2),
        "{}",
        p.roll_dynamic_index()
    );
    assert!(close(p.rear_delay(14.0), 0.2), "{}", p.rear_delay(14.0));
}

/// ṡ = A·s + B·u + E·u̇ (the documented form), at a state, road heights and road velocities
/// with every entry non-zero and different, summed term by term here from the model's own
/// matrices (which `tests/full_car.rs` checks against an independent Lagrange model): ≤ 1e-12
/// of the largest term (rounding, measured 0).
#[test]
fn the_linear_model_derivative_is_a_s_plus_b_u_plus_e_u_dot() {
    use nalgebra::SVector;
    use suspension::full_car::{state, FullCarModel, STATES};
    let model = FullCarModel::new(FullCarParams::default()).unwrap();
    let lin = model.linear_model(&[1500.0, 1800.0, 2100.0, 2400.0]);
    let n = lin.a.nrows();
    let s =
        SVector::<f64, STATES>::from_fn(|i, _| 0.001 * (i as f64 + 1.0) * (-1f64).powi(i as i32));
    let u = SVector::<f64, 4>::new(0.01, -0.02, 0.015, 0.005);
    let u_dot = SVector::<f64, 4>::new(0.3, 0.1, -0.2, 0.4);
    let got = lin.derivative(&s, &u, &u_dot);
    for i in 0..n {
        let mut want = 0.0;
        let mut scale: f64 = 0.0;
        for j in 0..n {
            want += lin.a[(i, j)] * s[j];
            scale = scale.max((lin.a[(i, j)] * s[j]).abs());
        }
        for j in 0..4 {
            want += lin.b[(i, j)] * u[j] + lin.e[(i, j)] * u_dot[j];
            scale = scale
                .max((lin.b[(i, j)] * u[j]).abs())
                .max((lin.e[(i, j)] * u_dot[j]).abs());
        }
        assert!(
            (got[i] - want).abs() <= 1e-12 * scale.max(1e-300),
            "row {i}: {} vs {want}",
            got[i]
        );
    }
    // Each of the three terms matters on a wheel-velocity row.
    let row = state::y_dot(0);
    assert!(lin.b[(row, 0)] * u[0] != 0.0 && lin.e[(row, 0)] * u_dot[0] != 0.0);
}

/// With the centre of mass h = 0.3 m above the wheel centres, the outputs' pitch and roll
/// accelerations of a car tilted alone (every other state zero) are the strut forces' moments
/// plus the pendulum moment W·h·φ, W = (m + Σm3)·g, typed here for the default car: each strut
/// pushes −(k1 + k2)·z_i at a mount raised z_i = x_i·θ (or y_i·φ), so
/// θ̈ = (−Σ(k1 + k2)·x_i² + W·h)·θ / I_pitch, φ̈ likewise with y_i (≤ 1e-12 relative, rounding).
#[test]
fn tilt_accelerations_include_the_pendulum_moment() {
    use nalgebra::SVector;
    use suspension::full_car::{state, FullCarModel, STATES};
    use suspension::params::GRAVITY;
    let h = 0.3;
    let p = FullCarParams {
        cg_height: h,
        ..FullCarParams::default()
    };
    let model = FullCarModel::new(p).unwrap();
    let c = p.corners[0];
    let k = c.shock.k1 + c.shock.k2;
    let w = (p.sprung_mass + 4.0 * c.shock.m3) * GRAVITY;
    let (half_l, half_t) = (0.5 * p.wheelbase, 0.5 * p.front_track);
    let zero = [0.0; 4];
    let c1 = model.nominal_c1();
    for (index, angle) in [(state::PITCH, 0.02), (state::ROLL, -0.013)] {
        let mut s = SVector::<f64, STATES>::zeros();
        s[index] = angle;
        let o = model.outputs(&c1, &s, &zero, &zero);
        let (arm, inertia, got) = if index == state::PITCH {
            (half_l, p.pitch_inertia, o.pitch_ddot)
        } else {
            (half_t, p.roll_inertia, o.roll_ddot)
        };
        let want = (-4.0 * k * arm * arm + w * h) * angle / inertia;
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{index}: {got} vs {want}"
        );
        assert!(o.heave_ddot.abs() <= 1e-12 * (k * arm * angle / p.sprung_mass).abs());
    }
}

/// Over roads that form a plane under the four wheels, x_i = x0 + α·x_i + β·y_i (mounts at
/// x = ±1.3 m, y = ∓0.75 m on the default car, FL, FR, RL, RR), the car at rest sits rigidly on
/// the plane with every spring unstretched: heave x0, pitch α, roll β, each z1 and wheel at its
/// x_i, all velocities zero (≤ 1e-12 m, rounding of the 22 × 22 solve).
#[test]
fn the_equilibrium_on_a_road_plane_is_the_rigid_car_on_it() {
    use suspension::full_car::{state, FullCarModel};
    let model = FullCarModel::new(FullCarParams::default()).unwrap();
    let (x0, alpha, beta) = (0.012, -0.004, 0.007);
    let arms = [[1.3, -0.75], [1.3, 0.75], [-1.3, -0.75], [-1.3, 0.75]];
    let x: [f64; 4] = std::array::from_fn(|i| x0 + alpha * arms[i][0] + beta * arms[i][1]);
    let s = model.equilibrium(&x).expect("an equilibrium");
    let mut want = [0.0; suspension::full_car::STATES];
    want[state::HEAVE] = x0;
    want[state::PITCH] = alpha;
    want[state::ROLL] = beta;
    for (i, xi) in x.iter().enumerate() {
        want[state::z1(i)] = *xi;
        want[state::y(i)] = *xi;
    }
    for (k, w) in want.iter().enumerate() {
        assert!((s[k] - w).abs() <= 1e-12, "state {k}: {} vs {w}", s[k]);
    }
}

/// On level roads at zero the equilibrium is +0 in every entry (the solve alone gives −0 in
/// some; a −0 would print as "-0" in the CSVs).
#[test]
fn the_equilibrium_on_level_zero_roads_is_plus_zero() {
    use suspension::full_car::FullCarModel;
    let model = FullCarModel::new(FullCarParams::default()).unwrap();
    let s = model.equilibrium(&[0.0; 4]).expect("an equilibrium");
    assert!(s.iter().all(|v| v.to_bits() == 0), "{s:?}");
}

// ---------------------------------------------------------------------------------------------
// The rest of `src/full_car.rs`: layout, corners, validation edges, roads, the solver's
// refusals and bound, the run's plumbing, the trajectory (second run, docs/mutants-rest.md)
// ---------------------------------------------------------------------------------------------

use suspension::full_car::{
    simulate_full_car, state, Corner, FullCarDamper, FullCarModel, FullCarOutputs, FullCarRoads,
    FullCarSolver, FullCarTrajectory, STATES,
};
use suspension::road::{Road, SampledRoad, Step};
use suspension::{ParamError, RunOptions, SolverError, SolverKind, OUTPUT_NAMES};

/// The state layout as documented in `state`: heave, ḣ, pitch, θ̇, roll, φ̇, then per corner
/// (FL, FR, RL, RR) z1, ż1, y, ẏ: the 16 indices typed here.
#[test]
fn the_state_layout_is_the_documented_one() {
    assert_eq!(STATES, 22);
    let want = [
        [6, 7, 8, 9],
        [10, 11, 12, 13],
        [14, 15, 16, 17],
        [18, 19, 20, 21],
    ];
    for (i, w) in want.iter().enumerate() {
        let got = [state::z1(i), state::z1_dot(i), state::y(i), state::y_dot(i)];
        assert_eq!(&got, w, "corner {i}");
    }
}

/// The corners' names, indices, axle, side and mirror, typed from the documented order FL, FR,
/// RL, RR.
#[test]
fn corners_are_named_and_placed_as_documented() {
    let want = [
        (Corner::FrontLeft, "fl", 0, true, true, Corner::FrontRight),
        (Corner::FrontRight, "fr", 1, true, false, Corner::FrontLeft),
        (Corner::RearLeft, "rl", 2, false, true, Corner::RearRight),
        (Corner::RearRight, "rr", 3, false, false, Corner::RearLeft),
    ];
    for (k, (c, name, index, front, left, mirror)) in want.into_iter().enumerate() {
        assert_eq!(Corner::ALL[k], c);
        assert_eq!(c.name(), name);
        assert_eq!(c.index(), index);
        assert_eq!(c.is_front(), front, "{name}");
        assert_eq!(c.is_left(), left, "{name}");
        assert_eq!(c.mirrored(), mirror, "{name}");
    }
}

fn field_of(e: ParamError) -> String {
    match e {
        ParamError::Invalid { field, .. } => field,
        other => panic!("not a field error: {other}"),
    }
}

/// The documented ranges at their edges: 0 ≤ a ≤ L (both ends accepted, the next float beyond
/// either refused, NaN refused), |e| ≤ half the narrower track (tracks 1.6 and 1.4 m: ±0.7 m
/// accepted, the next float beyond and 0.75 m, inside the wider one, refused). Every refusal
/// names its field.
#[test]
fn validation_accepts_the_range_edges_and_refuses_just_beyond() {
    let base = FullCarParams {
        front_track: 1.6,
        rear_track: 1.4,
        ..FullCarParams::default()
    };
    let l = base.wheelbase;
    for a in [0.0, l] {
        let p = FullCarParams {
            cg_to_front_axle: a,
            ..base
        };
        assert!(p.validate().is_ok(), "a = {a}");
    }
    for a in [-f64::MIN_POSITIVE, l.next_up(), f64::NAN, f64::INFINITY] {
        let p = FullCarParams {
            cg_to_front_axle: a,
            ..base
        };
        assert_eq!(
            field_of(p.validate().unwrap_err()),
            "cg_to_front_axle",
            "a = {a}"
        );
    }
    for e in [0.7, -0.7, 0.0] {
        let p = FullCarParams {
            cg_lateral_offset: e,
            ..base
        };
        assert!(p.validate().is_ok(), "e = {e}");
    }
    for e in [
        0.7f64.next_up(),
        -(0.7f64.next_up()),
        0.75,
        f64::NAN,
        f64::INFINITY,
    ] {
        let p = FullCarParams {
            cg_lateral_offset: e,
            ..base
        };
        assert_eq!(
            field_of(p.validate().unwrap_err()),
            "cg_lateral_offset",
            "e = {e}"
        );
    }
    // The corners are validated under their own names.
    let mut p = base;
    p.corners[2].shock.k2 = f64::NAN;
    assert_eq!(field_of(p.validate().unwrap_err()), "corners[2].shock.k2");
    assert_eq!(
        field_of(FullCarModel::new(p).unwrap_err()),
        "corners[2].shock.k2"
    );
}

/// `with_c1` sets each corner's c1 and nothing else; the model reports them as its nominal
/// dampers; `params()` is what it was built from.
#[test]
fn with_c1_and_nominal_c1_are_the_corners_dampers() {
    let base = FullCarParams {
        sprung_mass: 900.0,
        cg_lateral_offset: 0.02,
        ..FullCarParams::default()
    };
    let c1 = [1100.0, 1200.0, 1300.0, 1400.0];
    let p = base.with_c1(c1);
    for (i, c) in c1.iter().enumerate() {
        assert_eq!(p.corners[i].c1, *c);
        let mut want = base.corners[i];
        want.c1 = *c;
        assert_eq!(p.corners[i], want);
    }
    assert_eq!(p.sprung_mass, 900.0);
    assert_eq!(p.cg_lateral_offset, 0.02);
    let model = FullCarModel::new(p).unwrap();
    assert_eq!(model.nominal_c1(), c1);
    assert_eq!(*model.params(), p);
    let solver = FullCarSolver::new(model).unwrap();
    assert_eq!(solver.c1(), c1);
    assert_eq!(*solver.model().params(), p);
}

/// Two ramps, x = t on the left and x = −2·t on the right (from t = 0, flat before), and a
/// step of 0.01 m at 0.3 s on the left: the four corners read left, right, left, right, the
/// rear a wheelbase later (2.6 m at 13 m/s: 0.2 s). Values typed from those formulas.
#[test]
fn the_roads_under_the_corners_are_the_tracks_with_the_rear_delayed() {
    let p = FullCarParams::default();
    let left = SampledRoad::new(vec![0.0, 10.0], vec![0.0, 10.0], "left").unwrap();
    let right = SampledRoad::new(vec![0.0, 10.0], vec![0.0, -20.0], "right").unwrap();
    let roads = FullCarRoads::new(&p, &left, &right, 13.0).unwrap();
    let d = 0.2;
    assert!((p.rear_delay(13.0) - d).abs() < 1e-16);
    assert_eq!(roads.lag(0), 0.0);
    assert_eq!(roads.lag(1), 0.0);
    assert_eq!(roads.lag(2), p.rear_delay(13.0));
    assert_eq!(roads.lag(3), p.rear_delay(13.0));
    let t = 0.75;
    let close = |a: [f64; 4], b: [f64; 4]| {
        a.iter()
            .zip(&b)
            .all(|(x, y)| (x - y).abs() <= 1e-15 * (1.0 + y.abs()))
    };
    let want_x = [t, -2.0 * t, t - d, -2.0 * (t - d)];
    assert!(close(roads.x(t), want_x), "{:?}", roads.x(t));
    assert!(close(roads.x_left(t), want_x), "{:?}", roads.x_left(t));
    assert_eq!(roads.x_dot(t), [1.0, -2.0, 1.0, -2.0]);
    // At 0.1 s the rear still sees the flat before the ramps.
    assert_eq!(roads.x_dot(0.1), [1.0, -2.0, 0.0, 0.0]);
    // The road under each corner is its track.
    for i in 0..4 {
        let track: &dyn Road = if i % 2 == 0 { &left } else { &right };
        assert_eq!(roads.road(i).describe(), track.describe(), "corner {i}");
    }
    // A jump: left limits before it, right limits at it, at the front at 0.3 s and at the
    // rear at 0.5 s.
    let step = Step {
        amplitude: 0.01,
        time: 0.3,
    };
    let flat = Step {
        amplitude: 0.0,
        time: 0.0,
    };
    let roads = FullCarRoads::new(&p, &step, &flat, 13.0).unwrap();
    assert_eq!(roads.x(0.3), [0.01, 0.0, 0.0, 0.0]);
    assert_eq!(roads.x_left(0.3), [0.0; 4]);
    let t_rear = 0.3 + p.rear_delay(13.0);
    assert_eq!(roads.x(t_rear), [0.01, 0.0, 0.01, 0.0]);
    assert_eq!(roads.x_left(t_rear), [0.01, 0.0, 0.0, 0.0]);
    // The speed is validated.
    for v in [0.0, -1.0, f64::NAN] {
        assert!(FullCarRoads::new(&p, &step, &flat, v).is_err(), "speed {v}");
    }
}

/// The solver's documented refusals leave it unchanged (its snapshot equal): a bad damper in
/// `new`'s model or `set_c1`, bad road values in `set_roads`, `settle_on`, `advance`, a bad
/// step, a grid step with t1 ≤ t0 or a non-finite end, and snapshots with a NaN or ∞ in the
/// state, the time, the roads or the dampers.
#[test]
fn the_solver_refuses_bad_values_and_changes_nothing() {
    let p = FullCarParams::default().with_c1([1500.0, 1600.0, 1700.0, 1800.0]);
    let model = FullCarModel::new(p).unwrap();
    let mut s = FullCarSolver::new(model).unwrap();
    s.settle_on([0.01, -0.02, 0.005, 0.0]).unwrap();
    s.advance(1e-3, [0.02, -0.01, 0.0, 0.003], [1.0, -1.0, 0.5, 0.2])
        .unwrap();
    let before = s.snapshot();
    assert!(s.set_c1([1500.0, -1.0, 1700.0, 1800.0]).is_err());
    assert!(s.set_c1([1500.0, 1600.0, f64::NAN, 1800.0]).is_err());
    assert!(s.set_roads([0.0, 0.0, 0.0, f64::NAN], [0.0; 4]).is_err());
    assert!(s
        .set_roads([0.0; 4], [0.0, f64::INFINITY, 0.0, 0.0])
        .is_err());
    assert!(s.set_roads([0.0, 0.0, 2e4, 0.0], [0.0; 4]).is_err());
    assert!(s.settle_on([0.0, f64::NAN, 0.0, 0.0]).is_err());
    assert!(s
        .advance(1e-3, [0.0, 0.0, f64::NAN, 0.0], [0.0; 4])
        .is_err());
    assert!(s
        .advance(1e-3, [0.0; 4], [f64::NAN, 0.0, 0.0, 0.0])
        .is_err());
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY, 1e308] {
        assert!(s.advance(h, [0.0; 4], [0.0; 4]).is_err(), "h = {h}");
    }
    let flat = Step {
        amplitude: 0.0,
        time: 0.0,
    };
    let roads = FullCarRoads::new(&p, &flat, &flat, 10.0).unwrap();
    for (t0, t1) in [
        (0.1, 0.1),
        (0.1, 0.09),
        (f64::NAN, 0.1),
        (0.1, f64::INFINITY),
    ] {
        assert!(s.advance_grid(&roads, t0, t1, 1e-3).is_err(), "{t0} {t1}");
    }
    assert!(s.advance_grid(&roads, 0.0, 1e-3, f64::NAN).is_err());
    assert!(s.advance_on(&roads, -1e-3).is_err());
    assert_eq!(s.snapshot(), before);
    let bad = |f: &dyn Fn(&mut suspension::full_car::FullCarSnapshot)| {
        let mut b = before;
        f(&mut b);
        b
    };
    let bads = [
        bad(&|b| b.q[5] = f64::NAN),
        bad(&|b| b.q[21] = f64::INFINITY),
        bad(&|b| b.time = f64::NAN),
        bad(&|b| b.time = f64::INFINITY),
        bad(&|b| b.x[3] = f64::NAN),
        bad(&|b| b.x_dot[1] = f64::NAN),
        bad(&|b| b.c1[2] = -1.0),
    ];
    let mut other = FullCarSolver::new(model).unwrap();
    let fresh = other.snapshot();
    for b in &bads {
        assert!(s.restore(b).is_err(), "{b:?}");
        assert_eq!(s.snapshot(), before);
        assert!(other.restore(b).is_err(), "{b:?}");
        assert_eq!(other.snapshot(), fresh);
    }
    // A good snapshot is taken whole by another solver: the same snapshot, state, outputs.
    other.restore(&before).unwrap();
    assert_eq!(other.snapshot(), before);
    assert_eq!(other.c1(), [1500.0, 1600.0, 1700.0, 1800.0]);
    assert_eq!(other.roads(), [0.02, -0.01, 0.0, 0.003]);
    assert_eq!(other.time(), 1e-3);
    assert_eq!(other.outputs(), s.outputs());
    assert_eq!(other.state(), s.state());
    // An invalid damper in the parameters is refused by the model already.
    assert!(FullCarModel::new(FullCarParams::default().with_c1([1.0, -1.0, 1.0, 1.0])).is_err());
}

/// Every number of a snapshot, as bits (so that a NaN equals itself).
fn snapshot_bits(s: &suspension::full_car::FullCarSnapshot) -> Vec<u64> {
    s.q.iter()
        .chain(&s.x)
        .chain(&s.x_dot)
        .chain(&s.c1)
        .chain([&s.time])
        .map(|v| v.to_bits())
        .collect()
}

/// The state bound `advance` checks (documented with `suspension::solver::check_state`: finite
/// and within 1e3 × the displacement domain of ±1e4 m, so 1e7): a car settled on roads of
/// −9999 m that meets roads of +9999 m swings past 1.1e4 (measured peak 3.1e6 in the wheels' velocity [m/s] after the
/// tyre-damping impulse c2·Δx/m2, all entries counted) and is
/// accepted; a state of 3e7 m in one entry is refused with `NonFinite` at the step's end time
/// and leaves the solver unchanged, as does a NaN. By linearity the big run is 9999 × the run
/// over ±1 m roads (≤ 1e-12 of its peak; measured below 1e-15).
#[test]
fn huge_but_bounded_states_are_accepted_and_beyond_the_bound_refused() {
    let model = FullCarModel::new(FullCarParams::default()).unwrap();
    let run = |amp: f64| {
        let mut s = FullCarSolver::new(model).unwrap();
        s.settle_on([-amp; 4]).unwrap();
        s.set_roads([amp, amp, -amp, -amp], [0.0; 4]).unwrap();
        let mut states = Vec::new();
        for _ in 0..200 {
            s.advance(1e-3, [amp, amp, -amp, -amp], [0.0; 4]).unwrap();
            states.push(s.state());
        }
        (s, states)
    };
    let (_, big) = run(9999.0);
    let (_, unit) = run(1.0);
    let peak = big
        .iter()
        .flat_map(|s| s.iter().copied())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    eprintln!("peak of the ±9999 m run: {peak:e}");
    assert!(peak > 1.1e4 && peak < 1e7, "{peak:e}");
    for (b, u) in big.iter().zip(&unit) {
        for (x, y) in b.iter().zip(u.iter()) {
            assert!((x - 9999.0 * y).abs() <= 1e-12 * peak, "{x} vs 9999 × {y}");
        }
    }
    // Beyond the bound, and NaN: refused at the end time of the step, nothing changed.
    let mut s = FullCarSolver::new(model).unwrap();
    s.advance(2e-3, [0.0; 4], [0.0; 4]).unwrap();
    for bad in [3e7, -3e7, f64::NAN] {
        let mut st = s.state();
        st[state::HEAVE] = bad;
        let mut t = s.clone();
        t.set_state(&st);
        let before = t.snapshot();
        match t.advance(1e-3, [0.0; 4], [0.0; 4]) {
            Err(SolverError::NonFinite(at)) => assert_eq!(at, 3e-3, "{bad}"),
            other => panic!("{bad}: {other:?}"),
        }
        assert_eq!(snapshot_bits(&t.snapshot()), snapshot_bits(&before));
    }
    // 1e5 m (inside the bound) is accepted.
    let mut st = s.state();
    st[state::HEAVE] = 1e5;
    s.set_state(&st);
    s.advance(1e-3, [0.0; 4], [0.0; 4]).unwrap();
}

/// `simulate_full_car`'s plumbing: only the exact solver, samples at k·dt exactly, the
/// controller called at every step start t = k·dt with the outputs of the sample there (the
/// first with the outputs' default), its dampers recorded against the step they act over, and
/// the roads recorded; bad options refused.
#[test]
fn the_run_calls_the_controller_on_the_grid_and_records_its_dampers() {
    let p = FullCarParams::default();
    let flat = Step {
        amplitude: 0.0,
        time: 0.0,
    };
    let bump = Step {
        amplitude: 0.01,
        time: 0.0105,
    };
    let opts = RunOptions {
        t_end: 0.05,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    for kind in [SolverKind::Rk4, SolverKind::ExactCubic] {
        let o = RunOptions {
            solver: kind,
            ..opts
        };
        match simulate_full_car(&p, &bump, &flat, 10.0, &o, FullCarDamper::Fixed) {
            Err(SolverError::Param(ParamError::Invalid { field, .. })) => {
                assert_eq!(field, "solver")
            }
            other => panic!("{kind:?}: {other:?}"),
        }
    }
    for o in [
        RunOptions { dt: 0.0, ..opts },
        RunOptions {
            t_end: -1.0,
            ..opts
        },
    ] {
        assert!(simulate_full_car(&p, &bump, &flat, 10.0, &o, FullCarDamper::Fixed).is_err());
    }
    assert!(simulate_full_car(&p, &bump, &flat, f64::NAN, &opts, FullCarDamper::Fixed).is_err());
    let calls = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let log = calls.clone();
    let traj = simulate_full_car(
        &p,
        &bump,
        &flat,
        10.0,
        &opts,
        FullCarDamper::Callback(Box::new(move |t, o: &FullCarOutputs| {
            log.lock().unwrap().push((t, *o));
            let k = (t * 1e3).round();
            [1000.0 + k, 1500.0 + k, 2000.0 + k, 2500.0 + k]
        })),
    )
    .unwrap();
    let calls = calls.lock().unwrap();
    // 50 steps: the first call at t = 0 (before any sample) and one per step.
    assert_eq!(traj.time.len(), 51);
    assert_eq!(calls.len(), 51);
    assert_eq!(calls[0].0, 0.0);
    assert_eq!(calls[0].1, FullCarOutputs::default());
    for k in 0..=50 {
        assert_eq!(traj.time[k], k as f64 * 1e-3, "sample {k}");
    }
    for k in 0..50 {
        let (t, o) = calls[k + 1];
        assert_eq!(t, k as f64 * 1e-3, "call {k}");
        assert_eq!(o, traj.outputs[k], "call {k}");
    }
    // The dampers of sample k are those set at the start of the step ending there (set at
    // (k − 1)·dt, so 1000 + k − 1 …); sample 0 has the initial setting.
    assert_eq!(traj.dampers[0], [1000.0, 1500.0, 2000.0, 2500.0]);
    for k in 1..=50 {
        let j = (k - 1) as f64;
        assert_eq!(
            traj.dampers[k],
            [1000.0 + j, 1500.0 + j, 2000.0 + j, 2500.0 + j],
            "sample {k}"
        );
    }
    // The front-left road is the bump from 0.011 s (the first node after 0.0105 s), the rear
    // left a wheelbase (0.26 s) later: not yet.
    for k in 0..=50 {
        let want = if k >= 11 { 0.01 } else { 0.0 };
        assert_eq!(traj.roads[k], [want, 0.0, 0.0, 0.0], "sample {k}");
    }
    // The bump moved the front-left wheel; the run is at rest before it.
    assert!(traj.outputs[10].corners[0].y == 0.0 && traj.outputs[20].corners[0].y > 0.0);
}

/// The trajectory's accessors are its fields, and its CSV prints −0 as 0 and every value
/// back exactly.
#[test]
fn trajectory_series_and_csv_are_its_samples() {
    let mut traj = FullCarTrajectory::default();
    traj.reserve(3);
    assert!(traj.time.capacity() >= 3 && traj.outputs.capacity() >= 3);
    assert!(traj.roads.capacity() >= 3 && traj.dampers.capacity() >= 3);
    for k in 0..3 {
        let f = k as f64 + 1.0;
        let mut o = FullCarOutputs {
            heave: 0.1 * f,
            pitch: -0.2 * f,
            roll: 0.3 * f,
            ..FullCarOutputs::default()
        };
        for (i, c) in o.corners.iter_mut().enumerate() {
            c.z = f + 10.0 * i as f64;
            c.tire_force = -f - 100.0 * i as f64;
            c.travel = -0.0;
        }
        o.heave_dot = -0.0;
        traj.time.push(k as f64 * 0.5);
        traj.outputs.push(o);
        traj.roads.push([0.0; 4]);
        traj.dampers.push([0.0; 4]);
    }
    assert_eq!(traj.heave(), vec![0.1, 0.2, 0.1 * 3.0]);
    assert_eq!(traj.pitch(), vec![-0.2, -0.4, -0.2 * 3.0]);
    assert_eq!(traj.roll(), vec![0.3, 0.6, 0.3 * 3.0]);
    assert_eq!(traj.series(Corner::RearLeft, "z"), vec![21.0, 22.0, 23.0]);
    assert_eq!(
        traj.series(Corner::FrontRight, "tire_force"),
        vec![-101.0, -102.0, -103.0]
    );
    let header = FullCarTrajectory::csv_header();
    assert_eq!(header.len(), 4 + 4 * OUTPUT_NAMES.len());
    assert_eq!(&header[..4], &["time", "heave", "pitch", "roll"]);
    assert_eq!(header[4], "fl_z");
    assert_eq!(header[4 + OUTPUT_NAMES.len()], "fr_z");
    let mut buf = Vec::new();
    traj.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), header.join(","));
    let travel = OUTPUT_NAMES.iter().position(|n| *n == "travel").unwrap();
    for (k, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len());
        assert!(!cells.iter().any(|c| c.starts_with("-0")), "{line}");
        let v: Vec<f64> = cells.iter().map(|c| c.parse().unwrap()).collect();
        assert_eq!(v[0], k as f64 * 0.5);
        let o = &traj.outputs[k];
        assert_eq!(&v[1..4], &[o.heave, o.pitch, o.roll]);
        for (i, c) in o.corners.iter().enumerate() {
            assert_eq!(&v[4 + 12 * i..4 + 12 * (i + 1)], &c.values()[..]);
            assert_eq!(cells[4 + 12 * i + travel], "0e0");
        }
    }
}

/// Breakpoints near a grid node, where `grid_cuts` merges or splits: a jump of 0.01 m under
/// both tracks at 1e-4, 1e-7 and 5e-10 of a 1 ms step before and after node 11 (the last two
/// within `GridStep::SNAP`·h = 1e-9 s, so taken at the node; the sample there reports the road
/// after the jump) and mid-step, on grids starting at 0, 0.5 s and 100 s (a run's n-th step,
/// t0 = n·h). The decoupled default car's front corners are then each the quarter car of
/// `QuarterCarSolver` on the same grid (its own `GridStep`: another implementation of the same
/// rule, checked in docs/mutants-core.md), every output ≤ 1.5e-12 of its peak (measured
/// 9.7e-13, rounding: the 22-state against the 8-state exponential); the rear (a wheelbase
/// behind, 0.25 s) is at rest to rounding (≤ 1e-10 of the front's peak, measured 2e-16). A
/// jump moved by 1e-7 s changes the wheel by ≈ 1e-6 of its peak.
#[test]
fn breakpoints_near_nodes_act_at_their_time_as_in_the_quarter_car() {
    use suspension::solver::QuarterCarSolver;
    use suspension::ChangingStiffnessModel;
    let p = FullCarParams::default();
    let qc = ChangingStiffnessModel::default();
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    for n0 in [0u32, 500, 100_000] {
        for f in [
            0.9,
            1.0 - 1e-4,
            1.0 - 5e-7,
            1.0,
            1.0 + 5e-7,
            1.0 + 1e-4,
            0.5,
            1.1,
        ] {
            let jump = Step {
                amplitude: 0.01,
                time: (f64::from(n0) + 10.0 + f) * h,
            };
            let roads = FullCarRoads::new(&p, &jump, &jump, 10.4).unwrap();
            let mut car = FullCarSolver::new(FullCarModel::new(p).unwrap()).unwrap();
            let mut quarter =
                QuarterCarSolver::new(qc.with_damper(qc.params.c1), SolverKind::Exact).unwrap();
            // (front left, quarter car, rear left) outputs at each node.
            let mut series: Vec<[[f64; 12]; 3]> = Vec::new();
            for k in 0..40 {
                let t0 = f64::from(n0 + k) * h;
                let t1 = f64::from(n0 + k + 1) * h;
                car.advance_grid(&roads, t0, t1, h).unwrap();
                quarter.advance_grid(&jump, t0, t1, h).unwrap();
                assert_eq!(car.time(), t1);
                let o = car.outputs();
                series.push([
                    o.corners[0].values(),
                    quarter.outputs().values(),
                    o.corners[2].values(),
                ]);
                // The road reported at the node: after the jump from node 11 on when the jump
                // is within 1e-9 s of it or before it.
                let after = jump.time <= t1 + 1e-6 * h;
                assert_eq!(
                    car.roads()[0],
                    if after { 0.01 } else { 0.0 },
                    "{n0} {f} {k}"
                );
                assert_eq!(car.roads()[1], car.roads()[0]);
                assert_eq!(car.roads()[2], 0.0);
            }
            for (j, name) in OUTPUT_NAMES.iter().enumerate() {
                let peak = series.iter().fold(0.0_f64, |m, s| m.max(s[1][j].abs()));
                assert!(peak > 0.0, "{name} never moves");
                for (k, s) in series.iter().enumerate() {
                    let err = (s[0][j] - s[1][j]).abs() / peak;
                    worst = worst.max(err);
                    assert!(
                        err <= 1.5e-12,
                        "{n0} {f} step {k} {name}: {} vs {} ({err:e} of peak)",
                        s[0][j],
                        s[1][j]
                    );
                    // The rear only by rounding through the coupled 22-state exponential
                    // (measured 2e-18 m against a front peak of 1e-2 m: 2e-16).
                    assert!(s[2][j].abs() <= 1e-10 * peak, "rear {name}");
                }
            }
        }
    }
    eprintln!("worst front corner vs quarter car: {worst:e} of peak");
}

/// Everything of a solver's snapshot and outputs, as bits.
fn solver_bits(s: &FullCarSolver) -> Vec<u64> {
    let o = s.outputs();
    let mut v = snapshot_bits(&s.snapshot());
    v.extend(o.corners.iter().flat_map(|c| c.values()).map(f64::to_bits));
    v
}

/// The documented snapping, bit for bit: "a breakpoint within `GridStep::SNAP`·h of another or
/// of a node is taken at that instant … an unsplit step uses h itself". A jump 5e-10 s before
/// node 11, on it, and 5e-10 s after it gives the same bits at every node (grids from 0, 0.5 s
/// and 100 s, where (n + 1)·h − n·h is not h to the bit); on the first step a jump exactly
/// SNAP·h after t = 0 (the tolerance is inclusive) gives the bits of one at half that, and one
/// exactly SNAP·h before node 11 the bits of one on it. The car moves from the start (heave
/// and wheel velocities), so a zero-length piece advanced by a whole step would show.
#[test]
fn snapped_breakpoints_give_the_bits_of_the_node() {
    let p = FullCarParams::default();
    let h = 1e-3;
    let tol = 1e-6 * h;
    let run = |n0: u32, at: f64| {
        let jump = Step {
            amplitude: 0.01,
            time: at,
        };
        let roads = FullCarRoads::new(&p, &jump, &jump, 10.4).unwrap();
        let mut car = FullCarSolver::new(FullCarModel::new(p).unwrap()).unwrap();
        // Moving from the start, so that a piece wrongly advanced shows.
        let mut s0 = car.state();
        s0[state::HEAVE_DOT] = 0.05;
        s0[state::y_dot(0)] = -0.1;
        car.set_state(&s0);
        let mut bits = Vec::new();
        for k in 0..20 {
            let t0 = f64::from(n0 + k) * h;
            let t1 = f64::from(n0 + k + 1) * h;
            car.advance_grid(&roads, t0, t1, h).unwrap();
            bits.push(solver_bits(&car));
        }
        bits
    };
    for n0 in [0u32, 500, 100_000] {
        let node = f64::from(n0 + 11) * h;
        let on = run(n0, node);
        for at in [node - 0.5 * tol, node + 0.5 * tol] {
            assert!(run(n0, at) == on, "{n0}: jump at {at} vs {node}");
        }
        // The jump moved the car.
        assert!(on[19] != run(n0, 1.0)[19]);
    }
    // Inclusive at exactly the tolerance, as `GridStep` (tol computed as the code documents it:
    // SNAP·(t1 − t0) = SNAP·h on the first step).
    assert!(run(0, tol) == run(0, 0.5 * tol));
    let node = 11.0 * h;
    let t0 = 10.0 * h;
    let tol11 = 1e-6 * (node - t0);
    assert!(node - (node - tol11) <= tol11);
    assert!(run(0, node - tol11) == run(0, node));
}

/// An unsplit step takes h itself: over a smooth road (a ramp, no breakpoint near), a grid
/// step from 100 s ((n + 1)·h − n·h ≠ h to the bit) is `advance(h, x(t1), ẋ(t1))` from the same
/// solver bit for bit; `advance_on` from time t is `advance_grid(t, t + h, h)` bit for bit, and
/// a refused grid step reports its length t1 − t0.
#[test]
fn an_unsplit_step_is_one_step_of_h() {
    let p = FullCarParams::default();
    let h: f64 = 1e-3;
    let ramp = SampledRoad::new(vec![0.0, 1000.0], vec![0.0, 1.0], "ramp").unwrap();
    let roads = FullCarRoads::new(&p, &ramp, &ramp, 10.4).unwrap();
    let (t0, t1) = (100_000.0 * h, 100_001.0 * h);
    assert_ne!((t1 - t0).to_bits(), h.to_bits());
    let mut a = FullCarSolver::new(FullCarModel::new(p).unwrap()).unwrap();
    a.settle_on(roads.x(t0)).unwrap();
    a.set_roads(roads.x(t0), roads.x_dot(t0)).unwrap();
    let mut b = a.clone();
    a.advance_grid(&roads, t0, t1, h).unwrap();
    b.advance(h, roads.x(t1), roads.x_dot(t1)).unwrap();
    assert_eq!(a.state(), b.state());
    assert_eq!(a.roads(), b.roads());
    assert_eq!(a.time(), t1);
    // advance_on: from time 0 and from the time reached.
    let mut c = FullCarSolver::new(FullCarModel::new(p).unwrap()).unwrap();
    let mut d = c.clone();
    for _ in 0..3 {
        let t = c.time();
        c.advance_on(&roads, h).unwrap();
        d.advance_grid(&roads, t, t + h, h).unwrap();
        assert_eq!(solver_bits(&c), solver_bits(&d));
        assert_eq!(c.time(), t + h);
    }
    assert!(c.state()[state::y(0)] != 0.0);
    for (t0, t1) in [(0.1, 0.09), (0.25, 0.25), (3.0, 1.0)] {
        match c.advance_grid(&roads, t0, t1, h) {
            Err(SolverError::InvalidStep(len)) => assert_eq!(len, t1 - t0),
            other => panic!("{t0} {t1}: {other:?}"),
        }
    }
}

/// A full-car controller's value outside the damping domain is `value_at`'s error naming the
/// corner, the value and the time, and a run with it fails at that step.
#[test]
fn a_full_car_controllers_bad_value_is_an_error_naming_the_corner_and_the_time() {
    use suspension::full_car::{FullCarDamper, FullCarOutputs};
    let out = FullCarOutputs::default();
    let mut d = FullCarDamper::Callback(Box::new(|t, _| {
        [
            1000.0,
            1000.0,
            if t > 0.02 { f64::NAN } else { 900.0 },
            1000.0,
        ]
    }));
    assert_eq!(
        d.value_at([1.0; 4], 0.01, &out).unwrap(),
        [1000.0, 1000.0, 900.0, 1000.0]
    );
    let e = d.value_at([1.0; 4], 0.5, &out).unwrap_err().to_string();
    assert!(
        e.contains("damper.rl") && e.contains("NaN") && e.contains("t = 0.5 s"),
        "{e}"
    );
    let mut fixed = FullCarDamper::Fixed;
    assert_eq!(fixed.value_at([5.0; 4], 0.5, &out).unwrap(), [5.0; 4]);
    assert!(fixed.value_at([-5.0; 4], 0.5, &out).is_err());
}
