"""The DSMC column's time-step error under the two kick splits (issue 16 part 2: convergence in dt).

Reads the runs of scripts/dsmc_column_convergence.py on the bundled case (cases/column_dsmc.toml), one file
per split of the stochastic heating:

* ``benchmarks/dsmc_column_convergence_lie.json``: ``dsmc.split = "lie"`` (stream, collide, kick), dt x 1, 2, 3
  of the former automatic dt (0.15 mean collision times at the densest point);
* ``benchmarks/dsmc_column_convergence_strang.json``: ``dsmc.split = "strang"`` (stream, kick/2, collide, kick/2),
  dt x 2, 3, 4 of the same dt;
* ``benchmarks/dsmc_column_convergence_paired.json``: ``dsmc.split = "paired"`` (pairs of steps: stream, collide;
  stream, kick, collide, kick), dt x 2 ... 6, and cells x 2 and particles / 4 at dt x 3.

For each of x1_bottom10, x1_top10, dz_cm and T_mid it fits the Lie runs with Q(dt) = Q0 + a dt (weighted
least squares; the chi^2 says whether a straight line holds) and compares every strang and paired run with
that Q0, in combined SEs.  Writes ``benchmarks/dsmc_column_dt.{json,png}``.

    PYTHONPATH=src python scripts/fig_dsmc_column_dt.py
"""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
KEYS = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")
LABELS = {"x1_bottom10": r"$x_1$ bottom 10 %", "x1_top10": r"$x_1$ top 10 %", "dz_cm": r"$\Delta z_{cm}/H$",
          "T_mid": r"$T(H/2)/T_{bottom}$"}


def _dt_factor(run: dict, dt0: float) -> float:
    return float(run["numerics"]["dt"]) / dt0


def linear_fit(x, y, se):
    """Weighted least squares y = q0 + a x: (q0, q0_se, a, a_se, chi2, dof)."""
    x, y, w = np.asarray(x, float), np.asarray(y, float), 1.0 / np.asarray(se, float) ** 2
    A = np.stack([np.ones_like(x), x], axis=1)
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    c = cov @ (A.T @ (w * y))
    chi2 = float(np.sum(w * (y - A @ c) ** 2))
    return float(c[0]), float(math.sqrt(cov[0, 0])), float(c[1]), float(math.sqrt(cov[1, 1])), chi2, len(x) - 2


def analyse(lie: dict, others: dict) -> dict:
    """``others``: {split name: its convergence file}; every run of theirs against the lie fit's dt -> 0."""
    dt0 = float(lie["runs"]["base"]["numerics"]["dt"])
    out = {"dt_base": dt0, "lie_fit": {}, "lie_runs": {}}
    lie_runs = {n: r for n, r in lie["runs"].items() if r["numerics"]["cells"] == lie["runs"]["base"]["numerics"]["cells"]}
    for n, r in lie_runs.items():
        out["lie_runs"][n] = {"dt_factor": _dt_factor(r, dt0), **{k: r[k] for k in KEYS}, **{k + "_se": r[k + "_se"] for k in KEYS}}
    for k in KEYS:
        xs = [_dt_factor(r, dt0) for r in lie_runs.values()]
        q0, q0se, a, ase, chi2, dof = linear_fit(xs, [r[k] for r in lie_runs.values()], [r[k + "_se"] for r in lie_runs.values()])
        base = lie["runs"]["base"][k]
        out["lie_fit"][k] = {"q0": q0, "q0_se": q0se, "slope_per_base_dt": a, "slope_se": ase, "chi2": chi2, "dof": dof,
                             "error_at_base_dt_relative": (base - q0) / abs(q0)}
    for split, data in others.items():
        rows = {}
        for n, r in data["runs"].items():
            row = {"dt_factor": _dt_factor(r, dt0), "numerics": r["numerics"], "wall_s": r.get("wall_s")}
            for k in KEYS:
                f = out["lie_fit"][k]
                comb = math.hypot(r[k + "_se"], f["q0_se"])
                row[k] = r[k]
                row[k + "_se"] = r[k + "_se"]
                row[k + "_minus_lie_dt0"] = r[k] - f["q0"]
                row[k + "_relative"] = (r[k] - f["q0"]) / abs(f["q0"])
                row[k + "_in_combined_se"] = (r[k] - f["q0"]) / comb
            rows[n] = row
        out[split + "_runs"] = rows
        plain = [r for r in rows.values() if r["numerics"]["cells"] == lie["runs"]["base"]["numerics"]["cells"]
                 and r["numerics"]["particles"] == lie["runs"]["base"]["numerics"]["particles"]]
        out[split + "_worst_in_combined_se"] = {k: max(abs(r[k + "_in_combined_se"]) for r in plain) for k in KEYS}
        out[split + "_worst_relative"] = {k: max(abs(r[k + "_relative"]) for r in plain) for k in KEYS}
        out[split + "_worst_in_combined_se_all"] = max(out[split + "_worst_in_combined_se"].values())
        out[split + "_worst_relative_all"] = max(out[split + "_worst_relative"].values())
    return out


def figure(res: dict, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), constrained_layout=True)
    styles = {"strang": ("s", "C0", 'split "strang" (stream, kick/2, collide, kick/2)', -0.06),
              "paired": ("D", "C2", 'split "paired" (stream, collide; stream, kick, collide, kick)', 0.06)}
    for ax, k in zip(axes.ravel(), KEYS):
        lr = sorted(res["lie_runs"].values(), key=lambda r: r["dt_factor"])
        x = np.array([r["dt_factor"] for r in lr])
        ax.errorbar(x, [r[k] for r in lr], yerr=[r[k + "_se"] for r in lr], fmt="o", color="C3", capsize=3,
                    label='split "lie" (stream, collide, kick)')
        f = res["lie_fit"][k]
        xx = np.linspace(0.0, max(6.0, x.max()), 50)
        ax.plot(xx, f["q0"] + f["slope_per_base_dt"] * xx, "--", color="C3", lw=1,
                label=f"lie: straight line, $\\chi^2$ = {f['chi2']:.2f}/{f['dof']}")
        ax.axhspan(f["q0"] - f["q0_se"], f["q0"] + f["q0_se"], color="C3", alpha=0.12, lw=0)
        for split, (mk, col, lab, off) in styles.items():
            rows = res.get(split + "_runs", {})
            sr = sorted((r for n, r in rows.items() if "cells" not in n and "quarter" not in n),
                        key=lambda r: r["dt_factor"])
            ax.errorbar([r["dt_factor"] + off for r in sr], [r[k] for r in sr], yerr=[r[k + "_se"] for r in sr],
                        fmt=mk, color=col, capsize=3, label=lab)
            for n, r in rows.items():
                if "cells" in n or "quarter" in n:
                    ax.errorbar([r["dt_factor"] + 2 * off + 0.1], [r[k]], yerr=[r[k + "_se"]],
                                fmt="^" if "cells" in n else "v", color="C1" if "cells" in n else "C4", capsize=3,
                                label=f"{split}, " + ("cells x 2" if "cells" in n else "particles per cell / 4"))
        ax.axvline(3.0, color="0.6", lw=0.8, ls=":")
        ax.set_xlabel(r"dt / dt$_0$  (dt$_0$: 0.15 collision times, densest point)")
        ax.set_ylabel(LABELS[k])
        ax.set_xlim(-0.2, xx.max() + 0.3)
    axes[0, 0].legend(fontsize=7, loc="best")
    fig.suptitle("DSMC column (cases/column_dsmc.toml), 4 replicas x 3 diffusion times per point: the time-step error "
                 "of the kick splits\n(band: the lie runs' straight-line limit dt -> 0; dotted: the new default "
                 "dt = 3 dt$_0$)", fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main() -> None:
    bench = ROOT / "benchmarks"
    lie = json.loads((bench / "dsmc_column_convergence_lie.json").read_text())
    others = {s: json.loads((bench / f"dsmc_column_convergence_{s}.json").read_text()) for s in ("strang", "paired")
              if (bench / f"dsmc_column_convergence_{s}.json").exists()}
    res = analyse(lie, others)
    res["what"] = ("time-step error of the DSMC column under the two kick splits: the lie runs fitted with a "
                   "straight line in dt, every strang run against its dt -> 0 limit (scripts/fig_dsmc_column_dt.py)")
    (bench / "dsmc_column_dt.json").write_text(json.dumps(res, indent=2))
    figure(res, bench / "dsmc_column_dt.png")
    for k in KEYS:
        f = res["lie_fit"][k]
        print(f"{k}: lie dt->0 {f['q0']:.5f} +- {f['q0_se']:.5f}, error at dt0 {100 * f['error_at_base_dt_relative']:+.2f} %"
              f", chi2 {f['chi2']:.2f}/{f['dof']}")
    for split in others:
        for n, r in res[split + "_runs"].items():
            print(split, n, {k: f"{100 * r[k + '_relative']:+.2f} % ({r[k + '_in_combined_se']:+.1f} SE)" for k in KEYS})


if __name__ == "__main__":
    main()
