"""Figures 11-13 of the review (Sec. 10): steady uniform shear flow of a binary mixture of disks.

* Fig. 11: temperature ratio T_1/T_2 versus sigma_1/sigma_2 = (m_1/m_2)^(1/2), d = 2, x_1 = 1/2,
  alpha = 0.9 and 0.8. Solid: Grad's solution (10.11); dashed: stochastic thermostat (3.7).
* Figs. 12-13: reduced pressure p* (10.12) and shear viscosity eta* (10.13) versus
  mu = m_1/m_2, d = 2, sigma_1 = sigma_2, x_1 = 1/2, alpha = 0.9. Solid: Grad; dotted: Grad
  with the stochastic-thermostat gamma; dashed: Grad with gamma = 1.

Nondimensionalisation: that of :mod:`granhydro.kinetic.shear_flow` (p*, eta* scaled with
rho_1, v0 and nu = d K_d n sigma_12^(d-1) v0). When gamma is imposed (dotted, dashed) a* is
taken from species 1's energy balance (10.6); this reproduces the review's description (p* at
gamma = 1 rising with mu, eta* non-monotonic). The thin dash-dotted line is gamma = 1 with a*
from the total balance (11.1) instead. The stochastic-thermostat curves need
:mod:`granhydro.kinetic.homogeneous`; without it they are skipped with a warning.

Run:  python scripts/fig_usf.py --out figures/   (about 2 s; --quick: coarse grids, < 5 s)
"""

from __future__ import annotations

import argparse
import logging
import pathlib
import sys
from typing import Callable

import numpy as np

try:
    import granhydro  # noqa: F401
except ImportError:  # running from a checkout without installing
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "src"))

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from granhydro.kinetic.mixture import Mixture  # noqa: E402
from granhydro.kinetic.shear_flow import shear_flow_state  # noqa: E402

logger = logging.getLogger("fig_usf")


def _stochastic_temperature_ratio() -> Callable[[Mixture], np.ndarray] | None:
    """The stochastic-thermostat gamma (Eq. 3.7) from the homogeneous module, if available."""
    try:
        from granhydro.kinetic.homogeneous import homogeneous_state
    except ImportError as exc:
        logger.warning("granhydro.kinetic.homogeneous unavailable (%s): skipping stochastic-thermostat curves", exc)
        return None

    def ratio(mixture: Mixture) -> np.ndarray:
        return np.asarray(homogeneous_state(mixture, driving="stochastic").temperature_ratio, dtype=float)

    return ratio


def _safe(ratio: Callable[[Mixture], np.ndarray] | None, mixture: Mixture) -> np.ndarray | None:
    if ratio is None:
        return None
    try:
        return np.broadcast_to(ratio(mixture), mixture.shape)
    except Exception as exc:  # the module is being written elsewhere: never let it break the figures
        logger.warning("stochastic-thermostat temperature ratio failed (%r): skipping those curves", exc)
        return None


def figure_11(out: pathlib.Path, n: int, stochastic) -> pathlib.Path:
    w = np.linspace(1.0, 4.0, n)
    fig, ax = plt.subplots(figsize=(5, 4))
    for alpha, color in ((0.9, "C0"), (0.8, "C3")):
        mix = Mixture.create(dim=2, mass_ratio=w**2, size_ratio=w, alpha=alpha, x_1=0.5)
        ax.plot(w, shear_flow_state(mix).temperature_ratio, "-", color=color, label=rf"Grad, $\alpha={alpha}$")
        g = _safe(stochastic, mix)
        if g is not None:
            ax.plot(w, g, "--", color=color, label=rf"stochastic thermostat, $\alpha={alpha}$")
    ax.set(xlabel=r"$\sigma_1/\sigma_2=(m_1/m_2)^{1/2}$", ylabel=r"$T_1/T_2$",
           title=r"USF, $d=2$, $x_1=1/2$ (review Fig. 11)")
    ax.legend(fontsize=8)
    return _save(fig, out / "fig11_usf_temperature_ratio.png")


def figures_12_13(out: pathlib.Path, n: int, stochastic) -> list[pathlib.Path]:
    mu = np.geomspace(1.0, 100.0, n)
    mix = Mixture.create(dim=2, mass_ratio=mu, size_ratio=1.0, alpha=0.9, x_1=0.5)
    curves = [("-", "C0", 1.5, "Grad", shear_flow_state(mix))]
    g = _safe(stochastic, mix)
    if g is not None:
        curves.append((":", "C1", 1.5, r"Grad, stochastic-thermostat $\gamma$",
                       shear_flow_state(mix, temperature_ratio=g, energy_balance="species_1")))
    curves.append(("--", "C2", 1.5, r"Grad, $\gamma=1$, $a^*$ from Eq. (10.6), $i=1$",
                   shear_flow_state(mix, temperature_ratio=1.0, energy_balance="species_1")))
    curves.append(("-.", "0.5", 0.8, r"Grad, $\gamma=1$, $a^*$ from Eq. (11.1)",
                   shear_flow_state(mix, temperature_ratio=1.0, energy_balance="total")))
    paths = []
    for field, label, number, name in (("pressure_star", "p^*", 12, "pressure"),
                                       ("viscosity_star", r"\eta^*", 13, "viscosity")):
        fig, ax = plt.subplots(figsize=(5, 4))
        for style, color, width, text, state in curves:
            ax.plot(mu, getattr(state, field), style, color=color, lw=width, label=text)
        ax.set_xscale("log")
        ax.set(xlabel=r"$\mu=m_1/m_2$", ylabel=f"${label}$",
               title=rf"USF, $d=2$, $\sigma_1=\sigma_2$, $x_1=1/2$, $\alpha=0.9$ (review Fig. {number})")
        ax.title.set_fontsize(9)
        ax.legend(fontsize=8)
        paths.append(_save(fig, out / f"fig{number}_usf_{name}.png"))
    return paths


def _save(fig, path: pathlib.Path) -> pathlib.Path:
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    logger.info("wrote %s", path)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("figures"), help="output directory")
    parser.add_argument("--quick", action="store_true", help="coarse grids for a smoke test (< 5 s)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    args.out.mkdir(parents=True, exist_ok=True)
    n = 9 if args.quick else 121
    stochastic = _stochastic_temperature_ratio()
    figure_11(args.out, n, stochastic)
    figures_12_13(args.out, n, stochastic)
    return 0


if __name__ == "__main__":
    sys.exit(main())
