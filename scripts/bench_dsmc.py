"""Benchmark: DSMC collisions per second per core for the homogeneous gas, the column and the periodic box.

One run measures the three workloads of issue 16 part 5 against one numpy reference workload timed in
the same run (so runs at different machine loads compare through ``collisions_per_numpy_reference``):

* Homogeneous engine (``granhydro.dsmc.Simulation``, N = 10^4, one thread): 3D/2D HCS via the
  Gaussian factor, 3D stochastic thermostat, 3D tracers + positions; median of repeats, each rate in
  wall time and in the thread's CPU time (``time.thread_time``, the per-core figure on a shared
  machine).  Same-run reference: the frozen issue-9 kernel (``scripts/_dsmc_kernel_issue9.py``) runs
  interleaved with the engine on a twin store, so its speed-up does not depend on the load.
* Spatial core (``granhydro.dsmc.spatial.SpatialDSMC``): the 3D column (gravity, two diffuse walls,
  locally balanced stochastic thermostat) and the 3D periodic HCS box (scaled frame), N = 2 x 10^4.
  Collisions/s include everything a step does (streaming, walls, the cell sort, collisions, kicks,
  sampling every 4 steps); best of 3 stretches in thread CPU time, and a per-phase profile in ns per
  particle-step (the phases called one by one).
* Parallel replicas: homogeneous (``run_homogeneous``, 4 replicas) and spatial (2 replicas) with one
  thread and with one thread per core (the kernels are ``nogil``): speed-up and parallel efficiency =
  speed-up/cores.
* Compile time of every DSMC kernel on an empty numba cache (``NUMBA_CACHE_DIR`` a fresh temporary
  folder, in a child process), apart from stepping; and the load from the disk cache.
* Error against wall time: ``run_homogeneous`` at a fixed mixture for growing collision budgets.

The load average is recorded at start and end.  Writes benchmarks/dsmc.json and benchmarks/dsmc.png;
the last printed line is ``collisions_per_second: N`` (3D HCS, per core CPU time, median).  Not a timed test.

    PYTHONPATH=src python scripts/bench_dsmc.py [--quick] [--skip-error] [--skip-cold-compile]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from granhydro.dsmc import Simulation, compile_kernels, run_homogeneous
from granhydro.dsmc.spatial import KICKS as KICKS_ID
from granhydro.dsmc.spatial import SpatialDSMC, compile_spatial_kernels
from granhydro.kinetic import Mixture

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))  # scripts/_bench.py, also when a test imports this file
from _bench import reference_sort_matmul as numpy_reference  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))  # the frozen reference kernel




def _reference_chunk(sim: Simulation, particles: int) -> None:
    """One chunk of the frozen issue-9 kernel (scripts/_dsmc_kernel_issue9.py) on the same store."""
    import _dsmc_kernel_issue9 as ref

    sp = sim._sp
    ref.advance(sim.vel, sim.pos, sim.tlast, sim.ilast, sim.jlast, sim.spec, sim.off, sp.mass, sp.passive, sim.pa,
                sim.pb, sim.pref, sim.alpha, sim.mua, sim.mub, sim.mred, sim.vmax, sim.accel, sim.xi2, sim.dim,
                sim.mode, sim.stream, sim.track, sim.rng_state, sim.sc, sim.cnt, np.inf, np.int64(particles))
    if sim.mode != 0:
        sim.sync()
        sim._remove_drift()
    sim.refresh()


def throughput(mix: Mixture, thermostat: str, particles: int, collisions: int, repeats: int, label: str = "",
               **kw) -> dict:
    """Collisions/s of the engine and, interleaved on a twin store, of the frozen issue-9 kernel."""
    sim = Simulation(mix, particles, thermostat=thermostat, seed=1, **kw)
    old = Simulation(mix, particles, thermostat=thermostat, seed=1, **kw)
    sim.run_chunks(5, collisions=particles)  # warm up (and leave the Maxwellian start)
    for _ in range(5):
        _reference_chunk(old, particles)
    rates, cpu_rates, ref_rates, pair_ratios = [], [], [], []
    for _ in range(repeats):
        # chunk by chunk, alternating with the reference kernel: both see the same machine load
        done, t, tc, tr = 0, 0.0, 0.0, 0.0
        while done < collisions:
            t0, c0 = time.perf_counter(), time.thread_time()
            sim.run_chunks(1, collisions=particles)
            c1 = time.thread_time()
            t += time.perf_counter() - t0
            _reference_chunk(old, particles)
            c2 = time.thread_time()
            tc += c1 - c0
            tr += c2 - c1
            pair_ratios.append((c2 - c1) / max(c1 - c0, 1e-12))
            done += particles
        rates.append(done / t)
        cpu_rates.append(done / tc)
        ref_rates.append(done / tr)
    return {"workload": label or f"d={mix.dim} {thermostat}", "thermostat": thermostat, "dim": mix.dim,
            "particles": particles, "collisions": collisions, "rates_wall": rates, "rates_cpu": cpu_rates,
            "collisions_per_second_wall": float(np.median(rates)),
            "collisions_per_second": float(np.median(cpu_rates)),
            "issue9_kernel_collisions_per_second": float(np.median(ref_rates)),
            "speedup_vs_issue9_kernel": float(np.median(pair_ratios)),  # median over alternated chunk pairs
            "ns_per_candidate": 1e9 * sim.collisions / sim.candidates / float(np.median(cpu_rates)),
            "acceptance": sim.collisions / sim.candidates}


def column_numerics(particles_per_area: float = 10.0, **fixed) -> dict:
    """The column scene's automatic numerics (granhydro.dsmc.column.auto_numerics, its defaults) for
    :func:`column`'s starting profile: cells (dz <= lambda_min/3), particles (240 a cell, at most 60000) and
    dt = dt_per_collision/max nu, so the workload steps as a default run does; ``fixed`` overrides keys."""
    from granhydro.dsmc.column import DEFAULTS, auto_numerics

    z = np.linspace(0.0, 1.0, 101)
    s1, s2 = 1.6 - 1.2 * z, 1.4 - 0.8 * z  # the linear shapes of column()
    n1 = 0.3 * s1 / np.trapezoid(s1, z)
    n2 = 0.7 * s2 / np.trapezoid(s2, z)
    mix = Mixture.create(dim=3, mass_ratio=4.0, size_ratio=1.5, alpha=0.7, x_1=0.3)
    return auto_numerics(mix, particles_per_area, {"z": z, "n1": n1, "n2": n2, "T": 1.0 - 0.5 * z},
                         {**DEFAULTS, **fixed})


def column_dt(particles_per_area: float = 10.0) -> float:
    """The automatic dt of :func:`column_numerics` (dt_per_collision/max nu: the crossing guard on dz does not bind
    at these cell counts, so it is the same for the 270- and 300-cell workloads)."""
    return float(column_numerics(particles_per_area)["dt"])


def column(seed=0, particles=None, cells=None):
    """3D column of the column_driven mixture (m1/m2 = 4, sigma1/sigma2 = 1.5, alpha = 0.7), K ~ 15, stochastic,
    stepped at the column scene's automatic dt and kick split (:func:`column_dt`, DEFAULTS["split"]); particles
    and cells: the scene's automatic ones unless given (:func:`column_numerics`: 270 cells, 60000 particles;
    until session 10 the workload was 20000 particles in 300 cells, 67 a cell, now :func:`column_67`)."""
    from granhydro.dsmc.column import DEFAULTS

    num = column_numerics()
    particles = int(num["particles"]) if particles is None else particles
    cells = int(num["cells"]) if cells is None else cells
    sim = SpatialDSMC([4.0, 1.0], [1.5, 1.0], np.full((2, 2), 0.7), 3, [int(0.3 * particles), particles - int(0.3 * particles)],
                      1.0, cells, 10.0 / particles, boundaries=("diffuse", "diffuse"), wall_temperatures=(1.0, 0.5),
                      acceleration=-1.0, driving="stochastic", split=DEFAULTS["split"], seed=seed)
    sim.init_profile([0.0, 1.0], [[1.6, 0.4], [1.4, 0.6]], [1.0, 0.5])
    return sim, float(num["dt"])


def column_67(seed=0):
    """The column workload of sessions 8-10: 20000 particles in 300 cells (67 a cell), kept for continuity."""
    return column(seed, 20_000, 300)


def box(seed=0, particles=20_000, cells=200):
    """3D periodic box, one species, alpha = 0.8, free cooling in the scaled frame, 4 mean free paths (below the
    critical length: the state stays homogeneous, so every stretch measures the same workload; a 100-mfp box
    clusters into a few cells within tau ~ 50 and its cost per collision then changes with time)."""
    L = 4.0
    sim = SpatialDSMC([1.0], [1.0], [[0.8]], 3, [particles], L, cells, L / particles, boundaries=("periodic", "periodic"),
                      scaled=True, seed=seed)
    sim.init_profile([0.0, L], [[1.0, 1.0]], [1.0])
    sim.remove_drift()
    return sim, 0.05


def spatial_throughput(make, steps: int, repeats: int = 3, seed: int = 0) -> dict:
    """Collisions/s of one spatial replica (all step work included): best of ``repeats`` stretches of
    ``steps`` steps, in thread CPU time (per core) and wall time."""
    sim, dt = make(seed)
    sim.run(20, dt, 4)  # warm (and away from the start)
    cpu, wall, cpps = [], [], []
    for _ in range(repeats):
        c0, t0, w0 = sim.collisions, time.thread_time(), time.perf_counter()
        sim.run(steps, dt, 4)
        c = sim.collisions - c0
        cpu.append(c / (time.thread_time() - t0))
        wall.append(c / (time.perf_counter() - w0))
        cpps.append(c / steps / sim.n_particles)
    return {"collisions_per_second": max(cpu), "collisions_per_second_wall": max(wall), "rates_cpu": cpu,
            "rates_wall": wall, "particles": sim.n_particles, "cells": sim.n_cells, "steps": steps,
            "collisions_per_particle_per_step": float(np.mean(cpps)),
            "acceptance": sim.collisions / max(sim.candidates, 1),
            "ns_per_particle_step": 1e9 * float(np.mean(cpps)) / max(cpu)}


def spatial_parallel(make, steps: int, threads: int) -> dict:
    """``threads`` replicas (seeds 1..threads) stepping ``steps`` steps at once, one per thread: collisions/s (wall)."""
    sims = [make(s) for s in range(1, threads + 1)]
    for sim, dt in sims:
        sim.run(20, dt, 4)
    c0 = sum(sim.collisions for sim, _ in sims)
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=threads) as ex:
        list(ex.map(lambda sd: sd[0].run(steps, sd[1], 4), sims))
    w = time.perf_counter() - t0
    c = sum(sim.collisions for sim, _ in sims) - c0
    return {"replicas": threads, "collisions": c, "wall_s": w, "collisions_per_second": c / w}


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
    pos2, vel2, spec2, key, fill, usum, closs, buf, pending = SK.step_buffers(n, sim.n_species, sim.n_cells)
    acc = np.zeros_like(sim.acc)
    t = dict.fromkeys(("stream", "sort", "collide", "drive", "sample"), 0.0)
    s = sim.sc[SK.SCALE]
    rescale = 1.0
    drift, mom = np.zeros(3), np.zeros(3)  # the profile keeps the drift at 0 (negligible over its steps)
    clock = time.thread_time
    for step in range(steps):
        acc_eff = sim.accel / (s * s)
        t0 = clock()
        sim.cs[:] = 0
        e_u = SK.stream(pos, vel, spec, sim.masses, acc_eff, sim.length, sim.bc, sim.sdev, sim.dim, dt, s, rescale,
                        drift, sim.rng_state, sim.cnt, sim.wall, sim.n_species, sim.n_cells, key, sim.cs, mom)
        t1 = clock()
        SK.sort_cells(pos, vel, spec, key, pos2, vel2, spec2, sim.cs, fill, usum)
        pos, pos2, vel, vel2, spec, spec2 = pos2, pos, vel2, vel, spec2, spec
        t2 = clock()
        gain0 = 0.0
        second = step % 2 == 1  # paired: the second step of a pair kicks twice, the first not at all
        if sim.driving == "stochastic" and (sim.split == "strang" or (sim.split == "paired" and second)):
            # the pending (half-)kick, timed as driving
            gain0 = SK.drive_cells(vel, spec, sim.cs, sim.n_species, sim.n_cells, sim.masses, sim.dim,
                                   KICKS_ID[sim.kicks], sim.rng_state, pending, buf, sim.sc, sim.cnt)
            t2b = clock()
            t["drive"] += t2b - t2
            t2 = t2b
        loss = SK.collide_cells(vel, sim.cs, sim.n_species, sim.n_cells, sim.pa, sim.pb, sim.pref, sim.alpha_p,
                                sim.mua, sim.mub, sim.mred, sim.dim, dt, sim.rng_state, usum, sim.cnt,
                                sim.pair_cnt, closs, sim._work)
        t3 = clock()
        loss -= gain0
        if sim.driving == "stochastic":
            if sim.split == "strang":
                closs *= 0.5
                pending[:] = closs
            if sim.split == "paired" and not second:
                pending[:] = closs
            else:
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



def cold_compile() -> dict:
    """Seconds to compile every DSMC kernel (homogeneous and spatial) on an empty numba cache, in a child
    process with NUMBA_CACHE_DIR a fresh folder; then a second child loading them from that cache."""
    code = ("import json, time; t0 = time.perf_counter(); from granhydro.dsmc import compile_kernels; "
            "from granhydro.dsmc.spatial import compile_spatial_kernels; t1 = time.perf_counter(); "
            "h = compile_kernels(); s = compile_spatial_kernels(); "
            "print(json.dumps({'import_s': t1 - t0, 'homogeneous_s': h, 'spatial_s': s, 'total_s': t1 - t0 + h + s}))")
    rows = []
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d, PYTHONPATH=str(ROOT / "src"))
        for _ in range(2):  # empty cache, then from the cache just written
            res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
            rows.append(json.loads(res.stdout.strip().splitlines()[-1]))
    return {"empty_cache": rows[0], "from_cache": rows[1], "load_average": list(os.getloadavg())}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small budgets (a smoke run)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "benchmarks"))
    ap.add_argument("--skip-error", action="store_true", help="skip the error-vs-time runs (keep the committed ones)")
    ap.add_argument("--skip-cold-compile", action="store_true", help="skip the empty-cache compile (keep the committed one)")
    a = ap.parse_args(argv)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    load0 = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    prev = json.loads((out / "dsmc.json").read_text()) if (out / "dsmc.json").exists() else {}
    compile_s = compile_kernels()
    compile_spatial_s = compile_spatial_kernels()
    ref_before = numpy_reference()
    mix3 = Mixture.create(dim=3, mass_ratio=2.0, size_ratio=1.2, alpha=0.85, x_1=0.4)
    mix2 = Mixture.create(dim=2, mass_ratio=2.0, size_ratio=1.2, alpha=0.85, x_1=0.4)
    coll = 200_000 if a.quick else 2_000_000
    cases = [throughput(mix3, "gaussian", 10_000, coll, a.repeats, "d=3 HCS (Gaussian factor)"),
             throughput(mix2, "gaussian", 10_000, coll, a.repeats, "d=2 HCS (Gaussian factor)"),
             throughput(mix3, "stochastic", 10_000, coll // 4, a.repeats, "d=3 stochastic thermostat (lazy noise)"),
             throughput(mix3.with_x_1(0.0), "gaussian", 5_000, coll // 4, a.repeats,
                        "d=3 tracers + positions (Gaussian)", tracer_particles=5_000, track_positions=True)]
    steps = 200 if a.quick else 1000
    spatial = {}
    for name, make in (("column_3d_stochastic", column), ("box_3d_hcs_scaled", box),
                       ("column_3d_stochastic_67_per_cell", column_67)):
        rec_s = spatial_throughput(make, steps, a.repeats)
        rec_s["profile"] = profile(make, steps // 2)
        spatial[name] = rec_s
    ref = 0.5 * (ref_before + numpy_reference())
    ncores = os.cpu_count() or 1
    for name, make in (("column_3d_stochastic", column), ("box_3d_hcs_scaled", box)):
        par = {str(th): spatial_parallel(make, steps, th) for th in sorted({1, ncores})}
        sp_speedup = par[str(ncores)]["collisions_per_second"] / par["1"]["collisions_per_second"]
        spatial[name].update({"parallel": par, "parallel_speedup": sp_speedup,
                              "parallel_efficiency": sp_speedup / ncores,
                              "collisions_per_numpy_reference": spatial[name]["collisions_per_second_wall"] * ref})
    par_budget = 1e6 if a.quick else 1e7
    parallel = {}
    for th in sorted({1, ncores}):
        c0 = time.process_time()
        r = run_homogeneous(mix3, "free", collisions=par_budget, replicas=2 * ncores, threads=th, seed=3)
        cpu = time.process_time() - c0
        parallel[str(th)] = {"wall_time_s": r.wall_time_s, "collisions_per_second": r.collisions_per_second,
                             "cpu_seconds_per_wall_second": cpu / r.wall_time_s}
    budgets = [2.5e5, 1e6] if a.quick else [2.5e5, 1e6, 4e6, 1.6e7]
    err_rows = []
    if a.skip_error and (out / "dsmc.json").exists():
        budgets = []
        err_rows = json.loads((out / "dsmc.json").read_text()).get("error_vs_time", [])
    for b in budgets:
        r = run_homogeneous(mix3, "free", collisions=b, seed=5)
        err_rows.append({"collisions": r.collisions, "wall_time_s": r.wall_time_s,
                         "temperature_ratio": r.temperature_ratio,
                         "temperature_ratio_error": r.temperature_ratio_error,
                         "relative_error": r.temperature_ratio_error / r.temperature_ratio})
    if a.skip_cold_compile and "compile_empty_cache" in prev:
        cold = prev["compile_empty_cache"]
    else:
        cold = cold_compile()
    head = cases[0]["collisions_per_second"]
    for c in cases:
        c["collisions_per_numpy_reference"] = c["collisions_per_second_wall"] * ref
    speedup = (parallel[str(ncores)]["collisions_per_second"] / parallel["1"]["collisions_per_second"]
               if ncores > 1 else 1.0)
    for v in spatial.values():  # load-robust: the spatial rate over the homogeneous 3D HCS rate of the same run
        v["over_homogeneous_3d"] = v["collisions_per_second"] / cases[0]["collisions_per_second"]
    rec = {"compile_time_s": compile_s, "compile_time_spatial_s": compile_spatial_s,
           "compile_time_note": "compile_time_s / compile_time_spatial_s: this run, from the disk cache if warm; "
                                "compile_empty_cache: a child process with NUMBA_CACHE_DIR a fresh folder",
           "compile_empty_cache": cold, "numpy_reference_s": ref, "numpy_reference_s_before_after": [ref_before, ref],
           "collisions_per_numpy_reference": cases[0]["collisions_per_second_wall"] * ref,
           "throughput": cases, "spatial": spatial,
           "targets": {"homogeneous_per_core": 1e7, "spatial_per_core": 5e6, "issue": "16 part 5"},
           "parallel": parallel, "parallel_speedup": speedup,
           "parallel_efficiency": speedup / ncores,
           "error_vs_time": err_rows, "mixture": mix3.as_dict(), "cores": ncores,
           "collisions_per_second": head, "collisions_per_second_clock": "thread CPU time (per core)",
           "machine": platform.platform(), "python": platform.python_version(),
           "load_average_start": load0,
           "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}
    for key in [k for k in prev if k in ("previous_record", "session_runs") or k.endswith("_record")]:
        rec[key] = prev[key]  # hand-kept records of earlier runs (the docs cite them)
    (out / "dsmc.json").write_text(json.dumps(rec, indent=2))
    plot(rec, out / "dsmc.png")
    for c in cases:
        print(f"{c['workload']:<40} N={c['particles']}: {c['collisions_per_second']:.3g} collisions/s per core CPU, "
              f"{c['collisions_per_second_wall']:.3g} wall (acceptance {c['acceptance']:.3f}, "
              f"{c['ns_per_candidate']:.1f} ns/candidate; {c['speedup_vs_issue9_kernel']:.2f}x the issue-9 kernel "
              f"measured beside it: {c['issue9_kernel_collisions_per_second']:.3g})")
    print(f"numpy reference workload {ref * 1e3:.1f} ms -> {rec['collisions_per_numpy_reference']:.3g} collisions "
          f"per reference workload (3D HCS, wall); load average {rec['load_average']}")
    print(f"parallel replicas: {speedup:.2f}x with {ncores} threads (efficiency {speedup / ncores:.2f}, "
          f"{parallel[str(ncores)]['cpu_seconds_per_wall_second']:.2f} CPU s per wall s); compile {compile_s:.2f} s")
    for name, r in spatial.items():
        prof = ", ".join(f"{k} {v:.1f}" for k, v in r["profile"]["ns_per_particle_step"].items())
        print(f"{name:<40} N={r['particles']}: {r['collisions_per_second']:.3g} collisions/s per core CPU, "
              f"{r['collisions_per_second_wall']:.3g} wall; {r['collisions_per_particle_per_step']:.3f} collisions "
              f"per particle-step, {r['ns_per_particle_step']:.1f} ns per particle-step ({prof})"
              + (f"; {ncores} replicas in {ncores} threads: efficiency {r['parallel_efficiency']:.2f}"
                 if "parallel_efficiency" in r else ""))
    print(f"compile on an empty cache: {cold['empty_cache']}; from that cache: {cold['from_cache']}")
    for r in err_rows:
        print(f"  {r['collisions']:.3g} collisions, {r['wall_time_s']:.2f} s: SE(T1/T2)/(T1/T2) = {r['relative_error']:.2e}")
    print(f"wrote {out / 'dsmc.json'} and {out / 'dsmc.png'}")
    print(f"collisions_per_second: {head:.0f}")


def plot(rec: dict, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sp = rec.get("spatial", {})
    fig, (a1, a3, a2) = plt.subplots(1, 3, figsize=(15, 4.4))
    rows = list(rec["throughput"]) + [dict(v, workload=k) for k, v in sp.items()]
    labels = [c.get("workload", f"d={c.get('dim')} {c.get('thermostat')}").split(" (")[0] for c in rows]
    x = np.arange(len(labels))
    a1.bar(x - 0.2, [c["collisions_per_second"] for c in rows], 0.4, color="C0", label="CPU time (per core)")
    a1.bar(x + 0.2, [c["collisions_per_second_wall"] for c in rows], 0.4, color="C1",
           label=f"wall (load {rec['load_average'][0]:.1f} on {rec['cores']} cores)")
    a1.set_xticks(x, labels, fontsize=7, rotation=20, ha="right")
    nh = len(rec["throughput"])
    a1.hlines(1e7, -0.5, nh - 0.5, color="k", ls=":", lw=0.8, label="targets: 1e7 homogeneous, 5e6 spatial")
    if sp:
        a1.hlines(5e6, nh - 0.5, len(rows) - 0.5, color="k", ls=":", lw=0.8)
    a1.set_ylabel("collisions per second (one core)")
    a1.set_title(f"DSMC throughput (numpy reference {rec['numpy_reference_s'] * 1e3:.0f} ms)", fontsize=9)
    a1.set_ylim(0, 1.5e7)
    a1.legend(fontsize=7, loc="upper right")
    if sp:
        names = list(sp)
        phases = list(sp[names[0]]["profile"]["ns_per_particle_step"])
        bottom = np.zeros(len(names))
        for i, ph in enumerate(phases):
            v = np.array([sp[n]["profile"]["ns_per_particle_step"][ph] for n in names])
            a3.bar(np.arange(len(names)), v, 0.5, bottom=bottom, color=f"C{i}", label=ph)
            bottom += v
        a3.set_xticks(np.arange(len(names)), names, fontsize=8)
        a3.set_ylabel("ns per particle-step (thread CPU time)")
        a3.set_title("spatial step, phase by phase", fontsize=9)
        a3.legend(fontsize=7)
    err = rec["error_vs_time"]
    t = np.array([r["wall_time_s"] for r in err])
    e = np.array([r["relative_error"] for r in err])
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
