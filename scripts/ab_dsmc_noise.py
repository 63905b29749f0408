"""A/B of the column's kick noise: dsmc.noise = "gaussian" against "two_point", time per particle-step.

Twin 3D and 2D columns of the column_driven mixture (m1/m2 = 4, sigma1/sigma2 = 1.5, alpha = 0.7,
stochastic driving, 20000 particles, 300 cells), stretches of 300 steps alternated between the two in one
process, thread CPU time; the ratio is the median of the paired ratios.  Writes
benchmarks/dsmc_noise_ab.json.

    PYTHONPATH=src python scripts/ab_dsmc_noise.py [--repeats 8]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def make(noise: str, dim: int, particles: int = 20000, cells: int = 300, seed: int = 0):
    from granhydro.dsmc.spatial import SpatialDSMC
    n1 = int(0.3 * particles)
    sim = SpatialDSMC([4.0, 1.0], [1.5, 1.0], np.full((2, 2), 0.7), dim, [n1, particles - n1], 1.0, cells,
                      10.0 / particles, boundaries=("diffuse", "diffuse"), wall_temperatures=(1.0, 0.5),
                      acceleration=-1.0, driving="stochastic", noise=noise, seed=seed)
    sim.init_profile([0.0, 1.0], [[1.6, 0.4], [1.4, 0.6]], [1.0, 0.5])
    return sim


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=8)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "dsmc_noise_ab.json"))
    a = ap.parse_args(argv)
    rows = {}
    load0 = os.getloadavg()
    for dim in (3, 2):
        sims = {nz: make(nz, dim) for nz in ("gaussian", "two_point")}
        for s in sims.values():
            s.run(20, 0.0015, 4)  # compile and warm
        tt = {nz: [] for nz in sims}
        for _ in range(a.repeats):
            for nz, s in sims.items():
                t0 = time.thread_time()
                s.run(a.steps, 0.0015, 4)
                tt[nz].append(time.thread_time() - t0)
        ps = a.steps * sims["gaussian"].n_particles
        rows[f"column_{dim}d"] = {
            "ns_per_particle_step": {nz: 1e9 * float(np.median(v)) / ps for nz, v in tt.items()},
            "two_point_over_gaussian": float(np.median(np.array(tt["two_point"]) / np.array(tt["gaussian"]))),
            "pairs": a.repeats, "steps_each": a.steps, "particles": sims["gaussian"].n_particles}
        print(dim, rows[f"column_{dim}d"])
    doc = {"what": __doc__.split("\n")[0], "rows": rows, "load_average_start": list(load0),
           "load_average_end": list(os.getloadavg()), "cores": os.cpu_count()}
    pathlib.Path(a.out).write_text(json.dumps(doc, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
