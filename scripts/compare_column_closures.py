"""Which Navier-Stokes closure does the Boltzmann equation's column follow? (issue 16 part 4)

The DSMC columns of ``benchmarks/dsmc_column_compare.json`` (scripts/compare_column_dsmc.py) were
compared with the Navier-Stokes BVP at first Sonine order with Maxwellian reference states
(``scene.approximation = "maxwellian"``, the column's default).  Their differences could come from
rarefaction (Knudsen layers, Burnett terms: they fall with Kn = max l/H) or from the closure itself
(the first Sonine transport coefficients and cooling rate, Secs. 3-6 of the review: they do not fall
with Kn).  This script solves the same columns' BVPs with the three closures the kinetic core holds:

* ``maxwellian``: first Sonine coefficients, Maxwellian reference (c_i = 0), Eqs. (5.x) of the review;
* ``sonine``: the same with the homogeneous state's Sonine cumulants c_i (Eq. 3.4) in zeta and the
  coefficients;
* ``modified_sonine``: the modified Sonine approximation (Garzo, Santos & Montanero 2007; review
  Sec. 6), which repairs the heat-flux coefficients at strong dissipation,

and tabulates, per point and per closure, the DSMC minus Navier-Stokes differences in x1_bottom10,
x1_top10, dz_cm and T_mid, in units of the DSMC standard error and relative, against Kn.  No new DSMC
runs: the DSMC numbers are those stored in ``dsmc_column_compare.json``.  The maxwellian BVP is
recomputed too and must reproduce the stored Navier-Stokes numbers (``reproduces_stored``: a check
that the inputs were rebuilt correctly).

    PYTHONPATH=src python scripts/compare_column_closures.py

Writes benchmarks/dsmc_column_closures.{json,md,png}.  Takes about a minute (BVPs of milliseconds,
coefficient tables of ~1 s each).
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
CLOSURES = ("maxwellian", "sonine", "modified_sonine")
KEYS = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")
BASES = {"free": ROOT / "cases" / "column_free.toml", "stochastic": ROOT / "cases" / "column_driven.toml"}


def columns(row: dict, approximation: str):
    """The Navier-Stokes BVP scalars of one stored DSMC point under ``approximation`` (or its error)."""
    from granhydro.cases import load_case
    from granhydro.hydro.scenes.column_dsmc import _navier_stokes_scalars, prepare

    sets = [f"mixture.dim={row['dim']}", f"mixture.mass_ratio={row['mass_ratio']!r}",
            f"mixture.size_ratio={row['size_ratio']!r}", f"mixture.alpha={row['alpha']!r}",
            f"mixture.x1={row['x1']!r}", f"scene.top={row['top']}", f"scene.driving={row['driving']}",
            f"scene.particles_per_area={row['particles_per_area']!r}", "scene.model=dsmc",
            f"scene.approximation={approximation}"]
    case = load_case(BASES[row["driving"]], sets).data
    prep = prepare(case)
    if prep["bvp"] is None:
        return {"error": prep["bvp_error"]}
    out = _navier_stokes_scalars(prep)
    from granhydro.column.verdict import segregation_verdict
    sol, inp, mix = prep["bvp"], prep["inputs"], prep["mixture"]
    v = segregation_verdict(sol.z, sol.n1, sol.n2, sol.T, sol.p, mix, driving=inp["driving"],
                            approximation=approximation, gravity=inp["gravity"], table=prep["table"])
    out["effect"] = v.effect
    out["knudsen"] = float(sol.diagnostics.as_dict()["knudsen"])
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--compare", type=pathlib.Path, default=ROOT / "benchmarks" / "dsmc_column_compare.json")
    p.add_argument("--out", type=pathlib.Path, default=ROOT / "benchmarks" / "dsmc_column_closures.json")
    a = p.parse_args(argv)
    rows = json.loads(a.compare.read_text())["rows"]
    t0 = time.perf_counter()
    recs = []
    for r in rows:
        rec = {k: r[k] for k in ("name", "plane", "dim", "driving", "top", "mass_ratio", "size_ratio", "alpha", "x1",
                                 "particles_per_area", "K", "knudsen", "dsmc_effect")}
        rec["dsmc"] = {k: r[k] for k in KEYS} | {k + "_se": r[k + "_se"] for k in KEYS}
        rec["closures"] = {}
        for ap in CLOSURES:
            try:
                ns = columns(r, ap)
            except Exception as exc:  # noqa: BLE001 - a closure outside its range for this mixture: recorded
                ns = {"error": f"{type(exc).__name__}: {str(exc).splitlines()[0]}"}
            if "error" not in ns:
                ns["diff"] = {k: r[k] - ns[k] for k in KEYS}
                ns["diff_in_se"] = {k: (r[k] - ns[k]) / r[k + "_se"] if r[k + "_se"] else None for k in KEYS}
                ns["relative"] = {k: (r[k] - ns[k]) / abs(ns[k]) if ns[k] else None for k in KEYS}
                ns["verdicts_agree"] = (None if r["dsmc_effect"] == "none" else ns["effect"] == r["dsmc_effect"])
            rec["closures"][ap] = ns
        mx = rec["closures"]["maxwellian"]
        rec["reproduces_stored"] = ("error" not in mx and all(
            abs(mx[k] - r["ns_" + k]) <= 1e-5 * max(1.0, abs(r["ns_" + k])) for k in KEYS))
        recs.append(rec)
        print(f"{r['name']:40s} Kn {r['knudsen']:.3g}  " + "  ".join(
            f"{ap}: " + ("ERR" if "error" in rec["closures"][ap] else
                         f"dx1top {rec['closures'][ap]['diff_in_se']['x1_top10']:+.1f} SE dT {100 * rec['closures'][ap]['relative']['T_mid']:+.1f} %")
            for ap in CLOSURES) + ("" if rec["reproduces_stored"] else "  (maxwellian does NOT reproduce the stored NS)"),
            flush=True)
    summary = summarise(recs)
    data = {"what": __doc__.splitlines()[0], "source": str(a.compare.relative_to(ROOT)), "wall_s": time.perf_counter() - t0,
            "rows": recs, "summary": summary,
            "note": "diff = DSMC - Navier-Stokes; diff_in_se in units of the DSMC SE; relative to the NS value. "
                    "verdicts_agree is None where the DSMC verdict is 'none' (not resolved)."}
    a.out.write_text(json.dumps(data, indent=1))
    a.out.with_suffix(".md").write_text(markdown(data))
    figure(data, a.out.with_suffix(".png"))
    print(f"wrote {a.out}, {a.out.with_suffix('.md')} and {a.out.with_suffix('.png')}")
    return 0


BANDS = ((0.0, 0.25), (0.25, 1.0), (1.0, 10.0))


def summarise(recs: list) -> dict:
    out = {"reproduce_stored": int(sum(r["reproduces_stored"] for r in recs)), "points": len(recs), "by_closure": {}}
    for ap in CLOSURES:
        ok = [r for r in recs if "error" not in r["closures"][ap]]
        s = {"solved": len(ok), "failed": [r["name"] for r in recs if "error" in r["closures"][ap]]}
        for lo, hi in BANDS:
            band = [r for r in ok if lo <= r["knudsen"] < hi]
            key = f"Kn {lo:g}-{hi:g}"
            if not band:
                continue
            s[key] = {"points": len(band)}
            for k in KEYS:
                rel = np.array([abs(r["closures"][ap]["relative"][k]) for r in band if r["closures"][ap]["relative"][k] is not None])
                ins = np.array([abs(r["closures"][ap]["diff_in_se"][k]) for r in band if r["closures"][ap]["diff_in_se"][k] is not None])
                s[key][k] = {"median_abs_relative": float(np.median(rel)), "median_abs_in_se": float(np.median(ins)),
                             "within_3_se": int(np.sum(ins <= 3.0))}
        agree = [r["closures"][ap]["verdicts_agree"] for r in ok if r["closures"][ap]["verdicts_agree"] is not None]
        s["verdicts_agree"] = int(sum(agree))
        s["verdicts_resolved"] = len(agree)
        out["by_closure"][ap] = s
    # the points where all three closures solved: which one is nearest per quantity (count of points)
    both = [r for r in recs if all("error" not in r["closures"][ap] for ap in CLOSURES)]
    out["nearest"] = {k: {ap: int(sum(1 for r in both if min(CLOSURES, key=lambda c: abs(r["closures"][c]["diff"][k])) == ap))
                          for ap in CLOSURES} for k in KEYS}
    out["nearest_points"] = len(both)
    # how far the closures lie from each other, against how far the DSMC lies from the default one
    out["closure_spread"] = {}
    for k in KEYS:
        spread = np.array([max(abs(r["closures"][a][k] - r["closures"][b][k]) for a in CLOSURES for b in CLOSURES)
                           / r["dsmc"][k + "_se"] for r in both])
        dsmc = np.array([abs(r["closures"]["maxwellian"]["diff_in_se"][k]) for r in both])
        out["closure_spread"][k] = {"median_in_se": float(np.median(spread)), "max_in_se": float(np.max(spread)),
                                    "dsmc_minus_maxwellian_median_in_se": float(np.median(dsmc)),
                                    "points_where_spread_exceeds_half_the_dsmc_difference": int(np.sum(spread > 0.5 * dsmc))}
    low = sorted(recs, key=lambda r: r["knudsen"])[:2]
    out["lowest_knudsen"] = [{"name": r["name"], "knudsen": r["knudsen"],
                              # the top 10 % layer in local mean free paths at the top (Kn = max l/H is reached there)
                              "top_layer_in_mean_free_paths": 0.1 / r["knudsen"],
                              **{ap: (None if "error" in r["closures"][ap] else
                                      {k: r["closures"][ap]["relative"][k] for k in KEYS}) for ap in CLOSURES}}
                             for r in low]
    return out


def _f(x, fmt=".2g"):
    return "–" if x is None else format(x, fmt)


def markdown(data: dict) -> str:
    s = data["summary"]
    lines = ["# Column: DSMC against three Navier-Stokes closures (scripts/compare_column_closures.py)", "",
             f"The {s['points']} DSMC columns of `{data['source']}` against the BVP of the same case at first Sonine "
             "order with Maxwellian reference states (`maxwellian`, the default), with the Sonine cumulants (`sonine`) and "
             f"in the modified Sonine approximation (`modified_sonine`). The recomputed `maxwellian` BVP reproduces the stored "
             f"Navier-Stokes numbers at {s['reproduce_stored']}/{s['points']} points.", "",
             "## Median |DSMC − NS| by Knudsen band (relative to NS; in DSMC SE in brackets)", "",
             "| closure | Kn band | points | x1_bottom10 | x1_top10 | dz_cm | T_mid | verdicts agree (resolved) |",
             "|---|---|---|---|---|---|---|---|"]
    for ap in CLOSURES:
        c = s["by_closure"][ap]
        for lo, hi in BANDS:
            key = f"Kn {lo:g}-{hi:g}"
            if key not in c:
                continue
            b = c[key]
            cells = [f"{100 * b[k]['median_abs_relative']:.1f} % ({b[k]['median_abs_in_se']:.1f})" for k in KEYS]
            lines.append(f"| {ap} | {lo:g}–{hi:g} | {b['points']} | " + " | ".join(cells) + f" | |")
        lines.append(f"| {ap} | all | {c['solved']} | | | | | {c['verdicts_agree']} ({c['verdicts_resolved']}) |")
    lines += ["", "## The closures against each other", "",
              "| quantity | max \\|closure − closure\\| / SE, median over points | max over points | median \\|DSMC − maxwellian\\| / SE |",
              "|---|---|---|---|"]
    for k in KEYS:
        c = s["closure_spread"][k]
        lines.append(f"| {k} | {c['median_in_se']:.2g} | {c['max_in_se']:.2g} | {c['dsmc_minus_maxwellian_median_in_se']:.2g} |")
    lines += ["", f"Nearest closure per quantity (points where all three solved: {s['nearest_points']}):", "",
              "| quantity | " + " | ".join(CLOSURES) + " |", "|---|" + "---|" * len(CLOSURES)]
    for k in KEYS:
        lines.append(f"| {k} | " + " | ".join(str(s["nearest"][k][ap]) for ap in CLOSURES) + " |")
    lines += ["", "## All points (DSMC − NS, relative)", "",
              "| point | d | driving | top | m1/m2 | σ1/σ2 | α | Kn | " + " | ".join(
                  f"{k} {ap[:3]}" for k in ("x1_top10", "T_mid") for ap in CLOSURES) + " |",
              "|---|---|---|---|---|---|---|---|" + "---|" * (2 * len(CLOSURES))]
    for r in sorted(data["rows"], key=lambda r: r["knudsen"]):
        vals = []
        for k in ("x1_top10", "T_mid"):
            for ap in CLOSURES:
                c = r["closures"][ap]
                vals.append("–" if "error" in c else f"{100 * c['relative'][k]:+.1f} %")
        lines.append(f"| {r['name']} | {r['dim']} | {r['driving']} | {r['top']} | {r['mass_ratio']:.3g} | {r['size_ratio']:.3g} | "
                     f"{r['alpha']:.3g} | {r['knudsen']:.3g} | " + " | ".join(vals) + " |")
    fails = {ap: s["by_closure"][ap]["failed"] for ap in CLOSURES if s["by_closure"][ap]["failed"]}
    if fails:
        lines += ["", "Closures without a solution (outside their composition range or no steady column): "
                  + "; ".join(f"{ap}: {len(v)}" for ap, v in fails.items())]
    return "\n".join(lines) + "\n"


def figure(data: dict, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(15, 4.6))
    marks = {"maxwellian": ("o", "C0"), "sonine": ("s", "C1"), "modified_sonine": ("^", "C2")}
    for ax, k, lab in zip(axs, ("x1_top10", "x1_bottom10", "T_mid"),
                          ("x1 of the top 10 %", "x1 of the bottom 10 %", "T at z = H/2")):
        for ap in CLOSURES:
            m, col = marks[ap]
            kn, rel, err = [], [], []
            for r in data["rows"]:
                c = r["closures"][ap]
                if "error" in c:
                    continue
                ns = c[k]
                kn.append(r["knudsen"])
                rel.append(100 * c["relative"][k])
                err.append(100 * r["dsmc"][k + "_se"] / abs(ns))
            off = {"maxwellian": 0.97, "sonine": 1.0, "modified_sonine": 1.03}[ap]  # side by side in Kn
            ax.errorbar(np.array(kn) * off, rel, yerr=err, fmt=m, ms=4, color=col, mfc="none", lw=0.7, label=ap)
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xscale("log")
        ax.set(xlabel="Knudsen number Kn = max l/H (Navier-Stokes profile)",
               ylabel=f"(DSMC − NS)/NS [%]", title=lab)
        ax.grid(alpha=0.3)
    axs[0].legend(title="Navier-Stokes closure", fontsize=8)
    fig.suptitle("Column segregation: the Boltzmann equation (DSMC, ±1 SE) against three Navier-Stokes closures", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
