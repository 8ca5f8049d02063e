"""Speedup of suspension.dask.sweep on two workers against one (prints the figures).

    python python/benches/dask_speedup.py [cases] [repeats]

Each worker is one process with one thread and RAYON_NUM_THREADS=1 (the core's sweep then runs
on one core per worker), so the ratio is the cluster's, not rayon's. Cases: Table 1's car on
class C roads at 20 m/s, 20 s at 1 ms with the slack tyre, one seed per case (no shared
roads). Wall-clock times: the best and the spread of `repeats` runs, after one warm-up run.
"""

import sys
import time

from distributed import Client, LocalCluster

import suspension
import suspension.dask


def timed(n_workers, cases, repeats):
    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                      dashboard_address=None, env={"RAYON_NUM_THREADS": "1"}) as cluster, \
            Client(cluster) as client:
        rows = suspension.dask.sweep(client, cases)  # warm-up: imports on the workers
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            again = suspension.dask.sweep(client, cases)
            times.append(time.perf_counter() - start)
            assert again == rows
        return times, rows


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 16
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    cases = [{"seed": s} for s in range(1, n + 1)]
    one, rows1 = timed(1, cases, repeats)
    two, rows2 = timed(2, cases, repeats)
    assert rows1 == rows2
    print(f"{n} cases, {repeats} repeats")
    print(f"1 worker : best {min(one):.2f} s, spread {min(one):.2f}-{max(one):.2f} s")
    print(f"2 workers: best {min(two):.2f} s, spread {min(two):.2f}-{max(two):.2f} s")
    print(f"speedup (best/best): {min(one) / min(two):.2f}")


if __name__ == "__main__":
    main()
