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
use crate::simulate::{extend_times, RunOptions, Trajectory};
use crate::solver::{
    check_road, check_state, state_bound, QuarterCarSolver, SolverError, SolverKind, SolverSnapshot,
};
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

impl<const N: usize> LaneKernel<N> {
    /// Steps `steps` of a block of plain steps (no breakpoint near, roads in `roads`) for
    /// every lane, `x` the lanes' road displacement before the first of them (after the last
    /// on return): the kernel's step, [`check_state`]'s test lane by lane, and each `live`
    /// lane's sample recorded in `trajs` as [`general_step`] records it. Returns at the first
    /// step at which some live lanes' states leave the domain: that step's index and those
    /// lanes (their samples not recorded, the other lanes' recorded).
    #[allow(clippy::too_many_arguments)]
    fn plain_block(
        &self,
        e: &[Lanes; N],
        q: &mut [Lanes; N],
        x: &mut Lanes,
        roads: &RoadBlock,
        states: &mut [[Lanes; N]; BLOCK],
        steps: std::ops::Range<usize>,
        live: &[bool; LANES],
    ) -> Option<(usize, [bool; LANES])> {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is true only if the processor reported AVX2 (`has_avx2`), the one
            // requirement of calling a function built with `target_feature(enable = "avx2")`.
            return unsafe { plain_block_avx2(self, e, q, x, roads, states, steps, live) };
        }
        plain_block(self, e, q, x, roads, states, steps, live)
    }
}

/// [`LaneKernel::plain_block`] compiled for AVX2 (the same source as the portable one).
///
/// # Safety
/// The processor must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn plain_block_avx2<const N: usize>(
    k: &LaneKernel<N>,
    e: &[Lanes; N],
    q: &mut [Lanes; N],
    x: &mut Lanes,
    roads: &RoadBlock,
    states: &mut [[Lanes; N]; BLOCK],
    steps: std::ops::Range<usize>,
    live: &[bool; LANES],
) -> Option<(usize, [bool; LANES])> {
    plain_block(k, e, q, x, roads, states, steps, live)
}

/// [`LaneKernel::plain_block`]'s loop.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn plain_block<const N: usize>(
    k: &LaneKernel<N>,
    e: &[Lanes; N],
    q: &mut [Lanes; N],
    x: &mut Lanes,
    roads: &RoadBlock,
    states: &mut [[Lanes; N]; BLOCK],
    steps: std::ops::Range<usize>,
    live: &[bool; LANES],
) -> Option<(usize, [bool; LANES])> {
    let bound = state_bound();
    // All ones in a live lane, zero in another: a dead lane's state (whatever it holds) is
    // tested as 0, so that one test of all lanes tells whether a live one left the domain.
    let keep: [u64; LANES] = std::array::from_fn(|l| if live[l] { u64::MAX } else { 0 });
    // The state and road by value (in registers, not behind the caller's references).
    let (mut q_now, mut x_now) = (*q, *x);
    let mut end = None;
    for s in steps {
        let x_b = &roads.x[s];
        q_now = lane_step(k, &q_now, &x_now, x_b);
        x_now = *x_b;
        // `check_state`'s test, lane by lane (`abs() <= bound` is false for NaN and ±∞ too),
        // as all-ones masks so that it vectorises.
        let mut out = [0u64; LANES];
        for q_i in q_now.iter() {
            for l in 0..LANES {
                let v = f64::from_bits(q_i[l].to_bits() & keep[l]);
                out[l] |= if v.abs() <= bound { 0 } else { u64::MAX };
            }
        }
        for (st_i, (q_i, e_i)) in states[s].iter_mut().zip(q_now.iter().zip(e)) {
            for l in 0..LANES {
                st_i[l] = q_i[l] + e_i[l] * x_now[l];
            }
        }
        if out.iter().fold(0, |a, b| a | b) != 0 {
            end = Some((s, out.map(|o| o != 0)));
            break;
        }
    }
    (*q, *x) = (q_now, x_now);
    end
}

/// Records steps `steps` of lane `l` of a block in `traj`: its outputs and energy from the
/// physical state in `states`, the road in `roads` and the damper `c` (the model's functions
/// on the values `simulate` gives them: the same bits), and the road. Times are written later
/// ([`push_times`]).
fn record_block<M: QuarterCarModel<N>, const N: usize>(
    model: &M,
    c: f64,
    states: &[[Lanes; N]; BLOCK],
    roads: &RoadBlock,
    l: usize,
    steps: std::ops::Range<usize>,
    traj: &mut Trajectory,
) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the processor supports AVX2 (checked just above).
        return unsafe { record_block_avx2(model, c, states, roads, l, steps, traj) };
    }
    record_block_loop(model, c, states, roads, l, steps, traj)
}

/// [`record_block`] compiled for AVX2 (the same operations, no fused multiply-add).
///
/// # Safety
/// The processor must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn record_block_avx2<M: QuarterCarModel<N>, const N: usize>(
    model: &M,
    c: f64,
    states: &[[Lanes; N]; BLOCK],
    roads: &RoadBlock,
    l: usize,
    steps: std::ops::Range<usize>,
    traj: &mut Trajectory,
) {
    record_block_loop(model, c, states, roads, l, steps, traj)
}

/// [`record_block`]'s loop.
#[inline(always)]
fn record_block_loop<M: QuarterCarModel<N>, const N: usize>(
    model: &M,
    c: f64,
    states: &[[Lanes; N]; BLOCK],
    roads: &RoadBlock,
    l: usize,
    steps: std::ops::Range<usize>,
    traj: &mut Trajectory,
) {
    // Written straight into the spare capacity (no capacity check a sample), as
    // `solver::plain_steps` writes a run's samples.
    let n = steps.len();
    let Trajectory {
        outputs,
        energy,
        road,
        ..
    } = traj;
    outputs.reserve(n);
    energy.reserve(n);
    road.reserve(n);
    let (o0, e0, r0) = (outputs.len(), energy.len(), road.len());
    let slots = outputs.spare_capacity_mut()[..n]
        .iter_mut()
        .zip(&mut energy.spare_capacity_mut()[..n])
        .zip(&mut road.spare_capacity_mut()[..n]);
    for (((o, e), r), s) in slots.zip(steps) {
        let st = SVector::<f64, N>::from_fn(|i, _| states[s][i][l]);
        let (x, x_dot) = (roads.x[s][l], roads.x_dot[s][l]);
        o.write(model.outputs(c, &st, x, x_dot));
        e.write(model.energy(&st, x));
        r.write(x);
    }
    // SAFETY: each vector had room for `n` more (reserved above), and the loop, with no exit
    // before its end, wrote the first `n` spare slots of each (`steps` has `n` items).
    unsafe {
        outputs.set_len(o0 + n);
        energy.set_len(e0 + n);
        road.set_len(r0 + n);
    }
}

/// Records one sample in `traj`: the outputs and energy of physical state `s` on road `x`,
/// `x_dot` with damper `c` (what `simulate`'s output pass computes from the same values), and
/// the road.
#[inline(always)]
fn record<M: QuarterCarModel<N>, const N: usize>(
    model: &M,
    c: f64,
    s: &SVector<f64, N>,
    x: f64,
    x_dot: f64,
    traj: &mut Trajectory,
) {
    traj.outputs.push(model.outputs(c, s, x, x_dot));
    traj.energy.push(model.energy(s, x));
    traj.road.push(x);
}

/// Ends a lane's recorded samples as `simulate` ends a fixed-damper run's: the damper column
/// `c` and the times, sample k at k·dt from k = `first` (an integer as a float counter,
/// never accumulated time).
fn push_times(c: f64, dt: f64, first: f64, traj: &mut Trajectory) {
    traj.damper.resize(traj.road.len(), c);
    let count = traj.road.len().saturating_sub(traj.time.len());
    extend_times(&mut traj.time, dt, first, count);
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
    *q = lane_step(k, q, x_a, x_b);
}

/// [`step_lanes`] by value: the next state of every lane. Indexed loops of constant length
/// (unrolled and kept in registers; an iterator chain here compiled to a loop that stored
/// each partial sum and copied the result with a call to `memcpy`).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn lane_step<const N: usize>(
    k: &LaneKernel<N>,
    q: &[Lanes; N],
    x_a: &Lanes,
    x_b: &Lanes,
) -> [Lanes; N] {
    let mut dx = [0.0; LANES];
    for l in 0..LANES {
        dx[l] = x_b[l] - x_a[l];
    }
    let mut next = [[0.0; LANES]; N];
    for i in 0..N {
        let mut acc = [0.0; LANES];
        for l in 0..LANES {
            acc[l] = k.phi[i][0][l] * q[0][l];
        }
        for j in 1..N {
            for l in 0..LANES {
                acc[l] += k.phi[i][j][l] * q[j][l];
            }
        }
        for l in 0..LANES {
            acc[l] += k.gamma0[i][l] * x_a[l];
            acc[l] += k.gamma1[i][l] * dx[l];
        }
        next[i] = acc;
    }
    next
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

/// Checks the run's settings and every case's road against its step
/// ([`RunOptions::check_for`]) and returns the number of steps; or, when any is refused, one
/// error per case (its own, else the first case's refusal): no case runs.
fn check_cases<M>(
    cases: &[BatchCase<'_, M>],
    opts: &RunOptions,
) -> Result<usize, Vec<SolverError>> {
    let checks: Vec<Result<usize, SolverError>> =
        cases.iter().map(|c| opts.check_for(c.road)).collect();
    let first = checks.iter().find_map(|r| r.as_ref().err()).cloned();
    match (first, cases.is_empty()) {
        (None, false) => Ok(*checks[0].as_ref().expect("no refusal")),
        (None, true) => opts.check().map_err(|_| Vec::new()),
        (Some(first), _) => Err(checks
            .into_iter()
            .map(|r| r.err().unwrap_or_else(|| first.clone()))
            .collect()),
    }
}

/// Steps the lanes take together between road reads: each lane's road is read for this many
/// steps, then the lanes step through them in one loop.
const BLOCK: usize = 64;

/// Samples of a lane [`run_batch`] keeps before it finishes them (outputs, energy, time) and
/// hands them to its observer: a few tens of kB a lane, in cache.
const FLUSH: usize = 512;

/// One lane's run in progress.
struct Lane<'a, M, const N: usize> {
    case: &'a BatchCase<'a, M>,
    /// Its own solver, for the first step and the steps a breakpoint splits.
    solver: QuarterCarSolver<M, N>,
    grid: GridSteps<'a>,
    x: f64,
    x_dot: f64,
    /// Where the road was last read (its value at the end of the last step).
    road_at: Option<f64>,
}

impl<'a, M: QuarterCarModel<N> + Clone, const N: usize> Lane<'a, M, N> {
    /// The lane at t = 0 as [`crate::simulate()`] starts it, its first sample (outputs,
    /// energy, road) recorded in `traj`, its discretisation and its e (the physical state is
    /// q + e·x).
    fn start(
        case: &'a BatchCase<'a, M>,
        opts: &RunOptions,
        steps: usize,
        traj: &mut Trajectory,
    ) -> Result<(Self, ExactDiscretization<N>, SVector<f64, N>), SolverError> {
        let road = case.road;
        let mut solver = QuarterCarSolver::new(case.model.clone(), SolverKind::Exact)?;
        solver.settle_on(road.x_left(0.0))?;
        solver.set_road(road.x(0.0), road.x_dot(0.0))?;
        let linear = case.model.linear_model(solver.damper());
        let d = ExactDiscretization::new(&linear.a, &linear.shifted_input(), opts.dt)?;
        let (o, energy) = solver.outputs_and_energy();
        traj.outputs.push(o);
        traj.energy.push(energy);
        traj.road.push(solver.road());
        let lane = Self {
            case,
            grid: GridSteps::new(road, opts.dt, steps),
            x: solver.road(),
            x_dot: solver.road_velocity(),
            solver,
            road_at: None,
        };
        Ok((lane, d, linear.e))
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
    if opts.solver != SolverKind::Exact {
        return cases
            .iter()
            .map(|c| crate::simulate(&c.model, c.road, opts, crate::DamperControl::Fixed, None))
            .collect();
    }
    let steps = match check_cases(cases, opts) {
        Ok(n) => n,
        Err(refusals) => return refusals.into_iter().map(Err).collect(),
    };
    let samples = steps + 1;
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
    let mut out = Vec::with_capacity(cases.len());
    for (chunk, trajs) in cases.chunks(LANES).zip(trajs.chunks_mut(LANES)) {
        out.extend(run_chunk(chunk, opts, steps, trajs, usize::MAX, |_, _| {}));
    }
    out.into_iter()
        .zip(trajs)
        .zip(cases)
        .map(|((r, mut t), c)| {
            r.map(|()| {
                // As `simulate` ends a fixed-damper run.
                push_times(c.model.nominal_damper(), opts.dt, 0.0, &mut t);
                t.airborne.resize(t.time.len(), false);
                t
            })
        })
        .collect()
}

/// Runs every case like [`simulate_batch`], handing each sample to `observe(case index, sample)`
/// instead of storing it: each case's samples arrive in time order, the cases' interleaved (a
/// few hundred samples of one case, then of the next). Returns, per case, `Ok` or the error that
/// ended it (every sample before the error is observed, none after).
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
                observe_all(k, &t, &mut observe);
                Ok(())
            })
            .collect();
    }
    let steps = match check_cases(cases, opts) {
        Ok(n) => n,
        Err(refusals) => return refusals.into_iter().map(Err).collect(),
    };
    let mut out = Vec::with_capacity(cases.len());
    for (c, chunk) in cases.chunks(LANES).enumerate() {
        let mut buffers: Vec<Trajectory> = chunk
            .iter()
            .map(|_| {
                let mut t = Trajectory::default();
                t.reserve(FLUSH + BLOCK + 1);
                t
            })
            .collect();
        // Samples of each lane finished and observed so far (the next one's index).
        let mut done = [0usize; LANES];
        out.extend(run_chunk(
            chunk,
            opts,
            steps,
            &mut buffers,
            FLUSH,
            |l, t| {
                push_times(chunk[l].model.nominal_damper(), opts.dt, done[l] as f64, t);
                observe_all(c * LANES + l, t, &mut observe);
                done[l] += t.time.len();
                t.clear();
            },
        ));
    }
    out
}

/// Hands every sample of `t` to `observe(k, sample)`, in time order.
fn observe_all(k: usize, t: &Trajectory, observe: &mut impl FnMut(usize, &Sample)) {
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
}

/// The road of the next [`BLOCK`] plain steps, step by step, lane by lane.
struct RoadBlock {
    x: [Lanes; BLOCK],
    x_dot: [Lanes; BLOCK],
}

/// One batch of at most [`LANES`] cases, lane l's samples (outputs, energy and road:
/// [`Lane::start`], [`record_block`] and [`general_step`]) recorded in `trajs[l]`, the damper
/// and the times left to the caller ([`push_times`]). `flush(l, trajs[l])` is called when a
/// lane has `flush_every` samples or more, and for every lane with samples at the end.
fn run_chunk<M: QuarterCarModel<N> + Clone, const N: usize>(
    chunk: &[BatchCase<'_, M>],
    opts: &RunOptions,
    steps: usize,
    trajs: &mut [Trajectory],
    flush_every: usize,
    mut flush: impl FnMut(usize, &mut Trajectory),
) -> Vec<Result<(), SolverError>> {
    let h = opts.dt;
    let mut lanes: Vec<Option<Lane<'_, M, N>>> = Vec::with_capacity(chunk.len());
    let mut results: Vec<Result<(), SolverError>> = Vec::with_capacity(chunk.len());
    let mut discretizations = Vec::with_capacity(LANES);
    let mut q = [[0.0; LANES]; N];
    let mut e = [[0.0; LANES]; N];
    for (l, case) in chunk.iter().enumerate() {
        match Lane::start(case, opts, steps, &mut trajs[l]) {
            Ok((lane, d, e_l)) => {
                set_lane(&mut q, l, &lane.solver.snapshot().q);
                set_lane(&mut e, l, &e_l);
                lanes.push(Some(lane));
                results.push(Ok(()));
                discretizations.push(d);
            }
            Err(err) => {
                lanes.push(None);
                results.push(Err(err));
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
    let mut roads = Box::new(RoadBlock {
        x: [[0.0; LANES]; BLOCK],
        x_dot: [[0.0; LANES]; BLOCK],
    });
    let mut states = Box::new([[[0.0; LANES]; N]; BLOCK]);
    let mut k = 0;
    while k < steps && lanes.iter().any(Option::is_some) {
        // As `GridSteps` writes them: time is never accumulated (k below 2⁵³: exact).
        let k_f = k as f64;
        let mut n = plain_steps_ahead(&mut lanes, &mut roads, k_f, h, BLOCK.min(steps - k));
        if n > 0 {
            let mut x = [0.0; LANES];
            let mut live = [false; LANES];
            for (l, slot) in lanes.iter_mut().enumerate() {
                if let Some(lane) = slot {
                    lane.grid.skip_plain(n);
                    x[l] = lane.x;
                    live[l] = true;
                }
            }
            let mut from = 0;
            while from < n {
                let end =
                    kernel.plain_block(&e, &mut q, &mut x, &roads, &mut states, from..n, &live);
                // Steps from..to taken by every live lane; at `to` (if before n) those in `bad`
                // left the domain, the others took it.
                let (to, bad) = end.unwrap_or((n, [false; LANES]));
                let next = if end.is_some() { to + 1 } else { n };
                for (l, slot) in lanes.iter_mut().enumerate() {
                    let Some(lane) = slot else { continue };
                    let upto = if bad[l] { to } else { next };
                    let (model, c) = (&lane.case.model, lane.solver.damper());
                    record_block(model, c, &states, &roads, l, from..upto, &mut trajs[l]);
                    if bad[l] {
                        // The one-step path's error (`accept` at t0 + h), that step not taken.
                        results[l] = Err(SolverError::NonFinite((k_f + to as f64) * h + h));
                        *slot = None;
                        live[l] = false;
                    }
                }
                from = next;
            }
            let road_at = Some((k_f + n as f64) * h);
            for (l, slot) in lanes.iter_mut().enumerate() {
                if let Some(lane) = slot {
                    lane.x = x[l];
                    lane.x_dot = roads.x_dot[n - 1][l];
                    lane.road_at = road_at;
                }
            }
        } else {
            general_step(&mut lanes, &mut results, &kernel, &e, &mut q, k_f, h, trajs);
            n = 1;
        }
        k += n;
        for (l, t) in trajs.iter_mut().enumerate() {
            if t.road.len() >= flush_every {
                flush(l, t);
            }
        }
    }
    for (l, t) in trajs.iter_mut().enumerate() {
        if !t.road.is_empty() && flush_every != usize::MAX {
            flush(l, t);
        }
    }
    results
}

/// How many of the next steps (from step index `k_f`, at most `max`) every live lane can take
/// as plain steps ([`GridSteps::plain_run_len`]) with a road inside the domain
/// ([`check_road`]), their roads read into `roads` (consuming no step). 0: the next step is
/// not plain for some lane, or its road is refused: [`general_step`] takes it.
fn plain_steps_ahead<M, const N: usize>(
    lanes: &mut [Option<Lane<'_, M, N>>],
    roads: &mut RoadBlock,
    k_f: f64,
    h: f64,
    max: usize,
) -> usize {
    let mut n = max;
    for lane in lanes.iter_mut().flatten() {
        n = n.min(lane.grid.plain_run_len(lane.road_at, n));
    }
    for (l, slot) in lanes.iter().enumerate() {
        let Some(lane) = slot else { continue };
        // A road an earlier lane has read (a batch over one road): its values, not a new read.
        let shared = lanes[..l].iter().position(|o| {
            o.as_ref()
                .is_some_and(|o| same_road(o.case.road, lane.case.road))
        });
        if let Some(m) = shared {
            for s in 0..n {
                roads.x[s][l] = roads.x[s][m];
                roads.x_dot[s][l] = roads.x_dot[s][m];
            }
            continue;
        }
        // Step k + s ends at t1 = (k + s + 1)·h, as `GridSteps` computes it; one call a block.
        // On the stack: a field of the boxed `RoadBlock` (9 KB instead of 8 KB) moved where
        // glibc put the batch's small allocations and let it trim the heap after each batch,
        // so that the next one faulted all its 11 MB of samples in again (2.4× slower).
        let mut read = [(0.0, 0.0); BLOCK];
        lane.case.road.x_and_x_dot_on_grid(k_f, h, &mut read[..n]);
        for (s, &(x, x_dot)) in read[..n].iter().enumerate() {
            if check_road(x, x_dot).is_err() {
                // Up to the step before; that step goes by the general path (its error).
                n = s;
                break;
            }
            roads.x[s][l] = x;
            roads.x_dot[s][l] = x_dot;
        }
    }
    n
}

/// Whether `a` and `b` are one road: the same object of the same type (a zero-sized road of
/// another type may share its address). Two vtables of one type compare unequal at worst, and
/// then the road is read twice.
#[allow(ambiguous_wide_pointer_comparisons)]
fn same_road(a: &dyn Road, b: &dyn Road) -> bool {
    std::ptr::eq(a, b)
}

/// Step `k_f` of every live lane one by one: a plain step in the kernel, anything else (a
/// breakpoint near, the first step) by the lane's own solver, as the one-run path takes it; each
/// lane's sample recorded in `trajs`, a refused step ending that lane with its error.
#[allow(clippy::too_many_arguments)]
fn general_step<M: QuarterCarModel<N> + Clone, const N: usize>(
    lanes: &mut [Option<Lane<'_, M, N>>],
    results: &mut [Result<(), SolverError>],
    kernel: &LaneKernel<N>,
    e: &[Lanes; N],
    q: &mut [Lanes; N],
    k_f: f64,
    h: f64,
    trajs: &mut [Trajectory],
) {
    let (t0, t1) = (k_f * h, (k_f + 1.0) * h);
    let mut x_a = [0.0; LANES];
    let mut x_b = [0.0; LANES];
    let mut x_dot_b = [0.0; LANES];
    // Lanes that take this step in the kernel.
    let mut in_kernel = [false; LANES];
    for (l, slot) in lanes.iter_mut().enumerate() {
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
        if let Err(err) = r {
            results[l] = Err(err);
            *slot = None;
        }
    }
    kernel.step(q, &x_a, &x_b);
    for (l, slot) in lanes.iter_mut().enumerate() {
        let Some(lane) = slot else { continue };
        if in_kernel[l] {
            let qv = SVector::<f64, N>::from_fn(|i, _| q[i][l]);
            // The solver's acceptance test, and its error.
            if let Err(err) = check_state(&qv, t0 + h) {
                results[l] = Err(err);
                *slot = None;
                continue;
            }
            lane.x = x_b[l];
            lane.x_dot = x_dot_b[l];
        } else {
            // Stepped by its solver: its state replaces the kernel's.
            let s = lane.solver.snapshot();
            set_lane(q, l, &s.q);
            lane.x = s.x;
            lane.x_dot = s.x_dot;
        }
        lane.road_at = Some(t1);
        let s = SVector::<f64, N>::from_fn(|i, _| q[i][l] + e[i][l] * lane.x);
        let model = &lane.case.model;
        record(
            model,
            lane.solver.damper(),
            &s,
            lane.x,
            lane.x_dot,
            &mut trajs[l],
        );
    }
}
