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
"""

from ._native import OUTPUT_NAMES, response, simulate

__all__ = ["OUTPUT_NAMES", "response", "simulate"]
