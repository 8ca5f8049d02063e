//! Kills mutants of `GridSteps`' plain-step runs as a caller consumes them
//! (`next_plain_run`, `skip_plain`, `next_index`): whatever mix of runs, skips and single
//! steps takes the grid, the step index is the count of steps consumed, every run starts at
//! that index and holds only plain steps, and every step `next` gives is the one
//! `GridStep::new` builds at that index. The reference is the road's own `breakpoints`, asked
//! step by step, and the grid's definition t0 = k·h, t1 = (k + 1)·h; all comparisons exact.

use suspension::road::{GridStep, GridSteps, Road, SampledRoad, Step};

/// Roads with breakpoints inside steps, within the snap tolerance of a node, at a block's
/// boundary (1,024 steps of 1 ms: 1.024 s) and none at all.
fn roads() -> Vec<Box<dyn Road>> {
    let csv = SampledRoad::new(
        vec![0.0, 0.3, 0.3000004, 1.0240001, 1.5, 1.5007, 2.048, 2.2],
        vec![0.0, 0.01, 0.0, 0.02, 0.0, 0.01, -0.01, 0.0],
        "kinks",
    )
    .expect("road");
    vec![
        Box::new(Step {
            amplitude: 0.01,
            time: 0.5,
        }),
        Box::new(Step {
            amplitude: 0.01,
            time: 1.0235,
        }),
        Box::new(csv),
        // No breakpoint after t = 0 at all (a step at 0 is at the first node only).
        Box::new(Step {
            amplitude: 0.01,
            time: 0.0,
        }),
    ]
}

/// Whether step k of the grid of length `h` is plain: no breakpoint of the road within its
/// snap tolerance ([`GridStep::SNAP`]·(t1 − t0)) of [t0, t1].
fn plain_at(road: &dyn Road, h: f64, k: usize) -> bool {
    let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
    let tol = GridStep::SNAP * (t1 - t0);
    road.breakpoints(t0 - tol, t1 + tol).is_empty()
}

/// A small deterministic generator (the caller's choices: which call, which `max`).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
}

/// A caller that mixes `next_plain_run` (with `max` from 0 to 40, unbounded one time in 32),
/// `plain_run_len` + `skip_plain` (of the whole count or part of it) and `next`: the index is
/// always the number of steps consumed (`next_index` exactly k as a float), a run starts at
/// it and covers only plain steps, a skip moves it by exactly the count skipped, `next` gives
/// the step `GridStep::new` gives at that index, and the grid ends after exactly `steps`.
#[test]
fn the_index_follows_every_run_skip_and_step() {
    let h = 1e-3;
    let steps = 2300;
    for (seed, road) in roads().iter().enumerate() {
        let road = road.as_ref();
        let mut rng = Lcg(seed as u64 + 7);
        let mut grid = GridSteps::new(road, h, steps);
        let mut k = 0usize;
        let (mut runs, mut skips, mut singles) = (0, 0, 0);
        while k < steps {
            assert_eq!(
                grid.next_index().to_bits(),
                (k as f64).to_bits(),
                "{}: index at step {k}",
                road.describe()
            );
            let read_at = Some(k as f64 * h);
            match rng.next() % 4 {
                0 | 1 => {
                    let max = match rng.next() % 32 {
                        0 => usize::MAX,
                        _ => (rng.next() % 41) as usize,
                    };
                    match grid.next_plain_run(read_at, max) {
                        Some((first, count)) => {
                            assert_eq!(first.to_bits(), (k as f64).to_bits(), "run's first");
                            assert!(count >= 1 && count <= max, "count {count} of max {max}");
                            for j in k..k + count {
                                assert!(plain_at(road, h, j), "{}: step {j}", road.describe());
                            }
                            k += count;
                            runs += 1;
                        }
                        None => {
                            // Nothing plain here (or max = 0): nothing consumed.
                            assert!(max == 0 || !plain_at(road, h, k), "step {k} was plain");
                        }
                    }
                }
                2 => {
                    let len = grid.plain_run_len(read_at, usize::MAX);
                    if len > 0 {
                        let part = 1 + (rng.next() as usize) % len.min(40);
                        for j in k..k + part {
                            assert!(plain_at(road, h, j), "{}: step {j}", road.describe());
                        }
                        grid.skip_plain(part);
                        k += part;
                        skips += 1;
                    }
                }
                _ => {
                    let (t0, t1, step) = grid.next().expect("a step left");
                    assert_eq!(t0.to_bits(), (k as f64 * h).to_bits(), "t0 of step {k}");
                    assert_eq!(
                        t1.to_bits(),
                        ((k + 1) as f64 * h).to_bits(),
                        "t1 of step {k}"
                    );
                    assert_eq!(*step, GridStep::new(road, t0, t1), "step {k}");
                    k += 1;
                    singles += 1;
                }
            }
        }
        assert_eq!(k, steps, "{}: exactly the grid's steps", road.describe());
        assert_eq!(grid.next_index().to_bits(), (steps as f64).to_bits());
        assert!(grid.next().is_none(), "after the last step");
        assert_eq!(
            grid.next_plain_run(Some(steps as f64 * h), usize::MAX),
            None
        );
        assert!(
            runs >= 10 && skips >= 10 && singles >= 10,
            "{}: every kind of call taken ({runs} runs, {skips} skips, {singles} steps)",
            road.describe()
        );
    }
}

/// A caller that takes the grid only with `next_plain_run` (unbounded) and, where it gives
/// nothing, `next`, the way `simulate` does, gets runs that end only at a breakpoint's step or
/// a block's end: every run is maximal (the step after it is not plain, or is the first of a
/// new 1,024-step block, or is past the end), and no step is taken twice or left out.
#[test]
fn unbounded_runs_stop_only_at_a_breakpoint_or_a_block_end() {
    let h = 1e-3;
    let steps = 2300;
    for road in roads() {
        let road = road.as_ref();
        let mut grid = GridSteps::new(road, h, steps);
        let mut k = 0usize;
        let mut taken = vec![0u8; steps];
        while k < steps {
            assert_eq!(grid.next_index().to_bits(), (k as f64).to_bits());
            if let Some((first, count)) = grid.next_plain_run(Some(k as f64 * h), usize::MAX) {
                assert_eq!(first.to_bits(), (k as f64).to_bits());
                let end = k + count;
                assert!(
                    end == steps || end % GridSteps::BLOCK == 0 || !plain_at(road, h, end),
                    "{}: run {k}..{end} stopped before a plain step",
                    road.describe()
                );
                for t in &mut taken[k..end] {
                    *t += 1;
                }
                k = end;
            } else {
                assert!(!plain_at(road, h, k), "{}: step {k} plain", road.describe());
                let (t0, _, _) = grid.next().expect("a step");
                assert_eq!(t0.to_bits(), (k as f64 * h).to_bits());
                taken[k] += 1;
                k += 1;
            }
        }
        assert!(taken.iter().all(|&n| n == 1), "every step once");
        assert!(grid.next().is_none());
    }
}

/// A road with one breakpoint, exactly at `at` (given as computed bits).
struct OneBreakpoint(f64);

impl Road for OneBreakpoint {
    fn x(&self, t: f64) -> f64 {
        if t < self.0 {
            0.0
        } else {
            0.01
        }
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.0
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        if t0 < self.0 && self.0 < t1 {
            vec![self.0]
        } else {
            Vec::new()
        }
    }
    fn describe(&self) -> String {
        format!("one breakpoint at {:e}", self.0)
    }
}

/// A breakpoint exactly at t1 + tol of a step (tol = `GridStep::SNAP`·(t1 − t0), computed as
/// `GridStep` computes it), or ten tolerances past t1, lies outside the open interval
/// (t0 − tol, t1 + tol) the step asks its road for: that step is plain (`GridStep::new` finds
/// nothing), and `plain_run_len` counts it, whether the run starts at that step or before it
/// (its count then ends with that step): exactly as many steps as the definition gives, from
/// every step of the grid. The tolerance is the step's own, 10⁻⁶·h, not one that grows with
/// t: ten of them past t1 is still plain.
#[test]
fn a_breakpoint_exactly_a_tolerance_past_a_step_leaves_that_step_plain() {
    for h in [1e-3, 2.5e-4, 1.0 / 60.0] {
        let steps = 300;
        for (k, past) in [0usize, 1, 99, 100, 257]
            .into_iter()
            .flat_map(|k| [(k, 1.0), (k, 10.0)])
        {
            let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
            let tol = GridStep::SNAP * (t1 - t0);
            let road = OneBreakpoint(t1 + past * tol);
            let step = GridStep::new(&road, t0, t1);
            assert!(step.is_plain(Some(t0), t1), "h = {h}: step {k} is plain");
            let mut grid = GridSteps::new(&road, h, steps);
            for j in 0..steps {
                let tj = j as f64 * h;
                let mut want = 0;
                while j + want < steps && plain_at(&road, h, j + want) {
                    want += 1;
                }
                let got = grid.plain_run_len(Some(tj), usize::MAX);
                assert_eq!(got, want, "h = {h}, {past} tol after step {k}: at step {j}");
                grid.next().expect("a step");
            }
            assert!(plain_at(&road, h, k), "the definition agrees");
        }
    }
}
