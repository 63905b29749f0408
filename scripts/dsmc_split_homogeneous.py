"""The kick split's time-step error in the simplest driven state (issue 16 part 2: convergence in dt).

A homogeneous driven mixture: one periodic cell of the bundled column's mixture (d = 2, m1/m2 = 4,
sigma1/sigma2 = 1.5, alpha = 0.7, x1 = 0.5), stochastic heating balancing the dissipation in the cell,
2000 particles, collision frequency nu = 3.12 per particle.  T1/T2 of the steady state (sampled over 3000
collision times per run, 3 seeds) at nu dt = 0.1 ... 0.9, for the splits "lie" (stream, collide, kick) and
"paired" (the default: (stream, collide)(stream, kick, collide, kick)).  Each T1/T2 against the same split's
value at nu dt = 0.1.  The runs are those of tests/dsmc/test_spatial.py::_driven_ratio.

    PYTHONPATH=src python scripts/dsmc_split_homogeneous.py

Writes benchmarks/dsmc_split_homogeneous.json.
"""

from __future__ import annotations

import json
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "dsmc"))
from test_spatial import _driven_ratio  # noqa: E402

NU_DT = (0.1, 0.3, 0.45, 0.6, 0.9)
SEEDS = (5, 9, 13)


def main() -> None:
    out = {"what": __doc__.splitlines()[0], "nu_dt": list(NU_DT), "seeds": list(SEEDS), "span_collision_times": 3000.0,
           "splits": {}}
    t0 = time.perf_counter()
    for split in ("lie", "paired"):
        rows = {}
        for nd in NU_DT:
            v = np.array([_driven_ratio(split, nd, span=3000.0, seed=s) for s in SEEDS])
            rows[f"{nd:g}"] = {"T1_over_T2": float(v.mean()), "se": float(v.std(ddof=1) / np.sqrt(v.size)),
                               "per_seed": v.tolist()}
            print(split, nd, f"{v.mean():.4f} +- {v.std(ddof=1) / np.sqrt(v.size):.4f}", flush=True)
        ref = rows[f"{NU_DT[0]:g}"]["T1_over_T2"]
        for r in rows.values():
            r["relative_to_nu_dt_0.1"] = r["T1_over_T2"] / ref - 1.0
        out["splits"][split] = rows
    out["wall_s"] = time.perf_counter() - t0
    (ROOT / "benchmarks" / "dsmc_split_homogeneous.json").write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
