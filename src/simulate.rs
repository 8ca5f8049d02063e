//! Runs a model over a road on a fixed output grid, with a constant, scheduled or controlled damper.

use crate::control::SemiActive;
use crate::models::QuarterCarModel;
use crate::outputs::{Outputs, OUTPUT_NAMES};
use crate::road::{GridSteps, Road};
use crate::solver::{PlainSink, QuarterCarSolver, SolverError, SolverKind};
use nalgebra::SVector;
use std::io::Write;

/// A semi-active controller: (time \[s\], outputs now) → damper coefficient [N·s/m].
pub type DamperController = Box<dyn FnMut(f64, &Outputs) -> f64>;

/// How the damper coefficient changes during a run (semi-active control).
///
/// The coefficient's one home is the model ([`QuarterCarModel::nominal_damper`]: the CS car's
/// `c1`, the passive car's `c4`); a run starts with it. A control only changes it over time:
/// to run at another fixed value, run the model with that value
/// ([`QuarterCarModel::with_damper`]).
pub enum DamperControl {
    /// The model's own coefficient for the whole run.
    Fixed,
    /// Piecewise-constant schedule of (from time \[s\], coefficient [N·s/m]), sorted by time;
    /// before the first entry the model's own coefficient applies.
    Schedule(Vec<(f64, f64)>),
    /// A controller called at the start of every step with the time and the outputs then.
    Callback(DamperController),
    /// A semi-active controller ([`crate::control`]), restarted at the start of a run
    /// ([`SemiActive::reset`]) and updated at the start of every step with the outputs then
    /// ([`SemiActive::update_at`]); its coefficient is held over the step.
    Controller(SemiActive),
}

impl From<SemiActive> for DamperControl {
    fn from(c: SemiActive) -> Self {
        Self::Controller(c)
    }
}

impl DamperControl {
    /// The coefficient to use from time `t`, given the outputs then and the model's own
    /// coefficient `model_damper`, checked: in the damping domain
    /// ([`crate::solver::check_damper`], the check [`crate::full_car::FullCarDamper::value_at`]
    /// applies to each corner too), else [`SolverError::InvalidDamper`]. A controller that
    /// refuses its readings is an error naming the reading and the time.
    pub fn value_at(
        &mut self,
        model_damper: f64,
        t: f64,
        out: &Outputs,
    ) -> Result<f64, SolverError> {
        let c = match self {
            Self::Fixed => model_damper,
            Self::Schedule(table) => scheduled_damper(table, model_damper, t),
            Self::Callback(f) => f(t, out),
            Self::Controller(c) => c.update_at(t, out).map_err(|e| refused_at(t, e))?,
        };
        crate::solver::check_damper(c)?;
        Ok(c)
    }

    /// [`DamperControl::value_at`] (the same checked value; kept for its callers).
    pub fn coefficient_at(
        &mut self,
        model_damper: f64,
        t: f64,
        out: &Outputs,
    ) -> Result<f64, SolverError> {
        self.value_at(model_damper, t, out)
    }

    /// Checks what can be checked before a run: a schedule's entries ([`check_schedule`]), a
    /// controller's settings having been checked when it was built. A callback's values are
    /// checked as they come ([`DamperControl::coefficient_at`]).
    pub fn check(&self) -> Result<(), SolverError> {
        match self {
            Self::Schedule(table) => check_schedule(table).map_err(|reason| {
                SolverError::Param(crate::params::ParamError::Invalid {
                    field: "c1_schedule".into(),
                    reason,
                })
            }),
            _ => Ok(()),
        }
    }

    /// Prepares for a new run: a controller forgets its last coefficient and time.
    pub fn restart(&mut self) {
        if let Self::Controller(c) = self {
            c.reset();
        }
    }
}

/// A controller's refusal at time `t` [s]: its error, the time added to the reason (the field
/// names the reading).
fn refused_at(t: f64, e: crate::params::ParamError) -> SolverError {
    use crate::params::ParamError;
    match e {
        ParamError::Invalid { field, reason } => ParamError::Invalid {
            field,
            reason: format!("{reason} (controller at t = {t} s)"),
        },
        other => other,
    }
    .into()
}

/// The coefficient a piecewise-constant schedule of (from time \[s\], coefficient) gives at time
/// `t`: the last entry whose time has come (within 1e-12 s, so an entry on a grid time counts
/// there), `before` until the first.
pub fn scheduled_damper(table: &[(f64, f64)], before: f64, t: f64) -> f64 {
    let mut c = before;
    for (from, value) in table {
        if t + 1e-12 >= *from {
            c = *value;
        }
    }
    c
}

/// Parses a damper schedule `T:C,T:C,…` (from time T \[s\], a number or a fraction, use
/// coefficient C [N·s/m]) and checks it with [`check_schedule`]; at least one entry. The error
/// says which entry and why.
pub fn parse_schedule(text: &str) -> Result<Vec<(f64, f64)>, String> {
    use crate::domain::parse_number;
    let mut out: Vec<(f64, f64)> = Vec::new();
    for item in text.split(',').map(str::trim) {
        let (t, c) = item
            .split_once(':')
            .ok_or_else(|| format!("c1-schedule: `{item}` is not T:C"))?;
        let number = |field: &str, v: &str| {
            parse_number(v).map_err(|e| format!("c1-schedule: {field}: {e}"))
        };
        out.push((number("time", t)?, number("coefficient", c)?));
        check_schedule(&out).map_err(|e| format!("c1-schedule: {e}"))?;
    }
    Ok(out)
}

/// Checks a damper schedule of (from time \[s\], coefficient [N·s/m]): times in
/// [`Quantity::Time`](crate::domain::Quantity) and strictly increasing, coefficients in
/// [`Quantity::Damping`](crate::domain::Quantity). The error names the value and why. Every run checks its schedule with it before any work
/// ([`DamperControl::check`]).
pub fn check_schedule(table: &[(f64, f64)]) -> Result<(), String> {
    use crate::domain::Quantity;
    use crate::params::ParamError;
    let text = |e: ParamError| match e {
        ParamError::Invalid { field, reason } => format!("{field}: {reason}"),
        other => other.to_string(),
    };
    let mut last: Option<f64> = None;
    for &(t, c) in table {
        Quantity::Time.check("time", t).map_err(text)?;
        Quantity::Damping.check("coefficient", c).map_err(text)?;
        if let Some(last) = last {
            if t <= last {
                return Err(format!("times must increase, {t} after {last}"));
            }
        }
        last = Some(t);
    }
    Ok(())
}

/// A run's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// End time \[s\].
    pub t_end: f64,
    /// Output (and integration) step \[s\].
    pub dt: f64,
    /// Stepper.
    pub solver: SolverKind,
}

impl RunOptions {
    /// Checks the settings against [`crate::domain`] (finite, in range, the step not longer
    /// than the run, at most [`crate::domain::MAX_STEPS`] steps) and returns the number of
    /// steps.
    pub fn check(&self) -> Result<usize, SolverError> {
        Ok(crate::domain::check_run(self.t_end, self.dt)?)
    }

    /// [`Self::check`], and that the step resolves `road` ([`crate::road::check_resolved`]):
    /// what every run over a road checks first.
    pub fn check_for(&self, road: &dyn Road) -> Result<usize, SolverError> {
        let steps = self.check()?;
        crate::road::check_resolved(road, self.dt)?;
        Ok(steps)
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            t_end: 5.0,
            dt: 1e-3,
            solver: SolverKind::Exact,
        }
    }
}

/// A run's samples: time, the outputs, the road and damper used, and the mechanical energy.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// Outputs at each sample.
    pub outputs: Vec<Outputs>,
    /// Road displacement at each sample \[m\].
    pub road: Vec<f64>,
    /// Damper coefficient in force after each sample [N·s/m].
    pub damper: Vec<f64>,
    /// Total mechanical energy at each sample \[J\].
    pub energy: Vec<f64>,
    /// Whether the wheel was off the road at each sample (only a slack tyre lets it lift; see
    /// [`crate::lift_off`]).
    pub airborne: Vec<bool>,
}

impl Trajectory {
    /// Empties every series, keeping their storage.
    pub fn clear(&mut self) {
        self.time.clear();
        self.outputs.clear();
        self.road.clear();
        self.damper.clear();
        self.energy.clear();
        self.airborne.clear();
    }

    /// Reserves room for `samples` more samples in every series (aborts if the memory cannot
    /// be had, as `Vec::reserve` does; see [`Trajectory::try_reserve`]).
    pub fn reserve(&mut self, samples: usize) {
        self.time.reserve(samples);
        self.outputs.reserve(samples);
        self.road.reserve(samples);
        self.damper.reserve(samples);
        self.energy.reserve(samples);
        self.airborne.reserve(samples);
    }

    /// Reserves room for `samples` more samples in every series, or refuses with
    /// [`SolverError::OutOfMemory`] when the allocator cannot give it (a memory limit, a huge
    /// run): what the runs call before their first step.
    pub fn try_reserve(&mut self, samples: usize) -> Result<(), SolverError> {
        let oom = |_| SolverError::OutOfMemory(samples);
        self.time.try_reserve(samples).map_err(oom)?;
        self.outputs.try_reserve(samples).map_err(oom)?;
        self.road.try_reserve(samples).map_err(oom)?;
        self.damper.try_reserve(samples).map_err(oom)?;
        self.energy.try_reserve(samples).map_err(oom)?;
        self.airborne.try_reserve(samples).map_err(oom)
    }

    /// The time series of output `name` (see [`OUTPUT_NAMES`]).
    ///
    /// # Panics
    /// If `name` is not one of [`OUTPUT_NAMES`] (a fixed list, like an index out of range).
    pub fn series(&self, name: &str) -> Vec<f64> {
        let i = OUTPUT_NAMES
            .iter()
            .position(|n| *n == name)
            .unwrap_or_else(|| panic!("no output named {name}"));
        // One loop per field (a field read, not the whole `values` array per sample).
        fn column(outputs: &[Outputs], f: impl Fn(&Outputs) -> f64) -> Vec<f64> {
            outputs.iter().map(f).collect()
        }
        let o = &self.outputs;
        match i {
            0 => column(o, |o| o.z),
            1 => column(o, |o| o.z_dot),
            2 => column(o, |o| o.z_ddot),
            3 => column(o, |o| o.y),
            4 => column(o, |o| o.y_dot),
            5 => column(o, |o| o.z1),
            6 => column(o, |o| o.z1_dot),
            7 => column(o, |o| o.travel),
            8 => column(o, |o| o.damper_force),
            9 => column(o, |o| o.spring1_force),
            10 => column(o, |o| o.spring2_force),
            _ => column(o, |o| o.tire_force),
        }
    }

    /// Writes `time` then every output, one row per sample (comma-separated, a header row; the
    /// values in shortest round-trip form, so every bit survives).
    pub fn write_csv<W: Write>(&self, w: W) -> std::io::Result<()> {
        self.write_columns(w, false)
    }

    /// [`Trajectory::write_csv`] with a last column `c1`: the damper coefficient [N·s/m] in
    /// force over the step that ended at the row's time (row 0: the one the run started with),
    /// [`Trajectory::damper`]. For the passive car it is c4.
    pub fn write_csv_with_damper<W: Write>(&self, w: W) -> std::io::Result<()> {
        self.write_columns(w, true)
    }

    fn write_columns<W: Write>(&self, w: W, damper: bool) -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(w);
        write!(w, "time")?;
        for n in OUTPUT_NAMES {
            write!(w, ",{n}")?;
        }
        if damper {
            write!(w, ",c1")?;
        }
        writeln!(w)?;
        for (k, (t, o)) in self.time.iter().zip(&self.outputs).enumerate() {
            write!(w, "{t:.9}")?;
            // `+ 0.0` prints −0 as 0. An output the model does not have (the passive car's
            // z1, z1_dot, spring2_force: NaN in memory) is an empty cell: a CSV never holds
            // a non-finite number.
            for v in o.values() {
                if v.is_finite() {
                    write!(w, ",{:e}", v + 0.0)?;
                } else {
                    write!(w, ",")?;
                }
            }
            if damper {
                write!(w, ",{:e}", self.damper[k] + 0.0)?;
            }
            writeln!(w)?;
        }
        w.flush()
    }
}

/// Simulates `model` over `road` from static equilibrium on the road's height at t = 0⁻.
///
/// `progress`, if given, is called with the fraction done about a hundred times. A new
/// trajectory each run; [`simulate_into`] reuses one.
pub fn simulate<M: QuarterCarModel<N> + Clone, const N: usize>(
    model: &M,
    road: &dyn Road,
    opts: &RunOptions,
    damper: DamperControl,
    progress: Option<&mut dyn FnMut(f64)>,
) -> Result<Trajectory, SolverError> {
    let mut traj = Trajectory::default();
    simulate_into(model, road, opts, damper, progress, &mut traj)?;
    Ok(traj)
}

/// [`simulate`] into `traj`, whose series are cleared and refilled, keeping their storage: a
/// run that repeats (a sweep, an optimiser, a benchmark) allocates and first-touches its
/// ~1 MB of samples once instead of every run. The same samples, bit for bit. A refused run
/// (options, model, road at t = 0) leaves `traj` as it was; a run that fails later leaves it
/// empty (never a part that looks whole).
pub fn simulate_into<M: QuarterCarModel<N> + Clone, const N: usize>(
    model: &M,
    road: &dyn Road,
    opts: &RunOptions,
    damper: DamperControl,
    progress: Option<&mut dyn FnMut(f64)>,
    traj: &mut Trajectory,
) -> Result<(), SolverError> {
    let r = run_into(model, road, opts, damper, progress, traj);
    if matches!(r, Err(RunError::During(_))) {
        traj.clear();
    }
    r.map_err(RunError::into_inner)
}

/// Where a run failed: before its first sample (nothing touched) or during it.
enum RunError {
    Before(SolverError),
    During(SolverError),
}

impl RunError {
    fn into_inner(self) -> SolverError {
        match self {
            Self::Before(e) | Self::During(e) => e,
        }
    }
}

fn run_into<M: QuarterCarModel<N> + Clone, const N: usize>(
    model: &M,
    road: &dyn Road,
    opts: &RunOptions,
    mut damper: DamperControl,
    mut progress: Option<&mut dyn FnMut(f64)>,
    traj: &mut Trajectory,
) -> Result<(), RunError> {
    let before = RunError::Before;
    let steps = opts.check_for(road).map_err(before)?;
    let nominal = model.nominal_damper();
    damper.check().map_err(before)?;
    let mut solver = QuarterCarSolver::new(model.clone(), opts.solver).map_err(before)?;
    damper.restart();
    let c0 = damper
        .coefficient_at(nominal, 0.0, &Outputs::default())
        .map_err(before)?;
    // c0 is the coefficient at rest, before the run (the t = 0 sample reports it); the first
    // step's update, also at t = 0, reads the real outputs and must not see this probe as a
    // last value of its rate limit (dt = 0 would hold it).
    damper.restart();
    solver.set_damper(c0).map_err(before)?;
    solver.settle_on(road.x_left(0.0)).map_err(before)?;
    // The road at t = 0⁺ (a step at 0 acts here, through the tyre damping).
    solver
        .set_road(road.x(0.0), road.x_dot(0.0))
        .map_err(before)?;
    let during = RunError::During;
    traj.clear();
    traj.try_reserve(steps + 1).map_err(before)?;
    // While the run goes, a sample keeps only what the step produced: the physical state and
    // the road velocity in its `outputs` slot ([`raw_sample`]), the road and the damper in
    // theirs. The outputs, the energy and the times are computed afterwards in one pass
    // ([`finish_samples`]): the same functions on the same values, so the same bits.
    let fixed = matches!(damper, DamperControl::Fixed);
    let reads_outputs = matches!(
        damper,
        DamperControl::Callback(_) | DamperControl::Controller(_)
    );
    // A fixed damper's column is written once at the end.
    let record = |traj: &mut Trajectory, s: &QuarterCarSolver<M, N>| {
        traj.outputs.push(raw_sample(&s.state(), s.road_velocity()));
        traj.road.push(s.road());
        if !fixed {
            traj.damper.push(s.damper());
        }
    };
    record(traj, &solver);
    let every = (steps / 100).max(1);
    let mut grid_steps = GridSteps::new(road, opts.dt, steps);
    let mut k = 0;
    loop {
        // A fixed damper's plain steps in a row (smooth road, no breakpoint near): one
        // discretisation look-up for all of them, up to the next progress report.
        if fixed {
            let max = if progress.is_some() {
                every - k % every
            } else {
                usize::MAX
            };
            let mut sink = PlainSink {
                sample: raw_sample,
                samples: &mut traj.outputs,
                road: &mut traj.road,
            };
            let taken = solver
                .advance_plain_steps(road, &mut grid_steps, opts.dt, max, &mut sink)
                .map_err(during)?;
            if taken > 0 {
                k += taken;
                report(&mut progress, k, every, steps);
                continue;
            }
        }
        let Some((t, t1, grid)) = grid_steps.next() else {
            break;
        };
        if !fixed {
            // The outputs now, as the last sample will report them (schedules read none).
            let out = if reads_outputs {
                solver.outputs()
            } else {
                Outputs::default()
            };
            let c = damper.coefficient_at(nominal, t, &out).map_err(during)?;
            solver.set_damper(c).map_err(during)?;
        }
        // The grid's own steps (t = k·dt, t1 = (k + 1)·dt, dt checked above): not re-checked.
        solver
            .advance_grid_step_checked(road, t, t1, opts.dt, grid)
            .map_err(during)?;
        record(traj, &solver);
        k += 1;
        report(&mut progress, k, every, steps);
    }
    if fixed {
        traj.damper.resize(traj.road.len(), c0);
    }
    finish_samples(model, opts.dt, traj);
    // A bonded tyre never lifts: the flags are written once, not pushed every step.
    traj.airborne.resize(traj.time.len(), false);
    Ok(())
}

/// Calls `progress` with the fraction done after step `k` when `k` is a multiple of `every`.
#[inline]
fn report(progress: &mut Option<&mut dyn FnMut(f64)>, k: usize, every: usize, steps: usize) {
    if let Some(p) = progress.as_deref_mut() {
        if k % every == 0 {
            p(k as f64 / steps as f64);
        }
    }
}

/// A sample as a run keeps it until [`finish_samples`]: the physical state `s` in the first `N`
/// slots of an [`Outputs`] ([`Outputs::values`] order), the road velocity `x_dot` after it.
#[inline]
fn raw_sample<const N: usize>(s: &SVector<f64, N>, x_dot: f64) -> Outputs {
    const { assert!(N < 12, "a state and the road velocity fit in an Outputs") };
    let mut v = [0.0; 12];
    v[..N].copy_from_slice(s.as_slice());
    v[N] = x_dot;
    Outputs::from_values(v)
}

/// Turns a run's raw samples ([`raw_sample`], with the road and the damper in their columns)
/// into its outputs, and writes its energy and times (sample k at k·dt, as
/// [`GridSteps`] gives them: a float counter, never accumulated time). Portable code: its
/// `extend`s over zipped slices write without a capacity check a sample, 40 instructions a
/// sample where an AVX2 build of a loop that pushed each sample took 68 (callgrind).
fn finish_samples<M: QuarterCarModel<N>, const N: usize>(
    model: &M,
    dt: f64,
    traj: &mut Trajectory,
) {
    let Trajectory {
        time,
        outputs,
        road,
        damper,
        energy,
        ..
    } = traj;
    let samples = outputs.len().min(road.len()).min(damper.len());
    energy.extend(
        outputs
            .iter_mut()
            .zip(road.iter())
            .zip(damper.iter())
            .map(|((o, &x), &c)| {
                let v = o.values();
                let s = SVector::<f64, N>::from_fn(|i, _| v[i]);
                *o = model.outputs(c, &s, x, v[N]);
                model.energy(&s, x)
            }),
    );
    extend_times(time, dt, 0.0, samples);
}

/// Appends `count` sample times to `time`: sample k at k·`dt` for k = `first`, `first` + 1, …
/// (a whole number as a float counter, as [`GridSteps`] computes them: time is never
/// accumulated). One `extend`: no capacity check a sample.
pub(crate) fn extend_times(time: &mut Vec<f64>, dt: f64, first: f64, count: usize) {
    let mut k = first;
    time.extend((0..count).map(|_| {
        let t = k * dt;
        k += 1.0;
        t
    }));
}
