//! `suspension._native`: the Python bindings (PyO3, abi3) of the `suspension` core.
//!
//! Thin by design: every equation, range check and error message is the core's. A binding
//! converts Python arguments to the core's types, runs the core with the GIL released, and
//! turns the core's errors into `ValueError` with their message. The Python package
//! (`python/suspension/`) re-exports these functions.

use numpy::{AllowTypeChange, Complex64, IntoPyArray, PyArrayLike1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use suspension::frequency::frequency_response;
use suspension::road::SampledRoad;
use suspension::sweep::{row_cells, sweep_cases, Cell, SweepCase, SWEEP_COLUMNS};
use suspension::{
    c1_for_openings, simulate as core_simulate, ChangingStiffnessModel, DamperControl,
    ParameterSet, PassiveModel, QuarterCarModel, RunOptions, SolverKind, OUTPUT_NAMES,
};

/// Any error of the core, as a Python `ValueError` carrying its message.
fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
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
    /// `"cs"` or `"passive"`, as the CLI's `--model`.
    fn parse(name: &str) -> PyResult<Self> {
        let p = ParameterSet::default();
        match name {
            "cs" => Ok(Self::Cs(ChangingStiffnessModel::new(p.changing_stiffness))),
            "passive" => Ok(Self::Passive(PassiveModel::new(p.passive))),
            other => Err(PyValueError::new_err(format!(
                "model: `{other}` is not one of \"cs\", \"passive\""
            ))),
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
                let n: u32 = n.extract().map_err(|_| {
                    PyValueError::new_err(format!(
                        "openings: `{n}` is not a whole number (Table 2's openings)"
                    ))
                })?;
                Ok(Some(Self::Fixed(c1_for_openings(n).map_err(value_error)?)))
            }
            (None, None) => Ok(None),
            (Some(c), None) => {
                if let Ok(v) = c.extract::<f64>() {
                    return Ok(Some(Self::Fixed(v)));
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

/// Runs `model` over `road` and returns `time` and the 12 outputs as columns.
fn run<M: QuarterCarModel<N> + Clone, const N: usize>(
    model: &M,
    road: &SampledRoad,
    opts: &RunOptions,
    schedule: Option<Vec<(f64, f64)>>,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), String> {
    let control = schedule.map_or(DamperControl::Fixed, DamperControl::Schedule);
    let traj = core_simulate(model, road, opts, control, None).map_err(|e| e.to_string())?;
    let mut columns = vec![Vec::with_capacity(traj.time.len()); OUTPUT_NAMES.len()];
    for o in &traj.outputs {
        for (col, v) in columns.iter_mut().zip(o.values()) {
            col.push(v);
        }
    }
    Ok((traj.time, columns))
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
/// dt : float
///     Step and output interval [s], 1e-7 … 10.
/// t_end : float, optional
///     End time [s]; default the last road time.
/// model : {"cs", "passive"}
///     The changing-stiffness 3-DOF car or the passive 2-DOF car.
/// openings : int, optional
///     Orifice openings (Table 2: 2, 4, 6, 8, 10); sets c1 instead of ``c1``.
///
/// Returns
/// -------
/// dict of str to numpy.ndarray (float64)
///     ``time`` and the 12 outputs ``z, z_dot, z_ddot, y, y_dot, z1, z1_dot, travel,
///     damper_force, spring1_force, spring2_force, tire_force`` (the passive car has no z1
///     and no spring 2: those are NaN).
///
/// Raises
/// ------
/// ValueError
///     Any input the core refuses (NaN, inf, out of range, too many steps), with the core's
///     message, before any work.
#[pyfunction]
#[pyo3(signature = (time, x, c1=None, dt=1e-3, t_end=None, model="cs", openings=None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    time: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    c1: Option<&Bound<'py, PyAny>>,
    dt: f64,
    t_end: Option<f64>,
    model: &str,
    openings: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = Model::parse(model)?;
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
    let (model, schedule) = match model.damper(c1, openings)? {
        None => (model, None),
        Some(Damper::Fixed(c)) => (model.with_damper(c)?, None),
        // Before the schedule's first time its first value applies (as the CLI does).
        Some(Damper::Schedule(table)) => {
            let first = table.first().map_or(model.nominal_damper(), |e| e.1);
            (model.with_damper(first)?, Some(table))
        }
    };
    let (t, columns) = py
        .detach(move || match model {
            Model::Cs(m) => run(&m, &road, &opts, schedule),
            Model::Passive(m) => run(&m, &road, &opts, schedule),
        })
        .map_err(PyValueError::new_err)?;
    let out = PyDict::new(py);
    out.set_item("time", t.into_pyarray(py))?;
    for (name, col) in OUTPUT_NAMES.iter().zip(columns) {
        out.set_item(*name, col.into_pyarray(py))?;
    }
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

/// The native module: `simulate`, `response`, the sweep's JSON entry points and
/// `OUTPUT_NAMES`, `SWEEP_COLUMNS`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(response, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_json, m)?)?;
    m.add_function(wrap_pyfunction!(check_cases_json, m)?)?;
    m.add(
        "SWEEP_COLUMNS",
        SWEEP_COLUMNS.iter().map(|c| c.0).collect::<Vec<_>>(),
    )?;
    m.add("OUTPUT_NAMES", OUTPUT_NAMES.to_vec())?;
    Ok(())
}
