"""Regenerate the review's kinetic-theory curves as PNGs (first Sonine, Maxwellian reference state;
Figs. 5-6 at second Sonine order with the Sonine reference state).

Figures (review numbering):
  fig01_temperature_ratio.png   T1/T2 vs sigma1/sigma2, same material, equal volumes, alpha = 0.78, d = 3:
                                free cooling (3.3.1) and stochastic driving (3.7)
  fig02_tracer_diffusion.png    tracer D* of Sec. 5.1 (= 2 D*/X of Eq. 8.26) vs alpha, d = 2, sigma1/sigma2 = m1/m2
  fig03_viscosity_mass.png      eta*(alpha)/eta*(1) vs m1/m2, sigma1 = sigma2, x1 = 1/2, Gaussian thermostat, d = 3
  fig04_viscosity_size.png      eta*(alpha)/eta*(1) vs sigma1/sigma2, m1/m2 = 4, x1 = 1/2, Gaussian thermostat
  fig05_einstein_gaussian.png   modified Einstein ratio epsilon (Eq. 6.3) vs alpha_12, Gaussian thermostat,
                                cases (a)-(c) of the review, Sonine orders 1-3, d = 3 and 2 (kinetic.tracer_diffusion)
  fig06_einstein_stochastic.png the same for the stochastic thermostat
  fig08_bne_same_material.png   BNE/RBNE from theta = 1 (Eq. 9.10), same material, equal volumes, d = 3
  fig09_bne_composition.png     theta = 1 lines, alpha = 0.7, x1 = 0, 0.3, 0.7, d = 3
  fig10_bne_inelasticity.png    theta = 1 lines, x1 = 1/2, alpha = 0.9, 0.8, 0.5, d = 3
The uniform-shear-flow figures (11-13) are made by scripts/fig_usf.py.

Usage: python scripts/fig_kinetic.py [--out figures] [--quick]
"""

from __future__ import annotations

import argparse
import logging
import pathlib
import time
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granhydro.kinetic import (Mixture, TransportWarning, homogeneous_state, tracer_diffusion,  # noqa: E402
                               transport_coefficients)

log = logging.getLogger("fig_kinetic")


def _save(fig, out: pathlib.Path, name: str) -> pathlib.Path:
    path = out / name
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    log.info("wrote %s", path)
    return path


def fig01(out, n):
    w = np.linspace(1.0, 5.0, n)
    mix = Mixture(3, w**3, w, 0.78, 0.78, 0.78, 1.0 / (1.0 + w**3))  # x2/x1 = w^3: equal total volumes
    fig, ax = plt.subplots(figsize=(5, 4))
    for drv, ls in (("stochastic", "-"), ("free", "--")):
        ax.plot(w, homogeneous_state(mix, drv).temperature_ratio, ls, label=f"{drv} (Maxwellian $c_i=0$)")
        ax.plot(w, homogeneous_state(mix, drv, "sonine").temperature_ratio, ls, lw=0.8, alpha=0.6,
                label=f"{drv}, Sonine $c_i$")
    ax.set(yscale="log", xlabel=r"$\sigma_1/\sigma_2$", ylabel=r"$T_1/T_2$", title=r"Fig. 1: $\alpha=0.78$, $d=3$, same material")
    ax.legend(fontsize=8)
    return _save(fig, out, "fig01_temperature_ratio.png")


def fig02(out, n):
    alpha = np.linspace(0.5, 1.0, n)
    fig, ax = plt.subplots(figsize=(5, 4))
    for mu in (0.25, 1.0, 4.0):
        mix = Mixture(2, mu, mu, alpha, alpha, alpha, 0.0)
        tc = transport_coefficients(mix, "free", on_invalid="ignore")
        ax.plot(alpha, 2.0 * tc.D_star / mix.mass_density, label=rf"$\mu=\omega={mu:g}$")
    ax.set(xlabel=r"$\alpha$", ylabel=r"$D^*=(m_1m_2/\rho)\nu_0 D/T$ (Sec. 5.1)", yscale="log",
           title="Fig. 2: tracer diffusion, $d=2$, free cooling")
    ax.legend(fontsize=8)
    return _save(fig, out, "fig02_tracer_diffusion.png")


def _eta_ratio(dim, mu, w, alpha):
    tc = transport_coefficients(Mixture(dim, mu, w, alpha, alpha, alpha, 0.5), "gaussian", on_invalid="ignore")
    el = transport_coefficients(Mixture(dim, mu, w, 1.0, 1.0, 1.0, 0.5), "gaussian")
    return tc.eta_star / el.eta_star


def _eta_figure(out, x, eta_of, xlabel, title, name):
    """eta*(alpha)/eta*(1) against one mixture parameter for alpha = 0.9, 0.8, 0.7 (Figs. 3 and 4)."""
    fig, ax = plt.subplots(figsize=(5, 4))
    for a in (0.9, 0.8, 0.7):
        ax.plot(x, eta_of(a), label=rf"$\alpha={a}$")
    ax.set(xlabel=xlabel, ylabel=r"$\eta^*(\alpha)/\eta^*(1)$", title=title)
    ax.legend(fontsize=8)
    return _save(fig, out, name)


def fig03(out, n):
    mu = np.linspace(1.0, 10.0, n)
    return _eta_figure(out, mu, lambda a: _eta_ratio(3, mu, 1.0, a), r"$m_1/m_2$",
                       r"Fig. 3: $\sigma_1=\sigma_2$, $x_1=1/2$, Gaussian thermostat", "fig03_viscosity_mass.png")


def fig04(out, n):
    w = np.linspace(1.0, 5.0, n)
    return _eta_figure(out, w, lambda a: _eta_ratio(3, 4.0, w, a), r"$\sigma_1/\sigma_2$",
                       r"Fig. 4: $m_1/m_2=4$, $x_1=1/2$, Gaussian thermostat", "fig04_viscosity_size.png")


FIG56_CASES = (  # review Figs. 5-6, sigma_1/sigma_2 = 1
    ("(a) $\\alpha_{22}=\\alpha_{12}$, $m_1/m_2=5$", 5.0, None),
    ("(b) $\\alpha_{22}=\\alpha_{12}$, $m_1/m_2=0.5$", 0.5, None),
    ("(c) $\\alpha_{22}=0.5$, $m_1/m_2=10$", 10.0, 0.5),
)


def _einstein_figure(out, n, driving, fig_no):
    """Modified Einstein ratio eps (Eq. 6.3) vs alpha_12 at Sonine orders 1, 2 (and 3), d = 3 and 2."""
    a12 = np.linspace(0.5, 1.0, n)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, dim in zip(axes, (3, 2)):
        for (label, mu, a22), col in zip(FIG56_CASES, ("C0", "C1", "C2")):
            mix = Mixture(dim, mu, 1.0, a12, a12 if a22 is None else a22, a12, 0.0)
            for order, ls, lw in ((2, "-", 1.6), (3, ":", 1.2), (1, "--", 0.8)):
                r = tracer_diffusion(mix, driving, order)
                eps = np.where(r.valid, r.eps, np.nan)  # order 3 crosses D's pole in case (c), Gaussian, d = 2
                ax.plot(a12, eps, ls, color=col, lw=lw, label=f"{label}, order {order}" if dim == 3 else None)
        ax.axhline(1.0, color="0.6", lw=0.6)
        ax.set(xlabel=r"$\alpha_{12}$", title=f"d = {dim}")
    axes[0].set_ylabel(r"modified Einstein ratio $\epsilon$ (Eq. 6.3)")
    axes[0].legend(fontsize=6.5, ncol=1)
    fig.suptitle(f"Fig. {fig_no}: {driving} thermostat, tracer limit, Sonine orders 1 (dashed), 2 (solid), "
                 "3 (dotted); $c_1$ in the sources, Maxwellian collision integrals", fontsize=9)
    return _save(fig, out, f"fig{fig_no:02d}_einstein_{driving}.png")


def fig05(out, n):
    return _einstein_figure(out, n, "gaussian", 5)


def fig06(out, n):
    return _einstein_figure(out, n, "stochastic", 6)


def _theta_map(dim, mu, w, alpha, x1):
    return homogeneous_state(Mixture(dim, mu, w, alpha, alpha, alpha, x1), "stochastic").theta_bne


def fig08(out, n):
    w = np.geomspace(1.0001, 20.0, n)
    alpha = np.linspace(0.3, 0.999, n)
    W, A = np.meshgrid(w, alpha)
    th = _theta_map(3, W**3, W, A, 1.0 / (1.0 + W**3))
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.contourf(W, A, th > 1, levels=[-0.5, 0.5, 1.5], colors=["#f4d7c4", "#c9ddf2"], alpha=0.8)
    ax.contour(W, A, th, levels=[1.0], colors="k")
    ax.text(1.3, 0.4, "RBNE", fontsize=11)
    ax.text(10, 0.35, "BNE", fontsize=11)
    ax.axhline(0.78, ls=":", color="gray")
    ax.set(xscale="log", xlabel=r"$\sigma_1/\sigma_2$", ylabel=r"$\alpha$",
           title="Fig. 8: same material, equal volumes, $d=3$ (stochastic)")
    return _save(fig, out, "fig08_bne_same_material.png")


def _theta_lines(out, name, title, settings):
    w = np.linspace(1.0, 5.0, 2 * settings["n"])
    mu = np.geomspace(0.1, 2.0, 2 * settings["n"])
    W, MU = np.meshgrid(w, mu)
    fig, ax = plt.subplots(figsize=(5, 4))
    for (label, alpha, x1), col in zip(settings["lines"], ("C0", "C1", "C2")):
        th = _theta_map(3, MU, W, alpha, x1)
        ax.contour(W, 1.0 / MU, th, levels=[1.0], colors=col)
        ax.plot([], [], color=col, label=label)
    ax.set(xlabel=r"$\sigma_1/\sigma_2$", ylabel=r"$m_2/m_1$", yscale="log", title=title)
    ax.text(1.1, 6, "BNE ($\\theta>1$) above", fontsize=9)
    ax.text(3.5, 0.6, "RBNE below", fontsize=9)
    ax.legend(fontsize=8)
    return _save(fig, out, name)


def fig09(out, n):
    return _theta_lines(out, "fig09_bne_composition.png", r"Fig. 9: $\theta=1$, $\alpha=0.7$, $d=3$",
                        {"n": n, "lines": [(rf"$x_1={x}$", 0.7, x) for x in (0.0, 0.3, 0.7)]})


def fig10(out, n):
    return _theta_lines(out, "fig10_bne_inelasticity.png", r"Fig. 10: $\theta=1$, $x_1=1/2$, $d=3$",
                        {"n": n, "lines": [(rf"$\alpha={a}$", a, 0.5) for a in (0.9, 0.8, 0.5)]})


FIGURES = {"1": fig01, "2": fig02, "3": fig03, "4": fig04, "5": fig05, "6": fig06, "8": fig08, "9": fig09, "10": fig10}


def main(argv=None) -> list[pathlib.Path]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="figures")
    ap.add_argument("--quick", action="store_true", help="coarse grids (smoke test)")
    ap.add_argument("--only", nargs="*", choices=sorted(FIGURES), help="figure numbers to make")
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    n = 12 if a.quick else 120
    paths = []
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TransportWarning)
        for key in a.only or FIGURES:
            paths.append(FIGURES[key](out, n))
    log.info("%d figures in %.1f s", len(paths), time.perf_counter() - t0)
    return paths


if __name__ == "__main__":
    main()
