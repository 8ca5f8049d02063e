//! Mutation-testing kills for `src/batch.rs` as reworked after `18b06ca` (the lane loop, the
//! plain-step block loop, `plain_steps_ahead`, `record_block`, `push_times`, `general_step`):
//! the paths the older tests (`tests/batch.rs`, `tests/batch_observe.rs`, the batch part of
//! `tests/mutants_solver.rs`) do not reach. The reference is always the one-run path,
//! `simulate(…, DamperControl::Fixed, None)`, which the batch promises to reproduce bit for bit,
//! errors included; and, for the order of `run_batch`'s observations, its documentation.

use suspension::batch::LANES;
use suspension::road::{Road, SampledRoad, Sine, Step};
use suspension::{
    run_batch, simulate, simulate_batch, BatchCase, DamperControl, PassiveModel, PassiveParams,
    QuarterCarModel, RunOptions, SolverError, SolverKind,
};

#[path = "common/batch_bits.rs"]
mod batch_bits;
use batch_bits::{observed_bits, trajectory_bits};

#[path = "common/unchecked.rs"]
mod unchecked;
use unchecked::Unchecked;

/// The passive car with suspension spring `ks` (negative: an unstable car that leaves the
/// state bound some steps after the road moves it).
fn passive_with_spring(ks: f64) -> Unchecked<PassiveModel> {
    let m = PassiveModel::new(PassiveParams {
        ks,
        ..PassiveParams::default()
    });
    Unchecked(m.with_damper(1697.0))
}

/// A road with a node (a kink) inside every step of `h` up to `steps` steps: at
/// (i + 0.37)·h, a ±0.5 mm zig-zag. Every step of a lane on it is split, so every step of a
/// batch holding it goes by the general step, whatever the other lanes' roads.
fn kinked_every_step(h: f64, steps: usize) -> SampledRoad {
    let times: Vec<f64> = (0..steps + 2).map(|i| (i as f64 + 0.37) * h).collect();
    let values: Vec<f64> = (0..steps + 2)
        .map(|i| 5e-4 * if i % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    SampledRoad::new(times, values, "a kink every step").expect("road")
}

/// Checks `run_batch` and `simulate_batch` against `simulate` for every case: a good case
/// bit for bit, sample by sample; a refused case with `simulate`'s error (Debug text: the same
/// variant and time), `run_batch` having observed exactly the samples before the error, which
/// are those of `simulate` run up to the step before it. Returns the count of refused cases.
fn check_cases<M: QuarterCarModel<N> + Clone, const N: usize>(
    cases: &[BatchCase<'_, M>],
    opts: &RunOptions,
) -> usize {
    let (seen, observed) = observed_bits(cases, opts);
    let stored = simulate_batch(cases, opts);
    assert_eq!(observed.len(), cases.len());
    assert_eq!(stored.len(), cases.len());
    let mut refused = 0;
    for (k, c) in cases.iter().enumerate() {
        let want = simulate(&c.model, c.road, opts, DamperControl::Fixed, None);
        match &want {
            Ok(t) => {
                let t = trajectory_bits(t);
                assert!(observed[k].is_ok(), "case {k}: {:?}", observed[k]);
                assert_eq!(seen[k], t, "case {k}: observed samples");
                let got = stored[k].as_ref().expect("simulate_batch accepts it");
                assert_eq!(trajectory_bits(got), t, "case {k}: stored samples");
            }
            Err(e) => {
                refused += 1;
                let e = format!("{e:?}");
                assert_eq!(format!("{:?}", observed[k].as_ref().unwrap_err()), e);
                assert_eq!(format!("{:?}", stored[k].as_ref().unwrap_err()), e);
                let SolverError::NonFinite(t_err) = want.as_ref().unwrap_err() else {
                    continue;
                };
                // Refused at step n (ending at t_err = n·h): samples 0…n − 1 observed.
                let n = seen[k].len();
                assert_eq!((t_err / opts.dt).round() as usize, n, "case {k}: {e}");
                let upto = RunOptions {
                    t_end: (n - 1) as f64 * opts.dt,
                    ..*opts
                };
                let before = simulate(&c.model, c.road, &upto, DamperControl::Fixed, None)
                    .expect("the run up to the step before the error");
                assert_eq!(
                    seen[k],
                    trajectory_bits(&before),
                    "case {k}: samples before the error"
                );
            }
        }
    }
    refused
}

/// Two identical unstable cases leave the bound in the same step of a plain-step block (so
/// that the block must stop for a set of two lanes, not one), beside a stable case and a case
/// refused at its start (a dead lane, zero system, in the middle of the block).
#[test]
fn identical_diverging_lanes_leave_a_plain_block_together() {
    let h = 1e-3;
    let road = Step {
        amplitude: 0.05,
        time: 50.0 * h,
    };
    let stable = passive_with_spring(PassiveParams::default().ks);
    let mild = passive_with_spring(-5e5);
    let case = |m: Unchecked<PassiveModel>| BatchCase {
        model: m,
        road: &road as &dyn Road,
    };
    let cases = [
        case(mild),
        case(stable),
        case(Unchecked(PassiveModel::default().with_damper(f64::NAN))),
        case(mild),
        case(mild),
    ];
    let opts = RunOptions {
        t_end: 2.0,
        dt: h,
        solver: SolverKind::Exact,
    };
    // 3 diverging (NonFinite), 1 refused at the start (InvalidDamper), 1 whole.
    assert_eq!(check_cases(&cases, &opts), 4);
    let r = simulate(&cases[0].model, &road, &opts, DamperControl::Fixed, None);
    let Err(SolverError::NonFinite(t)) = r else {
        panic!("{r:?}")
    };
    // It does diverge inside a plain block: well after the jump's step and the block after it.
    assert!(t > 0.2, "diverged at {t} s");
}

/// A lane beside a road with a kink in every step takes every step in the general step; there
/// a plain step of another lane is taken in the kernel and checked against the bound, and a
/// lane leaving it is refused at the time `simulate` names (t0 + h of that step), with the
/// samples before it observed. Both the fast-growing car (out in the step after the jump) and
/// the mild one (out after a few hundred steps), in one chunk and alone with the kinked road.
#[test]
fn a_lane_diverging_in_the_general_step_is_refused_as_simulate_refuses_it() {
    let h = 1e-3;
    let opts = RunOptions {
        t_end: 1.0,
        dt: h,
        solver: SolverKind::Exact,
    };
    let kinked = kinked_every_step(h, 1000);
    let step = Step {
        amplitude: 0.05,
        time: 50.0 * h,
    };
    let sine = Sine {
        amplitude: 0.01,
        frequency: 3.0,
    };
    let stable = passive_with_spring(PassiveParams::default().ks);
    let fast = passive_with_spring(-1e12);
    let mild = passive_with_spring(-5e5);
    let cases = [
        BatchCase {
            model: stable,
            road: &kinked as &dyn Road,
        },
        BatchCase {
            model: mild,
            road: &step,
        },
        BatchCase {
            model: fast,
            road: &step,
        },
        BatchCase {
            model: mild,
            road: &sine,
        },
        BatchCase {
            model: stable,
            road: &sine,
        },
    ];
    assert_eq!(check_cases(&cases, &opts), 3);
    assert_eq!(check_cases(&[cases[1], cases[0]], &opts), 1);
}

/// `run_batch` hands a case's samples over a few hundred at a time (its documentation: "a few
/// hundred samples of one case, then of the next"), not step block by step block: with
/// 2 001 samples per case, every run of one case's observations but its last holds at least
/// 256 samples (the buffer is 512), and each case's samples arrive in time order.
#[test]
fn run_batch_hands_samples_over_a_few_hundred_at_a_time() {
    let sine = Sine {
        amplitude: 0.01,
        frequency: 3.0,
    };
    let step = Step::default();
    let m = PassiveModel::default();
    let cases: Vec<_> = (0..LANES + 2)
        .map(|i| BatchCase {
            model: m.with_damper(800.0 + 100.0 * i as f64),
            road: if i % 2 == 0 {
                &sine as &dyn Road
            } else {
                &step
            },
        })
        .collect();
    let opts = RunOptions {
        t_end: 2.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let mut order: Vec<(usize, f64)> = Vec::new();
    let r = run_batch(&cases, &opts, |k, s| order.push((k, s.time)));
    assert!(r.iter().all(|r| r.is_ok()));
    assert_eq!(order.len(), cases.len() * 2001);
    // Runs of consecutive observations of one case.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for &(k, _) in &order {
        match runs.last_mut() {
            Some((last, n)) if *last == k => *n += 1,
            _ => runs.push((k, 1)),
        }
    }
    for (i, &(k, n)) in runs.iter().enumerate() {
        let last_of_case = runs[i + 1..].iter().all(|&(j, _)| j != k);
        assert!(
            last_of_case || n >= 256,
            "case {k}: a run of {n} samples (runs {runs:?})"
        );
    }
    for k in 0..cases.len() {
        let times: Vec<f64> = order
            .iter()
            .filter(|(j, _)| *j == k)
            .map(|(_, t)| *t)
            .collect();
        let want: Vec<f64> = (0..2001).map(|i| i as f64 * 1e-3).collect();
        assert_eq!(times, want, "case {k}: times");
    }
}

/// Environment variable that makes [`oom_child`] do its work (it is `#[ignore]`d and a no-op
/// otherwise).
const OOM_CHILD: &str = "SUSPENSION_MUTANTS_BATCH_OOM_CHILD";

/// A batch whose samples the memory cannot hold is refused before any step, one
/// `OutOfMemory(samples)` per case with `simulate`'s count (steps + 1), not aborted: run in a
/// child process of this test binary under `ulimit -v` 1 GiB, where one run of 10⁷ steps
/// (10⁷ + 1 samples, ≈ 1.3 GB) cannot be reserved.
#[test]
fn a_batch_the_memory_cannot_hold_is_refused_with_simulates_count() {
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 1048576 && exec \"$0\" \"$@\"")
        .arg(std::env::current_exe().expect("test binary"))
        .args(["--exact", "oom_child", "--ignored", "--test-threads=1"])
        .env(OOM_CHILD, "1")
        .output()
        .expect("child");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("1 passed"), "{text}");
}

#[test]
#[ignore = "run by a_batch_the_memory_cannot_hold_is_refused_with_simulates_count"]
fn oom_child() {
    if std::env::var_os(OOM_CHILD).is_none() {
        return;
    }
    let road = Step::default();
    let m = PassiveModel::default().with_damper(1697.0);
    let cases = [
        BatchCase {
            model: m,
            road: &road as &dyn Road,
        },
        BatchCase {
            model: m,
            road: &road,
        },
    ];
    // 10⁷ steps of 1 ms: the most a run may take.
    let opts = RunOptions {
        t_end: 1e4,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let one = simulate(&m, &road, &opts, DamperControl::Fixed, None);
    assert!(
        matches!(one, Err(SolverError::OutOfMemory(10_000_001))),
        "{one:?}"
    );
    for r in simulate_batch(&cases, &opts) {
        assert!(
            matches!(r, Err(SolverError::OutOfMemory(10_000_001))),
            "{r:?}"
        );
    }
}

/// With a solver other than the exact one `run_batch` runs the cases one by one through
/// `simulate` (its documentation, as `simulate_batch`'s): the observed samples are that
/// solver's, bit for bit, not the exact solver's (checked to differ, so that the comparison
/// sees which solver ran).
#[test]
fn run_batch_with_another_solver_observes_that_solvers_samples() {
    let sine = Sine {
        amplitude: 0.01,
        frequency: 3.0,
    };
    let step = Step::default();
    let m = PassiveModel::default();
    let cases = [
        BatchCase {
            model: m.with_damper(1697.0),
            road: &sine as &dyn Road,
        },
        BatchCase {
            model: m.with_damper(900.0),
            road: &step,
        },
    ];
    for solver in [SolverKind::Rk4, SolverKind::ExactCubic] {
        let opts = RunOptions {
            t_end: 0.3,
            dt: 1e-4,
            solver,
        };
        assert_eq!(check_cases(&cases, &opts), 0, "{solver:?}");
        let exact = RunOptions {
            solver: SolverKind::Exact,
            ..opts
        };
        for c in &cases {
            let a = simulate(&c.model, c.road, &opts, DamperControl::Fixed, None).expect("run");
            let b = simulate(&c.model, c.road, &exact, DamperControl::Fixed, None).expect("run");
            assert_ne!(trajectory_bits(&a), trajectory_bits(&b), "{solver:?}");
        }
    }
}
