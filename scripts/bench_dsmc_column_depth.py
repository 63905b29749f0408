"""Benchmark: what a DSMC column costs at its automatic numerics, from the bundled depth to thick columns.

For the bundled case ``cases/column_dsmc.toml`` at several depths (``scene.particles_per_area`` N, d = 2 and
3), this builds the automatic numerics of :func:`granhydro.dsmc.column.auto_numerics` (cells, dt, particles,
the diffusion time t_D) and one replica exactly as a run does, steps it a few hundred steps from its
Navier-Stokes start, and measures the thread CPU time per particle-step (every phase of a step: streaming,
walls, sort, collisions, kicks, samples every 4 steps; one thread, so the figure is per core).  From it:

* ``cpu_s_per_replica_tD``: CPU seconds for one replica to advance one diffusion time;
* ``floor_wall_s``: the least a default run can take on ``--cores`` cores, the transient (AUTO_TRANSIENT t_D)
  plus the minimum sampling (MIN_BLOCKS blocks of AUTO_BLOCK t_D) for each of the replicas, at that rate
  (a run that needs more sampling to meet its SE targets takes longer; the bundled case needs 1.0 t_D,
  benchmarks/dsmc_column_bundled_s11/);
* at the automatic count (240 per cell up to 60000 particles per replica, at least 60 per cell), at 240 per
  cell and at 30 per cell, the former default, for comparison.

Not a timed test.  Writes benchmarks/dsmc_column_depth.json and .png.

    PYTHONPATH=src python scripts/bench_dsmc_column_depth.py [--steps 200] [--cores 2]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import time
import tomllib

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEPTHS = [(2, 10.0), (2, 20.0), (2, 32.0), (3, 4.0), (3, 8.0), (3, 12.0), (3, 20.0)]


def measure(dim: int, ppa: float, per_cell: float, steps: int) -> dict:
    import numpy as np

    from granhydro.cases import apply_overrides, validate
    from granhydro.dsmc import column as C
    from granhydro.hydro.scenes.column_dsmc import prepare
    data = tomllib.loads((ROOT / "cases" / "column_dsmc.toml").read_text())
    apply_overrides(data, [f"mixture.dim={dim}", f"scene.particles_per_area={ppa:g}"]
                    + ([f"dsmc.particles_per_cell={per_cell:g}"] if per_cell > 0 else []))
    p = prepare(validate(data))
    inp = p["inputs"]
    num = C.auto_numerics(p["mixture"], inp["particles_per_area"], p["initial"], {**p["options"]})
    num["chunk_steps"] = steps
    rep = C._Replica(p["mixture"], inp["driving"], inp["particles_per_area"], inp["gravity"], inp["top"],
                     inp["temperature_ratio"], num, p["initial"], np.random.SeedSequence(7))
    rep.sim.run(20, float(num["dt"]), 4)  # compile / warm the caches
    t0 = time.thread_time()
    rep.sim.run(steps, float(num["dt"]), 4)
    cpu = time.thread_time() - t0
    ns = cpu / (steps * num["particles"]) * 1e9
    steps_td = num["diffusion_time"] / num["dt"]
    per_td = cpu / steps * steps_td
    floor_td = C.AUTO_TRANSIENT + C.MIN_BLOCKS * C.AUTO_BLOCK
    return {"dim": dim, "particles_per_area": ppa, "depth_K": float(inp.get("depth_K", float("nan"))),
            "particles_per_cell": num["particles"] / num["cells"], "asked_per_cell": per_cell or "auto", "cells": int(num["cells"]), "particles": int(num["particles"]),
            "dt": float(num["dt"]), "diffusion_time": float(num["diffusion_time"]), "steps_per_tD": steps_td,
            "ns_per_particle_step": ns, "cpu_s_per_replica_tD": per_td, "floor_diffusion_times": floor_td,
            "replicas": int(num["replicas"]), "measured_steps": steps}


def figure(rows: list[dict], path: pathlib.Path, cores: int) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    for dim, mk in ((2, "o"), (3, "s")):
        for ppc, ls in (("auto", "-"), (240.0, ":"), (30.0, "--")):
            sel = sorted([r for r in rows if r["dim"] == dim and r["asked_per_cell"] == ppc], key=lambda r: r["depth_K"])
            if not sel:
                continue
            K = [r["depth_K"] for r in sel]
            axes[0].plot(K, [r["floor_wall_s"] / 60 for r in sel], mk + ls, label=f"d = {dim}, " + (f"{ppc:g} per cell" if ppc != "auto" else "automatic count"))
            axes[1].plot(K, [r["ns_per_particle_step"] for r in sel], mk + ls,
                         label=f"d = {dim}, " + (f"{ppc:g} per cell" if ppc != "auto" else "automatic count"))
    axes[0].set_xscale("log")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("depth K (mean free paths)")
    axes[0].set_ylabel(f"least wall time of a default run on {cores} cores (min)")
    axes[0].set_title("transient + minimum sampling, 4 replicas", fontsize=9)
    axes[1].set_xscale("log")
    axes[1].set_xlabel("depth K (mean free paths)")
    axes[1].set_ylabel("CPU ns per particle-step (one thread)")
    axes[1].set_title("all phases of a step", fontsize=9)
    for ax in axes:
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "dsmc_column_depth.json"))
    a = ap.parse_args(argv)
    rows = []
    load0 = list(os.getloadavg())
    for dim, ppa in DEPTHS:
        for ppc in (0.0, 240.0, 30.0):
            r = measure(dim, ppa, ppc, a.steps)
            r["floor_wall_s"] = r["floor_diffusion_times"] * r["replicas"] * r["cpu_s_per_replica_tD"] / a.cores
            rows.append(r)
            print(f"d={dim} N={ppa:g} K={r['depth_K']:.1f} {r['particles_per_cell']:.4g}/cell: {r['cells']} cells, {r['particles']} particles, "
                  f"{r['ns_per_particle_step']:.1f} ns/particle-step, {r['cpu_s_per_replica_tD']:.0f} CPU s per replica-tD, "
                  f"floor {r['floor_wall_s'] / 60:.1f} min on {a.cores} cores", flush=True)
    out = pathlib.Path(a.out)
    import sys

    sys.path.insert(0, str(ROOT / "scripts"))
    from bench_dsmc import numpy_reference  # the host's speed at the time (29 ms on the idle host of session 9)

    doc = {"what": __doc__.split("\n")[0], "cores": a.cores, "load_average_start": load0,
           "numpy_reference_s": numpy_reference(),
           "load_average_end": list(os.getloadavg()), "rows": rows,
           "by_case": {f"d{r['dim']}_N{r['particles_per_area']:g}_" + (f"ppc{r['asked_per_cell']:g}" if r["asked_per_cell"] != "auto"
                       else "auto"): r for r in rows}}
    out.write_text(json.dumps(doc, indent=1))
    figure(rows, out.with_suffix(".png"), a.cores)
    print(f"wrote {out} and {out.with_suffix('.png')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
