"""Figures of an hcs_2d run: snapshots (density n1 + n2, mole fraction x1, vorticity) and diagnostic histories.

Reads stored results only (fields.h5 through py-pde's storage, the history dict of the runner);
matplotlib (Agg) is imported inside the functions.
"""

from __future__ import annotations

import numpy as np

from .. import _pde_compat as compat

__all__ = ["plot_snapshots", "plot_history", "snapshots_figure", "history_figure"]


def _vorticity(y, m1, m2, dx):
    """The vorticity of the history diagnostics (states.vorticity: spectral derivative of the samples)."""
    from ..states import vorticity

    rho = m1 * y[0] + m2 * y[1]
    return vorticity(y[2] / rho, y[3] / rho, dx)


ROW_LABELS = (r"density $\tilde n = (n_1 + n_2)/n_H$", r"mole fraction $x_1 = n_1/(n_1 + n_2)$",
              r"vorticity $\partial_x w_y - \partial_y w_x$  [$\nu_{0H}$]")
ROW_SHORT = (r"$\tilde n$", r"$x_1$", r"$\omega$ [$\nu_{0H}$]")  # the colour bars inside a row


def _select_frames(st, n_panels: int, final):
    times = np.asarray(st.times)[: len(st)]  # py-pde 0.59: after an early stop data_length may lag times
    if times.size == 0:
        return []
    idx = np.unique(np.round(np.linspace(0, times.size - 1, min(n_panels, times.size))).astype(int))
    frames = [(float(times[i]), np.asarray(st[int(i)].data)) for i in idx]
    if final is not None and final[0] > times[-1] + 1e-9:
        if len(frames) == n_panels:
            frames.pop()
        frames.append((float(final[0]), np.asarray(final[1])))
    return frames


def snapshots_figure(frames, m1: float, m2: float, dx: float, shared: bool = False):
    """Density n~ = n~_1 + n~_2 (top row), mole fraction x_1 (middle row: the species in the
    clusters) and vorticity (bottom row) of the frames [(tau, state), ...]; x and y in HCS mean
    free paths l = v0H/nu0H.  ``shared``: one colour scale per row (quantity) across the time
    panels, with one colour bar at the row's end, so the panels compare directly; otherwise each
    panel has its own (labelled) colour bar, which shows the structure of the early, weak
    perturbations.  The vorticity scale is always symmetric about 0.  Returns the Figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    ncol = len(frames)
    fig, axes = plt.subplots(3, ncol, figsize=(2.75 * ncol + (1.2 if shared else 0.6), 8.4), squeeze=False,
                             sharex=True, sharey=True, layout="constrained")
    L = dx * frames[0][1].shape[-1]
    fields = []
    for tau, y in frames:
        n = y[0] + y[1]
        fields.append((n, y[0] / n, _vorticity(y, m1, m2, dx)))
    cmaps = ("viridis", "PuOr_r", "RdBu_r")
    limits = []
    for r in range(3):
        lo = min(float(np.min(f[r])) for f in fields)
        hi = max(float(np.max(f[r])) for f in fields)
        if r == 2:
            hi = max(abs(lo), abs(hi), 1e-300)
            lo = -hi
        limits.append((lo, hi))
    for c, ((tau, _), f) in enumerate(zip(frames, fields)):
        for r in range(3):
            ax = axes[r, c]
            if shared:
                vmin, vmax = limits[r]
            elif r == 2:
                vmax = max(float(np.max(np.abs(f[r]))), 1e-300)
                vmin = -vmax
            else:
                vmin, vmax = float(np.min(f[r])), float(np.max(f[r]))
            im = ax.imshow(f[r].T, origin="lower", extent=(0, L, 0, L), cmap=cmaps[r], vmin=vmin, vmax=vmax,
                           interpolation="nearest")
            if not shared:
                cb = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.02)
                cb.ax.tick_params(labelsize=7)
                cb.set_label(ROW_LABELS[r] if c == ncol - 1 else ROW_SHORT[r], fontsize=8, labelpad=1)
            elif c == ncol - 1:
                cb = fig.colorbar(im, ax=axes[r, :], fraction=0.025, pad=0.01)
                cb.set_label(ROW_LABELS[r], fontsize=8)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=7)
            ax.xaxis.set_major_locator(MaxNLocator(4))
            ax.yaxis.set_major_locator(MaxNLocator(4))
            if r == 2:
                ax.set_xlabel(r"$x/\ell$", fontsize=8)
            if c == 0:
                ax.set_ylabel(r"$y/\ell$", fontsize=8)
        axes[0, c].set_title(rf"$\tau$ = {tau:.3g}", fontsize=9)
    scale = "one colour scale per row" if shared else "colour scale per panel"
    fig.suptitle(rf"hcs_2d: density (top), $x_1$ (middle), vorticity (bottom); box L = {L:.3g} $\ell$ "
                 rf"($\ell = v_{{0H}}/\nu_{{0H}}$, $\tau$ in $1/\nu_{{0H}}$); {scale}", fontsize=10)
    return fig


def plot_snapshots(h5_path, png_path, m1: float, m2: float, dx: float, n_panels: int = 6, final=None,
                   shared: bool = False) -> None:
    """:func:`snapshots_figure` of up to n_panels stored times (evenly spaced over the stored
    frames, the last one included; ``final`` = (tau, state) replaces the last panel when it is
    later than every stored frame, e.g. after an early stop), written to png_path."""
    import matplotlib.pyplot as plt

    frames = _select_frames(compat.read_storage(h5_path), n_panels, final)
    if not frames:
        return
    fig = snapshots_figure(frames, m1, m2, dx, shared=shared)
    fig.savefig(png_path, dpi=110)
    plt.close(fig)


def _log_ticks(ax):
    """Major decades labelled as 10^n, minor ticks unlabelled: the same style on every log axis."""
    from matplotlib.ticker import LogFormatterMathtext, LogLocator, NullFormatter

    ax.yaxis.set_major_locator(LogLocator(base=10.0, numticks=12))
    ax.yaxis.set_major_formatter(LogFormatterMathtext())
    ax.yaxis.set_minor_locator(LogLocator(base=10.0, subs=np.arange(2, 10) * 0.1, numticks=12))
    ax.yaxis.set_minor_formatter(NullFormatter())
    lo, hi = ax.get_ylim()
    if np.floor(np.log10(hi)) - np.ceil(np.log10(lo)) < 1:  # < 2 labelled decades: widen to the enclosing ones
        ax.set_ylim(10.0 ** np.floor(np.log10(lo)), 10.0 ** np.ceil(np.log10(hi)))


def _below(ax, handles=None, labels=None, ncol=1):
    """Legend under the axes: it never covers a curve."""
    kw = dict(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=ncol, frameon=False)
    return ax.legend(handles, labels, **kw) if handles is not None else ax.legend(**kw)


def history_figure(hist: dict, zeta_H: float):
    """Kinetic energy split (longitudinal/transverse, log scale) with the linear e^{zeta* tau} guide,
    rms vorticity, the density contrast and segregation, and (with species data) x_1 of the dense
    cells and corr(x_1, n) against tau.  Legends sit under their panels.  Returns the Figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(hist["tau"])
    species = bool(hist.get("x1_n_correlation"))
    fig, axes = plt.subplots(1, 4 if species else 3, figsize=(17 if species else 13, 4.6), layout="constrained")
    tlabel = r"$\tau$  [$1/\nu_{0H}$]"
    ax = axes[0]
    ax.semilogy(t, hist["kinetic_energy_transverse"], label="transverse (vortical)")
    ax.semilogy(t, hist["kinetic_energy_longitudinal"], label="longitudinal")
    e0 = hist["kinetic_energy_transverse"][0]
    lo = min(np.min(hist["kinetic_energy_longitudinal"]), np.min(hist["kinetic_energy_transverse"]))
    top = 3 * max(np.max(hist["kinetic_energy"]), lo)
    with np.errstate(over="ignore"):
        guide = e0 * np.exp(zeta_H * t)
    ax.semilogy(t, np.where(guide <= 10 * top, guide, np.nan), "k:", lw=0.8,
                label=r"$\propto e^{\zeta^* \tau}$ ($k \to 0$ shear mode)")
    ax.set_ylim(max(lo, 1e-30) / 3, top)
    ax.set(xlabel=tlabel, ylabel=r"$\langle \rho w^2 \rangle / 2$  [$n_H (m_1+m_2) v_{0H}^2$]",
           title="kinetic energy (FFT split)")
    _below(ax)
    axes[1].semilogy(t, hist["vorticity_rms"], label="rms vorticity")
    axes[1].set(xlabel=tlabel, ylabel=r"rms $\partial_x w_y - \partial_y w_x$  [$\nu_{0H}$]", title="vorticity")
    _below(axes[1])
    axes[2].semilogy(t, np.asarray(hist["density_contrast_max"]) - 1.0, label=r"max $n/\langle n\rangle - 1$")
    axes[2].semilogy(t, hist["density_contrast_rms"], label=r"rms $n/\langle n\rangle - 1$")
    axes[2].semilogy(t, hist["x1_rms"], label=r"rms $x_1 - x_{1H}$")
    axes[2].set(xlabel=tlabel, ylabel="contrast [-]", title="density contrast, segregation")
    _below(axes[2])
    for a in axes[:3]:
        _log_ticks(a)
    if species:  # the species in the clusters
        ax = axes[3]
        x1d = np.array([np.nan if v is None else v for v in hist["x1_dense"]], dtype=float)
        handles = []
        if np.isfinite(x1d).any():
            handles += ax.plot(t, x1d, "C0", label=r"$x_1$ of dense cells ($n > 2\langle n\rangle$)")
        else:  # no legend entry without a curve
            ax.text(0.5, 0.3, r"no dense cells ($n > 2\langle n\rangle$) yet", transform=ax.transAxes,
                    ha="center", fontsize=8, color="0.35")
        handles += ax.plot(t, hist["x1_mean"], "k:", label=r"mean $x_1$")
        ax.set(xlabel=tlabel, ylabel=r"$x_1$", title="species in clusters")
        ax.ticklabel_format(axis="y", useOffset=False, style="plain")
        ax2 = ax.twinx()
        handles += ax2.plot(t, [np.nan if v is None else v for v in hist["x1_n_correlation"]], "C3--", lw=0.9,
                       label=r"corr($x_1$, $n$) (right axis)")
        ax2.set_ylabel(r"corr($x_1$, $n$)", color="C3")
        ax2.tick_params(axis="y", colors="C3")
        ax2.set_ylim(-1.05, 1.05)  # a correlation coefficient
        _below(ax, handles, [h.get_label() for h in handles])
    return fig


def plot_history(hist: dict, zeta_H: float, png_path) -> None:
    """Write :func:`history_figure` to png_path."""
    import matplotlib.pyplot as plt

    fig = history_figure(hist, zeta_H)
    fig.savefig(png_path, dpi=110)
    plt.close(fig)
