"""The Python package (`pip install ./python`): `suspension.simulate` and `suspension.response`.

Checked against three references that do not share the binding's code path:
- the CLI (`$SUSPENSION_BIN simulate --road csv:FILE`), which prints every value in shortest
  round-trip form: the same core run must agree bit for bit (fixed c1, Table 2 openings, a c1
  schedule, the passive car);
- the exact solution of the paper's equations (written out below from Table 1, not from our
  code) for a ramp-and-hold road, by scipy's matrix exponential of the augmented system;
- H(jω) = C(jωI − A)⁻¹(B + jωE) + D + jωF from the same hand-written matrices, by numpy.

Needs the package installed (`pip install ./python`, done by scripts/test-all.sh) and the CLI
built (`cargo build --release`); SUSPENSION_BIN defaults to target/release/suspension.
"""

import json
import math
import os
import subprocess
import sys
import threading
import time as clock
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import suspension

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SUSPENSION_BIN", ROOT / "target" / "release" / "suspension"))
OUTPUTS = ["z", "z_dot", "z_ddot", "y", "y_dot", "z1", "z1_dot", "travel",
           "damper_force", "spring1_force", "spring2_force", "tire_force"]

# Table 1, typed from the paper (CS car), and the passive car (m4, k5, c4 from Table 1; the
# suspension spring ks = k1 and no tyre damping, the documented assumptions).
M1, M2, M3, K1, K2, K3, C2 = 200.0, 12.0, 1.0, 5190.0, 49050.0, 365600.0, 100.0
M4, KS, K5, C4 = 37.5, 5190.0, 270800.0, 1697.0
# Table 2: c1 at 2, 4, 6, 8, 10 openings.
TABLE_2 = {2: 2239.2128, 4: 1700.0, 6: 1000.0, 8: 550.0, 10: 330.0}

# A road with ramps, holds and a sample off the output grid (t = 0.1234 s).
ROAD_T = [0.0, 0.05, 0.1234, 0.4, 0.41, 1.0]
ROAD_X = [0.0, 0.01, 0.01, -0.004, 0.006, 0.006]


def _cli(tmp_path, *args):
    if not BIN.exists():
        pytest.fail(f"{BIN} missing: cargo build --release first")
    road = tmp_path / "road.csv"
    road.write_text("time,x\n" + "".join(f"{t!r},{x!r}\n" for t, x in zip(ROAD_T, ROAD_X)))
    out = tmp_path / "out.csv"
    subprocess.run([str(BIN), "simulate", "--road", f"csv:{road}", "--out", str(out), *args],
                   check=True, capture_output=True)
    data = np.genfromtxt(out, delimiter=",", names=True)
    return {name: data[name] for name in data.dtype.names}


@pytest.mark.parametrize("cli_args, kwargs", [
    ([], {}),
    (["--c1", "812.5"], {"c1": 812.5}),
    (["--openings", "10"], {"openings": 10}),
    (["--c1-schedule", "0.2:330,0.45:1700,0.7:0"], {"c1": ([0.2, 0.45, 0.7], [330, 1700, 0])}),
    (["--model", "passive"], {"model": "passive"}),
    (["--model", "passive", "--c1", "2500"], {"model": "passive", "c1": 2500.0}),
    (["--model", "passive", "--c1-schedule", "0:900,0.3:3000"],
     {"model": "passive", "c1": (np.array([0.0, 0.3]), np.array([900.0, 3000.0]))}),
])
def test_simulate_agrees_with_the_cli_bit_for_bit(tmp_path, cli_args, kwargs):
    # Tolerance: none. Both run the core's solver on the same road and settings, and the CLI
    # prints every output in shortest round-trip form (time with 9 decimals): equal bits.
    dt, t_end = 1e-3, 0.9
    cli = _cli(tmp_path, "--dt", repr(dt), "--t-end", repr(t_end), *cli_args)
    py = suspension.simulate(ROAD_T, ROAD_X, dt=dt, t_end=t_end, **kwargs)
    assert list(py) == ["time"] + OUTPUTS + ["c1"]
    assert all(v.dtype == np.float64 and v.shape == (901,) for v in py.values())
    np.testing.assert_array_equal(np.array([float(f"{t:.9f}") for t in py["time"]]), cli["time"])
    for name in OUTPUTS:
        np.testing.assert_array_equal(py[name], cli[name], err_msg=name)


def test_the_cli_comparisons_are_sensitive():
    # The settings compared above give different runs (a binding that ignored c1, the schedule
    # or the model would fail there): each differs from the default by > 1 % of z's peak.
    base = suspension.simulate(ROAD_T, ROAD_X, t_end=0.9)["z"]
    for kw in [{"c1": 812.5}, {"openings": 10}, {"c1": ([0.2, 0.45, 0.7], [330, 1700, 0])},
               {"model": "passive"}]:
        z = suspension.simulate(ROAD_T, ROAD_X, t_end=0.9, **kw)["z"]
        assert np.max(np.abs(z - base)) > 0.01 * np.max(np.abs(base)), kw


# Parameters other than Table 1's (every field of each car changed), as the CLI's --params.
CS_PARAMS = {"m1": 250.0, "m2": 15.0, "m3": 2.5, "k1": 6000.0, "k2": 30000.0, "k3": 300000.0,
             "c2": 150.0}
PASSIVE_PARAMS = {"m1": 240.0, "m4": 40.0, "ks": 54240.0, "k5": 250000.0, "c_tire": 50.0}


@pytest.mark.parametrize("model, params, cli_args, kwargs", [
    ("cs", CS_PARAMS, ["--c1", "812.5"], {"c1": 812.5}),
    ("cs", {"k2": 30000.0, "m3": 2.5}, ["--c1-schedule", "0.2:330,0.45:1700"],
     {"c1": ([0.2, 0.45], [330.0, 1700.0])}),
    ("passive", PASSIVE_PARAMS, ["--c1-schedule", "0:900,0.3:3000"],
     {"c1": ([0.0, 0.3], [900.0, 3000.0])}),
])
def test_params_agree_with_the_cli_bit_for_bit(tmp_path, model, params, cli_args, kwargs):
    # Tolerance: none (as above); the CLI reads the same parameters from a JSON file.
    section = "changing_stiffness" if model == "cs" else "passive"
    file = tmp_path / "params.json"
    file.write_text(json.dumps({section: params}))
    cli = _cli(tmp_path, "--t-end", "0.9", "--model", model, "--params", str(file), *cli_args)
    py = suspension.simulate(ROAD_T, ROAD_X, t_end=0.9, model=model, params=params, **kwargs)
    for name in OUTPUTS:
        np.testing.assert_array_equal(py[name], cli[name], err_msg=name)
    # The parameters reach the run: z differs from Table 1's car by > 1 % of its peak.
    base = suspension.simulate(ROAD_T, ROAD_X, t_end=0.9, model=model, **kwargs)["z"]
    assert np.max(np.abs(py["z"] - base)) > 0.01 * np.max(np.abs(base))


def _typed_schedule(times, values):
    """`choose` for _stepped_reference: values[i] from times[i] on (1e-9 s early counts, the
    grid's rounding), values[0] before the first time."""
    def choose(k, t, *sensors):
        c = values[0]
        for from_t, value in zip(times, values):
            if t >= from_t - 1e-9:
                c = value
        return c
    return choose


# A 10 mm bump (ramps of 20 ms) and a 6 mm dip, breakpoints on the 1 ms grid, 1.5 s.
BUMP_T = [0.0, 0.02, 0.1, 0.12, 0.6, 0.61, 0.9, 2.0]
BUMP_X = [0.0, 0.01, 0.01, 0.0, 0.0, -0.006, 0.0, 0.0]


# Tolerance: 1.5× the measured worst difference over the outputs, each relative to its peak:
# measured 4.2e-13 (cs, Table 1, c1 330 → 1700 → 0 → 2239.2128: the undamped m3 branch at
# c1 = 0 included), 6.1e-14 (cs, every parameter changed, c1 = 812.5), 3.1e-13 (cs, every
# parameter changed, 2 → 10 openings mid-run), 3.1e-14 (passive, every parameter changed, c4
# 900 → 3000). Rounding of 1500 exact steps, ours against scipy's expm. A 1 % change of any
# changed parameter (or of k2, m3), or the schedule 10 ms late, moves some output by > 1e-4 of
# its peak (checked below).
@pytest.mark.parametrize("model, params, times, values, tol", [
    ("cs", {}, [0.2, 0.45, 0.7, 1.0], [330.0, 1700.0, 0.0, 2239.2128], 6.5e-13),
    ("cs", CS_PARAMS, [0.0], [812.5], 9.5e-14),
    ("cs", CS_PARAMS, [0.0, 0.5], [2239.2128, 330.0], 4.8e-13),
    ("passive", PASSIVE_PARAMS, [0.0, 0.3], [900.0, 3000.0], 4.8e-14),
])
def test_params_and_a_mid_run_change_agree_with_the_typed_equations(model, params, times,
                                                                     values, tol):
    dt, t_end = 1e-3, 1.5
    run = suspension.simulate(BUMP_T, BUMP_X, dt=dt, t_end=t_end, model=model, params=params,
                              c1=(times, values))
    ref, ref_c1 = _stepped_reference(model, _typed_schedule(times, values), BUMP_T, BUMP_X,
                                     dt, t_end, **params)
    np.testing.assert_array_equal(run["c1"], ref_c1)
    errs = _worst_difference(run, ref)
    assert max(errs.values()) < tol, errs
    print(f"{model} {params} {values}: worst relative difference {max(errs.values()):.2e}")
    # The comparison is sensitive: a car 1 % off in any changed parameter, or the schedule's
    # change 10 ms late, is outside the tolerance by far.
    for name in params or {"k2": K2, "m3": M3}:
        off = {**params, name: (params.get(name) or {"k2": K2, "m3": M3}[name]) * 1.01}
        other = suspension.simulate(BUMP_T, BUMP_X, dt=dt, t_end=t_end, model=model,
                                    params=off, c1=(times, values))
        assert max(_worst_difference(other, ref).values()) > 1e-4, name
    late = suspension.simulate(BUMP_T, BUMP_X, dt=dt, t_end=t_end, model=model, params=params,
                               c1=([t + 0.01 for t in times], values))
    if len(times) > 1:
        assert max(_worst_difference(late, ref).values()) > 1e-4


def _cs_matrices(c1, m1=M1, m2=M2, m3=M3, k1=K1, k2=K2, k3=K3, c2=C2):
    """The paper's CS car, state q = (z, ż, z1, ż1, y, ẏ), input x and ẋ:
    m1 z̈ = −k1(z − y) − k2(z − z1); m3 z̈1 = k2(z − z1) − c1(ż1 − ẏ);
    m2 ÿ = k1(z − y) + c1(ż1 − ẏ) − k3(y − x) − c2(ẏ − ẋ). Table 1 unless given."""
    a = np.zeros((6, 6))
    a[0, 1] = a[2, 3] = a[4, 5] = 1.0
    a[1, [0, 2, 4]] = [-(k1 + k2) / m1, k2 / m1, k1 / m1]
    a[3, [0, 2, 3, 5]] = [k2 / m3, -k2 / m3, -c1 / m3, c1 / m3]
    a[5, [0, 3, 4, 5]] = [k1 / m2, c1 / m2, -(k1 + k3) / m2, -(c1 + c2) / m2]
    b = np.zeros(6)
    b[5] = k3 / m2
    e = np.zeros(6)
    e[5] = c2 / m2
    # Outputs y = C q + D x + F ẋ, in OUTPUTS order.
    c = np.zeros((12, 6))
    d = np.zeros(12)
    f = np.zeros(12)
    c[0, 0] = c[1, 1] = c[3, 4] = c[4, 5] = c[5, 2] = c[6, 3] = 1.0
    c[2] = a[1]
    c[7, [0, 4]] = [1.0, -1.0]
    c[8, [3, 5]] = [c1, -c1]
    c[9, [0, 4]] = [k1, -k1]
    c[10, [0, 2]] = [k2, -k2]
    c[11, [4, 5]] = [k3, c2]
    d[11], f[11] = -k3, -c2
    return a, b, e, c, d, f


def _passive_matrices(c4, m1=M1, m4=M4, ks=KS, k5=K5, c_tire=0.0):
    """The passive car, q = (z, ż, y, ẏ): m1 z̈ = −ks(z − y) − c4(ż − ẏ);
    m4 ÿ = ks(z − y) + c4(ż − ẏ) − k5(y − x) − c_tire(ẏ − ẋ). No z1, no spring 2 (NaN rows).
    Table 1 (and no tyre damping) unless given."""
    a = np.array([[0, 1, 0, 0],
                  [-ks / m1, -c4 / m1, ks / m1, c4 / m1],
                  [0, 0, 0, 1],
                  [ks / m4, c4 / m4, -(ks + k5) / m4, -(c4 + c_tire) / m4]])
    b = np.array([0, 0, 0, k5 / m4])
    e = np.array([0, 0, 0, c_tire / m4])
    c = np.zeros((12, 4))
    c[0, 0] = c[1, 1] = c[3, 2] = c[4, 3] = 1.0
    c[2] = a[1]
    c[7, [0, 2]] = [1.0, -1.0]
    c[8, [1, 3]] = [c4, -c4]
    c[9, [0, 2]] = [ks, -ks]
    c[11, [2, 3]] = [k5, c_tire]
    c[[5, 6, 10]] = np.nan
    d = np.zeros(12)
    d[11] = -k5
    d[[5, 6, 10]] = np.nan
    f = np.zeros(12)
    f[11] = -c_tire
    f[[5, 6, 10]] = np.nan
    return a, b, e, c, d, f


def _stepped_reference(model, choose, road_t, road_x, dt, t_end, **params):
    """A run solved step by step, independently of the core: at the start of step k (time t_k,
    state q) the coefficient c = choose(k, t_k, z_dot, y_dot, v, z_ddot) (v the damper's own
    rate of extension; k = -1 is the probe at rest before the run, all readings 0), held over
    [t_k, t_k+1], the step solved exactly (expm of d/dt (q, x, ẋ) = (A(c) q + b x + e ẋ, ẋ,
    0)); the road linear between (road_t, road_x) (breakpoints on the grid), from rest at
    x = 0. Returns the outputs per sample (OUTPUTS order) and the coefficient in force over the
    step ending at each sample (sample 0: the probe's), as the core reports them."""
    mats = ((lambda c: _cs_matrices(c, **params)) if model == "cs"
            else (lambda c: _passive_matrices(c, **params)))
    n_q = 6 if model == "cs" else 4
    road_t, road_x = np.asarray(road_t, float), np.asarray(road_x, float)
    steps = round(t_end / dt)
    times = np.arange(steps + 1) * dt
    slopes = np.diff(road_x) / np.diff(road_t)

    def road(t):
        # x(t) and the slope after t (the right derivative at a breakpoint).
        i = min(np.searchsorted(road_t, t + 1e-12, side="right") - 1, len(slopes) - 1)
        return road_x[i] + slopes[i] * (t - road_t[i]), slopes[i]

    q = np.zeros(n_q)
    c = choose(-1, 0.0, 0.0, 0.0, 0.0, 0.0)
    step = {}  # expm of the augmented system over dt, by coefficient
    out = np.empty((steps + 1, 12))
    c1 = np.empty(steps + 1)
    for k in range(steps + 1):
        x, xd = road(times[k])
        a, b, e, cm, d, f = mats(c)
        out[k] = cm @ q + d * x + f * xd
        out[k, 2] = a[1] @ q
        c1[k] = c
        if k == steps:
            break
        upper = q[3] if model == "cs" else q[1]
        y_dot = q[5] if model == "cs" else q[3]
        c = choose(k, times[k], q[1], y_dot, upper - y_dot, a[1] @ q)
        if c not in step:
            a, b, e = mats(c)[:3]
            aug = np.zeros((n_q + 2, n_q + 2))
            aug[:n_q, :n_q], aug[:n_q, n_q], aug[:n_q, n_q + 1], aug[n_q, n_q + 1] = a, b, e, 1
            step[c] = scipy.linalg.expm(aug * dt)
        q = (step[c] @ np.concatenate([q, [x, xd]]))[:n_q]
    return out, c1


def _worst_difference(run, ref):
    """The largest |run − ref| of every output relative to its peak (NaN outputs must be NaN
    in both): {name: difference}."""
    errs = {}
    for k, name in enumerate(OUTPUTS):
        if np.all(np.isnan(ref[:, k])):
            assert np.all(np.isnan(run[name])), name
            continue
        peak = np.max(np.abs(ref[:, k]))
        errs[name] = np.max(np.abs(run[name] - ref[:, k])) / (peak if peak > 0 else 1.0)
    return errs


def _ramp_hold_reference(times, c1, rise, height):
    """Exact outputs for x = height·t/rise on [0, rise], then x = height, from rest at x = 0:
    expm of the augmented system d/dt (q, x, v) = (A q + b x + e v, v, 0)."""
    a, b, e, c, d, f = _cs_matrices(c1)
    aug = np.zeros((8, 8))
    aug[:6, :6], aug[:6, 6], aug[:6, 7], aug[6, 7] = a, b, e, 1.0
    w0 = np.zeros(8)
    w0[7] = height / rise
    w_rise = scipy.linalg.expm(aug * rise) @ w0
    w_rise[7] = 0.0
    out = np.empty((len(times), 12))
    for i, t in enumerate(times):
        w = scipy.linalg.expm(aug * t) @ w0 if t < rise else scipy.linalg.expm(aug * (t - rise)) @ w_rise
        q, x, v = w[:6], w[6], w[7]
        out[i] = c @ q + d * x + f * v
        out[i, 2] = a[1] @ q
    return out


@pytest.mark.parametrize("openings", [2, 10])
def test_ramp_response_agrees_with_the_exact_solution(openings):
    # A 10 mm ramp over 20 ms, then held; every output at every 1 ms sample for 1.5 s.
    # Tolerance: 1.5× the measured worst difference over the outputs, each relative to its
    # peak: measured 6.3e-12 (2 openings, z; 6.2e-13 at 10 openings, y): rounding of 1500 exact
    # steps against one scipy expm of ‖A·t‖ up to ~3600 per sample. Bound 9.5e-12.
    rise, height, dt, t_end = 0.02, 0.01, 1e-3, 1.5
    r = suspension.simulate([0.0, rise, t_end], [0.0, height, height], dt=dt, openings=openings)
    ref = _ramp_hold_reference(r["time"], TABLE_2[openings], rise, height)
    worst = 0.0
    for k, name in enumerate(OUTPUTS):
        err = np.max(np.abs(r[name] - ref[:, k])) / np.max(np.abs(ref[:, k]))
        worst = max(worst, err)
        assert err < 9.5e-12, (name, err)
    print(f"ramp, {openings} openings: worst relative difference {worst:.2e}")


def _reference_response(freqs, matrices):
    a, b, e, c, d, f = matrices
    n = a.shape[0]
    out = np.empty((len(freqs), 12), dtype=complex)
    for i, fr in enumerate(freqs):
        jw = 2j * math.pi * fr
        q = np.linalg.solve(jw * np.eye(n) - a, b + jw * e)
        out[i] = c @ q + d + jw * f
    return out


# Tolerance: 1.5× the measured worst |H − H_ref| over the grid relative to max|H_ref|, over the
# outputs: measured 2.2e-13 (cs, Table 1), 7.8e-14 (cs, 330), 1.15e-11 (cs, c1 = 0: m3 then
# rings undamped on k2 at 35 Hz and jωI − A is near singular there), 7.2e-14 and 5.8e-14
# (passive). A wrong term changes H by far more (≥ 1e-3 of its peak).
@pytest.mark.parametrize("model, c, tol", [("cs", 2239.2128, 3.3e-13), ("cs", 330.0, 1.2e-13),
                                           ("cs", 0.0, 1.8e-11), ("passive", C4, 1.1e-13),
                                           ("passive", 4000.0, 9e-14)])
def test_response_agrees_with_numpy(model, c, tol):
    freqs = np.concatenate([[0.0], np.geomspace(0.05, 200.0, 60)])
    h = suspension.response(freqs, c1=c, model=model)
    mats = _cs_matrices(c) if model == "cs" else _passive_matrices(c)
    ref = _reference_response(freqs, mats)
    np.testing.assert_array_equal(h["frequency"], freqs)
    for k, name in enumerate(OUTPUTS):
        if np.all(np.isnan(ref[:, k])):
            assert np.all(np.isnan(h[name])), name
            continue
        # An output that is zero throughout (the damper force at c1 = 0) must be exactly zero.
        peak = np.max(np.abs(ref[:, k]))
        err = np.max(np.abs(h[name] - ref[:, k])) / (peak if peak > 0 else 1.0)
        assert err < tol, (name, err)


def test_response_figures_of_the_field_notes():
    # |Z/X| of the CS car at 2 openings, independently recomputed (FIELD-NOTES, 3 decimals).
    h = suspension.response([0.5, 1, 2, 5, 10])
    np.testing.assert_allclose(np.abs(h["z"]), [1.154, 1.238, 1.100, 0.257, 0.069], atol=6e-4)


@pytest.mark.parametrize("call, message", [
    (lambda: suspension.simulate([0, 1], [0, math.nan]), "sample 2 is not finite"),
    (lambda: suspension.simulate([0, math.inf], [0, 0]), "sample 2 is not finite"),
    (lambda: suspension.simulate([0, 1e308], [0, 0]), "outside"),
    (lambda: suspension.simulate([0, 1], [0, 1e308]), "outside"),
    (lambda: suspension.simulate([1, 0], [0, 0]), "increase strictly"),
    (lambda: suspension.simulate([0], [0]), "at least two samples"),
    (lambda: suspension.simulate([0, 1, 2], [0, 1]), "differ in length"),
    (lambda: suspension.simulate([[0, 1]], [[0, 0]]), "time: must be a one-dimensional"),
    (lambda: suspension.simulate(["a", "b"], [0, 0]), "time: must be a one-dimensional"),
    (lambda: suspension.simulate([0, 1], [0, 0], dt=0.0), "dt"),
    (lambda: suspension.simulate([0, 1], [0, 0], dt=math.nan), "dt"),
    (lambda: suspension.simulate([0, 1], [0, 0], dt=1e308), "dt"),
    (lambda: suspension.simulate([0, 1], [0, 0], t_end=-1.0), "t_end"),
    (lambda: suspension.simulate([0, 1], [0, 0], t_end=1e308), "t_end"),
    (lambda: suspension.simulate([0, 1], [0, 0], t_end=1e6, dt=1e-6), "more than"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=math.nan), "damper coefficient"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=-1.0), "damper coefficient"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=1e308), "damper coefficient"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1="soft"), "c1 must be a number"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=([0, 1], [100])), "2 times but 1 values"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=([0.5, 0.2], [1, 2])), "times must increase"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=([0, math.nan], [1, 2])), "finite number"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=([0, 0.5], [1, math.inf])), "finite number"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=([0, 0.5], [1, -5])), "must not be negative"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=([], [])), "no entries"),
    (lambda: suspension.simulate([0, 1], [0, 0], openings=3), "Table 2"),
    (lambda: suspension.simulate([0, 1], [0, 0], openings=-2), "openings"),
    (lambda: suspension.simulate([0, 1], [0, 0], openings=2, c1=100.0), "not both"),
    (lambda: suspension.simulate([0, 1], [0, 0], model="full-car"), "model"),
    (lambda: suspension.simulate([0, 1], [0, 0], model="passive", openings=4), "cs model only"),
    (lambda: suspension.response([1.0, math.nan]), "frequency"),
    (lambda: suspension.response([-1.0]), "frequency"),
    (lambda: suspension.response([1e308]), "frequency"),
    (lambda: suspension.response([1.0], c1=math.inf), "damper coefficient"),
    (lambda: suspension.response([1.0], c1=([0], [1])), "one number"),
    (lambda: suspension.response([1.0], model="x"), "model"),
    # A bool is not a number here (Python counts True as 1).
    (lambda: suspension.simulate([0, 1], [0, 0], c1=True), "c1: must be a number, got the bool"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=np.bool_(False)), "c1: .* the bool"),
    (lambda: suspension.simulate([0, 1], [0, 0], dt=True), "dt: must be a number, got the bool"),
    (lambda: suspension.simulate([0, 1], [0, 0], t_end=True), "t_end: .* the bool"),
    (lambda: suspension.simulate([0, 1], [0, 0], openings=True), "openings: `True` is not"),
    (lambda: suspension.response([1.0], c1=True), "c1: must be a number, got the bool"),
    (lambda: suspension.simulate([0, 1], [0, 0], dt="1e-3"), "dt: must be a number"),
    (lambda: suspension.simulate([0, 1], [0, 0], t_end=[1.0]), "t_end: must be a number"),
    (lambda: suspension.simulate([0, 1], [0, 0], params={"k2": math.nan}),
     "params: k2: must be a finite number"),
    (lambda: suspension.simulate([0, 1], [0, 0], params={"m3": math.inf}),
     "params: m3: must be a finite number"),
    (lambda: suspension.simulate([0, 1], [0, 0], params={"k2": -1.0}), "params.k2"),
    (lambda: suspension.simulate([0, 1], [0, 0], params={"m3": 0.0}), "params.m3"),
    (lambda: suspension.simulate([0, 1], [0, 0], params={"k2": 1e308}), "params.k2"),
    (lambda: suspension.simulate([0, 1], [0, 0], params={"k2": True}), "params: k2: .* bool"),
    (lambda: suspension.simulate([0, 1], [0, 0], params={"k9": 1.0}), "unknown field `k9`"),
    (lambda: suspension.simulate([0, 1], [0, 0], params={"c1": 100.0}), "give it as c1"),
    (lambda: suspension.simulate([0, 1], [0, 0], model="passive", params={"c4": 100.0}),
     "params: c4 is the damper.s coefficient: give it as c1$"),
    (lambda: suspension.simulate([0, 1], [0, 0], model="passive", params={"k2": 1.0}),
     "unknown field `k2`"),
    (lambda: suspension.simulate([0, 1], [0, 0], params=[("k2", 1.0)]), "params: must be a dict"),
])
def test_refused_inputs_raise_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_none_means_the_default():
    # dt=None and t_end=None are the documented defaults (1 ms; the last road time), as are
    # c1=None, openings=None, controller=None and params=None.
    a = suspension.simulate(ROAD_T, ROAD_X)
    b = suspension.simulate(ROAD_T, ROAD_X, c1=None, dt=None, t_end=None, openings=None,
                            controller=None, params=None)
    c = suspension.simulate(ROAD_T, ROAD_X, dt=1e-3, t_end=ROAD_T[-1], params={})
    assert len(a["time"]) == 1001
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
        np.testing.assert_array_equal(a[k], c[k])


def test_the_gil_is_released_during_a_run():
    # A run of ~2e6 steps in a thread; the main thread keeps running Python meanwhile. With
    # the GIL held it could not run for the whole call (the longest gap would be the run's
    # length); released, its longest gap is a scheduling slice. Bound: half the run's length.
    done = []
    worker = threading.Thread(
        target=lambda: done.append(suspension.simulate([0, 1], [0, 0.01], t_end=200.0, dt=1e-4)))
    start = clock.perf_counter()
    worker.start()
    last, gap = start, 0.0
    while worker.is_alive():
        now = clock.perf_counter()
        gap, last = max(gap, now - last), now
    worker.join()
    length = clock.perf_counter() - start
    assert done and len(done[0]["time"]) == 2_000_001
    assert length > 0.2, length
    assert gap < 0.5 * length, (gap, length)


def test_the_readme_snippet_prints_what_the_readme_says():
    # The README's "Python" section: its python block, run, prints its text block exactly.
    readme = (ROOT / "README.md").read_text()
    section = readme.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    shown = section.split("```text\n", 1)[1].split("```", 1)[0]
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    assert out.stdout == shown
