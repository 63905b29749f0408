"""How much the kinetic approximation moves what users compute (issue 8, part 3).

Side by side for approximation = maxwellian, sonine and modified_sonine:

* fig_approx_kc.png: the HCS critical wavenumbers k_perp_c (Eq. 8.21) and k_par_c (max Re s_n = 0,
  Eq. 8.28) against alpha for the review's Fig. 7 mixture (d = 3, x1 = 0.2, sigma1/sigma2 = 1,
  m1/m2 = 4, one alpha for all pairs, free cooling); lower panel: relative change against sonine.
* fig_approx_bne.png: the BNE/RBNE boundary in the review's Fig. 8 plane (same material,
  m1/m2 = (sigma1/sigma2)^3, equal volumes x1 = 1/(1 + (sigma1/sigma2)^3), d = 3):
  left, theta = 1 (Eq. 9.10) under the stochastic thermostat, which at this order is the sign of
  Lambda_12 (D' = 0; the same holds for the Gaussian thermostat), so the MSA cannot move it;
  right, Lambda_12 = 0 (Eq. 9.5) with free-cooling coefficients at g* = -1, where D' != 0 and the
  collision frequencies enter, with the edge of the region each approximation flags invalid
  (dashed): most of this plane (a large, heavy minority species 1) is flagged in free cooling.
* approximations_table.md / .json: the numbers, and the relative shifts.

Where an approximation flags its coefficients invalid (granhydro transport's ``valid``), the curve
is drawn dashed and the table marks the value with '*'.  Run time: ~10-60 s (--quick: ~5 s).

Usage: python scripts/fig_approximations.py [--out figures] [--quick]
"""

from __future__ import annotations

import argparse
import json
import logging
import pathlib
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

from granhydro.kinetic import (APPROXIMATIONS, Mixture, TransportWarning, homogeneous_state,  # noqa: E402
                               transport_coefficients)
from granhydro.linear import critical_wavenumbers  # noqa: E402

log = logging.getLogger("fig_approximations")
FIG7 = dict(dim=3, mass_ratio=4.0, size_ratio=1.0, x_1=0.2)
STYLE = {"maxwellian": ("C0", "Maxwellian"), "sonine": ("C1", "first Sonine"),
         "modified_sonine": ("C2", "modified Sonine")}
G_STAR = -1.0
TABLE_ALPHAS = (0.5, 0.6, 0.7, 0.8, 0.9, 0.95)


def critical_k(alpha: np.ndarray, approx: str):
    mix = Mixture.create(alpha=alpha, **FIG7)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TransportWarning)
        tc = transport_coefficients(mix, "free", approx, on_invalid="ignore")
    kc = critical_wavenumbers(tc)
    return np.asarray(kc.transverse), np.asarray(kc.longitudinal), np.asarray(tc.valid)


def fig8_mixture(w, alpha):
    return Mixture(3, w**3, w, alpha, alpha, alpha, 1.0 / (1.0 + w**3))


def theta_minus_one(w, alpha, approx):
    return np.asarray(homogeneous_state(fig8_mixture(w, alpha), "stochastic", approx).theta_bne) - 1.0


def lambda12(w, alpha, approx):
    """Lambda_12 (Eq. 9.5, = thermal_diffusion_factor) at g* = G_STAR, free cooling; nan where the
    approximation flags its coefficients invalid (there Lambda_12 changes sign through poles)."""
    return lambda12_mix(fig8_mixture(w, alpha), approx)


def lambda12_mix(mix, approx):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TransportWarning)
        tc = transport_coefficients(mix, "free", approx, on_invalid="ignore")
    x = np.asarray(mix.x_1)
    lam = (tc.D_prime_star - tc.D_p_star * G_STAR) / (x * (1.0 - x) * tc.D_star)
    return np.where(tc.valid, lam, np.nan)


def boundary(f, alpha, approx, w_grid, refine=True):
    """The smallest sigma1/sigma2 on w_grid where f changes sign (brentq-refined), or nan."""
    vals = f(np.asarray(w_grid), alpha, approx)  # one vectorised evaluation
    idx = np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]  # nan (invalid) never counts
    if idx.size == 0:
        return float("nan")
    i = idx[0]
    if not refine:  # log-linear interpolation (quick mode)
        t = vals[i] / (vals[i] - vals[i + 1])
        return float(w_grid[i] * (w_grid[i + 1] / w_grid[i]) ** t)
    return float(brentq(lambda w: float(f(w, alpha, approx)), w_grid[i], w_grid[i + 1], xtol=1e-10))


def main(argv=None) -> list[pathlib.Path]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="figures")
    ap.add_argument("--quick", action="store_true", help="coarse grids (for tests)")
    a = ap.parse_args(argv)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    n = 12 if a.quick else 60
    alphas = np.linspace(0.5, 0.99, n)
    w_grid = np.geomspace(1.0005, 20.0, 16 if a.quick else 120)
    b_alphas = np.linspace(0.3, 0.99, 8 if a.quick else 70)

    # ---- Fig. 7 mixture: critical wavenumbers --------------------------------------------
    kc = {ap_: critical_k(alphas, ap_) for ap_ in APPROXIMATIONS}
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True, gridspec_kw=dict(height_ratios=(3, 2)))
    for j, (name, label) in enumerate(((0, r"$k_\perp^c$"), (1, r"$k_\parallel^c$"))):
        ax, bx = axes[0, j], axes[1, j]
        ref = kc["sonine"][name]
        for ap_ in APPROXIMATIONS:
            col, lab = STYLE[ap_]
            y, ok = kc[ap_][name], kc[ap_][2]
            ax.plot(alphas, np.where(ok, y, np.nan), color=col, label=lab)
            ax.plot(alphas, np.where(ok, np.nan, y), color=col, ls="--")
            bx.plot(alphas, 100 * (y / ref - 1), color=col, label=lab)
        ax.set(ylabel=label, title=f"{label} (HCS, free cooling)")
        bx.set(xlabel=r"$\alpha$", ylabel=f"{label} vs first Sonine [%]")
        bx.axhline(0, color="0.5", lw=0.6)
        ax.legend(fontsize=8)
    fig.suptitle(r"Fig. 7 mixture: $d=3$, $x_1=0.2$, $\sigma_1/\sigma_2=1$, $m_1/m_2=4$ (dashed: flagged invalid)",
                 fontsize=10)
    fig.tight_layout()
    p1 = out / "fig_approx_kc.png"
    fig.savefig(p1, dpi=120)
    plt.close(fig)

    # ---- Fig. 8 plane: BNE/RBNE boundaries --------------------------------------------------
    W, A = np.meshgrid(w_grid, b_alphas)
    fields = {"theta": {ap_: theta_minus_one(W, A, ap_) for ap_ in APPROXIMATIONS},
              "lambda": {ap_: lambda12(W, A, ap_) for ap_ in APPROXIMATIONS}}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    titles = {"theta": r"$\theta=1$ (stochastic thermostat; = sign $\Lambda_{12}$)",
              "lambda": rf"$\Lambda_{{12}}=0$ (free cooling, $g^*={G_STAR:g}$)"}
    for ax, key in zip(axes, ("theta", "lambda")):
        ref = fields[key]["sonine"]
        ax.contourf(W, A, np.where(np.isfinite(ref), ref > 0, np.nan), levels=[-0.5, 0.5, 1.5],
                    colors=["#f4d7c4", "#c9ddf2"], alpha=0.6)
        for ap_ in APPROXIMATIONS:
            col, lab = STYLE[ap_]
            ls = ":" if ap_ == "modified_sonine" else "-"
            f = fields[key][ap_]
            if np.any(np.isfinite(f)) and np.nanmin(f) < 0 < np.nanmax(f):
                ax.contour(W, A, f, levels=[0.0], colors=col, linestyles=ls, linewidths=1.6)
            if key == "lambda":  # edge of the region the approximation flags invalid
                ax.contour(W, A, np.isfinite(f).astype(float), levels=[0.5], colors=col, linestyles="--",
                           linewidths=0.9)
            ax.plot([], [], color=col, ls=ls, label=lab)
        ax.set(xscale="log", xlabel=r"$\sigma_1/\sigma_2$", title=titles[key], xlim=(1, 20))
        ax.legend(fontsize=8, loc="upper left")
    axes[0].text(1.15, 0.45, "RBNE", fontsize=10)
    axes[0].text(8, 0.35, "BNE", fontsize=10)
    axes[1].text(6, 0.45, "white: flagged invalid (first Sonine)\ndashed: edge of the flagged region\n"
                 r"solid/dotted: $\Lambda_{12}=0$", fontsize=8, ha="center")
    axes[0].set_ylabel(r"$\alpha$")
    fig.suptitle("Fig. 8 plane: same material, equal volumes, d = 3", fontsize=10)
    fig.tight_layout()
    p2 = out / "fig_approx_bne.png"
    fig.savefig(p2, dpi=120)
    plt.close(fig)

    # ---- table ----------------------------------------------------------------------------
    ta = np.array(TABLE_ALPHAS)
    tab_k = {ap_: critical_k(ta, ap_) for ap_ in APPROXIMATIONS}
    tb_alpha = (0.3, 0.5, 0.7, 0.9)
    tab_b = {key: {ap_: [boundary(f, al, ap_, w_grid, not a.quick) for al in tb_alpha] for ap_ in APPROXIMATIONS}
             for key, f in (("theta", theta_minus_one), ("lambda", lambda12))}
    rec = {"fig7_mixture": {**FIG7, "driving": "free"}, "alpha": list(ta),
           "k_perp_c": {k: v[0].tolist() for k, v in tab_k.items()},
           "k_par_c": {k: v[1].tolist() for k, v in tab_k.items()},
           "valid": {k: v[2].tolist() for k, v in tab_k.items()},
           "fig8_boundary_alpha": list(tb_alpha), "g_star": G_STAR,
           "fig8_boundary_size_ratio_theta_stochastic": tab_b["theta"],
           "fig8_boundary_size_ratio_lambda_free": tab_b["lambda"]}
    (out / "approximations_table.json").write_text(json.dumps(rec, indent=2))

    def cell(v, ok=True, ref=None):
        s = f"{v:.5f}" + ("" if ok else "*")
        if ref is not None and np.isfinite(ref) and np.isfinite(v):
            s += f" ({100 * (v / ref - 1):+.2f} %)"
        return s

    lines = ["# How the approximation moves downstream numbers", "",
             "Fig. 7 mixture (d = 3, x1 = 0.2, sigma1/sigma2 = 1, m1/m2 = 4), free cooling. In brackets: "
             "change against first Sonine; * = flagged invalid.", "",
             "| alpha | quantity | maxwellian | sonine | modified_sonine |", "|---|---|---|---|---|"]
    for i, al in enumerate(ta):
        for qn, qi in (("k_perp_c", 0), ("k_par_c", 1)):
            ref = tab_k["sonine"][qi][i]
            lines.append(f"| {al:g} | {qn} | " + " | ".join(
                cell(tab_k[ap_][qi][i], tab_k[ap_][2][i], None if ap_ == "sonine" else ref)
                for ap_ in APPROXIMATIONS) + " |")
    lines += ["", f"Fig. 8 plane (same material, equal volumes, d = 3): sigma1/sigma2 of the BNE/RBNE boundary.", "",
              "| alpha | criterion | maxwellian | sonine | modified_sonine |", "|---|---|---|---|---|"]
    for i, al in enumerate(tb_alpha):
        for key, lab in (("theta", "theta = 1 (stochastic)"), ("lambda", f"Lambda_12 = 0 (free, g* = {G_STAR:g})")):
            ref = tab_b[key]["sonine"][i]
            lines.append(f"| {al:g} | {lab} | " + " | ".join(
                cell(tab_b[key][ap_][i], True, None if ap_ == "sonine" else ref) for ap_ in APPROXIMATIONS) + " |")
    lines += ["", "nan: no sign change for sigma1/sigma2 in (1, 20] (free cooling: none inside the region the "
              "approximation accepts; Lambda_12 < 0 wherever the coefficients are valid in this plane).",
              "Under the stochastic (and Gaussian) thermostat D' = 0 and sign Lambda_12 = sign(theta - 1) at this "
              "order, and theta depends only on the homogeneous state, which sonine and modified_sonine share: the "
              "MSA cannot move that boundary."]
    # the bundled free column's mixture (cases/column_free.toml), Lambda_12 at g* = G_STAR
    col_alpha = (0.95, 0.8, 0.6)
    lam_col = {ap_: [float(lambda12_mix(Mixture(3, 4.0, 1.5, al, al, al, 0.3), ap_)) for al in col_alpha]
               for ap_ in APPROXIMATIONS}
    rec["column_free_mixture_lambda12"] = {"alpha": list(col_alpha), "g_star": G_STAR, "values": lam_col}
    (out / "approximations_table.json").write_text(json.dumps(rec, indent=2))
    lines += ["", f"Free column mixture (cases/column_free.toml: d = 3, m1/m2 = 4, sigma1/sigma2 = 1.5, x1 = 0.3), "
              f"free cooling: Lambda_12 at g* = {G_STAR:g}.", "",
              "| alpha | maxwellian | sonine | modified_sonine |", "|---|---|---|---|"]
    for i, al in enumerate(col_alpha):
        ref = lam_col["sonine"][i]
        lines.append(f"| {al:g} | " + " | ".join(cell(lam_col[ap_][i], True, None if ap_ == "sonine" else ref)
                                                 for ap_ in APPROXIMATIONS) + " |")
    (out / "approximations_table.md").write_text("\n".join(lines) + "\n")
    log.info("wrote %s, %s and the table", p1, p2)
    return [p1, p2]


if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    logging.getLogger("matplotlib").setLevel(logging.WARNING)
    for p in main():
        print(p)
