"""Particles per cell in the DSMC column: the scan, and the many-particle limit it extrapolates to.

DSMC's particle-count error is O(1/N_cell) (correlations between the particles of a cell; here also the
locally balanced thermostat, which returns each cell's dissipated energy to the same few particles).
This script runs one column case (default the bundled ``cases/column_dsmc.toml``) at several
``dsmc.particles_per_cell`` values, each with the full estimator of :mod:`granhydro.dsmc.column`
(replicas, blocking, control variates) and a fixed sampling length, and fits every one of the four
numbers (x1_bottom10, x1_top10, dz_cm, T_mid) by weighted least squares as

    Q(N) = Q_inf + c / N        (N = particles per cell)

giving Q_inf with its SE, c, the chi^2 of the fit, and the bias Q(N) - Q_inf predicted at each N, in
units of Q_inf and of the run's own SE.  The default particle count of the column
(``granhydro.dsmc.column.DEFAULTS["particles_per_cell"]``) is chosen from this file.

Each finished point is written to the JSON at once (a killed scan loses nothing it had finished; a re-run
with the same --out continues).

    PYTHONPATH=src python scripts/dsmc_column_particles.py [--per-cell 15 30 60 120 240]
        [--diffusion-times 4] [--seed 3000] [--threads 2] [--out benchmarks/dsmc_column_particles.json]

Writes the JSON and a figure beside it (``.png``): each number against 1/N with the fitted line.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
KEYS = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")


def _seeds_module():
    spec = importlib.util.spec_from_file_location("dsmc_column_seeds", ROOT / "scripts" / "dsmc_column_seeds.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def fit_inverse_n(ns, vals, ses) -> dict:
    """Weighted least squares of vals = q_inf + c/N; SEs from the covariance scaled by max(1, chi2/dof)."""
    ns, v, s = (np.asarray(a, float) for a in (ns, vals, ses))
    A = np.stack([np.ones_like(ns), 1.0 / ns], axis=1)
    w = 1.0 / s ** 2
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    coef = cov @ (A.T @ (w * v))
    res = v - A @ coef
    chi2 = float(np.sum(w * res ** 2))
    dof = max(1, len(v) - 2)
    scale = max(1.0, chi2 / dof) if len(v) > 2 else 1.0
    cov = cov * scale
    q, c = float(coef[0]), float(coef[1])
    return {"q_inf": q, "q_inf_se": float(math.sqrt(cov[0, 0])), "c": c, "c_se": float(math.sqrt(cov[1, 1])),
            "chi2": chi2, "dof": len(v) - 2, "covariance_scaled_by": scale,
            "bias_relative": {f"{n:g}": c / n / q for n in ns},
            "bias_in_se": {f"{n:g}": c / n / se for n, se in zip(ns, s)}}


def figure(doc: dict, path: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = doc["rows"]
    fig, axes = plt.subplots(1, 4, figsize=(13.5, 3.5), constrained_layout=True)
    x = np.array([1.0 / r["per_cell"] for r in rows])
    for ax, k in zip(axes, KEYS):
        v = np.array([r[k] for r in rows])
        e = np.array([r[k + "_se"] for r in rows])
        ax.errorbar(x, v, yerr=e, fmt="o", ms=4, capsize=2, label="DSMC ± SE")
        f = doc.get("fit", {}).get(k)
        if f:
            xx = np.linspace(0.0, x.max() * 1.05, 50)
            ax.plot(xx, f["q_inf"] + f["c"] * xx, "k-", lw=1, label=r"fit $Q_\infty + c/N$")
            ax.errorbar([0.0], [f["q_inf"]], yerr=[f["q_inf_se"]], fmt="s", color="C3", ms=5, capsize=2,
                        label=r"$Q_\infty$ (extrapolated)")
        ax.set_xlabel("1 / (particles per cell)")
        ax.set_ylabel(k + (" (T_bottom)" if k == "T_mid" else " (H)" if k == "dz_cm" else ""))
        ax.set_title(k, fontsize=9)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{doc['case']}: particle-count scan, {doc['diffusion_times']:g} diffusion times x "
                 f"{rows[0]['replicas'] if rows else '?'} replicas per point", fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "column_dsmc.toml"))
    ap.add_argument("--per-cell", type=float, nargs="+", default=[15, 30, 60, 120, 240])
    ap.add_argument("--diffusion-times", type=float, default=4.0)
    ap.add_argument("--seed", type=int, default=3000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "dsmc_column_particles.json"))
    a = ap.parse_args(argv)
    seeds = _seeds_module()
    out = pathlib.Path(a.out)
    case = pathlib.Path(a.case)
    rel = str(case.relative_to(ROOT) if case.is_relative_to(ROOT) else case)
    doc = json.loads(out.read_text()) if out.exists() else {}
    same = doc.get("case") == rel and doc.get("set") == a.set and doc.get("diffusion_times") == a.diffusion_times
    rows = doc.get("rows", []) if same else []
    doc = {"what": __doc__.split("\n")[0], "case": rel, "set": a.set, "diffusion_times": a.diffusion_times,
           "seed": a.seed, "threads": a.threads, "rows": rows,
           "command": "PYTHONPATH=src python scripts/dsmc_column_particles.py " + " ".join(argv or [])}
    done = {r["per_cell"] for r in rows}
    for i, ppc in enumerate(a.per_cell):
        if ppc in done:
            continue
        # a different seed per point: the points are independent
        row = seeds.run_seed(case, a.set + [f"dsmc.particles_per_cell={ppc:g}"], a.seed + i, a.diffusion_times,
                             a.threads)
        row.pop("block_series", None)
        row["per_cell"] = ppc
        rows.append(row)
        rows.sort(key=lambda r: r["per_cell"])
        doc["rows"] = rows
        out.write_text(json.dumps(doc, indent=1))
        print(f"{ppc:g} per cell: " + ", ".join(f"{k} {row[k]:.5g} ± {row[k + '_se']:.2g}" for k in KEYS)
              + f"  ({row['wall_s']:.0f} s)", flush=True)
    if len(rows) >= 2:
        ns = [r["per_cell"] for r in rows]
        doc["fit"] = {k: fit_inverse_n(ns, [r[k] for r in rows], [r[k + "_se"] for r in rows]) for k in KEYS}
        for k in KEYS:
            f = doc["fit"][k]
            print(f"{k}: Q_inf {f['q_inf']:.5g} ± {f['q_inf_se']:.2g}, c {f['c']:.3g} ± {f['c_se']:.2g}, "
                  f"chi2 {f['chi2']:.2f}/{f['dof']}; bias " +
                  ", ".join(f"{n}: {100 * b:+.2f} %" for n, b in f["bias_relative"].items()))
        figure(doc, out.with_suffix(".png"))
    out.write_text(json.dumps(doc, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
