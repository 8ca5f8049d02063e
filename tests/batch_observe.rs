//! `run_batch` hands each case's samples to its observer in time order, and they are the
//! samples `simulate` keeps, bit for bit: the lanes' samples are buffered and finished (outputs,
//! energy, time) a few hundred at a time, and the buffer's boundaries must not show. A case that
//! fails is observed up to the step before its error.

use suspension::batch::LANES;
use suspension::road::{Bump, IsoClass, IsoRoad, Road, SampledRoad, Sine, Step};
use suspension::{
    simulate, BatchCase, ChangingStiffnessModel, DamperControl, RunOptions, SolverKind,
};

#[path = "common/nan_road.rs"]
mod nan_road;
use nan_road::NanAfter;

#[path = "common/batch_bits.rs"]
mod batch_bits;
use batch_bits::{observed_bits, trajectory_bits};

fn observed(
    cases: &[BatchCase<'_, ChangingStiffnessModel>],
    opts: &RunOptions,
) -> (Vec<Vec<Vec<u64>>>, Vec<String>) {
    let (seen, results) = observed_bits(cases, opts);
    (seen, results.iter().map(|r| format!("{r:?}")).collect())
}

#[test]
fn observed_samples_are_simulates_in_time_order_across_buffer_boundaries() {
    let times: Vec<f64> = (0..200).map(|i| i as f64 * 4.3e-3 + 2e-4).collect();
    let values: Vec<f64> = (0..200)
        .map(|i| 0.01 * ((i * 5 % 9) as f64 - 4.0) / 4.0)
        .collect();
    let roads: Vec<Box<dyn Road>> = vec![
        Box::new(Step::default()),
        Box::new(Step {
            amplitude: 0.02,
            time: 0.7003,
        }),
        Box::new(Sine {
            amplitude: 0.01,
            frequency: 3.0,
        }),
        Box::new(SampledRoad::new(times, values, "kinks").expect("road")),
        Box::new(Bump::default()),
        Box::new(IsoRoad::new(IsoClass::C, 20.0, 3).unwrap()),
    ];
    let model = ChangingStiffnessModel::default();
    // LANES + 3 cases: a full chunk and a partial one.
    let cases: Vec<_> = (0..LANES + 3)
        .map(|i| BatchCase {
            model: model.with_damper(330.0 + 170.0 * i as f64),
            road: roads[i % roads.len()].as_ref(),
        })
        .collect();
    // 1,501 samples: two buffers of 512 and a part one; 1/600 s: steps not a power of two.
    for dt in [1e-3, 1.0 / 600.0] {
        let opts = RunOptions {
            t_end: 1.5,
            dt,
            solver: SolverKind::Exact,
        };
        let (seen, results) = observed(&cases, &opts);
        for (k, c) in cases.iter().enumerate() {
            let want = simulate(&c.model, c.road, &opts, DamperControl::Fixed, None).expect("run");
            assert_eq!(results[k], "Ok(())", "case {k}");
            assert_eq!(
                seen[k],
                trajectory_bits(&want),
                "case {k}, dt {dt}: samples"
            );
        }
    }
}

#[test]
fn a_failing_case_is_observed_up_to_its_error_and_the_others_whole() {
    let model = ChangingStiffnessModel::default();
    let good = Sine {
        amplitude: 0.01,
        frequency: 2.0,
    };
    // NaN from the road read at t1 = 0.601 s (step 600): 601 samples, t = 0 … 0.6 s, one
    // buffer of 512 finished before the error and the rest after it.
    let bad = NanAfter(0.6005);
    let cases = [
        BatchCase {
            model: model.with_damper(1000.0),
            road: &good as &dyn Road,
        },
        BatchCase {
            model: model.with_damper(1000.0),
            road: &bad,
        },
        BatchCase {
            model: model.with_damper(f64::NAN),
            road: &good,
        },
    ];
    let opts = RunOptions {
        t_end: 1.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let (seen, results) = observed(&cases, &opts);
    let whole = simulate(&cases[0].model, &good, &opts, DamperControl::Fixed, None).unwrap();
    assert_eq!(seen[0], trajectory_bits(&whole));
    let err = simulate(&cases[1].model, &bad, &opts, DamperControl::Fixed, None).unwrap_err();
    assert_eq!(results[1], format!("{:?}", Err::<(), _>(err)));
    let upto = RunOptions { t_end: 0.6, ..opts };
    let before = simulate(&cases[1].model, &bad, &upto, DamperControl::Fixed, None).unwrap();
    assert_eq!(before.time.len(), 601);
    assert_eq!(
        seen[1],
        trajectory_bits(&before),
        "the failing case's samples before its error"
    );
    // Refused at the start: nothing observed.
    assert!(
        results[2].starts_with("Err(InvalidDamper"),
        "{}",
        results[2]
    );
    assert!(seen[2].is_empty());
}
