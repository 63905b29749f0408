"""Benchmark: DSMC collisions per second per core, and the statistical error on T1/T2 vs wall time.

* Throughput: one replica (N = 10^4, one thread) of ``granhydro.dsmc.Simulation`` per case
  (3D/2D HCS via the Gaussian factor, 3D stochastic thermostat), median of repeats, compile
  time apart.  A fixed numpy workload (sort of 2^21 doubles + a 400 x 400 matrix product),
  timed in the same run, gives a machine-independent ratio: collisions per reference workload.
* Parallel replicas: ``run_homogeneous`` with 1 thread and with one thread per core.
* Error against wall time: ``run_homogeneous`` at a fixed mixture for growing collision budgets.

Writes benchmarks/dsmc.json and benchmarks/dsmc.png; the last printed line is
``collisions_per_second: N`` (3D HCS, per core, median).  Not a timed test.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import time

import numpy as np

from granhydro.dsmc import Simulation, compile_kernels, run_homogeneous
from granhydro.kinetic import Mixture

ROOT = pathlib.Path(__file__).resolve().parents[1]


def numpy_reference(repeats: int = 5) -> float:
    """Median seconds of a fixed numpy workload (sort 2^21 doubles, one 400 x 400 matmul)."""
    rng = np.random.default_rng(0)
    x = rng.random(1 << 21)
    a = rng.random((400, 400))
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        np.sort(x)
        a @ a
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def throughput(mix: Mixture, thermostat: str, particles: int, collisions: int, repeats: int) -> dict:
    sim = Simulation(mix, particles, thermostat=thermostat, seed=1)
    sim.run_chunks(5, collisions=particles)  # warm up (and leave the Maxwellian start)
    rates = []
    for _ in range(repeats):
        done, t = 0, 0.0
        while done < collisions:
            t0 = time.perf_counter()
            sim.run_chunks(1, collisions=particles)
            t += time.perf_counter() - t0
            done += particles
        rates.append(done / t)
    return {"thermostat": thermostat, "dim": mix.dim, "particles": particles, "collisions": collisions,
            "rates": rates, "collisions_per_second": float(np.median(rates)),
            "acceptance": sim.collisions / sim.candidates}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small budgets (a smoke run)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "benchmarks"))
    a = ap.parse_args(argv)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    compile_s = compile_kernels()
    ref = numpy_reference()
    mix3 = Mixture.create(dim=3, mass_ratio=2.0, size_ratio=1.2, alpha=0.85, x_1=0.4)
    mix2 = Mixture.create(dim=2, mass_ratio=2.0, size_ratio=1.2, alpha=0.85, x_1=0.4)
    coll = 200_000 if a.quick else 2_000_000
    cases = [throughput(mix3, "gaussian", 10_000, coll, a.repeats),
             throughput(mix2, "gaussian", 10_000, coll, a.repeats),
             throughput(mix3, "stochastic", 10_000, coll, a.repeats)]
    ncores = os.cpu_count() or 1
    par_budget = 1e6 if a.quick else 1e7
    parallel = {}
    for th in sorted({1, ncores}):
        r = run_homogeneous(mix3, "free", collisions=par_budget, replicas=max(2, ncores), threads=th, seed=3)
        parallel[str(th)] = {"wall_time_s": r.wall_time_s, "collisions_per_second": r.collisions_per_second}
    budgets = [2.5e5, 1e6] if a.quick else [2.5e5, 1e6, 4e6, 1.6e7]
    err_rows = []
    for b in budgets:
        r = run_homogeneous(mix3, "free", collisions=b, seed=5)
        err_rows.append({"collisions": r.collisions, "wall_time_s": r.wall_time_s,
                         "temperature_ratio": r.temperature_ratio,
                         "temperature_ratio_error": r.temperature_ratio_error,
                         "relative_error": r.temperature_ratio_error / r.temperature_ratio})
    head = cases[0]["collisions_per_second"]
    rec = {"compile_time_s": compile_s, "numpy_reference_s": ref,
           "collisions_per_numpy_reference": head * ref,
           "throughput": cases, "parallel": parallel,
           "parallel_speedup": (parallel[str(ncores)]["collisions_per_second"] / parallel["1"]["collisions_per_second"]
                                if ncores > 1 else 1.0),
           "error_vs_time": err_rows, "mixture": mix3.as_dict(), "cores": ncores,
           "collisions_per_second": head, "machine": platform.platform(), "python": platform.python_version(),
           "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}
    (out / "dsmc.json").write_text(json.dumps(rec, indent=2))
    plot(rec, out / "dsmc.png")
    for c in cases:
        print(f"d={c['dim']} {c['thermostat']:<10} N={c['particles']}: {c['collisions_per_second']:.3g} collisions/s "
              f"per core (acceptance {c['acceptance']:.3f})")
    print(f"numpy reference workload {ref * 1e3:.1f} ms -> {head * ref:.3g} collisions per reference workload")
    print(f"parallel replicas: {rec['parallel_speedup']:.2f}x with {ncores} threads; compile {compile_s:.2f} s")
    for r in err_rows:
        print(f"  {r['collisions']:.3g} collisions, {r['wall_time_s']:.2f} s: SE(T1/T2)/(T1/T2) = {r['relative_error']:.2e}")
    print(f"wrote {out / 'dsmc.json'} and {out / 'dsmc.png'}")
    print(f"collisions_per_second: {head:.0f}")


def plot(rec: dict, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    labels = [f"d={c['dim']} {c['thermostat']}" for c in rec["throughput"]]
    a1.bar(labels, [c["collisions_per_second"] for c in rec["throughput"]], color=["C0", "C1", "C2"])
    a1.axhline(1e7, color="k", ls=":", lw=0.8, label="target 1e7 per core")
    a1.set_ylabel("collisions per second (one core, median)")
    a1.set_title(f"DSMC throughput (numpy reference {rec['numpy_reference_s'] * 1e3:.0f} ms)", fontsize=9)
    a1.legend(fontsize=8)
    rows = rec["error_vs_time"]
    t = np.array([r["wall_time_s"] for r in rows])
    e = np.array([r["relative_error"] for r in rows])
    a2.loglog(t, e, "o-", label="jackknife SE of T1/T2 (relative)")
    a2.loglog(t, e[0] * np.sqrt(t[0] / t), "k:", lw=0.8, label=r"$\propto t^{-1/2}$")
    a2.axhline(3e-3, color="C3", ls="--", lw=0.8, label="0.3 %")
    a2.set_xlabel("wall time [s] (all cores)")
    a2.set_ylabel("relative standard error")
    a2.set_title("statistical error on T1/T2 vs wall time", fontsize=9)
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
