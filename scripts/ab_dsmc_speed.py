"""A/B timing of the DSMC kernels of this tree against a reference commit, in one process (issue 16 part 5).

The reference commit's ``_kernel.py``, ``_rng.py`` and ``_spatial_kernel.py`` are taken from git into a
temporary package, so both run in one process on twin stores with the same seed, alternating chunk by chunk
(the same machine load for both; thread CPU time).  Workloads are those of scripts/bench_dsmc.py:

* homogeneous: the 3D and 2D HCS (Gaussian factor, N = 10^4) and the 3D stochastic thermostat;
* spatial: the 3D column (stochastic driving, two diffuse walls; the scene's automatic numerics, 60000 particles
  in 270 cells, bench_dsmc.column) and the 3D periodic HCS box (scaled frame, N = 2 x 10^4), stepped by the reference ``run_steps`` and by this tree's ``run_steps``; and a 2D column
  shaped like the bundled cases/column_dsmc.toml (52800 particles, 220 cells, 240 a cell, dt = 0.00612).

For each it prints and stores the time ratio new/reference (< 1: faster) and whether both produced the same
chain (``same_chain``: identical collision and candidate counts and velocities, i.e. bit-identical;
``same_counts`` and ``max_abs_velocity_difference``: the same counts with velocities that differ only by
round-off, when the arithmetic but not the random draws changed).

    PYTHONPATH=src python scripts/ab_dsmc_speed.py [--ref COMMIT] [--rounds R] [--out FILE] [--only NAME ...]

Writes the record under key ``--key`` (default ``ab``) of benchmarks/dsmc_speed.json (other keys kept).
"""

from __future__ import annotations

import argparse
import functools
import importlib
import inspect
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

# A fresh numba cache unless told otherwise (AB_KEEP_NUMBA_CACHE=1): numba keys a cached kernel on its own
# file only, so a cached spatial kernel keeps the collide_cell of an earlier _kernel.py (measured: a
# stale cache ran the former batch loop in the spatial core after _kernel.py had changed)
if not os.environ.get("AB_KEEP_NUMBA_CACHE"):
    os.environ.setdefault("NUMBA_CACHE_DIR", tempfile.mkdtemp(prefix="ab_dsmc_numba_"))

from granhydro.dsmc import Simulation  # noqa: E402
from granhydro.dsmc import _kernel as NK  # noqa: E402
from granhydro.dsmc import _spatial_kernel as NSK  # noqa: E402
from granhydro.dsmc.spatial import DRIVINGS, KICKS, SPLITS  # noqa: E402
from granhydro.kinetic import Mixture  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bench_dsmc as B  # noqa: E402

REF = "59571e1"  # main when the dsmc-speed branch started


def reference_package(folder: pathlib.Path, commit: str):
    pkg = folder / "ref_dsmc"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    for name in ("_kernel.py", "_rng.py", "_spatial_kernel.py"):
        if pathlib.Path(commit).is_dir():  # a source tree (its src/granhydro/dsmc) instead of a commit
            src = (pathlib.Path(commit) / "src" / "granhydro" / "dsmc" / name).read_text()
        else:
            src = subprocess.run(["git", "-C", str(ROOT), "show", f"{commit}:src/granhydro/dsmc/{name}"],
                                 capture_output=True, text=True, check=True).stdout
        (pkg / name).write_text(src)
    sys.path.insert(0, str(folder))
    return importlib.import_module("ref_dsmc._kernel"), importlib.import_module("ref_dsmc._spatial_kernel")


def _chunk(K, sim: Simulation, m: int) -> None:
    sp = sim._sp
    K.advance(sim.vel, sim.pos, sim.tlast, sim.ilast, sim.jlast, sim.spec, sim.off, sp.mass, sp.passive, sim.pa,
              sim.pb, sim.pref, sim.alpha, sim.mua, sim.mub, sim.mred, sim.vmax, sim.accel, sim.xi2, sim.dim,
              sim.mode, sim.stream, sim.track, sim.rng_state, sim.sc, sim.cnt, np.inf, np.int64(m))
    if sim.mode != 0:
        sim.sync()
        sim._remove_drift()
    sim.refresh()


def homogeneous_ab(K_ref, dim: int, thermostat: str, chunks: int, per_chunk: int = 20_000) -> dict:
    mix = Mixture.create(dim=dim, mass_ratio=2.0, size_ratio=1.2, alpha=0.85, x_1=0.4)
    sims = [Simulation(mix, 10_000, thermostat=thermostat, seed=1) for _ in range(2)]
    for K, s in zip((K_ref, NK), sims):
        for _ in range(3):
            _chunk(K, s, 10_000)
    t = [0.0, 0.0]
    pairs = []
    for _ in range(chunks):
        dt = []
        for idx, (K, s) in enumerate(zip((K_ref, NK), sims)):
            t0 = time.thread_time()
            _chunk(K, s, per_chunk)
            dt.append(time.thread_time() - t0)
            t[idx] += dt[-1]
        pairs.append(dt[1] / dt[0])
    same = (sims[0].collisions == sims[1].collisions and sims[0].candidates == sims[1].candidates
            and np.array_equal(sims[0].vel, sims[1].vel))
    coll = chunks * per_chunk
    return {"workload": f"d={dim} {thermostat}", "ref_s": t[0], "new_s": t[1], "new_over_ref": t[1] / t[0],
            "median_chunk_ratio": float(np.median(pairs)), "ref_collisions_per_second": coll / t[0],
            "new_collisions_per_second": coll / t[1], "same_chain": bool(same),
            "same_counts": bool(sims[0].candidates == sims[1].candidates),
            "max_abs_velocity_difference": float(np.max(np.abs(sims[0].vel - sims[1].vel))),
            "acceptance_ref": sims[0].collisions / sims[0].candidates,
            "acceptance_new": sims[1].collisions / sims[1].candidates, "collisions_each": coll}


@functools.cache
def _takes_split(SK) -> bool:
    """Kernels from before the kick split (dsmc.split) take neither the split nor the pending-energy buffer."""
    return "split" in inspect.signature(SK.run_steps.py_func).parameters


def _run_steps(SK, sim, n_steps: int, dt: float, sample_every: int) -> None:
    new_sig = _takes_split(SK)
    mid = (DRIVINGS[sim.driving], KICKS[sim.kicks], SPLITS[sim.split]) if new_sig else (DRIVINGS[sim.driving],
                                                                                        KICKS[sim.kicks])
    bufs = sim._bufs if new_sig else sim._bufs[:8]
    SK.run_steps(sim.pos, sim.vel, sim.spec, sim.masses, sim.n_species, sim.pa, sim.pb, sim.pref, sim.alpha_p,
                 sim.mua, sim.mub, sim.mred, sim.dim, sim.length, sim.n_cells, sim.accel, sim.bc, sim.sdev,
                 *mid, sim.scaled, float(dt), int(n_steps), int(sample_every),
                 sim.acc, sim.rng_state, sim.sc, sim.cnt, sim.pair_cnt, sim.wall, sim.cs, sim._work, bufs)


def column_2d(seed=0, particles=52800, cells=220):
    """A 2D column shaped like the bundled cases/column_dsmc.toml (its automatic numerics since session 10:
    52800 particles, 220 cells, 240 a cell, dt = 0.00612, the paired kick split; until session 9 6600 particles
    and dt = 0.00204; m1/m2 = 4, sigma1/sigma2 = 1.5, alpha = 0.7, x1 = 0.3, T_top/T_bottom = 0.5)."""
    from granhydro.dsmc.spatial import SpatialDSMC
    n1 = int(0.3 * particles)
    sim = SpatialDSMC([4.0, 1.0], [1.5, 1.0], np.full((2, 2), 0.7), 2, [n1, particles - n1], 1.0, cells,
                      10.0 / particles, boundaries=("diffuse", "diffuse"), wall_temperatures=(1.0, 0.5),
                      acceleration=-1.0, driving="stochastic", split="paired", seed=seed)
    sim.init_profile([0.0, 1.0], [[1.6, 0.4], [1.4, 0.6]], [1.0, 0.5])
    return sim, 0.006117574840213192


def spatial_ab(SK_ref, name: str, make, chunks: int, steps: int = 50) -> dict:
    sims = [make(0) for _ in range(2)]
    ref_sim = sims[0][0]
    if hasattr(SK_ref, "step_buffers"):  # the reference kernel's own buffer layout (the kick buffer's shape changed)
        ref_sim._bufs = SK_ref.step_buffers(ref_sim.n_particles, ref_sim.n_species, ref_sim.n_cells)
    for SK, (s, dt) in zip((SK_ref, NSK), sims):
        _run_steps(SK, s, 20, dt, 4)
    t = [0.0, 0.0]
    c = [0, 0]
    pairs = []
    for _ in range(chunks):
        d = []
        for idx, (SK, (s, dt)) in enumerate(zip((SK_ref, NSK), sims)):
            c0 = s.collisions
            t0 = time.thread_time()
            _run_steps(SK, s, steps, dt, 4)
            d.append(time.thread_time() - t0)
            t[idx] += d[-1]
            c[idx] += s.collisions - c0
        pairs.append(d[1] / d[0])
    (a, _), (b, _) = sims
    same = a.collisions == b.collisions and np.array_equal(a.vel, b.vel) and np.array_equal(a.pos, b.pos)
    n = a.n_particles
    close = a.collisions == b.collisions and a.candidates == b.candidates
    return {"workload": name, "ref_s": t[0], "new_s": t[1], "new_over_ref": t[1] / t[0],
            "median_chunk_ratio": float(np.median(pairs)), "ref_collisions_per_second": c[0] / t[0],
            "new_collisions_per_second": c[1] / t[1], "same_chain": bool(same), "same_counts": bool(close),
            "max_abs_velocity_difference": float(np.max(np.abs(a.vel - b.vel))),
            "ref_ns_per_particle_step": 1e9 * t[0] / (chunks * steps * n),
            "new_ns_per_particle_step": 1e9 * t[1] / (chunks * steps * n),
            "collisions_per_particle_step_new": c[1] / (chunks * steps * n)}


def summarize(rows: list) -> dict:
    """Per workload over the rounds: the median time ratio new/ref, its range, and whether every round ran the
    same chain (bit for bit) or at least the same counts."""
    out = {}
    for name in dict.fromkeys(r["workload"] for r in rows):
        rr = [r for r in rows if r["workload"] == name]
        ratios = [r["new_over_ref"] for r in rr]
        key = name.replace("=", "").replace(" ", "_")  # a key the bench markers can name
        out[key] = {"new_over_ref": float(np.median(ratios)), "speedup": float(1.0 / np.median(ratios)),
                    "range": [min(ratios), max(ratios)], "rounds": len(rr),
                    "new_collisions_per_second": float(np.median([r["new_collisions_per_second"] for r in rr])),
                    "ref_collisions_per_second": float(np.median([r["ref_collisions_per_second"] for r in rr])),
                    "same_chain": all(r["same_chain"] for r in rr),
                    "same_counts": all(r.get("same_counts", r["same_chain"]) for r in rr)}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", default=REF, help="a commit, or a folder holding a source tree (src/granhydro/dsmc)")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--chunks", type=int, default=30)
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "dsmc_speed.json"))
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--key", default="ab", help="key of the record in the output JSON")
    a = ap.parse_args()
    load0 = list(os.getloadavg())
    rows = []
    with tempfile.TemporaryDirectory() as d:
        K_ref, SK_ref = reference_package(pathlib.Path(d), a.ref)
        work = [("hcs3", lambda: homogeneous_ab(K_ref, 3, "gaussian", a.chunks)),
                ("hcs2", lambda: homogeneous_ab(K_ref, 2, "gaussian", a.chunks)),
                ("stoch3", lambda: homogeneous_ab(K_ref, 3, "stochastic", a.chunks // 3)),
                ("column", lambda: spatial_ab(SK_ref, "column_3d_stochastic", B.column, a.chunks)),
                ("box", lambda: spatial_ab(SK_ref, "box_3d_hcs_scaled", B.box, a.chunks)),
                ("column2d", lambda: spatial_ab(SK_ref, "column_2d_bundled_like", column_2d, a.chunks, steps=150))]
        for _ in range(a.rounds):
            for key, fn in work:
                if a.only is not None and key not in a.only:
                    continue
                r = fn()
                rows.append(r)
                print(f"{r['workload']:<24} new/ref {r['new_over_ref']:.3f} (median chunk {r['median_chunk_ratio']:.3f}); "
                      f"{r['new_collisions_per_second']:.3g} vs {r['ref_collisions_per_second']:.3g} collisions/s; "
                      f"same chain {r['same_chain']} (same counts {r['same_counts']}, max |dv| {r['max_abs_velocity_difference']:.1e})",
                      flush=True)
    rec = {"what": "time ratio new/ref of this tree's kernels against the reference commit's, twin stores, same seed, "
                   "chunks alternated in one process, thread CPU time", "ref": a.ref, "rows": rows,
           "by_workload": summarize(rows),
           "load_average_start": load0, "load_average_end": list(os.getloadavg())}
    if not a.no_write:
        path = pathlib.Path(a.out)
        data = json.loads(path.read_text()) if path.exists() else {}
        data[a.key] = rec
        path.write_text(json.dumps(data, indent=2))


if __name__ == "__main__":
    main()
