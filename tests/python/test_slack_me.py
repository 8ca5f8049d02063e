"""The slack tyre in Model Exchange under fmpy: its contact switches are state events (the event
indicator `tire_margin`), located by fmpy's CVode root finding and handled by
fmi2NewDiscreteStates / fmi3UpdateDiscreteStates, against the core's exact
`suspension simulate --tire slack` on a road that throws the wheel (a 5 cm step).

Needs `cargo build --release --workspace` and
`cargo run --release -p suspension-fmu --bin package-fmu` first (see test_fmus.py).
"""

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SUSPENSION_BIN", ROOT / "target" / "release" / "suspension"))
FMU_DIR = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
OUTPUTS = ["z", "z_dot", "z_ddot", "y", "y_dot", "z1", "z1_dot", "travel",
           "damper_force", "spring1_force", "spring2_force", "tire_force"]
PASSIVE_OUTPUTS = ["z", "z_dot", "z_ddot", "y", "y_dot", "travel", "damper_force",
                   "spring1_force", "tire_force"]
DT = 1e-3
STEP = 0.05   # m: the tyre's compression throws the wheel
SHIFT = 100   # the FMU's road jumps at t = 0.1 s, the core's at 0: FMU(t) = core(t − 0.1)
T_END = 0.5

# Measured (fmpy 0.3.32, CVode at the DefaultExperiment's tolerance 1e-8), max |FMU − core| over
# the outputs relative to each one's peak: quarter car 2.0e-5 (z1_dot; lift-offs at the same 10
# samples), passive 3.2e-7 (damper_force; one lift-off); FMI 3.0 the same figures. Bounds ≈ 1.5×.
BOUND = {"ChangingStiffnessQuarterCar": 3.0e-5, "PassiveQuarterCar": 4.8e-7}


@pytest.fixture(scope="module")
def tmp():
    d = Path(tempfile.mkdtemp(prefix="fmu-slack-me-"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


def core_run(tmp, model):
    """`suspension simulate --tire slack` on the step: time and the outputs."""
    if not BIN.exists():
        pytest.fail(f"{BIN} missing: build first")
    out = tmp / f"core-{model}.csv"
    subprocess.run([str(BIN), "simulate", "--model", model, "--road", f"step:{STEP}",
                    "--tire", "slack", "--t-end", repr(T_END), "--dt", repr(DT),
                    "--out", str(out)], check=True, capture_output=True)
    return np.genfromtxt(out, delimiter=",", names=True)


def on_grid(result, n):
    """Rows of `result` at t = k·DT (fmpy adds rows at events off the grid; at an event time on
    the grid, the row after the event)."""
    k = np.rint(result["time"] / DT)
    keep = np.isclose(result["time"], k * DT, rtol=0, atol=1e-12)
    rows = result[keep]
    idx = np.rint(rows["time"] / DT).astype(int)
    last = {i: j for j, i in enumerate(idx)}
    rows = rows[[last[i] for i in sorted(last)]]
    assert len(rows) >= n
    return rows[:n]


def airborne(tire_force, w):
    """Samples where the tyre carries nothing but reports the static load (the wheel flies)."""
    return np.asarray(tire_force) == w


def starts(flags):
    """Indices where an airborne interval starts."""
    f = np.asarray(flags, dtype=bool)
    return list(np.nonzero(f[1:] & ~f[:-1])[0] + 1)


CASES = [("ChangingStiffnessQuarterCar", "cs", OUTPUTS, "2.0"),
         ("PassiveQuarterCar", "passive", PASSIVE_OUTPUTS, "2.0"),
         ("ChangingStiffnessQuarterCar", "cs", OUTPUTS, "3.0"),
         ("PassiveQuarterCar", "passive", PASSIVE_OUTPUTS, "3.0")]


@pytest.mark.parametrize("identifier, model, names, version", CASES,
                         ids=[f"{c[0]}-fmi{c[3]}" for c in CASES])
def test_model_exchange_slack_tyre_lifts_off_and_lands_as_the_core(tmp, identifier, model,
                                                                   names, version):
    import fmpy
    path = (FMU_DIR / f"{identifier}.fmu" if version == "2.0"
            else FMU_DIR / "fmi3" / f"{identifier}.fmu")
    if not path.exists():
        pytest.fail(f"{path} missing: package first")
    core = core_run(tmp, model)
    sig = np.array([(0.0, 0.0), (0.1, 0.0), (0.1, STEP), (2.0, STEP)],
                   dtype=[("time", float), ("x", float)])
    from fmpy import read_model_description
    start = {"tire_contact": 1.0}
    for v in read_model_description(str(path)).modelVariables:
        if v.name == "c1":  # the quarter car's damper input, held at its start value
            start["c1"] = float(v.start)
    res = fmpy.simulate_fmu(str(path), fmi_type="ModelExchange", stop_time=T_END + 0.1,
                            output_interval=DT, input=sig, output=names, start_values=start)
    rows = on_grid(res, len(core) + SHIFT)[SHIFT + 1:]
    ref = core[1:len(rows) + 1]
    # The static load: what the core's tire_force reads in the air (its most common value).
    vals, counts = np.unique(ref["tire_force"], return_counts=True)
    w = float(vals[np.argmax(counts)])
    core_air, fmu_air = airborne(ref["tire_force"], w), airborne(rows["tire_force"], w)
    assert core_air.sum() > 20, "the step must throw the wheel"
    # The airborne intervals start (and end) at the same samples.
    assert starts(fmu_air) == starts(core_air), (starts(fmu_air), starts(core_air))
    assert starts(~fmu_air) == starts(~core_air)
    errs = {n: float(np.max(np.abs(rows[n] - ref[n])) / max(np.max(np.abs(ref[n])), 1e-300))
            for n in names}
    print(identifier, version, "lift-offs at samples", starts(core_air), errs)
    assert max(errs.values()) < BOUND[identifier], errs
