"""Compiled (numba + rocket-fft) Fourier pseudo-spectral right-hand side and time steppers.

The same scaled equations as :mod:`.equations` (numpy reference, which tests hold equal), evaluated
in Fourier space: the state is the rfft2 spectrum U[f, i, j] of the rows (n1, n2, gx, gy, T) on an
(Nx, Ny) grid (a 1D box is Ny = 1, gy = 0 for a longitudinal-only run).  ``numpy.fft`` inside
``@njit`` is provided by rocket-fft (pocketfft compiled into the kernel; no Python round trip per
transform).  Mixture, grid and time step enter only as data (``params``, the spline table, the
wavenumbers, the per-wavenumber propagator matrices), so one compiled kernel serves every run.

Per evaluation: 5 + 10 inverse transforms (values, and gradients of n1, n2, gx, gy, T from U), 12
forward transforms of the flux components (n1, n2, gx, gy, J_1, Q), 2 inverse (div J_1, div Q in
the T row) and 1 forward (the T row): 30 real 2D FFTs (1D: 5 + 5 + 6 + 2 + 1 = 19 real 1D FFTs).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import rocket_fft  # noqa: F401  (registers numpy.fft for numba)

from ..finite_volume._kernels_1d import _locate, _spline, face_coefficients

__all__ = ["rhs_hat", "rate_hat", "etdrk4_steps", "sbdf2_steps", "to_hat", "to_phys"]


@nb.njit(cache=True)
def to_hat(y):  # pragma: no cover - compiled
    """rfft2 of every row of y (nf, Nx, Ny) -> (nf, Nx, Ny//2 + 1) complex."""
    nf, Nx, Ny = y.shape
    U = np.empty((nf, Nx, Ny // 2 + 1), dtype=np.complex128)
    for f in range(nf):
        U[f] = np.fft.rfft2(np.ascontiguousarray(y[f]))
    return U


@nb.njit(cache=True)
def to_phys(U, Nx, Ny):  # pragma: no cover - compiled
    nf = U.shape[0]
    y = np.empty((nf, Nx, Ny))
    for f in range(nf):
        y[f] = np.fft.irfft2(np.ascontiguousarray(U[f]), s=(Nx, Ny))
    return y


@nb.njit(cache=True)
def _deriv(A, kx, ky, axis, Nx, Ny):  # pragma: no cover - compiled
    """d/ds_axis of the field with spectrum A, in physical space (Nyquist first derivative zeroed via k)."""
    B = np.empty_like(A)
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            B[i, j] = 1j * (kx[i] if axis == 0 else ky[j]) * A[i, j]
    return np.fft.irfft2(B, s=(Nx, Ny))


@nb.njit(cache=True)
def rhs_hat(U, kx, ky, params, coefs, Nx, Ny):  # pragma: no cover - compiled
    """Spectrum of d y/d tau (5, Nx, Ny//2 + 1) from the state spectrum U (module docstring)."""
    zH, m1, m2, d, h = params[1], params[2], params[3], params[4], params[5]
    n_int = coefs.shape[2]
    theta_H = 0.5 * m1 * m2
    two_d = Ny > 1
    Nyr = U.shape[2]
    y = np.empty((5, Nx, Ny))
    gr = np.zeros((5, 2, Nx, Ny))
    for f in range(5):
        Uf = np.ascontiguousarray(U[f])
        y[f] = np.fft.irfft2(Uf, s=(Nx, Ny))
        gr[f, 0] = _deriv(Uf, kx, ky, 0, Nx, Ny)
        if two_d:
            gr[f, 1] = _deriv(Uf, kx, ky, 1, Nx, Ny)
    # pointwise fluxes: F[c] for c = 2 r + axis, r in (n1, n2, gx, gy, J1, Q)
    F = np.zeros((12, Nx, Ny))
    Tr = np.empty((Nx, Ny))
    cJ = np.empty((Nx, Ny))
    cQ = np.empty((Nx, Ny))
    for i in range(Nx):
        for j in range(Ny):
            # physical states pass unchanged; outside the domain (a Gibbs undershoot within a step) the
            # fields are clipped so that the rate stays finite and the limiter can repair the state
            n1, n2 = max(y[0, i, j], 0.0), max(y[1, i, j], 0.0)
            gx, gy, T = y[2, i, j], y[3, i, j], max(y[4, i, j], 1e-12)
            n = max(n1 + n2, 1e-12)
            rho = max(m1 * n1 + m2 * n2, 1e-12)
            x1 = n1 / n
            X = rho / n
            wx, wy = gx / rho, gy / rho
            p = n * T
            sT = math.sqrt(T)
            D, Dp, Dq, eta, Dd, L, lam = face_coefficients(coefs, h, n_int, x1)
            jj, tt = _locate(x1, h, n_int)
            zeta = _spline(coefs, 0, jj, tt)
            eta = eta * X * sT
            dw = np.empty((2, 2))  # dw[a, c] = d_a w_c
            for a in range(2):
                dn1, dn2, dgx, dgy, dT = gr[0, a, i, j], gr[1, a, i, j], gr[2, a, i, j], gr[3, a, i, j], gr[4, a, i, j]
                dn = dn1 + dn2
                drho = m1 * dn1 + m2 * dn2
                dx1 = (dn1 - x1 * dn) / n
                dlnp = dn / n + dT / T
                J1 = -(m2 / X) * sT * (D * dx1 + Dp * dlnp + Dq * dT / T)  # Eq. (4.3)
                Q = -(Dd * T * sT * dx1 + L * T * sT * dlnp + lam * sT * dT)  # Eq. (4.5)
                dw[a, 0] = (dgx - wx * drho) / rho
                dw[a, 1] = (dgy - wy * drho) / rho
                wa = wx if a == 0 else wy
                F[a, i, j] = n1 * wa + J1
                F[2 + a, i, j] = n2 * wa - (m1 / m2) * J1
                F[4 + a, i, j] = gx * wa
                F[6 + a, i, j] = gy * wa
                F[8 + a, i, j] = J1
                F[10 + a, i, j] = Q
            div = dw[0, 0] + dw[1, 1]
            Pxx = theta_H * p - eta * (2.0 * dw[0, 0] - (2.0 / d) * div)  # Eq. (4.4)
            Pyy = theta_H * p - eta * (2.0 * dw[1, 1] - (2.0 / d) * div)
            Pxy = -eta * (dw[0, 1] + dw[1, 0])
            F[4, i, j] += Pxx
            F[5, i, j] += Pxy
            F[6, i, j] += Pxy
            F[7, i, j] += Pyy
            phi = eta * (2.0 * dw[0, 0] ** 2 + 2.0 * dw[1, 1] ** 2 + (dw[0, 1] + dw[1, 0]) ** 2 - (2.0 / d) * div**2)
            Tr[i, j] = (-(wx * gr[4, 0, i, j] + wy * gr[4, 1, i, j]) - 2.0 / (d * n) * (p * div - phi / theta_H)
                        + zH * T - n * sT * zeta * T)  # Eq. (2.11) without the flux divergences
            cJ[i, j] = (T / n) * (1.0 - m1 / m2)
            cQ[i, j] = -2.0 / (d * n)
    out = np.empty((5, Nx, Nyr), dtype=np.complex128)
    divs = np.zeros((6, Nx, Nyr), dtype=np.complex128)
    for r in range(6):
        for a in range(2 if two_d else 1):
            Fh = np.fft.rfft2(np.ascontiguousarray(F[2 * r + a]))
            for i in range(Nx):
                for j in range(Nyr):
                    divs[r, i, j] += 1j * (kx[i] if a == 0 else ky[j]) * Fh[i, j]
    divJ = np.fft.irfft2(np.ascontiguousarray(divs[4]), s=(Nx, Ny))
    divQ = np.fft.irfft2(np.ascontiguousarray(divs[5]), s=(Nx, Ny))
    for i in range(Nx):
        for j in range(Ny):
            Tr[i, j] += cJ[i, j] * divJ[i, j] + cQ[i, j] * divQ[i, j]
    out[4] = np.fft.rfft2(Tr)
    for r in range(4):  # Eqs. (2.9), (2.10): divergence form, so the k = 0 mode is untouched
        for i in range(Nx):
            for j in range(Nyr):
                out[r, i, j] = -divs[r, i, j]
    for r in range(2, 4):
        for i in range(Nx):
            for j in range(Nyr):
                out[r, i, j] += 0.5 * zH * U[r, i, j]
    return out


@nb.njit(cache=True)
def _pad(U, Mx, Myr, scale):  # pragma: no cover - compiled
    """Spectrum on the finer (Mx, My) grid: the same modes, zeros elsewhere (Nyquist rows dropped)."""
    nf, Nx, Nyr = U.shape
    V = np.zeros((nf, Mx, Myr), dtype=np.complex128)
    hx = Nx // 2
    jmax = Nyr - 1 if Myr > Nyr else Nyr  # drop the y-Nyquist column when refining in y
    for f in range(nf):
        for i in range(Nx):
            if i == hx and Nx % 2 == 0:
                continue
            ii = i if i < hx or (i == hx and Nx % 2 == 1) else Mx - (Nx - i)
            for j in range(jmax):
                V[f, ii, j] = U[f, i, j] * scale
    return V


@nb.njit(cache=True)
def _truncate(V, Nx, Nyr, scale):  # pragma: no cover - compiled
    nf, Mx, Myr = V.shape
    U = np.zeros((nf, Nx, Nyr), dtype=np.complex128)
    hx = Nx // 2
    for f in range(nf):
        for i in range(Nx):
            if i == hx and Nx % 2 == 0:
                continue
            ii = i if i < hx or (i == hx and Nx % 2 == 1) else Mx - (Nx - i)
            for j in range(Nyr):
                if j < Myr:
                    U[f, i, j] = V[f, ii, j] * scale
    return U


@nb.njit(cache=True)
def rate_hat(U, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My):  # pragma: no cover - compiled
    """Dealiased spectrum of d y/d tau: evaluated on the (Mx, My) grid (3/2 padding when larger),
    then multiplied by ``mask`` (1 on kept modes: the 2/3 rule, or only the Nyquist modes removed)."""
    if Mx == Nx and My == Ny:
        R = rhs_hat(U, kx, ky, params, coefs, Nx, Ny)
    else:
        Vf = _pad(U, Mx, My // 2 + 1, (Mx * My) / (Nx * Ny))
        R = _truncate(rhs_hat(Vf, kxf, kyf, params, coefs, Mx, My), Nx, Ny // 2 + 1, (Nx * Ny) / (Mx * My))
    for f in range(R.shape[0]):
        for i in range(R.shape[1]):
            for j in range(R.shape[2]):
                R[f, i, j] *= mask[i, j]
    return R


@nb.njit(cache=True)
def _mv(M, V):  # pragma: no cover - compiled
    """out[:, i, j] = M[i, j] @ V[:, i, j] (a small matrix per wavenumber)."""
    nf, Nx, Nyr = V.shape
    out = np.zeros_like(V)
    for i in range(Nx):
        for j in range(Nyr):
            for a in range(nf):
                s = 0j
                for b in range(nf):
                    s += M[i, j, a, b] * V[b, i, j]
                out[a, i, j] = s
    return out


@nb.njit(cache=True)
def etdrk4_steps(U, ops, Lop, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My, steps):  # pragma: no cover
    """``steps`` ETDRK4 steps (Cox & Matthews 2002, Kassam & Trefethen 2005) of dU/dtau = L U + N(U),
    N = rate - L U, with per-wavenumber matrices ops = (E, E2, Q, f1, f2, f3) (see :mod:`.stepping`)."""
    E, E2, Qm, f1, f2, f3 = ops[0], ops[1], ops[2], ops[3], ops[4], ops[5]
    for _ in range(steps):
        Nu = rate_hat(U, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, U)
        a = _mv(E2, U) + _mv(Qm, Nu)
        Na = rate_hat(a, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, a)
        b = _mv(E2, U) + _mv(Qm, Na)
        Nb = rate_hat(b, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, b)
        c = _mv(E2, a) + _mv(Qm, 2.0 * Nb - Nu)
        Nc = rate_hat(c, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, c)
        U = _mv(E, U) + _mv(f1, Nu) + 2.0 * _mv(f2, Na + Nb) + _mv(f3, Nc)
    return U


@nb.njit(cache=True)
def sbdf2_steps(U, Up, Np, Binv, Lop, a1, a2, w, dt, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My,
                steps):  # pragma: no cover - compiled
    """``steps`` SBDF2 steps at fixed dt from (U, U^{n-1}, N^{n-1}) with Binv = (a0 I - dt L)^-1
    (a0 = (1+2w)/(1+w), a1 = 1 + w, a2 = w^2/(1+w); w = 1 after the first): returns (U, U_prev, N_prev)."""
    for _ in range(steps):
        Nu = rate_hat(U, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, U)
        rhs = a1 * U - a2 * Up + dt * ((1.0 + w) * Nu - w * Np)
        Unew = _mv(Binv, rhs)
        Up, Np, U = U, Nu, Unew
    return U, Up, Np
