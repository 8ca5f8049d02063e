//! Kills mutants of the plain-step runs (`GridSteps::plain_run_len`, which counts the steps up
//! to a road breakpoint's step): a run that reports progress limits each run of plain steps to
//! the next report, and a run counted one step too far skips a report.

use suspension::road::Step;
use suspension::{simulate, ChangingStiffnessModel, DamperControl, RunOptions, SolverKind};

/// A 1 s run at 1 ms reports its progress after every 10th step, exactly (k/1000 for k = 10,
/// 20, …, 1000: the fractions are compared bit for bit, no tolerance), also while a road
/// breakpoint lies ahead in the block (a step at 0.5 s: steps before it are counted one by
/// one up to that step), and its samples are the same as without progress.
#[test]
fn progress_is_reported_every_hundredth_of_the_run_with_a_breakpoint_ahead() {
    let model = ChangingStiffnessModel::default();
    let opts = RunOptions {
        t_end: 1.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    for time in [0.5, 0.5004, 0.9] {
        let road = Step {
            amplitude: 0.01,
            time,
        };
        let mut seen = Vec::new();
        let mut progress = |f: f64| seen.push(f);
        let with = simulate(
            &model,
            &road,
            &opts,
            DamperControl::Fixed,
            Some(&mut progress),
        )
        .expect("run");
        let want: Vec<f64> = (1..=100).map(|i| (i * 10) as f64 / 1000.0).collect();
        assert_eq!(seen, want, "step at {time} s");
        let without = simulate(&model, &road, &opts, DamperControl::Fixed, None).expect("run");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&with.series("z")), bits(&without.series("z")));
        assert_eq!(bits(&with.energy), bits(&without.energy));
    }
}

/// `GridSteps::plain_run_len` at every step of a run against its definition: the number of
/// consecutive steps from here with no road breakpoint within their snap tolerance (the road's
/// own `breakpoints`, asked step by step), up to `max`, the end of the run and the end
/// of the 1,024-step block; consuming nothing (the next step is then the same). Exact counts.
#[test]
fn plain_run_len_is_the_count_of_plain_steps_ahead() {
    use suspension::road::{GridStep, GridSteps, Road, SampledRoad};
    let h = 1e-3;
    let steps = 2300;
    let csv = SampledRoad::new(
        vec![0.0, 0.3, 0.3000004, 1.0240001, 1.5, 1.5007],
        vec![0.0, 0.01, 0.0, 0.02, 0.0, 0.01],
        "kinks",
    )
    .expect("road");
    let roads: Vec<Box<dyn Road>> = vec![
        Box::new(Step {
            amplitude: 0.01,
            time: 0.5,
        }),
        Box::new(Step {
            amplitude: 0.01,
            time: 1.0235,
        }),
        Box::new(csv),
    ];
    for road in &roads {
        // Plain: the road has no breakpoint within the step's snap tolerance of it.
        let plain_at = |k: usize| {
            let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
            let tol = GridStep::SNAP * (t1 - t0);
            road.breakpoints(t0 - tol, t1 + tol).is_empty()
        };
        let mut grid = GridSteps::new(road.as_ref(), h, steps);
        for k in 0..steps {
            let t0 = k as f64 * h;
            for max in [usize::MAX, 7, 1, 0] {
                let mut want = 0;
                let block_end = (k / GridSteps::BLOCK + 1) * GridSteps::BLOCK;
                while want < max && k + want < steps.min(block_end) && plain_at(k + want) {
                    want += 1;
                }
                let got = grid.plain_run_len(Some(t0), max);
                assert_eq!(got, want, "{} step {k} max {max}", road.describe());
            }
            // Read elsewhere than the step's start: never plain.
            assert_eq!(grid.plain_run_len(Some(t0 + h), usize::MAX), 0);
            let (a, _, _) = grid.next().expect("a step");
            assert_eq!(a.to_bits(), t0.to_bits(), "nothing consumed");
        }
        assert_eq!(
            grid.plain_run_len(Some(steps as f64 * h), usize::MAX),
            0,
            "after the last"
        );
    }
}
