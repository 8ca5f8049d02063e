//! Cost of the exact step against RK4: one step, and a 10 s run at 1 kHz, against RK4 at the
//! same step and at the step RK4 needs for the same accuracy (found at start-up and printed).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::time::Duration;
use suspension::road::{Road, Sine, Step};
use suspension::solver::QuarterCarSolver;
use suspension::{
    simulate, simulate_into, ChangingStiffnessModel, DamperControl, RunOptions, SolverKind,
    Trajectory,
};

const C1: f64 = 2239.2128;

fn run(kind: SolverKind, dt: f64, t_end: f64, road: &dyn Road) -> Vec<f64> {
    let model = ChangingStiffnessModel::default();
    simulate(
        &model.with_damper(C1),
        road,
        &RunOptions {
            t_end,
            dt,
            solver: kind,
        },
        DamperControl::Fixed,
        None,
    )
    .unwrap()
    .series("z")
}

/// Max |z − z_ref| on the common 1 ms grid.
fn error(z: &[f64], dt: f64, reference: &[f64], ref_dt: f64) -> f64 {
    let every = (1e-3 / dt).round() as usize;
    let ref_every = (1e-3 / ref_dt).round() as usize;
    z.iter()
        .step_by(every)
        .zip(reference.iter().step_by(ref_every))
        .fold(0.0, |m, (a, b)| m.max((a - b).abs()))
}

/// The largest RK4 step (1 ms halved repeatedly) whose error over `road` is at most `target`
/// (or the better exact solver's own error at 1 ms, whichever is larger); printed with the errors.
fn matched_rk4_step(road: &dyn Road, target: f64) -> f64 {
    let t_end = 2.0;
    let ref_dt = 1e-6;
    let reference = run(SolverKind::Rk4, ref_dt, t_end, road);
    let exact = error(
        &run(SolverKind::Exact, 1e-3, t_end, road),
        1e-3,
        &reference,
        ref_dt,
    );
    let cubic = error(
        &run(SolverKind::ExactCubic, 1e-3, t_end, road),
        1e-3,
        &reference,
        ref_dt,
    );
    let goal = target.max(exact.min(cubic));
    let mut dt = 1e-3;
    let mut e = error(
        &run(SolverKind::Rk4, dt, t_end, road),
        dt,
        &reference,
        ref_dt,
    );
    let rk4_1ms = e;
    while (e > goal || e.is_nan()) && dt > 2e-6 {
        dt /= 2.0;
        e = error(
            &run(SolverKind::Rk4, dt, t_end, road),
            dt,
            &reference,
            ref_dt,
        );
    }
    eprintln!(
        "{}: max |z error| over 2 s vs RK4 at 1 µs: exact @1 ms {exact:.3e} m, exact-cubic \
         @1 ms {cubic:.3e} m, RK4 @1 ms {rk4_1ms:.3e} m; RK4 reaches {goal:.1e} m at {:.4} ms \
         ({e:.3e} m)",
        road.describe(),
        dt * 1e3
    );
    dt
}

/// The library's step against its own floor, in one run: the bare kernel Φq + Γ0·u_a +
/// Γ1·(u_b − u_a) on a cached discretisation, `QuarterCarSolver::advance`, `advance_grid` on an
/// ISO road (road evaluation, breakpoint search), and a whole 10 s, 1 kHz run with all outputs.
fn kernel_vs_library(c: &mut Criterion) {
    use suspension::road::{IsoClass, IsoRoad};
    use suspension::{ExactDiscretization, QuarterCarModel};
    let model = ChangingStiffnessModel::default();
    let lin = model.linear_model(C1);
    let d = ExactDiscretization::<6>::new(&lin.a, &lin.shifted_input(), 1e-3).unwrap();
    let mut group = c.benchmark_group("kernel_vs_library");
    let mut q = nalgebra::SVector::<f64, 6>::zeros();
    let mut x = 0.0;
    group.bench_function("kernel", |b| {
        b.iter(|| {
            x = if x == 0.0 { 1e-3 } else { 0.0 };
            q = d.step(black_box(&q), 0.0, black_box(x));
        })
    });
    // The same kernel over a whole run's 10,000 dependent steps (road values from an array),
    // without a per-step `black_box` of the state: the floor a 10 s, 1 kHz run is held to.
    let road_x: Vec<f64> = (0..10_001)
        .map(|k| if k >= 100 { 0.01 } else { 0.0 })
        .collect();
    group.bench_function("kernel_10k_steps", |b| {
        b.iter(|| {
            let mut q = nalgebra::SVector::<f64, 6>::zeros();
            for w in black_box(&road_x).windows(2) {
                q = d.step(&q, w[0], w[1]);
            }
            black_box(q)
        })
    });
    let mut s = QuarterCarSolver::new(model.with_damper(C1), SolverKind::Exact).unwrap();
    group.bench_function("solver_advance", |b| {
        b.iter(|| {
            x = if x == 0.0 { 1e-3 } else { 0.0 };
            s.advance(black_box(1e-3), black_box(x), 0.0).unwrap();
        })
    });
    let road = IsoRoad::new(IsoClass::C, 20.0, 1).unwrap();
    let mut g = QuarterCarSolver::new(model.with_damper(C1), SolverKind::Exact).unwrap();
    let mut k = 0u64;
    group.bench_function("solver_advance_grid_iso", |b| {
        b.iter(|| {
            let t0 = (k % 10_000) as f64 * 1e-3;
            if k % 10_000 == 0 {
                g.reset();
            }
            g.advance_grid(&road, t0, t0 + 1e-3, 1e-3).unwrap();
            k += 1;
        })
    });
    group.finish();
    let mut group = c.benchmark_group("run_10s_iso_c_20ms");
    group.sample_size(20);
    group.bench_function("simulate_exact_1ms_all_outputs", |b| {
        b.iter(|| run(SolverKind::Exact, 1e-3, 10.0, &road))
    });
    group.finish();
}

/// One evaluation of an ISO 8608 road (x and ẋ, 2,000 sinusoids): the road's vectorised sum
/// against the direct sum with the standard library's `sin_cos` over the same components, same
/// run.
fn iso_road_evaluation(c: &mut Criterion) {
    use suspension::road::{IsoClass, IsoRoad};
    let road = IsoRoad::new(IsoClass::C, 20.0, 1).unwrap();
    let comps: Vec<_> = road.components().collect();
    let mut group = c.benchmark_group("iso_road_x_and_x_dot");
    let mut k = 0u64;
    group.bench_function("direct_std_sin_cos", |b| {
        b.iter(|| {
            k += 1;
            let t = black_box((k % 10_000) as f64 * 1e-3);
            let (mut x, mut v) = (0.0, 0.0);
            for (a, w, p) in &comps {
                let (s, c) = (w * t + p).sin_cos();
                x += a * c;
                v -= a * w * s;
            }
            (x, v)
        })
    });
    group.bench_function("vectorised", |b| {
        b.iter(|| {
            k += 1;
            road.x_and_x_dot(black_box((k % 10_000) as f64 * 1e-3))
        })
    });
    group.finish();
}

fn bench(c: &mut Criterion) {
    let model = ChangingStiffnessModel::default();
    let mut group = c.benchmark_group("one_step_1ms");
    for (name, kind) in [
        ("exact", SolverKind::Exact),
        ("exact_cubic", SolverKind::ExactCubic),
        ("rk4", SolverKind::Rk4),
    ] {
        let mut s = QuarterCarSolver::new(model.with_damper(C1), kind).unwrap();
        s.advance(1e-3, 0.01, 0.0).unwrap(); // fill the cache outside the timing
        let mut x = 0.0;
        group.bench_function(name, |b| {
            b.iter(|| {
                x = if x == 0.0 { 1e-3 } else { 0.0 };
                s.advance(black_box(1e-3), black_box(x), 0.0).unwrap();
            })
        });
    }
    group.finish();

    // The step: the first-order hold is exact, so the exact solver's error is rounding only;
    // RK4 is asked for 1e-9 of the step height. The sine: the hold's interpolation of the road
    // is the exact solvers' only error (O(dt²) linear, O(dt⁴) cubic); RK4 is asked to match
    // the cubic one.
    let roads: [(&str, Box<dyn Road>, f64); 2] = [
        ("run_10s_step", Box::new(Step::default()), 1e-11),
        (
            "run_10s_sine_5hz",
            Box::new(Sine {
                amplitude: 0.01,
                frequency: 5.0,
            }),
            0.0,
        ),
    ];
    for (group_name, road, target) in roads {
        let matched = matched_rk4_step(road.as_ref(), target);
        let mut group = c.benchmark_group(group_name);
        group.sample_size(10);
        group.bench_function("exact_1ms", |b| {
            b.iter(|| run(SolverKind::Exact, 1e-3, 10.0, road.as_ref()))
        });
        // The same run without the `z` copy (a new trajectory each run), and into one
        // trajectory reused across runs (`simulate_into`: no allocation, no first touch).
        let opts = RunOptions {
            t_end: 10.0,
            dt: 1e-3,
            solver: SolverKind::Exact,
        };
        let model = ChangingStiffnessModel::default().with_damper(C1);
        group.bench_function("exact_1ms_new_trajectory", |b| {
            b.iter(|| simulate(&model, road.as_ref(), &opts, DamperControl::Fixed, None).unwrap())
        });
        let mut traj = Trajectory::default();
        group.bench_function("exact_1ms_into_trajectory", |b| {
            b.iter(|| {
                simulate_into(
                    &model,
                    road.as_ref(),
                    &opts,
                    DamperControl::Fixed,
                    None,
                    &mut traj,
                )
                .unwrap();
                black_box(traj.outputs.len())
            })
        });
        group.bench_function("exact_cubic_1ms", |b| {
            b.iter(|| run(SolverKind::ExactCubic, 1e-3, 10.0, road.as_ref()))
        });
        group.bench_function("rk4_1ms", |b| {
            b.iter(|| run(SolverKind::Rk4, 1e-3, 10.0, road.as_ref()))
        });
        group.bench_function(format!("rk4_matched_{:.4}ms", matched * 1e3), |b| {
            b.iter(|| run(SolverKind::Rk4, matched, 10.0, road.as_ref()))
        });
        group.finish();
    }
}

/// Batched and parallel runs against one at a time, same run: the lane kernel (8 runs per step)
/// against 8 scalar kernel steps; 8 runs kept whole (`simulate_batch` vs 8 × `simulate`) and
/// reduced to a summary (`run_batch` vs 8 × `simulate` then the summary); a sweep of 64 runs on
/// 1 and 2 threads (the machine's cores).
fn batch_and_sweep(c: &mut Criterion) {
    use suspension::batch::{LaneKernel, LANES};
    use suspension::{run_batch, simulate_batch, BatchCase, ExactDiscretization, QuarterCarModel};
    let model = ChangingStiffnessModel::default();
    let lin = model.linear_model(C1);
    let d = ExactDiscretization::<6>::new(&lin.a, &lin.shifted_input(), 1e-3).unwrap();
    let lanes = LaneKernel::new(&vec![d; LANES]);
    let portable = lanes.clone().portable();
    eprintln!("lane kernel: AVX2 build in use: {}", lanes.uses_avx2());
    let mut group = c.benchmark_group("batch_kernel_8_runs_one_step");
    let mut q = [[0.0; LANES]; 6];
    let (xa, xb) = ([0.0; LANES], [1e-3; LANES]);
    group.bench_function("scalar_kernel_x8", |b| {
        let mut qs = [nalgebra::SVector::<f64, 6>::zeros(); LANES];
        b.iter(|| {
            for q in qs.iter_mut() {
                *q = d.step(black_box(q), 0.0, black_box(1e-3));
            }
        })
    });
    group.bench_function("lane_kernel", |b| {
        b.iter(|| lanes.step(black_box(&mut q), black_box(&xa), black_box(&xb)))
    });
    group.bench_function("lane_kernel_portable", |b| {
        b.iter(|| portable.step(black_box(&mut q), black_box(&xa), black_box(&xb)))
    });
    group.finish();

    let road = Step::default();
    let opts = RunOptions {
        t_end: 10.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let cases: Vec<_> = (0..LANES)
        .map(|i| BatchCase {
            model: model.with_damper(330.0 + 230.0 * i as f64),
            road: &road as &dyn Road,
        })
        .collect();
    let one_by_one = |cases: &[BatchCase<'_, ChangingStiffnessModel>]| -> Vec<_> {
        cases
            .iter()
            .map(|c| simulate(&c.model, c.road, &opts, DamperControl::Fixed, None))
            .collect()
    };
    let peak_z =
        |t: &suspension::Trajectory| t.outputs.iter().fold(0.0f64, |m, o| m.max(o.z.abs()));
    let mut group = c.benchmark_group("batch_8_runs_10s_1khz");
    group.sample_size(10);
    group.bench_function("simulate_x8_kept", |b| b.iter(|| one_by_one(&cases)));
    group.bench_function("simulate_batch_kept", |b| {
        b.iter(|| simulate_batch(&cases, &opts))
    });
    group.bench_function("simulate_x8_peak_z", |b| {
        b.iter(|| {
            cases
                .iter()
                .map(|c| {
                    let t = simulate(&c.model, c.road, &opts, DamperControl::Fixed, None).unwrap();
                    peak_z(&t)
                })
                .collect::<Vec<_>>()
        })
    });
    group.bench_function("run_batch_peak_z", |b| {
        b.iter(|| {
            let mut peak = [0.0f64; LANES];
            run_batch(&cases, &opts, |k, s| {
                peak[k] = peak[k].max(s.outputs.z.abs())
            });
            peak
        })
    });
    group.finish();

    let many: Vec<_> = (0..64)
        .map(|i| BatchCase {
            model: model.with_damper(330.0 + 30.0 * i as f64),
            road: &road as &dyn Road,
        })
        .collect();
    let mut group = c.benchmark_group("sweep_64_runs_10s_1khz");
    group.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        group.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| pool.install(|| suspension::sweep(&many, &opts, |_, t| peak_z(t))))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = kernel_vs_library, iso_road_evaluation, batch_and_sweep, bench
}
criterion_main!(benches);
