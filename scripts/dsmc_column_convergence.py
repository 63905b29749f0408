"""Convergence of the DSMC column in cells, dt, particles per cell and the kick rule (issue 16 part 2).

Runs the bundled case (cases/column_dsmc.toml, or --case) with its automatic numerics ("base") and
with one numerical parameter changed at a time: cells x2, dt / 2, dt x 2, dt x 3, particles per cell x2, kicks
"exact" (default "expected"), and any ``--variant NAME=CxDxP`` (cells, dt and particles as factors of the base).
The dt error depends on the kick split: first order for ``dsmc.split = "lie"``, second order for the time-symmetric
"strang" and "paired" (the default; benchmarks/dsmc_column_dt.json, scripts/fig_dsmc_column_dt.py).
All variants share the transient and a fixed sampling length.  For x1_bottom10, x1_top10, dz_cm, T_mid
it records variant - base and its combined SE: a numerical parameter is converged when the difference
is within the statistical error.

    PYTHONPATH=src python scripts/dsmc_column_convergence.py [--case FILE] [--sampling T] [--only NAME ...]

Writes benchmarks/dsmc_column_convergence.json.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import time
import tomllib

from granhydro.cases import apply_overrides, validate
from granhydro.hydro.scenes.column_dsmc import prepare, run_column_dsmc_scene

ROOT = pathlib.Path(__file__).resolve().parents[1]
KEYS = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default=str(ROOT / "cases" / "column_dsmc.toml"))
    ap.add_argument("--sampling", type=float, default=0.0, help="sampled time per replica (0: 2 x the base block x 6)")
    ap.add_argument("--replicas", type=int, default=4)
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--set", nargs="*", default=[])
    ap.add_argument("--variant", nargs="*", default=[], metavar="NAME=CxDxP",
                    help="extra variants: cells, dt and particles as factors of the base (e.g. dt_x4=1x4x1); "
                         "particles scale with the cells unless P says otherwise (P multiplies the result)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "dsmc_column_convergence.json"),
                    help="JSON file (runs already in it are kept)")
    a = ap.parse_args()
    data = validate(apply_overrides(tomllib.loads(pathlib.Path(a.case).read_text()), a.set))
    base_num = prepare(data)["numerics"]
    sampling = a.sampling or 6 * base_num["block"]
    common = {"transient": base_num["transient"], "sampling": sampling, "blocks": 6, "replicas": a.replicas}
    cells, dt = int(base_num["cells"]), float(base_num["dt"])
    ppc = float(base_num["particles"]) / cells  # the resolved count (particles_per_cell = 0 means automatic)
    variants = {
        "base": {"cells": cells, "dt": dt, "particles": int(ppc * cells)},
        "cells_x2": {"cells": 2 * cells, "dt": dt, "particles": int(ppc * 2 * cells)},
        "dt_half": {"cells": cells, "dt": dt / 2, "particles": int(ppc * cells)},
        "dt_x2": {"cells": cells, "dt": 2 * dt, "particles": int(ppc * cells)},  # cheap
        "dt_x3": {"cells": cells, "dt": 3 * dt, "particles": int(ppc * cells)},  # the longest lever arm in dt
        "particles_x2": {"cells": cells, "dt": dt, "particles": int(2 * ppc * cells)},
        "kicks_exact": {"cells": cells, "dt": dt, "particles": int(ppc * cells), "kicks": "exact"},
    }
    for spec in a.variant:
        name, _, facs = spec.partition("=")
        if not facs:  # a built-in variant named on the command line
            continue
        fc, fd, fp = (float(f) for f in facs.split("x"))
        variants[name] = {"cells": int(round(fc * cells)), "dt": fd * dt, "particles": int(ppc * fc * cells * fp)}
    path = pathlib.Path(a.out)
    res = json.loads(path.read_text()) if path.exists() else {}
    res.update({"case": str(pathlib.Path(a.case).relative_to(ROOT)) if a.case.startswith(str(ROOT)) else a.case,
                "set": a.set, "common": common, "base_numerics": {k: base_num[k] for k in ("cells", "dt", "particles")}})
    res.setdefault("runs", {})
    for name, v in variants.items():
        if a.only is not None and name not in a.only:
            continue
        d = json.loads(json.dumps(data))
        d["dsmc"] = {**d.get("dsmc", {}), **common, **v, "seed": 100 + list(variants).index(name)}
        t0 = time.perf_counter()
        summary, _, _ = run_column_dsmc_scene(d, None, figures=False, progress=False)
        s = summary["dsmc"]
        res["runs"][name] = {**{k: s[k] for k in KEYS}, **{k + "_se": s[k + "_se"] for k in KEYS},
                             "numerics": v, "collisions": s["collisions"], "wall_s": time.perf_counter() - t0,
                             "steady": s["steady"]["steady"]}
        print(name, {k: f"{s[k]:.5g} +- {s[k + '_se']:.2g}" for k in KEYS}, flush=True)
        path.write_text(json.dumps(res, indent=2))
    base = res["runs"].get("base")
    if base:
        comp = {}
        for name, r in res["runs"].items():
            if name == "base":
                continue
            comp[name] = {k: {"difference": r[k] - base[k], "combined_se": math.hypot(r[k + "_se"], base[k + "_se"]),
                              "relative": (r[k] - base[k]) / abs(base[k]),
                              "in_se": abs(r[k] - base[k]) / math.hypot(r[k + "_se"], base[k + "_se"])} for k in KEYS}
        res["comparison_to_base"] = comp
    path.write_text(json.dumps(res, indent=2))
    print(json.dumps(res.get("comparison_to_base", {}), indent=1))


if __name__ == "__main__":
    main()
