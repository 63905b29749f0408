"""Review Fig. 7: dispersion relations of the HCS, d = 3, alpha = 0.9, x1 = 0.2, sigma1/sigma2 = 1, m1/m2 = 4.

Writes fig07_dispersion.png: left, the real parts of the shear mode s_perp(k) (Eq. 8.20, (d-1)-fold)
and of the four longitudinal modes s_n(k) (eigenvalues of M(k), Eq. 8.28), with the critical
wavenumbers k_perp_c (Eq. 8.21) and k_par_c (max Re s_n = 0) marked; right, their imaginary parts
(the sound-like pair).  Free cooling, first Sonine, Maxwellian reference state.

Units: k in nu0H/v0H, s in nu0H (Eq. 8.13); perturbations ~ exp(i k.s + s tau), growth rate Re s.
Expected: k_perp_c = 1.14658, k_par_c = 0.73815 (scheme notes Sec. 10).  Run time: < 2 s.

Usage: python scripts/fig_dispersion.py [--out figures] [--quick]
"""

from __future__ import annotations

import argparse
import logging
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granhydro.kinetic import Mixture, transport_coefficients  # noqa: E402
from granhydro.linear import critical_wavenumbers, longitudinal_modes, transverse_mode  # noqa: E402

log = logging.getLogger("fig_dispersion")

FIG7 = dict(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=0.9, x_1=0.2)


def fig07(out: pathlib.Path, n: int, k_max: float = 2.0) -> pathlib.Path:
    tc = transport_coefficients(Mixture.create(**FIG7), driving="free", approximation="maxwellian")
    k = np.linspace(0.0, k_max, n)
    s = longitudinal_modes(tc, k).eigenvalues  # sorted by Re s, largest first
    kc = critical_wavenumbers(tc)
    kp, kl = float(kc.transverse), float(kc.longitudinal)
    log.info("zeta* = %.10g  k_perp_c = %.10f  k_par_c = %.10f", float(tc.state.zeta_star), kp, kl)

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4), gridspec_kw=dict(width_ratios=(3, 2)))
    ax.plot(k, transverse_mode(tc, k), "k--", lw=1.4, label=r"$s_\perp$ (Eq. 8.20)")
    for i in range(4):
        ax.plot(k, s[:, i].real, lw=1.2, label=f"Re $s_{i + 1}$")
        bx.plot(k, s[:, i].imag, lw=1.2, label=f"Im $s_{i + 1}$")
    ax.axhline(0.0, color="0.3", lw=0.6)
    for kc_, name in ((kp, r"$k_\perp^c$"), (kl, r"$k_\parallel^c$")):
        ax.axvline(kc_, color="0.6", lw=0.8, ls=":")
        ax.plot([kc_], [0.0], "ko", ms=4)
        ax.annotate(f"{name} = {kc_:.4f}", (kc_, 0.0), xytext=(4, 6), textcoords="offset points", fontsize=9)
    ax.set(xlabel="$k$", ylabel=r"Re $s$", xlim=(0, k_max),
           title=r"Fig. 7: $d=3$, $\alpha=0.9$, $x_1=0.2$, $\sigma_1/\sigma_2=1$, $m_1/m_2=4$")
    ax.legend(fontsize=8, loc="lower left")
    bx.set(xlabel="$k$", ylabel=r"Im $s$", xlim=(0, k_max), title="imaginary parts (sound-like pair)")
    bx.legend(fontsize=8, loc="upper left")
    path = out / "fig07_dispersion.png"
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    log.info("wrote %s", path)
    return path


def main(argv=None) -> list[pathlib.Path]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="figures")
    ap.add_argument("--quick", action="store_true", help="coarse k grid (smoke test)")
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    logging.getLogger("matplotlib").setLevel(logging.WARNING)  # silence mathtext font notes
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    return [fig07(out, 41 if a.quick else 401)]


if __name__ == "__main__":
    main()
