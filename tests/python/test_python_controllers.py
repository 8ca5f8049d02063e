"""`suspension.Controller` and `suspension.simulate(..., controller=...)`: the core's semi-active
controllers of c1 from Python.

References that do not share the binding's code path:
- the CLI (`suspension simulate --controller …`), which prints every value (and its `c1`
  column) in shortest round-trip form: the same core closed loop must agree bit for bit;
- the closed loop written out here: the paper's equations (the matrices typed in
  test_python_package.py from Table 1), the laws typed below from their papers, the
  coefficient read from the state at the start of every step and held over it, each step
  solved exactly by scipy's matrix exponential of the augmented system (road linear over the
  step; test_python_package._stepped_reference);
- `Controller.update` against the laws' closed forms typed below.

Needs the package installed (`pip install ./python`) and the CLI built (`cargo build
--release`); SUSPENSION_BIN defaults to target/release/suspension.
"""

import math

import numpy as np
import pytest

import suspension
from test_python_package import (OUTPUTS, ROAD_T, ROAD_X, _cli, _stepped_reference,
                                 _worst_difference)

C1_MIN, C1_MAX = 330.0, 2239.2128  # Table 2's range: the default bounds

# (CLI flags, Controller arguments): every law, non-default gains, bounds and rate limits.
LAWS = [
    (["--controller", "skyhook-on-off"], ("skyhook-on-off", {})),
    (["--controller", "skyhook", "--c-sky", "2500"], ("skyhook", {"c_sky": 2500.0})),
    (["--controller", "groundhook", "--c-gnd", "1500", "--c1-min", "500"],
     ("groundhook", {"c_gnd": 1500.0, "c1_min": 500.0})),
    (["--controller", "hybrid", "--gain", "3000", "--alpha", "0.3", "--rate-limit", "2e5"],
     ("hybrid", {"gain": 3000.0, "alpha": 0.3, "rate_limit": 2e5})),
    (["--controller", "add", "--c1-max", "1700"], ("add", {"c1_max": 1700.0})),
]


@pytest.mark.parametrize("model", ["cs", "passive"])
@pytest.mark.parametrize("cli_args, law", LAWS, ids=[law[0] for _, law in LAWS])
def test_closed_loop_agrees_with_the_cli_bit_for_bit(tmp_path, model, cli_args, law):
    # Tolerance: none. Both run the core's closed loop on the same road and settings; the CLI
    # prints every value in shortest round-trip form (time with 9 decimals).
    dt, t_end = 1e-3, 0.9
    cli = _cli(tmp_path, "--dt", repr(dt), "--t-end", repr(t_end), "--model", model, *cli_args)
    name, kwargs = law
    py = suspension.simulate(ROAD_T, ROAD_X, dt=dt, t_end=t_end, model=model,
                             controller=suspension.Controller(name, **kwargs))
    assert list(py) == ["time"] + OUTPUTS + ["c1"]
    np.testing.assert_array_equal(np.array([float(f"{t:.9f}") for t in py["time"]]), cli["time"])
    for col in OUTPUTS + ["c1"]:
        np.testing.assert_array_equal(py[col], cli[col], err_msg=col)
    # The loop really controls: c1 takes more than two values or switches between the bounds,
    # and z differs from the fixed damper's run by > 1 % of its peak.
    lo, hi = suspension.Controller(name, **kwargs).bounds
    assert np.all((py["c1"] >= lo) & (py["c1"] <= hi))
    assert np.any(py["c1"] == lo) and np.any(py["c1"] > lo)
    fixed = suspension.simulate(ROAD_T, ROAD_X, dt=dt, t_end=t_end, model=model)["z"]
    assert np.max(np.abs(py["z"] - fixed)) > 0.01 * np.max(np.abs(fixed))


def test_the_laws_give_different_runs():
    # A binding that mapped two names to one law would fail here: every pair of laws differs.
    runs = [suspension.simulate(ROAD_T, ROAD_X, t_end=0.9,
                                controller=suspension.Controller(n, **kw))["c1"]
            for _, (n, kw) in LAWS]
    for i in range(len(runs)):
        for j in range(i):
            assert not np.array_equal(runs[i], runs[j]), (LAWS[i][1][0], LAWS[j][1][0])


# The laws, typed from their papers (v the damper's own rate of extension), then clamped.
def _skyhook_on_off(zd, yd, v, zdd, p):
    return p["hi"] if zd * v > 0 else p["lo"]


def _skyhook(zd, yd, v, zdd, p):
    return min(max(p["c_sky"] * zd / v, p["lo"]), p["hi"]) if zd * v > 0 else p["lo"]


def _groundhook(zd, yd, v, zdd, p):
    return min(max(-p["c_gnd"] * yd / v, p["lo"]), p["hi"]) if -yd * v > 0 else p["lo"]


def _hybrid(zd, yd, v, zdd, p):
    sky = zd if zd * v > 0 else 0.0
    gnd = -yd if -yd * v > 0 else 0.0
    if sky == 0.0 and gnd == 0.0:
        return p["lo"]
    a = p["alpha"]
    return min(max(p["gain"] * (a * sky + (1.0 - a) * gnd) / v, p["lo"]), p["hi"])


def _add(zd, yd, v, zdd, p):
    return p["hi"] if zdd * v > 0 else p["lo"]


TYPED = {"skyhook-on-off": _skyhook_on_off, "skyhook": _skyhook, "groundhook": _groundhook,
         "hybrid": _hybrid, "add": _add}


def _limited(want, last, rate, dt):
    if rate is None or last is None:
        return want
    most = rate * dt
    return want if abs(want - last) <= most else last + min(max(want - last, -most), most)


def _typed_loop(law, params, rate, dt):
    """`choose` for _stepped_reference: the typed law at each step, then the rate limit from
    the last coefficient (none on the probe at rest and on the first step, whose dt is 0)."""
    last = [None]

    def choose(k, t, zd, yd, v, zdd):
        want = TYPED[law](zd, yd, v, zdd, params)
        if k < 0:
            return want
        c = _limited(want, last[0], rate, 0.0 if k == 0 else dt)
        last[0] = c
        return c
    return choose


# A 10 mm bump (ramps of 20 ms), breakpoints on the 1 ms grid, 1.5 s.
BUMP_T = [0.0, 0.02, 0.1, 0.12, 2.0]
BUMP_X = [0.0, 0.01, 0.01, 0.0, 0.0]


# Tolerances: 1.5× the measured worst difference over the outputs, each relative to its peak,
# and of c1 relative to c1_max (measured: outputs / c1). Outputs: rounding of 1500 exact steps,
# ours against scipy's expm. c1 of the continuous laws is a ratio force/v, which amplifies that
# rounding where v is small; the on-off laws switch on the same steps (c1 equal).
# cs skyhook 5.0e-13 / 1.7e-11; rate-limited 4.2e-13 / 5.1e-12; hybrid 9.4e-13 / 2.5e-11;
# groundhook 1.2e-12 / 1.2e-10; skyhook on-off 8.1e-13 / 0; passive ADD 2.9e-13 / 0.
# A law's switch that went the other way in one step would change c1 by ≥ 1e-3 of c1_max.
@pytest.mark.parametrize("model, law, kwargs, tol, tol_c1", [
    ("cs", "skyhook", {"c_sky": 2500.0}, 7.5e-13, 2.5e-11),
    ("cs", "skyhook", {"c_sky": 2500.0, "rate_limit": 1e5}, 6.5e-13, 7.5e-12),
    ("cs", "hybrid", {"gain": 3000.0, "alpha": 0.3, "c1_min": 500.0}, 1.4e-12, 3.8e-11),
    ("cs", "groundhook", {"c_gnd": 1500.0}, 1.8e-12, 1.8e-10),
    ("cs", "skyhook-on-off", {}, 1.2e-12, 0.0),
    ("passive", "add", {"c1_max": 1800.0}, 4.5e-13, 0.0),
])
def test_closed_loop_agrees_with_the_typed_equations(model, law, kwargs, tol, tol_c1):
    dt, t_end = 1e-3, 1.5
    ctl = suspension.Controller(law, **kwargs)
    lo, hi = ctl.bounds
    params = {"lo": lo, "hi": hi, "c_sky": kwargs.get("c_sky"), "gain": kwargs.get("gain"),
              "alpha": kwargs.get("alpha"), "c_gnd": kwargs.get("c_gnd")}
    run = suspension.simulate(BUMP_T, BUMP_X, dt=dt, t_end=t_end, model=model, controller=ctl)
    choose = _typed_loop(law, params, kwargs.get("rate_limit"), dt)
    ref, ref_c1 = _stepped_reference(model, choose, BUMP_T, BUMP_X, dt, t_end)
    err_c1 = np.max(np.abs(run["c1"] - ref_c1)) / hi
    assert err_c1 <= tol_c1, ("c1", err_c1)
    errs = _worst_difference(run, ref)
    worst = max(errs.values())
    assert worst < tol, errs
    print(f"{model} {law} {kwargs}: worst output difference {worst:.2e}, c1 {err_c1:.2e}")
    # The reference is not trivially satisfied: the loop switches (> 100 changes of c1).
    assert np.sum(np.diff(ref_c1) != 0) > 100


def test_update_agrees_with_the_closed_forms():
    # Tolerance: none. The closed forms above are the same IEEE operations in the same order
    # (c·ż/v, clamps, G·(α·σ_sky + (1 − α)·σ_gnd)/v), so every result is equal (measured: 0
    # differences over 5 laws × 2000 readings, both signs of every reading, some zeros).
    rng = np.random.default_rng(11)
    readings = rng.normal(0.0, 0.3, size=(2000, 4))
    readings[rng.random(readings.shape) < 0.05] = 0.0
    for law, kwargs in [("skyhook-on-off", {}), ("skyhook", {"c_sky": 2500.0}),
                        ("groundhook", {"c_gnd": 700.0, "c1_min": 400.0, "c1_max": 2000.0}),
                        ("hybrid", {"gain": 3000.0, "alpha": 0.3}), ("add", {})]:
        ctl = suspension.Controller(law, **kwargs)
        lo, hi = ctl.bounds
        p = {"lo": lo, "hi": hi, **kwargs}
        got = [ctl.update(1e-3, *r) for r in readings]
        want = [TYPED[law](*r, p) for r in readings]
        assert got == want, law
        assert ctl.last == want[-1]
        assert lo <= min(got) and max(got) <= hi
        assert len(set(got)) > 2 or law in ("skyhook-on-off", "add"), law


def test_defaults_bounds_and_names():
    # Table 2's range, the CLI's default gain 2000 and α 0.5, the core's law names.
    for law in ["skyhook-on-off", "skyhook", "groundhook", "hybrid", "add"]:
        ctl = suspension.Controller(law)
        assert ctl.law == law and ctl.bounds == (C1_MIN, C1_MAX) and ctl.rate_limit is None
        assert ctl.last is None
    # Skyhook at its default c_sky = 2000: ż = 0.1, v = 0.4 → 500 N·s/m.
    assert suspension.Controller("skyhook").update(1e-3, 0.1, -0.3, 0.4, 0.0) == 500.0
    # Hybrid at its default G = 2000, α = 0.5: sky 0.1 and ground 0.3 → 2000·0.2/0.4 = 1000.
    assert suspension.Controller("hybrid").update(1e-3, 0.1, -0.3, 0.4, 0.0) == 1000.0


def test_rate_limit_is_respected_and_reset_forgets():
    rate, dt = 1e5, 1e-3
    ctl = suspension.Controller("skyhook-on-off", rate_limit=rate)
    assert ctl.rate_limit == rate
    assert ctl.update(dt, 0.1, 0.0, 0.2, 0.0) == C1_MAX  # the first update is not limited
    c = [ctl.update(dt, 0.1, 0.0, -0.2, 0.0) for _ in range(25)]  # asks for C1_MIN
    # Down by rate·dt = 100 N·s/m a step. Tolerance 1e-12 N·s/m, two ulps of 2239 (measured:
    # 0, the core's last − rate·dt is this sum's rounding).
    np.testing.assert_allclose(c[:19], C1_MAX - rate * dt * np.arange(1, 20), rtol=0, atol=1e-12)
    assert c[19:] == [C1_MIN] * 6  # reached, never passed
    assert ctl.update(0.0, 0.1, 0.0, 0.2, 0.0) == C1_MIN  # dt = 0: no change allowed
    ctl.reset()
    assert ctl.last is None
    assert ctl.update(dt, 0.1, 0.0, 0.2, 0.0) == C1_MAX  # after reset: not limited

    # In a closed loop (ADD on the bump road at 1 ms): every step's change within rate·dt, and
    # the limit binds on many steps. Tolerance 1.7e-11 N·s/m: 1.5× the measured 1.14e-11 by
    # which a binding change, computed as the difference of two coefficients ~2000 N·s/m,
    # differs from 100 (556 binding steps measured).
    run = suspension.simulate(BUMP_T, BUMP_X, dt=dt, t_end=1.5,
                              controller=suspension.Controller("add", rate_limit=rate))
    change = np.abs(np.diff(run["c1"][1:]))
    assert np.max(change) <= rate * dt + 1.7e-11
    assert np.sum(np.abs(change - rate * dt) < 1.7e-11) > 500


def test_simulate_leaves_the_controller_unchanged():
    ctl = suspension.Controller("skyhook", rate_limit=1e5)
    ctl.update(1e-3, 0.1, 0.0, 0.2, 0.0)
    before = ctl.last
    a = suspension.simulate(ROAD_T, ROAD_X, t_end=0.9, controller=ctl)
    assert ctl.last == before
    # And the run restarted its copy: the same object run twice gives the same run.
    b = suspension.simulate(ROAD_T, ROAD_X, t_end=0.9, controller=ctl)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])


def test_c1_column_without_a_controller():
    # Fixed: the model's own coefficient throughout; a schedule: its values from their times.
    run = suspension.simulate(ROAD_T, ROAD_X, t_end=0.9, c1=812.5)
    assert np.all(run["c1"] == 812.5)
    run = suspension.simulate(ROAD_T, ROAD_X, t_end=0.9, c1=([0.2, 0.45], [330.0, 1700.0]))
    t = run["time"]
    # Row k holds the coefficient of the step that ended at t_k (row 0: the first).
    assert np.all(run["c1"][t <= 0.2 + 1e-9] == 330.0)
    assert np.all(run["c1"][(t > 0.2 + 1e-9) & (t <= 0.45 + 1e-9)] == 330.0)
    assert np.all(run["c1"][t > 0.45 + 1e-9] == 1700.0)


@pytest.mark.parametrize("call, message", [
    (lambda: suspension.Controller("sky"), "law: `sky` is not one of"),
    (lambda: suspension.Controller("skyhook", c_gnd=100.0), "c_gnd: does not apply"),
    (lambda: suspension.Controller("add", alpha=0.5), "alpha: does not apply"),
    (lambda: suspension.Controller("skyhook", c_sky=math.nan), "c_sky: must be a finite"),
    (lambda: suspension.Controller("skyhook", c_sky=-1.0), "c_sky: must not be negative"),
    (lambda: suspension.Controller("skyhook", c_sky=1e308), "c_sky: .* outside"),
    (lambda: suspension.Controller("skyhook", c_sky=True), "c_sky: must be a number, got the bool"),
    (lambda: suspension.Controller("skyhook", c_sky="2500"), "c_sky: must be a number"),
    (lambda: suspension.Controller("hybrid", alpha=1.5), "alpha: must be in"),
    (lambda: suspension.Controller("hybrid", alpha=math.inf), "alpha: must be in"),
    (lambda: suspension.Controller("add", c1_min=2000.0, c1_max=1000.0), "c1_min: .* above"),
    (lambda: suspension.Controller("add", c1_max=math.inf), "c1_max: must be a finite"),
    (lambda: suspension.Controller("add", rate_limit=0.0), "rate_limit: must be positive"),
    (lambda: suspension.Controller("add", rate_limit=-1.0), "rate_limit: must be positive"),
    (lambda: suspension.Controller("add", rate_limit=2e9), "rate_limit: must be positive"),
    (lambda: suspension.Controller("add", rate_limit=math.nan), "rate_limit: must be positive"),
    (lambda: suspension.simulate([0, 1], [0, 0], c1=812.5,
                                 controller=suspension.Controller("add")), "not both"),
    (lambda: suspension.simulate([0, 1], [0, 0], openings=4,
                                 controller=suspension.Controller("add")), "not both"),
    (lambda: suspension.simulate([0, 1], [0, 0], controller="skyhook"),
     "controller: must be a suspension.Controller"),
])
def test_refused_settings_raise_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


@pytest.mark.parametrize("args, message", [
    ((math.nan, 0.1, 0.0, 0.2, 0.0), "dt: must be in"),
    ((-1e-3, 0.1, 0.0, 0.2, 0.0), "dt: must be in"),
    ((11.0, 0.1, 0.0, 0.2, 0.0), "dt: must be in"),
    ((True, 0.1, 0.0, 0.2, 0.0), "dt: must be a number, got the bool"),
    ((1e-3, math.nan, 0.0, 0.2, 0.0), "z_dot: must be a finite"),
    ((1e-3, 0.1, math.inf, 0.2, 0.0), "y_dot: must be a finite"),
    ((1e-3, 0.1, 0.0, 1e5, 0.0), "damper_velocity: .* outside"),
    ((1e-3, 0.1, 0.0, 0.2, -math.inf), "z_ddot: must be a finite"),
    ((1e-3, 0.1, 0.0, 0.2, None), "z_ddot: must be a number"),
    ((1e-3, np.bool_(True), 0.0, 0.2, 0.0), "z_dot: must be a number, got the bool"),
])
def test_a_refused_update_raises_and_changes_nothing(args, message):
    ctl = suspension.Controller("skyhook", rate_limit=1e5)
    ctl.update(1e-3, 0.1, 0.0, 0.2, 0.0)
    before = ctl.last
    with pytest.raises(ValueError, match=message):
        ctl.update(*args)
    assert ctl.last == before
    # The rate limit's memory is intact: the next good update moves at most 100 N·s/m.
    assert ctl.update(1e-3, 0.1, 0.0, -0.2, 0.0) == before - 100.0


def test_a_controller_pickles_with_its_spec_and_mid_run_state():
    """pickle and copy rebuild a Controller from the core's ControllerSpec (the constructor's
    one check) and its last coefficient: a copy made mid-run, rate-limited, continues exactly
    as the original (tolerance none: the same arithmetic)."""
    import copy
    import pickle

    c = suspension.Controller("hybrid", gain=2500.0, alpha=0.25, c1_min=400.0, rate_limit=1e5)
    fresh = pickle.loads(pickle.dumps(c))
    assert fresh.last is None and repr(fresh) == repr(c)
    steps = [(1e-3, 0.1 * (-1) ** k, -0.05, 0.2 * (-1) ** (k // 2), 1.0) for k in range(12)]
    for args in steps[:5]:
        c.update(*args)
    for clone in (pickle.loads(pickle.dumps(c)), copy.deepcopy(c), copy.copy(c)):
        assert clone.last == c.last and clone.law == "hybrid"
        assert clone.bounds == c.bounds and clone.rate_limit == c.rate_limit
        original = copy.deepcopy(c)
        got = [clone.update(*a) for a in steps[5:]]
        want = [original.update(*a) for a in steps[5:]]
        assert got == want
        # The rate limit acts on the copy: some step is limited to 100 N·s/m per ms.
        assert any(abs(b - a) == pytest.approx(100.0) for a, b in zip(got, got[1:]))
    # A state outside the bounds is refused by the core's check and changes nothing.
    before = c.last
    with pytest.raises(ValueError, match="outside the bounds"):
        c.__setstate__(1e9)
    assert c.last == before
