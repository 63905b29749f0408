"""Statistics of the DSMC column's four numbers: blocking levels, replica scatter, control variates.

Measures what the estimators of granhydro.dsmc.column rest on (issue 16 part 2: honest SEs that
meet their targets), on the bundled case cases/column_dsmc.toml (or any column case):

* the SE of the plain block means and of the control-variate residuals at every blocking level
  L = 1, 2, 4, ... (neighbouring blocks of one replica merged), beside the replica-to-replica SE;
* the filter time of the energy-noise control (granhydro.dsmc.column.energy_noise_controls): the
  controlled SE of T_mid and x1_top10 for filter times 0.01-0.4 diffusion times;
* the variance ratio 1 - R^2 of each control-variate regression.

    PYTHONPATH=src python scripts/dsmc_column_statistics.py [--case cases/column_dsmc.toml]
        [--set dsmc.max_sampling=660 ...] [--pickle run.pkl] [--out benchmarks/dsmc_column_bundled/statistics.json]

``--pickle``: reuse (or write) the raw run (ColumnDSMCResult.blocks with the energy noise), so the
analysis can be repeated without rerunning the DSMC.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import pickle
import time
import tomllib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
KEYS = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")
TAU_SCAN = (0.01, 0.025, 0.05, 0.1, 0.2, 0.4)


def run(case: pathlib.Path, sets: list[str]) -> dict:
    from granhydro.cases import apply_overrides, validate
    from granhydro.dsmc.column import run_column_dsmc
    from granhydro.hydro.scenes.column_dsmc import prepare
    data = tomllib.loads(case.read_text())
    apply_overrides(data, sets)
    data = validate(data)
    p = prepare(data)
    inp = p["inputs"]
    t0 = time.perf_counter()
    r = run_column_dsmc(p["mixture"], driving=inp["driving"], particles_per_area=inp["particles_per_area"],
                        gravity=inp["gravity"], top=inp["top"], temperature_ratio=inp["temperature_ratio"],
                        initial=p["initial"], options=p["options"])
    return {"blocks": r.blocks, "summary": r.summary, "wall_s": time.perf_counter() - t0, "load": os.getloadavg(),
            "case": str(case), "set": sets}


def levels(vals: np.ndarray, rep: np.ndarray) -> list[dict]:
    out = []
    L = 1
    R = int(rep.max()) + 1
    while True:
        m = np.concatenate([vals[rep == i][: (np.sum(rep == i) // L) * L].reshape(-1, L).mean(axis=1) for i in range(R)])
        if m.size < 8:
            break
        out.append({"merge": L, "groups": int(m.size), "se": float(m.std(ddof=1) / math.sqrt(m.size))})
        L *= 2
    return out


def analyse(raw: dict) -> dict:
    from granhydro.dsmc.column import CV_TAUS, _se, energy_noise_controls
    from granhydro.dsmc.stats import control_variate_fit
    b, s = raw["blocks"], raw["summary"]
    per, rep = b["per_block"], np.asarray(b["rep_index"])
    R = int(rep.max()) + 1
    td = s["numerics"]["diffusion_time_estimate"]
    dt = s["numerics"]["dt"]
    ctrl = np.concatenate([energy_noise_controls(n, dt, [t * td for t in CV_TAUS]) for n in b["noise"]])
    res = {}
    for k in KEYS:
        y = np.array([q[k] for q in per])
        fit = control_variate_fit(y, ctrl)
        rep_means = lambda v: np.array([v[rep == i].mean() for i in range(R)])  # noqa: E731
        scan = {}
        for tau in TAU_SCAN:
            c = np.concatenate([energy_noise_controls(n, dt, [tau * td]) for n in b["noise"]])
            f = control_variate_fit(y, c)
            scan[str(tau)] = {"se": float(_se(f.residuals, rep) * f.dof_factor), "variance_ratio": float(f.variance_ratio),
                              "value": float(y.mean() - f.shift)}
        res[k] = {
            "value": s[k], "se": s[k + "_se"], "relative_se": s[k + "_se"] / abs(s[k]),
            "plain_value": s.get(k + "_plain", s[k]), "plain_se_blocking": float(_se(y, rep)),
            "plain_levels": levels(y, rep), "controlled_levels": levels(fit.residuals, rep),
            "replica_se_plain": float(np.std(rep_means(y), ddof=1) / math.sqrt(R)),
            "replica_se_controlled": float(np.std(rep_means(fit.residuals), ddof=1) / math.sqrt(R)),
            "variance_ratio": float(fit.variance_ratio), "tau_scan_in_diffusion_times": scan}
    num = s["numerics"]
    return {"case": raw.get("case"), "set": raw.get("set"), "wall_s": raw.get("wall_s"), "load": raw.get("load"),
            "replicas": R, "blocks_per_replica": num["blocks_per_replica"], "block_time": num["block_time"],
            "sampling_per_replica": num["sampling_per_replica"], "diffusion_time": td,
            "target_se_reached": num["target_se_reached"], "control_filter_times_td": list(CV_TAUS),
            "keys": res,
            "note": "SE from blocks merged within replicas at each level L; the run's SE is the max over levels "
                    "with >= 12 groups (granhydro.dsmc.column._se); replica_se: std of the replica means/sqrt(R), "
                    "R - 1 dof"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "column_dsmc.toml"))
    ap.add_argument("--set", nargs="*", default=[])
    ap.add_argument("--pickle", default=None)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "dsmc_column_bundled" / "statistics.json"))
    a = ap.parse_args()
    pk = pathlib.Path(a.pickle) if a.pickle else None
    if pk is not None and pk.exists():
        raw = pickle.loads(pk.read_bytes())
    else:
        raw = run(pathlib.Path(a.case), a.set)
        if pk is not None:
            pk.write_bytes(pickle.dumps(raw))
    out = analyse(raw)
    pathlib.Path(a.out).write_text(json.dumps(out, indent=1))
    for k, v in out["keys"].items():
        print(k, f"{v['value']:.5g} +- {v['se']:.2g} ({100 * v['relative_se']:.2f} %), replica SE "
                 f"{v['replica_se_controlled']:.2g}, variance ratio {v['variance_ratio']:.2f}")


if __name__ == "__main__":
    main()
