"""Small helpers for running the suspension FMUs in fmpy (no pytest, numpy and fmpy only).

    import sys; sys.path.insert(0, "fmu/python")   # in the repository's root
    import suspension_fmpy as sf
    res = sf.simulate("target/fmu/ChangingStiffnessQuarterCar.fmu", stop_time=2.0,
                      times=[0.0, 0.1, 2.0], x=[0.0, 0.01, 0.01], jumps=True,
                      start_values={"c1": 1700.0})

- `fix_input_derivatives()`: fmpy 0.3.32's `set_input_derivatives=True` allocates its
  derivative buffer with 9 entries whatever the number of continuous inputs, so it raises for
  these FMUs (1 or 2 inputs). This resizes the buffer to the number of inputs; the values passed
  are fmpy's own. Idempotent; a no-op on fmpy versions without the defect.
- `input_table(times, columns)` / `road_table(times, x, ...)`: an fmpy input table for inputs
  linear between samples (every sample repeated, so that fmpy stops there and passes the slope
  of the segment that starts there), or with jumps (`jumps=True`: steps at each sample, held in
  between).
- `simulate(...)`: `fmpy.simulate_fmu` of the quarter-car FMU over a road table, input
  derivatives on (exact for piecewise-linear roads: ≤ 1.2e-13 of peak against the core), the 12
  outputs by default.

Held inputs (`derivatives=False`) are what an importer without input derivatives does: the road
is held over each communication step, a delay of about half a step. Measured on a 5 Hz, 1 cm
sine against the core (`tests/python/test_fmpy_helper.py`, max |z error| over the sprung
displacement's peak, communication step = output interval): 1.04 % at 1 ms, 10.1 % at 10 ms
(it grows like the step). With input derivatives and a piecewise-linear road: ≤ 1e-12.
"""

import numpy as np

OUTPUTS = ["z", "z_dot", "z_ddot", "y", "y_dot", "z1", "z1_dot", "travel",
           "damper_force", "spring1_force", "spring2_force", "tire_force"]


def fix_input_derivatives():
    """Makes fmpy's `set_input_derivatives=True` work for any number of continuous inputs."""
    import fmpy.simulation as sim
    if getattr(sim.Input, "_suspension_fixed", False):
        return
    original = sim.Input.__init__

    def init(self, *args, **kwargs):
        original(self, *args, **kwargs)
        if getattr(self, "t", None) is None:
            return
        self.continuous = [
            info._replace(derivatives=(type(info.derivatives)._type_ * len(info.vrs))())
            for info in self.continuous
        ]

    sim.Input.__init__ = init
    sim.Input._suspension_fixed = True


def input_table(times, columns, jumps=False, before=1e-3, kinks=True):
    """An fmpy input table of `columns` (name → array as long as `times`), for any FMU.

    Linear between samples (`jumps=False`): each sample is repeated so that fmpy treats it as a
    kink and passes the slope of the segment starting there. Steps (`jumps=True`): each input
    jumps to each sample's value at its time and is held until the next. One row `before`
    seconds ahead of the first holds the first values. `kinks=False` (with `jumps=False`) writes
    each sample once: fmpy then interpolates between samples without stopping at them, as for a
    finely sampled smooth signal.
    """
    times = np.asarray(times, dtype=float)
    cols = {k: np.asarray(v, dtype=float) for k, v in dict(columns).items()}
    if times.ndim != 1 or len(times) == 0 or any(v.shape != times.shape for v in cols.values()):
        raise ValueError("times and every input must be 1-D arrays of the same length")
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) < 0):
        raise ValueError("times must be finite and non-decreasing")
    if not all(np.all(np.isfinite(v)) for v in cols.values()):
        raise ValueError("inputs must be finite")
    names = list(cols)
    rows = [(times[0] - before,) + tuple(cols[n][0] for n in names)]
    for i, t in enumerate(times):
        row = (t,) + tuple(cols[n][i] for n in names)
        if jumps and i > 0:
            rows.append((t,) + tuple(cols[n][i - 1] for n in names))
        rows += [row] if jumps or not kinks else [row, row]
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])


def road_table(times, x, jumps=False, before=1e-3, kinks=True, **inputs):
    """`input_table` for the quarter-car FMU: the road `x` and any other inputs by name."""
    return input_table(times, {"x": x, **inputs}, jumps=jumps, before=before, kinks=kinks)


def simulate(fmu, stop_time, times, x, jumps=False, output_interval=1e-3, outputs=None,
             derivatives=True, start_values=None, step_size=None, kinks=True, **inputs):
    """Runs `fmu` over the road (times, x) and returns fmpy's result (a structured array).

    The communication step is `step_size`, by default `output_interval`. Inputs of the FMU
    other than x that are not given as columns (the quarter car's c1) are
    held at their value in `start_values`, else at the FMU's declared start: every input has a
    column, so fmpy warns about none.
    """
    import fmpy
    start_values = dict(start_values or {})
    n = len(np.atleast_1d(times))
    for v in fmpy.read_model_description(str(fmu)).modelVariables:
        if v.causality == "input" and v.name != "x" and v.name not in inputs:
            value = float(start_values.pop(v.name, v.start))
            inputs[v.name] = np.full(n, value)
    if derivatives:
        fix_input_derivatives()
    # The communication step is the output interval unless given (fmpy would otherwise take
    # the model description's default step and only record at the interval).
    return fmpy.simulate_fmu(str(fmu), stop_time=stop_time, output_interval=output_interval,
                             step_size=step_size or output_interval,
                             input=road_table(times, x, jumps=jumps, kinks=kinks, **inputs),
                             output=list(outputs or OUTPUTS),
                             set_input_derivatives=derivatives,
                             start_values=start_values)
