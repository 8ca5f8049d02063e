"""Baseline for the study's cost: one 10 s, 1 kHz CS step run with scipy's LSODA.

Run with a Python that has scipy (not a test dependency):
    .venv/bin/pip install scipy && .venv/bin/python scripts/bench-lsoda.py
Compare with `time target/release/suspension study --out /tmp/st` in the same session.
The equations are eqs. (1)-(3) with Table 1 and c1 at 2 openings, shifted state q = s - e*x.
"""
import time

import numpy as np
from scipy.integrate import solve_ivp

m1, m2, m3, k1, k2, k3, c1, c2 = 200, 12, 1, 5190, 49050, 365600, 2239.2128, 100
A = np.array([
    [0, 1, 0, 0, 0, 0],
    [-(k1 + k2) / m1, 0, k2 / m1, 0, k1 / m1, 0],
    [0, 0, 0, 1, 0, 0],
    [k2 / m3, 0, -k2 / m3, -c1 / m3, 0, c1 / m3],
    [0, 0, 0, 0, 0, 1],
    [k1 / m2, 0, 0, c1 / m2, -(k1 + k3) / m2, -(c1 + c2) / m2],
])
b = np.array([0, 0, 0, 0, 0, k3 / m2])
e = np.array([0, 0, 0, 0, 0, c2 / m2])
x = 0.01
b_shifted = A @ e + b
t_eval = np.arange(0, 10.0005, 1e-3)

for rtol, atol in [(1e-6, 1e-9), (1e-9, 1e-12)]:
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        sol = solve_ivp(lambda t, q: A @ q + b_shifted * x, (0, 10), -e * x, method="LSODA",
                        t_eval=t_eval, rtol=rtol, atol=atol)
        times.append(time.perf_counter() - t0)
    assert sol.success
    print(f"LSODA rtol {rtol:g}: " + ", ".join(f"{t:.3f} s" for t in times))
