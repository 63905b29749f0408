"""Steady column profiles from the solve_bvp route (review Sec. 9): a BNE and an RBNE case.

Driven (stochastic thermostat, Eq. 3.6) columns, d = 3, alpha = 0.7, column mean x_1 = 0.3,
bottom at T = 1, top at T = 0.5, N = 10 particles per sigma_2^2, reduced gravity
m_2 g H/T_bottom = 1 (units: m_2 = 1, T_bottom = 1, z in H; see granhydro.column.steady):
  * BNE:  m_1/m_2 = 0.5, sigma_1/sigma_2 = 2   (theta ~ 1.3 > 1, Eq. 9.10)
  * RBNE: m_1/m_2 = 4,   sigma_1/sigma_2 = 1.5 (theta ~ 0.47 < 1)
Writes column_bvp_profiles.png: per case, n_1, n_2, T, p versus z and x_1(z) with the column
mean marked; the verdict (observed effect, theory effect, theta) in each title.
Expected: the larger species 1 rises in the BNE case and sinks in the RBNE case.  Run time: < 2 s.

Usage: python scripts/fig_column_bvp.py [--out figures] [--quick]
"""

from __future__ import annotations

import argparse
import logging
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from granhydro.column import segregation_verdict, solve_column  # noqa: E402
from granhydro.kinetic import Mixture  # noqa: E402

log = logging.getLogger("fig_column_bvp")

CASES = {
    "BNE": dict(mass_ratio=0.5, size_ratio=2.0),
    "RBNE": dict(mass_ratio=4.0, size_ratio=1.5),
}
COLUMN = dict(driving="stochastic", particles_per_area=10.0, gravity=1.0, top="fixed", temperature_ratio=0.5)


def figure(out: pathlib.Path, quick: bool) -> pathlib.Path:
    fig, axes = plt.subplots(2, 2, figsize=(10, 8), sharey=True)
    for row, (name, pars) in zip(axes, CASES.items()):
        mix = Mixture.create(3, alpha=0.7, x_1=0.3, **pars)
        sol = solve_column(mix, tol=1e-6 if quick else 1e-9, n_out=101 if quick else 401, **COLUMN)
        v = segregation_verdict(sol.z, sol.n1, sol.n2, sol.T, sol.p, mix, driving=COLUMN["driving"],
                                gravity=COLUMN["gravity"])
        d = sol.diagnostics
        log.info("%s: effect %s, theory %s, theta_mid %.4f, residual %.1e, %d nodes, %.3f s, Kn %.3f", name,
                 v.effect, v.theory_effect, v.theta["mid"], d.bvp_residual, d.nodes, d.wall_time, d.knudsen)
        ax, bx = row
        ax.plot(sol.n1, sol.z, label="$n_1$")
        ax.plot(sol.n2, sol.z, label="$n_2$")
        ax.plot(sol.T, sol.z, "k-", label="$T$")
        ax.plot(sol.p, sol.z, "k--", label="$p$")
        ax.set(xlabel=r"$n_i$ [N/H],  $T$ [$T_\mathrm{bottom}$],  $p$ [N$T_\mathrm{bottom}$/H]", ylabel="z / H",
               title=(rf"{name} case: $m_1/m_2={pars['mass_ratio']:g}$, $\sigma_1/\sigma_2={pars['size_ratio']:g}$,"
                      r" $\alpha=0.7$"))
        ax.legend(fontsize=8)
        bx.plot(sol.x1, sol.z, "C3-")
        bx.axvline(v.x1_mean, color="0.4", ls=":", label=rf"column mean $x_1$ = {v.x1_mean:.3f}")
        bx.set(xlabel="$x_1$",
               title=rf"observed {v.effect}, theory {v.theory_effect}, $\theta_\mathrm{{mid}}$ = {v.theta['mid']:.3f}")
        bx.legend(fontsize=8)
    fig.suptitle(r"Driven column (stochastic thermostat), $d=3$, $T_\mathrm{top}/T_\mathrm{bottom}=0.5$, "
                 r"$m_2 g H/T_\mathrm{bottom}=1$, $N\sigma_2^2=10$ (solve_bvp)", fontsize=10)
    fig.tight_layout()
    path = out / "column_bvp_profiles.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures", help="output directory (created)")
    ap.add_argument("--quick", action="store_true", help="looser tolerance and coarser output grid")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    log.info("wrote %s", figure(out, args.quick))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
