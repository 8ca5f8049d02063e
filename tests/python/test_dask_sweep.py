"""`suspension.sweep` and `suspension.dask.sweep` (the Python package's sweeps).

- The serial sweep equals the CLI's `suspension sweep` CSV cell by cell (the CLI writes every
  double in shortest round-trip form): tolerance none, the same core computes both.
- `suspension.dask.sweep` on a LocalCluster of two worker processes (started here) returns the
  serial sweep's rows bit for bit (every float compared by its bits): each row is computed by
  one thread exactly as the serial sweep computes it, whichever worker and piece it lands in.
- Refused cases raise ValueError before any work (nothing is sent to the cluster).

Needs the package installed (`pip install ./python`), `distributed`, and the CLI built
(`cargo build --release`); SUSPENSION_BIN defaults to target/release/suspension.
"""

import csv
import math
import os
import subprocess
import struct
from pathlib import Path

import numpy as np
import pytest

import suspension
import suspension.dask

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SUSPENSION_BIN", ROOT / "target" / "release" / "suspension"))
INT_COLUMNS = {"case", "openings", "seed"}
TEXT_COLUMNS = {"class", "tire", "error", "controller", "damper_law"}

# The grid of the CLI call below, in its documented order (k2, m3, damper, damper_scale,
# class, speed, seed; the last fastest). 2 s runs keep the test short.
K2S, OPENINGS, SEEDS = [30000.0, 49050.0], [2, 10], [1, 2]
CASES = [{"k2": k2, "damper": {"openings": n}, "seed": s, "t_end": 2.0}
         for k2 in K2S for n in OPENINGS for s in SEEDS]


def _bits(row):
    # Every float by its bits (so −0.0 ≠ 0.0 and NaN = NaN of the same bits), the rest as is.
    return {k: ("f", struct.pack("<d", v)) if isinstance(v, float) else v for k, v in row.items()}


def test_serial_sweep_equals_the_cli_csv(tmp_path):
    # Tolerance: none (shortest round-trip CSV of the same core computation).
    if not BIN.exists():
        pytest.fail(f"{BIN} missing: cargo build --release first")
    out = tmp_path / "rows.csv"
    subprocess.run([str(BIN), "sweep", "--k2", "30000,49050", "--openings", "2,10",
                    "--seeds", "1,2", "--t-end", "2", "--out", str(out)],
                   check=True, capture_output=True)
    with open(out, newline="") as f:
        table = list(csv.DictReader(f))
    rows = suspension.sweep(CASES)
    assert len(rows) == len(table) == 8
    assert all(list(r) == suspension.SWEEP_COLUMNS for r in rows)
    for row, cli in zip(rows, table):
        assert list(cli) == suspension.SWEEP_COLUMNS
        for name, cell in cli.items():
            v = row[name]
            if cell == "":
                assert v is None, name
            elif name in INT_COLUMNS:
                assert v == int(cell), name
            elif name in TEXT_COLUMNS:
                assert v == cell, name
            elif name == "lift_off":
                assert v is (cell == "true"), name
            else:
                assert struct.pack("<d", v) == struct.pack("<d", float(cell)), (name, v, cell)
    # The cases really differ (a binding that dropped k2, the damper or the seed would fail).
    assert len({r["wk_rms"] for r in rows}) == 8


@pytest.mark.parametrize("cases, message", [
    ([{"k2": math.nan}], "case 0: k2: must be a finite number, got nan"),
    ([{}, {"speed": math.inf}], "case 1: speed: must be a finite number, got inf"),
    ([{}, {}, {"base": {"m1": -math.inf}}], "case 2: base.m1: must be a finite number"),
    ([{"damper": {"c1": np.float64("nan")}}], "case 0: damper.c1: must be a finite number"),
    ([{"damper": {"c1": True}}], "case 0: .*boolean"),
    ([{"k2": True}], "case 0: .*boolean"),
    ("k2", "cases: must be a list of dicts, got str"),
    ({"k2": 1.0}, "cases: must be a list of dicts, got dict"),
    (5, "cases: must be a list of dicts, got int"),
    ([{"k2": 1e308}], "case 0: k2"),
    ([{}, {"dt": -1e-3}], "case 1: dt"),
    ([{"t_end": 1e308}], "case 0: t_end"),
    ([{"damper": {"openings": 3}}], "case 0: openings"),
    ([{"damper": {"c1": -5.0}}], "case 0: c1"),
    ([{"damper_scale": -1.0}], "damper_scale"),
    ([{"class": "Z"}], "class `Z`"),
    ([{"stiffness": 1.0}], "unknown field `stiffness`"),
    ([{"base": {"m1": 0.0}}], "m1"),
    ([{"base": {"k2": 1.0}}], "unknown field `k2`"),
    ([{"seed": "one"}], "case 0"),
    ([5], "case 0: must be a dict"),
    ([{"k2": object()}], "case 0: object is not a number"),
    ([{"t_end": 1e4, "dt": 1e-4}], "case 0: t_end: .* more than"),
    ([{"t_end": 1e3, "dt": 1e-4}] * 101, "steps in all, more than"),
])
def test_refused_cases_raise_value_error(cases, message):
    with pytest.raises(ValueError, match=message):
        suspension.sweep(cases)
    with pytest.raises(ValueError, match=message):
        suspension.check_cases(cases)


def test_no_cases_is_an_empty_sweep():
    # Documented: an empty sweep is an empty table (no rows), not an error; as for Dask.
    assert suspension.sweep([]) == []
    assert suspension.check_cases([]) == []
    assert suspension.sweep(iter([])) == []


def test_numpy_values_and_defaults():
    # numpy scalars are plain numbers; left-out fields take SweepCase::table_1()'s values.
    (full,) = suspension.check_cases([{"k2": np.float64(3e4), "seed": np.int64(7)}])
    assert full["k2"] == 3e4 and full["seed"] == 7
    assert full["damper"] == {"openings": 2} and full["class"] == "C" and full["speed"] == 20.0
    assert full["base"]["m1"] == 200.0 and full["slack_tire"] is True


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.mark.parametrize("pieces", [None, 1, 3, 8])
def test_dask_sweep_equals_the_serial_sweep_bit_for_bit(client, pieces):
    # Tolerance: none (every float compared by its bits).
    assert len(client.scheduler_info()["workers"]) == 2
    serial = suspension.sweep(CASES)
    rows = suspension.dask.sweep(client, CASES, pieces=pieces)
    assert [_bits(r) for r in rows] == [_bits(r) for r in serial]


class _NoClient:
    """Stands in for a Client and fails on any use: a refusal must come before any."""

    def __getattr__(self, name):
        raise AssertionError(f"client.{name} used before the cases were checked")


def test_dask_sweep_refuses_before_sending_work():
    with pytest.raises(ValueError, match="case 1: dt"):
        suspension.dask.sweep(_NoClient(), [{}, {"dt": -1.0}])
    with pytest.raises(ValueError, match="case 0: k2: must be a finite number"):
        suspension.dask.sweep(_NoClient(), [{"k2": math.nan}])
    with pytest.raises(ValueError, match="pieces"):
        suspension.dask.sweep(_NoClient(), CASES, pieces=0)
    assert suspension.dask.sweep(_NoClient(), []) == []


class _Cases:
    """Cases that fail if read: `pieces` must be checked before them."""

    def __iter__(self):
        raise AssertionError("cases read before pieces was checked")


@pytest.mark.parametrize("pieces", [0, -1, 1.5, True, "2", math.nan])
def test_dask_sweep_checks_pieces_first(pieces):
    with pytest.raises(ValueError, match="pieces: must be a whole number"):
        suspension.dask.sweep(_NoClient(), _Cases(), pieces=pieces)
    # Before the cases' own refusal, too.
    with pytest.raises(ValueError, match="pieces"):
        suspension.dask.sweep(_NoClient(), [{"k2": math.nan}], pieces=pieces)


def test_a_damper_table_case_parses_and_equals_the_cli(tmp_path):
    """A case with a damper table (the parameter file's `law = "table"`) parses in Python,
    its forces scaled by damper_scale on the nonlinear car (bonded tyre), and gives the CLI's
    `sweep --params FILE --tire bonded --damper-scale ...` rows (tolerance none: the same core
    computation, CSV in shortest round-trip form). Table + slack tyre is refused before any
    work, naming why."""
    velocity, force = [-1.5, -0.3, 0.0, 0.3, 1.5], [-1900.0, -700.0, 0.0, 300.0, 1100.0]
    params = tmp_path / "table.toml"
    params.write_text(f"[changing_stiffness.damper]\nlaw = \"table\"\n"
                      f"velocity = {velocity}\nforce = {force}\n")
    out = tmp_path / "rows.csv"
    subprocess.run([str(BIN), "sweep", "--params", str(params), "--tire", "bonded",
                    "--damper-scale", "0.5,2", "--t-end", "0.5", "--out", str(out)],
                   check=True, capture_output=True)
    with open(out, newline="") as f:
        table = list(csv.DictReader(f))
    cases = [{"damper_table": {"velocity": velocity, "force": force}, "damper_scale": s,
              "slack_tire": False, "t_end": 0.5} for s in (0.5, 2.0)]
    checked = suspension.check_cases(cases)
    assert checked[1]["damper_table"] == {"velocity": velocity, "force": force}
    rows = suspension.sweep(cases)
    assert len(rows) == len(table) == 2
    for row, cli in zip(rows, table):
        assert row["damper_law"] == "table" and row["c1"] is None and row["openings"] is None
        for name, cell in cli.items():
            want = None if cell == "" else (
                int(cell) if name in INT_COLUMNS else cell if name in TEXT_COLUMNS
                else {"true": True, "false": False}[cell] if name == "lift_off" else float(cell))
            assert row[name] == want, name
    assert rows[0]["travel_rms"] != rows[1]["travel_rms"]
    with pytest.raises(ValueError, match="no slack tyre"):
        suspension.check_cases([{"damper_table": {"velocity": velocity, "force": force}}])
