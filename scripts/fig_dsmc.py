"""Figures: DSMC of the homogeneous states against the kinetic core (issue 9).

* dsmc_temperature_ratio_alpha.png -- T1/T2 vs alpha in the review's Fig. 1 setting (d = 3, one
  material: m1/m2 = (sigma1/sigma2)^3, equal volumes: x2 = (sigma1/sigma2)^3 x1; sigma1/sigma2 = 1.5),
  free cooling and stochastic thermostat: DSMC points with standard-error bars on the first-Sonine
  (solid) and Maxwellian (dashed) curves; lower panel: the relative deviation DSMC/Sonine - 1.
* dsmc_distributions.png -- marginal and speed distributions of one DSMC HCS against Maxwellian
  and Sonine forms (the high-energy tail), as written by ``granhydro dsmc --out``.

Expected run time: ~2 min on two idle cores (``--quick``: a few seconds, noisy points).
"""

from __future__ import annotations

import argparse
import json
import pathlib

import numpy as np

from granhydro.dsmc import run_homogeneous
from granhydro.dsmc.figures import plot_distributions
from granhydro.kinetic import Mixture, homogeneous_state

ROOT = pathlib.Path(__file__).resolve().parents[1]


def fig1_mixture(alpha, w=1.5) -> Mixture:
    return Mixture.create(dim=3, mass_ratio=w**3, size_ratio=w, alpha=alpha, x_1=1.0 / (1.0 + w**3))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=str(ROOT / "figures"))
    a = ap.parse_args(argv)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    budget = dict(collisions=2e5, particles=1000, replicas=2, warmup=10.0) if a.quick else \
        dict(collisions=5e6, particles=10_000, replicas=8)
    alphas = [0.7, 0.9] if a.quick else [0.6, 0.7, 0.8, 0.9, 1.0]
    grid = np.linspace(0.5, 1.0, 101)
    fig, (ax, axd) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    rows = []
    for k, driving in enumerate(("free", "stochastic")):
        col = f"C{k}"
        son = homogeneous_state(fig1_mixture(grid), driving, "sonine").temperature_ratio
        mxw = homogeneous_state(fig1_mixture(grid), driving, "maxwellian").temperature_ratio
        ax.plot(grid, son, "-", color=col, label=f"{driving}: first Sonine")
        ax.plot(grid, mxw, "--", color=col, lw=0.8, label=f"{driving}: Maxwellian (Eq. 3.7.1)")
        for i, al in enumerate(alphas):
            r = run_homogeneous(fig1_mixture(al), driving, seed=100 * k + i, **budget)
            rows.append({"driving": driving, "alpha": al, **{key: v for key, v in r.as_dict().items()
                                                            if key not in ("inputs",)}})
            ax.errorbar(al, r.temperature_ratio, yerr=r.temperature_ratio_error, fmt="o", color=col, ms=4,
                        capsize=2, label="DSMC" if i == 0 and k == 0 else None)
            th = r.theory["temperature_ratio"]
            axd.errorbar(al, r.temperature_ratio / th - 1, yerr=r.temperature_ratio_error / th, fmt="o", color=col,
                         ms=4, capsize=2)
            if driving == "free" and i == len(alphas) // 2:
                plot_distributions(r, out / "dsmc_distributions.png")
    ax.set_ylabel(r"$T_1/T_2$")
    ax.set_title(r"review Fig. 1 setting: $d=3$, $\sigma_1/\sigma_2=1.5$, one material, equal volumes", fontsize=9)
    ax.legend(fontsize=7)
    axd.axhline(0, color="k", lw=0.6)
    axd.set_xlabel(r"$\alpha$")
    axd.set_ylabel("DSMC/Sonine - 1")
    fig.tight_layout()
    fig.savefig(out / "dsmc_temperature_ratio_alpha.png", dpi=120)
    plt.close(fig)
    (out / "dsmc_temperature_ratio_alpha.json").write_text(json.dumps(rows, indent=1))
    print(f"wrote {out / 'dsmc_temperature_ratio_alpha.png'} and {out / 'dsmc_distributions.png'}")


if __name__ == "__main__":
    main()
