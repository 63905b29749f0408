"""Throughput of the spatial DSMC (granhydro.dsmc.spatial): column and periodic-box workloads, 1 and 2 threads.

Writes benchmarks/dsmc_spatial.json and benchmarks/dsmc_spatial.png.  Collisions per second include
everything a step does (streaming with gravity and exact wall hits, the counting sort, per-cell
collisions, the stochastic kicks, sampling every 4 steps).  The machine may be shared: every timing is
also given relative to a fixed numpy reference workload timed in the same run (``reference_s``), so
runs on different loads compare through ``collisions_per_reference``.

    PYTHONPATH=src python scripts/bench_dsmc_spatial.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from granhydro.dsmc.spatial import KICKS as KICKS_ID
from granhydro.dsmc.spatial import SpatialDSMC, compile_spatial_kernels

ROOT = pathlib.Path(__file__).resolve().parents[1]


def reference_workload() -> float:
    """Fixed numpy work (sort + elementwise + reduction on 2e6 doubles, 5 times); seconds, best of 3."""
    rng = np.random.default_rng(0)
    x = rng.random(2_000_000)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(5):
            y = np.sort(x)
            z = np.sqrt(y * y + 1.0)
            float(z.sum())
        best = min(best, time.perf_counter() - t0)
    return best


def column(seed=0, particles=20_000, cells=300):
    """3D column of the column_driven mixture (m1/m2 = 4, sigma1/sigma2 = 1.5, alpha = 0.7), K ~ 15, stochastic."""
    sim = SpatialDSMC([4.0, 1.0], [1.5, 1.0], np.full((2, 2), 0.7), 3, [int(0.3 * particles), particles - int(0.3 * particles)],
                      1.0, cells, 10.0 / particles, boundaries=("diffuse", "diffuse"), wall_temperatures=(1.0, 0.5),
                      acceleration=-1.0, driving="stochastic", seed=seed)
    sim.init_profile([0.0, 1.0], [[1.6, 0.4], [1.4, 0.6]], [1.0, 0.5])
    return sim, 0.0015


def box(seed=0, particles=20_000, cells=200):
    """3D periodic box, one species, alpha = 0.8, free cooling in the scaled frame, 100 mean free paths."""
    L = 100.0
    sim = SpatialDSMC([1.0], [1.0], [[0.8]], 3, [particles], L, cells, L / particles, boundaries=("periodic", "periodic"),
                      scaled=True, seed=seed)
    sim.init_profile([0.0, L], [[1.0, 1.0]], [1.0])
    sim.remove_drift()
    return sim, 0.05


def timed(make, steps, seed=0):
    sim, dt = make(seed)
    sim.run(20, dt, 4)  # warm (and away from the start)
    c0 = sim.collisions
    t0 = time.perf_counter()
    sim.run(steps, dt, 4)
    w = time.perf_counter() - t0
    c = sim.collisions - c0
    return {"collisions": c, "wall_s": w, "collisions_per_second": c / w, "particles": sim.n_particles,
            "cells": sim.n_cells, "steps": steps, "collisions_per_particle_per_step": c / steps / sim.n_particles,
            "acceptance": None}


def profile(make, steps, sample_every=4, seed=0) -> dict:
    """Where a step's time goes: the phases of ``_spatial_kernel.run_steps`` called one by one from Python.

    Same kernels, same order as run_steps (stream, cell sort, collisions, driving, sampling); each phase
    is timed in thread CPU time around its compiled call (call overhead ~1 us per phase and step is
    included, under 2 % here).  Returns ns per particle-step per phase and their sum, beside the
    run_steps time per particle-step of the same state."""
    import granhydro.dsmc._spatial_kernel as SK

    sim, dt = make(seed)
    sim.run(20, dt, sample_every)
    n = sim.n_particles
    pos, vel, spec = sim.pos, sim.vel, sim.spec
    pos2, vel2, spec2, key, fill, vmax2, closs, buf = SK.step_buffers(n, sim.n_species, sim.n_cells)
    acc = np.zeros_like(sim.acc)
    t = dict.fromkeys(("stream", "sort", "collide", "drive", "sample"), 0.0)
    s = sim.sc[SK.SCALE]
    rescale = 1.0
    clock = time.thread_time
    for step in range(steps):
        acc_eff = sim.accel / (s * s)
        t0 = clock()
        sim.cs[:] = 0
        e_u = SK.stream(pos, vel, spec, sim.masses, acc_eff, sim.length, sim.bc, sim.sdev, sim.dim, dt, s, rescale,
                        sim.rng_state, sim.cnt, sim.wall, sim.n_species, sim.n_cells, key, sim.cs)
        t1 = clock()
        SK.sort_cells(pos, vel, spec, key, pos2, vel2, spec2, sim.cs, fill, vmax2)
        pos, pos2, vel, vel2, spec, spec2 = pos2, pos, vel2, vel, spec2, spec
        t2 = clock()
        loss = SK.collide_cells(vel, sim.cs, sim.n_species, sim.n_cells, sim.pa, sim.pb, sim.pref, sim.alpha_p,
                                sim.mua, sim.mub, sim.mred, sim.dim, dt, sim.rng_state, vmax2, sim.cnt,
                                sim.pair_cnt, closs, sim._work)
        t3 = clock()
        if sim.driving == "stochastic":
            loss -= SK.drive_cells(vel, spec, sim.cs, sim.n_species, sim.n_cells, sim.masses, sim.dim,
                                   KICKS_ID[sim.kicks], sim.rng_state, closs, buf, sim.sc, sim.cnt)
        t4 = clock()
        if sim.scaled and e_u - loss > 0.0:
            rescale = np.sqrt(sim.sc[SK.E_REF] / (e_u - loss))
            s /= rescale
            sim.sc[SK.SCALE] = s
        if (step + 1) % sample_every == 0:
            SK.sample_cells(pos, vel, sim.cs, sim.n_species, sim.n_cells, rescale if sim.scaled else 1.0, acc)
        t5 = clock()
        for key_, a, b in (("stream", t0, t1), ("sort", t1, t2), ("collide", t2, t3), ("drive", t3, t4),
                           ("sample", t4, t5)):
            t[key_] += b - a
    ns = {k: 1e9 * v / (steps * n) for k, v in t.items()}
    sim2, dt = make(seed)
    sim2.run(20, dt, sample_every)
    t0 = time.thread_time()
    c0 = sim2.collisions
    sim2.run(steps, dt, sample_every)
    whole = time.thread_time() - t0
    return {"ns_per_particle_step": ns, "sum_of_phases_ns": sum(ns.values()),
            "run_steps_ns_per_particle_step": 1e9 * whole / (steps * n),
            "collisions_per_particle_per_step": (sim2.collisions - c0) / (steps * n),
            "note": "phases called one by one from Python (thread CPU time around each compiled call); "
                    "sample every %d steps" % sample_every}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    steps = 200 if a.quick else 1000
    compile_s = compile_spatial_kernels()
    ref = reference_workload()
    out = {"machine": {"cpus": os.cpu_count(), "platform": platform.platform(),
                       "load_average_start": list(os.getloadavg())},
           "compile_s": compile_s, "reference_s": ref,
           "reference": "numpy: 5 x (sort 2e6 doubles, sqrt(y^2 + 1), sum), best of 3", "workloads": {}}
    for name, make in (("column_3d_stochastic", column), ("box_3d_hcs_scaled", box)):
        single = timed(make, steps)
        with ThreadPoolExecutor(max_workers=2) as ex:
            t0 = time.perf_counter()
            pair = list(ex.map(lambda s: timed(make, steps, s), (1, 2)))
            wall2 = time.perf_counter() - t0
        c2 = sum(p["collisions"] for p in pair)
        rec = {"single": single, "two_threads": {"collisions": c2, "wall_s": wall2, "collisions_per_second": c2 / wall2},
               "parallel_efficiency": (c2 / wall2) / (2.0 * single["collisions_per_second"]),
               "collisions_per_second_per_core": single["collisions_per_second"],
               "collisions_per_reference": single["collisions_per_second"] * ref}
        rec["profile"] = profile(make, steps)
        out["workloads"][name] = rec
        print(f"{name}: {single['collisions_per_second']:.3g} coll/s on one thread, {c2 / wall2:.3g} on two "
              f"(efficiency {rec['parallel_efficiency']:.2f}); {single['collisions_per_particle_per_step']:.3f} "
              f"collisions per particle per step")
    out["machine"]["load_average_end"] = list(os.getloadavg())
    out["target"] = {"collisions_per_second_per_core": 5e6, "issue": "16 part 5"}
    (ROOT / "benchmarks").mkdir(exist_ok=True)
    (ROOT / "benchmarks" / "dsmc_spatial.json").write_text(json.dumps(out, indent=2))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 3.8))
    names = list(out["workloads"])
    x = np.arange(len(names))
    one = [out["workloads"][n]["single"]["collisions_per_second"] for n in names]
    two = [out["workloads"][n]["two_threads"]["collisions_per_second"] for n in names]
    ax.bar(x - 0.18, one, 0.36, label="1 thread")
    ax.bar(x + 0.18, two, 0.36, label="2 threads (2 replicas)")
    ax.axhline(5e6, color="k", ls="--", lw=1, label="target per core (issue 16)")
    ax.set_xticks(x, names)
    ax.set_ylabel("collisions per second (all step work included)")
    ax.set_title(f"spatial DSMC; load average {out['machine']['load_average_start'][0]:.1f} on {os.cpu_count()} cpus",
                 fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(ROOT / "benchmarks" / "dsmc_spatial.png", dpi=110)
    print(f"wrote benchmarks/dsmc_spatial.json (reference workload {ref:.3f} s)")


if __name__ == "__main__":
    main()
