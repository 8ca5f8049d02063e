//! Scaling of `sweep_cases` (the design sweep, `suspension sweep`) with the thread count, in
//! one run: the same 16 cases on a pool of 1 thread (the baseline) and of 2 threads (the
//! machine's cores), with the slack tyre (the CLI's default) and the bonded one. The ratio
//! threads_1 / threads_2 is the speedup; the machine's two cores are shared with other work, so
//! read it with the spread criterion reports.
//!
//! `shared_road`: the same 16 cases on one thread through `sweep_cases` (one tabulation per
//! road, 4 roads) and case by case through `run_case` (one tabulation per case, the baseline):
//! the ratio is what sharing a road saves.

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;
use suspension::road::IsoClass;
use suspension::sweep::{run_case, sweep_cases, DamperSetting, SweepCase, SweepGrid};

/// 16 cases of 2 s at 1 ms: 4 openings × 2 classes × 2 seeds (4 roads, 4 cases on each).
fn cases(slack_tire: bool) -> Vec<SweepCase> {
    SweepGrid {
        damper: [2, 4, 6, 10].map(DamperSetting::Openings).to_vec(),
        class: vec![IsoClass::B, IsoClass::C],
        seed: vec![1, 2],
        ..SweepGrid::of(&SweepCase {
            t_end: 2.0,
            slack_tire,
            ..SweepCase::table_1()
        })
    }
    .cases()
    .expect("a small grid")
}

fn scaling(c: &mut Criterion) {
    for (tire, slack) in [("slack", true), ("bonded", false)] {
        let cases = cases(slack);
        let mut group = c.benchmark_group(format!("sweep_cases_16_runs_2s_{tire}"));
        group.sample_size(10);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool");
            group.bench_function(format!("threads_{threads}"), |b| {
                b.iter(|| pool.install(|| sweep_cases(&cases)))
            });
        }
        group.finish();
    }
}

fn shared_road(c: &mut Criterion) {
    let cases = cases(false);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let mut group = c.benchmark_group("shared_road_16_runs_2s_bonded_1_thread");
    group.sample_size(10);
    group.bench_function("sweep_cases", |b| {
        b.iter(|| pool.install(|| sweep_cases(&cases)))
    });
    group.bench_function("run_case_each", |b| {
        b.iter(|| cases.iter().map(run_case).collect::<Vec<_>>())
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(5));
    targets = scaling, shared_road
}
criterion_main!(benches);
