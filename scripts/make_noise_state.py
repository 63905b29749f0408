"""Write a band-limited noise state file for the 2D HCS box (``initial.mode = "file"``).

The state is the HCS of a mixture with independent Gaussian random fields of rms ``--rms`` added to
x1 - x1H, ln n, ln T, w_x and w_y, each band-limited to |k| <= ``--k-factor`` * k_perp_c (Eq. 8.21,
granhydro.linear.critical_wavenumbers), drawn as Fourier coefficients on the box's integer wave vectors
in a fixed order from ``numpy.random.default_rng(--seed)``: the same seed gives the same field at every
``--n-cells`` (> 2 m_max).  Layout of the file: granhydro.hydro.states (datasets x1, n, T, wx, wy of
shape (N, N), index order (x, y), sample j at (j + 1/2) L/N; attributes length, tau = 0).

Default: the review's Fig. 7 mixture (d = 3, m1/m2 = 4, sigma1/sigma2 = 1, alpha = 0.9, x1 = 0.2),
free cooling, Maxwellian reference state, L = 40 mean free paths, rms 1 %, |k| <= 2 k_perp_c, the
initial state of cases/hcs_2d_collapse.toml:

    python scripts/make_noise_state.py --out cases/states/hcs_2d_collapse_noise.h5 --n-cells 64

Takes < 1 s.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from granhydro.hydro.states import write_state
from granhydro.kinetic import Mixture, transport_coefficients
from granhydro.linear import critical_wavenumbers


def band_limited_noise(n_cells: int, length: float, k_max: float, rms: float, n_fields: int,
                       rng: np.random.Generator) -> list[np.ndarray]:
    """``n_fields`` real fields on the (n_cells, n_cells) grid at s_j = (j + 1/2) L/N, each with Fourier
    content on |k| <= k_max only (k = 0 excluded) and rms exactly ``rms``."""
    m_max = int(k_max * length / (2.0 * math.pi))
    if 2 * m_max >= n_cells:
        raise SystemExit(f"--n-cells {n_cells} cannot hold the band |k| <= {k_max:.4g} (needs > {2 * m_max})")
    ms = np.arange(-m_max, m_max + 1)
    MX, MY = np.meshgrid(ms, ms, indexing="ij")
    sel = ((MX**2 + MY**2) * (2.0 * math.pi / length) ** 2 <= k_max**2) & ((MX != 0) | (MY != 0))
    x = (np.arange(n_cells) + 0.5) / n_cells
    ex = np.exp(2j * math.pi * np.outer(x, ms))  # (N, modes): e^{i k s_j} along one axis
    out = []
    for _ in range(n_fields):
        c = np.zeros(MX.shape, dtype=complex)
        c[sel] = rng.standard_normal(int(sel.sum())) + 1j * rng.standard_normal(int(sel.sum()))
        f = np.real(ex @ c @ ex.T)
        out.append(rms * f / float(np.sqrt(np.mean(f**2))))
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="state file to write (.h5)")
    p.add_argument("--n-cells", type=int, default=256, help="samples per side")
    p.add_argument("--length", type=float, default=40.0, help="box side L in HCS mean free paths")
    p.add_argument("--rms", type=float, default=0.01, help="rms of each perturbation")
    p.add_argument("--k-factor", type=float, default=2.0, help="band |k| <= k_factor * k_perp_c")
    p.add_argument("--seed", type=int, default=11, help="numpy Generator seed")
    p.add_argument("--dim", type=int, default=3)
    p.add_argument("--mass-ratio", type=float, default=4.0)
    p.add_argument("--size-ratio", type=float, default=1.0)
    p.add_argument("--alpha", type=float, default=0.9)
    p.add_argument("--x1", type=float, default=0.2)
    a = p.parse_args(argv)
    mix = Mixture.create(dim=a.dim, mass_ratio=a.mass_ratio, size_ratio=a.size_ratio, alpha=a.alpha, x_1=a.x1)
    k_perp = float(critical_wavenumbers(transport_coefficients(mix, driving="free",
                                                               approximation="maxwellian")).transverse)
    rng = np.random.default_rng(a.seed)
    dx1, lnn, lnT, wx, wy = band_limited_noise(a.n_cells, a.length, a.k_factor * k_perp, a.rms, 5, rng)
    x1 = a.x1 + dx1
    if np.any(x1 < 0) or np.any(x1 > 1):
        raise SystemExit(f"--rms {a.rms} takes x1 outside [0, 1] at x1H = {a.x1}")
    write_state(a.out, {"x1": x1, "n": np.exp(lnn), "T": np.exp(lnT), "wx": wx, "wy": wy}, a.length, tau=0.0)
    print(f"wrote {a.out}: N = {a.n_cells}, L = {a.length:g}, k_perp_c = {k_perp:.6g}, band |k| <= "
          f"{a.k_factor * k_perp:.6g}, rms {a.rms:g}, seed {a.seed}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
