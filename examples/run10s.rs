//! Runs the 10 s, 1 kHz step run of `benches/solver.rs` (`run_10s_step/exact_1ms`) N times,
//! for `perf stat` and `valgrind --tool=callgrind` (instructions and page faults per run).
//! `cargo run --release --example run10s -- N [fresh|into]`: `fresh` (default) is what the
//! bench does (a new trajectory each run, then its `z` series); `into` runs into one reused
//! trajectory.
use suspension::road::Step;
use suspension::{
    simulate, simulate_into, ChangingStiffnessModel, DamperControl, RunOptions, Trajectory,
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
    let mut sum = 0.0;
    let mut traj = Trajectory::default();
    for _ in 0..n {
        match mode.as_str() {
            "fresh" => {
                let traj = simulate(&model, &Step::default(), &opts, DamperControl::Fixed, None)
                    .expect("run");
                sum += traj.series("z")[5000];
            }
            "into" => {
                simulate_into(
                    &model,
                    &Step::default(),
                    &opts,
                    DamperControl::Fixed,
                    None,
                    &mut traj,
                )
                .expect("run");
                sum += traj.outputs[5000].z;
            }
            other => panic!("unknown mode {other}"),
        }
    }
    println!("{sum}");
}
