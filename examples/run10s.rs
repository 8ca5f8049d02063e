//! Runs the 10 s, 1 kHz step run of `benches/solver.rs` (`run_10s_step/exact_1ms`) N times,
//! for `perf stat` and `valgrind --tool=callgrind` (instructions and page faults per run).
//! `cargo run --release --example run10s -- N [MODE]`, MODE one of: `fresh` (default) what the
//! bench does (a new trajectory each run, then its `z` series); `new` a new trajectory each
//! run, one value read (no `z` copy); `into` into one reused trajectory; and the bench's
//! `batch_8_runs_10s_1khz` cases (8 dampers, one step road), N times each: `x8_kept`
//! (8 × `simulate`), `batch_kept` (`simulate_batch`), `x8_peak_z` (8 × `simulate`, then the
//! peak |z| of each), `batch_peak_z` (`run_batch` to the peak |z|); and the bench's
//! `kernel_vs_library` pair per step: `advance` (10,000 `QuarterCarSolver::advance` calls of
//! 1 ms) and `kernel` (10,000 dependent `ExactDiscretization::step`s).
use suspension::batch::LANES;
use suspension::road::{Road, Step};
use suspension::{
    run_batch, simulate, simulate_batch, simulate_into, BatchCase, ChangingStiffnessModel,
    DamperControl, ExactDiscretization, QuarterCarModel, QuarterCarSolver, RunOptions, SolverKind,
    Trajectory,
};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let mode = args.next().unwrap_or_else(|| "fresh".into());
    let model = ChangingStiffnessModel::default();
    let opts = RunOptions {
        t_end: 10.0,
        dt: 1e-3,
        ..RunOptions::default()
    };
    let road = Step::default();
    // The bench's batch: 8 dampers on one road.
    let cases: Vec<_> = (0..LANES)
        .map(|i| BatchCase {
            model: model.with_damper(330.0 + 230.0 * i as f64),
            road: &road as &dyn Road,
        })
        .collect();
    let peak_z = |t: &Trajectory| t.outputs.iter().fold(0.0f64, |m, o| m.max(o.z.abs()));
    let mut sum = 0.0;
    let mut traj = Trajectory::default();
    let mut solver = QuarterCarSolver::new(model.with_damper(1500.0), SolverKind::Exact).unwrap();
    let lin = model.with_damper(1500.0).linear_model(1500.0);
    let kernel = ExactDiscretization::<6>::new(&lin.a, &lin.shifted_input(), 1e-3).unwrap();
    for _ in 0..n {
        match mode.as_str() {
            "fresh" => {
                let traj = simulate(&model, &road, &opts, DamperControl::Fixed, None).expect("run");
                sum += traj.series("z")[5000];
            }
            "new" => {
                let traj = simulate(&model, &road, &opts, DamperControl::Fixed, None).expect("run");
                sum += traj.outputs[5000].z;
            }
            "into" => {
                simulate_into(&model, &road, &opts, DamperControl::Fixed, None, &mut traj)
                    .expect("run");
                sum += traj.outputs[5000].z;
            }
            "x8_kept" => {
                for c in &cases {
                    let t = simulate(&c.model, c.road, &opts, DamperControl::Fixed, None);
                    sum += t.expect("run").outputs[5000].z;
                }
            }
            "batch_kept" => {
                for t in simulate_batch(&cases, &opts) {
                    sum += t.expect("run").outputs[5000].z;
                }
            }
            "x8_peak_z" => {
                for c in &cases {
                    let t = simulate(&c.model, c.road, &opts, DamperControl::Fixed, None);
                    sum += peak_z(&t.expect("run"));
                }
            }
            "batch_peak_z" => {
                let mut peak = [0.0f64; LANES];
                let r = run_batch(&cases, &opts, |k, s| {
                    peak[k] = peak[k].max(s.outputs.z.abs())
                });
                assert!(r.iter().all(Result::is_ok));
                sum += peak.iter().sum::<f64>();
            }
            "advance" => {
                solver.reset();
                for k in 0..10_000 {
                    let x = if k >= 100 { 0.01 } else { 0.0 };
                    solver
                        .advance(std::hint::black_box(1e-3), x, 0.0)
                        .expect("step");
                }
                sum += solver.road();
            }
            "kernel" => {
                let mut q = nalgebra::SVector::<f64, 6>::zeros();
                let mut x0 = 0.0;
                for k in 0..10_000 {
                    let x1 = if k >= 100 { 0.01 } else { 0.0 };
                    q = kernel.step(std::hint::black_box(&q), x0, x1);
                    x0 = x1;
                }
                sum += q[0];
            }
            other => panic!("unknown mode {other}"),
        }
    }
    println!("{sum}");
}
