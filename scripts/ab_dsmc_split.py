"""Cost of the kick splits (dsmc.split lie, paired, strang) in the compiled step: one process, alternated chunks.

The 3D column workload of scripts/bench_dsmc.py (20000 particles, 300 cells, the column scene's automatic dt)
is built once per split; the three are stepped in turn, 200 steps per chunk, ``--rounds`` rounds, in thread CPU
time, so the machine's load is shared alike.  Writes benchmarks/dsmc_split_cost.json.

    PYTHONPATH=src python scripts/ab_dsmc_split.py [--rounds 6]
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))


def main() -> None:
    import bench_dsmc as B
    from granhydro.dsmc.spatial import SpatialDSMC

    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=6)
    a = ap.parse_args()
    dt, n, chunk = B.column_dt(), 20_000, 200
    sims = {}
    for split in ("lie", "paired", "strang"):
        sim = SpatialDSMC([4.0, 1.0], [1.5, 1.0], np.full((2, 2), 0.7), 3, [int(0.3 * n), n - int(0.3 * n)], 1.0, 300,
                          10.0 / n, boundaries=("diffuse", "diffuse"), wall_temperatures=(1.0, 0.5), acceleration=-1.0,
                          driving="stochastic", split=split, seed=0)
        sim.init_profile([0.0, 1.0], [[1.6, 0.4], [1.4, 0.6]], [1.0, 0.5])
        sim.run(40, dt, 4)
        sims[split] = sim
    t = dict.fromkeys(sims, 0.0)
    c = dict.fromkeys(sims, 0)
    for _ in range(a.rounds):
        for s, sim in sims.items():
            c0, t0 = sim.collisions, time.thread_time()
            sim.run(chunk, dt, 4)
            t[s] += time.thread_time() - t0
            c[s] += sim.collisions - c0
    steps = a.rounds * chunk
    rows = {s: {"ns_per_particle_step": 1e9 * t[s] / (steps * n), "collisions_per_second": c[s] / t[s]} for s in sims}
    for s in rows:
        rows[s]["time_over_lie"] = t[s] / t["lie"]
    out = {"what": __doc__.splitlines()[0], "dt": dt, "particles": n, "steps_each": steps, "rows": rows,
           "numpy_reference_s": B.numpy_reference()}
    (ROOT / "benchmarks" / "dsmc_split_cost.json").write_text(json.dumps(out, indent=1))
    print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
