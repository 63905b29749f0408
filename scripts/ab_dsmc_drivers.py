"""A/B stepping rate of the homogeneous DSMC loop: ``_kernel.advance`` as one compiled entry point (git
``--before``, default 59571e1) against the per-version compiled drivers of this tree, in one process.

Why: the drivers were split so that a run compiles only its own loop version (the first result of
``cases/dsmc_hcs.toml`` on a fresh clone); the loop bodies are unchanged, and this checks that the
stepping is not slower.  The former ``_kernel.py`` and ``_rng.py`` are taken from git into a temporary
package; twin stores with the same seed alternate chunk by chunk (the same machine load for both),
thread CPU time.  Both must run the same chain: the acceptances must agree to every digit.  Loop
versions: Gaussian factor (what ``driving = "free"`` runs) in 3D and 2D, the stochastic thermostat
(lazy streaming) in 3D, positions tracked in 3D.  ``--spatial``: also the column and box workloads of the
spatial core (scripts/ab_dsmc_former_loop.py spatial_ab: child processes alternating between the source
tree of ``--before`` and this one; the wall-hit rule is compiled once for both ends).  Writes
benchmarks/dsmc_drivers_ab.json.

    PYTHONPATH=src python scripts/ab_dsmc_drivers.py
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from granhydro.dsmc import Simulation
from granhydro.dsmc import _kernel as NK
from granhydro.kinetic import Mixture

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _former_kernel(folder: pathlib.Path, commit: str):
    pkg = folder / "before_dsmc"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    for name in ("_kernel.py", "_rng.py"):
        src = subprocess.run(["git", "-C", str(ROOT), "show", f"{commit}:src/granhydro/dsmc/{name}"],
                             capture_output=True, text=True, check=True).stdout
        (pkg / name).write_text(src)
    sys.path.insert(0, str(folder))
    return importlib.import_module("before_dsmc._kernel")


def _chunk(K, sim: Simulation, m: int) -> None:
    sp = sim._sp
    K.advance(sim.vel, sim.pos, sim.tlast, sim.ilast, sim.jlast, sim.spec, sim.off, sp.mass, sp.passive, sim.pa,
              sim.pb, sim.pref, sim.alpha, sim.mua, sim.mub, sim.mred, sim.vmax, sim.accel, sim.xi2, sim.dim,
              sim.mode, sim.stream, sim.track, sim.rng_state, sim.sc, sim.cnt, np.inf, np.int64(m))
    if sim.stream:
        sim.sync()
    sim.refresh()


def ab(K_old, name: str, dim: int, thermostat: str, track: bool, chunks: int, per_chunk: int) -> dict:
    mix = Mixture.create(dim=dim, mass_ratio=2.0, size_ratio=1.2, alpha=0.85, x_1=0.4)
    sims = [Simulation(mix, 10_000, thermostat=thermostat, seed=1, track_positions=track) for _ in range(2)]
    for K, s in zip((K_old, NK), sims):
        for _ in range(5):
            _chunk(K, s, 10_000)
    t = [[], []]
    for _ in range(chunks):
        for idx, (K, s) in enumerate(zip((K_old, NK), sims)):
            t0 = time.thread_time()
            _chunk(K, s, per_chunk)
            t[idx].append(time.thread_time() - t0)
    acc = [s.collisions / s.candidates for s in sims]
    before, after = sum(t[0]), sum(t[1])
    return {"loop": name, "dim": dim, "thermostat": thermostat, "track_positions": track,
            "before_s": before, "after_s": after, "after_over_before": after / before,
            "median_chunk_ratio": statistics.median(b / a for a, b in zip(t[0], t[1])),
            "collisions_per_s_before": chunks * per_chunk / before, "collisions_per_s_after": chunks * per_chunk / after,
            "acceptance_before": acc[0], "acceptance_after": acc[1], "same_chain": acc[0] == acc[1],
            "collisions_each": chunks * per_chunk}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--before", default="59571e1", help="git commit of the single-entry-point kernel")
    p.add_argument("--chunks", type=int, default=40)
    p.add_argument("--per-chunk", type=int, default=20_000)
    p.add_argument("--spatial", action="store_true", help="also A/B the spatial core (column, box)")
    p.add_argument("--out", type=pathlib.Path, default=ROOT / "benchmarks" / "dsmc_drivers_ab.json")
    a = p.parse_args(argv)
    load0 = list(os.getloadavg())
    with tempfile.TemporaryDirectory() as d:
        K_old = _former_kernel(pathlib.Path(d), a.before)
        rows = []
        for rnd in range(2):
            for name, dim, th, track in (("gaussian", 3, "gaussian", False), ("gaussian", 2, "gaussian", False),
                                         ("stochastic", 3, "stochastic", False), ("tracked", 3, "gaussian", True)):
                rows.append({"round": rnd, **ab(K_old, name, dim, th, track, a.chunks, a.per_chunk)})
                r = rows[-1]
                print(f"{name:10s} d={dim}: after/before = {r['after_over_before']:.3f} (median chunk "
                      f"{r['median_chunk_ratio']:.3f}), {r['collisions_per_s_after']:.3g}/s; same chain {r['same_chain']}",
                      flush=True)
        spatial = None
        if a.spatial:
            sys.path.insert(0, str(ROOT / "scripts"))
            import ab_dsmc_former_loop as F

            F.FORMER = a.before
            spatial = F.spatial_ab(pathlib.Path(d))
            for r in spatial["rows"]:
                print(r, flush=True)
    rec = {"what": __doc__.split("\n\n")[0].replace("\n", " "), "before": f"git {a.before}:src/granhydro/dsmc/_kernel.py",
           "method": "twin stores N = 10^4, same seed, chunks alternated in one process, thread CPU time",
           "rows": rows, "spatial": spatial, "load_average_start": load0, "load_average_end": list(os.getloadavg()),
           "machine": f"{os.cpu_count()} cores, shared (load averages recorded)"}
    a.out.write_text(json.dumps(rec, indent=1))
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
