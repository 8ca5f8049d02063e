//! Time steppers for the quarter-car models: the exact discretisation (default) and classic RK4.
//!
//! Both integrate the shifted state q = s − e·x (see [`crate::state_space`]), so a jump in the
//! road gives the exact impulse c2·Δx on the wheel in either of them.

use crate::discretization::{CubicDiscretization, DiscretizationCache, ExactDiscretization};
use crate::domain::Quantity;
use crate::grid::GridSteps;
use crate::models::QuarterCarModel;
use crate::outputs::Outputs;
use crate::road::{GridStep, Road};
use crate::state_space::LinearModel;
use nalgebra::{SMatrix, SVector};
use std::collections::HashMap;

/// A value the solver refuses; the state is left untouched.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// A damper coefficient that is negative or not finite.
    #[error("damper coefficient must be finite and non-negative, got {0}")]
    InvalidDamper(f64),
    /// A step size that is not positive and finite.
    #[error("step size must be positive and finite, got {0}")]
    InvalidStep(f64),
    /// A road value that is not finite or outside the displacement and velocity domain.
    #[error("road input must be finite and within ±1e4 m, ±1e4 m/s, got x = {0}, x_dot = {1}")]
    InvalidRoad(f64, f64),
    /// A step the matrix exponential cannot take for this system (see
    /// [`crate::domain::MAX_EXPONENT_NORM`]).
    #[error("step {h} s is too long for this system: ‖A·h‖ = {norm:e} exceeds 1e12 (parameters out of range?)")]
    TooStiff {
        /// The step \[s\].
        h: f64,
        /// The 1-norm of the scaled augmented matrix.
        norm: f64,
    },
    /// The explicit RK4 stepper is unstable for this step and system, or its state diverged.
    #[error("RK4 is unstable at dt = {h} s for this model (spectral radius {radius:.3} > 1): use a smaller --dt or the exact solver")]
    Unstable {
        /// The step \[s\].
        h: f64,
        /// Largest |R(λh)| of RK4's amplification over the system's eigenvalues.
        radius: f64,
    },
    /// The state became non-finite or left 1e3 × the displacement domain (diverged, or a run
    /// far outside what a suspension does).
    #[error("the state became non-finite or left ±1e7 (diverged) at t = {0} s")]
    NonFinite(f64),
    /// The slack tyre's search for a lift-off or landing instant did not close its bracket
    /// (it cannot for finite margins; the state then is not trusted).
    #[error(
        "the slack tyre's lift-off/landing search did not converge in the piece from t = {0} s"
    )]
    NoSwitch(f64),
    /// The run's samples do not fit in the memory this process may allocate (refused before
    /// the first step, instead of aborting on allocation part-way).
    #[error(
        "cannot allocate memory for a run of {0} samples: shorten the run or take a larger dt"
    )]
    OutOfMemory(usize),
    /// A parameter or run setting outside the input domain.
    #[error(transparent)]
    Param(#[from] crate::params::ParamError),
}

/// Everything needed to resume a solver bit-identically (FMU state, checkpoints).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSnapshot<const N: usize> {
    /// Shifted state q = s − e·x.
    pub q: SVector<f64, N>,
    /// Current road displacement \[m\].
    pub x: f64,
    /// Current road velocity [m/s] (used by outputs only).
    pub x_dot: f64,
    /// Current damper coefficient [N·s/m].
    pub damper: f64,
    /// Simulated time \[s\].
    pub time: f64,
}

/// Which stepper a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverKind {
    /// Matrix-exponential discretisation with first-order hold on the road (exact for a
    /// piecewise-linear road at any step).
    #[default]
    Exact,
    /// Matrix-exponential discretisation with a cubic Hermite hold through the road's x and ẋ
    /// at both ends of the step: exact for piecewise-cubic roads, O(dt⁴) on smooth ones.
    ExactCubic,
    /// Classic explicit fourth-order Runge–Kutta (cross-check; unstable above ~1.2 ms for the
    /// CS model at 2 openings).
    Rk4,
}

/// A quarter car advanced in time: holds the state, the road value and the damper setting.
///
/// With [`SolverKind::Exact`], [`QuarterCarSolver::advance`] is exact for a road that is linear
/// over the step. Discretisations are cached per (step, damper).
#[derive(Debug, Clone)]
pub struct QuarterCarSolver<M, const N: usize> {
    model: M,
    kind: SolverKind,
    linear: LinearModel<N>,
    b_tilde: SVector<f64, N>,
    q: SVector<f64, N>,
    x: f64,
    x_dot: f64,
    damper: f64,
    time: f64,
    cache: DiscretizationCache<N>,
    cubic: HashMap<(u64, u64), CubicDiscretization<N>>,
    rk4_checked: Option<(u64, u64)>,
    /// The time at which `advance_grid` last read the road (x, ẋ are its right limit there).
    road_at: Option<f64>,
}

/// Checks a damper coefficient against [`Quantity::Damping`].
#[inline]
pub fn check_damper(damper: f64) -> Result<(), SolverError> {
    if Quantity::Damping.contains(damper) {
        Ok(())
    } else {
        Err(SolverError::InvalidDamper(damper))
    }
}

/// Checks a model before any work: its damper ([`check_damper`], [`SolverError::InvalidDamper`]),
/// then every other parameter ([`QuarterCarModel::validate`], [`SolverError::Param`]).
pub fn check_model<M: QuarterCarModel<N>, const N: usize>(model: &M) -> Result<(), SolverError> {
    check_damper(model.nominal_damper())?;
    Ok(model.validate()?)
}

/// Checks a step the solver is asked to take: positive, finite and at most
/// [`Quantity::Step`]'s maximum. (Pieces of a step split at a road breakpoint may be shorter
/// than a run's smallest `dt`.)
#[inline]
pub fn check_step(h: f64) -> Result<(), SolverError> {
    // The maximum is finite, so the two comparisons refuse NaN and ±∞ too.
    if (h > 0.0) & (h <= Quantity::Step.bounds().1) {
        Ok(())
    } else {
        Err(SolverError::InvalidStep(h))
    }
}

/// Checks a grid step [`t0`, `t1`] of nominal length `h` (checked by [`check_step`]): both
/// ends times ([`Quantity::Time`], |t| ≤ 10⁹ s) and t1 − t0 equal to `h` up to
/// [`GridStep::SNAP`]·h and the rounding of t1 (a run's n-th step is t0 = n·h,
/// t1 = (n + 1)·h). Anything else ([0, 1e300] at h = 1 ms, a NaN end, t1 ≤ t0) is
/// [`SolverError::InvalidStep`] with t1 − t0.
#[inline]
pub fn check_grid_step(t0: f64, t1: f64, h: f64) -> Result<(), SolverError> {
    let t_max = Quantity::Time.bounds().1;
    let slack = GridStep::SNAP * h + 8.0 * f64::EPSILON * t1.abs();
    // False for NaN and ±∞ too.
    if t0.abs() <= t_max && t1.abs() <= t_max && (t1 - t0 - h).abs() <= slack {
        Ok(())
    } else {
        Err(SolverError::InvalidStep(t1 - t0))
    }
}

/// Checks a road value against [`Quantity::Displacement`] and [`Quantity::Velocity`].
#[inline]
pub fn check_road(x: f64, x_dot: f64) -> Result<(), SolverError> {
    if road_in_domain(x, x_dot) {
        Ok(())
    } else {
        Err(SolverError::InvalidRoad(x, x_dot))
    }
}

/// Whether a road value passes [`check_road`].
#[inline]
fn road_in_domain(x: f64, x_dot: f64) -> bool {
    let (x_lo, x_hi) = Quantity::Displacement.bounds();
    let (v_lo, v_hi) = Quantity::Velocity.bounds();
    // `Quantity::contains` for these two finite intervals (a comparison with NaN is false),
    // without its finiteness test and branches: every step checks its road value.
    debug_assert!(x_lo.is_finite() && x_hi.is_finite() && v_lo.is_finite() && v_hi.is_finite());
    (x >= x_lo) & (x <= x_hi) & (x_dot >= v_lo) & (x_dot <= v_hi)
}

/// Checks a state reached at time `t`: finite and within 1e3 × the displacement domain (a
/// state beyond it can only come from a diverging or absurd run); [`SolverError::NonFinite`]
/// otherwise.
#[inline]
pub fn check_state<const N: usize>(q: &SVector<f64, N>, t: f64) -> Result<(), SolverError> {
    if state_in_domain(q) {
        Ok(())
    } else {
        Err(SolverError::NonFinite(t))
    }
}

/// Whether a state passes [`check_state`].
#[inline]
fn state_in_domain<const N: usize>(q: &SVector<f64, N>) -> bool {
    let bound = state_bound();
    // `abs() <= bound` is false for NaN and ±∞ too; no early exit (branch-free).
    q.iter().fold(true, |ok, v| ok & (v.abs() <= bound))
}

/// The largest |q| a state may have ([`check_state`]): 1e3 × the displacement domain.
#[inline]
pub(crate) fn state_bound() -> f64 {
    let (lo, hi) = Quantity::Displacement.bounds();
    hi.max(-lo) * 1e3
}

/// Where a run of plain steps ([`QuarterCarSolver::advance_plain_steps`]) is: the shifted
/// state, the road's displacement and velocity, and the next step's index k as a float.
struct PlainRun<const N: usize> {
    q: SVector<f64, N>,
    x: f64,
    x_dot: f64,
    k: f64,
}

/// Where [`QuarterCarSolver::advance_plain_steps`] writes each step's sample: `sample` makes
/// it from the physical state q + e·x and the road velocity, `samples` takes it and `road`
/// the road displacement.
pub(crate) struct PlainSink<'a, S, F> {
    /// Makes a sample of the physical state and the road velocity.
    pub sample: F,
    /// The samples, one a step.
    pub samples: &'a mut Vec<S>,
    /// The road displacement, one a step.
    pub road: &'a mut Vec<f64>,
}

/// `count` plain grid steps of length `h` from step `run.k` with the discretisation `d`
/// (the one-step fast path's arithmetic in its order: the same bits), each step's physical
/// state q + `e`·x and road written to `sink`. Stops at the first refused step, not taking it.
#[inline(always)]
fn plain_steps<S, F: Fn(&SVector<f64, N>, f64) -> S, const N: usize>(
    d: &ExactDiscretization<N>,
    e: &SVector<f64, N>,
    road: &dyn Road,
    h: f64,
    count: usize,
    run: &mut PlainRun<N>,
    sink: &mut PlainSink<S, F>,
) -> Result<(), SolverError> {
    let PlainRun {
        mut q,
        mut x,
        mut x_dot,
        mut k,
    } = *run;
    // The road is read a block ahead, in one virtual call (a call in the step loop would
    // spill the state around it), then the block is stepped whole; a refused road value or
    // state sends the block through the one-step-at-a-time loop below, which fails at that
    // value's step with its error.
    const AHEAD: usize = 64;
    let mut roads = [(0.0, 0.0); AHEAD];
    let mut left = count;
    let result = 'run: loop {
        if left == 0 {
            break Ok(());
        }
        let n = left.min(AHEAD);
        // Step k runs from t0 = k·h to t1 = (k + 1)·h, as `GridSteps` computes them.
        road.x_and_x_dot_on_grid(k, h, &mut roads[..n]);
        // The block's steps write their samples and road straight into the spare capacity: no
        // capacity check and no call a step, so the state stays in registers. The road's and
        // the states' domain tests are folded over the block; a block with a refused value is
        // stepped again below, one checked step at a time, to stop at that value's step.
        let (samples_before, road_before) = (sink.samples.len(), sink.road.len());
        sink.samples.reserve(n);
        sink.road.reserve(n);
        let (mut q_b, mut x_a, mut all_in) = (q, x, true);
        let slots = sink.samples.spare_capacity_mut()[..n]
            .iter_mut()
            .zip(&mut sink.road.spare_capacity_mut()[..n]);
        for ((sample, road_x), &(x_b, x_dot_b)) in slots.zip(&roads[..n]) {
            all_in &= road_in_domain(x_b, x_dot_b);
            q_b = d.step(&q_b, x_a, x_b);
            all_in &= state_in_domain(&q_b);
            x_a = x_b;
            sample.write((sink.sample)(&(q_b + e * x_b), x_dot_b));
            road_x.write(x_b);
        }
        if all_in {
            // SAFETY: `reserve(n)` made room for `n` more samples and road values, and the
            // loop above, which has no exit before its end, wrote the first `n` spare slots of
            // both.
            unsafe {
                sink.samples.set_len(samples_before + n);
                sink.road.set_len(road_before + n);
            }
            (q, x, x_dot) = (q_b, x_a, roads[n - 1].1);
            // k + n is an integer below 2⁵³: the same k as n additions of 1.
            k += n as f64;
        } else {
            for &(x_b, x_dot_b) in &roads[..n] {
                // The road first: a refused road value ends the run before its step.
                if let Err(err) = check_road(x_b, x_dot_b) {
                    break 'run Err(err);
                }
                let q_b = d.step(&q, x, x_b);
                if !state_in_domain(&q_b) {
                    // The time `accept` reports in the one-step path: t0 + h.
                    break 'run Err(SolverError::NonFinite(k * h + h));
                }
                (q, x, x_dot) = (q_b, x_b, x_dot_b);
                k += 1.0;
                sink.samples.push((sink.sample)(&(q + e * x), x_dot));
                sink.road.push(x);
            }
        }
        left -= n;
    };
    *run = PlainRun { q, x, x_dot, k };
    result
}

/// [`plain_steps`] compiled for AVX2 (the same source and operations, no fused multiply-add:
/// the same bits, the kernel's products four at a time).
///
/// # Safety
/// The processor must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn plain_steps_avx2<S, F: Fn(&SVector<f64, N>, f64) -> S, const N: usize>(
    d: &ExactDiscretization<N>,
    e: &SVector<f64, N>,
    road: &dyn Road,
    h: f64,
    count: usize,
    run: &mut PlainRun<N>,
    sink: &mut PlainSink<S, F>,
) -> Result<(), SolverError> {
    plain_steps(d, e, road, h, count, run, sink)
}

/// Largest |R(λh)| over the eigenvalues λ of `a`, with R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 the
/// amplification of classic RK4: above 1 the explicit stepper diverges. NaN where the
/// eigenvalues cannot be computed ([`crate::state_space::eigenvalues_of`]).
pub fn rk4_spectral_radius<const N: usize>(a: &SMatrix<f64, N, N>, h: f64) -> f64 {
    let Some(eigenvalues) = crate::state_space::eigenvalues_of(a) else {
        return f64::NAN;
    };
    eigenvalues
        .iter()
        .map(|l| {
            let z = *l * h;
            let r = nalgebra::Complex::new(1.0, 0.0)
                + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
            r.norm()
        })
        .fold(0.0, f64::max)
}

impl<M: QuarterCarModel<N>, const N: usize> QuarterCarSolver<M, N> {
    /// The model at rest in static equilibrium over a flat road, at time 0, with the model's
    /// own damper ([`QuarterCarModel::nominal_damper`]: c1's one home; [`Self::set_damper`]
    /// changes it later). The model is checked first ([`check_model`]).
    pub fn new(model: M, kind: SolverKind) -> Result<Self, SolverError> {
        check_model(&model)?;
        let damper = model.nominal_damper();
        let linear = model.linear_model(damper);
        Ok(Self {
            b_tilde: linear.shifted_input(),
            linear,
            model,
            kind,
            q: SVector::zeros(),
            x: 0.0,
            x_dot: 0.0,
            damper,
            time: 0.0,
            cache: DiscretizationCache::new(),
            cubic: HashMap::new(),
            rk4_checked: None,
            road_at: None,
        })
    }

    /// The model being solved.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The stepper in use.
    pub fn kind(&self) -> SolverKind {
        self.kind
    }

    /// How many distinct exact discretisations (matrix exponentials) are cached: one per step
    /// length and damper value used.
    pub fn cached_discretizations(&self) -> usize {
        self.cache.len() + self.cubic.len()
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Current damper coefficient [N·s/m].
    #[inline]
    pub fn damper(&self) -> f64 {
        self.damper
    }

    /// Current road displacement \[m\].
    #[inline]
    pub fn road(&self) -> f64 {
        self.x
    }

    /// Current road velocity [m/s] (the right limit at [`Self::time`]; outputs only).
    #[inline]
    pub fn road_velocity(&self) -> f64 {
        self.x_dot
    }

    /// Changes the damper coefficient from now on; the physical state is continuous.
    pub fn set_damper(&mut self, damper: f64) -> Result<(), SolverError> {
        check_damper(damper)?;
        if damper.to_bits() == self.damper.to_bits() {
            return Ok(());
        }
        let s = self.state();
        self.damper = damper;
        self.linear = self.model.linear_model(damper);
        self.b_tilde = self.linear.shifted_input();
        self.q = self.linear.shifted_state(&s, self.x);
        Ok(())
    }

    /// Sets the road to `x` now. A change of x is a jump: through the tyre damping it changes
    /// the wheel velocity at once (impulse c2·Δx), exactly as a step road does.
    pub fn set_road(&mut self, x: f64, x_dot: f64) -> Result<(), SolverError> {
        check_road(x, x_dot)?;
        self.road_at = None;
        self.x = x;
        self.x_dot = x_dot;
        Ok(())
    }

    /// Advances by `h` with the road going from its current value to `x_end`: linearly with
    /// [`SolverKind::Exact`] and RK4, along the cubic through the current (x, ẋ) and
    /// (`x_end`, `x_dot_end`) with [`SolverKind::ExactCubic`]; `x_dot_end` is the road velocity
    /// reported afterwards. A refused step (bad value, a step the exponential cannot take, RK4
    /// unstable or diverging) leaves the solver unchanged.
    pub fn advance(&mut self, h: f64, x_end: f64, x_dot_end: f64) -> Result<(), SolverError> {
        check_step(h)?;
        check_road(x_end, x_dot_end)?;
        // The exact step inline (the quarter-car FMUs' step), the others out of line: their
        // registers and stack would otherwise be saved and set up on every exact call too.
        match self.kind {
            SolverKind::Exact => self.take_exact_step(h, x_end)?,
            SolverKind::ExactCubic => {
                let q = self.cubic_step(h, x_end, x_dot_end)?;
                self.accept(q, self.time + h)?;
            }
            SolverKind::Rk4 => {
                let q = self.rk4_step(h, x_end)?;
                self.accept(q, self.time + h)?;
            }
        }
        self.x = x_end;
        self.x_dot = x_dot_end;
        Ok(())
    }

    /// Takes one exact step of `h` from the stored state with the road going from its
    /// current displacement to `x_b` (state and time; the road is the caller's), with the
    /// cached discretisation; nothing changed on error.
    #[inline(always)]
    fn take_exact_step(&mut self, h: f64, x_b: f64) -> Result<(), SolverError> {
        #[cfg(target_arch = "x86_64")]
        if crate::batch::has_avx2() {
            // SAFETY: the processor reported AVX2 (`has_avx2`), the one requirement of
            // `take_exact_step_avx2`.
            return unsafe { self.take_exact_step_avx2(h, x_b) };
        }
        self.take_exact_step_portable(h, x_b)
    }

    /// [`Self::take_exact_step`] compiled for AVX2 (the same source and bits: no FMA). Why: the
    /// step reads the state the last call stored, and compiled for SSE2 it reads each
    /// component with a 16-byte load at an 8-byte offset, half of which span two of the
    /// last call's 16-byte stores; such a load cannot be forwarded from the stores and waits
    /// for them to reach the cache, on the step's dependent chain (7 ns of a 20 ns call
    /// here). AVX2 reads each component with one 8-byte broadcast.
    ///
    /// # Safety
    /// The processor must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn take_exact_step_avx2(&mut self, h: f64, x_b: f64) -> Result<(), SolverError> {
        self.take_exact_step_portable(h, x_b)
    }

    /// [`Self::take_exact_step`] in the instruction set its caller is compiled for.
    #[inline(always)]
    fn take_exact_step_portable(&mut self, h: f64, x_b: f64) -> Result<(), SolverError> {
        let d = self
            .cache
            .get_or_insert(h, self.damper, &self.linear.a, &self.b_tilde)?;
        let q = d.step(&self.q, self.x, x_b);
        self.accept(q, self.time + h)
    }

    /// The state after [`Self::advance`]'s step with [`SolverKind::ExactCubic`] (nothing
    /// changed).
    #[inline(never)]
    fn cubic_step(
        &mut self,
        h: f64,
        x_end: f64,
        x_dot_end: f64,
    ) -> Result<SVector<f64, N>, SolverError> {
        let key = (h.to_bits(), self.damper.to_bits());
        if !self.cubic.contains_key(&key) {
            let d = CubicDiscretization::new(&self.linear.a, &self.b_tilde, h)?;
            if self.cubic.len() >= DiscretizationCache::<N>::CAPACITY {
                self.cubic.clear();
            }
            self.cubic.insert(key, d);
        }
        let start = (self.x, self.x_dot);
        Ok(self.cubic[&key].step_hermite(&self.q, start, (x_end, x_dot_end)))
    }

    /// The state after [`Self::advance`]'s step with [`SolverKind::Rk4`] (nothing changed).
    #[inline(never)]
    fn rk4_step(&mut self, h: f64, x_end: f64) -> Result<SVector<f64, N>, SolverError> {
        self.check_rk4(h)?;
        let x_start = self.x;
        let road = |tau: f64| x_start + (x_end - x_start) * tau / h;
        Ok(self.rk4(h, road))
    }

    /// Refuses an RK4 step at which the stepper is unstable for the current system (checked once
    /// per (step, damper)).
    fn check_rk4(&mut self, h: f64) -> Result<(), SolverError> {
        let key = (h.to_bits(), self.damper.to_bits());
        if self.rk4_checked == Some(key) {
            return Ok(());
        }
        let radius = rk4_spectral_radius(&self.linear.a, h);
        // A hair above 1 is rounding on an undamped mode, not growth.
        if radius.is_nan() || radius > 1.0 + 1e-9 {
            return Err(SolverError::Unstable { h, radius });
        }
        self.rk4_checked = Some(key);
        Ok(())
    }

    /// Takes `q` as the new shifted state at time `t` if it is finite within the displacement
    /// domain (a state beyond it can only come from a diverging or absurd run).
    #[inline]
    fn accept(&mut self, q: SVector<f64, N>, t: f64) -> Result<(), SolverError> {
        check_state(&q, t)?;
        self.q = q;
        self.time = t;
        Ok(())
    }

    /// Advances by `h` along `road` from the current time (see [`Self::advance_grid`]).
    pub fn advance_on(&mut self, road: &dyn Road, h: f64) -> Result<(), SolverError> {
        let t0 = self.time;
        self.advance_grid(road, t0, t0 + h, h)
    }

    /// Advances over the grid step [`t0`, `t1`] of nominal length `h` along `road` (a run's
    /// n-th step is t0 = n·h, t1 = (n + 1)·h: time is never accumulated). The road is sampled
    /// exactly by RK4 and linearly interpolated by the exact stepper; breakpoints inside the step
    /// split it (see [`GridStep`]) so that a step or a CSV kink is honoured exactly, and an
    /// unsplit step uses `h` itself, so a fixed-step run computes one matrix exponential. On
    /// error the solver is left as it was.
    pub fn advance_grid(
        &mut self,
        road: &dyn Road,
        t0: f64,
        t1: f64,
        h: f64,
    ) -> Result<(), SolverError> {
        self.advance_grid_step(road, t0, t1, h, &GridStep::new(road, t0, t1))
    }

    /// [`Self::advance_grid`] with the step's breakpoints already found (`grid` is the
    /// [`GridStep`] of [`t0`, `t1`] over `road`, e.g. from [`crate::road::GridSteps`]).
    pub fn advance_grid_step(
        &mut self,
        road: &dyn Road,
        t0: f64,
        t1: f64,
        h: f64,
        grid: &GridStep,
    ) -> Result<(), SolverError> {
        check_step(h)?;
        check_grid_step(t0, t1, h)?;
        self.advance_grid_step_checked(road, t0, t1, h, grid)
    }

    /// [`Self::advance_grid_step`] for a step already known to pass [`check_step`] and
    /// [`check_grid_step`] (a run's own [`crate::grid::GridSteps`] over a checked `dt`).
    #[inline]
    pub(crate) fn advance_grid_step_checked(
        &mut self,
        road: &dyn Road,
        t0: f64,
        t1: f64,
        h: f64,
        grid: &GridStep,
    ) -> Result<(), SolverError> {
        debug_assert!(check_step(h).is_ok() && check_grid_step(t0, t1, h).is_ok());
        if self.kind == SolverKind::Exact && grid.is_plain(self.road_at, t1) {
            // The common step (smooth road, started where the last one ended): the general
            // path below computes the same bits, with one road read and no rollback copy.
            let (x_b, x_dot_b) = road.x_and_x_dot(t1);
            check_road(x_b, x_dot_b)?;
            self.take_exact_step(h, x_b)?;
            self.time = t1;
            self.x = x_b;
            self.x_dot = x_dot_b;
            self.road_at = Some(t1);
            return Ok(());
        }
        let before = self.snapshot();
        let r = self.advance_pieces(road, grid, t1, h);
        if r.is_err() {
            // Pieces already taken are undone: a refused step changes nothing.
            self.restore(&before)?;
        }
        r
    }

    /// Takes the run's next grid steps from `steps` while they are plain
    /// ([`GridSteps::next_plain_run`]), at most `max` of them, with [`SolverKind::Exact`] and
    /// the damper held: the fast path of [`Self::advance_grid_step_checked`] (the same bits,
    /// the same errors at the same step), with the discretisation looked up once for a run of
    /// steps instead of every step and the state kept in registers. Each step's sample, made by
    /// `sink.sample` from its physical state ([`Self::state`]) and road velocity, goes to
    /// `sink.samples`, its road displacement to `sink.road`. Returns how many
    /// steps were taken; 0 for another stepper. `steps` must be the run's own grid over a
    /// checked `h`. On error the failing step is not taken (those before it are) and the run
    /// is over (`steps` may be past that step).
    #[inline]
    pub(crate) fn advance_plain_steps<S, F: Fn(&SVector<f64, N>, f64) -> S>(
        &mut self,
        road: &dyn Road,
        steps: &mut GridSteps,
        h: f64,
        max: usize,
        sink: &mut PlainSink<S, F>,
    ) -> Result<usize, SolverError> {
        if self.kind != SolverKind::Exact {
            return Ok(0);
        }
        let mut taken = 0;
        while let Some((first, count)) = steps.next_plain_run(self.road_at, max - taken) {
            let d = *self
                .cache
                .get_or_insert(h, self.damper, &self.linear.a, &self.b_tilde)?;
            let mut run = PlainRun {
                q: self.q,
                x: self.x,
                x_dot: self.x_dot,
                k: first,
            };
            let e = self.linear.e;
            #[cfg(target_arch = "x86_64")]
            let result = if crate::batch::has_avx2() {
                // SAFETY: the processor supports AVX2 (checked just above).
                unsafe { plain_steps_avx2(&d, &e, road, h, count, &mut run, sink) }
            } else {
                plain_steps(&d, &e, road, h, count, &mut run, sink)
            };
            #[cfg(not(target_arch = "x86_64"))]
            let result = plain_steps(&d, &e, road, h, count, &mut run, sink);
            let PlainRun { q, x, x_dot, k } = run;
            taken += (k - first) as usize;
            let t = k * h;
            self.q = q;
            self.x = x;
            self.x_dot = x_dot;
            self.time = t;
            self.road_at = Some(t);
            result?;
        }
        Ok(taken)
    }

    fn advance_pieces(
        &mut self,
        road: &dyn Road,
        grid: &GridStep,
        t1: f64,
        h: f64,
    ) -> Result<(), SolverError> {
        let mut a = grid.start;
        let ends = grid.cuts.iter().copied().chain(std::iter::once(grid.end));
        let pieces = grid.cuts.len() + 1;
        // Where the road is smooth at t1 its left and right values are one evaluation, used for
        // the end of this step and the start of the next (an ISO road costs 2,000 cosines).
        let smooth_end = grid.end == t1 && !grid.end_is_breakpoint;
        let mut at_end = None;
        let road_at = self.road_at.take();
        for (i, b) in ends.enumerate() {
            // An unsplit step has exactly the nominal length.
            let hh = if pieces == 1 { h } else { b - a };
            if hh <= 0.0 {
                continue;
            }
            if !(i == 0 && road_at == Some(a)) {
                let (x, x_dot) = road.x_and_x_dot(a);
                self.set_road(x, x_dot)?;
            }
            let (x_b, x_dot_b) = if i + 1 == pieces && smooth_end {
                let v = road.x_and_x_dot(b);
                at_end = Some(v);
                v
            } else if self.kind == SolverKind::ExactCubic {
                (road.x_left(b), road.x_dot_left(b))
            } else {
                (road.x_left(b), road.x_dot(b))
            };
            match self.kind {
                SolverKind::Exact | SolverKind::ExactCubic => self.advance(hh, x_b, x_dot_b)?,
                SolverKind::Rk4 => {
                    self.check_rk4(hh)?;
                    check_road(x_b, 0.0)?;
                    let sample = |tau: f64| {
                        if tau >= hh {
                            x_b
                        } else {
                            road.x(a + tau)
                        }
                    };
                    let q = self.rk4(hh, sample);
                    self.accept(q, self.time + hh)?;
                    self.x = x_b;
                }
            }
            a = b;
        }
        // Land exactly on t1 and take the right limit there.
        self.time = t1;
        let (x, x_dot) = at_end.unwrap_or_else(|| road.x_and_x_dot(grid.end_sample));
        self.set_road(x, x_dot)?;
        self.road_at = Some(t1);
        Ok(())
    }

    fn rk4(&self, h: f64, road: impl Fn(f64) -> f64) -> SVector<f64, N> {
        let f = |q: &SVector<f64, N>, tau: f64| self.linear.a * q + self.b_tilde * road(tau);
        let q = self.q;
        let k1 = f(&q, 0.0);
        let k2 = f(&(q + k1 * (h / 2.0)), h / 2.0);
        let k3 = f(&(q + k2 * (h / 2.0)), h / 2.0);
        let k4 = f(&(q + k3 * h), h);
        q + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
    }

    /// Physical state s (deviations from static equilibrium).
    #[inline]
    pub fn state(&self) -> SVector<f64, N> {
        self.linear.physical_state(&self.q, self.x)
    }

    /// Replaces the physical state, keeping time, road and damper.
    pub fn set_state(&mut self, s: &SVector<f64, N>) {
        self.q = self.linear.shifted_state(s, self.x);
    }

    /// The outputs now.
    #[inline]
    pub fn outputs(&self) -> Outputs {
        self.model
            .outputs(self.damper, &self.state(), self.x, self.x_dot)
    }

    /// Total mechanical energy now \[J\].
    #[inline]
    pub fn energy(&self) -> f64 {
        self.model.energy(&self.state(), self.x)
    }

    /// [`Self::outputs`] and [`Self::energy`] together (the physical state computed once).
    #[inline]
    pub fn outputs_and_energy(&self) -> (Outputs, f64) {
        let s = self.state();
        (
            self.model.outputs(self.damper, &s, self.x, self.x_dot),
            self.model.energy(&s, self.x),
        )
    }

    /// Everything needed to resume from here.
    pub fn snapshot(&self) -> SolverSnapshot<N> {
        SolverSnapshot {
            q: self.q,
            x: self.x,
            x_dot: self.x_dot,
            damper: self.damper,
            time: self.time,
        }
    }

    /// Resumes from a snapshot taken from a solver of the same model.
    pub fn restore(&mut self, snap: &SolverSnapshot<N>) -> Result<(), SolverError> {
        check_damper(snap.damper)?;
        // Finite, not the run domains: a Model Exchange importer may have set any finite state.
        let road_finite = snap.x.is_finite() && snap.x_dot.is_finite();
        if !(snap.time.is_finite() && road_finite && snap.q.iter().all(|v| v.is_finite())) {
            return Err(SolverError::InvalidRoad(snap.x, snap.x_dot));
        }
        if snap.damper.to_bits() != self.damper.to_bits() {
            self.damper = snap.damper;
            self.linear = self.model.linear_model(snap.damper);
            self.b_tilde = self.linear.shifted_input();
        }
        self.q = snap.q;
        self.x = snap.x;
        self.x_dot = snap.x_dot;
        self.time = snap.time;
        self.road_at = None;
        Ok(())
    }

    /// Back to rest at time 0 over a flat road, damper unchanged.
    pub fn reset(&mut self) {
        self.road_at = None;
        self.q = SVector::zeros();
        self.x = 0.0;
        self.x_dot = 0.0;
        self.time = 0.0;
    }
}

impl<M: QuarterCarModel<N>, const N: usize> QuarterCarSolver<M, N> {
    /// Puts the model at rest in static equilibrium over a flat road at height `x0`
    /// (the state solving A·s + b·x0 = 0), keeping time and damper.
    pub fn settle_on(&mut self, x0: f64) -> Result<(), SolverError> {
        self.set_road(x0, 0.0)?;
        let a = nalgebra::DMatrix::from_fn(N, N, |i, j| self.linear.a[(i, j)]);
        let rhs = nalgebra::DVector::from_fn(N, |i, _| -self.linear.b[i] * x0);
        let s = a
            .lu()
            .solve(&rhs)
            // `+ 0.0` turns the −0 of a run from rest into +0 (clean CSVs).
            .map(|v| SVector::<f64, N>::from_fn(|i, _| v[i] + 0.0))
            .unwrap_or_else(SVector::zeros);
        self.set_state(&s);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{ChangingStiffnessModel, PassiveModel};
    use crate::params::PassiveParams;

    /// Runs `model` on `road` as `simulate` steps it (the general path where a step is not
    /// plain, `advance_plain_steps` where it is) and step by step, up to the refused step, and
    /// checks that both give the same error and the same samples, each taken step's.
    fn same_samples_up_to_the_refusal<M: QuarterCarModel<N> + Clone, const N: usize>(
        model: &M,
        road: &dyn Road,
        h: f64,
    ) -> usize {
        let start = || {
            let mut s = QuarterCarSolver::new(model.clone(), SolverKind::Exact).unwrap();
            s.settle_on(road.x_left(0.0)).unwrap();
            s.set_road(road.x(0.0), road.x_dot(0.0)).unwrap();
            s
        };
        let mut r = start();
        let mut want = Vec::new();
        let want_err = loop {
            let k = want.len() as f64;
            match r.advance_grid(road, k * h, (k + 1.0) * h, h) {
                Ok(()) => want.push((r.state(), r.road(), r.road_velocity())),
                Err(err) => break err,
            }
        };
        let mut s = start();
        let mut grid = GridSteps::new(road, h, want.len() + 10);
        let (mut samples, mut road_x) = (Vec::new(), Vec::new());
        let got_err = loop {
            let mut sink = PlainSink {
                sample: |q: &SVector<f64, N>, x_dot: f64| (*q, x_dot),
                samples: &mut samples,
                road: &mut road_x,
            };
            match s.advance_plain_steps(road, &mut grid, h, usize::MAX, &mut sink) {
                Err(err) => break err,
                Ok(taken) if taken > 0 => continue,
                Ok(_) => {}
            }
            let (t0, t1, g) = grid.next().expect("refused before the grid's end");
            if let Err(err) = s.advance_grid_step_checked(road, t0, t1, h, g) {
                break err;
            }
            samples.push((s.state(), s.road_velocity()));
            road_x.push(s.road());
        };
        assert_eq!(format!("{got_err:?}"), format!("{want_err:?}"));
        assert_eq!(samples.len(), want.len());
        for (k, (((q, x_dot), x), w)) in samples.iter().zip(&road_x).zip(&want).enumerate() {
            assert_eq!((q, *x, *x_dot), (&w.0, w.1, w.2), "step {k}");
        }
        want.len()
    }

    /// A sine of 1 cm at 3 Hz that leaves the displacement domain (2·10⁴ m) from `bad_from` on.
    struct SineThenOut {
        bad_from: f64,
    }

    impl Road for SineThenOut {
        fn x(&self, t: f64) -> f64 {
            if t >= self.bad_from {
                2e4
            } else {
                0.01 * (6.0 * std::f64::consts::PI * t).sin()
            }
        }
        fn x_dot(&self, t: f64) -> f64 {
            if t >= self.bad_from {
                0.0
            } else {
                0.06 * std::f64::consts::PI * (6.0 * std::f64::consts::PI * t).cos()
            }
        }
        fn describe(&self) -> String {
            format!("sine, out of the domain from {} s", self.bad_from)
        }
    }

    /// A block of plain steps with a refused value is re-stepped one checked step at a time:
    /// the sink then holds one sample a step taken (the physical state q + e·x, e ≠ 0 with
    /// tyre damping), each the step-by-step solver's, and the error is that solver's.
    /// (`simulate` empties a failed run's trajectory, so only this direct call sees them.)
    /// The refused value is the road's: a car in its domain is stable and its state cannot
    /// leave the bound (the state's refusal is tested with unstable cars in
    /// `tests/grid_steps.rs`).
    #[test]
    fn a_refused_block_keeps_the_samples_of_the_steps_it_took() {
        let h = 1e-3;
        let passive = PassiveModel::new(PassiveParams {
            c_tire: 50.0,
            ..PassiveParams::default()
        });
        for bad_from in [0.1005, 0.2304, 1.0375] {
            let road = SineThenOut { bad_from };
            // Refused inside a block (blocks start at step 1, every 64, and again at step
            // 1,024): the slow path took the block's steps before it.
            let inside = |n: usize| (if n < 1024 { n - 1 } else { n - 1024 }) % 64 != 0;
            let n = same_samples_up_to_the_refusal(&ChangingStiffnessModel::default(), &road, h);
            assert!(inside(n), "cs: refused at step {n}");
            let n = same_samples_up_to_the_refusal(&passive, &road, h);
            assert!(inside(n), "passive: refused at step {n}");
        }
    }
}
