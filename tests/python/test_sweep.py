"""`suspension sweep --parquet`: the Parquet file, read with pyarrow, holds what the CSV holds.

Needs `cargo build --release` (the default features include `parquet`). SUSPENSION_BIN
defaults to target/release/suspension under the repository root.

Tolerance: none. The CSV writes every double in shortest round-trip form and the Parquet file
stores the doubles themselves, so every value must be equal (measured: 0 differences); the
types are checked too (doubles, unsigned 64-bit integers, strings, booleans, nulls for empty
cells).
"""

import csv
import os
import subprocess
import tempfile
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SUSPENSION_BIN", ROOT / "target" / "release" / "suspension"))

INT_COLUMNS = {"case", "openings", "seed"}
TEXT_COLUMNS = {"class", "tire", "error", "controller", "damper_law"}
BOOL_COLUMNS = {"lift_off"}


def run_sweep(tmp, *args):
    out, parquet = Path(tmp) / "rows.csv", Path(tmp) / "rows.parquet"
    subprocess.run(
        [str(BIN), "sweep", *args, "--out", str(out), "--parquet", str(parquet)],
        check=True,
        capture_output=True,
    )
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:], pq.read_table(parquet)


def csv_value(name, text):
    if text == "":
        return None
    if name in INT_COLUMNS:
        return int(text)
    if name in TEXT_COLUMNS:
        return text
    if name in BOOL_COLUMNS:
        return {"true": True, "false": False}[text]
    return float(text)


def test_parquet_holds_the_csv_rows():
    with tempfile.TemporaryDirectory() as tmp:
        header, rows, table = run_sweep(
            tmp,
            "--openings", "2,10",
            "--class", "B..C",
            "--speed", "10..20:2",
            "--seeds", "1..2",
            "--t-end", "1",
        )
    assert table.column_names == header
    assert table.num_rows == len(rows) == 16
    for name in header:
        t = table.schema.field(name).type
        if name in INT_COLUMNS:
            assert t == pa.uint64(), (name, t)
        elif name in TEXT_COLUMNS:
            assert t in (pa.string(), pa.large_string()), (name, t)
        elif name in BOOL_COLUMNS:
            assert t == pa.bool_(), (name, t)
        else:
            assert t == pa.float64(), (name, t)
    columns = table.to_pydict()
    for i, row in enumerate(rows):
        for name, text in zip(header, row):
            assert columns[name][i] == csv_value(name, text), (i, name, text)
    # Every run ran (no error), the wheels flew on class C (slack tyre), and the figures differ.
    assert columns["error"] == [None] * 16
    assert all(0.0 < v for v in columns["wk_rms"])
    assert len(set(columns["wk_rms"])) == 16
    assert columns["case"] == list(range(16))
    assert columns["openings"] == [2] * 8 + [10] * 8


def test_a_refused_sweep_writes_no_file():
    with tempfile.TemporaryDirectory() as tmp:
        parquet = Path(tmp) / "rows.parquet"
        r = subprocess.run(
            [str(BIN), "sweep", "--m3", "0", "--parquet", str(parquet), "--out", str(Path(tmp) / "r.csv")],
            capture_output=True,
            text=True,
        )
        assert r.returncode != 0
        assert r.stderr.strip() == "error: --m3: must be positive, got 0"
        assert not any(Path(tmp).iterdir())
