r"""Navier-Stokes equations of a dilute binary granular mixture around the HCS, scaled, in 1D.

Scaling (review Eq. 8.13).  The homogeneous cooling state has constant n_H, x_1H and Haff's
T_H(t) (Eq. 8.11), v0H = [2 T_H (m_1 + m_2)/(m_1 m_2)]^(1/2), nu0H = n_H sigma_12^(d-1) v0H.
Time tau = int nu0H dt (collision times), length s = r/l with the mean free path
l = v0H/nu0H = 1/(n_H sigma_12^(d-1)) (constant for a dilute gas, so d s/dt = 0), and

    n~_i = n_i/n_H,   w = u/v0H(t),   T~ = T/T_H(t),   masses in units of m_1 + m_2 (m_i -> mu_ij).

Then d/dt = nu0H d/dtau, grad = l^-1 d/ds, dT_H/dt = -zeta_H T_H and dv0H/dt = -(zeta_H/2) v0H
(Eq. 8.10), with zeta*_H = zeta_H/nu0H = zeta*(x_1H).  Write n~ = n~_1 + n~_2, x_1 = n~_1/n~,
rho~ = m_1 n~_1 + m_2 n~_2, X = rho~/n~ = x_1 m_1 + x_2 m_2, Theta = T_H/[(m_1+m_2) v0H^2]
= m_1 m_2/2 (so p/(n_H (m_1+m_2) v0H^2) = Theta n~ T~), g = rho~ w (momentum density).

Local coefficients.  Each coefficient of Eqs. (4.3)-(4.5) is its reduced value at the local x_1
(:mod:`granhydro.hydro.tables`) times the local scale of Eqs. (8.18), (8.26), (8.27), with local
v0^2 = v0H^2 T~ and nu0 = nu0H n~ T~^(1/2) (nu0 ~ n T^(1/2) for hard spheres).  In scaled form:

    D   = D*  n v0^2/nu0                     ->  ~ T~^(1/2)
    D_p = D_p* m_1 m_2 n^2 v0^2/(rho^2 nu0)  ->  (rho/p) D_p grad p ~ T~^(1/2) d ln p~   (D' alike)
    eta = eta* rho v0^2/nu0                  ->  eta~ = eta* X T~^(1/2)
    D'' = D''* n v0^2/(nu0 T)                ->  T^2 D'' grad x_1 ~ T~^(3/2)
    L   = L* v0^2/nu0                        ->  L grad p ~ T~^(3/2) d ln p~,  p~ = n~ T~
    lambda = lambda* n v0^2/nu0              ->  ~ T~^(1/2)
    zeta = zeta*(x_1) nu0                    ->  zeta/nu0H = zeta*(x_1) n~ T~^(1/2)

Scaled fluxes (j_i/(m_i n_H v0H) = number flux J_i, q/(n_H v0H T_H) = Q, P/(n_H (m_1+m_2) v0H^2)):

    J_1 = -(m_2/X) T~^(1/2) [D* d_s x_1 + D_p* d_s ln p~ + D'* d_s ln T~],   J_2 = -(m_1/m_2) J_1
    P_xx = Theta n~ T~ - (2(d-1)/d) eta~ d_s w_x,     P_xy = -eta~ d_s w_y
    Q    = -D''* T~^(3/2) d_s x_1 - L* T~^(3/2) d_s ln p~ - lambda* T~^(1/2) d_s T~

Balance equations (2.9)-(2.11), no forces, scaled (1D: fields depend on s = x only):

    d_tau n~_i + d_s (n~_i w_x + J_i) = 0                                         (2.9)
    d_tau g    + d_s (g w_x + P_x.)   = (zeta*_H/2) g                             (2.10)
    d_tau T~ + w_x d_s T~ - (T~/n~)(1 - m_1/m_2) d_s J_1
             + (2/(d n~)) [d_s Q + (P:grad w)/Theta] = zeta*_H T~ - zeta*(x_1) n~ T~^(1/2) T~   (2.11)

with P:grad w = Theta n~ T~ d_s w_x - Phi, Phi = eta~ [(2(d-1)/d)(d_s w_x)^2 + (d_s w_y)^2] >= 0.
The (zeta*_H/2) g and zeta*_H T~ terms come from dv0H/dt and dT_H/dt.  Integrating (2.10) over
the periodic box, d/dtau int g ds = (zeta*_H/2) int g ds exactly; int n~_i ds is conserved.  The
HCS (n~_i = x_iH, w = 0, T~ = 1) is a fixed point (zeta*_H = zeta*(x_1H)).  Linearising with
rho = dx_1/x_1, theta = dT~, Pi = dp~ = dn~ + dT~, w gives Eq. (8.17) for w_y and Eq. (8.22) with
Eqs. (8.23)-(8.25) for (rho, theta, Pi, w_x) -- checked numerically in tests/hydro (test_linear).

Scheme (finite volumes, periodic uniform grid, cell centres s_i = (i + 1/2) dx).  Conserved rows
n~_1, n~_2, g_x, g_y are updated by differences of face fluxes, so int n~_i and int g change only
by round-off (and by the exact source (zeta*_H/2) g).  At face i+1/2: field values are the
average of the two cells, gradients are (a_{i+1} - a_i)/dx, coefficients are splines at the face
x_1.  T~ is advanced in the non-conservative form (2.11); w_x d_s T~ and the pressure work use
central differences (a_{i+1} - a_{i-1})/(2 dx); Phi is the mean of the two face values.

Modified wavenumber.  Linearised, every first-derivative term (advection, pressure, p div u) acts
on exp(i k s) as i k_1 with k_1 = sin(k dx)/dx, every second-derivative (flux) term as -k_2^2 with
k_2 = 2 sin(k dx/2)/dx.  So the semi-discrete growth rates are the eigenvalues of
M_h(k) = M0 + i k_1 M1 + k_2^2 M2 (and s_perp,h = zeta*/2 - eta* k_2^2): relative to Eq. (8.28)
the error is O((k dx)^2), with k_1 = k (1 - (k dx)^2/6 + ...), k_2 = k (1 - (k dx)^2/24 + ...).
:func:`discrete_matrices` builds M_h; the runner reports both the exact and the grid theory.

State layout (py-pde FieldCollection of ScalarFields on a periodic CartesianGrid): rows
``n1, n2, gx[, gy], T`` -- ``gy`` only when the scene asks for transverse (shear) dynamics.
"""

from __future__ import annotations

import numpy as np

from ...linear import DispersionMatrices
from ..tables import evaluate_table
# scene-level parts shared with the spectral discretization, re-exported under their old names
from ..boxes import (BoxParameters, box_parameters, check_well_posed, field_names, grid_matrices,  # noqa: F401
                     grid_wavenumbers, state_from_linear)

__all__ = ["BoxParameters", "box_parameters", "rhs_numpy", "discrete_wavenumbers", "discrete_matrices",
           "field_names", "state_from_linear", "check_well_posed"]


def _face(a):
    return 0.5 * (a + np.roll(a, -1))


def _dface(a, dx):
    return (np.roll(a, -1) - a) / dx


def _div(f, dx):
    return (f - np.roll(f, 1)) / dx


def _dcell(a, dx):
    return (np.roll(a, -1) - np.roll(a, 1)) / (2.0 * dx)


def rhs_numpy(y: np.ndarray, bp: BoxParameters) -> np.ndarray:
    """Readable numpy right-hand side d y/d tau of the scaled equations (module docstring)."""
    dx, zH, m1, m2, d = bp.params[:5]
    theta_H = 0.5 * m1 * m2
    cvisc = 2.0 * (d - 1.0) / d
    shear = y.shape[0] == 5
    n1, n2, gx, T = y[0], y[1], y[2], y[-1]
    n = n1 + n2
    rho = m1 * n1 + m2 * n2
    x1, wx = n1 / n, gx / rho
    wy = y[3] / rho if shear else np.zeros_like(wx)
    # faces
    n1f, n2f, Tf = _face(n1), _face(n2), _face(T)
    nf = n1f + n2f
    Xf, sT, pf = (m1 * n1f + m2 * n2f) / nf, np.sqrt(Tf), nf * Tf
    _, D, Dp, Dq, eta_s, Dd, L, lam = evaluate_table(bp.table, n1f / nf)
    eta = eta_s * Xf * sT
    gx1, gT = _dface(x1, dx), _dface(T, dx)
    glnp, glnT = _dface(n * T, dx) / pf, gT / Tf
    J1 = -(m2 / Xf) * sT * (D * gx1 + Dp * glnp + Dq * glnT)  # Eq. (4.3)
    wxf = _face(wx)
    dwx, dwy = _dface(wx, dx), _dface(wy, dx)
    Pxx = theta_H * pf - cvisc * eta * dwx  # Eq. (4.4)
    Q = -(Dd * Tf * sT * gx1 + L * Tf * sT * glnp + lam * sT * gT)  # Eq. (4.5)
    phi = eta * (cvisc * dwx**2 + dwy**2)
    out = np.empty_like(y)
    out[0] = -_div(n1f * wxf + J1, dx)  # Eq. (2.9)
    out[1] = -_div(n2f * wxf - (m1 / m2) * J1, dx)
    out[2] = -_div(_face(gx) * wxf + Pxx, dx) + 0.5 * zH * gx  # Eq. (2.10)
    if shear:
        out[3] = -_div(_face(gx) * _face(wy) - eta * dwy, dx) + 0.5 * zH * y[3]
    zeta = evaluate_table(bp.table, x1)[0]
    heat = _div(Q, dx) + n * T * _dcell(wx, dx) - 0.5 * (phi + np.roll(phi, 1)) / theta_H
    out[-1] = (-wx * _dcell(T, dx) + (T / n) * (1.0 - m1 / m2) * _div(J1, dx) - 2.0 / (d * n) * heat
               + zH * T - n * np.sqrt(T) * zeta * T)  # Eq. (2.11)
    return out


def discrete_wavenumbers(k, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """(k_1, k_2) = (sin(k dx)/dx, 2 sin(k dx/2)/dx): what the central stencils see of exp(i k s)."""
    return grid_wavenumbers(k, dx, "finite_volume")


def discrete_matrices(mats: DispersionMatrices, k: float, dx: float) -> np.ndarray:
    """M_h(k) = M0 + i k_1 M1 + k_2^2 M2, the semi-discrete counterpart of Eq. (8.28)."""
    return grid_matrices(mats, k, dx, "finite_volume")
