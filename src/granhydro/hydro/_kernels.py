"""Compiled (numba) right-hand side of the scaled 1D HCS-box equations.

The same finite-volume scheme as :meth:`granhydro.hydro.equations.HCSBox1D.evolution_rate`
(the readable numpy version; see that module for the equations and the scheme), written as
explicit loops with periodic index wrap.  Everything that depends on the mixture or the grid
enters as DATA -- the state array, a small ``params`` vector and the spline table -- so the
kernel is compiled once per array *types* (not per mixture, not per grid size) and cached on disk
(``cache=True``): one compiled kernel serves every mixture and every run.

params = [dx, zeta_H*, m_1, m_2, d, h_table]   (masses in units of m_1 + m_2, so m_i = mu_ij)
state rows: n_1, n_2, g_x [, g_y], T          (g = rho w, 4 rows longitudinal-only, 5 with shear)
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["rhs_hcs_1d", "rk4_steps"]

# row order of the coefficient table (granhydro.hydro.tables.COEFFICIENTS)
_ZETA, _D, _DP, _DQ, _ETA, _DD, _L, _LAM = range(8)


@nb.njit(cache=True, inline="always")
def _locate(x, h, n_int):
    x = min(max(x, 0.0), 1.0)
    j = min(int(x / h), n_int - 1)
    return j, x - j * h


@nb.njit(cache=True, inline="always")
def _spline(coefs, c, j, t):
    return ((coefs[c, 0, j] * t + coefs[c, 1, j]) * t + coefs[c, 2, j]) * t + coefs[c, 3, j]


@nb.njit(cache=True)
def rhs_hcs_1d(y, params, coefs):  # pragma: no cover - compiled
    """d y/d tau for the scaled equations (module docstring of equations.py); returns a new array."""
    nf, N = y.shape
    shear = nf == 5
    iT = nf - 1
    dx, zH, m1, m2, d, h = params[0], params[1], params[2], params[3], params[4], params[5]
    n_int = coefs.shape[2]
    theta_H = 0.5 * m1 * m2  # T_H in units (m_1 + m_2) v0H^2
    cvisc = 2.0 * (d - 1.0) / d
    out = np.empty_like(y)
    # cell primitives
    n = np.empty(N)
    x1 = np.empty(N)
    wx = np.empty(N)
    wy = np.zeros(N)
    for i in range(N):
        n[i] = y[0, i] + y[1, i]
        x1[i] = y[0, i] / n[i]
        rho = m1 * y[0, i] + m2 * y[1, i]
        wx[i] = y[2, i] / rho
        if shear:
            wy[i] = y[3, i] / rho
    # face fluxes, face j between cells j and j+1
    f1 = np.empty(N)
    f2 = np.empty(N)
    fgx = np.empty(N)
    fgy = np.zeros(N)
    jf = np.empty(N)
    qf = np.empty(N)
    phi = np.empty(N)
    for f in range(N):
        g = f + 1 if f + 1 < N else 0
        n1f = 0.5 * (y[0, f] + y[0, g])
        n2f = 0.5 * (y[1, f] + y[1, g])
        Tf = 0.5 * (y[iT, f] + y[iT, g])
        wxf = 0.5 * (wx[f] + wx[g])
        gxf = 0.5 * (y[2, f] + y[2, g])
        nf_ = n1f + n2f
        Xf = (m1 * n1f + m2 * n2f) / nf_
        sT = math.sqrt(Tf)
        jj, t = _locate(n1f / nf_, h, n_int)
        D = _spline(coefs, _D, jj, t)
        Dp = _spline(coefs, _DP, jj, t)
        Dq = _spline(coefs, _DQ, jj, t)
        eta = _spline(coefs, _ETA, jj, t) * Xf * sT
        Dd = _spline(coefs, _DD, jj, t)
        L = _spline(coefs, _L, jj, t)
        lam = _spline(coefs, _LAM, jj, t)
        gx1 = (x1[g] - x1[f]) / dx
        pf = nf_ * Tf
        glnp = (y[0, g] + y[1, g]) * y[iT, g] - (y[0, f] + y[1, f]) * y[iT, f]
        glnp = glnp / (dx * pf)
        gT = (y[iT, g] - y[iT, f]) / dx
        glnT = gT / Tf
        j1 = -(m2 / Xf) * sT * (D * gx1 + Dp * glnp + Dq * glnT)  # Eq. (4.3), scaled
        jf[f] = j1
        f1[f] = n1f * wxf + j1
        f2[f] = n2f * wxf - (m1 / m2) * j1
        dwx = (wx[g] - wx[f]) / dx
        fgx[f] = gxf * wxf + theta_H * pf - cvisc * eta * dwx  # Eq. (4.4), P_xx
        ph = cvisc * dwx * dwx
        if shear:
            dwy = (wy[g] - wy[f]) / dx
            fgy[f] = gxf * 0.5 * (wy[f] + wy[g]) - eta * dwy  # P_xy
            ph += dwy * dwy
        phi[f] = eta * ph
        qf[f] = -(Dd * Tf * sT * gx1 + L * Tf * sT * glnp + lam * sT * gT)  # Eq. (4.5), scaled
    # cell updates
    for i in range(N):
        fm = i - 1 if i > 0 else N - 1
        ip = i + 1 if i + 1 < N else 0
        out[0, i] = -(f1[i] - f1[fm]) / dx
        out[1, i] = -(f2[i] - f2[fm]) / dx
        out[2, i] = -(fgx[i] - fgx[fm]) / dx + 0.5 * zH * y[2, i]
        if shear:
            out[3, i] = -(fgy[i] - fgy[fm]) / dx + 0.5 * zH * y[3, i]
        T = y[iT, i]
        jj, t = _locate(x1[i], h, n_int)
        zeta = _spline(coefs, _ZETA, jj, t)
        dwc = (wx[ip] - wx[fm]) / (2.0 * dx)
        rate = -wx[i] * (y[iT, ip] - y[iT, fm]) / (2.0 * dx)
        rate += (T / n[i]) * (1.0 - m1 / m2) * (jf[i] - jf[fm]) / dx
        rate -= 2.0 / (d * n[i]) * ((qf[i] - qf[fm]) / dx + n[i] * T * dwc - 0.5 * (phi[i] + phi[fm]) / theta_H)
        rate += zH * T - n[i] * math.sqrt(T) * zeta * T
        out[iT, i] = rate
    return out


@nb.njit(cache=True)
def rk4_steps(y, params, coefs, dt, n_steps):  # pragma: no cover - compiled
    """Advance y in place by n_steps classical RK4 steps of size dt (autonomous RHS)."""
    for _ in range(n_steps):
        k1 = rhs_hcs_1d(y, params, coefs)
        k2 = rhs_hcs_1d(y + 0.5 * dt * k1, params, coefs)
        k3 = rhs_hcs_1d(y + 0.5 * dt * k2, params, coefs)
        k4 = rhs_hcs_1d(y + dt * k3, params, coefs)
        y += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return y
