//! `suspension._native`: the Python bindings (PyO3, abi3) of the `suspension` core.
//!
//! Thin by design: every equation, range check and error message is the core's. A binding
//! converts Python arguments to the core's types, runs the core with the GIL released, and
//! turns the core's errors into `ValueError` with their message. The Python package
//! (`python/suspension/`) re-exports these functions.

use numpy::{AllowTypeChange, Complex64, IntoPyArray, PyArrayLike1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};
use suspension::control::{ControllerSpec, LawKind, SemiActive, Sensors};
use suspension::frequency::frequency_response;
use suspension::road::SampledRoad;
use suspension::sweep::{row_cells, sweep_cases, Cell, SweepCase, SWEEP_COLUMNS};
use suspension::{
    c1_for_openings, simulate as core_simulate, ChangingStiffnessModel, ChangingStiffnessParams,
    DamperControl, ParamError, PassiveModel, PassiveParams, QuarterCarModel, RunOptions,
    SolverKind, OUTPUT_NAMES,
};

/// Any error of the core, as a Python `ValueError` carrying its message.
fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A real-number argument `name`: a Python or numpy float or int, not a bool (`True` is an
/// int to Python, never a coefficient or a step here). Anything else is a `ValueError` naming
/// the argument; the value's range is the core's to check.
fn real(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    // numpy's bool (`numpy.bool_`, named "bool" since numpy 2) converts to float too.
    let type_name = obj
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default();
    if obj.is_instance_of::<PyBool>() || type_name == "bool" || type_name == "bool_" {
        return Err(PyValueError::new_err(format!(
            "{name}: must be a number, got the bool {obj}"
        )));
    }
    obj.extract::<f64>().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: must be a number, got {} `{obj}`",
            type_name
        ))
    })
}

/// An optional real argument: `None` (or absent) gives `None`, otherwise [`real`].
fn optional_real(name: &str, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<f64>> {
    match obj {
        Some(o) if !o.is_none() => real(name, o).map(Some),
        _ => Ok(None),
    }
}

/// The two quarter cars the package runs, with Table 1's parameters.
#[derive(Clone, Copy)]
enum Model {
    /// The paper's changing-stiffness 3-DOF car (damper c1).
    Cs(ChangingStiffnessModel),
    /// The passive 2-DOF car (damper c4).
    Passive(PassiveModel),
}

impl Model {
    /// `"cs"` or `"passive"`, as the CLI's `--model`, with Table 1's parameters.
    fn parse(name: &str) -> PyResult<Self> {
        Self::with_params(name, None)
    }

    /// `"cs"` or `"passive"` with Table 1's parameters, those of `params` replacing them (a
    /// dict of the core's field names: `ChangingStiffnessParams` m1, m2, m3, k1, k2, k3, c2;
    /// `PassiveParams` m1, m4, ks, k5, c_tire), every value checked by the core. The damper's
    /// own coefficient (c1, c4) is the `c1` argument's, not a parameter here.
    fn with_params(name: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let damper = match name {
            "cs" => "c1",
            "passive" => "c4",
            other => {
                return Err(PyValueError::new_err(format!(
                    "model: `{other}` is not one of \"cs\", \"passive\""
                )))
            }
        };
        let mut given = serde_json::Map::new();
        for (key, value) in params.iter().flat_map(|d| d.iter()) {
            let key: String = key
                .extract()
                .map_err(|_| PyValueError::new_err(format!("params: key `{key}` is not a str")))?;
            if key == damper {
                let how = if damper == "c1" {
                    "c1 (or openings)"
                } else {
                    "c1"
                };
                return Err(PyValueError::new_err(format!(
                    "params: {damper} is the damper's coefficient: give it as {how}"
                )));
            }
            let v = real(&format!("params: {key}"), &value)?;
            let number = serde_json::Number::from_f64(v).ok_or_else(|| {
                PyValueError::new_err(format!("params: {key}: must be a finite number, got {v}"))
            })?;
            given.insert(key, number.into());
        }
        let given = serde_json::Value::Object(given);
        let bad = |e: &dyn std::fmt::Display| PyValueError::new_err(format!("params: {e}"));
        // Missing fields take Table 1's values (the core's `serde(default)`), unknown ones are
        // refused by name (`deny_unknown_fields`), and the core validates every field.
        if name == "cs" {
            let p: ChangingStiffnessParams = serde_json::from_value(given).map_err(|e| bad(&e))?;
            p.validate_as("params.").map_err(value_error)?;
            Ok(Self::Cs(ChangingStiffnessModel::new(p)))
        } else {
            let p: PassiveParams = serde_json::from_value(given).map_err(|e| bad(&e))?;
            p.validate_as("params.").map_err(value_error)?;
            Ok(Self::Passive(PassiveModel::new(p)))
        }
    }

    /// The model with damper coefficient `c` (c1 of the CS car, c4 of the passive one),
    /// checked by the core first.
    fn with_damper(self, c: f64) -> PyResult<Self> {
        suspension::solver::check_damper(c).map_err(value_error)?;
        Ok(match self {
            Self::Cs(m) => Self::Cs(m.with_damper(c)),
            Self::Passive(m) => Self::Passive(m.with_damper(c)),
        })
    }

    /// The damper `c1` / `openings` ask for on this model: openings are the CS damper's
    /// (Table 2), so the passive car refuses them, as the CLI does.
    fn damper(
        &self,
        c1: Option<&Bound<'_, PyAny>>,
        openings: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Option<Damper>> {
        if matches!(self, Self::Passive(_)) && openings.is_some() {
            return Err(PyValueError::new_err(
                "openings applies to the cs model only (use c1 for c4)",
            ));
        }
        Damper::from_args(c1, openings)
    }

    /// The model's own coefficient (Table 1's c1, or the passive car's c4).
    fn nominal_damper(&self) -> f64 {
        match self {
            Self::Cs(m) => m.nominal_damper(),
            Self::Passive(m) => m.nominal_damper(),
        }
    }
}

/// The damper a call asks for: `c1` (a number or a `(times, values)` schedule) or `openings`.
enum Damper {
    /// One coefficient for the whole run [N·s/m].
    Fixed(f64),
    /// Piecewise-constant (from time [s], coefficient [N·s/m]), checked by the core.
    Schedule(Vec<(f64, f64)>),
}

impl Damper {
    /// Reads `c1` / `openings` (at most one of them) into a damper, the core checking every
    /// number; `None` for neither (the model's own coefficient).
    fn from_args(
        c1: Option<&Bound<'_, PyAny>>,
        openings: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Option<Self>> {
        match (c1, openings) {
            (Some(_), Some(_)) => Err(PyValueError::new_err(
                "give c1 or openings, not both (openings sets c1)",
            )),
            (None, Some(n)) => {
                let whole = if n.is_instance_of::<PyBool>() {
                    None
                } else {
                    n.extract().ok()
                };
                let n: u32 = whole.ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "openings: `{n}` is not a whole number (Table 2's openings)"
                    ))
                })?;
                Ok(Some(Self::Fixed(c1_for_openings(n).map_err(value_error)?)))
            }
            (None, None) => Ok(None),
            (Some(c), None) => {
                if c.is_instance_of::<PyBool>() || c.extract::<f64>().is_ok() {
                    // A number (a bool refused by name).
                    return Ok(Some(Self::Fixed(real("c1", c)?)));
                }
                let (times, values): (Vec<f64>, Vec<f64>) = c.extract().map_err(|_| {
                    PyValueError::new_err(
                        "c1 must be a number or a (times, values) pair of sequences",
                    )
                })?;
                if times.len() != values.len() {
                    return Err(PyValueError::new_err(format!(
                        "c1 schedule: {} times but {} values",
                        times.len(),
                        values.len()
                    )));
                }
                if times.is_empty() {
                    return Err(PyValueError::new_err(
                        "c1 schedule: no entries (give c1 as a number for a fixed one)",
                    ));
                }
                let table: Vec<(f64, f64)> = times.into_iter().zip(values).collect();
                // The core's one schedule check (times in range and increasing, values in the
                // damping domain), which every run also makes before any work.
                suspension::simulate::check_schedule(&table)
                    .map_err(|e| value_error(format!("c1 schedule: {e}")))?;
                Ok(Some(Self::Schedule(table)))
            }
        }
    }
}

/// A core error about a controller as a `ValueError` naming the Python argument: the core's
/// `control.c_sky`, `control.c1_min`, `sensors.z_dot`, … are the arguments `c_sky`, `c1_min`,
/// `z_dot`, … of [`Controller`] (`ControllerSpec`'s field names).
fn control_error(e: ParamError) -> PyErr {
    match e {
        ParamError::Invalid { field, reason } => {
            let name = field
                .trim_start_matches("control.")
                .trim_start_matches("sensors.");
            PyValueError::new_err(format!("{name}: {reason}"))
        }
        other => value_error(other),
    }
}

/// A semi-active controller of the damper coefficient: the core's `SemiActive`, built from a
/// `ControllerSpec` (the core's one mapping from names and parameters to laws, as the CLI's
/// `--controller`; nothing of a law is written here).
///
/// Parameters
/// ----------
/// law : {"skyhook-on-off", "skyhook", "groundhook", "hybrid", "add"}
///     The core's laws (the CLI's ``--controller``), with v the damper's own rate of extension
///     (ż1 − ẏ in the CS car, ż − ẏ in the passive car):
///     ``"skyhook-on-off"`` c1_max when ż·v > 0, else c1_min (Karnopp et al. 1974);
///     ``"skyhook"`` c = c_sky·ż/v when ż·v > 0, else c1_min (Karnopp et al. 1974);
///     ``"groundhook"`` c = −c_gnd·ẏ/v when −ẏ·v > 0, else c1_min (Valášek et al. 1997);
///     ``"hybrid"`` c = gain·(α·σ_sky + (1 − α)·σ_gnd)/v with σ_sky = ż if ż·v > 0 else 0,
///     σ_gnd = −ẏ if −ẏ·v > 0 else 0 (c1_min when both vanish; Ahmadian & Pare 2000);
///     ``"add"`` c1_max when z̈·v > 0, else c1_min (Savaresi et al. 2005).
///     Every coefficient is then clamped to the bounds.
/// c_sky, c_gnd, gain : float, optional
///     The skyhook's, groundhook's and hybrid's gain [N·s/m], 0 … 1e6 (default 2000, the
///     CLI's); only for that law.
/// alpha : float, optional
///     The hybrid's blend, 0 (groundhook) … 1 (skyhook); default 0.5; hybrid only.
/// c1_min, c1_max : float, optional
///     The output's bounds [N·s/m] (default Table 2's range, 330 … 2239.2128).
/// rate_limit : float, optional
///     At most this change per second [N·s/m per s], 0 < rate ≤ 1e9; default none. The first
///     update after construction or :meth:`reset` is not limited.
///
/// Raises
/// ------
/// ValueError
///     An unknown law, a parameter the law does not take, a bool or non-number, or a value
///     the core refuses (NaN, inf, out of range, c1_min > c1_max), naming the argument.
#[pyclass(module = "suspension._native", name = "Controller")]
#[derive(Clone)]
struct Controller {
    inner: SemiActive,
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (law, *, c_sky=None, c_gnd=None, gain=None, alpha=None, c1_min=None,
                        c1_max=None, rate_limit=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        law: &Bound<'_, PyAny>,
        c_sky: Option<&Bound<'_, PyAny>>,
        c_gnd: Option<&Bound<'_, PyAny>>,
        gain: Option<&Bound<'_, PyAny>>,
        alpha: Option<&Bound<'_, PyAny>>,
        c1_min: Option<&Bound<'_, PyAny>>,
        c1_max: Option<&Bound<'_, PyAny>>,
        rate_limit: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        // The core's one mapping from a law's name and parameters to a controller.
        let spec = ControllerSpec {
            law: law
                .extract::<String>()
                .map_err(|_| PyValueError::new_err(format!("law: must be a str, got `{law}`")))?
                .parse::<LawKind>()
                .map_err(control_error)?,
            c_sky: optional_real("c_sky", c_sky)?,
            c_gnd: optional_real("c_gnd", c_gnd)?,
            gain: optional_real("gain", gain)?,
            alpha: optional_real("alpha", alpha)?,
            c1_min: optional_real("c1_min", c1_min)?,
            c1_max: optional_real("c1_max", c1_max)?,
            rate_limit: optional_real("rate_limit", rate_limit)?,
        };
        let ctl = spec.build().map_err(control_error)?;
        Ok(Self { inner: ctl })
    }

    /// One step: the coefficient c1 [N·s/m] to hold over the coming step, from the sensors
    /// now, ``dt`` [s] after the last update (0 ≤ dt ≤ 10; 0 is the same instant, where a rate
    /// limit allows no change).
    ///
    /// ``z_dot``, ``y_dot`` [m/s] are the sprung and unsprung velocities, ``damper_velocity``
    /// [m/s] the damper's own rate of extension (ż1 − ẏ in the CS car, ż − ẏ in the passive
    /// car), ``z_ddot`` [m/s²] the sprung acceleration; all positive up, velocities within
    /// ±1e4 m/s. A refused call (a bool, a non-number, NaN, inf, out of range) raises
    /// ValueError naming the argument and changes nothing.
    fn update(
        &mut self,
        dt: &Bound<'_, PyAny>,
        z_dot: &Bound<'_, PyAny>,
        y_dot: &Bound<'_, PyAny>,
        damper_velocity: &Bound<'_, PyAny>,
        z_ddot: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let dt = real("dt", dt)?;
        let s = Sensors {
            z_dot: real("z_dot", z_dot)?,
            y_dot: real("y_dot", y_dot)?,
            damper_velocity: real("damper_velocity", damper_velocity)?,
            z_ddot: real("z_ddot", z_ddot)?,
        };
        self.inner.update(dt, &s).map_err(control_error)
    }

    /// Forgets the last coefficient: the next update is not rate-limited.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The coefficient the last update gave [N·s/m] (None before the first, after reset).
    #[getter]
    fn last(&self) -> Option<f64> {
        self.inner.last()
    }

    /// The output bounds (c1_min, c1_max) [N·s/m].
    #[getter]
    fn bounds(&self) -> (f64, f64) {
        self.inner.bounds()
    }

    /// The rate limit [N·s/m per s], or None.
    #[getter]
    fn rate_limit(&self) -> Option<f64> {
        self.inner.rate_limit()
    }

    /// The law's name (the CLI's ``--controller`` value).
    #[getter]
    fn law(&self) -> &'static str {
        self.inner.law().name()
    }

    fn __repr__(&self) -> String {
        format!("Controller({:?})", self.inner)
    }

    /// Pickling (and ``copy``): the constructor's arguments, the law's name and every value of
    /// the core's ``ControllerSpec`` of the controller (parameters, bounds, rate limit; exact
    /// floats), so the copy is rebuilt through the one check of ``Controller(...)``.
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<((&'static str,), Bound<'py, PyDict>)> {
        let spec = ControllerSpec::of(&self.inner);
        let kwargs = PyDict::new(py);
        for (name, v) in spec.given() {
            kwargs.set_item(name, v)?;
        }
        Ok(((spec.law.name(),), kwargs))
    }

    /// The pickled state: the coefficient the last update gave (None before the first), the
    /// rate limit's memory. A copy made mid-run continues as the original does.
    fn __getstate__(&self) -> Option<f64> {
        self.inner.last()
    }

    /// Restores the last coefficient (the core's ``resumed_from``: checked within the
    /// bounds; a refused state raises ValueError and changes nothing).
    fn __setstate__(&mut self, last: Option<f64>) -> PyResult<()> {
        self.inner = match last {
            Some(c) => self.inner.clone().resumed_from(c).map_err(control_error)?,
            None => {
                let mut fresh = self.inner.clone();
                fresh.reset();
                fresh
            }
        };
        Ok(())
    }
}

/// The numbers of a one-dimensional array-like argument `name` (numpy converts lists, ints,
/// other float types); anything else is a `ValueError` naming the argument.
fn samples(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let a: PyArrayLike1<'_, f64, AllowTypeChange> = obj.extract().map_err(|e: PyErr| {
        let why = e.value(obj.py()).to_string().replace('\n', "");
        PyValueError::new_err(format!(
            "{name}: must be a one-dimensional sequence of numbers ({why})"
        ))
    })?;
    Ok(a.as_array().iter().copied().collect())
}

/// The damper control of a run, made into the core's [`DamperControl`] on the thread that runs
/// it (a `DamperControl` may hold a callback, which is not `Send`).
enum Control {
    /// `DamperControl::Fixed`.
    Fixed,
    /// `DamperControl::Schedule`.
    Schedule(Vec<(f64, f64)>),
    /// `DamperControl::Controller`.
    Controller(SemiActive),
}

impl From<Control> for DamperControl {
    fn from(c: Control) -> Self {
        match c {
            Control::Fixed => Self::Fixed,
            Control::Schedule(table) => Self::Schedule(table),
            Control::Controller(ctl) => Self::Controller(ctl),
        }
    }
}

/// `time`, the 12 outputs and `c1` of a run, as columns.
type Columns = (Vec<f64>, Vec<Vec<f64>>, Vec<f64>);

/// Runs `model` over `road` under `control` and returns `time`, the 12 outputs and the
/// coefficient in force (`Trajectory::damper`) as columns.
fn run<M: QuarterCarModel<N> + Clone, const N: usize>(
    model: &M,
    road: &SampledRoad,
    opts: &RunOptions,
    control: Control,
) -> Result<Columns, String> {
    let traj = core_simulate(model, road, opts, control.into(), None).map_err(|e| e.to_string())?;
    let mut columns = vec![Vec::with_capacity(traj.time.len()); OUTPUT_NAMES.len()];
    for o in &traj.outputs {
        for (col, v) in columns.iter_mut().zip(o.values()) {
            col.push(v);
        }
    }
    Ok((traj.time, columns, traj.damper))
}

/// Simulates a quarter car over a road from static equilibrium (the core's exact
/// matrix-exponential solver, first-order hold on the road).
///
/// Parameters
/// ----------
/// time, x : array_like of float
///     Road samples [s], [m]: the road is linear between them and held at the ends (times
///     finite and strictly increasing; the same as the CLI's ``--road csv:FILE``).
/// c1 : float or (times, values), optional
///     Damper coefficient [N·s/m] (c1 for ``"cs"``, c4 for ``"passive"``), or a
///     piecewise-constant schedule: from ``times[i]`` [s] use ``values[i]``; before the first
///     time the first value applies (the CLI's ``--c1-schedule``). Default: the model's own
///     (Table 1's c1 = 2239.2128 N·s/m at 2 openings; c4 = 1697 N·s/m for ``"passive"``).
/// dt : float, optional
///     Step and output interval [s], 1e-7 … 10; None (the default) is 1e-3.
/// t_end : float, optional
///     End time [s]; None (the default) is the last road time.
/// model : {"cs", "passive"}
///     The changing-stiffness 3-DOF car or the passive 2-DOF car.
/// openings : int, optional
///     Orifice openings (Table 2: 2, 4, 6, 8, 10); sets c1 instead of ``c1``.
/// controller : Controller, optional
///     A semi-active controller closing the loop on the damper (the CLI's ``--controller``):
///     restarted, then updated at the start of every step with the outputs then, its
///     coefficient held over the step. The object itself is not changed (the run uses a
///     copy). Not with ``c1`` or ``openings``.
/// params : dict of str to float, optional
///     Parameters replacing Table 1's, by the core's names: ``m1, m2, m3, k1, k2, k3, c2``
///     for ``"cs"``, ``m1, m4, ks, k5, c_tire`` for ``"passive"`` (the CLI's ``--params``
///     file sections; the damper's coefficient is ``c1``).
///
/// Returns
/// -------
/// dict of str to numpy.ndarray (float64)
///     ``time``, the 12 outputs ``z, z_dot, z_ddot, y, y_dot, z1, z1_dot, travel,
///     damper_force, spring1_force, spring2_force, tire_force`` (the passive car has no z1
///     and no spring 2: those are NaN), and ``c1``: the coefficient in force over the step
///     that ended at each sample (sample 0: the one the run started with; the CLI's ``c1``
///     column; c4 for the passive car).
///
/// Raises
/// ------
/// ValueError
///     Any input the core refuses (NaN, inf, a bool, out of range, too many steps), with the
///     core's message, before any work.
#[pyfunction]
#[pyo3(signature = (time, x, c1=None, dt=None, t_end=None, model="cs", openings=None,
                    controller=None, params=None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    time: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    c1: Option<&Bound<'py, PyAny>>,
    dt: Option<&Bound<'py, PyAny>>,
    t_end: Option<&Bound<'py, PyAny>>,
    model: &str,
    openings: Option<&Bound<'py, PyAny>>,
    controller: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = match params {
        Some(p) if !p.is_none() => Some(p.cast::<PyDict>().map_err(|_| {
            PyValueError::new_err(format!("params: must be a dict of numbers, got `{p}`"))
        })?),
        _ => None,
    };
    let model = Model::with_params(model, params)?;
    // A copy of the controller's core value (the run restarts its own; the object is not
    // borrowed during the run, so other threads may use it meanwhile).
    let controller: Option<SemiActive> = match controller {
        Some(c) if !c.is_none() => {
            let ctl = c.extract::<PyRef<'py, Controller>>().map_err(|_| {
                PyValueError::new_err(format!(
                    "controller: must be a suspension.Controller, got `{c}`"
                ))
            })?;
            Some(ctl.inner.clone())
        }
        _ => None,
    };
    let dt = optional_real("dt", dt)?.unwrap_or(1e-3);
    let t_end = optional_real("t_end", t_end)?;
    let (time, x) = (samples("time", time)?, samples("x", x)?);
    let last_time = time.last().copied();
    let road = SampledRoad::new(time, x, "(time, x)").map_err(value_error)?;
    // A road has two samples or more once the core accepted it.
    let t_end = t_end.or(last_time).unwrap_or_default();
    let opts = RunOptions {
        t_end,
        dt,
        solver: SolverKind::Exact,
    };
    opts.check().map_err(value_error)?;
    let damper = model.damper(c1, openings)?;
    let (model, control) = match (damper, controller) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "give c1 (or openings) or a controller, not both (the controller sets c1)",
            ))
        }
        (None, Some(ctl)) => (model, Control::Controller(ctl)),
        (None, None) => (model, Control::Fixed),
        (Some(Damper::Fixed(c)), None) => (model.with_damper(c)?, Control::Fixed),
        // Before the schedule's first time its first value applies (as the CLI does).
        (Some(Damper::Schedule(table)), None) => {
            let first = table.first().map_or(model.nominal_damper(), |e| e.1);
            (model.with_damper(first)?, Control::Schedule(table))
        }
    };
    let (t, columns, c1) = py
        .detach(move || match model {
            Model::Cs(m) => run(&m, &road, &opts, control),
            Model::Passive(m) => run(&m, &road, &opts, control),
        })
        .map_err(PyValueError::new_err)?;
    let out = PyDict::new(py);
    out.set_item("time", t.into_pyarray(py))?;
    for (name, col) in OUTPUT_NAMES.iter().zip(columns) {
        out.set_item(*name, col.into_pyarray(py))?;
    }
    out.set_item("c1", c1.into_pyarray(py))?;
    Ok(out)
}

/// Analytic frequency response H(j2πf) of every output to the road (no simulation):
/// H = C(jωI − A)⁻¹(B + jωE) + D + jωF from the model's state-space form.
///
/// Parameters
/// ----------
/// freqs : array_like of float
///     Frequencies [Hz], each 0 (the static gain) … 1e4.
/// c1 : float, optional
///     Damper coefficient [N·s/m] (c4 for ``"passive"``); default the model's own.
/// model : {"cs", "passive"}
///     The changing-stiffness car or the passive car.
/// openings : int, optional
///     Orifice openings (Table 2); sets c1 instead of ``c1``.
///
/// Returns
/// -------
/// dict of str to numpy.ndarray
///     ``frequency`` (float64) and, for each of the 12 outputs, the complex gain output/x
///     (complex128; ``abs`` is the transmissibility, ``numpy.angle`` the phase).
///
/// Raises
/// ------
/// ValueError
///     A frequency or coefficient the core refuses, with its message.
#[pyfunction]
#[pyo3(signature = (freqs, c1=None, model="cs", openings=None))]
fn response<'py>(
    py: Python<'py>,
    freqs: &Bound<'py, PyAny>,
    c1: Option<&Bound<'py, PyAny>>,
    model: &str,
    openings: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = Model::parse(model)?;
    let model = match model.damper(c1, openings)? {
        Some(Damper::Fixed(c)) => model.with_damper(c)?,
        Some(Damper::Schedule(_)) => {
            return Err(PyValueError::new_err(
                "response: c1 must be one number (a frequency response has one damper)",
            ))
        }
        None => model,
    };
    let freqs = samples("freqs", freqs)?;
    let gains = py
        .detach(move || {
            freqs
                .iter()
                .map(|&f| match model {
                    Model::Cs(m) => frequency_response(&m, f),
                    Model::Passive(m) => frequency_response(&m, f),
                })
                .collect::<Result<Vec<_>, _>>()
                .map(|r| (freqs, r))
        })
        .map_err(value_error)?;
    let (freqs, gains) = gains;
    let out = PyDict::new(py);
    out.set_item("frequency", freqs.into_pyarray(py))?;
    for (k, name) in OUTPUT_NAMES.iter().enumerate() {
        let col: Vec<Complex64> = gains
            .iter()
            .map(|g| Complex64::new(g.gains[k].re, g.gains[k].im))
            .collect();
        out.set_item(*name, col.into_pyarray(py))?;
    }
    Ok(out)
}

/// Reads a JSON list of cases, each an object of [`SweepCase`] fields given over
/// [`SweepCase::table_1`] (`base` merged field by field), and checks every case and the sweep's
/// size before any work: the core's `validate` and `check_size`, errors naming the case.
fn sweep_cases_from_json(cases: &str) -> PyResult<Vec<SweepCase>> {
    let list: Vec<serde_json::Value> = serde_json::from_str(cases)
        .map_err(|e| PyValueError::new_err(format!("cases: not a list of dicts ({e})")))?;
    let defaults = serde_json::to_value(SweepCase::table_1()).map_err(value_error)?;
    let mut out = Vec::with_capacity(list.len());
    let mut steps: u64 = 0;
    for (i, given) in list.into_iter().enumerate() {
        let err = |e: &dyn std::fmt::Display| PyValueError::new_err(format!("case {i}: {e}"));
        let serde_json::Value::Object(given) = given else {
            return Err(err(&"must be a dict of SweepCase fields"));
        };
        let mut case = defaults.clone();
        for (key, value) in given {
            match (case.get_mut(&key), value) {
                (Some(serde_json::Value::Object(base)), serde_json::Value::Object(v))
                    if key == "base" =>
                {
                    base.extend(v);
                }
                (_, value) => {
                    case[key] = value;
                }
            }
        }
        let case: SweepCase = serde_json::from_value(case).map_err(|e| err(&e))?;
        let (_, n) = case.validate().map_err(|e| err(&e))?;
        steps = steps.saturating_add(n as u64);
        out.push(case);
    }
    suspension::sweep::check_size(out.len(), steps).map_err(value_error)?;
    Ok(out)
}

/// Row `index` of a sweep as a dict of [`SWEEP_COLUMNS`] (`None` for an empty cell).
fn row_dict<'py>(
    py: Python<'py>,
    index: usize,
    case: &SweepCase,
    result: &Result<suspension::sweep::SweepRow, suspension::sweep::SweepError>,
) -> PyResult<Bound<'py, PyDict>> {
    let row = PyDict::new(py);
    for ((name, _), cell) in SWEEP_COLUMNS.iter().zip(row_cells(index, case, result)) {
        match cell {
            Cell::Float(v) => row.set_item(*name, v)?,
            Cell::Int(v) => row.set_item(*name, v)?,
            Cell::Text(v) => row.set_item(*name, v)?,
            Cell::Bool(v) => row.set_item(*name, v)?,
        }
    }
    Ok(row)
}

/// The core's sweep of `cases` (JSON, see `suspension.sweep`), rows numbered from `first`.
#[pyfunction]
#[pyo3(signature = (cases, first=0))]
fn sweep_json<'py>(
    py: Python<'py>,
    cases: &str,
    first: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let cases = sweep_cases_from_json(cases)?;
    let (cases, results) = py.detach(move || {
        let results = sweep_cases(&cases);
        (cases, results)
    });
    cases
        .iter()
        .zip(&results)
        .enumerate()
        .map(|(i, (case, r))| row_dict(py, first + i, case, r))
        .collect()
}

/// The cases of `cases` (JSON) checked and completed with Table 1's defaults, as JSON (every
/// field given): what a worker of a distributed sweep is sent.
#[pyfunction]
fn check_cases_json(cases: &str) -> PyResult<String> {
    serde_json::to_string(&sweep_cases_from_json(cases)?).map_err(value_error)
}

/// The native module: `simulate`, `response`, `Controller`, the sweep's JSON entry points
/// and `OUTPUT_NAMES`, `SWEEP_COLUMNS`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(response, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_json, m)?)?;
    m.add_function(wrap_pyfunction!(check_cases_json, m)?)?;
    m.add_class::<Controller>()?;
    m.add(
        "SWEEP_COLUMNS",
        SWEEP_COLUMNS.iter().map(|c| c.0).collect::<Vec<_>>(),
    )?;
    m.add("OUTPUT_NAMES", OUTPUT_NAMES.to_vec())?;
    Ok(())
}
