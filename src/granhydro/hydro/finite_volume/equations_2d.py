r"""Scaled Navier-Stokes equations of the binary mixture around the HCS in a fully periodic 2D box.

Same scaling as the 1D box (review Eq. 8.13; see :mod:`granhydro.hydro.equations` for the
reduction of every coefficient to its reduced value at the local x_1 times powers of n~ and T~):
tau in HCS collision times, s = (s_x, s_y) in HCS mean free paths, n~_i = n_i/n_H,
g = rho~ w (scaled momentum density), T~ = T/T_H(tau).  The mixture may have d = 2 (disks) or
d = 3 (spheres, fields independent of z); d enters the (2/d) trace term and the 2/(d n) of Eq. (2.11).

Navier-Stokes fluxes in 2D (Eqs. 4.3-4.5, scaled; a = d_x w_x, b = d_x w_y, c = d_y w_x, e = d_y w_y):

    J_1   = -(m_2/X) T~^(1/2) [D* grad x_1 + D_p* grad ln p~ + D'* grad ln T~],  J_2 = -(m_1/m_2) J_1
    P_ij  = Theta p~ delta_ij - eta~ (d_i w_j + d_j w_i - (2/d) delta_ij div w),  eta~ = eta* X T~^(1/2)
    Q     = -D''* T~^(3/2) grad x_1 - L* T~^(3/2) grad ln p~ - lambda* T~^(1/2) grad T~

Balance equations (2.9)-(2.11), no forces:

    d_tau n~_i + div (n~_i w + J_i) = 0
    d_tau g    + div (g w + P)      = (zeta*_H/2) g
    d_tau T~ + w.grad T~ - (T~/n~)(1 - m_1/m_2) div J_1
           + (2/(d n~)) [div Q + Theta^-1 (Theta p~ div w - Phi)] = zeta*_H T~ - zeta*(x_1) n~ T~^(3/2)

with the viscous heating Phi = eta~ [2 a^2 + 2 e^2 + (b + c)^2 - (2/d)(a + e)^2]
= eta~ [c_v a^2 + c_v e^2 + b^2 + c^2 + 2 b c - (4/d) a e] >= 0, c_v = 2(d-1)/d.

Scheme (conservative finite volumes on a uniform periodic grid, cells (i, j) at ((i+1/2) dx, (j+1/2) dy)).
At the x-face (i+1/2, j) field values are two-cell averages and the coefficients splines at the
face x_1; normal derivatives (d_x) are compact, (a_{i+1,j} - a_{i,j})/dx; tangential ones (d_y,
needed only in P_xx and P_xy) are the mean of the two cells' central differences.  y-faces alike.
n~_i, g_x, g_y change by differences of face fluxes, so int n~_i is conserved to round-off and
d/dtau int g = (zeta*_H/2) int g exactly.  T~ uses the non-conservative form: w.grad T~ and
p div w by central differences; Phi is split so that its pure-x terms (c_v a^2 + b^2) are the mean
of the two x-face values, the pure-y terms (c_v e^2 + c^2) the mean of the two y-face values, and
the cross terms (2 b c - (4/d) a e) use cell-centred central differences.  For fields independent
of s_y every y-face flux vanishes and the scheme is *identical* to the 1D one (tested).

Linearised, the scheme's symbols are those of the 1D box along each axis (modified wavenumbers
k_1 = sin(k dx)/dx, k_2 = 2 sin(k dx/2)/dx), so a shear mode w_y ~ cos(k s_x) grows at
s_perp,h = zeta*/2 - eta* k_2^2 (Eq. 8.20 at the modified wavenumber).

Advective flux (``flux``, the 8th entry of ``params``; names in ``FLUXES``).  "central" (0) is the scheme above.
"muscl" (1) replaces the Euler part -- the fluxes n~_i w_n, g w_n + Theta p~ n and the advection of T~
-- by a Rusanov (local Lax-Friedrichs) flux F = [F(q_L) + F(q_R)]/2 - (a/2)(q_R - q_L),
a = max(|w_n| + c_s) over the two face states, c_s^2 = ((d+2)/d) Theta T~/X, with q_L, q_R from a
MUSCL reconstruction of the primitive variables (n~_1, n~_2, w_x, w_y, T~) (van Leer 1979; Rusanov
1961).  Slopes: the unlimited central slope where the profile is smooth on the cell's own scale
(|second difference| <= 0.05 of the value for n~_i, T~, of the sound speed for w, and |central
slope| <= that scale, so face values of n~_i, T~ stay >= half the cell value), van Leer's limited
slope elsewhere (a TVB-type relaxation, Shu 1987, made relative: smooth extrema are not clipped,
so small-amplitude flow keeps the O(dx^3) Rusanov jumps of a centred reconstruction).  w.grad T~ is written -div(T~ w) + T~ div w with the same face
values, so that the T~ row reads T~_i multiplied by a factor plus non-negative multiples of its
neighbours: with the limiter's face values between the neighbouring cell values, n~_i > 0 and T~ > 0
are kept by a forward-Euler step of the Euler part for a dt/dx <= 1/4 (2D; Perthame & Shu 1996 for
the conservative rows).  The Navier-Stokes fluxes J_1, Q and the viscous stress stay central
(compact face gradients, as above), as do p div w and Phi, except that the diffusion velocities are
bounded by the signal speed: |J_i| <= beta a n~_i and |Q| <= beta a (d/2) n~ T~ of the donor cell
(beta = 1/2; J_1 and J_2 = -(m_1/m_2) J_1 scaled together, so m_1 J_1 + m_2 J_2 = 0 stays exact).  In
smooth flow the diffusion velocities are orders below a and nothing changes; where they are not
(cluster edges at Knudsen numbers ~ 1, where Navier-Stokes has left its validity), the cap keeps a
forward-Euler step from emptying a cell of a species or of its thermal energy.  Smooth flow keeps second order (measured, tests/hydro).

"weno5z" (2) and "weno5z-cu" (3): the cluster-regime fluxes (docs/guide/cluster-regime.md).  The same
split as "muscl" -- Euler part upwinded from reconstructed face states, Navier-Stokes fluxes central,
bounded diffusion velocities, T~ advected as -div(T~ w) + T~ div w -- but the face states of
(n~_1, n~_2, w_x, w_y, T~) are WENO5-Z values (Borges et al. 2008 with p = 2, Don & Borges 2013;
formulas in :mod:`._reconstruction`) from the five cells along the face normal, and those of n~_1, n~_2
and T~ pass the Zhang-Shu scaling limiter (Zhang & Shu 2010, 2011), which keeps face and Gauss-Lobatto
centre values >= 5 % of the cell value and acts only next to near-voids: smooth maxima are not clipped,
so the peak densities of clusters keep the reconstruction's fifth order (the Euler part is fifth order
along each axis, tested on an entropy wave; dimension by dimension, so O(dx^2) for nonlinear 2D
structure, like every other term of the scheme).  "weno5z" uses the Rusanov flux above; "weno5z-cu" the
semi-discrete central-upwind flux of Kurganov, Noelle & Petrova (SIAM J. Sci. Comput. 23 (2001)
707-740, Eq. 3.7 with its one-sided local speeds Eq. 3.8):

    F = [a+ F(q_L) - a- F(q_R)]/(a+ - a-) + a+ a-/(a+ - a-) (q_R - q_L),
    a+ = max(w_nL + c_L, w_nR + c_R, 0),  a- = min(w_nL - c_L, w_nR - c_R, 0),

whose numerical viscosity a+ |a-|/(a+ - a-) is below Rusanov's max(|w_n| + c)/2 by up to half in
transonic flow (the face velocity of T~ div w takes the same weights, so a uniform T~ stays uniform).
With a forward-Euler step, the limited face values and either flux keep the cell values of n~_i and T~
positive for (a_x dt/dx + a_y dt/dy) <= 1/6 (the Gauss-Lobatto weight; tested on a violent state);
the IMEX steps are larger and rely on the step rejection of :mod:`granhydro.hydro.imex`.

State layout: data[f, i, j] with f in ``FIELDS_2D`` = (n1, n2, gx, gy, T); axis 1 is x, axis 2 is y
(py-pde's CartesianGrid order).  ``params`` = [dx, zeta*_H, m_1, m_2, d, h_table, dy, flux].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..boxes import FLUXES, Box2DParameters, box_parameters_2d  # noqa: F401  (shared by both discretizations)
from ..tables import evaluate_table

__all__ = ["FIELDS_2D", "FLUXES", "Box2DParameters", "box_parameters_2d", "rhs_numpy_2d", "reference_diffusivities"]

FIELDS_2D = ("n1", "n2", "gx", "gy", "T")


def _sh(a, shift, axis):
    """a at index + shift along axis (periodic): _sh(a, 1, 0)[i] = a[i + 1]."""
    return np.roll(a, -shift, axis=axis)


def rhs_numpy_2d(y: np.ndarray, bp: Box2DParameters) -> np.ndarray:
    """Readable numpy d y/d tau of the scaled 2D equations (module docstring); y has shape (5, Nx, Ny)."""
    dx, zH, m1, m2, d, _, dy = bp.params[:7]
    mode = int(bp.params[7] + 0.5) if bp.params.size > 7 else 0  # FLUXES: 0 central, 1 muscl, 2 weno5z, 3 weno5z-cu
    upwind = mode > 0
    theta_H, cv = 0.5 * m1 * m2, 2.0 * (d - 1.0) / d
    n1, n2, gx, gy, T = y
    n = n1 + n2
    rho = m1 * n1 + m2 * n2
    x1, wx, wy, p = n1 / n, gx / rho, gy / rho, n * T
    h = (dx, dy)

    def cdiff(a, ax):  # central difference at cells
        return (_sh(a, 1, ax) - _sh(a, -1, ax)) / (2.0 * h[ax])

    out = np.empty_like(y)
    div = [np.zeros_like(n) for _ in range(4)]  # divergences of the n1, n2, gx, gy fluxes
    divJ, divQ, phi = np.zeros_like(n), np.zeros_like(n), np.zeros_like(n)
    adv_T = np.zeros_like(n)  # -w.grad T~ (muscl: -div(T~ w) + T~ div w)
    for ax in (0, 1):  # faces normal to axis ax (0: x-faces, 1: y-faces)
        tr = 1 - ax

        def face(a):
            return 0.5 * (a + _sh(a, 1, ax))

        def dnorm(a):
            return (_sh(a, 1, ax) - a) / h[ax]

        def dtan(a):
            c = cdiff(a, tr)
            return 0.5 * (c + _sh(c, 1, ax))

        n1f, n2f, Tf = face(n1), face(n2), face(T)
        nf = n1f + n2f
        Xf, sT, pf = (m1 * n1f + m2 * n2f) / nf, np.sqrt(Tf), nf * Tf
        _, D, Dp, Dq, eta_s, Dd, L, lam = evaluate_table(bp.table, n1f / nf)
        eta = eta_s * Xf * sT
        gx1, gT = dnorm(x1), dnorm(T)
        glnp = dnorm(p) / pf
        J1 = -(m2 / Xf) * sT * (D * gx1 + Dp * glnp + Dq * gT / Tf)  # Eq. (4.3)
        Q = -(Dd * Tf * sT * gx1 + L * Tf * sT * glnp + lam * sT * gT)  # Eq. (4.5)
        wn, wt = (wx, wy) if ax == 0 else (wy, wx)  # normal and tangential velocity
        dn_wn, dn_wt = dnorm(wn), dnorm(wt)  # compact: a, b on x-faces (e, c on y-faces)
        dt_wt, dt_wn = dtan(wt), dtan(wn)  # averaged: e, c on x-faces (a, b on y-faces)
        Pnn = theta_H * pf - eta * (2.0 * dn_wn - (2.0 / d) * (dn_wn + dt_wt))  # Eq. (4.4)
        Pnt = -eta * (dn_wt + dt_wn)
        gnf = face(gx if ax == 0 else gy)
        wnf = face(wn)
        Pgx, Pgy = (Pnn, Pnt) if ax == 0 else (Pnt, Pnn)
        fluxes = (n1f * wnf + J1, n2f * wnf - (m1 / m2) * J1, gnf * face(wx) + Pgx, gnf * face(wy) + Pgy)

        def back(f):  # (f_{+1/2} - f_{-1/2}) / h
            return (f - _sh(f, -1, ax)) / h[ax]

        if upwind:
            fluxes, fT, wface, speed = _rusanov(n1, n2, wx, wy, T, ax, m1, m2, d, mode)
            J1, Q = _bounded_diffusion(J1, Q, n1, n2, T, ax, speed, m1, m2, d)
            viscous = (Pgx - (theta_H * pf if ax == 0 else 0.0), Pgy - (theta_H * pf if ax == 1 else 0.0))
            fluxes = (fluxes[0] + J1, fluxes[1] - (m1 / m2) * J1, fluxes[2] + viscous[0], fluxes[3] + viscous[1])
            adv_T += -back(fT) + T * back(wface)
        else:
            adv_T += -wn * cdiff(T, ax)

        for r in range(4):
            div[r] += back(fluxes[r])
        divJ += back(J1)
        divQ += back(Q)
        ph = eta * (cv * dn_wn**2 + dn_wt**2)
        phi += 0.5 * (ph + _sh(ph, -1, ax))
    a, b, c, e = cdiff(wx, 0), cdiff(wy, 0), cdiff(wx, 1), cdiff(wy, 1)
    coef = evaluate_table(bp.table, x1)
    eta_c = coef[4] * (rho / n) * np.sqrt(T)
    phi += eta_c * (2.0 * b * c - (4.0 / d) * a * e)
    out[0], out[1] = -div[0], -div[1]  # Eq. (2.9)
    out[2] = -div[2] + 0.5 * zH * gx  # Eq. (2.10)
    out[3] = -div[3] + 0.5 * zH * gy
    heat = divQ + p * (a + e) - phi / theta_H
    out[4] = (adv_T + (T / n) * (1.0 - m1 / m2) * divJ - 2.0 / (d * n) * heat
              + zH * T - n * np.sqrt(T) * coef[0] * T)  # Eq. (2.11)
    return out


SMOOTH = 0.05  # muscl: the central slope where |second difference| <= SMOOTH * the cell's scale


def _slope(dm, dp, scale):
    """Central slope (dm + dp)/2 where smooth on the cell's scale (|dp - dm| <= SMOOTH scale and
    |dm + dp| <= scale), else van Leer's 2 dm dp/(dm + dp) where dm dp > 0, else 0."""
    prod = dm * dp
    vl = np.where(prod > 0.0, 2.0 * prod / np.where(prod > 0.0, dm + dp, 1.0), 0.0)
    smooth = (np.abs(dp - dm) <= SMOOTH * scale) & (np.abs(dm + dp) <= scale)
    return np.where(smooth, 0.5 * (dm + dp), vl)


def _weno5z(vm2, vm1, v0, vp1, vp2):
    """WENO5-Z (p = 2) value at the face between v0 and vp1 (:mod:`._reconstruction`, numpy form)."""
    from ._reconstruction import EPS_REL

    q0 = (2.0 * vm2 - 7.0 * vm1 + 11.0 * v0) / 6.0
    q1 = (-vm1 + 5.0 * v0 + 2.0 * vp1) / 6.0
    q2 = (2.0 * v0 + 5.0 * vp1 - vp2) / 6.0
    b0 = 13.0 / 12.0 * (vm2 - 2.0 * vm1 + v0) ** 2 + 0.25 * (vm2 - 4.0 * vm1 + 3.0 * v0) ** 2
    b1 = 13.0 / 12.0 * (vm1 - 2.0 * v0 + vp1) ** 2 + 0.25 * (vm1 - vp1) ** 2
    b2 = 13.0 / 12.0 * (v0 - 2.0 * vp1 + vp2) ** 2 + 0.25 * (3.0 * v0 - 4.0 * vp1 + vp2) ** 2
    eps = EPS_REL * 0.2 * (vm2**2 + vm1**2 + v0**2 + vp1**2 + vp2**2) + 1e-300
    t5 = np.abs(b0 - b2)
    a = [dk * (1.0 + (t5 / (bk + eps)) ** 2) for dk, bk in ((0.1, b0), (0.6, b1), (0.3, b2))]
    return (a[0] * q0 + a[1] * q1 + a[2] * q2) / (a[0] + a[1] + a[2])


def _zhang_shu(u, um, up):
    """Zhang-Shu scaling of the face values (um, up) of cells of average u (:mod:`._reconstruction`)."""
    from ._reconstruction import FLOOR

    m = np.minimum(np.minimum(um, up), 1.5 * (u - (um + up) / 6.0))
    floor = FLOOR * u
    th = np.where(m >= floor, 1.0, np.where(u > 0.0, (u - floor) / np.where(u - m > 0.0, u - m, 1.0), 0.0))
    th = np.clip(th, 0.0, 1.0)
    return u + th * (um - u), u + th * (up - u)


def _faces(a, ax, mode, scale, positive):
    """(plus-face, minus-face) values of every cell along ``ax``: MUSCL (mode 1) or WENO5-Z with the
    Zhang-Shu scaling where ``positive`` (modes 2, 3)."""
    if mode == 1:
        s = _slope(a - _sh(a, -1, ax), _sh(a, 1, ax) - a, scale)
        return a + 0.5 * s, a - 0.5 * s
    v = [_sh(a, k, ax) for k in (-2, -1, 0, 1, 2)]
    up, um = _weno5z(*v), _weno5z(*v[::-1])
    if positive:
        um, up = _zhang_shu(a, um, up)
    return up, um


def _face_states(n1, n2, wx, wy, T, ax, m1, m2, d, mode=1):
    """(left, right) states of (n~_1, n~_2, w_x, w_y, T~) at the faces normal to ``ax`` (face i+1/2: left
    from cell i, right from cell i+1): MUSCL (mode 1) or WENO5-Z + Zhang-Shu (modes 2, 3)."""
    theta_H = 0.5 * m1 * m2
    L, R = [], []
    cs = np.sqrt((d + 2.0) / d * theta_H * T * (n1 + n2) / (m1 * n1 + m2 * n2))
    for f, a in enumerate((n1, n2, wx, wy, T)):
        up, um = _faces(a, ax, mode, cs if f in (2, 3) else a, f not in (2, 3))
        L.append(up)
        R.append(_sh(um, 1, ax))
    return L, R


def _numerical_flux(L, R, ax, m1, m2, d, mode=1):
    """Rusanov (modes 1, 2) or Kurganov-Noelle-Petrova central-upwind (mode 3) flux of the Euler part from
    the face states (L, R) of :func:`_face_states`: ((n1, n2, gx, gy) fluxes incl. Theta p~, T~ w_n, face
    w_n, speed a)."""
    theta_H = 0.5 * m1 * m2
    out = []
    for q in (L, R):
        nn1, nn2, vx, vy, TT = q
        r = m1 * nn1 + m2 * nn2
        wn = vx if ax == 0 else vy
        c = np.sqrt((d + 2.0) / d * theta_H * TT * (nn1 + nn2) / r)
        p = theta_H * (nn1 + nn2) * TT
        cons = (nn1, nn2, r * vx, r * vy, TT)
        flux = (nn1 * wn, nn2 * wn, r * vx * wn + (p if ax == 0 else 0.0), r * vy * wn + (p if ax == 1 else 0.0),
                TT * wn)
        out.append((cons, flux, c, wn))
    (cL, fL, sL, wL), (cR, fR, sR, wR) = out
    if mode == 3:
        ap = np.maximum(np.maximum(wL + sL, wR + sR), 0.0)
        am = np.minimum(np.minimum(wL - sL, wR - sR), 0.0)
        bL, bR, dd, a = ap / (ap - am), -am / (ap - am), -ap * am / (ap - am), np.maximum(ap, -am)
    else:
        a = np.maximum(np.abs(wL) + sL, np.abs(wR) + sR)
        bL, bR, dd = 0.5, 0.5, 0.5 * a
    F = [bL * fL[r] + bR * fR[r] - dd * (cR[r] - cL[r]) for r in range(5)]
    return F[:4], F[4], bL * wL + bR * wR, a


def _rusanov(n1, n2, wx, wy, T, ax, m1, m2, d, mode=1):
    """The Euler-part fluxes at the faces normal to ``ax``: :func:`_numerical_flux` of :func:`_face_states`."""
    L, R = _face_states(n1, n2, wx, wy, T, ax, m1, m2, d, mode)
    return _numerical_flux(L, R, ax, m1, m2, d, mode)


BETA = 0.5  # muscl: |J_i| <= BETA a n_i and |Q| <= BETA a (d/2) n T of the donor cell (module docstring)


def _bounded_diffusion(J1, Q, n1, n2, T, ax, a, m1, m2, d):
    """The face fluxes J_1 (with J_2 = -(m_1/m_2) J_1, scaled together) and Q capped so that a
    diffusion velocity never exceeds BETA times the face's signal speed a (donor-cell densities)."""
    up = J1 > 0.0
    n1d = np.where(up, n1, _sh(n1, 1, ax))
    n2d = np.where(up, _sh(n2, 1, ax), n2)
    cap = BETA * a
    aj = np.abs(J1)
    th = np.minimum(1.0, np.where(aj > cap * n1d, cap * n1d / np.where(aj > 0, aj, 1.0), 1.0))
    aj2 = (m1 / m2) * aj * th
    th = np.where(aj2 > cap * n2d, cap * n2d / np.where(aj > 0, (m1 / m2) * aj, 1.0), th)
    e = 0.5 * d * (n1 + n2) * T
    ed = np.where(Q > 0.0, e, _sh(e, 1, ax))
    aq = np.abs(Q)
    Q = np.where(aq > cap * ed, Q * cap * ed / np.where(aq > 0, aq, 1.0), Q)
    return J1 * th, Q


@dataclass(frozen=True)
class Diffusivities:
    """Bounds on the diagonal diffusivities [-] of the scaled equations, per row of the state.

    Linearised at a state (n~, x_1, T~), the coefficient of the 5-point Laplacian in the row of
    n_1 is (m_2/X)(D* x_2 + D_p*), its (n_1, n_2) block has eigenvalues 0 and D* (mass density
    does not diffuse); the g rows carry eta* (transverse) and c_v eta* (longitudinal); the T row
    (2/d)(lambda* + L*) - ((m_2 - m_1)/X)(D_p* + D'*) (Eqs. 8.18, 8.26, 8.27), all times T~^(1/2)/n~.
    The bounds take absolute values term by term: n: (|D*| + |D_p*|) max(m_1, m_2)/X,
    g: c_v eta*, T: (2/d)(lambda* + |L*|) + (|m_2 - m_1|/X)(|D_p*| + |D'*|).
    """

    n: float
    g: float
    T: float

    def per_field(self) -> np.ndarray:
        return np.array([self.n, self.n, self.g, self.g, self.T])


def reference_diffusivities(y: np.ndarray, bp: Box2DParameters) -> Diffusivities:
    """Max over the cells of the diffusivity bounds of :class:`Diffusivities` (at the HCS reference
    n~ = T~ = 1, x_1 = x_1H when y is the HCS)."""
    _, _, m1, m2, d = bp.params[:5]
    n = y[0] + y[1]
    x1 = y[0] / n
    X = x1 * m1 + (1.0 - x1) * m2
    c = np.abs(evaluate_table(bp.table, x1))
    w = np.sqrt(np.maximum(y[4], 0.0)) / n
    cv = 2.0 * (d - 1.0) / d
    return Diffusivities(n=float(np.max((c[1] + c[2]) * max(m1, m2) / X * w)),
                         g=float(np.max(cv * c[4] * w)),
                         T=float(np.max((2.0 / d * (c[7] + c[6]) + abs(m2 - m1) / X * (c[2] + c[3])) * w)))
