"""Figures of DSMC homogeneous states (matplotlib, Agg; imported lazily)."""

from __future__ import annotations

import math
import pathlib

import numpy as np

from .homogeneous import DSMCResult, sonine_marginal, sonine_speed_distribution

__all__ = ["plot_distributions"]


def plot_distributions(res: DSMCResult, path) -> pathlib.Path:
    """Marginal f_i(c_x) (log scale) and Phi_i(c)/Phi_i^Maxwell(c) incl. the high-energy tail,
    DSMC histograms (Poisson error bars) against the Maxwellian and first-Sonine forms (Eq. 3.4)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dist = res.distributions
    d = dist["dim"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.3))
    colors = ("C0", "C3")
    for k in range(2):
        ce, se = dist["component_edges"][k], dist["speed_edges"][k]
        cx, c = 0.5 * (ce[1:] + ce[:-1]), 0.5 * (se[1:] + se[:-1])
        th = dist["theta"][k]
        ct, cm = dist["cumulants_theory"][k], dist["cumulants_measured"][k]
        ok = dist["marginal"][k] > 0
        axes[0].errorbar(cx[ok], dist["marginal"][k][ok], yerr=dist["marginal_error"][k][ok], fmt=".", ms=3,
                         color=colors[k], label=f"DSMC species {k + 1}")
        axes[0].plot(cx, sonine_marginal(cx, th, 0.0), "-", color=colors[k], lw=0.8, alpha=0.6)
        axes[0].plot(cx, sonine_marginal(cx, th, ct), "--", color=colors[k], lw=0.8)
        phim = sonine_speed_distribution(c, th, 0.0, d)
        ok = (dist["phi"][k] > 0) & (dist["phi_error"][k] < 0.25 * phim)
        axes[1].errorbar(c[ok] * math.sqrt(th), dist["phi"][k][ok] / phim[ok], yerr=dist["phi_error"][k][ok] / phim[ok],
                         fmt=".", ms=3, color=colors[k], label=f"DSMC species {k + 1} (c = {cm:+.4f})")
        axes[1].plot(c * math.sqrt(th), sonine_speed_distribution(c, th, ct, d) / phim, "--", color=colors[k],
                     lw=1, label=f"first Sonine, c = {ct:+.4f} (theory)")
    axes[0].set_yscale("log")
    axes[0].set_ylim(bottom=max(1e-9, axes[0].get_ylim()[0]))
    axes[0].set_xlabel(r"$c_x = v_x/v_0$")
    axes[0].set_ylabel(r"marginal $f_i(c_x)$")
    axes[0].set_title("marginals: solid Maxwellian, dashed Sonine (Eq. 3.4)", fontsize=9)
    axes[0].legend(fontsize=8)
    axes[1].axhline(1.0, color="k", lw=0.6)
    axes[1].set_xlabel(r"$\theta_i^{1/2} c$ (speed in thermal units of species $i$)")
    axes[1].set_ylabel(r"$\Phi_i(c)/\Phi_i^{\rm M}(c)$")
    axes[1].set_ylim(0.0, 2.0)
    axes[1].set_title("deviation from the Maxwellian, high-energy tail", fontsize=9)
    axes[1].legend(fontsize=7, loc="upper left")
    inp = res.inputs
    fig.suptitle(f"DSMC {inp['driving']}: d={inp['dim']}, m1/m2={inp['mass_ratio']:g}, s1/s2={inp['size_ratio']:g}, "
                 f"alpha=({inp['alpha_11']:g},{inp['alpha_22']:g},{inp['alpha_12']:g}), x1={inp['x_1']:g}; "
                 f"T1/T2 = {res.temperature_ratio:.5f} +- {res.temperature_ratio_error:.5f} "
                 f"(Sonine {res.theory['temperature_ratio']:.5f})", fontsize=9)
    fig.tight_layout()
    out = pathlib.Path(path)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
