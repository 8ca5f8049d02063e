"""The changing-stiffness shock absorber quarter car, from Python.

The Rust core (the repository's ``suspension`` crate) does the work: the paper's 3-DOF
changing-stiffness car and the passive 2-DOF car, solved exactly (matrix exponential, first-order
hold on a piecewise-linear road), with the core's input checks and error messages.

Functions
---------
simulate(time, x, c1=None, dt=1e-3, t_end=None, model="cs", openings=None)
    A run over a road given by samples; a dict of numpy arrays (``time`` and ``OUTPUT_NAMES``).
response(freqs, c1=None, model="cs", openings=None)
    The analytic frequency response of every output; a dict of numpy arrays.
sweep(cases)
    Design sweep: one summary row (a dict of ``SWEEP_COLUMNS``) per case, on all cores.
check_cases(cases)
    The cases checked and completed with Table 1's defaults (what a sweep runs).

``suspension.dask.sweep(client, cases)`` runs the same sweep on a Dask cluster.
"""

import json

from . import _native
from ._native import OUTPUT_NAMES, SWEEP_COLUMNS, response, simulate

__all__ = ["OUTPUT_NAMES", "SWEEP_COLUMNS", "check_cases", "response", "simulate", "sweep"]


def _plain(value):
    # numpy scalars (np.float64 is a float already; np.int64, np.bool_ are not).
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not a number, string, bool, list or dict")


def _cases_json(cases):
    try:
        return json.dumps(list(cases), allow_nan=False, default=_plain)
    except (TypeError, ValueError) as e:
        raise ValueError(f"cases: {e}") from None


def check_cases(cases):
    """Check sweep cases and complete them with the defaults, before any work.

    Parameters
    ----------
    cases : iterable of dict
        Each a dict of the core's ``SweepCase`` fields, any of them left out taking the value of
        ``SweepCase::table_1()``: ``k2`` [N/m], ``m3`` [kg], ``damper`` (``{"openings": n}``
        with n in Table 2, or ``{"c1": value}`` [N·s/m]), ``damper_scale``, ``class`` (ISO 8608
        "A"–"H"), ``speed`` [m/s], ``seed``, ``t_end`` [s], ``dt`` [s], ``slack_tire`` (bool),
        and ``base`` (a dict of Table 1's m1, m2, k1, k3, c2, ... merged field by field).
        Defaults: Table 1's car at 2 openings, class C at 20 m/s, seed 1, 20 s at 1 ms, slack
        tyre.

    Returns
    -------
    list of dict
        Every case with every field given.

    Raises
    ------
    ValueError
        An unknown field, a value of the wrong type, NaN or inf, a value outside the core's
        domain, or a sweep beyond the core's size limits (1e5 cases, 1e9 steps): the core's
        message, naming the case.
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
        ``travel_peak``, ``airborne_fraction``, ``lift_off``, and ``error`` (None, or why a
        run failed; its figures are then None). Each row is what a run of its case alone gives,
        bit for bit, whatever the thread count.

    Raises
    ------
    ValueError
        As :func:`check_cases`.
    """
    return _native.sweep_json(_cases_json(cases))
