"""The shipped fmpy helper (fmu/python/suspension_fmpy.py) as a user calls it: no warnings, the
core's results with input derivatives, and the measured accuracy of held inputs."""

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "fmu" / "python"))
import suspension_fmpy as sf  # noqa: E402

BIN = Path(os.environ.get("SUSPENSION_BIN", ROOT / "target" / "release" / "suspension"))
FMU_DIR = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
QC = FMU_DIR / "ChangingStiffnessQuarterCar.fmu"


def _need(path):
    if not path.exists():
        pytest.fail(f"{path} missing: build and package first (scripts/test-all.sh)")


def core(road, t_end, extra=()):
    _need(BIN)
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "run.csv"
        subprocess.run([str(BIN), "simulate", "--model", "cs", "--road", road, "--t-end",
                        repr(t_end), "--dt", "0.001", "--out", str(out), *extra],
                       check=True, capture_output=True)
        return np.genfromtxt(out, delimiter=",", names=True)


def on_grid(res, dt, n):
    """Rows at t = k·dt, k = 0..n-1 (the first of repeated times)."""
    k = np.rint(res["time"] / dt)
    rows = res[np.isclose(res["time"], k * dt, rtol=0, atol=1e-12)]
    _, first = np.unique(np.rint(rows["time"] / dt), return_index=True)
    return rows[first][:n]


def test_readme_call_runs_without_warnings(capfd):
    _need(QC)
    res = sf.simulate(QC, stop_time=2.0, times=[0.0, 0.1, 2.0], x=[0.0, 0.01, 0.01], jumps=True,
                      start_values={"c1": 1700.0})
    out, err = capfd.readouterr()
    assert "Warning" not in out + err, out + err
    # The car moves: the 1 cm step lifts the body to an overshoot above 1 cm.
    assert 0.011 < res["z"].max() < 0.02, res["z"].max()
    assert list(res.dtype.names) == ["time"] + sf.OUTPUTS


def test_piecewise_linear_road_with_derivatives_is_the_core():
    # A 2 Hz sine as its 1 ms chords: linear between samples, so the FMU with input
    # derivatives (fmpy passes each chord's slope) computes the core's run on the same chords.
    _need(QC)
    t_end, dt = 1.0, 1e-3
    t = np.arange(int(round(t_end / dt)) + 2) * dt
    x = 0.01 * np.sin(2 * np.pi * 2.0 * t)
    with tempfile.TemporaryDirectory() as d:
        road = Path(d) / "road.csv"
        np.savetxt(road, np.column_stack([t, x]), delimiter=",", header="time,x", comments="",
                   fmt="%.17g")
        ref = core(f"csv:{road}", t_end)
    res = on_grid(sf.simulate(QC, stop_time=t_end, times=t, x=x, output_interval=dt), dt, len(ref))
    # Positions (not the rates the tyre damping makes ẋ-dependent at the kinks): 1e-12 of peak
    # (measured ≤ 1.2e-13 in tests/python/test_fmus.py).
    for name in ["z", "y", "z1", "travel"]:
        err = np.max(np.abs(res[name] - ref[name])) / np.max(np.abs(ref[name]))
        assert err < 1e-12, (name, err)


@pytest.mark.parametrize("interval, measured", [(1e-3, 0.0104), (1e-2, 0.101)])
def test_held_inputs_accuracy_against_output_interval(interval, measured):
    # Held inputs (no derivatives) on a 5 Hz, 1 cm sine, 2 s: the road is held over each
    # communication step, a delay of about half a step. Max |z error| / peak |z| against the
    # core's exact run; the documented figure (module docstring, README) is `measured`, asserted
    # within ±30 % so that the documentation cannot drift from the behaviour.
    _need(QC)
    t_end, f = 2.0, 5.0
    ref = core(f"sine:{f}", t_end)
    t = np.linspace(0.0, t_end + 0.1, 21001)
    x = 0.01 * np.sin(2 * np.pi * f * t)
    res = sf.simulate(QC, stop_time=t_end, times=t, x=x, output_interval=interval,
                      derivatives=False, kinks=False, outputs=["z"])
    every = int(round(interval / 1e-3))
    got = on_grid(res, interval, int(round(t_end / interval)) + 1)
    want = ref[::every][: len(got)]
    err = np.max(np.abs(got["z"] - want["z"])) / np.max(np.abs(want["z"]))
    print(f"held inputs, output interval {interval}: {err:.4f} of peak")
    assert 0.7 * measured < err < 1.3 * measured, err
