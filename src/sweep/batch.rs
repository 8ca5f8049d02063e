//! Many runs on all cores: [`sweep`] hands batches of [`LANES`] cases to rayon's thread pool and
//! keeps of each run only what `summarize` makes of it, so a sweep of thousands of runs holds at
//! most one batch of trajectories per thread.
//!
//! The thread count is rayon's: all cores by default, `RAYON_NUM_THREADS`, or a pool of your own
//! (`rayon::ThreadPoolBuilder::new().num_threads(n).build()?.install(|| sweep(..))`). Results are
//! in case order and do not depend on the thread count (each run is computed by one thread,
//! bit for bit as [`crate::simulate()`] computes it).

use crate::batch::{simulate_batch, BatchCase, LANES};
use crate::models::QuarterCarModel;
use crate::simulate::{RunOptions, Trajectory};
use crate::solver::SolverError;
use rayon::prelude::*;

/// Runs every case (see [`simulate_batch`]) on all cores and returns, in case order,
/// `summarize(case index, trajectory)` or the run's error.
pub fn sweep<M, R, F, const N: usize>(
    cases: &[BatchCase<'_, M>],
    opts: &RunOptions,
    summarize: F,
) -> Vec<Result<R, SolverError>>
where
    M: QuarterCarModel<N> + Clone + Sync,
    R: Send,
    F: Fn(usize, &Trajectory) -> R + Sync,
{
    cases
        .par_chunks(LANES)
        .enumerate()
        .flat_map_iter(|(c, chunk)| {
            let summarize = &summarize;
            simulate_batch(chunk, opts)
                .into_iter()
                .enumerate()
                .map(move |(l, r)| r.map(|t| summarize(c * LANES + l, &t)))
        })
        .collect()
}
