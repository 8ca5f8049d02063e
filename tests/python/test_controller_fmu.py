"""The controller FMU (SemiActiveController) closing the loop with the quarter-car FMU in libcosim.

libcosim's fixed-step loop steps every FMU, then passes outputs to the connected inputs: the car
holds over each step the c1 the controller computed one step earlier, from the car's outputs one
step earlier still (a one-step coupling delay; see fmu/README.md, "Controller FMU").

Compared with
- the core with the same delay: `suspension simulate --c1-schedule` fed the c1 the controller gave
  step by step (the car's motion under that schedule, computed by the core alone): 1e-13 of each
  output's peak (measured 5.5e-14 at 1 ms, 5.9e-14 at 0.5 ms: the same solver, the schedule's
  times k·h against the core's own grid);
- the core's own, undelayed closed loop `suspension simulate --controller skyhook ...`: the
  body-velocity error under the one-step-delay bound B(h) = (h/m1)·Σ|c_k − c_{k−1}|·|v_k| (derived
  in fmu/tests/controller.rs) at h = 1 ms and 0.5 ms, shrinking with h.

Needs the release build, `package-fmu` and the CLI (see tests/python/test_fmus.py).
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SUSPENSION_BIN", ROOT / "target" / "release" / "suspension"))
FMU_DIR = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
QC = FMU_DIR / "ChangingStiffnessQuarterCar.fmu"
CTRL = FMU_DIR / "SemiActiveController.fmu"
OUTPUTS = ["z", "z_dot", "z_ddot", "y", "y_dot", "z1", "z1_dot", "travel",
           "damper_force", "spring1_force", "spring2_force", "tire_force"]
SENSORS = ["z_dot", "z_ddot", "y_dot", "z1_dot"]
M1 = 200.0  # Table 1's sprung mass [kg]
T_END = 0.6
C_SKY, RATE = 2500.0, 2e5  # skyhook's sky damping [N·s/m], rate limit [N·s/m per s]


def _need(*paths):
    for p in paths:
        if not p.exists():
            pytest.fail(f"{p} missing: build and package first (see module docstring)")


def cosim(dt):
    """The closed loop in libcosim on a 1 cm road step at t = dt (the first step initialises on a
    flat road): the car's outputs after each step from the step on and the controller's c1 that
    the car holds over each of those steps."""
    from libcosimpy import CosimConstants
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=int(round(dt * 1e9)))
    car = ex.add_local_slave(CosimLocalSlave(fmu_path=str(QC), instance_name="car"))
    ctrl = ex.add_local_slave(CosimLocalSlave(fmu_path=str(CTRL), instance_name="ctrl"))
    road, obs = CosimManipulator.create_override(), CosimObserver.create_last_value()
    assert ex.add_manipulator(manipulator=road)
    assert ex.add_observer(observer=obs)
    vc = {v.name.decode(): v.reference for v in ex.slave_variables(car)}
    vk = {v.name.decode(): v.reference for v in ex.slave_variables(ctrl)}
    assert ex.integer_initial_value(ctrl, vk["law"], 1)  # skyhook
    assert ex.real_initial_value(ctrl, vk["c_sky"], C_SKY)
    assert ex.real_initial_value(ctrl, vk["rate_limit"], RATE)
    for name in SENSORS:
        assert ex.connect_real_variables(car, vc[name], ctrl, vk[name]) == CosimConstants.success
    assert ex.connect_real_variables(ctrl, vk["c1"], car, vc["c1"]) == CosimConstants.success
    refs = [vc[n] for n in OUTPUTS]
    assert ex.step()
    road.slave_real_values(car, [vc["x"]], [0.01])
    rows, held = [obs.last_real_values(car, refs)], []
    for _ in range(int(round(T_END / dt))):
        held.append(obs.last_real_values(ctrl, [vk["c1"]])[0])  # what the car holds next
        assert ex.step()
        rows.append(obs.last_real_values(car, refs))
    return np.array(rows), np.array(held)


def core(tmp_path, dt, *args):
    """`suspension simulate` on the step road: a structured array (time, 12 outputs[, c1])."""
    _need(BIN)
    out = tmp_path / f"core-{abs(hash((dt,) + args))}.csv"
    subprocess.run([str(BIN), "simulate", "--model", "cs", "--road", "step", "--t-end",
                    repr(T_END), "--dt", repr(dt), "--out", str(out), *args],
                   check=True, capture_output=True)
    return np.genfromtxt(out, delimiter=",", names=True)


def test_controller_fmu_validates():
    from fmpy.validation import validate_fmu
    _need(CTRL)
    assert validate_fmu(str(CTRL)) == []


def test_fmutool_check_if_installed():
    tool = Path(sys.executable).parent / "fmutool"
    if not tool.exists():
        pytest.skip("fmutool (fmu-manipulation-toolbox) is not installed in this venv")
    _need(CTRL)
    out = subprocess.run([str(tool), "-input", str(CTRL), "-check"], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "error" not in (out.stdout + out.stderr).lower(), out.stdout + out.stderr


@pytest.mark.parametrize("dt", [1e-3, 5e-4])
def test_libcosim_loop_is_the_core_with_a_one_step_delay(tmp_path, dt):
    _need(QC, CTRL)
    rows, held = cosim(dt)
    # Car step j + 1 of libcosim is core step j (the road steps one step later there).
    schedule = ",".join(f"{float(k * dt)!r}:{float(c)!r}" for k, c in enumerate(held))
    ref = core(tmp_path, dt, "--c1-schedule", schedule)
    n = len(rows)
    worst = 0.0
    # damper_force is read after the exchange (with the next c1), the core's with the step's own.
    for i, name in enumerate(OUTPUTS):
        if name == "damper_force":
            continue
        peak = np.max(np.abs(ref[name][:n]))
        err = np.max(np.abs(rows[1:, i] - ref[name][1:n])) / peak
        worst = max(worst, err)
    print("delayed core reference", dt, worst)
    assert worst < 1e-13  # measured 5.5e-14 (1 ms), 5.9e-14 (0.5 ms)
    # The controller really controls: c1 moves over most of its range.
    assert held.max() - held.min() > 1000.0


@pytest.mark.parametrize("dt", [1e-3, 5e-4])
def test_libcosim_loop_is_within_the_one_step_delay_bound_of_the_core_loop(tmp_path, dt):
    _need(QC, CTRL)
    rows, _ = cosim(dt)
    ref = core(tmp_path, dt, "--controller", "skyhook", "--c-sky", repr(C_SKY),
               "--rate-limit", repr(RATE))
    n = len(rows)
    c, v = ref["c1"][:n], (ref["z1_dot"] - ref["y_dot"])[:n]
    bound = dt / M1 * np.sum(np.abs(np.diff(c[:-1])) * np.abs(v[1:-1]))
    i = OUTPUTS.index("z_dot")
    err = np.max(np.abs(rows[1:, i] - ref["z_dot"][1:n]))
    print(f"undelayed core: dt {dt}: |dz_dot| {err:.3e} m/s, bound {bound:.3e}")
    assert err <= bound
    # Measured: 1.26e-3 at 1 ms, 6.9e-4 at 0.5 ms (0.55 of it): O(h), as the bound.
    assert err <= {1e-3: 1.9e-3, 5e-4: 1.1e-3}[dt]


def test_the_readme_controller_snippet_runs():
    # fmu/README.md's libcosim block with the controller runs as written from the repository root.
    _need(QC, CTRL)
    text = (ROOT / "fmu" / "README.md").read_text()
    blocks = [b for b in re.findall(r"```python\n(.*?)```", text, re.S)
              if "SemiActiveController" in b]
    assert len(blocks) == 1
    out = subprocess.run([sys.executable, "-c", blocks[0]], cwd=ROOT, capture_output=True,
                         text=True)
    assert out.returncode == 0, out.stderr
    z, c1 = (float(x) for x in out.stdout.split()[-2:])
    assert abs(z) < 0.02 and 330.0 <= c1 <= 2239.2128, out.stdout
