"""A/B timing of the one collision loop (``_kernel.collide_cell`` via ``advance``) against the former
homogeneous loop, on twin stores with the same seed.

The former ``_kernel.py`` and ``_rng.py`` are taken from git (commit 9cdf5c6, the last one before the
unification) into a temporary package, so both run in one process, alternating chunk by chunk (the same
machine load for both).  Both must draw the same random numbers in the same order: the acceptances are
printed and must agree to every digit.  Thread CPU time.  Writes ``ab_former_loop`` into
benchmarks/dsmc_kernel_check.json.  Then the spatial core: the column and box workloads of
scripts/bench_dsmc.py (box at 4 mean free paths), in child processes alternating between the former source
tree (git archive of the same commit) and this one, best of 3 stretches of 300 steps each, thread CPU time
(``spatial_ab_former``).

    PYTHONPATH=src python scripts/ab_dsmc_former_loop.py
"""

from __future__ import annotations

import importlib
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

from granhydro.dsmc import Simulation
from granhydro.dsmc import _kernel as NK
from granhydro.kinetic import Mixture

ROOT = pathlib.Path(__file__).resolve().parents[1]
FORMER = "9cdf5c6"


def _former_kernel(folder: pathlib.Path):
    pkg = folder / "former_dsmc"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    for name in ("_kernel.py", "_rng.py"):
        src = subprocess.run(["git", "-C", str(ROOT), "show", f"{FORMER}:src/granhydro/dsmc/{name}"],
                             capture_output=True, text=True, check=True).stdout
        (pkg / name).write_text(src)
    sys.path.insert(0, str(folder))
    return importlib.import_module("former_dsmc._kernel")


def _chunk(K, sim: Simulation, m: int) -> None:
    sp = sim._sp
    K.advance(sim.vel, sim.pos, sim.tlast, sim.ilast, sim.jlast, sim.spec, sim.off, sp.mass, sp.passive, sim.pa,
              sim.pb, sim.pref, sim.alpha, sim.mua, sim.mub, sim.mred, sim.vmax, sim.accel, sim.xi2, sim.dim,
              sim.mode, sim.stream, sim.track, sim.rng_state, sim.sc, sim.cnt, np.inf, np.int64(m))
    sim.refresh()


def ab(K_old, dim: int, chunks: int = 60, per_chunk: int = 20_000) -> dict:
    mix = Mixture.create(dim=dim, mass_ratio=2.0, size_ratio=1.2, alpha=0.85, x_1=0.4)
    sims = [Simulation(mix, 10_000, thermostat="gaussian", seed=1) for _ in range(2)]
    for K, s in zip((K_old, NK), sims):
        for _ in range(5):
            _chunk(K, s, 10_000)
    t = [0.0, 0.0]
    for _ in range(chunks):
        for idx, (K, s) in enumerate(zip((K_old, NK), sims)):
            t0 = time.thread_time()
            _chunk(K, s, per_chunk)
            t[idx] += time.thread_time() - t0
    acc = [s.collisions / s.candidates for s in sims]
    return {"dim": dim, "former_s": t[0], "one_loop_s": t[1], "one_loop_over_former": t[1] / t[0],
            "acceptance_former": acc[0], "acceptance_one_loop": acc[1], "same_chain": acc[0] == acc[1],
            "collisions_each": chunks * per_chunk}


SPATIAL_CHILD = """
import json, sys, time
sys.path.insert(0, sys.argv[1])
import bench_dsmc as B
from granhydro.dsmc.spatial import compile_spatial_kernels
compile_spatial_kernels()
out = {}
for name, make in (("column_3d_stochastic", B.column), ("box_3d_hcs_scaled", B.box)):
    sim, dt = make(0)
    sim.run(20, dt, 4)
    rates = []
    for _ in range(3):
        c0, t0 = sim.collisions, time.thread_time()
        sim.run(300, dt, 4)
        rates.append((sim.collisions - c0) / (time.thread_time() - t0))
    out[name] = max(rates)
print(json.dumps(out))
"""


def spatial_ab(folder: pathlib.Path, rounds: int = 2) -> dict:
    """Column and box collisions/s per core, former source tree against this one, in alternating children."""
    old = folder / "former_tree"
    old.mkdir()
    tar = subprocess.run(["git", "-C", str(ROOT), "archive", FORMER, "src"], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(old)], input=tar, check=True)
    rows = []
    for _ in range(rounds):
        for label, src in (("former", old / "src"), ("one_loop", ROOT / "src")):
            env = dict(os.environ, PYTHONPATH=str(src))
            res = subprocess.run([sys.executable, "-c", SPATIAL_CHILD, str(ROOT / "scripts")], env=env,
                                 capture_output=True, text=True, check=True)
            rows.append({"code": label, **json.loads(res.stdout.strip().splitlines()[-1])})
    return {"rows": rows, "what": "collisions/s per core (thread CPU), best of 3 stretches of 300 steps, N = 2e4",
            "workloads": "scripts/bench_dsmc.py column() and box() of this tree, run by both source trees"}


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        K_old = _former_kernel(pathlib.Path(d))
        load0 = list(os.getloadavg())
        rows = [ab(K_old, 3), ab(K_old, 2), ab(K_old, 3), ab(K_old, 2)]
        sp = spatial_ab(pathlib.Path(d))
    rec = {"what": "HCS (Gaussian factor), N = 10^4, thread CPU time, chunks alternated in one process",
           "former": f"git {FORMER}:src/granhydro/dsmc/_kernel.py", "rows": rows,
           "load_average_start": load0, "load_average_end": list(os.getloadavg())}
    path = ROOT / "benchmarks" / "dsmc_kernel_check.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    data["ab_former_loop"] = rec
    sp["load_average_end"] = list(os.getloadavg())
    data["spatial_ab_former"] = sp
    path.write_text(json.dumps(data, indent=2))
    for r in sp["rows"]:
        print(r)
    for r in rows:
        print(f"d={r['dim']}: one loop / former = {r['one_loop_over_former']:.3f} (same chain: {r['same_chain']})")


if __name__ == "__main__":
    main()
