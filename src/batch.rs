//! Many independent runs advanced together: [`LANES`] quarter cars per exact step, their states
//! and discretisations laid out lane by lane so that one step of all of them is a handful of
//! SIMD instructions (AVX2 where the processor has it, chosen at run time).
//!
//! [`simulate_batch`] gives, for every case, the same [`Trajectory`] as
//! [`crate::simulate()`] with the exact solver and a constant damper, bit for bit: the lane
//! kernel does the scalar step's operations in the scalar step's order (Rust never fuses a
//! multiply and an add on its own), and a step the road splits (a breakpoint inside it) is
//! handed to that case's own [`QuarterCarSolver`]. [`crate::sweep()`] spreads batches over all
//! cores.

use crate::discretization::ExactDiscretization;
use crate::models::QuarterCarModel;
use crate::outputs::Outputs;
use crate::road::{GridSteps, Road};
use crate::simulate::{RunOptions, Trajectory};
use crate::solver::{
    check_road, check_state, QuarterCarSolver, SolverError, SolverKind, SolverSnapshot,
};
use crate::state_space::LinearModel;
use nalgebra::SVector;

/// Runs advanced together by one [`LaneKernel`] step (8 doubles: two AVX2 registers).
pub const LANES: usize = 8;

/// One lane-wise value per run.
type Lanes = [f64; LANES];

/// The exact first-order-hold step of up to [`LANES`] systems of `N` states at once:
/// q ← Φ·q + Γ0·x_a + Γ1·(x_b − x_a) for each lane, with each lane's own Φ, Γ0, Γ1.
#[derive(Debug, Clone)]
pub struct LaneKernel<const N: usize> {
    /// Φ[i][j][lane].
    phi: [[Lanes; N]; N],
    /// Γ0[i][lane].
    gamma0: [Lanes; N],
    /// Γ1[i][lane].
    gamma1: [Lanes; N],
    /// Whether this processor runs the AVX2 build of the step (checked once, at construction).
    avx2: bool,
}

impl<const N: usize> LaneKernel<N> {
    /// The kernel of up to [`LANES`] discretisations, lane k from `d[k]` (lanes beyond
    /// `d.len()` are zero systems). Panics if `d` has more than [`LANES`] entries.
    pub fn new(d: &[ExactDiscretization<N>]) -> Self {
        assert!(d.len() <= LANES, "at most {LANES} lanes");
        let mut k = Self {
            phi: [[[0.0; LANES]; N]; N],
            gamma0: [[0.0; LANES]; N],
            gamma1: [[0.0; LANES]; N],
            avx2: has_avx2(),
        };
        for (l, d) in d.iter().enumerate() {
            for i in 0..N {
                for j in 0..N {
                    k.phi[i][j][l] = d.phi[(i, j)];
                }
                k.gamma0[i][l] = d.gamma0[(i, 0)];
                k.gamma1[i][l] = d.gamma1[(i, 0)];
            }
        }
        k
    }

    /// The same kernel on the portable build of the step, whatever the processor has (to
    /// compare the two builds, or to measure what AVX2 gains).
    pub fn portable(mut self) -> Self {
        self.avx2 = false;
        self
    }

    /// Whether the AVX2 build of the step is in use.
    pub fn uses_avx2(&self) -> bool {
        self.avx2
    }

    /// One step of every lane: `q` (`q[i][lane]`) goes to the state after the step, with the road
    /// going linearly from `x_a` to `x_b` in each lane. Each lane's result has the bits of
    /// [`ExactDiscretization::step`] on that lane.
    #[inline]
    pub fn step(&self, q: &mut [Lanes; N], x_a: &Lanes, x_b: &Lanes) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is true only if the processor reported AVX2 (`has_avx2`), the one
            // requirement of calling a function built with `target_feature(enable = "avx2")`.
            unsafe { step_avx2(self, q, x_a, x_b) };
            return;
        }
        step_lanes(self, q, x_a, x_b);
    }
}

/// Whether the processor has AVX2 (x86-64 only; elsewhere the portable build runs).
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The lane step compiled for AVX2 (the same source as the portable one).
///
/// # Safety
/// The processor must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn step_avx2<const N: usize>(
    k: &LaneKernel<N>,
    q: &mut [Lanes; N],
    x_a: &Lanes,
    x_b: &Lanes,
) {
    step_lanes(k, q, x_a, x_b);
}

/// The lane step, lanes innermost (so the compiler vectorises across runs). The sums are taken
/// in [`ExactDiscretization::step`]'s order: Σⱼ Φᵢⱼqⱼ from j = 0, then + Γ0ᵢ·x_a, then
/// + Γ1ᵢ·(x_b − x_a).
#[inline(always)]
fn step_lanes<const N: usize>(k: &LaneKernel<N>, q: &mut [Lanes; N], x_a: &Lanes, x_b: &Lanes) {
    let mut dx = [0.0; LANES];
    for l in 0..LANES {
        dx[l] = x_b[l] - x_a[l];
    }
    let mut next = [[0.0; LANES]; N];
    for (i, out) in next.iter_mut().enumerate() {
        for l in 0..LANES {
            out[l] = k.phi[i][0][l] * q[0][l];
        }
        for (phi_ij, q_j) in k.phi[i].iter().zip(q.iter()).skip(1) {
            for l in 0..LANES {
                out[l] += phi_ij[l] * q_j[l];
            }
        }
        for l in 0..LANES {
            out[l] += k.gamma0[i][l] * x_a[l];
            out[l] += k.gamma1[i][l] * dx[l];
        }
    }
    *q = next;
}

/// Writes lane `l` of `q` (q[i][lane]).
fn set_lane<const N: usize>(q: &mut [Lanes; N], l: usize, v: &SVector<f64, N>) {
    for (q_i, v_i) in q.iter_mut().zip(v.iter()) {
        q_i[l] = *v_i;
    }
}

/// One run of a batch: a model (with its damper coefficient, fixed for the run) and its road.
#[derive(Clone, Copy)]
pub struct BatchCase<'a, M> {
    /// The quarter car; its [`QuarterCarModel::nominal_damper`] is the run's damper.
    pub model: M,
    /// The road under the tyre.
    pub road: &'a dyn Road,
}

/// One lane's run in progress.
struct Lane<'a, M, const N: usize> {
    case: &'a BatchCase<'a, M>,
    /// Its own solver, for the first step and the steps a breakpoint splits.
    solver: QuarterCarSolver<M, N>,
    linear: LinearModel<N>,
    grid: GridSteps<'a>,
    x: f64,
    x_dot: f64,
    /// Where the road was last read (its value at the end of the last step).
    road_at: Option<f64>,
}

impl<'a, M: QuarterCarModel<N> + Clone, const N: usize> Lane<'a, M, N> {
    /// The lane at t = 0 as [`crate::simulate()`] starts it, its first sample, and its
    /// discretisation.
    fn start(
        case: &'a BatchCase<'a, M>,
        opts: &RunOptions,
        steps: usize,
    ) -> Result<(Self, Sample, ExactDiscretization<N>), SolverError> {
        let road = case.road;
        let mut solver = QuarterCarSolver::new(case.model.clone(), SolverKind::Exact)?;
        solver.settle_on(road.x_left(0.0))?;
        solver.set_road(road.x(0.0), road.x_dot(0.0))?;
        let linear = case.model.linear_model(solver.damper());
        let d = ExactDiscretization::new(&linear.a, &linear.shifted_input(), opts.dt)?;
        let snap = solver.snapshot();
        let lane = Self {
            case,
            solver,
            linear,
            grid: GridSteps::new(road, opts.dt, steps),
            x: snap.x,
            x_dot: snap.x_dot,
            road_at: None,
        };
        let first = lane.sample(&snap.q, 0.0);
        Ok((lane, first, d))
    }

    /// The sample at time `t` with shifted state `q` (what `simulate` records).
    #[inline]
    fn sample(&self, q: &SVector<f64, N>, t: f64) -> Sample {
        let s = self.linear.physical_state(q, self.x);
        Sample {
            time: t,
            outputs: self
                .case
                .model
                .outputs(self.solver.damper(), &s, self.x, self.x_dot),
            road: self.x,
            damper: self.solver.damper(),
            energy: self.case.model.energy(&s, self.x),
        }
    }
}

/// One sample of one run of a batch: what a [`Trajectory`] holds at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time \[s\].
    pub time: f64,
    /// The outputs.
    pub outputs: Outputs,
    /// Road displacement \[m\].
    pub road: f64,
    /// Damper coefficient [N·s/m].
    pub damper: f64,
    /// Mechanical energy \[J\].
    pub energy: f64,
}

impl Trajectory {
    fn push_sample(&mut self, s: &Sample) {
        self.time.push(s.time);
        self.outputs.push(s.outputs);
        self.road.push(s.road);
        self.damper.push(s.damper);
        self.energy.push(s.energy);
        self.airborne.push(false);
    }
}

/// Runs every case from static equilibrium over its road with its model's damper, [`LANES`]
/// cases at a time; the result for case k is what `simulate(&cases[k].model, cases[k].road,
/// opts, DamperControl::Fixed, None)` returns, bit for bit, errors included.
/// With a solver other than [`SolverKind::Exact`] the cases are simply run one by one.
///
/// Full trajectories of many runs are mostly memory traffic (1.4 MB per 10 s at 1 kHz): to keep
/// only what is needed of each run, use [`run_batch`].
pub fn simulate_batch<M: QuarterCarModel<N> + Clone, const N: usize>(
    cases: &[BatchCase<'_, M>],
    opts: &RunOptions,
) -> Vec<Result<Trajectory, SolverError>> {
    let samples = opts.check().map_or(0, |n| n + 1);
    let mut trajs: Vec<Trajectory> = Vec::new();
    // Every case's memory is had before any runs, or no case runs (a memory limit refuses the
    // batch in one error per case instead of aborting part-way).
    let reserved = trajs.try_reserve(cases.len()).is_ok()
        && cases.iter().all(|_| {
            let mut t = Trajectory::default();
            let ok = t.try_reserve(samples).is_ok();
            trajs.push(t);
            ok
        });
    if !reserved {
        return cases
            .iter()
            .map(|_| Err(SolverError::OutOfMemory(samples)))
            .collect();
    }
    let done = run_batch(cases, opts, |k, s| trajs[k].push_sample(s));
    done.into_iter()
        .zip(trajs)
        .map(|(r, t)| r.map(|()| t))
        .collect()
}

/// Runs every case like [`simulate_batch`], handing each sample to `observe(case index, sample)`
/// instead of storing it: each case's samples arrive in time order, the cases' interleaved.
/// Returns, per case, `Ok` or the error that ended it (after which it is observed no more).
pub fn run_batch<M: QuarterCarModel<N> + Clone, const N: usize>(
    cases: &[BatchCase<'_, M>],
    opts: &RunOptions,
    mut observe: impl FnMut(usize, &Sample),
) -> Vec<Result<(), SolverError>> {
    if opts.solver != SolverKind::Exact {
        return cases
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let t = crate::simulate(&c.model, c.road, opts, crate::DamperControl::Fixed, None)?;
                for (i, time) in t.time.iter().enumerate() {
                    observe(
                        k,
                        &Sample {
                            time: *time,
                            outputs: t.outputs[i],
                            road: t.road[i],
                            damper: t.damper[i],
                            energy: t.energy[i],
                        },
                    );
                }
                Ok(())
            })
            .collect();
    }
    let steps = match opts.check() {
        Ok(n) => n,
        Err(e) => return cases.iter().map(|_| Err(e.clone())).collect(),
    };
    let mut out = Vec::with_capacity(cases.len());
    for (c, chunk) in cases.chunks(LANES).enumerate() {
        out.extend(run_chunk(chunk, opts, steps, |l, s| {
            observe(c * LANES + l, s)
        }));
    }
    out
}

/// One batch of at most [`LANES`] cases.
fn run_chunk<M: QuarterCarModel<N> + Clone, const N: usize>(
    chunk: &[BatchCase<'_, M>],
    opts: &RunOptions,
    steps: usize,
    mut observe: impl FnMut(usize, &Sample),
) -> Vec<Result<(), SolverError>> {
    let h = opts.dt;
    let mut lanes: Vec<Option<Lane<'_, M, N>>> = Vec::with_capacity(chunk.len());
    let mut results: Vec<Result<(), SolverError>> = Vec::with_capacity(chunk.len());
    let mut discretizations = Vec::with_capacity(LANES);
    let mut q = [[0.0; LANES]; N];
    for (l, case) in chunk.iter().enumerate() {
        match Lane::start(case, opts, steps) {
            Ok((lane, first, d)) => {
                observe(l, &first);
                let snap = lane.solver.snapshot();
                set_lane(&mut q, l, &snap.q);
                lanes.push(Some(lane));
                results.push(Ok(()));
                discretizations.push(d);
            }
            Err(e) => {
                lanes.push(None);
                results.push(Err(e));
                discretizations.push(ExactDiscretization {
                    h,
                    phi: nalgebra::SMatrix::zeros(),
                    gamma0: nalgebra::SMatrix::zeros(),
                    gamma1: nalgebra::SMatrix::zeros(),
                });
            }
        }
    }
    let kernel = LaneKernel::new(&discretizations);
    let mut x_a = [0.0; LANES];
    let mut x_b = [0.0; LANES];
    let mut x_dot_b = [0.0; LANES];
    // Lanes that take this step in the kernel.
    let mut in_kernel = [false; LANES];
    for k in 0..steps {
        // As `GridSteps` writes them: time is never accumulated.
        let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
        for (l, slot) in lanes.iter_mut().enumerate() {
            in_kernel[l] = false;
            let Some(lane) = slot else { continue };
            let (_, _, grid) = lane.grid.next().expect("one step per step");
            let r = if grid.is_plain(lane.road_at, t1) {
                // The solver's unsplit-step path, on the lane's arrays.
                let (x, x_dot) = lane.case.road.x_and_x_dot(t1);
                check_road(x, x_dot).map(|()| {
                    x_a[l] = lane.x;
                    x_b[l] = x;
                    x_dot_b[l] = x_dot;
                    in_kernel[l] = true;
                })
            } else {
                // Anything else: the case's own solver, from the lane's state.
                let snap = SolverSnapshot {
                    q: SVector::from_fn(|i, _| q[i][l]),
                    x: lane.x,
                    x_dot: lane.x_dot,
                    damper: lane.solver.damper(),
                    time: t0,
                };
                let road = lane.case.road;
                lane.solver
                    .restore(&snap)
                    .and_then(|()| lane.solver.advance_grid_step(road, t0, t1, h, grid))
            };
            if let Err(e) = r {
                results[l] = Err(e);
                *slot = None;
            }
        }
        kernel.step(&mut q, &x_a, &x_b);
        for (l, slot) in lanes.iter_mut().enumerate() {
            let Some(lane) = slot else { continue };
            if in_kernel[l] {
                let qv = SVector::<f64, N>::from_fn(|i, _| q[i][l]);
                // The solver's acceptance test, and its error.
                if let Err(e) = check_state(&qv, t0 + h) {
                    results[l] = Err(e);
                    *slot = None;
                    continue;
                }
                lane.x = x_b[l];
                lane.x_dot = x_dot_b[l];
            } else {
                // Stepped by its solver: its state replaces the kernel's.
                let s = lane.solver.snapshot();
                set_lane(&mut q, l, &s.q);
                lane.x = s.x;
                lane.x_dot = s.x_dot;
            }
            lane.road_at = Some(t1);
            let qv = SVector::<f64, N>::from_fn(|i, _| q[i][l]);
            observe(l, &lane.sample(&qv, t1));
        }
    }
    results
}
