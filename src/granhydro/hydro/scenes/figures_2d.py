"""Figures of an hcs_2d run: snapshots (density n1 + n2, mole fraction x1, vorticity) and diagnostic histories.

Reads stored results only (fields.h5 through py-pde's storage, the history dict of the runner);
matplotlib (Agg) is imported inside the functions.
"""

from __future__ import annotations

import numpy as np

from .. import _pde_compat as compat

__all__ = ["plot_snapshots", "plot_history"]


def _vorticity(y, m1, m2, dx):
    rho = m1 * y[0] + m2 * y[1]
    wx, wy = y[2] / rho, y[3] / rho
    return (np.roll(wy, -1, 0) - np.roll(wy, 1, 0) - np.roll(wx, -1, 1) + np.roll(wx, 1, 1)) / (2.0 * dx)


def plot_snapshots(h5_path, png_path, m1: float, m2: float, dx: float, n_panels: int = 6, final=None) -> None:
    """Density n~ = n~_1 + n~_2 (top row), mole fraction x_1 = n~_1/n~ (middle row: the species in the
    clusters) and vorticity (bottom row) at up to n_panels stored times
    (evenly spaced over the stored frames, the last one included; ``final`` = (tau, state) replaces
    the last panel when it is later than every stored frame, e.g. after an early stop); colour
    scale per panel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    st = compat.read_storage(h5_path)
    times = np.asarray(st.times)[: len(st)]  # py-pde 0.59: after an early stop data_length may lag times
    if times.size == 0:
        return
    idx = np.unique(np.round(np.linspace(0, times.size - 1, min(n_panels, times.size))).astype(int))
    frames = [(float(times[i]), np.asarray(st[int(i)].data)) for i in idx]
    if final is not None and final[0] > times[-1] + 1e-9:
        if len(frames) == n_panels:
            frames.pop()
        frames.append((float(final[0]), np.asarray(final[1])))
    fig, axes = plt.subplots(3, len(frames), figsize=(2.6 * len(frames), 8.0), squeeze=False)
    L = dx * frames[0][1].shape[-1]
    for c, (tau, y) in enumerate(frames):
        n = y[0] + y[1]
        im = axes[0, c].imshow(n.T, origin="lower", extent=(0, L, 0, L), cmap="viridis")
        fig.colorbar(im, ax=axes[0, c], fraction=0.046, pad=0.03)
        axes[0, c].set_title(f"n, tau = {tau:.3g}", fontsize=9)
        im = axes[1, c].imshow((y[0] / n).T, origin="lower", extent=(0, L, 0, L), cmap="PuOr_r")
        fig.colorbar(im, ax=axes[1, c], fraction=0.046, pad=0.03)
        axes[1, c].set_title("x1", fontsize=9)
        w = _vorticity(y, m1, m2, dx)
        vm = max(float(np.max(np.abs(w))), 1e-300)
        im = axes[2, c].imshow(w.T, origin="lower", extent=(0, L, 0, L), cmap="RdBu_r", vmin=-vm, vmax=vm)
        fig.colorbar(im, ax=axes[2, c], fraction=0.046, pad=0.03)
        axes[2, c].set_title("vorticity", fontsize=9)
        for r in range(3):
            axes[r, c].set_xticks([])
            axes[r, c].set_yticks([])
    fig.suptitle(f"hcs_2d: density (top), x1 (middle), vorticity (bottom); box L = {L:.3g} mean free paths",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)


def plot_history(hist: dict, zeta_H: float, png_path) -> None:
    """Kinetic energy split (longitudinal/transverse, log scale) with the linear e^{zeta* tau} guide,
    rms vorticity, and the max density contrast max(n)/<n> - 1 against tau."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(hist["tau"])
    species = bool(hist.get("x1_n_correlation"))
    fig, axes = plt.subplots(1, 4 if species else 3, figsize=(17 if species else 13, 3.8))
    ax = axes[0]
    ax.semilogy(t, hist["kinetic_energy_transverse"], label="transverse (vortical)")
    ax.semilogy(t, hist["kinetic_energy_longitudinal"], label="longitudinal")
    e0 = hist["kinetic_energy_transverse"][0]
    ax.semilogy(t, e0 * np.exp(zeta_H * t), "k:", lw=0.8, label=r"$\propto e^{\zeta^* \tau}$ (k -> 0 shear)")
    lo = min(np.min(hist["kinetic_energy_longitudinal"]), np.min(hist["kinetic_energy_transverse"]))
    ax.set_ylim(max(lo, 1e-30) / 3, 3 * max(np.max(hist["kinetic_energy"]), lo))
    ax.set(xlabel=r"$\tau$", ylabel=r"$\langle \rho w^2 \rangle / 2$", title="kinetic energy (FFT split)")
    ax.legend(fontsize=8)
    axes[1].semilogy(t, hist["vorticity_rms"])
    axes[1].set(xlabel=r"$\tau$", ylabel="rms vorticity", title="vorticity")
    axes[2].semilogy(t, np.asarray(hist["density_contrast_max"]) - 1.0, label=r"max $n/\langle n\rangle$ - 1")
    axes[2].semilogy(t, hist["density_contrast_rms"], label=r"rms $n/\langle n\rangle$ - 1")
    axes[2].semilogy(t, hist["x1_rms"], label=r"rms $x_1 - x_{1H}$")
    axes[2].set(xlabel=r"$\tau$", title="density contrast, segregation")
    axes[2].legend(fontsize=8)
    if species:  # the species in the clusters
        x1d = np.array([np.nan if v is None else v for v in hist["x1_dense"]], dtype=float)
        axes[3].plot(t, x1d, label=r"$x_1$ of dense cells ($n > 2\langle n\rangle$)")
        axes[3].plot(t, hist["x1_mean"], "k:", label=r"mean $x_1$")
        axes[3].set(xlabel=r"$\tau$", ylabel=r"$x_1$", title="species in clusters")
        ax2 = axes[3].twinx()
        ax2.plot(t, [np.nan if v is None else v for v in hist["x1_n_correlation"]], "C3--", lw=0.9,
                 label="corr(x1, n)")
        ax2.set_ylabel("corr(x1, n)", color="C3")
        axes[3].legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)
