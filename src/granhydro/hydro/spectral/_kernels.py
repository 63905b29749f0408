"""Fourier pseudo-spectral right-hand side and time steppers: numpy.fft transforms around one compiled
(numba) pointwise loop.

The same scaled equations as :mod:`.equations` (numpy reference, which tests hold equal), evaluated
in Fourier space: the state is the rfft2 spectrum U[f, i, j] of the rows (n1, n2, gx, gy, T) on an
(Nx, Ny) grid (a 1D box is Ny = 1, gy = 0 for a longitudinal-only run).  Mixture, grid and time step
enter only as data (``params``, the spline table, the wavenumbers, the per-wavenumber propagator
matrices), so one compiled kernel serves every run.

What is compiled and what is not (compile time, issue 15): the transforms are ``numpy.fft`` (the
same pocketfft that rocket-fft compiled into the kernels before, now batched over the rows), the
per-wavenumber matrix product is ``numpy.einsum`` and the steppers are Python loops over whole-array
numpy operations; only the pointwise flux loop (:func:`_pointwise_fluxes`: scalar arithmetic and the
spline lookup) is ``@njit(cache=True)``.  With rocket-fft inside numba a first 1D spectral run
compiled for ~60 s (the ETDRK4 stepper 48 s, the first ``rfft2`` 11 s; scripts/profile_compile.py);
the Python overhead is a few tens of numpy calls per rate evaluation.

Per evaluation: 5 + 10 inverse transforms (values, and gradients of n1, n2, gx, gy, T from U), 12
forward transforms of the flux components (n1, n2, gx, gy, J_1, Q), 2 inverse (div J_1, div Q in
the T row) and 1 forward (the T row): 30 real 2D FFTs (1D: 5 + 5 + 6 + 2 + 1 = 19 real 1D FFTs).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .._spline_lookup import _locate, _spline, face_coefficients

__all__ = ["rhs_hat", "rate_hat", "etdrk4_steps", "sbdf2_steps", "to_hat", "to_phys"]

_AX = (1, 2)  # the grid axes of a (rows, Nx, Ny) array


def to_hat(y):
    """rfft2 of every row of y (nf, Nx, Ny) -> (nf, Nx, Ny//2 + 1) complex."""
    return np.fft.rfft2(np.asarray(y, dtype=float), axes=_AX)


def to_phys(U, Nx, Ny):
    """Inverse of :func:`to_hat`: (nf, Nx, Ny//2 + 1) complex -> (nf, Nx, Ny) real."""
    return np.fft.irfft2(U, s=(Nx, Ny), axes=_AX)


def _deriv(A, kx, ky, axis, Nx, Ny):
    """d/ds_axis of the fields with spectra A (nf, Nx, Nyr), in physical space (Nyquist first
    derivative zeroed via k)."""
    k = kx[None, :, None] if axis == 0 else ky[None, None, :]
    return np.fft.irfft2(1j * k * A, s=(Nx, Ny), axes=_AX)


@nb.njit(cache=True)
def _pointwise_fluxes(y, gr, params, coefs):  # pragma: no cover - compiled
    """Pointwise fluxes F[c] (c = 2 r + axis, r in (n1, n2, gx, gy, J1, Q)), the T-row rate without the
    flux divergences Tr, and the coefficients cJ, cQ of div J_1, div Q in the T row, from the fields y
    (5, Nx, Ny) and their gradients gr (5, 2, Nx, Ny) (module docstring of :mod:`.equations`)."""
    zH, m1, m2, d, h = params[1], params[2], params[3], params[4], params[5]
    n_int = coefs.shape[2]
    theta_H = 0.5 * m1 * m2
    Nx, Ny = y.shape[1], y.shape[2]
    F = np.zeros((12, Nx, Ny))
    Tr = np.empty((Nx, Ny))
    cJ = np.empty((Nx, Ny))
    cQ = np.empty((Nx, Ny))
    dw = np.empty((2, 2))  # dw[a, c] = d_a w_c (every entry rewritten per cell)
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
    return F, Tr, cJ, cQ


def rhs_hat(U, kx, ky, params, coefs, Nx, Ny):
    """Spectrum of d y/d tau (5, Nx, Ny//2 + 1) from the state spectrum U (module docstring)."""
    zH = params[1]
    two_d = Ny > 1
    U = np.asarray(U)
    # C order always: numpy may return an F-ordered array for a tiny grid, a second compiled signature
    y = np.ascontiguousarray(np.fft.irfft2(U, s=(Nx, Ny), axes=_AX))
    gr = np.zeros((5, 2, Nx, Ny))
    gr[:, 0] = _deriv(U, kx, ky, 0, Nx, Ny)
    if two_d:
        gr[:, 1] = _deriv(U, kx, ky, 1, Nx, Ny)
    F, Tr, cJ, cQ = _pointwise_fluxes(y, gr, params, coefs)
    Fh = np.fft.rfft2(F if two_d else F[0::2], axes=_AX)
    divs = 1j * kx[None, :, None] * (Fh[0::2] if two_d else Fh)
    if two_d:
        divs += 1j * ky[None, None, :] * Fh[1::2]
    dJQ = np.fft.irfft2(divs[4:6], s=(Nx, Ny), axes=_AX)
    Tr += cJ * dJQ[0] + cQ * dJQ[1]
    out = np.empty((5, Nx, U.shape[2]), dtype=np.complex128)
    out[4] = np.fft.rfft2(Tr)
    out[:4] = -divs[:4]  # Eqs. (2.9), (2.10): divergence form, so the k = 0 mode is untouched
    out[2:4] += 0.5 * zH * U[2:4]
    return out


def _rows(Nx, Ny, Mx):
    """Index ranges that map the kept modes of an (Nx, .) spectrum to an (Mx, .) one: the first ``lo``
    rows keep their index, rows hx + 1 .. Nx - 1 go to Mx - Nx + i (the x-Nyquist row of an even Nx is dropped)."""
    hx = Nx // 2
    return hx + Nx % 2, hx + 1, Mx - Nx + hx + 1


def _pad(U, Mx, Myr, scale):
    """Spectrum on the finer (Mx, My) grid: the same modes, zeros elsewhere (Nyquist rows dropped)."""
    nf, Nx, Nyr = U.shape
    V = np.zeros((nf, Mx, Myr), dtype=np.complex128)
    jmax = Nyr - 1 if Myr > Nyr else Nyr  # drop the y-Nyquist column when refining in y
    lo, hi, hi_f = _rows(Nx, Nyr, Mx)
    V[:, :lo, :jmax] = U[:, :lo, :jmax] * scale
    V[:, hi_f:, :jmax] = U[:, hi:, :jmax] * scale
    return V


def _truncate(V, Nx, Nyr, scale):
    nf, Mx, Myr = V.shape
    U = np.zeros((nf, Nx, Nyr), dtype=np.complex128)
    jm = min(Nyr, Myr)
    lo, hi, hi_f = _rows(Nx, Nyr, Mx)
    U[:, :lo, :jm] = V[:, :lo, :jm] * scale
    U[:, hi:, :jm] = V[:, hi_f:, :jm] * scale
    return U


def rate_hat(U, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My):
    """Dealiased spectrum of d y/d tau: evaluated on the (Mx, My) grid (3/2 padding when larger),
    then multiplied by ``mask`` (1 on kept modes: the 2/3 rule, or only the Nyquist modes removed)."""
    if Mx == Nx and My == Ny:
        R = rhs_hat(U, kx, ky, params, coefs, Nx, Ny)
    else:
        Vf = _pad(U, Mx, My // 2 + 1, (Mx * My) / (Nx * Ny))
        R = _truncate(rhs_hat(Vf, kxf, kyf, params, coefs, Mx, My), Nx, Ny // 2 + 1, (Nx * Ny) / (Mx * My))
    R *= mask[None]
    return R


def _mv(M, V):
    """out[:, i, j] = M[i, j] @ V[:, i, j] (a small matrix per wavenumber; numpy.einsum, bit-identical to
    the compiled loop it replaces and nothing to compile: 1D N = 256 21 us, 2D 256^2 6.5 ms per product)."""
    return np.einsum("ijab,bij->aij", M, V)


def etdrk4_steps(U, ops, Lop, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My, steps):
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


def sbdf2_steps(U, Up, Np, Binv, Lop, a1, a2, w, dt, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My,
                steps):
    """``steps`` SBDF2 steps at fixed dt from (U, U^{n-1}, N^{n-1}) with Binv = (a0 I - dt L)^-1
    (a0 = (1+2w)/(1+w), a1 = 1 + w, a2 = w^2/(1+w); w = 1 after the first): returns (U, U_prev, N_prev)."""
    for _ in range(steps):
        Nu = rate_hat(U, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, U)
        rhs = a1 * U - a2 * Up + dt * ((1.0 + w) * Nu - w * Np)
        Unew = _mv(Binv, rhs)
        Up, Np, U = U, Nu, Unew
    return U, Up, Np
