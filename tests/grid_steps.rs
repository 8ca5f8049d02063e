//! The fixed-grid hot path (`GridSteps`, the unsplit-step fast path of
//! `QuarterCarSolver::advance_grid_step`) against the step-by-step path it replaces: the same
//! steps and the same bits, on roads with breakpoints on, near and between the grid nodes.

use suspension::grid::{Cut, GridCuts};
use suspension::road::{
    Bump, GridStep, GridSteps, IsoClass, IsoRoad, Road, SampledRoad, Sine, Step,
};
use suspension::solver::QuarterCarSolver;
use suspension::{
    simulate, ChangingStiffnessModel, DamperControl, PassiveModel, PassiveParams, QuarterCarModel,
    RunOptions, SolverError, SolverKind,
};

const C1: f64 = 2239.2128;

#[path = "common/unchecked.rs"]
mod unchecked;
use unchecked::Unchecked;

/// Roads whose breakpoints fall on grid nodes, a few ulps off them, and strictly inside steps.
fn roads() -> Vec<Box<dyn Road>> {
    // Kinks at 1 ms (on the 1 ms grid, written with other rounding: 0.1 * 3 ≠ 0.3), plus kinks
    // at 0.25 ms and 0.7 ms offsets inside steps, and a jump.
    let mut times = Vec::new();
    let mut values = Vec::new();
    for i in 0..400 {
        let t = i as f64 * 0.1 * 1e-2;
        times.push(t);
        values.push(0.01 * ((i % 7) as f64 - 3.0) / 3.0);
        times.push(t + 2.5e-4);
        values.push(0.004 * ((i % 5) as f64 - 2.0));
        times.push(t + 7e-4);
        values.push(0.002 * ((i % 3) as f64 - 1.0));
    }
    let csv = SampledRoad::new(times, values, "kinks").expect("valid road");
    vec![
        Box::new(Step::default()),
        Box::new(Step {
            amplitude: 0.02,
            time: 0.5,
        }),
        Box::new(Step {
            amplitude: -0.01,
            time: 0.000_250_3,
        }),
        Box::new(Sine {
            amplitude: 0.01,
            frequency: 5.0,
        }),
        Box::new(Bump::default()),
        Box::new(IsoRoad::new(IsoClass::C, 20.0, 3).unwrap()),
        Box::new(csv),
    ]
}

#[test]
fn grid_steps_are_the_steps_grid_step_gives() {
    for h in [1e-3, 1.0 / 60.0, 2.5e-4, 7.3e-4] {
        for road in roads() {
            let steps = (3.9 / h) as usize;
            let mut grid = GridSteps::new(road.as_ref(), h, steps);
            let mut k = 0;
            while let Some((t0, t1, step)) = grid.next() {
                assert_eq!(t0.to_bits(), (k as f64 * h).to_bits());
                assert_eq!(t1.to_bits(), ((k + 1) as f64 * h).to_bits());
                let want = GridStep::new(road.as_ref(), t0, t1);
                assert_eq!(*step, want, "{} h = {h}, step {k}", road.describe());
                k += 1;
            }
            assert_eq!(k, steps, "{}: every step", road.describe());
        }
    }
}

/// A solver driven with `advance_grid`, its road memory cleared before every step (a restore
/// does that), takes the general, rollback-safe path every step; `simulate` takes the fast path
/// wherever it can. Their states must agree bit for bit.
#[test]
fn fast_path_is_bit_identical_to_the_general_path() {
    let model = ChangingStiffnessModel::default();
    for kind in [SolverKind::Exact, SolverKind::ExactCubic] {
        for h in [1e-3, 1.0 / 60.0] {
            for road in roads() {
                let road = road.as_ref();
                let steps = (3.0 / h) as usize;
                let opts = RunOptions {
                    t_end: steps as f64 * h,
                    dt: h,
                    solver: kind,
                };
                let fast = simulate(
                    &model.with_damper(C1),
                    road,
                    &opts,
                    DamperControl::Fixed,
                    None,
                )
                .expect("run");
                let mut s = QuarterCarSolver::new(model.with_damper(C1), kind).expect("solver");
                s.settle_on(road.x_left(0.0)).expect("settle");
                s.set_road(road.x(0.0), road.x_dot(0.0)).expect("road");
                for k in 0..steps {
                    let snap = s.snapshot();
                    s.restore(&snap).expect("restore");
                    let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
                    s.advance_grid(road, t0, t1, h).expect("step");
                    let got = s.outputs().values();
                    let want = fast.outputs[k + 1].values();
                    for (i, (a, b)) in got.iter().zip(want).enumerate() {
                        assert_eq!(
                            a.to_bits(),
                            b.to_bits(),
                            "{} {kind:?} h = {h}: output {i} at step {k}: {a} vs {b}",
                            road.describe()
                        );
                    }
                    assert_eq!(s.time().to_bits(), fast.time[k + 1].to_bits());
                    // The run records what the step produced and derives the rest after the
                    // run: the same bits as the solver's own accessors at each step.
                    assert_eq!(s.energy().to_bits(), fast.energy[k + 1].to_bits(), "energy");
                    assert_eq!(s.road().to_bits(), fast.road[k + 1].to_bits(), "road");
                    assert_eq!(s.damper().to_bits(), fast.damper[k + 1].to_bits(), "damper");
                }
            }
        }
    }
}

/// A ramp whose displacement is NaN (refused) after the time it holds.
struct Cliff(f64);

impl Road for Cliff {
    fn x(&self, t: f64) -> f64 {
        if t > self.0 {
            f64::NAN
        } else {
            0.01 * t
        }
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.01
    }
    fn describe(&self) -> String {
        "cliff".into()
    }
}

/// The error the step-by-step solver meets on `road` within `steps` grid steps of `h` from
/// rest (as a run starts), for comparing with a whole run's.
fn stepwise_refusal<M: QuarterCarModel<N> + Clone, const N: usize>(
    model: &M,
    road: &dyn Road,
    h: f64,
    steps: usize,
) -> SolverError {
    let mut s = QuarterCarSolver::new(model.clone(), SolverKind::Exact).expect("solver");
    s.settle_on(road.x_left(0.0)).expect("settle");
    s.set_road(road.x(0.0), road.x_dot(0.0)).expect("road");
    (0..steps)
        .find_map(|k| {
            s.advance_grid(road, k as f64 * h, (k + 1) as f64 * h, h)
                .err()
        })
        .expect("the road is refused")
}

/// A refused step on the fast path changes nothing (a road value outside the domain at t1).
#[test]
fn refused_fast_step_changes_nothing() {
    let model = ChangingStiffnessModel::default();
    let mut s = QuarterCarSolver::new(model.with_damper(C1), SolverKind::Exact).expect("solver");
    let h = 1e-3;
    for k in 0..10 {
        s.advance_grid(&Cliff(0.0105), k as f64 * h, (k + 1) as f64 * h, h)
            .expect("step before the cliff");
    }
    let before = s.snapshot();
    let err = s.advance_grid(&Cliff(0.0105), 10.0 * h, 11.0 * h, h);
    assert!(err.is_err(), "NaN road refused");
    assert_eq!(
        s.snapshot(),
        before,
        "refused step left the solver as it was"
    );
}

/// A run that meets a refused road value on its plain steps fails with the error the
/// step-by-step solver gives at that step, and a trajectory it was run into is left empty.
#[test]
fn a_run_refused_on_its_plain_steps_fails_as_one_step_does() {
    let cliff = Cliff(0.7105);
    let model = ChangingStiffnessModel::default();
    let h = 1e-3;
    let want = stepwise_refusal(&model, &cliff, h, 2000);
    let opts = RunOptions {
        t_end: 2.0,
        dt: h,
        solver: SolverKind::Exact,
    };
    let got = simulate(&model, &cliff, &opts, DamperControl::Fixed, None).expect_err("refused");
    assert_eq!(format!("{got:?}"), format!("{want:?}"));
    let mut traj =
        simulate(&model, &Step::default(), &opts, DamperControl::Fixed, None).expect("a whole run");
    let again =
        suspension::simulate_into(&model, &cliff, &opts, DamperControl::Fixed, None, &mut traj)
            .expect_err("refused");
    assert_eq!(format!("{again:?}"), format!("{got:?}"));
    assert!(traj.time.is_empty() && traj.outputs.is_empty() && traj.energy.is_empty());
}

/// A run reads its road some steps ahead of the state: a road refused at any step, at either
/// side of where those reads begin and end, still fails the run with the error the
/// step-by-step solver gives at that step.
#[test]
fn a_road_refused_anywhere_in_a_read_ahead_fails_at_its_own_step() {
    let model = ChangingStiffnessModel::default();
    let h = 1e-3;
    let opts = RunOptions {
        t_end: 1.5,
        dt: h,
        solver: SolverKind::Exact,
    };
    for step in [1usize, 2, 63, 64, 65, 127, 128, 129, 1023, 1024, 1025, 1100] {
        // x is refused from step `step`'s end on (t1 = (step + 1)·h), fine up to it.
        let cliff = Cliff((step as f64 + 0.5) * h);
        let want = stepwise_refusal(&model, &cliff, h, 1500);
        let got = simulate(&model, &cliff, &opts, DamperControl::Fixed, None).expect_err("refused");
        assert_eq!(
            format!("{got:?}"),
            format!("{want:?}"),
            "refused from step {step}"
        );
        // Up to the step before, the run is the whole run on the road without its cliff.
        let short = RunOptions {
            t_end: step as f64 * h,
            ..opts
        };
        let before = simulate(&model, &cliff, &short, DamperControl::Fixed, None)
            .expect("the steps before the cliff");
        assert_eq!(before.time.len(), step + 1, "refused from step {step}");
    }
}

/// A block of plain steps writes its samples before it tests its states: a state that leaves
/// its domain at any step of a block (an unstable car, a negative spring) still fails the run
/// with the error, and at the time, the step-by-step solver gives, and a run that ends the step
/// before is whole.
#[test]
fn a_state_refused_anywhere_in_a_block_fails_at_its_own_step() {
    let h = 1e-3;
    let opts = RunOptions {
        t_end: 1.5,
        dt: h,
        solver: SolverKind::Exact,
    };
    let road = Sine {
        amplitude: 0.01,
        frequency: 3.0,
    };
    let mut places = std::collections::BTreeSet::new();
    for i in 0..40 {
        // Divergence rates from ~5 to ~50 s⁻¹: the state leaves the domain between steps ~80
        // and ~1,400, at many places in a 64-step block.
        let ks = -2e3 * (1.0 + i as f64 * 0.9).powi(2);
        let unstable = Unchecked(PassiveModel::new(PassiveParams {
            ks,
            ..PassiveParams::default()
        }));
        let got = simulate(&unstable, &road, &opts, DamperControl::Fixed, None);
        let Err(SolverError::NonFinite(t)) = got else {
            continue;
        };
        let want = stepwise_refusal(&unstable, &road, h, 1500);
        assert_eq!(format!("{got:?}"), format!("Err({want:?})"), "ks {ks}");
        let n = (t / h).round() as usize - 1;
        // Step 0 takes the general path; blocks start at step 1, every 64 steps, and again
        // at step 1,024 (a plain run ends at `GridSteps`' 1,024-step block).
        places.insert(if n < 1024 {
            (n - 1) % 64
        } else {
            (n - 1024) % 64
        });
        let before = RunOptions {
            t_end: n as f64 * h,
            ..opts
        };
        let whole = simulate(&unstable, &road, &before, DamperControl::Fixed, None)
            .expect("the steps before the refused one");
        assert_eq!(whole.time.len(), n + 1, "ks {ks}");
    }
    assert!(places.len() >= 20, "refused at block places {places:?}");
    assert!(places.iter().any(|&p| p > 0 && p < 63), "{places:?}");
}

/// The read-ahead's other refusals: a road velocity alone out of its domain, one refused step
/// with good values after it, and a state that leaves its domain a step before a road value
/// refused in the same block (the state's error comes first, as step by step). Blocks of the
/// read-ahead start at step 1 (step 0 takes the general path), then every 64 steps up to a
/// 1,024-step plain run's end.
#[test]
fn read_ahead_refusals_of_velocity_single_steps_and_state_before_road() {
    /// A sine whose value at the end of steps `bad` (x, or ẋ when `velocity`) is refused.
    struct Spikes {
        bad: Vec<usize>,
        velocity: bool,
    }
    impl Road for Spikes {
        fn x(&self, t: f64) -> f64 {
            let hit = self.bad.iter().any(|&n| t == (n as f64 + 1.0) * 1e-3);
            if hit && !self.velocity {
                f64::NAN
            } else {
                0.01 * (9.0 * t).sin()
            }
        }
        fn x_dot(&self, t: f64) -> f64 {
            let hit = self.bad.iter().any(|&n| t == (n as f64 + 1.0) * 1e-3);
            if hit && self.velocity {
                2e4
            } else {
                0.09 * (9.0 * t).cos()
            }
        }
        fn describe(&self) -> String {
            format!("spikes at {:?}", self.bad)
        }
    }
    let h = 1e-3;
    let opts = RunOptions {
        t_end: 1.2,
        dt: h,
        solver: SolverKind::Exact,
    };
    let model = ChangingStiffnessModel::default();
    for velocity in [false, true] {
        for bad in [vec![64], vec![65, 66], vec![130], vec![1100]] {
            let road = Spikes { bad, velocity };
            let want = stepwise_refusal(&model, &road, h, 1200);
            let got =
                simulate(&model, &road, &opts, DamperControl::Fixed, None).expect_err("refused");
            assert_eq!(
                format!("{got:?}"),
                format!("{want:?}"),
                "{}",
                road.describe()
            );
        }
    }
    // An unstable car (negative spring) diverges at some step n inside a block; a road refused
    // at n + 1 or n + 2 (the same block) must not hide the state's error, one at n or before
    // must win over it.
    let unstable = Unchecked(PassiveModel::new(PassiveParams {
        ks: -5e5,
        ..PassiveParams::default()
    }));
    let smooth = Spikes {
        bad: Vec::new(),
        velocity: false,
    };
    let diverged = simulate(&unstable, &smooth, &opts, DamperControl::Fixed, None)
        .expect_err("the unstable car diverges");
    let SolverError::NonFinite(t) = diverged else {
        panic!("{diverged:?}")
    };
    let n = (t / h).round() as usize - 1;
    assert!(n > 2 && n < 1100, "diverges at step {n}");
    for (bad, road_first) in [(n - 1, true), (n, true), (n + 1, false), (n + 2, false)] {
        let road = Spikes {
            bad: vec![bad],
            velocity: false,
        };
        let got =
            simulate(&unstable, &road, &opts, DamperControl::Fixed, None).expect_err("refused");
        assert_eq!(
            matches!(got, SolverError::InvalidRoad(..)),
            road_first,
            "road refused at step {bad}, state at {n}: {got:?}"
        );
    }
}

/// The discretisation cache: the last entry, then any entry, then a new one; when full, the
/// least recently used goes (counted by how often `make` runs).
#[test]
fn discretization_cache_keeps_the_recently_used() {
    use std::cell::Cell;
    use suspension::{DiscretizationCache, ExactDiscretization, QuarterCarModel};
    let lin = ChangingStiffnessModel::default().linear_model(C1);
    let made = Cell::new(0);
    let make = |h: f64| {
        made.set(made.get() + 1);
        ExactDiscretization::<6>::new(&lin.a, &lin.shifted_input(), h)
    };
    let mut cache = DiscretizationCache::<6, 1, u32>::with_capacity(2);
    let mut get = |key: u32| {
        let d = *cache
            .get_or_insert_with(key, || make(1e-3 * f64::from(key)))
            .expect("discretisation");
        assert_eq!(d.h, 1e-3 * f64::from(key), "the entry of key {key}");
    };
    get(1);
    get(2);
    get(1);
    get(1);
    assert_eq!(made.get(), 2, "hits make nothing");
    get(3); // evicts 2, the least recently used
    assert_eq!(made.get(), 3);
    get(1);
    assert_eq!(made.get(), 3, "1 was kept");
    get(2);
    assert_eq!(made.get(), 4, "2 was evicted");
    // A refused discretisation is not cached.
    let mut refusing = DiscretizationCache::<6, 1, u32>::with_capacity(2);
    assert!(refusing
        .get_or_insert_with(9, || ExactDiscretization::new(
            &lin.a,
            &lin.shifted_input(),
            f64::NAN
        ))
        .is_err());
    assert!(refusing.is_empty());
}

/// A tabulated ISO road is the road itself on the grid (bit for bit, so the study's runs equal
/// `simulate --road iso:…`), a cubic Hermite between nodes (O(h⁴): measured 1.33e-6 of the
/// road's peak at 1 ms — its 57 Hz components are 2.8 nodes a period —, bound 2e-6), and gives the slack tyre's airborne share to 0.1 % of the
/// run (measured below).
#[test]
fn grid_sampled_road_is_the_road_on_the_grid() {
    use suspension::lift_off::{simulate_with_contact, TireContact};
    use suspension::road::GridSampled;
    let iso = IsoRoad::new(IsoClass::C, 20.0, 1).unwrap();
    let h = 1e-3;
    let n = 4000;
    let tab = GridSampled::new(&iso, h, n + 2).expect("tabulated");
    let mut peak = 0.0f64;
    let mut worst = 0.0f64;
    for k in 0..=n {
        let t = k as f64 * h;
        let (a, b) = (tab.x_and_x_dot(t), iso.x_and_x_dot(t));
        assert_eq!(a.0.to_bits(), b.0.to_bits(), "x at node {k}");
        assert_eq!(a.1.to_bits(), b.1.to_bits(), "ẋ at node {k}");
        assert_eq!(tab.x(t).to_bits(), iso.x(t).to_bits());
        peak = peak.max(b.0.abs());
        let mid = t + 0.37 * h;
        worst = worst.max((tab.x(mid) - iso.x(mid)).abs());
    }
    assert!(
        worst <= 2e-6 * peak,
        "between nodes: {:e} of peak",
        worst / peak
    );
    let model = ChangingStiffnessModel::default();
    let opts = RunOptions {
        t_end: n as f64 * h,
        dt: h,
        solver: SolverKind::Exact,
    };
    let run = |road: &dyn Road, contact| {
        simulate_with_contact(
            &model.with_damper(C1),
            road,
            &opts,
            DamperControl::Fixed,
            contact,
        )
        .expect("run")
    };
    let (a, b) = (
        run(&tab, TireContact::Bonded),
        run(&iso, TireContact::Bonded),
    );
    for (x, y) in a.outputs.iter().zip(&b.outputs) {
        let bits = |o: &suspension::Outputs| o.values().map(f64::to_bits);
        assert_eq!(bits(x), bits(y), "bonded runs bit for bit");
    }
    let share = |t: &suspension::Trajectory| {
        t.airborne.iter().filter(|a| **a).count() as f64 / t.airborne.len() as f64
    };
    let (a, b) = (run(&tab, TireContact::Slack), run(&iso, TireContact::Slack));
    let (sa, sb) = (share(&a), share(&b));
    eprintln!("slack airborne share: tabulated {sa}, smooth {sb}");
    assert!(sb > 0.05, "the slack wheel does fly on this road: {sb}");
    assert!((sa - sb).abs() <= 1e-3, "airborne share {sa} vs {sb}");
}

/// A grid step must be one: both ends times (|t| ≤ 1e9 s) and t1 − t0 equal to the nominal h
/// up to 1e-6·h and t1's rounding. [0, 1e300] at h = 1 ms (which used to take one 1 ms step
/// and call the time 1e300), a span of 2·h, NaN or infinite ends are refused with
/// `InvalidStep(t1 − t0)` by the quarter car and the full car alike, and change nothing; the
/// rounding of (k + 1)·h − k·h far out on the grid is accepted.
#[test]
fn grid_steps_that_are_not_one_step_are_refused() {
    use suspension::full_car::{FullCarModel, FullCarParams, FullCarRoads, FullCarSolver};
    use suspension::SolverError;
    let h = 1e-3;
    let bad = [
        (0.0, 1e300),
        (0.0, 2.0 * h),
        (0.0, 0.5 * h),
        (1e300, 1e300 + h),
        (2e9, 2e9 + h),
        (f64::NAN, h),
        (0.0, f64::INFINITY),
    ];
    let road = Step::default();
    let model = ChangingStiffnessModel::default();
    let mut s = QuarterCarSolver::new(model.with_damper(C1), SolverKind::Exact).expect("solver");
    s.advance_grid(&road, 0.0, h, h).expect("a step");
    let p = FullCarParams::default();
    let roads = FullCarRoads::new(&p, &road, &road, 20.0).expect("roads");
    let mut f = FullCarSolver::new(FullCarModel::new(p).expect("model")).expect("solver");
    f.advance_grid(&roads, 0.0, h, h).expect("a step");
    let (before, before_full) = (s.snapshot(), f.snapshot());
    for (t0, t1) in bad {
        let want = (t1 - t0).to_bits();
        match s.advance_grid(&road, t0, t1, h) {
            Err(SolverError::InvalidStep(g)) => assert_eq!(g.to_bits(), want, "[{t0}, {t1}]"),
            r => panic!("quarter car [{t0}, {t1}]: {r:?}"),
        }
        match f.advance_grid(&roads, t0, t1, h) {
            Err(SolverError::InvalidStep(g)) => assert_eq!(g.to_bits(), want, "[{t0}, {t1}]"),
            r => panic!("full car [{t0}, {t1}]: {r:?}"),
        }
    }
    assert_eq!(s.snapshot(), before);
    assert_eq!(f.snapshot(), before_full);
    // The 10⁷-th step of a 1 ms grid: t1 − t0 = h to rounding of 1e4 s, accepted.
    let k = 1e7;
    s.advance_grid(&road, k * h, (k + 1.0) * h, h)
        .expect("far out on the grid");
    f.advance_grid(&roads, k * h, (k + 1.0) * h, h)
        .expect("far out on the grid");
}

/// The one grid-cut mechanism: [`GridCuts`] over one input without lag is the quarter car's
/// [`GridStep`] written as cuts (a start cut where a breakpoint snapped onto t0, one cut per
/// breakpoint inside, the end t1 last with the left/right read times where one snapped onto
/// t1), on roads with breakpoints on, near and between nodes. Exact equality: same numbers.
#[test]
fn one_input_grid_cuts_are_the_grid_step() {
    let mut gc = GridCuts::<1>::new();
    let mut checked_inside = 0;
    for h in [1e-3, 1.0 / 60.0, 2.5e-4, 7.3e-4] {
        for road in roads() {
            let road = road.as_ref();
            for k in 0..(2.0 / h) as usize {
                let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
                let step = GridStep::new(road, t0, t1);
                let mut want = Vec::new();
                if step.start != t0 {
                    want.push(Cut {
                        car: t0,
                        at: [Some((step.start, step.start))],
                    });
                }
                for &b in &step.cuts {
                    want.push(Cut {
                        car: b,
                        at: [Some((b, b))],
                    });
                }
                want.push(Cut {
                    car: t1,
                    at: [step
                        .end_is_breakpoint
                        .then_some((step.end, step.end_sample))],
                });
                // Cuts closer than the snap merge (GridStep keeps both); none of these roads
                // has two breakpoints that close.
                let got = gc.fill([road], [0.0], t0, t1);
                assert_eq!(got, &want[..], "{} h = {h}, step {k}", road.describe());
                checked_inside += step.cuts.len();
            }
        }
    }
    assert!(
        checked_inside > 1000,
        "breakpoints inside steps were exercised"
    );
}

/// Two inputs, the second a lag later: a breakpoint of either splits the step at its solver
/// time, and two within the snap of each other are one cut at the later time carrying both.
#[test]
fn grid_cuts_merge_inputs_and_apply_the_lag() {
    let h = 1e-3;
    let a = Step {
        amplitude: 0.01,
        time: 0.000_25,
    };
    let lag = 0.5e-4;
    let mut gc = GridCuts::<2>::new();
    let got = gc.fill([&a, &a], [0.0, lag], 0.0, h).to_vec();
    assert_eq!(got.len(), 3);
    assert_eq!(got[0].car, 0.000_25);
    assert_eq!(got[0].at, [Some((0.000_25, 0.000_25)), None]);
    assert_eq!(got[1].car, (0.000_25f64 + lag).clamp(0.0, h));
    assert_eq!(got[1].at, [None, Some((0.000_25, 0.000_25))]);
    assert_eq!(
        got[2],
        Cut {
            car: h,
            at: [None, None]
        }
    );
    // A lag under the snap (1e-6·h): one cut, at the later time, with both inputs' breakpoint.
    let got = gc.fill([&a, &a], [0.0, 0.4e-9], 0.0, h).to_vec();
    assert_eq!(got.len(), 2);
    assert_eq!(got[0].car, 0.000_25 + 0.4e-9);
    assert_eq!(got[0].at, [Some((0.000_25, 0.000_25)); 2]);
}

/// `advance` and `advance_grid` (compiled for AVX2 where the processor has it) take the bits of
/// the plain kernel `ExactDiscretization::step` looped here (compiled for this test's baseline
/// instruction set): every state of 3,000 steps over a step, a ramp and a sine, for both
/// models, both calls.
#[test]
fn advance_takes_the_kernels_bits() {
    fn check<M: QuarterCarModel<N> + Clone, const N: usize>(model: M) {
        use suspension::ExactDiscretization;
        let h = 1e-3;
        let x: Vec<f64> = (0..=3000)
            .map(|k| {
                let t = k as f64 * h;
                let step = if k >= 10 { 0.01 } else { 0.0 };
                step + 0.02 * t + 0.005 * (9.0 * t).sin()
            })
            .collect();
        let times: Vec<f64> = (0..=3000).map(|k| k as f64 * h).collect();
        let road = SampledRoad::new(times, x.clone(), "test").unwrap();
        let mut by_advance = QuarterCarSolver::new(model.clone(), SolverKind::Exact).unwrap();
        let mut by_grid = QuarterCarSolver::new(model.clone(), SolverKind::Exact).unwrap();
        let lin = model.linear_model(by_advance.damper());
        let d = ExactDiscretization::<N>::new(&lin.a, &lin.shifted_input(), h).unwrap();
        let mut q = nalgebra::SVector::<f64, N>::zeros();
        for k in 0..3000 {
            q = d.step(&q, x[k], x[k + 1]);
            by_advance.advance(h, x[k + 1], 0.0).unwrap();
            let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
            by_grid.advance_grid(&road, t0, t1, h).unwrap();
            let want = lin.physical_state(&q, x[k + 1]);
            for (name, got) in [("advance", by_advance.state()), ("grid", by_grid.state())] {
                for i in 0..N {
                    assert_eq!(
                        got[i].to_bits(),
                        want[i].to_bits(),
                        "{name}, step {k}, s{i}"
                    );
                }
            }
        }
    }
    check(ChangingStiffnessModel::default());
    check(PassiveModel::new(PassiveParams::default()));
}
