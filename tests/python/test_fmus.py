"""Cross-checks of the two FMUs against real importers (fmpy, libcosim) and the core.

Needs `cargo build --release --workspace` and
`cargo run --release -p suspension-fmu --bin package-fmu` first. SUSPENSION_BIN and FMU_DIR
default to target/release/suspension and target/fmu under the repository root.
"""

import csv
import ctypes
import math
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import sys

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "fmu" / "python"))
import suspension_fmpy as sf  # noqa: E402  (the shipped fmpy helper)

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SUSPENSION_BIN", ROOT / "target" / "release" / "suspension"))
FMU_DIR = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
SHOCK_REF = BIN.parent / "shock-reference"
QC = FMU_DIR / "ChangingStiffnessQuarterCar.fmu"
SHOCK = FMU_DIR / "ChangingStiffnessShock.fmu"
PASSIVE = FMU_DIR / "PassiveQuarterCar.fmu"
OUTPUTS = ["z", "z_dot", "z_ddot", "y", "y_dot", "z1", "z1_dot", "travel",
           "damper_force", "spring1_force", "spring2_force", "tire_force"]


def _start_value(fmu, name):
    """The start value the FMU's model description declares for `name`."""
    from fmpy import read_model_description
    for v in read_model_description(str(fmu)).modelVariables:
        if v.name == name:
            return float(v.start)
    raise KeyError(name)


C2 = _start_value(QC, "c2") if QC.exists() else math.nan  # tire_force carries c2·ẋ
DT = 1e-3
EXACT = 1e-9  # with input derivatives: relative to each output's peak


def _need(path):
    if not path.exists():
        pytest.fail(f"{path} missing: build and package first (see module docstring)")


@pytest.fixture(scope="module")
def tmp():
    d = Path(tempfile.mkdtemp(prefix="fmu-xcheck-"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


def core_run(tmp, road, t_end, dt=DT):
    """`suspension simulate` on `road`: a structured array with time and the 12 outputs."""
    _need(BIN)
    out = tmp / f"core-{abs(hash((road, t_end, dt)))}.csv"
    subprocess.run([str(BIN), "simulate", "--model", "cs", "--road", road, "--t-end", repr(t_end),
                    "--dt", repr(dt), "--out", str(out)], check=True, capture_output=True)
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert list(data.dtype.names) == ["time"] + OUTPUTS
    return data


def kinked_signal(times, columns):
    """An fmpy input table for motion linear between samples (the shipped helper's, see
    fmu/python/suspension_fmpy.py): every sample repeated, one row DT before t0."""
    return sf.input_table(times, columns, before=DT)


def simulate_qc(signal, t_end, derivatives, **kw):
    import fmpy
    sf.fix_input_derivatives()
    _need(QC)
    return fmpy.simulate_fmu(str(QC), stop_time=t_end, output_interval=DT, input=signal,
                             output=OUTPUTS, set_input_derivatives=derivatives, **kw)


def on_grid(result, n):
    """Rows of `result` at t = k·DT, k = 0..n-1 (fmpy adds rows at input kinks off the grid)."""
    k = np.rint(result["time"] / DT)
    keep = np.isclose(result["time"], k * DT, rtol=0, atol=1e-12)
    rows = result[keep]
    _, first = np.unique(np.rint(rows["time"] / DT), return_index=True)
    rows = rows[first]
    assert len(rows) >= n
    return rows[:n]


def max_rel(a, b, names):
    """Largest |a − b| over the run, relative to the reference's peak, per output."""
    return {n: float(np.max(np.abs(a[n] - b[n])) / max(np.max(np.abs(b[n])), 1e-300)) for n in names}


def test_validate_fmu_reports_no_problems():
    from fmpy.validation import validate_fmu
    for path in (QC, SHOCK, PASSIVE):
        _need(path)
        assert validate_fmu(str(path)) == [], path


@pytest.mark.parametrize("derivatives", [True, False])
def test_step_road_matches_core(tmp, derivatives):
    # fmpy applies a step at t = 0 only from its first communication point on (its first
    # sample is held at t = 0): the FMU sees the step at t = DT, the core at t = 0. The system is
    # time-invariant, so FMU(t) = core(t − DT). A held road is exact for a step, so both runs
    # (with and without derivatives) must agree to EXACT.
    t_end = 1.0
    core = core_run(tmp, "step", t_end)
    sig = np.array([(0.0, 0.0), (0.0, 0.01), (2.0, 0.01)], dtype=[("time", float), ("x", float)])
    fmu = on_grid(simulate_qc(sig, t_end, derivatives), len(core))
    # Row k of the FMU is recorded after the step to t_k, before the input at t_k is applied:
    # at the jump (t = DT) it is the value just before it, the core's row 0 the one just after.
    # Compare from the first step after the jump on.
    errs = max_rel(fmu[2:], core[1:-1], OUTPUTS)
    print("step", derivatives, errs)
    assert max(errs.values()) < EXACT, errs


def _tire_corrected(rows, xdot):
    return rows["tire_force"] + C2 * xdot


def _check_exact(fmu, core, xdot_fmu, xdot_core, label):
    names = [n for n in OUTPUTS if n != "tire_force"]
    errs = max_rel(fmu, core, names)
    # tire_force = k3(y − x) + c2(ẏ − ẋ): at a communication point the FMU's ẋ is the slope of
    # the step just taken (what the importer gave), the core's the road's own derivative there.
    # Remove c2·ẋ from both and compare the rest exactly.
    a, b = _tire_corrected(fmu, xdot_fmu), _tire_corrected(core, xdot_core)
    errs["tire_force (c2·ẋ removed)"] = float(np.max(np.abs(a - b)) / np.max(np.abs(core["tire_force"])))
    print(label, errs)
    assert max(errs.values()) < EXACT, errs


def _zoh_tolerance(core, names):
    """A held input is the linear one delayed by DT/2 plus a zero-mean sawtooth of the same
    order, so each output is off by about (DT/2)·max|d out/dt|. Allowed: twice that (the
    sawtooth's share), relative to the peak."""
    tol = {}
    for n in names:
        rate = np.max(np.abs(np.diff(core[n]))) / DT
        tol[n] = 2 * (DT / 2) * rate / np.max(np.abs(core[n]))
    return tol


def _check_held(fmu, core, xdot_core, label):
    """Every output of a held-road run within the hold's own error. tire_force carries c2·ẋ,
    and a held road has ẋ = 0 over each step while the core's road moves: that term is removed
    from both (as in `_check_exact`) and the rest is held to the same bound."""
    names = [n for n in OUTPUTS if n != "tire_force"]
    errs = max_rel(fmu, core, names)
    tol = _zoh_tolerance(core, names)
    corrected = {"tire_force": _tire_corrected(core, xdot_core)}
    # The tyre force read at the end of a held step still sees the road held from the step's
    # start: its k3·x term lags a whole step, not DT/2, so its error reaches DT·max|d/dt|, which
    # is exactly _zoh_tolerance's figure (measured on the 2 Hz sine: the two agree to 3e-17).
    # Bound: 1.5× that.
    tire_tol = 1.5 * _zoh_tolerance(corrected, ["tire_force"])["tire_force"]
    a, b = fmu["tire_force"], corrected["tire_force"]
    errs["tire_force (c2·ẋ removed)"] = float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
    tol["tire_force (c2·ẋ removed)"] = tire_tol
    print(label, {n: (errs[n], tol[n]) for n in errs})
    for n in errs:
        assert errs[n] < tol[n], (n, errs[n], tol[n])
    # And the held run is measurably not exact (the tolerance is not vacuous).
    assert max(errs.values()) > 100 * EXACT


def test_sine_road_matches_core(tmp):
    f, amp, t_end = 2.0, 0.01, 1.0
    core = core_run(tmp, f"sine:{f}", t_end)
    n = len(core)
    t = np.arange(n + 1) * DT
    x = amp * np.sin(2 * np.pi * f * t)
    sig = kinked_signal(t, {"x": x})
    fmu = on_grid(simulate_qc(sig, t_end, True), n)
    slope = np.diff(x) / DT
    xdot_fmu = np.concatenate([[0.0], slope[: n - 1]])
    xdot_core = amp * 2 * np.pi * f * np.cos(2 * np.pi * f * core["time"])
    _check_exact(fmu, core, xdot_fmu, xdot_core, "sine, derivatives")
    held = on_grid(simulate_qc(sig, t_end, False), n)
    _check_held(held, core, xdot_core, "sine, held")


def test_csv_road_matches_core(tmp):
    # A random piecewise-linear road with 20 ms segments and one kink off the 1 ms grid
    # (fmpy then takes a shorter step: variable communication steps).
    rng = np.random.default_rng(7)
    t_end = 1.0
    times = list(np.round(np.arange(0.0, t_end + 0.1, 0.02), 12))
    times.insert(13, 0.2555)
    times = np.array(sorted(times))
    xs = np.concatenate([[0.0], np.cumsum(rng.normal(0, 0.002, len(times) - 1))])
    road = tmp / "road.csv"
    with open(road, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time", "x"])
        for a, b in zip(times, xs):
            w.writerow([repr(float(a)), repr(float(b))])
    core = core_run(tmp, f"csv:{road}", t_end)
    n = len(core)
    sig = kinked_signal(times, {"x": xs})
    fmu = on_grid(simulate_qc(sig, t_end, True), n)
    seg = np.clip(np.searchsorted(times, core["time"], side="right") - 1, 0, len(times) - 2)
    right = (xs[seg + 1] - xs[seg]) / (times[seg + 1] - times[seg])
    segl = np.clip(np.searchsorted(times, core["time"] - 1e-12, side="right") - 1, 0, len(times) - 2)
    left = (xs[segl + 1] - xs[segl]) / (times[segl + 1] - times[segl])
    left[0] = 0.0
    _check_exact(fmu, core, left, right, "csv, derivatives")
    held = on_grid(simulate_qc(sig, t_end, False), n)
    _check_held(held, core, right, "csv, held")


@pytest.mark.parametrize("derivatives", [True, False])
def test_shock_fmu_matches_core_element(tmp, derivatives):
    import fmpy
    _need(SHOCK)
    _need(SHOCK_REF)
    t_end = 0.5
    t = np.arange(int(round(t_end / DT)) + 1) * DT
    w = 2 * np.pi * 3.0
    cols = {
        "x_chassis": 0.01 * np.sin(w * t),
        "v_chassis": 0.01 * w * np.cos(w * t),
        "x_wheel": 0.02 * np.sin(2.3 * w * t) + 0.005,
        "v_wheel": 0.02 * 2.3 * w * np.cos(2.3 * w * t),
    }
    motion = tmp / "mounts.csv"
    with open(motion, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["time"] + list(cols))
        for i, ti in enumerate(t):
            wr.writerow([repr(float(ti))] + [repr(float(cols[c][i])) for c in cols])
    ref_path = tmp / f"shock-ref-{derivatives}.csv"
    args = [str(SHOCK_REF), str(motion), str(ref_path), "--preload", "500"]
    if not derivatives:
        args.append("--hold")
    subprocess.run(args, check=True, capture_output=True)
    ref = np.genfromtxt(ref_path, delimiter=",", names=True)
    sf.fix_input_derivatives()
    names = ["f_chassis", "f_wheel", "z1", "z1_dot", "damper_force", "travel"]
    res = fmpy.simulate_fmu(str(SHOCK), stop_time=t_end, output_interval=DT,
                            input=kinked_signal(t, cols), output=names,
                            start_values={"preload": 500.0}, set_input_derivatives=derivatives)
    fmu = on_grid(res, len(ref))
    errs = max_rel(fmu, ref, names)
    print("shock", derivatives, errs)
    # Held mounts: the FMU's inputs at a communication point are the samples themselves, the
    # reference's too (velocities are inputs, not derived), so both runs are exact.
    assert max(errs.values()) < EXACT, errs


def test_libcosim_override_manipulator_runs_the_quarter_car(tmp):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    _need(QC)
    t_end = 0.5
    n = int(round(t_end / DT))
    core = core_run(tmp, "step", t_end)
    ex = CosimExecution.from_step_size(step_size=int(round(DT * 1e9)))
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=str(QC), instance_name="car"))
    manip = CosimManipulator.create_override()
    obs = CosimObserver.create_last_value()
    assert ex.add_manipulator(manipulator=manip)
    assert ex.add_observer(observer=obs)
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    out_refs = [vr[n_] for n_ in OUTPUTS]
    rows = []
    # First step on the flat road (initialisation happens here), then the road steps to 1 cm
    # through the override: the FMU sees the step at t = DT, the core at t = 0.
    assert ex.step()
    rows.append(obs.last_real_values(idx, out_refs))
    assert manip.slave_real_values(idx, [vr["x"]], [0.01])
    for _ in range(n):
        assert ex.step()
        rows.append(obs.last_real_values(idx, out_refs))
    fmu = np.array([tuple(r) for r in rows], dtype=[(n_, float) for n_ in OUTPUTS])
    # rows[k] is at t = (k+1)·DT, the core's row k−? : FMU(t) = core(t − DT), after the jump.
    errs = max_rel(fmu[1:], core[1 : len(fmu)], OUTPUTS)
    print("libcosim", errs)
    assert max(errs.values()) < EXACT, errs


# --- call sequences of other importers, straight through fmpy's low-level FMU2Slave ---------

def _slave(path, name="seq"):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(path))
    d = extract(str(path))
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    return md, s, d


def test_compliance_checker_sequence_inputs_before_setup_no_stop_time_jitter():
    _need(QC)
    md, s, d = _slave(QC)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    try:
        s.instantiate()
        s.setReal([vr["x"], vr["c1"]], [0.0, 1000.0])      # inputs before fmi2SetupExperiment
        s.setupExperiment(startTime=0.0)                    # stopTimeDefined = false
        s.enterInitializationMode()
        s.exitInitializationMode()
        assert s.getReal([vr["c1"]]) == [1000.0]
        t = 0.0
        s.setReal([vr["x"]], [0.01])
        for k in range(300):
            jitter = 1e-15 if k % 3 == 0 else (-1e-15 if k % 3 == 1 else 0.0)
            s.doStep(currentCommunicationPoint=t + jitter, communicationStepSize=DT)
            t += DT
        z = s.getReal([vr["z"]])[0]
        assert 0.0 < z < 0.02
        s.terminate()
    finally:
        s.freeInstance()
        shutil.rmtree(d, ignore_errors=True)


def test_null_resource_location_and_component_environment():
    """libcosim's way: resourceLocation NULL, componentEnvironment NULL, a logger."""
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
        fmi2CallbackFreeMemoryTYPE, fmi2StepFinishedTYPE
    from fmpy import extract, read_model_description
    _need(QC)
    md = read_model_description(str(QC))
    d = extract(str(QC))
    try:
        lib = ctypes.CDLL(str(Path(d) / "binaries" / "linux64" / "ChangingStiffnessQuarterCar.so"))
        lib.fmi2Instantiate.restype = ctypes.c_void_p
        lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                        ctypes.POINTER(fmi2CallbackFunctions), ctypes.c_int, ctypes.c_int]
        for fn in ("fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
                   "fmi2DoStep", "fmi2GetReal", "fmi2FreeInstance", "fmi2SetReal"):
            getattr(lib, fn).argtypes = None
        messages = []

        @fmi2CallbackLoggerTYPE
        def logger(env, name, status, category, message):
            # ctypes cannot read the variadic argument: the FMU always logs through "%s".
            messages.append((env, status, category, message))

        cb = fmi2CallbackFunctions()
        cb.logger = logger
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(0)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(0)
        cb.stepFinished = fmi2StepFinishedTYPE(0)
        cb.componentEnvironment = None
        c = lib.fmi2Instantiate(b"car", 1, md.guid.encode(), None, ctypes.byref(cb), 0, 0)
        assert c
        c = ctypes.c_void_p(c)
        assert lib.fmi2SetupExperiment(c, 0, ctypes.c_double(0.0), ctypes.c_double(0.0), 0, ctypes.c_double(0.0)) == 0
        assert lib.fmi2EnterInitializationMode(c) == 0
        assert lib.fmi2ExitInitializationMode(c) == 0
        assert lib.fmi2DoStep(c, ctypes.c_double(0.0), ctypes.c_double(DT), 1) == 0
        # A refused call reaches the logger with the NULL environment.
        assert lib.fmi2DoStep(c, ctypes.c_double(0.5), ctypes.c_double(DT), 1) == 3
        assert messages and messages[-1][0] is None
        assert messages[-1][1:] == (3, b"logStatusError", b"%s")
        wrong = lib.fmi2Instantiate(b"car", 1, b"{nope}", None, ctypes.byref(cb), 0, 0)
        assert not wrong
        lib.fmi2FreeInstance(c)
    finally:
        shutil.rmtree(d, ignore_errors=True)


# ---------------------------------------------------------------------------------------------
# Model Exchange: fmpy integrates the FMU's continuous states with CVode (BDF, error-controlled).

@pytest.mark.parametrize("rtol,bound", [(None, 1.5e-5), (1e-10, 3.3e-7)])
def test_model_exchange_step_road_converges_to_the_core(tmp, rtol, bound):
    # A 1 cm road step at t = 0.1 s (an input discontinuity: fmpy handles it as an event);
    # the core's step road jumps at t = 0, so FMU(t) = core(t − 0.1). The FMU's states are the
    # core's shifted state: the jump is the exact c2 impulse on the wheel, and only CVode's
    # error remains. rtol None: fmpy takes the DefaultExperiment's tolerance, 1e-8 (fmpy's own
    # default is 1e-5: measured 2.0e-3). Measured max |err| / peak over the 12
    # outputs: 9.9e-6 at rtol 1e-8, 2.2e-7 at rtol 1e-10 (z1_dot; the error falls with the
    # tolerance, so it is CVode's).
    import fmpy
    _need(QC)
    t_end, shift = 1.0, 100
    core = core_run(tmp, "step", t_end)
    sig = np.array([(0.0, 0.0), (0.1, 0.0), (0.1, 0.01), (2.0, 0.01)],
                   dtype=[("time", float), ("x", float)])
    res = fmpy.simulate_fmu(str(QC), fmi_type="ModelExchange", stop_time=t_end + 0.1,
                            output_interval=DT, input=sig, output=OUTPUTS,
                            start_values={"c1": _start_value(QC, "c1")},
                            **({} if rtol is None else {"relative_tolerance": rtol}))
    rows = on_grid(res, len(core) + shift)
    # Row 100 is t = 0.1 before the jump; row 100 + j is the core's row j.
    fmu = rows[shift + 1:]
    errs = max_rel(fmu, core[1:len(fmu) + 1], OUTPUTS)
    print("ME step", rtol, errs)
    assert max(errs.values()) < bound, errs


# The README's 5-point damper table.
TABLE_V = [-1.5, -0.3, 0.0, 0.3, 1.5]
TABLE_F = [-1900.0, -700.0, 0.0, 300.0, 1100.0]


def table_and_stops(tmp, name, compression, rebound):
    """The README's table with stops at `compression` / `rebound` (stiffness 2e5): a parameter
    file for `suspension simulate --params` and the FMU's start values for the same."""
    params = tmp / name
    params.write_text(
        "[changing_stiffness.damper]\n"
        'law = "table"\n'
        f"velocity = {TABLE_V!r}\n"
        f"force = {TABLE_F!r}\n\n"
        "[changing_stiffness.stops]\n"
        f"compression = {compression!r}\nrebound = {rebound!r}\nstiffness = 2e5\n")
    start = {"damper_points": len(TABLE_V), "stops": 1, "stop_compression": compression,
             "stop_rebound": rebound, "stop_stiffness": 2e5}
    for i, (v, f) in enumerate(zip(TABLE_V, TABLE_F)):
        start[f"damper_velocity_{i + 1}"] = v
        start[f"damper_force_{i + 1}"] = f
    return params, start


# A table and stops in Model Exchange (no event indicators: the right-hand side is continuous
# with kinks). Measured max |err| / peak over the 12 outputs at rtol 1e-10: 1.8e-7 (travel;
# the linear car's at the same tolerance: 2.2e-7, so the kinks cost CVode nothing visible);
# the bound is 1.5× that.
ME_NONLINEAR_BOUND = 2.7e-7


def test_model_exchange_damper_table_and_stops(tmp):
    # The README's table with stops 5 mm off (so that the 1 cm road step engages them) through
    # `suspension simulate --params ... --road step` (the core's stiff solver, rtol 1e-9), and
    # fmpy's CVode on the FMU's Model Exchange at rtol 1e-10 with the step at t = 0.1 s:
    # FMU(t) = core(t − 0.1) as in the linear test above.
    import fmpy
    _need(QC)
    _need(BIN)
    params, start = table_and_stops(tmp, "nonlinear-me.toml", 0.005, 0.005)
    t_end, shift = 0.5, 100
    out = tmp / "core-nl-me.csv"
    subprocess.run([str(BIN), "simulate", "--model", "cs", "--params", str(params), "--road",
                    "step", "--t-end", repr(t_end), "--dt", repr(DT), "--out", str(out)],
                   check=True, capture_output=True)
    core = np.genfromtxt(out, delimiter=",", names=True)
    sig = np.array([(0.0, 0.0), (0.1, 0.0), (0.1, 0.01), (2.0, 0.01)],
                   dtype=[("time", float), ("x", float)])
    res = fmpy.simulate_fmu(str(QC), fmi_type="ModelExchange", stop_time=t_end + 0.1,
                            output_interval=DT, input=sig, output=OUTPUTS,
                            start_values=start, relative_tolerance=1e-10)
    rows = on_grid(res, len(core) + shift)
    fmu = rows[shift + 1:]
    errs = max_rel(fmu, core[1:len(fmu) + 1], OUTPUTS)
    print("ME table + stops", errs)
    assert np.max(np.abs(core["travel"])) > 0.005, "a stop engages"
    assert max(errs.values()) < ME_NONLINEAR_BOUND, errs


def test_model_exchange_shock_matches_the_core_element(tmp):
    # fmpy 0.3.32 applies Model-Exchange inputs only at communication points and restarts
    # CVode only at input events (repeated times in the table): inputs that change at every
    # sample are integrated past each change with the old value (measured 7.6e-4 on a 3 Hz
    # sine, CS and the core agreeing exactly). So the mounts here step at three events and are
    # held in between; the reference is the element on held mounts. Compared: m3's states z1,
    # z1_dot. Measured max |err| / peak at rtol 1e-9: 4.7e-8 (z1_dot).
    import fmpy
    _need(SHOCK)
    _need(SHOCK_REF)
    t_end = 0.5
    t = np.arange(int(round(t_end / DT)) + 1) * DT
    steps = {"x_chassis": (0.1, 0.01), "v_chassis": (0.0, 0.0), "x_wheel": (0.3, 0.002),
             "v_wheel": (0.2, 0.05)}
    cols = {c: np.where(t >= at - 1e-12, v, 0.0) for c, (at, v) in steps.items()}
    motion = tmp / "mounts-me.csv"
    with open(motion, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["time"] + list(cols))
        for i, ti in enumerate(t):
            wr.writerow([repr(float(ti))] + [repr(float(cols[c][i])) for c in cols])
    ref_path = tmp / "shock-ref-me.csv"
    subprocess.run([str(SHOCK_REF), str(motion), str(ref_path), "--preload", "500", "--hold"],
                   check=True, capture_output=True)
    ref = np.genfromtxt(ref_path, delimiter=",", names=True)
    # The fmpy table: each step as a repeated time (an input event).
    rows = [(0.0, 0.0, 0.0, 0.0, 0.0)]
    for at in sorted({at for at, v in steps.values() if v != 0.0}):
        before = tuple(cols[c][int(round(at / DT)) - 1] for c in cols)
        after = tuple(cols[c][int(round(at / DT))] for c in cols)
        rows += [(at,) + before, (at,) + after]
    rows.append((t_end + 1.0,) + tuple(cols[c][-1] for c in cols))
    table = np.array(rows, dtype=[("time", float)] + [(c, float) for c in cols])
    names = ["z1", "z1_dot"]
    res = fmpy.simulate_fmu(str(SHOCK), fmi_type="ModelExchange", stop_time=t_end,
                            output_interval=DT, input=table, output=names,
                            relative_tolerance=1e-9,
                            start_values={"preload": 500.0, "c1": _start_value(SHOCK, "c1")})
    fmu = on_grid(res, len(ref))
    errs = max_rel(fmu, ref, names)
    print("ME shock", errs)
    assert max(errs.values()) < 7e-8, errs


def test_the_fmu_readme_snippets_run_without_warnings():
    # Every ```python block of fmu/README.md that uses fmpy (not the libcosim one: that needs
    # its own logging setup) runs as written, from the repository root, and prints no warning
    # (fmpy warns about an input without a column, e.g. `missing input for variable "c1"`).
    import re
    text = (ROOT / "fmu" / "README.md").read_text()
    blocks = [b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "fmpy" in b]
    assert len(blocks) >= 2
    for b in blocks:
        _need(QC)
        out = subprocess.run([sys.executable, "-c", b], cwd=ROOT, capture_output=True, text=True,
                             env={**os.environ, "PYTHONWARNINGS": "default"})
        assert out.returncode == 0, out.stderr
        assert "warning" not in (out.stdout + out.stderr).lower(), out.stdout + out.stderr


@pytest.mark.parametrize("fmu,table,name", [
    ("ChangingStiffnessQuarterCar", "quarter_car_road_step.csv", "z"),
    ("ChangingStiffnessShock", "shock_chassis_step.csv", "z1"),
    ("PassiveQuarterCar", "passive_road_step.csv", "z"),
])
def test_the_first_run_on_the_shipped_inputs_shows_motion_without_warnings(tmp, fmu, table, name):
    # What fmu/README.md tells a new user to type: `fmpy simulate` on the shipped input table.
    # Without it the FMU rests (it starts in equilibrium over its inputs); with it, a 1 cm step
    # at t = 0.1 s moves the body (it overshoots and settles on the new road height) or m3 (it
    # follows the chassis mount through k2), and every input has a column, so fmpy warns about
    # nothing.
    path = FMU_DIR / f"{fmu}.fmu"
    _need(path)
    out = tmp / f"first-{fmu}.csv"
    cli = Path(sys.executable).parent / "fmpy"
    run = subprocess.run([str(cli), "simulate", str(path), "--input-file",
                          str(ROOT / "fmu" / "examples" / table), "--output-file", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "warning" not in (run.stdout + run.stderr).lower(), run.stdout + run.stderr
    data = np.genfromtxt(out, delimiter=",", names=True)
    v = data[name]
    assert np.all(v[data["time"] < 0.1 - 1e-9] == 0.0), "at rest before the step"
    assert abs(v[-1] - 0.01) < 1e-4, v[-1]  # settled on the 1 cm step (measured 0.010021)
    assert np.max(v) > 0.0099, np.max(v)  # reached it (the body overshoots: 12.5 mm)


# --- parameters openings and tire_contact ----------------------------------------------------

def test_openings_runs_table_2_and_ignores_the_input_c1(tmp):
    # openings = 8 with the input c1 left at its start value (2 openings): the run must be the
    # core's at 8 openings (`--openings 8`), exactly (input derivatives, a step road).
    t_end = 0.5
    _need(BIN)
    out = tmp / "core-openings8.csv"
    subprocess.run([str(BIN), "simulate", "--model", "cs", "--road", "step", "--openings", "8",
                    "--t-end", repr(t_end), "--dt", repr(DT), "--out", str(out)],
                   check=True, capture_output=True)
    core = np.genfromtxt(out, delimiter=",", names=True)
    sig = np.array([(0.0, 0.0), (0.0, 0.01), (2.0, 0.01)], dtype=[("time", float), ("x", float)])
    fmu = on_grid(simulate_qc(sig, t_end, True, start_values={"openings": 8}), len(core))
    errs = max_rel(fmu[2:], core[1:-1], OUTPUTS)
    print("openings 8", errs)  # measured: 1.9e-13 at most (z_dot)
    assert max(errs.values()) < EXACT, errs
    # The start value's c1 (2 openings) would be far off: the comparison means something.
    two = on_grid(simulate_qc(sig, t_end, True), len(core))
    assert max(max_rel(two[2:], core[1:-1], ["z"]).values()) > 1e-2


def test_slack_tyre_lifts_off_as_the_core_does(tmp):
    # A 6 cm bump over 20 ms (a raised cosine sampled every 2 ms, piecewise linear between
    # samples) lifts the wheel off. The core (`--tire slack`, the CSV road) and the FMU
    # (tire_contact = 1, input derivatives: the same piecewise-linear road) must agree to
    # EXACT; tire_force is compared where both runs' road slope is the same (inside a segment:
    # at a sample the FMU's ẋ is the segment just taken, the core's the one starting).
    t_end = 0.6
    times = np.round(np.arange(0.0, t_end + 0.1, 0.002), 12)
    tau = (times - 0.1) / 0.02
    xs = np.where((tau > 0) & (tau < 1), 0.03 * (1 - np.cos(2 * np.pi * tau)), 0.0)
    road = tmp / "bump.csv"
    with open(road, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time", "x"])
        for a, b in zip(times, xs):
            w.writerow([repr(float(a)), repr(float(b))])
    _need(BIN)
    out = tmp / "core-slack.csv"
    subprocess.run([str(BIN), "simulate", "--model", "cs", "--road", f"csv:{road}", "--tire",
                    "slack", "--t-end", repr(t_end), "--dt", repr(DT), "--out", str(out)],
                   check=True, capture_output=True)
    core = np.genfromtxt(out, delimiter=",", names=True)
    n = len(core)
    sig = kinked_signal(times, {"x": xs})
    fmu = on_grid(simulate_qc(sig, t_end, True, start_values={"tire_contact": 1}), n)
    names = [o for o in OUTPUTS if o != "tire_force"]
    errs = max_rel(fmu, core, names)
    k = np.rint(core["time"] / 0.002)
    inside = ~np.isclose(core["time"], k * 0.002, rtol=0, atol=1e-12)
    a, b = fmu["tire_force"][inside], core["tire_force"][inside]
    errs["tire_force"] = float(np.max(np.abs(a - b)) / np.max(np.abs(core["tire_force"])))
    # The static load W = (m1 + m2 + m3)·g: the slack tyre never pulls beyond it, and the wheel
    # flies (tire_force = W exactly) for a while.
    m = sum(_start_value(QC, p) for p in ("m1", "m2", "m3"))
    w_static = m * 9.80665
    flying = int(np.sum(np.isclose(fmu["tire_force"], w_static, rtol=1e-12)))
    # measured: 5.4e-14 at most, 306 of 601 samples airborne
    print("slack", errs, "airborne samples", flying)
    assert flying > 10
    assert np.all(fmu["tire_force"] <= w_static * (1 + 1e-12))
    assert max(errs.values()) < EXACT, errs
    # The bonded FMU on the same road pulls: the slack run is not the bonded one.
    bonded = on_grid(simulate_qc(sig, t_end, True), n)
    assert np.max(bonded["tire_force"]) > 1.2 * w_static


# --- the passive comparison car --------------------------------------------------------------

PASSIVE_ME_BOUND = 2e-6
PASSIVE_OUTPUTS = ["z", "z_dot", "z_ddot", "y", "y_dot", "travel", "damper_force",
                   "spring1_force", "tire_force"]


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_passive_fmu_matches_core(tmp, fmi_type):
    # The CLI's passive car (`--model passive`, its road steps at t = 0) against the FMU on a
    # 1 cm road step at t = 0.1 s, so FMU(t) = core(t − 0.1), in both interfaces.
    # Co-Simulation steps the core's solver: EXACT. Model Exchange runs fmpy's CVode at the
    # description's tolerance 1e-8. Measured max |err| / peak: 1.6e-13 (CS), 1.3e-6 (ME,
    # damper_force); the ME bound is 1.5× that.
    import fmpy
    _need(PASSIVE)
    t_end, shift = 1.0, 100
    _need(BIN)
    out = tmp / "core-passive.csv"
    subprocess.run([str(BIN), "simulate", "--model", "passive", "--road", "step", "--t-end",
                    repr(t_end), "--dt", repr(DT), "--out", str(out)],
                   check=True, capture_output=True)
    core = np.genfromtxt(out, delimiter=",", names=True)
    sig = np.array([(0.0, 0.0), (0.1, 0.0), (0.1, 0.01), (2.0, 0.01)],
                   dtype=[("time", float), ("x", float)])
    res = fmpy.simulate_fmu(str(PASSIVE), fmi_type=fmi_type, stop_time=t_end + 0.1,
                            output_interval=DT, input=sig, output=PASSIVE_OUTPUTS)
    rows = on_grid(res, len(core) + shift)
    # Row 100 is t = 0.1 before the jump; row 100 + j is the core's row j.
    fmu = rows[shift + 1:]
    errs = max_rel(fmu, core[1:len(fmu) + 1], PASSIVE_OUTPUTS)
    print("passive", fmi_type, errs)
    assert max(errs.values()) < (EXACT if fmi_type == "CoSimulation" else PASSIVE_ME_BOUND), errs


# --- damper table and travel stops ------------------------------------------------------------

# The FMU restarts the stiff solver at every 1 ms communication step, the core at every 2 ms
# road sample (stopping on the 1 ms output times): two paths of one error-controlled solver
# (rtol 1e-9). Measured 5.3e-8 of peak (damper_force); bound 1.5× that.
NONLINEAR_BOUND = 8e-8

def test_damper_table_and_stops_match_the_cli_parameter_file(tmp):
    # The README's parameter file (a 5-point table, stops at 3 cm / 4 cm) through
    # `suspension simulate --params` on a CSV road (a 6 cm raised-cosine bump sampled every
    # 2 ms), and the FMU with the same table and stops as parameters, input derivatives on (the
    # same piecewise-linear road). Both run the core's stiff solver (rtol 1e-9); tire_force is
    # compared inside segments (at a sample the FMU's ẋ is the segment just taken).
    params, start = table_and_stops(tmp, "nonlinear.toml", 0.03, 0.04)
    t_end = 0.6
    times = np.round(np.arange(0.0, t_end + 0.1, 0.002), 12)
    tau = (times - 0.1) / 0.04
    xs = np.where((tau > 0) & (tau < 1), 0.03 * (1 - np.cos(2 * np.pi * tau)), 0.0)
    road = tmp / "bump-nl.csv"
    with open(road, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time", "x"])
        for a, b in zip(times, xs):
            w.writerow([repr(float(a)), repr(float(b))])
    _need(BIN)
    out = tmp / "core-nl.csv"
    subprocess.run([str(BIN), "simulate", "--model", "cs", "--params", str(params), "--road",
                    f"csv:{road}", "--t-end", repr(t_end), "--dt", repr(DT), "--out", str(out)],
                   check=True, capture_output=True)
    core = np.genfromtxt(out, delimiter=",", names=True)
    sig = kinked_signal(times, {"x": xs})
    fmu = on_grid(simulate_qc(sig, t_end, True, start_values=start), len(core))
    names = [o for o in OUTPUTS if o != "tire_force"]
    errs = max_rel(fmu, core, names)
    k = np.rint(core["time"] / 0.002)
    inside = ~np.isclose(core["time"], k * 0.002, rtol=0, atol=1e-12)
    a, b = fmu["tire_force"][inside], core["tire_force"][inside]
    errs["tire_force"] = float(np.max(np.abs(a - b)) / np.max(np.abs(core["tire_force"])))
    print("table + stops", errs)
    assert np.max(np.abs(core["travel"])) > 0.03, "a stop engages"
    assert max(errs.values()) < NONLINEAR_BOUND, errs
