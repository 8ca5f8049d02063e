//! The batched runs (`simulate_batch`, `LaneKernel`) against the one-run path they must
//! reproduce: every sample of every series bit for bit, errors included, for cases that differ
//! in parameters, damper and road (breakpoints on, near and inside steps), in full and partial
//! batches.

use nalgebra::SVector;
use suspension::batch::{LaneKernel, LANES};
use suspension::road::{Bump, IsoClass, IsoRoad, Road, SampledRoad, Sine, Step};
use suspension::{
    c1_for_openings, simulate, simulate_batch, BatchCase, ChangingStiffnessModel,
    ChangingStiffnessParams, DamperControl, ExactDiscretization, PassiveModel, QuarterCarModel,
    RunOptions, SolverError, SolverKind, Trajectory,
};

#[path = "common/nan_road.rs"]
mod nan_road;
use nan_road::NanAfter;
#[path = "common/unchecked.rs"]
mod unchecked;
use unchecked::Unchecked;

fn roads() -> Vec<Box<dyn Road>> {
    let times: Vec<f64> = (0..300).map(|i| i as f64 * 3.7e-3 + 1.1e-4).collect();
    let values: Vec<f64> = (0..300)
        .map(|i| 0.01 * ((i * 7 % 11) as f64 - 5.0) / 5.0)
        .collect();
    vec![
        Box::new(Step::default()),
        Box::new(Sine {
            amplitude: 0.01,
            frequency: 3.0,
        }),
        Box::new(SampledRoad::new(times, values, "kinks").expect("road")),
        Box::new(Bump::default()),
        Box::new(Step {
            amplitude: 0.03,
            time: 0.2501,
        }),
        Box::new(IsoRoad::new(IsoClass::C, 20.0, 7).unwrap()),
    ]
}

fn assert_same(a: &Trajectory, b: &Trajectory, what: &str) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.time), bits(&b.time), "{what}: time");
    assert_eq!(bits(&a.road), bits(&b.road), "{what}: road");
    assert_eq!(bits(&a.damper), bits(&b.damper), "{what}: damper");
    assert_eq!(bits(&a.energy), bits(&b.energy), "{what}: energy");
    assert_eq!(a.airborne, b.airborne, "{what}: airborne");
    assert_eq!(a.outputs.len(), b.outputs.len(), "{what}: samples");
    for (k, (x, y)) in a.outputs.iter().zip(&b.outputs).enumerate() {
        assert_eq!(
            bits(&x.values()),
            bits(&y.values()),
            "{what}: outputs at sample {k}"
        );
    }
}

fn check_against_simulate<M: QuarterCarModel<N> + Clone, const N: usize>(
    cases: &[BatchCase<'_, M>],
    opts: &RunOptions,
) -> usize {
    let batch = simulate_batch(cases, opts);
    assert_eq!(batch.len(), cases.len());
    let mut ok = 0;
    for (k, (got, case)) in batch.iter().zip(cases).enumerate() {
        let want = simulate(&case.model, case.road, opts, DamperControl::Fixed, None);
        let what = format!("case {k} ({})", case.road.describe());
        match (got, &want) {
            (Ok(a), Ok(b)) => {
                assert_same(a, b, &what);
                ok += 1;
            }
            // Debug text: the same variant and values (NaN ≠ NaN under `==`).
            (Err(a), Err(b)) => assert_eq!(format!("{a:?}"), format!("{b:?}"), "{what}: error"),
            _ => panic!(
                "{what}: batch {got:?} but one run {:?}",
                want.as_ref().err()
            ),
        }
    }
    ok
}

#[test]
fn batch_equals_one_run_at_a_time_bit_for_bit() {
    let roads = roads();
    // 3 × 6 = 18 cases: two full batches and a partial one; each differs in k2, m3, c1, road.
    let mut cases = Vec::new();
    for (i, openings) in [2u32, 6, 10].into_iter().enumerate() {
        for (j, road) in roads.iter().enumerate() {
            let params = ChangingStiffnessParams {
                k2: 49050.0 * (1.0 + 0.1 * i as f64),
                m3: 1.0 + 0.5 * j as f64,
                ..ChangingStiffnessParams::default()
            };
            cases.push(BatchCase {
                model: ChangingStiffnessModel::new(params)
                    .with_damper(c1_for_openings(openings).expect("Table 2")),
                road: road.as_ref(),
            });
        }
    }
    for dt in [1e-3, 1.0 / 60.0, 2.5e-4] {
        let opts = RunOptions {
            t_end: 2.0,
            dt,
            solver: SolverKind::Exact,
        };
        assert_eq!(
            check_against_simulate(&cases, &opts),
            cases.len(),
            "dt = {dt}"
        );
        // A batch of one and a batch of LANES + 1.
        check_against_simulate(&cases[..1], &opts);
        check_against_simulate(&cases[..LANES + 1], &opts);
    }
    // The passive car (4 states) too.
    let passive: Vec<_> = roads
        .iter()
        .map(|r| BatchCase {
            model: PassiveModel::default().with_damper(PassiveModel::default().nominal_damper()),
            road: r.as_ref(),
        })
        .collect();
    let opts = RunOptions::default();
    assert_eq!(check_against_simulate(&passive, &opts), passive.len());
    // Other solvers: one by one, still equal.
    for solver in [SolverKind::ExactCubic, SolverKind::Rk4] {
        let opts = RunOptions {
            t_end: 1.0,
            dt: 1e-4,
            solver,
        };
        check_against_simulate(&cases[..3], &opts);
    }
}

/// Refusals are the one-run path's, per case, and do not disturb the other lanes.
#[test]
fn batch_errors_are_per_case_and_match_simulate() {
    struct NanAfter(f64);
    impl Road for NanAfter {
        fn x(&self, t: f64) -> f64 {
            if t > self.0 {
                f64::NAN
            } else {
                0.01
            }
        }
        fn x_dot(&self, _: f64) -> f64 {
            0.0
        }
        fn describe(&self) -> String {
            format!("NaN after {} s", self.0)
        }
    }
    let good = Sine {
        amplitude: 0.01,
        frequency: 2.0,
    };
    let nan_mid = NanAfter(0.3);
    let model = ChangingStiffnessModel::default();
    let stiff = ChangingStiffnessModel::new(ChangingStiffnessParams {
        k2: 1e100,
        ..ChangingStiffnessParams::default()
    });
    let cases = [
        BatchCase {
            model: model.with_damper(1000.0),
            road: &good,
        },
        BatchCase {
            model: model.with_damper(f64::NAN),
            road: &good,
        },
        BatchCase {
            model: model.with_damper(1000.0),
            road: &nan_mid,
        },
        BatchCase {
            model: stiff.with_damper(1000.0),
            road: &good,
        },
        BatchCase {
            model: model.with_damper(-1.0),
            road: &good,
        },
        BatchCase {
            model: model.with_damper(2000.0),
            road: &good,
        },
    ];
    let opts = RunOptions {
        t_end: 1.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    assert_eq!(check_against_simulate(&cases, &opts), 2, "two good cases");
    let r = simulate_batch(&cases, &opts);
    assert!(
        matches!(r[2], Err(SolverError::InvalidRoad(..))),
        "{:?}",
        r[2].as_ref().err()
    );
    // k2 = 1e100 is outside its domain: refused before any work, as by `simulate`.
    assert!(
        matches!(r[3], Err(SolverError::Param(..))),
        "{:?}",
        r[3].as_ref().err()
    );
    // A refused run setting refuses every case.
    let bad = RunOptions {
        dt: f64::NAN,
        ..opts
    };
    assert!(simulate_batch(&cases, &bad).iter().all(|r| r.is_err()));
}

/// The AVX2 and portable builds of the lane step give the scalar step's bits, lane by lane.
#[test]
fn lane_kernel_is_the_scalar_step_in_every_lane() {
    let ds: Vec<ExactDiscretization<6>> = (0..LANES)
        .map(|l| {
            let m = ChangingStiffnessModel::new(ChangingStiffnessParams {
                k1: 5190.0 * (1.0 + 0.05 * l as f64),
                ..ChangingStiffnessParams::default()
            });
            let lin = m.linear_model(330.0 + 200.0 * l as f64);
            ExactDiscretization::new(&lin.a, &lin.shifted_input(), 1e-3 * (1.0 + l as f64))
                .expect("discretisation")
        })
        .collect();
    let fast = LaneKernel::new(&ds);
    eprintln!("AVX2 build in use: {}", fast.uses_avx2());
    for kernel in [fast.clone(), fast.portable()] {
        let mut q = [[0.0; LANES]; 6];
        let mut scalar: Vec<SVector<f64, 6>> = (0..LANES)
            .map(|l| SVector::from_fn(|i, _| 1e-3 * ((i * 3 + l) as f64).sin()))
            .collect();
        for (l, s) in scalar.iter().enumerate() {
            for i in 0..6 {
                q[i][l] = s[i];
            }
        }
        for k in 0..500 {
            let x_a: [f64; LANES] = std::array::from_fn(|l| 0.01 * ((k + l) as f64 * 0.1).cos());
            let x_b: [f64; LANES] =
                std::array::from_fn(|l| 0.01 * ((k + l + 1) as f64 * 0.1).cos());
            kernel.step(&mut q, &x_a, &x_b);
            for (l, s) in scalar.iter_mut().enumerate() {
                *s = ds[l].step(s, x_a[l], x_b[l]);
                for i in 0..6 {
                    assert_eq!(
                        q[i][l].to_bits(),
                        s[i].to_bits(),
                        "lane {l} state {i} step {k}"
                    );
                }
            }
        }
    }
}

/// The sweep returns, in case order, what one-by-one runs give, whatever the thread count.
#[test]
fn sweep_equals_serial_runs_on_any_thread_count() {
    let roads = roads();
    let cases: Vec<_> = (0..21)
        .map(|i| BatchCase {
            model: (ChangingStiffnessModel::new(ChangingStiffnessParams {
                k2: 40000.0 + 1000.0 * i as f64,
                ..ChangingStiffnessParams::default()
            }))
            .with_damper(if i == 5 {
                f64::INFINITY
            } else {
                330.0 + 90.0 * i as f64
            }),
            road: roads[i % roads.len()].as_ref(),
        })
        .collect();
    let opts = RunOptions {
        t_end: 1.5,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    // A summary that sees every sample: the bits of the largest |z| and of the last energy.
    let summarize = |k: usize, t: &Trajectory| {
        let peak = t.outputs.iter().fold(0.0f64, |m, o| m.max(o.z.abs()));
        (
            k,
            peak.to_bits(),
            t.energy.last().expect("samples").to_bits(),
        )
    };
    let serial: Vec<_> = cases
        .iter()
        .enumerate()
        .map(|(k, c)| {
            simulate(&c.model, c.road, &opts, DamperControl::Fixed, None).map(|t| summarize(k, &t))
        })
        .collect();
    assert!(serial[5].is_err() && serial.iter().filter(|r| r.is_ok()).count() == 20);
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let got = pool.install(|| suspension::sweep(&cases, &opts, summarize));
        assert_eq!(got.len(), serial.len());
        for (k, (a, b)) in got.iter().zip(&serial).enumerate() {
            match (a, b) {
                (Ok(a), Ok(b)) => assert_eq!(a, b, "case {k}, {threads} threads"),
                (Err(a), Err(b)) => assert_eq!(format!("{a:?}"), format!("{b:?}")),
                _ => panic!("case {k}: {a:?} vs {b:?}"),
            }
        }
    }
}

/// Lanes on one road object read it once per step (a batch over one road costs one road's
/// reads), with every sample still the one-run path's, bit for bit: a shared road refused
/// part-way ends both its lanes there, and two zero-sized roads of different types (which
/// may share an address) are two roads.
#[test]
fn lanes_on_one_road_share_its_reads_and_match_simulate() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    /// [`NanAfter`] with its reads of x counted.
    struct Counted {
        reads: AtomicUsize,
        road: NanAfter,
    }
    impl Road for Counted {
        fn x(&self, t: f64) -> f64 {
            self.reads.fetch_add(1, Ordering::Relaxed);
            self.road.x(t)
        }
        fn x_dot(&self, t: f64) -> f64 {
            self.road.x_dot(t)
        }
        fn describe(&self) -> String {
            format!("counted {}", self.road.describe())
        }
    }
    let counted = |nan_after: f64| Counted {
        reads: AtomicUsize::new(0),
        road: NanAfter(nan_after),
    };
    struct Up;
    impl Road for Up {
        fn x(&self, _: f64) -> f64 {
            0.01
        }
        fn x_dot(&self, _: f64) -> f64 {
            0.0
        }
        fn describe(&self) -> String {
            "up".into()
        }
    }
    struct Down;
    impl Road for Down {
        fn x(&self, _: f64) -> f64 {
            -0.01
        }
        fn x_dot(&self, _: f64) -> f64 {
            0.0
        }
        fn describe(&self) -> String {
            "down".into()
        }
    }
    let opts = RunOptions {
        t_end: 1.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let model = ChangingStiffnessModel::default();
    let damper = |l: usize| model.with_damper(330.0 + 230.0 * l as f64);
    // Reads: LANES lanes on one road, against LANES roads of one lane each.
    let shared = counted(f64::INFINITY);
    let cases: Vec<_> = (0..LANES)
        .map(|l| BatchCase {
            model: damper(l),
            road: &shared as &dyn Road,
        })
        .collect();
    assert_eq!(check_against_simulate(&cases, &opts), LANES);
    let own: Vec<_> = (0..LANES).map(|_| counted(f64::INFINITY)).collect();
    let cases: Vec<_> = own
        .iter()
        .enumerate()
        .map(|(l, r)| BatchCase {
            model: damper(l),
            road: r as &dyn Road,
        })
        .collect();
    // Counts from the batch alone (the check also runs `simulate` on each road).
    for r in &own {
        r.reads.store(0, Ordering::Relaxed);
    }
    shared.reads.store(0, Ordering::Relaxed);
    let shared_cases: Vec<_> = (0..LANES)
        .map(|l| BatchCase {
            model: damper(l),
            road: &shared as &dyn Road,
        })
        .collect();
    assert!(simulate_batch(&shared_cases, &opts)
        .iter()
        .all(|r| r.is_ok()));
    assert!(simulate_batch(&cases, &opts).iter().all(|r| r.is_ok()));
    let one = shared.reads.load(Ordering::Relaxed);
    let apart: usize = own.iter().map(|r| r.reads.load(Ordering::Relaxed)).sum();
    // 1,000 steps: one read of x a step in the plain blocks, a few more at the start.
    assert!(one < 1100, "one shared road read {one} times");
    assert!(apart >= LANES * 1000, "{apart} reads of {LANES} roads");
    // A shared road refused part-way, beside lanes on other roads and the two ZST roads.
    let cliff = counted(0.4321);
    let other = Sine {
        amplitude: 0.01,
        frequency: 2.0,
    };
    let roads: [&dyn Road; LANES + 2] = [
        &other, &cliff, &Up, &other, &Down, &cliff, &Up, &Down, &cliff, &other,
    ];
    let cases: Vec<_> = roads
        .iter()
        .enumerate()
        .map(|(l, &road)| BatchCase {
            model: damper(l % LANES),
            road,
        })
        .collect();
    assert_eq!(
        check_against_simulate(&cases, &opts),
        7,
        "the three on the cliff refused"
    );
    let r = simulate_batch(&cases, &opts);
    for l in [1, 5, 8] {
        assert!(
            matches!(r[l], Err(SolverError::InvalidRoad(..))),
            "{:?}",
            r[l]
        );
    }
    // A shared road whose first lane ends part-way (its car diverges) or at the start (its
    // damper is refused): the lanes after it on that road read it themselves.
    let stable = Unchecked(PassiveModel::default());
    let unstable = Unchecked(PassiveModel::new(suspension::PassiveParams {
        ks: -5e5,
        ..suspension::PassiveParams::default()
    }));
    let cases: Vec<_> = [
        (unstable, &other as &dyn Road),
        (stable.with_damper(-1.0), &Up),
        (stable, &other),
        (stable.with_damper(900.0), &Up),
        (stable.with_damper(2500.0), &other),
    ]
    .into_iter()
    .map(|(model, road)| BatchCase { model, road })
    .collect();
    assert_eq!(
        check_against_simulate(&cases, &opts),
        3,
        "one diverges, one refused"
    );
    let r = simulate_batch(&cases, &opts);
    assert!(
        matches!(r[0], Err(SolverError::NonFinite(..))),
        "{:?}",
        r[0]
    );
    assert!(
        matches!(r[1], Err(SolverError::InvalidDamper(..))),
        "{:?}",
        r[1]
    );
}
