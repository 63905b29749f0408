"""Machine-speed reference workloads shared by the ``scripts/bench_*.py`` benchmarks.

Each benchmark stores the seconds of a fixed numpy workload timed in the same run, so a reader can
compare runs made at different machine loads.  Two workloads are in use; each keeps its own name,
because the stored ``numpy_reference_s`` of a benchmark file is only comparable with the same workload.
"""

from __future__ import annotations

import statistics
import time

import numpy as np


def reference_solve_fft(repeats: int = 5) -> float:
    """Median seconds of 10 x (one 300 x 300 solve, one 256 x 256 FFT) (bench_first_result, bench_growth_1d)."""
    rng = np.random.default_rng(0)
    a, f = rng.standard_normal((300, 300)), rng.standard_normal((256, 256))
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(10):
            np.linalg.solve(a, a)
            np.fft.fft2(f)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def reference_sort_matmul(repeats: int = 5) -> float:
    """Median seconds of (sort 2^21 doubles, one 400 x 400 matmul) (bench_cases, bench_dsmc)."""
    rng = np.random.default_rng(0)
    x, a = rng.random(1 << 21), rng.random((400, 400))
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        np.sort(x)
        a @ a
        times.append(time.perf_counter() - t0)
    return float(np.median(times))
