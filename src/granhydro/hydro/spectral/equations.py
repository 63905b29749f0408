r"""Fourier pseudo-spectral form of the scaled box equations (review Eqs. 2.9-2.11, 4.3-4.5, 8.13).

The equations are those of :mod:`..finite_volume.equations_1d` / ``equations_2d`` (same state rows
n1, n2, gx[, gy], T, same grid points s_j = (j + 1/2) L/N, same coefficient tables); only the
derivatives differ.  Every derivative is exact for the resolved Fourier modes: d/ds -> i k (the
first derivative of the Nyquist mode is set to zero, so that real fields stay real).  Gradients are
taken of the conserved rows and combined pointwise (quotient rule: grad x_1 = (grad n_1 - x_1
grad n)/n, grad w = (grad g - w grad rho)/rho, grad ln p = grad n/n + grad T/T); then the fluxes
(n_i w + J_i, g w + P, J_1, Q) are transformed and differentiated.  The n_i and g rows are
spectral divergences, so their k = 0 modes (the totals) are untouched: species numbers are
conserved, and int g follows d/dtau G = (zeta*_H/2) G, to round-off.

Linear part.  About the HCS the rate is exactly L(k) U_k with, for a wave vector along x,
L(k) = A0 + i k A1 + k^2 A2 (Eq. 8.28 in the state variables; A0, A1, A2 real 5 x 5); for a wave
vector k = |k| (cos phi, sin phi), L(k) = R L(|k|) R^T with R the rotation of (g_x, g_y).
:func:`hcs_linear_coefficients` obtains A0, A1, A2 by central differences of :func:`rhs_numpy`
about the HCS (exact to ~1e-10; the split L + (rate - L) is exact whatever L is, so this only
moves terms between the implicit and explicit parts).  Tests compare the eigenvalues of L(k)
with those of Eq. (8.28).

Dealiasing (``dealias``): "2/3" zeroes |m_a| >= N_a/3 of the rate (Orszag's rule), "3/2" evaluates
the rate on a grid 3/2 finer (zero-padded spectrum: quadratic products exact), "none" only
removes the Nyquist modes.  The non-polynomial terms (T^(1/2), 1/n, the coefficient splines)
cannot be dealiased exactly by either; measured in the box runs.
"""

from __future__ import annotations

import math

import numpy as np

from ..boxes import Box2DParameters, BoxParameters
from ..tables import evaluate_table

__all__ = ["DEALIAS", "FILTERS", "wavenumbers", "dealias_mask", "filter_transfer", "damping_rate", "padded_shape", "rhs_numpy", "hcs_linear_coefficients",
           "linear_operator"]

DEALIAS = ("2/3", "3/2", "none")
FILTERS = ("none", "hou-li", "exp16", "exp36", "hyper16", "hyper36", "hyper16-mfp")
HYPER_DT_REF = 9.0 / 763.0  # mean step of 256², cfl 0.5, exp16, tau 44 -> 53 (seed 13; /tmp/sf/sp256_44_exp16: 763 steps)
# "hyper16-mfp": the hyper16 damping anchored at a fixed wavenumber in units of the HCS mean free path l,
# the 2/3-rule edge of the 256^2, L = 40 l box where hyper16 was measured (wavelength 0.47 l)
K_HYPER_MFP = 2.0 * np.pi * (256.0 / 3.0) / 40.0
FILTER_STRENGTH = 36.0  # alpha of exp(-alpha eta^p): exp(-36) ~ 2e-16, round-off at the band edge (Hou & Li 2007)


def wavenumbers(n: int, h: float, real: bool = False) -> np.ndarray:
    """Angular wavenumbers of an n-point periodic axis of spacing h in FFT order (rfft order if
    ``real``), with the Nyquist entry set to 0 (the first-derivative convention)."""
    k = 2.0 * np.pi * (np.fft.rfftfreq(n, d=h) if real else np.fft.fftfreq(n, d=h))
    if n % 2 == 0:
        k[n // 2] = 0.0
    return k


def dealias_mask(shape: tuple[int, int], dealias: str) -> np.ndarray:
    """(Nx, Ny//2 + 1) array, 1 on the modes the rate keeps, 0 on the removed ones (Nyquist always)."""
    Nx, Ny = shape
    mx = np.abs(np.fft.fftfreq(Nx) * Nx)[:, None]
    my = np.abs(np.fft.rfftfreq(Ny) * Ny)[None, :]
    keep = np.ones((Nx, Ny // 2 + 1), dtype=bool)
    if Nx % 2 == 0:
        keep &= mx != Nx // 2
    if Ny % 2 == 0 and Ny > 1:
        keep &= my != Ny // 2
    if dealias == "2/3":
        keep &= (3 * mx < Nx) & (3 * my < max(Ny, 2))
    elif dealias not in ("3/2", "none"):
        raise ValueError(f"dealias must be one of {', '.join(DEALIAS)}, got {dealias!r}")
    return keep.astype(float)


def filter_transfer(shape: tuple[int, int], spectral_filter: str) -> np.ndarray:
    r"""(Nx, Ny//2 + 1) transfer function sigma(m) of the spectral filter applied to the state after
    every step (``scene.spectral_filter``); a product over the axes of length > 1 of
    sigma(eta) = exp(-36 eta^p), eta = |m_a|/m_edge:

    * "hou-li": p = 36, m_edge = N_a/2 (the full band; Hou & Li, J. Comput. Phys. 226 (2007) 379,
      meant with ``dealias = "none"``): sigma >= 0.99 for |m_a| <= 0.8 N_a/2, e^-36 at the edge.
    * "exp16", "exp36": p = 16, 36, m_edge = N_a/3 (the 2/3-rule cut-off; meant on top of it).
    * "none", "hyper16", "hyper36": 1 everywhere (the hyper ones damp through the linear
      operator instead, :func:`damping_rate`).
    """
    Nx, Ny = shape
    out = np.ones((Nx, Ny // 2 + 1))
    if spectral_filter == "none" or spectral_filter.startswith("hyper"):
        return out
    if spectral_filter not in FILTERS:
        raise ValueError(f"spectral_filter must be one of {', '.join(FILTERS)}, got {spectral_filter!r}")
    p, frac = {"hou-li": (36, 0.5), "exp16": (16, 1.0 / 3.0), "exp36": (36, 1.0 / 3.0)}[spectral_filter]
    mx = np.abs(np.fft.fftfreq(Nx) * Nx)[:, None]
    my = np.abs(np.fft.rfftfreq(Ny) * Ny)[None, :]
    expo = np.zeros_like(out)
    if Nx > 1:
        expo = expo + (mx / (frac * Nx)) ** p
    if Ny > 1:
        expo = expo + (my / (frac * Ny)) ** p
    return np.exp(-FILTER_STRENGTH * np.minimum(expo, 1e3))


def damping_rate(shape: tuple[int, int], spectral_filter: str, spacing: tuple[float, float] | None = None) -> np.ndarray:
    r"""(Nx, Ny//2 + 1) hyperviscous damping rate nu(m) >= 0 of ``spectral_filter = "hyper16"/"hyper36"/
    "hyper16-mfp"``, added as -nu(m) to the diagonal of the linear operator of every row (so ETDRK4
    integrates it exactly and SBDF2 implicitly: the damping per unit time does not depend on the step):

        nu(m) = (36 / dtau_ref) * sum_a eta_a^p,   eta_a = |m_a| / (N_a/3),   p = 16 or 36,

    the rate whose exponential over one step dtau_ref is the "exp16"/"exp36" transfer function
    exp(-36 sum_a eta_a^p) (:func:`filter_transfer`); dtau_ref = HYPER_DT_REF = 9/763, the mean step
    of the 256² cfl-0.5 exp16 run from tau = 44 to 53 (benchmarks/cluster_sensitivity.json key
    ``spectral_damping``).  "hyper16-mfp" (the default of the log-row box since issue 14's checks) is
    hyper16 with eta_a = |k_a| / K_HYPER_MFP, k_a = 2 pi m_a/(N_a h_a) the wavenumber in units of 1/l
    (``spacing`` = (h_x, h_y) in HCS mean free paths l, needed for it) and K_HYPER_MFP = 2 pi (256/3)/40:
    the same damping as hyper16 on the 256^2, L = 40 box where it was measured, but at a fixed physical
    scale (wavelengths below ~0.5 l, where the Navier-Stokes description has no meaning), so that a
    coarser grid is not damped at the scales of its clusters (hyper16 at 128^2 put the bundled collapse
    case's peak n 11 % low over tau = 48-52, no filter 1.8 %; benchmarks/cluster_defaults.json).  Zero for
    every other filter.  nu(0) = 0: the mean of each row is untouched.
    """
    Nx, Ny = shape
    out = np.zeros((Nx, Ny // 2 + 1))
    if not spectral_filter.startswith("hyper"):
        if spectral_filter not in FILTERS:
            raise ValueError(f"spectral_filter must be one of {', '.join(FILTERS)}, got {spectral_filter!r}")
        return out
    if spectral_filter not in FILTERS:
        raise ValueError(f"spectral_filter must be one of {', '.join(FILTERS)}, got {spectral_filter!r}")
    p = {"hyper16": 16, "hyper36": 36, "hyper16-mfp": 16}[spectral_filter]
    mx = np.abs(np.fft.fftfreq(Nx) * Nx)[:, None]
    my = np.abs(np.fft.rfftfreq(Ny) * Ny)[None, :]
    if spectral_filter.endswith("-mfp"):
        if spacing is None:
            raise ValueError(f"spectral_filter {spectral_filter!r} needs the grid spacing")
        ex = 2.0 * np.pi / (Nx * spacing[0] * K_HYPER_MFP)
        ey = 2.0 * np.pi / (Ny * spacing[1] * K_HYPER_MFP) if Ny > 1 else 0.0
    else:
        ex, ey = 3.0 / Nx, 3.0 / Ny
    if Nx > 1:
        out = out + (mx * ex) ** p
    if Ny > 1:
        out = out + (my * ey) ** p
    return FILTER_STRENGTH / HYPER_DT_REF * np.minimum(out, 1e3)


def padded_shape(shape: tuple[int, int], dealias: str) -> tuple[int, int]:
    """Grid on which the rate is evaluated: 3/2 finer per axis (of length > 1) for "3/2"."""
    if dealias != "3/2":
        return tuple(shape)
    return tuple(3 * n // 2 if n > 1 else 1 for n in shape)


def _d(a, k, axis):
    return np.real(np.fft.ifft(1j * np.expand_dims(k, tuple(i for i in range(a.ndim) if i != axis))
                               * np.fft.fft(a, axis=axis), axis=axis))


def rhs_numpy(y: np.ndarray, bp) -> np.ndarray:
    """Readable numpy d y/d tau, pseudo-spectral, no dealiasing (module docstring).

    ``y``: (nf, N) for a 1D box (rows n1, n2, gx[, gy], T; ``bp`` a :class:`BoxParameters`) or
    (5, Nx, Ny) for a 2D box (``bp`` a :class:`Box2DParameters`)."""
    one_d = y.ndim == 2
    if one_d:
        nf, N = y.shape
        full = np.zeros((5, N, 1))
        full[[0, 1, 2, 4], :, 0] = y[[0, 1, 2, nf - 1]]
        if nf == 5:
            full[3, :, 0] = y[3]
        out = rhs_numpy(full, Box2DParameters(box=bp, params=np.append(bp.params, bp.params[0])))[:, :, 0]
        return out if nf == 5 else out[[0, 1, 2, 4]]
    dx, zH, m1, m2, d, _, dy = bp.params[:7]  # params[7] (flux) is the finite-volume scheme's
    theta_H = 0.5 * m1 * m2
    _, Nx, Ny = y.shape
    ks = (wavenumbers(Nx, dx), wavenumbers(Ny, dy))
    axes = (0, 1) if Ny > 1 else (0,)

    def grad(a):
        return [(_d(a, ks[ax], ax) if ax in axes else np.zeros_like(a)) for ax in (0, 1)]

    def div(vec):
        return sum(_d(vec[ax], ks[ax], ax) for ax in axes)

    n1, n2, gx, gy, T = y
    n = n1 + n2
    rho = m1 * n1 + m2 * n2
    x1, X, p, sT = n1 / n, rho / n, n * T, np.sqrt(T)
    w = (gx / rho, gy / rho)
    g1, g2, ggx, ggy, gT = (grad(a) for a in y)
    gn = [g1[a] + g2[a] for a in (0, 1)]
    grho = [m1 * g1[a] + m2 * g2[a] for a in (0, 1)]
    gx1 = [(g1[a] - x1 * gn[a]) / n for a in (0, 1)]
    glnp = [gn[a] / n + gT[a] / T for a in (0, 1)]
    dw = [[(gg[a] - w[c] * grho[a]) / rho for c, gg in enumerate((ggx, ggy))] for a in (0, 1)]  # dw[a][c] = d_a w_c
    zeta, D, Dp, Dq, eta_s, Dd, L, lam = evaluate_table(bp.table, x1)
    eta = eta_s * X * sT
    J1 = [-(m2 / X) * sT * (D * gx1[a] + Dp * glnp[a] + Dq * gT[a] / T) for a in (0, 1)]  # Eq. (4.3)
    Q = [-(Dd * T * sT * gx1[a] + L * T * sT * glnp[a] + lam * sT * gT[a]) for a in (0, 1)]  # Eq. (4.5)
    dv = dw[0][0] + dw[1][1]
    P = [[theta_H * p * (a == c) - eta * (dw[a][c] + dw[c][a] - (2.0 / d) * (a == c) * dv) for c in (0, 1)]
         for a in (0, 1)]  # Eq. (4.4)
    phi = eta * (2 * dw[0][0] ** 2 + 2 * dw[1][1] ** 2 + (dw[0][1] + dw[1][0]) ** 2 - (2.0 / d) * dv**2)
    out = np.empty_like(y)
    out[0] = -div([n1 * w[a] + J1[a] for a in (0, 1)])  # Eq. (2.9)
    out[1] = -div([n2 * w[a] - (m1 / m2) * J1[a] for a in (0, 1)])
    out[2] = -div([gx * w[a] + P[a][0] for a in (0, 1)]) + 0.5 * zH * gx  # Eq. (2.10)
    out[3] = -div([gy * w[a] + P[a][1] for a in (0, 1)]) + 0.5 * zH * gy
    out[4] = (-(w[0] * gT[0] + w[1] * gT[1]) + (T / n) * (1.0 - m1 / m2) * div(J1)
              - 2.0 / (d * n) * (div(Q) + p * dv - phi / theta_H) + zH * T - n * sT * zeta * T)  # Eq. (2.11)
    return out


def hcs_linear_coefficients(bp, eps: float = 1e-6, rate=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A0, A1, A2), real (5, 5): the HCS linearisation L(k) = A0 + i k A1 + k^2 A2 of the rate for a
    wave vector k along x, rows/columns (n1, n2, gx, gy, T), by central differences of ``rate``
    (default :func:`rhs_numpy`; the compiled core passes its kernel) on a 1D box about the HCS."""
    box = bp.box if isinstance(bp, Box2DParameters) else bp
    return linearise_about_hcs(rhs_numpy if rate is None else rate, box,
                               [box.x_1H, 1.0 - box.x_1H, 0.0, 0.0, 1.0], eps)


def linearise_about_hcs(rate, box, hcs_rows, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A0, A1, A2) of ``rate(y, bp1)`` about the uniform state ``hcs_rows`` (five row values) by central
    differences on an 8-cell 1D box with k = 0.05; shared by the conservative and the log rows.  Rows 0, 1
    (divergences) vanish at k = 0 and d(row 2, 3)/d tau = (zeta*_H/2) row exactly (Eq. 2.10), in both."""
    x1H = box.x_1H
    N, L = 8, 2.0 * math.pi / 0.05
    k = 2.0 * math.pi / L
    s = (np.arange(N) + 0.5) * L / N
    yH = np.array(hcs_rows, dtype=float)[:, None] * np.ones(N)
    bp1 = BoxParameters(mixture=box.mixture, table=box.table, params=np.array(box.params[:6], dtype=float), x_1H=x1H)
    bp1.params[0] = L / N
    L0, Lk = np.zeros((5, 5)), np.zeros((5, 5), dtype=complex)
    for f in range(5):
        for shape, target in ((np.ones(N), 0), (np.exp(1j * k * s), 1)):
            resp = []
            for sign in (1.0, -1.0):
                y = yH.copy()
                y[f] += sign * eps * np.real(shape)
                resp.append(rate(y, bp1))
            dR = (resp[0] - resp[1]) / (2.0 * eps)
            if target == 0:
                L0[:, f] = dR.mean(axis=1)
            else:  # response to cos(k s): Re(L e^{iks}); its Fourier coefficient at +k is L/2
                Lk[:, f] = 2.0 * (dR @ np.exp(-1j * k * s)) / N
    A0 = L0
    A0[[0, 1]] = 0.0  # divergence rows: exactly zero at k = 0
    A0[2:4] = 0.0
    A0[2, 2] = A0[3, 3] = 0.5 * box.zeta_H  # d G/d tau = (zeta*_H/2) G exactly (Eq. 2.10)
    A1 = Lk.imag / k
    A2 = (Lk.real - A0) / k**2
    return A0, A1, A2


def linear_operator(coeffs, kx: np.ndarray, ky: np.ndarray) -> np.ndarray:
    """L(k) on the wave vectors (kx[:, None], ky[None, :]): shape (len(kx), len(ky), 5, 5) complex."""
    A0, A1, A2 = coeffs
    KX, KY = np.meshgrid(kx, ky, indexing="ij")
    km = np.hypot(KX, KY)
    c = np.where(km > 0, KX / np.where(km > 0, km, 1.0), 1.0)
    s = np.where(km > 0, KY / np.where(km > 0, km, 1.0), 0.0)
    Lk = A0 + 1j * km[..., None, None] * A1 + (km**2)[..., None, None] * A2
    R = np.zeros(km.shape + (5, 5))
    R[..., 0, 0] = R[..., 1, 1] = R[..., 4, 4] = 1.0
    R[..., 2, 2], R[..., 2, 3], R[..., 3, 2], R[..., 3, 3] = c, -s, s, c
    return np.ascontiguousarray(R @ Lk @ np.swapaxes(R, -1, -2))
