"""Benchmark: all first-Sonine coefficients (temperature-ratio solve included) over random points.

Writes benchmarks/kinetic.json and prints its headline figure as the last line,
``points_per_second: N`` (median of repeats).  Not a timed test.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import platform
import time

import numpy as np

from granhydro.kinetic import Mixture, transport_coefficients


def sample(n: int, dim: int, rng: np.random.Generator) -> Mixture:
    return Mixture(
        dim,
        np.exp(rng.uniform(np.log(0.1), np.log(10.0), n)),
        np.exp(rng.uniform(np.log(0.3), np.log(3.0), n)),
        rng.uniform(0.5, 1.0, n),
        rng.uniform(0.5, 1.0, n),
        rng.uniform(0.5, 1.0, n),
        rng.uniform(0.0, 1.0, n),
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--chunk", type=int, default=100_000, help="points per vectorised call (cache-friendly)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--driving", default="free")
    ap.add_argument("--approximation", default="maxwellian")
    ap.add_argument("--backend", choices=["numba", "numpy"], default="numba")
    ap.add_argument("--out", default="benchmarks/kinetic.json")
    a = ap.parse_args(argv)
    rng = np.random.default_rng(1)
    mixes = [sample(min(a.chunk, a.points - k), a.dim, rng) for k in range(0, a.points, a.chunk)]
    t0 = time.perf_counter()
    transport_coefficients(mixes[0], a.driving, a.approximation, on_invalid="ignore", backend=a.backend)
    warmup = time.perf_counter() - t0  # includes numba compilation (or loading its disk cache)
    times = []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        for m in mixes:
            transport_coefficients(m, a.driving, a.approximation, on_invalid="ignore", backend=a.backend)
        times.append(time.perf_counter() - t0)
    med = float(np.median(times))
    rec = {"backend": a.backend, "warmup_s": warmup, "points": a.points, "chunk": a.chunk, "dim": a.dim, "driving": a.driving,
           "approximation": a.approximation, "times_s": times, "median_s": med,
           "points_per_second": a.points / med, "machine": platform.platform(), "python": platform.python_version()}
    out = pathlib.Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rec, indent=2))
    from plot_benchmarks import plot_kinetic_folder  # scripts/ is on sys.path when the script runs
    plot_kinetic_folder(out.parent)  # kinetic.png from every kinetic*.json there
    print(f"{a.backend}: warm-up {warmup:.2f} s; median {med:.3f} s for {a.points} points "
          f"({a.driving}, {a.approximation}, d={a.dim})")
    print(f"points_per_second: {a.points / med:.0f}")


if __name__ == "__main__":
    main()
