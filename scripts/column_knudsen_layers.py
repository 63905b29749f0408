"""Where in the column does the Boltzmann equation leave Navier-Stokes? Wall layers or bulk (issue 16 part 4).

The driven column's Navier-Stokes profiles do not depend on its depth K = N sigma_12^(d-1) (the
stochastic column's equations scale with H), while the DSMC's do: a deeper column is less rarefied.
So the DSMC - Navier-Stokes differences of the same column at several depths separate the two
candidate causes:

* a Knudsen layer at a wall: a difference confined to a few mean free paths of the wall, the same
  function of the optical depth from that wall at every K, and a bulk that converges to
  Navier-Stokes as K grows;
* an error of the Navier-Stokes closure (its transport coefficients): a difference spread over the
  bulk that does not shrink with K.

A temperature jump or velocity slip at a wall is not confined to the wall layer: it shifts the
boundary condition of the whole bulk solution, by O(Kn).  So the decisive test is the scaling with
Kn of the differences in the four scalars with block SEs (x1_bottom10, x1_top10, dz_cm, T_mid): a
weighted least-squares line dq = a + b Kn through the runs (and any ``--summary`` files of earlier
runs of the same case at other depths).  An intercept a consistent with zero says the whole
difference is rarefaction, which vanishes in the hydrodynamic limit; a nonzero a is what Navier-Stokes
(this closure) gets wrong even there.

For each DSMC column run folder given (``granhydro run cases/column_dsmc.toml --set
scene.particles_per_area=N ...``; its profiles.h5 holds the DSMC cell averages with SEs and the
Navier-Stokes BVP in the group ``navier_stokes``), this computes per cell dx1 = x1_DSMC - x1_NS and
dT/T, the optical depth (number of local mean free paths l = 1/(n sigma_12^(d-1)), as the Navier-Stokes
Kn uses) from each wall, tau_top(z) = K int_z^1 n dz and tau_bottom(z) = K int_0^z n dz (n of the
Navier-Stokes profile in N/H units), and the SE-weighted mean of dx1 and dT/T over the bulk cells
that lie more than ``--bulk-depth`` mean free paths from both walls.

    PYTHONPATH=src python scripts/column_knudsen_layers.py DIR [DIR ...] [--summary FILE ...] [--bulk-depth 5]

Writes benchmarks/dsmc_column_layers.{json,png}; copies each run's profiles.csv and summary.json into
benchmarks/dsmc_column_thick/<name>/ so the figure can be redrawn from the repository.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import shutil
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def analyse(run: pathlib.Path, bulk_depth: float) -> dict:
    import h5py

    s = json.loads((run / "summary.json").read_text())
    K = float(s["inputs"]["depth_K"])
    with h5py.File(run / "profiles.h5", "r") as f:
        d = {k: np.asarray(f[k]) for k in ("z", "x1", "x1_se", "T", "T_se")}
        ns = {k: np.asarray(f["navier_stokes"][k]) for k in ("z", "n1", "n2", "x1", "T")}
    z = d["z"]
    x1_ns, T_ns = np.interp(z, ns["z"], ns["x1"]), np.interp(z, ns["z"], ns["T"])
    n_ns = ns["n1"] + ns["n2"]
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (n_ns[1:] + n_ns[:-1]) * np.diff(ns["z"]))])
    total = cum[-1]
    tau_bottom = K * np.interp(z, ns["z"], cum) / total  # n normalised to int n dz = 1 (N/H units)
    tau_top = K * (1.0 - np.interp(z, ns["z"], cum) / total)
    dx1, dx1_se = d["x1"] - x1_ns, d["x1_se"]
    dT, dT_se = d["T"] / T_ns - 1.0, d["T_se"] / T_ns
    bulk = (tau_top > bulk_depth) & (tau_bottom > bulk_depth)

    def wmean(v, e, sel):
        if not np.any(sel):
            return None, None
        # cells are correlated over a few cells: the SE of the mean is widened by sqrt(cells per mfp)
        w = 1.0 / np.maximum(e[sel], 1e-12) ** 2
        m = float(np.sum(w * v[sel]) / np.sum(w))
        cells_per_mfp = max(1.0, float(np.sum(sel)) / max(1.0, float(np.ptp(tau_top[sel]))))
        return m, float(np.sqrt(1.0 / np.sum(w)) * np.sqrt(cells_per_mfp))

    bx, bx_se = wmean(dx1, dx1_se, bulk)
    bT, bT_se = wmean(dT, dT_se, bulk)
    near_top = tau_top < 2.0
    tx, tx_se = wmean(dx1, dx1_se, near_top)
    return {"name": run.name, "K": K, "knudsen": float(s["navier_stokes"]["diagnostics"]["knudsen"]),
            "cells": int(z.size), "collisions": int(s["dsmc"]["collisions"]), "wall_time_s": float(s["dsmc"]["wall_time_s"]),
            "replicas": int(s["dsmc"]["numerics"]["replicas"]),
            "x1_top10": [s["dsmc"]["x1_top10"], s["dsmc"]["x1_top10_se"], s["navier_stokes"]["x1_top10"]],
            "x1_bottom10": [s["dsmc"]["x1_bottom10"], s["dsmc"]["x1_bottom10_se"], s["navier_stokes"]["x1_bottom10"]],
            "T_mid": [s["dsmc"]["T_mid"], s["dsmc"]["T_mid_se"], s["navier_stokes"]["T_mid"]],
            "bulk": {"depth_mfp": bulk_depth, "cells": int(bulk.sum()), "z_range": [float(z[bulk].min()), float(z[bulk].max())] if bulk.any() else None,
                     "dx1": bx, "dx1_se": bx_se, "dT_rel": bT, "dT_rel_se": bT_se},
            "top_two_mfp": {"cells": int(near_top.sum()), "dx1": tx, "dx1_se": tx_se},
            "profile": {"z": z.tolist(), "tau_top": tau_top.tolist(), "tau_bottom": tau_bottom.tolist(),
                        "dx1": dx1.tolist(), "dx1_se": dx1_se.tolist(), "dT_rel": dT.tolist(), "dT_rel_se": dT_se.tolist()}}


SCALARS = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")


def scalars(summary: dict, name: str) -> dict:
    d, ns = summary["dsmc"], summary["navier_stokes"]
    return {"name": name, "knudsen": float(ns["diagnostics"]["knudsen"]), "K": float(summary["inputs"]["depth_K"]),
            **{k: {"dsmc": float(d[k]), "se": float(d[k + "_se"]), "ns": float(ns[k]), "diff": float(d[k] - ns[k])}
               for k in SCALARS}}


def fit_in_kn(points: list) -> dict:
    """Weighted least squares dq = a + b Kn per scalar, with the parameter SEs and chi^2/dof."""
    out = {}
    kn = np.array([p["knudsen"] for p in points])
    for k in SCALARS:
        y = np.array([p[k]["diff"] for p in points])
        e = np.array([p[k]["se"] for p in points])
        A = np.vstack([np.ones_like(kn), kn]).T / e[:, None]
        cov = np.linalg.inv(A.T @ A)
        a, b = cov @ (A.T @ (y / e))
        chi2 = float(np.sum(((y - a - b * kn) / e) ** 2))
        ns = points[0][k]["ns"]
        out[k] = {"intercept": float(a), "intercept_se": float(np.sqrt(cov[0, 0])), "slope": float(b),
                  "slope_se": float(np.sqrt(cov[1, 1])), "chi2_per_dof": chi2 / max(1, len(points) - 2),
                  "intercept_in_se": float(a / np.sqrt(cov[0, 0])), "ns": ns,
                  "intercept_relative": float(a / ns) if ns else None, "points": len(points)}
    return out


def figure(recs: list, path: pathlib.Path, points: list | None = None, fit: dict | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 4, figsize=(21, 4.8))
    for i, r in enumerate(sorted(recs, key=lambda r: r["K"])):
        p = {k: np.asarray(v) for k, v in r["profile"].items()}
        col = f"C{i}"
        lab = f"K = {r['K']:.3g} (Kn = {r['knudsen']:.2g})"
        every = max(1, p["z"].size // 80)
        sl = slice(None, None, every)
        axs[0].errorbar(p["z"][sl], p["dx1"][sl], yerr=p["dx1_se"][sl], fmt=".", ms=3, lw=0.6, color=col, label=lab)
        top = p["z"] > 0.5
        axs[1].errorbar(p["tau_top"][top][::every], p["dx1"][top][::every], yerr=p["dx1_se"][top][::every], fmt=".",
                        ms=3, lw=0.6, color=col, label=lab)
        axs[2].errorbar(p["z"][sl], 100 * p["dT_rel"][sl], yerr=100 * p["dT_rel_se"][sl], fmt=".", ms=3, lw=0.6, color=col,
                        label=lab)
        if r["bulk"]["dx1"] is not None:
            lo, hi = r["bulk"]["z_range"]
            axs[0].hlines(r["bulk"]["dx1"], lo, hi, color=col, lw=2)
            axs[2].hlines(100 * r["bulk"]["dT_rel"], lo, hi, color=col, lw=2)
    for ax in axs:
        ax.axhline(0, color="k", lw=0.6)
        ax.grid(alpha=0.3)
    axs[0].set(xlabel="z / H", ylabel=r"$x_1^{DSMC} - x_1^{NS}$",
               title="composition difference\n(bars: bulk means, > 5 mfp from both walls)")
    axs[1].set_xscale("log")
    axs[1].set(xlabel="mean free paths from the top wall (optical depth)", ylabel=r"$x_1^{DSMC} - x_1^{NS}$",
               title="upper half against the distance from the top wall")
    axs[2].set(xlabel="z / H", ylabel=r"$T^{DSMC}/T^{NS} - 1$ [%]", title="temperature difference")
    axs[0].legend(fontsize=8)
    if points:
        kn = np.array([p["knudsen"] for p in points])
        xs = np.linspace(0.0, 1.1 * kn.max(), 50)
        for i, (k, lab) in enumerate((("x1_top10", "x1_top10"), ("x1_bottom10", "x1_bottom10"), ("T_mid", "T_mid"),
                                       ("dz_cm", "dz_cm"))):
            ns = points[0][k]["ns"]
            y = np.array([100 * p[k]["diff"] / abs(ns) for p in points])
            e = np.array([100 * p[k]["se"] / abs(ns) for p in points])
            axs[3].errorbar(kn, y, yerr=e, fmt="os^v"[i], color=f"C{i + 4}", ms=5, mfc="none", label=lab)
            if fit:
                f = fit[k]
                axs[3].plot(xs, 100 * (f["intercept"] + f["slope"] * xs) / abs(ns), "-", color=f"C{i + 4}", lw=0.8)
        axs[3].axhline(0, color="k", lw=0.6)
        axs[3].grid(alpha=0.3)
        axs[3].set(xlabel="Kn = max l/H", ylabel="(DSMC − NS)/|NS| [%]",
                   title="four scalars against Kn, fits a + b Kn\n(a: what remains at Kn → 0)")
        axs[3].legend(fontsize=8)
    fig.suptitle("Driven column (cases/column_dsmc.toml) at several depths: DSMC of the Boltzmann equation minus "
                 "Navier-Stokes (the same NS profile at every depth), ±1 SE", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=pathlib.Path)
    p.add_argument("--bulk-depth", type=float, default=5.0)
    p.add_argument("--out", type=pathlib.Path, default=ROOT / "benchmarks" / "dsmc_column_layers.json")
    p.add_argument("--keep", type=pathlib.Path, default=ROOT / "benchmarks" / "dsmc_column_thick")
    p.add_argument("--summary", nargs="*", type=pathlib.Path, default=[],
                   help="summary.json files of earlier runs of the same case at other depths (scalars only)")
    a = p.parse_args(argv)
    recs = [analyse(r, a.bulk_depth) for r in a.runs]
    points = [scalars(json.loads((r / "summary.json").read_text()), r.name) for r in a.runs]
    points += [scalars(json.loads(f.read_text()), str(f.relative_to(ROOT) if f.is_relative_to(ROOT) else f))
               for f in a.summary]
    fit = fit_in_kn(points) if len(points) >= 3 else None
    for run in a.runs:
        dest = a.keep / run.name
        dest.mkdir(parents=True, exist_ok=True)
        for name in ("profiles.csv", "profiles.h5", "summary.json"):
            shutil.copy2(run / name, dest / name)
    for r in recs:
        b = r["bulk"]
        print(f"{r['name']:10s} K {r['K']:5.3g} Kn {r['knudsen']:.3g}: x1_top10 {r['x1_top10'][0]:.4f} +- {r['x1_top10'][1]:.4f} "
              f"(NS {r['x1_top10'][2]:.4f}); bulk dx1 = {b['dx1']:+.4f} +- {b['dx1_se']:.4f}, dT/T = {100 * b['dT_rel']:+.2f} "
              f"+- {100 * b['dT_rel_se']:.2f} % over {b['cells']} cells; top 2 mfp dx1 = {r['top_two_mfp']['dx1']:+.4f}")
    if fit:
        for k, f in fit.items():
            print(f"{k:12s} DSMC - NS = ({f['intercept']:+.4f} +- {f['intercept_se']:.4f}) + ({f['slope']:+.4f} +- "
                  f"{f['slope_se']:.4f}) Kn  (intercept {f['intercept_in_se']:+.1f} SE, {100 * (f['intercept_relative'] or 0):+.1f} % "
                  f"of NS; chi2/dof {f['chi2_per_dof']:.2f}, {f['points']} runs)")
    data = {"what": __doc__.splitlines()[0], "bulk_depth_mfp": a.bulk_depth,
            "scalars": points, "fit_in_knudsen": fit,
            "runs": {r["name"]: r for r in recs},
            "note": "dx1 = x1_DSMC - x1_NS per DSMC cell; optical depth in local mean free paths l = 1/(n sigma_12^(d-1)) "
                    "of the Navier-Stokes profile; bulk = cells more than bulk_depth_mfp from both walls (SE of the "
                    "weighted mean widened by sqrt(cells per mean free path) for the correlation of neighbouring cells)"}
    a.out.write_text(json.dumps(data, indent=1))
    figure(recs, a.out.with_suffix(".png"), points, fit)
    print(f"wrote {a.out} and {a.out.with_suffix('.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
