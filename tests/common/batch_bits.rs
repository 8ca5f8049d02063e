//! The bits of a batch's samples, for comparing `run_batch`'s observations with `simulate`'s
//! trajectory bit for bit (`tests/batch_observe.rs`, `tests/mutants_batch.rs`): included by path.

use suspension::Trajectory;

/// The bits of one sample as `run_batch` hands it over: time, road, damper, energy, outputs.
pub fn sample_bits(time: f64, outputs: &[f64], road: f64, damper: f64, energy: f64) -> Vec<u64> {
    let mut v = vec![
        time.to_bits(),
        road.to_bits(),
        damper.to_bits(),
        energy.to_bits(),
    ];
    v.extend(outputs.iter().map(|x| x.to_bits()));
    v
}

/// Every sample of a trajectory, as [`sample_bits`].
pub fn trajectory_bits(t: &Trajectory) -> Vec<Vec<u64>> {
    (0..t.time.len())
        .map(|i| {
            sample_bits(
                t.time[i],
                &t.outputs[i].values(),
                t.road[i],
                t.damper[i],
                t.energy[i],
            )
        })
        .collect()
}

/// Every case's observed samples, as [`sample_bits`], in the order observed.
pub type ObservedBits = Vec<Vec<Vec<u64>>>;

/// Runs `cases` through `run_batch`, keeping every observed sample's bits per case; and each
/// case's result.
pub fn observed_bits<M: suspension::QuarterCarModel<N> + Clone, const N: usize>(
    cases: &[suspension::BatchCase<'_, M>],
    opts: &suspension::RunOptions,
) -> (ObservedBits, Vec<Result<(), suspension::SolverError>>) {
    let mut seen = vec![Vec::new(); cases.len()];
    let results = suspension::run_batch(cases, opts, |k, s: &suspension::batch::Sample| {
        seen[k].push(sample_bits(
            s.time,
            &s.outputs.values(),
            s.road,
            s.damper,
            s.energy,
        ))
    });
    (seen, results)
}
