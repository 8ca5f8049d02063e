"""The FMI 3.0 archives (target/fmu/fmi3/) under fmpy, in both interfaces, against the core.

Needs `cargo build --release --workspace` and
`cargo run --release -p suspension-fmu --bin package-fmu` first (FMU_DIR, SUSPENSION_BIN as
for test_fmus.py, whose comparison helpers are reused). fmpy 0.3.32 supports FMI 3.0
Co-Simulation and Model Exchange (fmpy.fmi3, validation against the FMI 3.0 schema). FMI 3.0
has no input derivatives: Co-Simulation inputs are held over each step, so a road step and
held shock mounts are exact, and a sine road is within the hold's own error.
"""

import csv
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from test_fmus import (BIN, DT, EXACT, FMU_DIR, OUTPUTS, SHOCK_REF, _check_held, _need,
                       _start_value, core_run, max_rel, on_grid)

FMI3_DIR = FMU_DIR / "fmi3"
QC3 = FMI3_DIR / "ChangingStiffnessQuarterCar.fmu"
SHOCK3 = FMI3_DIR / "ChangingStiffnessShock.fmu"
SHOCK_NAMES = ["f_chassis", "f_wheel", "z1", "z1_dot", "damper_force", "travel"]


@pytest.fixture(scope="module")
def tmp():
    d = Path(tempfile.mkdtemp(prefix="fmu3-xcheck-"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.mark.parametrize("path", [QC3, SHOCK3], ids=lambda p: p.stem)
def test_fmpy_reads_an_fmi3_archive_with_both_interfaces_and_validates_it(path):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu
    _need(path)
    md = read_model_description(str(path))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation.modelIdentifier == path.stem
    assert md.modelExchange.modelIdentifier == path.stem
    # fmpy 0.3.32 reads FMI 2.0's attribute name (providesDirectionalDerivative) for FMI 3.0
    # too, where the schema's is providesDirectionalDerivatives: it reports False whatever the
    # FMU declares. The archive's text says true (and validates against the FMI 3.0 schema).
    import zipfile
    xml = zipfile.ZipFile(path).read("modelDescription.xml").decode()
    assert xml.count('providesDirectionalDerivatives="true"') == 2
    assert md.coSimulation.providesAdjointDerivatives
    assert not md.coSimulation.hasEventMode
    assert validate_fmu(str(path)) == [], path


# The quarter car's damper table: two FMI 3.0 arrays of 16 values in place of FMI 2.0's
# scalars damper_velocity_1..16 and damper_force_1..16 (the array has its first scalar's value
# reference; `damper_force` is the output's name).
ARRAYS = {"damper_table_velocity": "damper_velocity_", "damper_table_force": "damper_force_"}


def test_fmi3_and_fmi2_descriptions_declare_the_same_variables():
    from fmpy import read_model_description
    for path in (QC3, SHOCK3):
        _need(path)
        md3 = read_model_description(str(path))
        md2 = read_model_description(str(FMU_DIR / path.name))
        v2 = [(v.name, v.valueReference, v.causality, v.min, v.max, v.start)
              for v in md2.modelVariables]
        v3 = []
        for v in md3.modelVariables:
            if v.causality == "independent":
                continue
            if v.name not in ARRAYS:
                v3.append((v.name, v.valueReference, v.causality, v.min, v.max, v.start))
                continue
            # An array: its elements, as the FMI 2.0 scalars they are.
            assert v.shape == (16,)
            starts = v.start.split()
            assert len(starts) == 16
            v3 += [(f"{ARRAYS[v.name]}{i + 1}", v.valueReference + i, v.causality, v.min, v.max,
                    s) for i, s in enumerate(starts)]
        assert v3 == v2
        assert md3.instantiationToken != md2.guid


def simulate3(path, fmi_type, t_end, signal, output, **kw):
    import fmpy
    _need(path)
    return fmpy.simulate_fmu(str(path), fmi_type=fmi_type, stop_time=t_end, output_interval=DT,
                             input=signal, output=output, **kw)


def test_co_simulation_step_road_matches_core(tmp):
    # As test_fmus.test_step_road_matches_core: fmpy applies the t = 0 step from its first
    # communication point on, so FMU(t) = core(t − DT); a held road is exact for a step.
    t_end = 1.0
    core = core_run(tmp, "step", t_end)
    sig = np.array([(0.0, 0.0), (0.0, 0.01), (2.0, 0.01)], dtype=[("time", float), ("x", float)])
    fmu = on_grid(simulate3(QC3, "CoSimulation", t_end, sig, OUTPUTS), len(core))
    errs = max_rel(fmu[2:], core[1:-1], OUTPUTS)
    print("FMI 3.0 CS step", errs)
    assert max(errs.values()) < EXACT, errs


def test_co_simulation_sine_road_is_within_the_holds_error(tmp):
    f, amp, t_end = 2.0, 0.01, 1.0
    core = core_run(tmp, f"sine:{f}", t_end)
    n = len(core)
    t = np.arange(n + 1) * DT
    sig = np.array(list(zip(t, amp * np.sin(2 * np.pi * f * t))),
                   dtype=[("time", float), ("x", float)])
    fmu = on_grid(simulate3(QC3, "CoSimulation", t_end, sig, OUTPUTS), n)
    xdot_core = amp * 2 * np.pi * f * np.cos(2 * np.pi * f * core["time"])
    _check_held(fmu, core, xdot_core, "FMI 3.0 CS sine, held")


@pytest.mark.parametrize("rtol,bound", [(None, 1.5e-5), (1e-10, 3.3e-7)])
def test_model_exchange_step_road_converges_to_the_core(tmp, rtol, bound):
    # As the FMI 2.0 test: a 1 cm step at t = 0.1 s, FMU(t) = core(t − 0.1), CVode's error
    # only (rtol None: the DefaultExperiment's 1e-8). Measured max |err| / peak: 9.9e-6 at
    # 1e-8 and 2.2e-7 at 1e-10 (z1_dot), as under FMI 2.0 (the same model layer).
    t_end, shift = 1.0, 100
    core = core_run(tmp, "step", t_end)
    sig = np.array([(0.0, 0.0), (0.1, 0.0), (0.1, 0.01), (2.0, 0.01)],
                   dtype=[("time", float), ("x", float)])
    kw = {} if rtol is None else {"relative_tolerance": rtol}
    res = simulate3(QC3, "ModelExchange", t_end + 0.1, sig, OUTPUTS,
                    start_values={"c1": _start_value(QC3, "c1")}, **kw)
    rows = on_grid(res, len(core) + shift)
    fmu = rows[shift + 1:]
    errs = max_rel(fmu, core[1:len(fmu) + 1], OUTPUTS)
    print("FMI 3.0 ME step", rtol, errs)
    assert max(errs.values()) < bound, errs


# The FMU restarts the stiff solver at every 1 ms communication step, the core at the road's
# breakpoints (stopping on the 1 ms output times): two paths of one error-controlled solver
# (rtol 1e-9). Measured 5.1e-8 of peak (z1_dot); bound 1.5× that.
TABLE3_BOUND = 8e-8


def test_a_damper_table_as_fmi3_arrays_matches_the_cli_parameter_file(tmp):
    # The README's 5-point table and stops through `suspension simulate --params` on a 4 cm
    # road step, and the FMI 3.0 archive with the table as its two arrays (16 values each, the
    # first damper_points used; fmpy checks each array's length) and the stops as start values.
    # A held road is exact for a step: FMU(t) = core(t − DT), as for the linear step above.
    vel, force = [-1.5, -0.3, 0.0, 0.3, 1.5], [-1900.0, -700.0, 0.0, 300.0, 1100.0]
    params = tmp / "table3.toml"
    params.write_text(
        "[changing_stiffness.damper]\n"
        'law = "table"\n'
        f"velocity = {vel}\nforce = {force}\n\n"
        "[changing_stiffness.stops]\n"
        "compression = 0.03\nrebound = 0.04\nstiffness = 2e5\n")
    t_end = 0.6
    _need(BIN)
    out = tmp / "core-table3.csv"
    subprocess.run([str(BIN), "simulate", "--model", "cs", "--params", str(params), "--road",
                    "step:0.04", "--t-end", repr(t_end), "--dt", repr(DT), "--out", str(out)],
                   check=True, capture_output=True)
    core = np.genfromtxt(out, delimiter=",", names=True)
    # The 11 points the table does not use keep their start values (still increasing).
    from fmpy import read_model_description
    md = read_model_description(str(QC3))
    starts = {v.name: [float(x) for x in v.start.split()] for v in md.modelVariables
              if v.name in ARRAYS}
    start = {"damper_points": 5, "stops": 1, "stop_compression": 0.03, "stop_rebound": 0.04,
             "stop_stiffness": 2e5,
             "damper_table_velocity": vel + starts["damper_table_velocity"][5:],
             "damper_table_force": force + starts["damper_table_force"][5:]}
    sig = np.array([(0.0, 0.0), (0.0, 0.04), (2.0, 0.04)], dtype=[("time", float), ("x", float)])
    fmu = on_grid(simulate3(QC3, "CoSimulation", t_end, sig, OUTPUTS, start_values=start),
                  len(core))
    errs = max_rel(fmu[2:], core[1:-1], OUTPUTS)
    print("FMI 3.0 table + stops", errs)
    assert np.max(np.abs(core["travel"])) > 0.03, "a stop engages"
    assert max(errs.values()) < TABLE3_BOUND, errs
    # The table is in use: the linear damper's run differs.
    lin = on_grid(simulate3(QC3, "CoSimulation", t_end, sig, ["damper_force"]), len(core))
    assert np.max(np.abs(lin["damper_force"][2:] - core["damper_force"][1:-1])) > 10.0
    # A wrong array length is refused by fmpy before the FMU is called; the FMU refuses a
    # wrong nValues itself (fmu/tests/fmi3.rs).
    with pytest.raises(Exception, match="16 elements"):
        simulate3(QC3, "CoSimulation", 0.01, sig, ["z"],
                  start_values={"damper_points": 5, "damper_table_velocity": vel})


def _mounts(tmp, name, cols, t):
    motion = tmp / f"{name}.csv"
    with open(motion, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["time"] + list(cols))
        for i, ti in enumerate(t):
            wr.writerow([repr(float(ti))] + [repr(float(cols[c][i])) for c in cols])
    return motion


def _reference(tmp, motion, name):
    _need(SHOCK_REF)
    ref_path = tmp / f"{name}-ref.csv"
    subprocess.run([str(SHOCK_REF), str(motion), str(ref_path), "--preload", "500", "--hold"],
                   check=True, capture_output=True)
    return np.genfromtxt(ref_path, delimiter=",", names=True)


def test_co_simulation_shock_matches_the_core_element_on_held_mounts(tmp):
    # The mounts' samples are the FMU's inputs at each communication point and the
    # reference's held samples: exact.
    t_end = 0.5
    t = np.arange(int(round(t_end / DT)) + 1) * DT
    w = 2 * np.pi * 3.0
    cols = {
        "x_chassis": 0.01 * np.sin(w * t),
        "v_chassis": 0.01 * w * np.cos(w * t),
        "x_wheel": 0.02 * np.sin(2.3 * w * t) + 0.005,
        "v_wheel": 0.02 * 2.3 * w * np.cos(2.3 * w * t),
    }
    ref = _reference(tmp, _mounts(tmp, "mounts3", cols, t), "cs3")
    # Each sample held until the next: every row repeated at the next sample's time.
    rows = []
    for i, ti in enumerate(t):
        vals = tuple(cols[c][i] for c in cols)
        if i > 0:
            rows.append((ti,) + tuple(cols[c][i - 1] for c in cols))
        rows.append((ti,) + vals)
    sig = np.array(rows, dtype=[("time", float)] + [(c, float) for c in cols])
    res = simulate3(SHOCK3, "CoSimulation", t_end, sig, SHOCK_NAMES,
                    start_values={"preload": 500.0})
    fmu = on_grid(res, len(ref))
    errs = max_rel(fmu, ref, SHOCK_NAMES)
    print("FMI 3.0 CS shock", errs)
    assert max(errs.values()) < EXACT, errs


def test_model_exchange_shock_matches_the_core_element(tmp):
    # As the FMI 2.0 test: mounts that step at input events, held in between; m3's states
    # compared at rtol 1e-9 (measured under FMI 2.0: 4.7e-8, z1_dot).
    t_end = 0.5
    t = np.arange(int(round(t_end / DT)) + 1) * DT
    steps = {"x_chassis": (0.1, 0.01), "v_chassis": (0.0, 0.0), "x_wheel": (0.3, 0.002),
             "v_wheel": (0.2, 0.05)}
    cols = {c: np.where(t >= at - 1e-12, v, 0.0) for c, (at, v) in steps.items()}
    ref = _reference(tmp, _mounts(tmp, "mounts3-me", cols, t), "me3")
    rows = [(0.0, 0.0, 0.0, 0.0, 0.0)]
    for at in sorted({at for at, v in steps.values() if v != 0.0}):
        before = tuple(cols[c][int(round(at / DT)) - 1] for c in cols)
        after = tuple(cols[c][int(round(at / DT))] for c in cols)
        rows += [(at,) + before, (at,) + after]
    rows.append((t_end + 1.0,) + tuple(cols[c][-1] for c in cols))
    table = np.array(rows, dtype=[("time", float)] + [(c, float) for c in cols])
    names = ["z1", "z1_dot"]
    res = simulate3(SHOCK3, "ModelExchange", t_end, table, names, relative_tolerance=1e-9,
                    start_values={"preload": 500.0, "c1": _start_value(SHOCK3, "c1")})
    fmu = on_grid(res, len(ref))
    errs = max_rel(fmu, ref, names)
    print("FMI 3.0 ME shock", errs)
    assert max(errs.values()) < 7e-8, errs


def test_fmi3_slave_directional_derivative_and_state_through_fmpy():
    # fmpy's own FMI 3.0 wrapper (FMU3Slave): the directional derivatives of three outputs
    # with respect to the road x (a road jump moves the wheel velocity by c2/m2 at once),
    # checked against a central difference through fmi3SetFloat64 and the FMU state
    # functions (the model is linear).
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Slave
    _need(QC3)
    md = read_model_description(str(QC3))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(str(QC3))
    s = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="fmi3")
    try:
        s.instantiate()
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        s.setFloat64([vr["x"]], [0.01])
        for k in range(50):
            s.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
        out = [vr["tire_force"], vr["damper_force"], vr["y_dot"]]
        jd = s.getDirectionalDerivative(out, [vr["x"]], [1.0])
        state = s.getFMUState()
        h = 1e-6
        s.setFloat64([vr["x"]], [0.01 + h])
        plus = s.getFloat64(out)
        s.setFMUState(state)
        s.setFloat64([vr["x"]], [0.01 - h])
        minus = s.getFloat64(out)
        s.setFMUState(state)
        fd = [(a - b) / (2 * h) for a, b in zip(plus, minus)]
        scale = max(abs(v) for v in jd)
        err = max(abs(a - b) for a, b in zip(jd, fd)) / scale
        print("FMI 3.0 directional derivative vs central difference", jd, fd, err)
        assert err < 1e-8, (jd, fd)
        s.freeFMUState(state)
        s.terminate()
    finally:
        s.freeInstance()
        shutil.rmtree(d, ignore_errors=True)


@pytest.mark.parametrize("fmu,table,name", [
    ("ChangingStiffnessQuarterCar", "quarter_car_road_step.csv", "z"),
    ("ChangingStiffnessShock", "shock_chassis_step.csv", "z1"),
])
def test_the_first_run_of_an_fmi3_archive_shows_motion_without_warnings(tmp, fmu, table, name):
    # test_fmus.py's first run, on the FMI 3.0 archive: `fmpy simulate` (Co-Simulation) on the
    # shipped input table moves the body (settling on the 1 cm step) or m3, with no warning.
    import sys
    path = FMI3_DIR / f"{fmu}.fmu"
    _need(path)
    out = tmp / f"first3-{fmu}.csv"
    cli = Path(sys.executable).parent / "fmpy"
    root = Path(__file__).resolve().parents[2]
    run = subprocess.run([str(cli), "simulate", str(path), "--input-file",
                          str(root / "fmu" / "examples" / table), "--output-file", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "warning" not in (run.stdout + run.stderr).lower(), run.stdout + run.stderr
    data = np.genfromtxt(out, delimiter=",", names=True)
    v = data[name]
    assert np.all(v[data["time"] < 0.1 - 1e-9] == 0.0), "at rest before the step"
    assert abs(v[-1] - 0.01) < 1e-4, v[-1]  # settled on the 1 cm step (measured 0.010021)
    assert np.max(v) > 0.0099, np.max(v)
