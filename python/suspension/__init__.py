"""The changing-stiffness shock absorber quarter car, from Python.

The Rust core (the repository's ``suspension`` crate) does the work: the paper's 3-DOF
changing-stiffness car and the passive 2-DOF car, solved exactly (matrix exponential, first-order
hold on a piecewise-linear road), with the core's input checks and error messages.

Functions
---------
simulate(time, x, c1=None, dt=None, t_end=None, model="cs", openings=None, controller=None,
         params=None)
    A run over a road given by samples; a dict of numpy arrays (``time``, ``OUTPUT_NAMES`` and
    ``c1``), with a fixed or scheduled damper or a semi-active controller closing the loop.
response(freqs, c1=None, model="cs", openings=None)
    The analytic frequency response of every output; a dict of numpy arrays.
sweep(cases)
    Design sweep: one summary row (a dict of ``SWEEP_COLUMNS``) per case, on all cores.
check_cases(cases)
    The cases checked and completed with Table 1's defaults (what a sweep runs).

Classes
-------
Controller(law, *, c_sky=None, c_gnd=None, gain=None, alpha=None, c1_min=None, c1_max=None,
           rate_limit=None)
    The core's semi-active controllers of c1 (skyhook-on-off, skyhook, groundhook, hybrid,
    add): give one to ``simulate(..., controller=...)``, or call ``update(dt, z_dot, y_dot,
    damper_velocity, z_ddot)`` in a loop of your own.

``suspension.dask.sweep(client, cases)`` runs the same sweep on a Dask cluster.
"""

import json
import math

from . import _native
from ._native import OUTPUT_NAMES, SWEEP_COLUMNS, Controller, response, simulate

__all__ = ["OUTPUT_NAMES", "SWEEP_COLUMNS", "Controller", "check_cases", "response", "simulate",
           "sweep"]


def _plain(value):
    # numpy scalars (np.float64 is a float already; np.int64, np.bool_ are not).
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not a number, string, bool, list or dict")


def _not_finite(value, path):
    # The first NaN or ±inf in a case, as (dotted field path, value); None if there is none.
    if isinstance(value, dict):
        for key, v in value.items():
            found = _not_finite(v, f"{path}.{key}" if path else str(key))
            if found:
                return found
    elif isinstance(value, (list, tuple)):
        for k, v in enumerate(value):
            found = _not_finite(v, f"{path}[{k}]")
            if found:
                return found
    elif isinstance(value, float) and not math.isfinite(value):
        return path, value
    return None


def _cases_json(cases):
    # JSON for the core, which checks every field. JSON has no NaN or inf: those are refused
    # here, naming the case and the field, in the core's words.
    if isinstance(cases, (str, bytes, dict)):
        raise ValueError(f"cases: must be a list of dicts, got {type(cases).__name__}")
    try:
        cases = list(cases)
    except TypeError:
        raise ValueError(f"cases: must be a list of dicts, got {type(cases).__name__}") from None
    texts = []
    for i, case in enumerate(cases):
        try:
            texts.append(json.dumps(case, allow_nan=False, default=_plain))
        except (TypeError, ValueError) as e:
            found = _not_finite(_as_plain(case), "")
            if found:
                field, value = found
                raise ValueError(
                    f"case {i}: {field}: must be a finite number, got {value}") from None
            raise ValueError(f"case {i}: {e}") from None
    return "[" + ",".join(texts) + "]"


def _as_plain(value):
    # `value` with numpy scalars as Python ones (for _not_finite).
    if isinstance(value, dict):
        return {k: _as_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_as_plain(v) for v in value]
    if not isinstance(value, (str, bytes, bool, int, float)) and hasattr(value, "item"):
        return value.item()
    return value


def check_cases(cases):
    """Check sweep cases and complete them with the defaults, before any work.

    Parameters
    ----------
    cases : iterable of dict
        Each a dict of the core's ``SweepCase`` fields, any of them left out taking the value of
        ``SweepCase::table_1()``: ``k2`` [N/m], ``m3`` [kg], ``damper`` (``{"openings": n}``
        with n in Table 2, or ``{"c1": value}`` [N·s/m]), ``damper_scale``, ``class`` (ISO 8608
        "A"–"H"), ``speed`` [m/s], ``seed``, ``t_end`` [s], ``dt`` [s], ``slack_tire`` (bool),
        ``controller`` (a dict of the core's ``ControllerSpec``, e.g. ``{"law": "skyhook"}``),
        ``damper_table`` (``{"velocity": [...], "force": [...]}``, a parameter file's damper
        table: the run is the nonlinear car's with its forces × ``damper_scale``; bonded tyre
        only, ``slack_tire=False``) and ``base`` (a dict of Table 1's m1, m2, k1, k3, c2, ...
        merged field by field).
        Defaults: Table 1's car at 2 openings, class C at 20 m/s, seed 1, 20 s at 1 ms, slack
        tyre.

    Returns
    -------
    list of dict
        Every case with every field given; ``[]`` for no cases (an empty sweep is an empty
        table, not an error).

    Raises
    ------
    ValueError
        An unknown field, a value of the wrong type, NaN or inf (naming the case and the
        field), a value outside the core's domain, or a sweep beyond the core's size limits
        (1e5 cases, 1e9 steps): the core's message, naming the case. Nothing runs.
    """
    return json.loads(_native.check_cases_json(_cases_json(cases)))


def sweep(cases):
    """Run a design sweep on all cores (the core's ``sweep_cases``, rayon, GIL released).

    Parameters
    ----------
    cases : iterable of dict
        As for :func:`check_cases`. Every case is checked before any run.

    Returns
    -------
    list of dict
        One row per case, in case order, keyed by ``SWEEP_COLUMNS`` (the columns of the CLI's
        ``suspension sweep`` CSV): ``case`` (the index), the case's parameters, ``c1`` run,
        the ride figures ``wk_rms``, ``vdv``, ``tire_load_ratio``, ``travel_rms``,
        ``travel_peak``, ``airborne_fraction``, ``lift_off``, ``error`` (None, or why a
        run failed; its figures are then None), ``controller`` and ``damper_law`` (``linear``
        or ``table``). ``openings`` and ``c1`` are None where the setting does not act (a
        controller's or a damper table's row), ``damper_scale`` on a controller's row. Each row is what a run of its case alone gives,
        bit for bit, whatever the thread count. No cases: ``[]``.

    Raises
    ------
    ValueError
        As :func:`check_cases`.
    """
    return _native.sweep_json(_cases_json(cases))
