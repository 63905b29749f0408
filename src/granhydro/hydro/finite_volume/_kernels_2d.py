"""Compiled (numba) right-hand side of the scaled 2D HCS-box equations.

The scheme of :func:`granhydro.hydro.equations_2d.rhs_numpy_2d` (equations, stencils and the
split of the viscous heating are documented there) as explicit loops with periodic wrap.  As in
:mod:`._kernels`, the mixture, the grid spacings and the coefficient splines enter as DATA
(``params`` = [dx, zeta*_H, m_1, m_2, d, h_table, dy[, flux]], ``coefs``), so one disk-cached
compilation serves every mixture, every grid size and every advective flux: ``flux`` = 0 (or
absent) is the central scheme, 1 the positivity-preserving MUSCL-Rusanov flux (van Leer-limited
primitive reconstruction), 2 WENO5-Z + Zhang-Shu with the Rusanov flux, 3 the same with the
Kurganov-Noelle-Petrova central-upwind flux (see :mod:`.equations_2d`, :mod:`._reconstruction`).
Serial loops (the machines this runs on are shared).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._kernels_1d import _locate, _spline, face_coefficients
from ._reconstruction import weno5z, zhang_shu_theta

# EPS_REL and FLOOR of ._reconstruction are compile-time constants of the inlined weno5z/zhang_shu_theta,
# and numba's disk cache checks only this file: edit this line too when changing them (now 0.1, 0.05).

__all__ = ["rhs_hcs_2d", "rk4_steps_2d"]

_ZETA, _D, _DP, _DQ, _ETA, _DD, _L, _LAM = range(8)
_BETA = 0.5  # muscl: diffusion velocities bounded by this fraction of the local signal speed (equations_2d)


_SMOOTH = 0.05  # muscl: unlimited central slope where |second difference| <= _SMOOTH * scale (equations_2d)


@nb.njit(cache=True, inline="always")
def _slope(dm, dp, scale):  # pragma: no cover - compiled
    """MUSCL slope from the backward/forward differences: the central (dm + dp)/2 where the profile is
    smooth on the cell's own scale (|dp - dm| <= _SMOOTH scale and |dm + dp| <= scale), else van Leer's
    2 dm dp/(dm + dp) (0 at a sharp extremum)."""
    if abs(dp - dm) <= _SMOOTH * scale and abs(dm + dp) <= scale:
        return 0.5 * (dm + dp)
    prod = dm * dp
    return 2.0 * prod / (dm + dp) if prod > 0.0 else 0.0


@nb.njit(cache=True)
def rhs_hcs_2d(y, params, coefs):  # pragma: no cover - compiled
    """d y/d tau, y of shape (5, Nx, Ny) = (n1, n2, gx, gy, T); returns a new array."""
    _, Nx, Ny = y.shape
    dx, zH, m1, m2, d, h, dy = params[0], params[1], params[2], params[3], params[4], params[5], params[6]
    n_int = coefs.shape[2]
    theta_H = 0.5 * m1 * m2
    cv = 2.0 * (d - 1.0) / d
    n = np.empty((Nx, Ny))
    x1 = np.empty((Nx, Ny))
    wx = np.empty((Nx, Ny))
    wy = np.empty((Nx, Ny))
    p = np.empty((Nx, Ny))
    for i in range(Nx):
        for j in range(Ny):
            n[i, j] = y[0, i, j] + y[1, i, j]
            x1[i, j] = y[0, i, j] / n[i, j]
            rho = m1 * y[0, i, j] + m2 * y[1, i, j]
            wx[i, j] = y[2, i, j] / rho
            wy[i, j] = y[3, i, j] / rho
            p[i, j] = n[i, j] * y[4, i, j]
    # cell-centred central differences of the velocity: a = dx wx, b = dx wy, c = dy wx, e = dy wy
    ca = np.empty((Nx, Ny))
    cb = np.empty((Nx, Ny))
    cc = np.empty((Nx, Ny))
    ce = np.empty((Nx, Ny))
    for i in range(Nx):
        ip = i + 1 if i + 1 < Nx else 0
        im = i - 1 if i > 0 else Nx - 1
        for j in range(Ny):
            jp = j + 1 if j + 1 < Ny else 0
            jm = j - 1 if j > 0 else Ny - 1
            ca[i, j] = (wx[ip, j] - wx[im, j]) / (2.0 * dx)
            cb[i, j] = (wy[ip, j] - wy[im, j]) / (2.0 * dx)
            cc[i, j] = (wx[i, jp] - wx[i, jm]) / (2.0 * dy)
            ce[i, j] = (wy[i, jp] - wy[i, jm]) / (2.0 * dy)
    mode = int(params[7] + 0.5) if params.shape[0] > 7 else 0  # 0 central, 1 muscl, 2 weno5z, 3 weno5z-cu
    upwind = mode > 0
    # face states of the primitive variables (n1, n2, wx, wy, T): fp[ax, f, i, j] at the cell's plus face
    # (i+1/2 for ax = 0, j+1/2 for ax = 1), fm at its minus face
    fp = np.empty((2, 5, Nx, Ny))
    fm = np.empty((2, 5, Nx, Ny))
    if mode == 1:  # MUSCL: limited slopes
        for i in range(Nx):
            ip = i + 1 if i + 1 < Nx else 0
            im = i - 1 if i > 0 else Nx - 1
            for j in range(Ny):
                jp = j + 1 if j + 1 < Ny else 0
                jm = j - 1 if j > 0 else Ny - 1
                cs_c = math.sqrt((d + 2.0) / d * theta_H * y[4, i, j] * n[i, j] / (m1 * y[0, i, j] + m2 * y[1, i, j]))
                for f in range(5):
                    if f == 2:
                        a0, ax_p, ax_m, ay_p, ay_m = wx[i, j], wx[ip, j], wx[im, j], wx[i, jp], wx[i, jm]
                    elif f == 3:
                        a0, ax_p, ax_m, ay_p, ay_m = wy[i, j], wy[ip, j], wy[im, j], wy[i, jp], wy[i, jm]
                    else:
                        r = f if f < 2 else 4
                        a0, ax_p, ax_m, ay_p, ay_m = y[r, i, j], y[r, ip, j], y[r, im, j], y[r, i, jp], y[r, i, jm]
                    scale = cs_c if (f == 2 or f == 3) else a0  # velocities on the sound speed, n_i, T~ on themselves
                    s0 = _slope(a0 - ax_m, ax_p - a0, scale)
                    s1 = _slope(a0 - ay_m, ay_p - a0, scale)
                    fp[0, f, i, j] = a0 + 0.5 * s0
                    fm[0, f, i, j] = a0 - 0.5 * s0
                    fp[1, f, i, j] = a0 + 0.5 * s1
                    fm[1, f, i, j] = a0 - 0.5 * s1
    elif mode >= 2:  # WENO5-Z, then the Zhang-Shu scaling of n1, n2, T (_reconstruction)
        pr = np.empty((5, Nx, Ny))
        for i in range(Nx):
            for j in range(Ny):
                pr[0, i, j] = y[0, i, j]
                pr[1, i, j] = y[1, i, j]
                pr[2, i, j] = wx[i, j]
                pr[3, i, j] = wy[i, j]
                pr[4, i, j] = y[4, i, j]
        for f in range(5):
            limit = f != 2 and f != 3
            for i in range(Nx):  # x-faces
                im2, im1, ip1, ip2 = (i - 2) % Nx, (i - 1) % Nx, (i + 1) % Nx, (i + 2) % Nx
                for j in range(Ny):
                    v0 = pr[f, i, j]
                    vm2, vm1, vp1, vp2 = pr[f, im2, j], pr[f, im1, j], pr[f, ip1, j], pr[f, ip2, j]
                    up_ = weno5z(vm2, vm1, v0, vp1, vp2)
                    um_ = weno5z(vp2, vp1, v0, vm1, vm2)
                    if limit:
                        th = zhang_shu_theta(v0, um_, up_)
                        if th < 1.0:
                            up_ = v0 + th * (up_ - v0)
                            um_ = v0 + th * (um_ - v0)
                    fp[0, f, i, j] = up_
                    fm[0, f, i, j] = um_
            for i in range(Nx):  # y-faces
                for j in range(Ny):
                    v0 = pr[f, i, j]
                    vm2, vm1 = pr[f, i, (j - 2) % Ny], pr[f, i, (j - 1) % Ny]
                    vp1, vp2 = pr[f, i, (j + 1) % Ny], pr[f, i, (j + 2) % Ny]
                    up_ = weno5z(vm2, vm1, v0, vp1, vp2)
                    um_ = weno5z(vp2, vp1, v0, vm1, vm2)
                    if limit:
                        th = zhang_shu_theta(v0, um_, up_)
                        if th < 1.0:
                            up_ = v0 + th * (up_ - v0)
                            um_ = v0 + th * (um_ - v0)
                    fp[1, f, i, j] = up_
                    fm[1, f, i, j] = um_
    cs2 = (d + 2.0) / d * theta_H  # c_s^2 = cs2 T~/X, adiabatic sound speed (scaled)
    # face fluxes: [0] x-face (i+1/2, j), [1] y-face (i, j+1/2); rows n1, n2, gx, gy, J1, Q, phi,
    # T w_n (advected T~) and the face normal velocity
    fx = np.empty((9, Nx, Ny))
    fy = np.empty((9, Nx, Ny))
    for ax in range(2):
        hh = dx if ax == 0 else dy
        for i in range(Nx):
            for j in range(Ny):
                if ax == 0:
                    i2 = i + 1 if i + 1 < Nx else 0
                    j2 = j
                else:
                    i2 = i
                    j2 = j + 1 if j + 1 < Ny else 0
                n1f = 0.5 * (y[0, i, j] + y[0, i2, j2])
                n2f = 0.5 * (y[1, i, j] + y[1, i2, j2])
                Tf = 0.5 * (y[4, i, j] + y[4, i2, j2])
                nf = n1f + n2f
                Xf = (m1 * n1f + m2 * n2f) / nf
                sT = math.sqrt(Tf)
                pf = nf * Tf
                D, Dp, Dq, eta, Dd, L, lam = face_coefficients(coefs, h, n_int, n1f / nf)
                eta = eta * Xf * sT
                gx1 = (x1[i2, j2] - x1[i, j]) / hh
                glnp = (p[i2, j2] - p[i, j]) / (hh * pf)
                gT = (y[4, i2, j2] - y[4, i, j]) / hh
                j1 = -(m2 / Xf) * sT * (D * gx1 + Dp * glnp + Dq * gT / Tf)  # Eq. (4.3)
                q = -(Dd * Tf * sT * gx1 + L * Tf * sT * glnp + lam * sT * gT)  # Eq. (4.5)
                wxf = 0.5 * (wx[i, j] + wx[i2, j2])
                wyf = 0.5 * (wy[i, j] + wy[i2, j2])
                if ax == 0:
                    wnf = wxf
                    gnf = 0.5 * (y[2, i, j] + y[2, i2, j2])
                    dn_wn = (wx[i2, j2] - wx[i, j]) / hh  # a
                    dn_wt = (wy[i2, j2] - wy[i, j]) / hh  # b
                    dt_wt = 0.5 * (ce[i, j] + ce[i2, j2])  # e
                    dt_wn = 0.5 * (cc[i, j] + cc[i2, j2])  # c
                else:
                    wnf = wyf
                    gnf = 0.5 * (y[3, i, j] + y[3, i2, j2])
                    dn_wn = (wy[i2, j2] - wy[i, j]) / hh  # e
                    dn_wt = (wx[i2, j2] - wx[i, j]) / hh  # c
                    dt_wt = 0.5 * (ca[i, j] + ca[i2, j2])  # a
                    dt_wn = 0.5 * (cb[i, j] + cb[i2, j2])  # b
                pnn = theta_H * pf - eta * (2.0 * dn_wn - (2.0 / d) * (dn_wn + dt_wt))  # Eq. (4.4)
                pnt = -eta * (dn_wt + dt_wn)
                f = fx if ax == 0 else fy
                if upwind:  # Rusanov / central-upwind flux of the Euler part from the reconstructed face states
                    n1L = fp[ax, 0, i, j]
                    n1R = fm[ax, 0, i2, j2]
                    n2L = fp[ax, 1, i, j]
                    n2R = fm[ax, 1, i2, j2]
                    wxL = fp[ax, 2, i, j]
                    wxR = fm[ax, 2, i2, j2]
                    wyL = fp[ax, 3, i, j]
                    wyR = fm[ax, 3, i2, j2]
                    TL = fp[ax, 4, i, j]
                    TR = fm[ax, 4, i2, j2]
                    rL = m1 * n1L + m2 * n2L
                    rR = m1 * n1R + m2 * n2R
                    wnL = wxL if ax == 0 else wyL
                    wnR = wxR if ax == 0 else wyR
                    cL = math.sqrt(cs2 * TL * (n1L + n2L) / rL)
                    cR = math.sqrt(cs2 * TR * (n1R + n2R) / rR)
                    if mode == 3:  # Kurganov-Noelle-Petrova: one-sided local speeds a+ >= 0 >= a-
                        ap = max(wnL + cL, wnR + cR, 0.0)
                        am = min(wnL - cL, wnR - cR, 0.0)
                        a = ap if ap > -am else -am
                        bL = ap / (ap - am)
                        bR = -am / (ap - am)
                        dd = -ap * am / (ap - am)
                    else:  # Rusanov: a = max(|w_n| + c_s), F = (F_L + F_R)/2 - (a/2)(q_R - q_L)
                        sL = abs(wnL) + cL
                        sR = abs(wnR) + cR
                        a = sL if sL > sR else sR
                        bL = 0.5
                        bR = 0.5
                        dd = 0.5 * a
                    # bounded diffusion velocities: |J_i| <= BETA a n_i(donor), |Q| <= BETA a (d/2) n T(donor),
                    # the species pair scaled together so that m_1 J_1 + m_2 J_2 = 0 stays exact
                    th = 1.0
                    n1d = y[0, i, j] if j1 > 0.0 else y[0, i2, j2]
                    n2d = y[1, i2, j2] if j1 > 0.0 else y[1, i, j]
                    cap = _BETA * a
                    if abs(j1) > cap * n1d:
                        th = cap * n1d / abs(j1)
                    if (m1 / m2) * abs(j1) * th > cap * n2d:
                        th = cap * n2d / ((m1 / m2) * abs(j1))
                    j1 *= th
                    ed = (0.5 * d * (y[0, i, j] + y[1, i, j]) * y[4, i, j] if q > 0.0
                          else 0.5 * d * (y[0, i2, j2] + y[1, i2, j2]) * y[4, i2, j2])
                    if abs(q) > cap * ed:
                        q *= cap * ed / abs(q)
                    pe = theta_H * (bL * (n1L + n2L) * TL + bR * (n1R + n2R) * TR)
                    f[0, i, j] = bL * n1L * wnL + bR * n1R * wnR - dd * (n1R - n1L) + j1
                    f[1, i, j] = bL * n2L * wnL + bR * n2R * wnR - dd * (n2R - n2L) - (m1 / m2) * j1
                    fgx = bL * rL * wxL * wnL + bR * rR * wxR * wnR - dd * (rR * wxR - rL * wxL)
                    fgy = bL * rL * wyL * wnL + bR * rR * wyR * wnR - dd * (rR * wyR - rL * wyL)
                    vnn = pnn - theta_H * pf  # viscous parts, central as in the central scheme
                    if ax == 0:
                        f[2, i, j] = fgx + pe + vnn
                        f[3, i, j] = fgy + pnt
                    else:
                        f[2, i, j] = fgx + pnt
                        f[3, i, j] = fgy + pe + vnn
                    f[7, i, j] = bL * TL * wnL + bR * TR * wnR - dd * (TR - TL)
                    f[8, i, j] = bL * wnL + bR * wnR
                else:
                    f[0, i, j] = n1f * wnf + j1
                    f[1, i, j] = n2f * wnf - (m1 / m2) * j1
                    if ax == 0:
                        f[2, i, j] = gnf * wxf + pnn
                        f[3, i, j] = gnf * wyf + pnt
                    else:
                        f[2, i, j] = gnf * wxf + pnt
                        f[3, i, j] = gnf * wyf + pnn
                f[4, i, j] = j1
                f[5, i, j] = q
                f[6, i, j] = eta * (cv * dn_wn * dn_wn + dn_wt * dn_wt)
    out = np.empty_like(y)
    for i in range(Nx):
        im = i - 1 if i > 0 else Nx - 1
        ip = i + 1 if i + 1 < Nx else 0
        for j in range(Ny):
            jm = j - 1 if j > 0 else Ny - 1
            jp = j + 1 if j + 1 < Ny else 0
            for r in range(4):
                out[r, i, j] = -(fx[r, i, j] - fx[r, im, j]) / dx - (fy[r, i, j] - fy[r, i, jm]) / dy
            out[2, i, j] += 0.5 * zH * y[2, i, j]  # Eq. (2.10)
            out[3, i, j] += 0.5 * zH * y[3, i, j]
            T = y[4, i, j]
            nn = n[i, j]
            jj, t = _locate(x1[i, j], h, n_int)
            zeta = _spline(coefs, _ZETA, jj, t)
            eta_c = _spline(coefs, _ETA, jj, t) * (m1 * y[0, i, j] + m2 * y[1, i, j]) / nn * math.sqrt(T)
            divJ = (fx[4, i, j] - fx[4, im, j]) / dx + (fy[4, i, j] - fy[4, i, jm]) / dy
            divQ = (fx[5, i, j] - fx[5, im, j]) / dx + (fy[5, i, j] - fy[5, i, jm]) / dy
            phi = 0.5 * (fx[6, i, j] + fx[6, im, j]) + 0.5 * (fy[6, i, j] + fy[6, i, jm])
            phi += eta_c * (2.0 * cb[i, j] * cc[i, j] - (4.0 / d) * ca[i, j] * ce[i, j])
            if upwind:  # -w.grad T~ = -div(T~ w) + T~ div w, both from the same face values
                rate = (-(fx[7, i, j] - fx[7, im, j]) / dx - (fy[7, i, j] - fy[7, i, jm]) / dy
                        + T * ((fx[8, i, j] - fx[8, im, j]) / dx + (fy[8, i, j] - fy[8, i, jm]) / dy))
            else:
                rate = -(wx[i, j] * (y[4, ip, j] - y[4, im, j]) / (2.0 * dx)
                         + wy[i, j] * (y[4, i, jp] - y[4, i, jm]) / (2.0 * dy))
            rate += (T / nn) * (1.0 - m1 / m2) * divJ
            rate -= 2.0 / (d * nn) * (divQ + p[i, j] * (ca[i, j] + ce[i, j]) - phi / theta_H)
            rate += zH * T - nn * math.sqrt(T) * zeta * T  # Eq. (2.11)
            out[4, i, j] = rate
    return out


@nb.njit(cache=True)
def rk4_steps_2d(y, params, coefs, dt, n_steps):  # pragma: no cover - compiled
    """Advance y in place by n_steps classical RK4 steps of size dt."""
    for _ in range(n_steps):
        k1 = rhs_hcs_2d(y, params, coefs)
        k2 = rhs_hcs_2d(y + 0.5 * dt * k1, params, coefs)
        k3 = rhs_hcs_2d(y + 0.5 * dt * k2, params, coefs)
        k4 = rhs_hcs_2d(y + dt * k3, params, coefs)
        y += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return y
