"""Are the DSMC column's standard errors honest?  Independent seeds against the SE each run reports.

Runs one column case with S independent seeds (``dsmc.seed`` = --first-seed + s, default 1000 + s), each the full estimator of
granhydro.dsmc.column (replicas, blocking analysis, thermostat energy-noise control variates), with a
fixed sampling length so that every seed has the same statistics, and compares, for each of the four
numbers (x1_bottom10, x1_top10, dz_cm, T_mid):

* the scatter of the S values, s (ddof = 1), with its 90 % interval from chi^2 on S - 1 degrees of
  freedom;
* the root-mean-square of the SEs the runs reported, rms(SE);
* ratio = s/rms(SE): 1 for honest error bars; below 1 the runs overstate their errors, above 1 they
  understate them.  The check reads "honest" when 1 lies inside the 90 % interval of the ratio.

One seed at a time on ``dsmc.threads`` threads (default 1, so that another job can use the other core);
every finished seed is written to the JSON at once, so a killed run loses nothing it had finished, and a
re-run with the same --out continues where it stopped.

    PYTHONPATH=src python scripts/dsmc_column_seeds.py [--case cases/column_dsmc.toml] [--seeds 8]
        [--diffusion-times 4] [--set dsmc.replicas=4 ...] [--out benchmarks/dsmc_column_seeds.json]
        [--dt-limit benchmarks/dsmc_column_dt.json]

Writes the JSON and a figure beside it (``.png``): each seed's value with its error bar, per number.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import time
import tomllib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
KEYS = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")


def _prepared(case: pathlib.Path, sets: list[str]):
    from granhydro.cases import apply_overrides, validate
    from granhydro.hydro.scenes.column_dsmc import prepare
    data = tomllib.loads(case.read_text())
    apply_overrides(data, sets)
    return prepare(validate(data))


def run_seed(case: pathlib.Path, sets: list[str], seed: int, diffusion_times: float, threads: int) -> dict:
    from granhydro.dsmc.column import auto_numerics, run_column_dsmc
    p = _prepared(case, sets)
    inp = p["inputs"]
    num = auto_numerics(p["mixture"], inp["particles_per_area"], p["initial"], {**p["options"]})
    td = float(num["diffusion_time"])
    block = float(num["block"])
    blocks = max(4, int(round(diffusion_times * td / block)))
    opts = {**p["options"], "seed": seed, "threads": threads, "sampling": blocks * block, "blocks": blocks}
    t0 = time.perf_counter()
    r = run_column_dsmc(p["mixture"], driving=inp["driving"], particles_per_area=inp["particles_per_area"],
                        gravity=inp["gravity"], top=inp["top"], temperature_ratio=inp["temperature_ratio"],
                        initial=p["initial"], options=opts)
    d = r.summary
    out = {"seed": seed, "wall_s": time.perf_counter() - t0, "load_average": list(os.getloadavg()),
           "sampling_per_replica": blocks * block, "diffusion_time": td, "blocks_per_replica": blocks,
           "replicas": int(d["numerics"]["replicas"]), "steady": d.get("steady")}
    for k in KEYS:
        out[k] = float(d[k])
        out[k + "_se"] = float(d[k + "_se"])
        if k + "_replica_se" in d:
            out[k + "_replica_se"] = float(d[k + "_replica_se"])
        if k + "_plain" in d:
            out[k + "_plain"] = float(d[k + "_plain"])
            out[k + "_plain_se"] = float(d[k + "_plain_se"])
    bs = d.get("block_series") or {}
    if "values" in bs:  # per replica, the block values in time order: any estimator can be tried afterwards
        out["block_series"] = {k: np.asarray(v).tolist() for k, v in bs["values"].items()}
    return out


def chi2_interval(n: int, level: float = 0.9) -> tuple[float, float]:
    """90 % interval of s/sigma for a sample std of n normal values: sqrt(chi2_q/(n - 1))."""
    from scipy.stats import chi2
    lo, hi = chi2.ppf((1 - level) / 2, n - 1), chi2.ppf((1 + level) / 2, n - 1)
    return math.sqrt(lo / (n - 1)), math.sqrt(hi / (n - 1))


def analyse(rows: list[dict]) -> dict:
    n = len(rows)
    out = {"seeds": n}
    if n < 3:
        return out
    qlo, qhi = chi2_interval(n)
    for suffix in ("", "_plain"):
        for k in KEYS:
            key = k + suffix
            if not all(key in r for r in rows):
                continue
            v = np.array([r[key] for r in rows])
            se = np.array([r[key + "_se"] for r in rows])
            s = float(v.std(ddof=1))
            rms = float(np.sqrt(np.mean(se ** 2)))
            ratio = s / rms
            # s/sigma lies in [qlo, qhi] with 90 % probability: sigma/rms in [ratio/qhi, ratio/qlo]
            lo, hi = ratio / qhi, ratio / qlo
            mean = float(v.mean())
            out[key] = {"mean": mean, "se_of_mean_from_scatter": s / math.sqrt(n), "scatter": s,
                        "rms_reported_se": rms, "ratio": ratio, "ratio_90": [lo, hi],
                        "relative_rms_se": rms / abs(mean), "honest": bool(lo <= 1.0 <= hi)}
            rr = [r for r in rows if key + "_replica_se" in r]
            if suffix == "" and rr:
                # rows written before the replica level joined the estimator (granhydro.dsmc.column._se): the SE it
                # would have reported, max(blocking SE, replica SE), against the scatter of all the seeds
                se2 = np.array([max(r[key + "_se"], r[key + "_replica_se"]) for r in rr])
                rms2 = float(np.sqrt(np.mean(se2 ** 2)))
                out[key]["with_replica_level"] = {"rows": len(rr), "rms_se": rms2, "ratio": s / rms2,
                                                  "rms_replica_se": float(np.sqrt(np.mean(
                                                      np.square([r[key + "_replica_se"] for r in rr]))))}
    return out


def against_dt_limit(res: dict, path: pathlib.Path) -> dict:
    """The seeds' mean against the dt -> 0 limit of the time-step study (``lie_fit`` of
    benchmarks/dsmc_column_dt.json: straight-line fits of the lie split at 1-3 times the former dt), in
    combined SE (the limit's SE and the seeds' scatter/sqrt(S)): are the defaults' results converged in dt?"""
    fit = json.loads(path.read_text())["lie_fit"]
    out = {"what": "seeds mean minus the dt -> 0 limit (lie_fit.q0) of " + path.name, "by_number": {}}
    for k in KEYS:
        if k not in res or k not in fit:
            continue
        m, sm = res[k]["mean"], res[k]["se_of_mean_from_scatter"]
        q0, s0 = fit[k]["q0"], fit[k]["q0_se"]
        out["by_number"][k] = {"seeds_mean": m, "seeds_mean_se": sm, "dt_limit": q0, "dt_limit_se": s0,
                               "relative": m / q0 - 1.0, "in_combined_se": (m - q0) / math.hypot(sm, s0)}
    return out


def figure(rows: list[dict], res: dict, path: pathlib.Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.4), constrained_layout=True)
    seeds = [r["seed"] for r in rows]
    for ax, k in zip(axes, KEYS):
        v = np.array([r[k] for r in rows])
        e = np.array([r[k + "_se"] for r in rows])
        ax.errorbar(range(len(v)), v, yerr=e, fmt="o", ms=4, capsize=2, label="one seed ± its SE")
        if k in res:
            m, s = res[k]["mean"], res[k]["scatter"]
            ax.axhline(m, color="k", lw=1, label="mean of the seeds")
            ax.axhspan(m - s, m + s, color="0.85", zorder=0, label="± scatter (1 std)")
            ax.set_title(f"{k}: scatter/rms(SE) = {res[k]['ratio']:.2f}\n90 %: "
                         f"{res[k]['ratio_90'][0]:.2f} to {res[k]['ratio_90'][1]:.2f}", fontsize=9)
        ax.set_xticks(range(len(v)), [str(s) for s in seeds], rotation=90, fontsize=7)
        ax.set_xlabel("seed")
        ax.set_ylabel(k + (" (T_bottom)" if k == "T_mid" else " (H)" if k == "dz_cm" else ""))
    axes[0].legend(fontsize=7, loc="best")
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "column_dsmc.toml"))
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--first-seed", type=int, default=1000, help="dsmc.seed of the first run (then +1, +2, ...)")
    ap.add_argument("--diffusion-times", type=float, default=4.0, help="sampling per replica (diffusion times)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "dsmc_column_seeds.json"))
    ap.add_argument("--dt-limit", default=None,
                    help="a time-step study (benchmarks/dsmc_column_dt.json) whose dt -> 0 limit the mean is set against")
    a = ap.parse_args(argv)
    out = pathlib.Path(a.out)
    case = pathlib.Path(a.case)
    doc = json.loads(out.read_text()) if out.exists() else {}
    same = doc.get("case") == str(case.relative_to(ROOT) if case.is_relative_to(ROOT) else case) and \
        doc.get("set") == a.set and doc.get("diffusion_times") == a.diffusion_times
    rows = doc.get("rows", []) if same else []
    doc = {"what": __doc__.split("\n")[0], "case": str(case.relative_to(ROOT) if case.is_relative_to(ROOT) else case),
           "set": a.set, "diffusion_times": a.diffusion_times, "threads": a.threads, "rows": rows}
    done = {r["seed"] for r in rows}
    for s in range(a.seeds):
        seed = a.first_seed + s
        if seed in done:
            continue
        row = run_seed(case, a.set, seed, a.diffusion_times, a.threads)
        rows.append(row)
        doc["rows"] = rows
        doc["analysis"] = analyse(rows)
        out.write_text(json.dumps(doc, indent=1))
        print(f"seed {seed}: " + ", ".join(f"{k} {row[k]:.5g} ± {row[k + '_se']:.2g}" for k in KEYS)
              + f"  ({row['wall_s']:.0f} s)", flush=True)
    doc["analysis"] = analyse(rows)
    if a.dt_limit:
        doc["against_dt_limit"] = against_dt_limit(doc["analysis"], pathlib.Path(a.dt_limit))
    out.write_text(json.dumps(doc, indent=1))
    res = doc["analysis"]
    for k, r in doc.get("against_dt_limit", {}).get("by_number", {}).items():
        print(f"{k}: seeds mean {r['seeds_mean']:.5g} against the dt -> 0 limit {r['dt_limit']:.5g}: "
              f"{100 * r['relative']:+.2f} % ({r['in_combined_se']:+.2f} combined SE)")
    for k in KEYS:
        if k in res:
            r = res[k]
            print(f"{k}: scatter {r['scatter']:.3g}, rms SE {r['rms_reported_se']:.3g}, ratio {r['ratio']:.2f} "
                  f"(90 %: {r['ratio_90'][0]:.2f}-{r['ratio_90'][1]:.2f}) {'honest' if r['honest'] else 'NOT honest'}")
    if len(rows) >= 3:
        figure(rows, res, out.with_suffix(".png"),
               f"{doc['case']} {' '.join(a.set)}: {len(rows)} seeds, {a.diffusion_times:g} diffusion times each")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
