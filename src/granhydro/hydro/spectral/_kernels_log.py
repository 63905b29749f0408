"""Pseudo-spectral rate and steppers of the log rows (ln n, x1, w, ln T): numpy.fft around one
compiled (numba) pointwise loop.

The equations of :mod:`.equations_log` (numpy reference, which tests hold equal), evaluated in
Fourier space exactly as :mod:`._kernels` does for the conservative rows: mixture, grid and step
enter only as data (``params``, the spline table, wavenumbers, per-wavenumber propagators), so one
compiled kernel serves every mixture.  The transforms, padding/truncation and the per-wavenumber
matrix product are :mod:`._kernels`' own; only :func:`_pointwise_log` is compiled (compile time:
:mod:`._kernels`' docstring).

Per evaluation (2D): 5 + 10 inverse transforms (values and gradients of the five rows), 7 forward
(J_1, Q, eta S_xx, eta S_xy, eta S_yy), 4 inverse (div J_1, div Q, the two components of
div(eta S)) and 5 forward (the rate rows): 31 real 2D FFTs, one more than the conservative rate.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .._spline_lookup import _locate, _spline, face_coefficients
from ._kernels import _AX, _deriv, _mv, _pad, _truncate

__all__ = ["rhs_hat_log", "rate_hat_log", "etdrk4_steps_log", "sbdf2_steps_log"]


@nb.njit(cache=True)
def _pointwise_log(z, gr, params, coefs):  # pragma: no cover - compiled
    """Pointwise fluxes F (J1x, J1y, Qx, Qy, eta Sxx, eta Sxy, eta Syy), the rate rows without the flux
    divergences R, the coefficients cJ (of div J1 in the ln n, x1, ln T rows), cQ (of div Q) and 1/rho,
    from the log rows z (5, Nx, Ny) and their gradients gr (5, 2, Nx, Ny)."""
    zH, m1, m2, d, h = params[1], params[2], params[3], params[4], params[5]
    n_int = coefs.shape[2]
    theta_H = 0.5 * m1 * m2
    c = 1.0 - m1 / m2
    Nx, Ny = z.shape[1], z.shape[2]
    F = np.zeros((7, Nx, Ny))  # J1x, J1y, Qx, Qy, eta Sxx, eta Sxy, eta Syy
    R = np.empty((5, Nx, Ny))
    cJ = np.empty((3, Nx, Ny))  # coefficients of div J1 in the ln n, x1, ln T rows
    cQ = np.empty((Nx, Ny))
    irho = np.empty((Nx, Ny))
    for i in range(Nx):
        for j in range(Ny):
            n = math.exp(z[0, i, j])
            x1 = z[1, i, j]
            wx, wy = z[2, i, j], z[3, i, j]
            T = math.exp(z[4, i, j])
            X = m1 * x1 + m2 * (1.0 - x1)
            rho = X * n
            sT = math.sqrt(T)
            D, Dp, Dq, eta, Dd, L, lam = face_coefficients(coefs, h, n_int, x1)
            jj, tt = _locate(x1, h, n_int)
            zeta = _spline(coefs, 0, jj, tt)
            eta = eta * X * sT
            for a in range(2):
                dlnn, dx1, dlnT = gr[0, a, i, j], gr[1, a, i, j], gr[4, a, i, j]
                dlnp = dlnn + dlnT
                F[a, i, j] = -(m2 / X) * sT * (D * dx1 + Dp * dlnp + Dq * dlnT)  # Eq. (4.3)
                F[2 + a, i, j] = -T * sT * (Dd * dx1 + L * dlnp + lam * dlnT)  # Eq. (4.5)
            d00, d01, d10, d11 = gr[2, 0, i, j], gr[3, 0, i, j], gr[2, 1, i, j], gr[3, 1, i, j]  # d_a w_c
            div = d00 + d11
            Sxx = 2.0 * d00 - (2.0 / d) * div
            Syy = 2.0 * d11 - (2.0 / d) * div
            Sxy = d01 + d10
            F[4, i, j] = eta * Sxx
            F[5, i, j] = eta * Sxy
            F[6, i, j] = eta * Syy
            phi = eta * (Sxx * d00 + Sxy * (d01 + d10) + Syy * d11)
            R[0, i, j] = -(wx * gr[0, 0, i, j] + wy * gr[0, 1, i, j]) - div
            R[1, i, j] = -(wx * gr[1, 0, i, j] + wy * gr[1, 1, i, j])
            pt = theta_H * T / X
            R[2, i, j] = -(wx * d00 + wy * d10) - pt * (gr[0, 0, i, j] + gr[4, 0, i, j]) + 0.5 * zH * wx
            R[3, i, j] = -(wx * d01 + wy * d11) - pt * (gr[0, 1, i, j] + gr[4, 1, i, j]) + 0.5 * zH * wy
            R[4, i, j] = (-(wx * gr[4, 0, i, j] + wy * gr[4, 1, i, j]) - (2.0 / d) * div
                          + 2.0 * phi / (d * n * T * theta_H) + zH - n * sT * zeta)
            cJ[0, i, j] = -c / n
            cJ[1, i, j] = -X / (m2 * n)
            cJ[2, i, j] = c / n
            cQ[i, j] = -2.0 / (d * n * T)
            irho[i, j] = 1.0 / rho
    return F, R, cJ, cQ, irho


def rhs_hat_log(U, kx, ky, params, coefs, Nx, Ny):
    """Spectrum of d z/d tau (5, Nx, Ny//2 + 1) from the log-row spectrum U (module docstring)."""
    two_d = Ny > 1
    U = np.asarray(U)
    # C order always: numpy may return an F-ordered array for a tiny grid, a second compiled signature
    z = np.ascontiguousarray(np.fft.irfft2(U, s=(Nx, Ny), axes=_AX))
    gr = np.zeros((5, 2, Nx, Ny))
    gr[:, 0] = _deriv(U, kx, ky, 0, Nx, Ny)
    if two_d:
        gr[:, 1] = _deriv(U, kx, ky, 1, Nx, Ny)
    F, R, cJ, cQ, irho = _pointwise_log(z, gr, params, coefs)
    Fh = np.fft.rfft2(F, axes=_AX)
    # divergences: J1 (r = 0, 1), Q (2, 3), (eta S)_x. = (4, 5), (eta S)_y. = (5, 6)
    dv = 1j * kx[None, :, None] * Fh[[0, 2, 4, 5]]
    if two_d:
        dv += 1j * ky[None, None, :] * Fh[[1, 3, 5, 6]]
    divJ, divQ, divSx, divSy = np.fft.irfft2(dv, s=(Nx, Ny), axes=_AX)
    R[0] += cJ[0] * divJ
    R[1] += cJ[1] * divJ
    R[2] += irho * divSx
    R[3] += irho * divSy
    R[4] += cJ[2] * divJ + cQ * divQ
    return np.fft.rfft2(R, axes=_AX)


def rate_hat_log(U, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My):
    """Dealiased spectrum of d z/d tau (as :func:`._kernels.rate_hat`)."""
    if Mx == Nx and My == Ny:
        R = rhs_hat_log(U, kx, ky, params, coefs, Nx, Ny)
    else:
        Vf = _pad(U, Mx, My // 2 + 1, (Mx * My) / (Nx * Ny))
        R = _truncate(rhs_hat_log(Vf, kxf, kyf, params, coefs, Mx, My), Nx, Ny // 2 + 1, (Nx * Ny) / (Mx * My))
    R *= mask[None]
    return R


def etdrk4_steps_log(U, ops, Lop, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My, steps, filt, nu):
    """ETDRK4 steps of the log rows (as :func:`._kernels.etdrk4_steps`), the state multiplied by the
    filter's transfer function ``filt`` after each step (:func:`.equations.filter_transfer`).  ``Lop``
    (in ``ops``) holds the hyperviscous damping -nu (:func:`.equations.damping_rate`), which the rate
    does not: the nonlinear part is rate - (Lop + nu) U."""
    E, E2, Qm, f1, f2, f3 = ops[0], ops[1], ops[2], ops[3], ops[4], ops[5]
    for _ in range(steps):
        Nu = rate_hat_log(U, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, U) - nu[None] * U
        a = _mv(E2, U) + _mv(Qm, Nu)
        Na = rate_hat_log(a, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, a) - nu[None] * a
        b = _mv(E2, U) + _mv(Qm, Na)
        Nb = rate_hat_log(b, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, b) - nu[None] * b
        cc = _mv(E2, a) + _mv(Qm, 2.0 * Nb - Nu)
        Nc = rate_hat_log(cc, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, cc) - nu[None] * cc
        U = _mv(E, U) + _mv(f1, Nu) + 2.0 * _mv(f2, Na + Nb) + _mv(f3, Nc)
        U *= filt[None]
    return U


def sbdf2_steps_log(U, Up, Np, Binv, Lop, a1, a2, w, dt, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My,
                    steps, filt, nu):
    """SBDF2 steps of the log rows (as :func:`._kernels.sbdf2_steps`), filtered as
    :func:`etdrk4_steps_log`: returns (U, U_prev, N_prev)."""
    for _ in range(steps):
        Nu = rate_hat_log(U, kx, ky, kxf, kyf, mask, params, coefs, Nx, Ny, Mx, My) - _mv(Lop, U) - nu[None] * U
        rhs = a1 * U - a2 * Up + dt * ((1.0 + w) * Nu - w * Np)
        Unew = _mv(Binv, rhs)
        Unew *= filt[None]
        Up, Np, U = U, Nu, Unew
    return U, Up, Np
