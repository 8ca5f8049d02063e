"""The quarter-car FMU's damper c1 and parameters through fmpy, against the CLI.

Non-default c1 and parameters (set before fmi2SetupExperiment, or during initialisation) and
c1 changed mid-run, run in fmpy (its low-level FMU2Slave with the importer's own call sequence,
and its simulate_fmu with start values and an input table), each compared output by output with
`suspension simulate --c1-schedule ...` on the same road step.

Needs `cargo build --release --workspace` and
`cargo run --release -p suspension-fmu --bin package-fmu` first. SUSPENSION_BIN and FMU_DIR
default to target/release/suspension and target/fmu under the repository root.

Tolerance: TOL = 1e-12 of each output's peak for the FMU2Slave runs. The FMU steps the core's
solver and the CLI writes every value in shortest round-trip form, so those runs agree bit for
bit (measured: 0 in every comparison); the bound leaves room for a reordering of the same
floating-point operations and is ten orders below what an ignored c1 or parameter changes
(≥ 0.17 of the peak, checked by `test_the_compared_settings_really_differ`). simulate_fmu runs
are held to 1.5× what they measure (TOL_SIMULATE).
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
QC = FMU_DIR / "ChangingStiffnessQuarterCar.fmu"
OUTPUTS = ["z", "z_dot", "z_ddot", "y", "y_dot", "z1", "z1_dot", "travel",
           "damper_force", "spring1_force", "spring2_force", "tire_force"]
DT = 1e-3
TOL = 1e-12
# simulate_fmu: measured 3.2e-13 (z_dot, non-default parameters; 1.8e-13 with Table 1), not 0:
# fmpy's step size is (n + 1)·DT − n·DT, which differs from DT by rounding, so the FMU's exact
# step is another matrix exponential. Bound 1.5×.
TOL_SIMULATE = 4.8e-13

# Table 2, typed from the paper.
C1_2, C1_4, C1_6, C1_8, C1_10 = 2239.2128, 1700.0, 1000.0, 550.0, 330.0
# Every parameter away from Table 1, each by a different factor.
PARAMS = {"m1": 260.0, "m2": 15.0, "m3": 2.5, "k1": 7000.0, "k2": 30000.0, "k3": 300000.0,
          "c2": 400.0}


def _need(path):
    if not path.exists():
        pytest.fail(f"{path} missing: build and package first (see module docstring)")


@pytest.fixture(scope="module")
def tmp():
    d = Path(tempfile.mkdtemp(prefix="fmu-c1-"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


def cli_run(tmp, t_end, schedule, params=None):
    """`suspension simulate` over the 0.01 m step with the c1 `schedule` [(from time, c1), ...]
    and `params` (the CS section of a parameter file): a structured array, time + 12 outputs."""
    _need(BIN)
    key = abs(hash((t_end, tuple(schedule), tuple(sorted((params or {}).items())))))
    out = tmp / f"cli-{key}.csv"
    args = [str(BIN), "simulate", "--model", "cs", "--road", "step", "--t-end", repr(t_end),
            "--dt", repr(DT), "--out", str(out),
            "--c1-schedule", ",".join(f"{t!r}:{c!r}" for t, c in schedule)]
    if params:
        pf = tmp / f"params-{key}.toml"
        pf.write_text("[changing_stiffness]\n"
                      + "".join(f"{k} = {v!r}\n" for k, v in params.items()))
        args += ["--params", str(pf)]
    subprocess.run(args, check=True, capture_output=True)
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert list(data.dtype.names) == ["time"] + OUTPUTS
    return data


def max_rel(a, b):
    """Largest |a − b| over the run relative to b's peak, per output."""
    return {n: float(np.max(np.abs(a[n] - b[n])) / max(np.max(np.abs(b[n])), 1e-300))
            for n in OUTPUTS}


def assert_matches(label, fmu, core, tol=TOL):
    assert len(fmu) == len(core), (label, len(fmu), len(core))
    errs = max_rel(fmu, core)
    print(label, f"worst {max(errs.values()):.2e}", errs)
    assert max(errs.values()) <= tol, (label, errs)


def _slave(name):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    _need(QC)
    md = read_model_description(str(QC))
    d = extract(str(QC))
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return s, d, vr


def run_slave(t_end, before_setup=None, during_init=None, changes=None):
    """The FMU through fmpy's FMU2Slave: `before_setup` and `during_init` are {name: value}
    set at those points; the road steps to 0.01 m at t = 0 (set once after initialisation);
    `changes` {step index: c1} are set between steps. Rows at t = k·DT like the CLI's."""
    s, d, vr = _slave("c1-paths")
    changes = changes or {}
    try:
        s.instantiate()
        if before_setup:
            s.setReal([vr[n] for n in before_setup], list(before_setup.values()))
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        if during_init:
            s.setReal([vr[n] for n in during_init], list(during_init.values()))
        s.exitInitializationMode()
        s.setReal([vr["x"]], [0.01])
        out = [vr[n] for n in OUTPUTS]
        rows = [tuple(s.getReal(out))]
        for k in range(int(round(t_end / DT))):
            if k in changes:
                s.setReal([vr["c1"]], [changes[k]])
            s.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
            rows.append(tuple(s.getReal(out)))
        s.terminate()
    finally:
        s.freeInstance()
        shutil.rmtree(d, ignore_errors=True)
    return np.array(rows, dtype=[(n, float) for n in OUTPUTS])


def state_bytes(s):
    """The instance's serialized FMU state."""
    st = s.getFMUstate()
    try:
        return bytes(s.serializeFMUstate(st))
    finally:
        s.freeFMUstate(st)


def test_the_compared_settings_really_differ(tmp):
    # Against these differences, TOL = 1e-12 is no bound at all on a wrong run: an FMU ignoring
    # c1 or a parameter fails every comparison below by many orders.
    base = cli_run(tmp, 1.0, [(0.0, C1_2)])
    for label, other in [("c1 330", cli_run(tmp, 1.0, [(0.0, C1_10)])),
                         ("parameters", cli_run(tmp, 1.0, [(0.0, C1_2)], PARAMS)),
                         ("c1 → 330 at 0.2 s", cli_run(tmp, 1.0, [(0.0, C1_2), (0.2, C1_10)]))]:
        errs = max_rel(other, base)
        print(label, errs["z"], errs["damper_force"])
        assert errs["z"] > 1e-3 and errs["damper_force"] > 1e-3, (label, errs)


@pytest.mark.parametrize("where", ["before_setup", "during_init"])
def test_slave_non_default_c1_and_parameters_with_mid_run_changes(tmp, where):
    t_end = 1.0
    start = {**PARAMS, "c1": C1_6}
    changes = {200: C1_10, 400: C1_4, 401: C1_8}
    kw = {where: start}
    fmu = run_slave(t_end, changes=changes, **kw)
    core = cli_run(tmp, t_end, [(0.0, C1_6), (0.2, C1_10), (0.4, C1_4), (0.401, C1_8)], PARAMS)
    assert_matches(f"slave, set {where}, three changes", fmu, core)


def test_slave_c1_before_setup_overridden_during_init(tmp):
    # The value in force when initialisation ends is the one that counts.
    fmu = run_slave(1.0, before_setup={"c1": C1_10}, during_init={"c1": C1_4})
    assert_matches("slave, c1 330 then 1700 in init", fmu, cli_run(tmp, 1.0, [(0.0, C1_4)]))


def test_slave_refused_c1_changes_nothing(tmp):
    # fmpy raises on fmi2Error; after each refusal the run must go on exactly as the core's.
    from fmpy.fmi1 import FMICallException  # fmpy's exception for a status above Warning
    s, d, vr = _slave("refused")
    out = [vr[n] for n in OUTPUTS]
    try:
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.setReal([vr["x"]], [0.01])
        rows = [tuple(s.getReal(out))]
        for k in range(500):
            if k == 100:
                s.setReal([vr["c1"]], [C1_8])
            if k == 300:
                before = state_bytes(s)
                for bad in (-5.0, -1e-300, float("nan"), float("inf")):
                    with pytest.raises(FMICallException):
                        s.setReal([vr["c1"]], [bad])
                    assert state_bytes(s) == before, bad
                with pytest.raises(FMICallException):
                    s.setReal([vr["c1"], vr["k2"]], [C1_10, 1.0])  # k2 is fixed after init
                assert state_bytes(s) == before
                assert s.getReal([vr["c1"]]) == [C1_8]
            s.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
            rows.append(tuple(s.getReal(out)))
        s.terminate()
    finally:
        s.freeInstance()
        shutil.rmtree(d, ignore_errors=True)
    fmu = np.array(rows, dtype=[(n, float) for n in OUTPUTS])
    assert_matches("slave, refused c1", fmu, cli_run(tmp, 0.5, [(0.0, C1_2), (0.1, C1_8)]))


@pytest.mark.parametrize("params", [None, PARAMS], ids=["table-1", "non-default"])
def test_simulate_fmu_input_table_with_a_mid_run_c1_change(tmp, params):
    """fmpy's simulate_fmu: parameters as start values, x and c1 as an input table, the road
    step at t = 0 and c1 switching from 4 to 10 openings at t = 0.3 s."""
    import fmpy
    _need(QC)
    t_end = 1.0
    sig = np.array([(0.0, 0.0, C1_4), (0.0, 0.01, C1_4), (0.3, 0.01, C1_4),
                    (0.3, 0.01, C1_10), (t_end + 1.0, 0.01, C1_10)],
                   dtype=[("time", float), ("x", float), ("c1", float)])
    res = fmpy.simulate_fmu(str(QC), stop_time=t_end, output_interval=DT, input=sig,
                            output=OUTPUTS, start_values=params or {})
    # fmpy applies the t = 0 step from its first communication point on: the FMU sees the road
    # step at t = DT, the core at t = 0, so FMU(t) = core(t − DT) and the c1 switch at 0.3 s in
    # fmpy's time is at 0.299 s in the core's. Rows of fmpy at repeated input times: the first.
    k = np.rint(res["time"] / DT)
    on = res[np.isclose(res["time"], k * DT, rtol=0, atol=1e-12)]
    _, first = np.unique(np.rint(on["time"] / DT), return_index=True)
    fmu = on[first]
    core = cli_run(tmp, t_end, [(0.0, C1_4), (0.299, C1_10)], params)
    # Row k of fmpy is recorded after the step to t_k, before the input at t_k is applied: from
    # the first step after the jump on, fmpy's row k + 1 is the core's row k.
    assert_matches(f"simulate_fmu, {'non-default' if params else 'Table 1'}", fmu[2:],
                   core[1:len(fmu) - 1], TOL_SIMULATE)
