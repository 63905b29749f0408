"""The first Sonine solution of the Chapman-Enskog integral equations (4.13)-(4.16), one kernel.

Plain arithmetic on arrays or scalars (see :mod:`granhydro.kinetic.collision` for why);
:func:`transport_kernel` is called vectorised by :mod:`granhydro.kinetic.transport` and
compiled per point by :mod:`granhydro.kinetic.fast`.  Reduced units: n = v0 = sigma_12 = 1,
m_1 + m_2 = 1, so T = p = m_1 m_2/2 and the raw coefficients map to the reduced ones of
Eqs. (8.18), (8.26), (8.27) by simple factors.

Trial functions (standard triangular truncation; Garzo & Dufty 2002, Garzo & Montanero 2007):
mass flux f_iM V projected on m_i V; momentum f_iM R_i on R_i; heat flux f_iM (a_i V + b_i S_i)
on S_i, a_i from the mass flux.  c_zeta = zeta (free cooling) or 0 (driven); the Gaussian
thermostat (4.16.3) shifts the V, R and S projections by zeta/2, zeta_i and 3 zeta_i/2 with
an extra zeta_i a_i source; the stochastic one (4.16.4) only adds zeta_i a_i.
(T d_T + p d_p) acts on a coefficient ~ T^a p^b as a + b, which with the explicit shifts of
(4.13)-(4.15) gives the factors e_X = 3/2, 5/2, 1 on b^A, b^B, b^C in free cooling.

``approx`` = 2 (modified Sonine, :mod:`granhydro.kinetic.modified_sonine`) replaces nu_D, tau_ij,
Gamma_ij and Omega_ij by their f^(0)-weighted, cumulant-linear forms; nothing else changes,
since every other term is an exact relation between the projected moments.
"""

from __future__ import annotations

import numpy as np

from . import collision
from . import modified_sonine

_JIT = globals().get("_JIT")
if _JIT is not None:
    collision = _JIT["collision"]  # noqa: F811 (the compiled copy)
    modified_sonine = _JIT["modified_sonine"]  # noqa: F811
    kernel = _JIT["njit"]
else:
    def kernel(f):
        return f

FREE, GAUSSIAN, STOCHASTIC = 0, 1, 2
MAXWELLIAN, SONINE, MODIFIED_SONINE = 0, 1, 2  # the ``approx`` codes


@kernel
def _solve2(a11, a12, a21, a22, b1, b2):
    det = a11 * a22 - a12 * a21
    return (b1 * a22 - a12 * b2) / det, (a11 * b2 - a21 * b1) / det


@kernel
def _eig2_min_real(a11, a12, a21, a22):
    """Smallest real part of the eigenvalues of a 2x2 matrix."""
    tr = 0.5 * (a11 + a22)
    root = np.sqrt((tr * tr - (a11 * a22 - a12 * a21)) + 0j)
    return tr - root.real


@kernel
def transport_kernel(dim, driving, approx, x1, mu12, sigma_1, sigma_2, alpha_11, alpha_22, alpha_12,
                     g, g1, g2, zeta, z1, z2, c1, c2, dg, dzeta, dc1, dc2):
    """All seven first-Sonine coefficients at one homogeneous state.

    ``approx``: 0 maxwellian, 1 sonine (c_i only through the state and the sources; the caller
    passes c_i = 0 for maxwellian), 2 modified_sonine (also the collision frequencies).
    Inputs: temperature ratio g and gamma_i, zeta*, zeta_i*, cumulants c_i, and the branch
    derivatives dg = d gamma/dx1, dzeta = (d zeta*/dx1)_{p,T}, dc_i.  Returns
    (D*, D_p*, D'*, eta*, D''*, L*, lambda*, nu_D*, heat margin, viscosity margin, mass margin).
    """
    d = dim
    x2 = 1.0 - x1
    m1, m2 = mu12, 1.0 - mu12
    rho = x1 * m1 + x2 * m2
    T = 0.5 * m1 * m2
    p = T
    T1, T2 = g1 * T, g2 * T
    free = driving == FREE
    gauss = driving == GAUSSIAN
    cz = zeta if free else 0.0 * zeta  # c_zeta^(0)
    dcz = dzeta if free else 0.0 * zeta
    tV = 0.5 * zeta if gauss else 0.0 * zeta
    P = collision.pairs(d, x1, mu12, sigma_1, sigma_2, alpha_11, alpha_22, alpha_12, g1, g2)

    # ---- mass flux: j_1 = XA grad x1 + XB grad p + XC grad T, projected on m_1 V ----
    msa = approx == MODIFIED_SONINE
    nu = modified_sonine.nu_D(P, c1, c2) if msa else collision.nu_D(P)
    den = x1 * g + x2
    dx1g1 = (g + x1 * x2 * dg) / (den * den)  # d(x_1 gamma_1)/dx_1
    XB, XC = _solve2(nu - 1.5 * cz - tV, -(T / p) * cz, (p / (2.0 * T)) * cz, nu - tV,
                     -(x1 / p) * (T1 - m1 * p / rho), 0.0 * nu)
    XA = (-p * dx1g1 + dcz * (p * XB + T * XC)) / (nu - 0.5 * cz - tV)
    D = -rho * XA / (m1 * m2)  # D* = nu0 D/(n v0^2), Eq. (8.26)
    D_p = -rho * p * XB / (m1 * m2)
    D_prime = -rho * T * XC / (m1 * m2)

    # ---- shear viscosity: sum_j [tau_ij - delta_ij (c_zeta/2 + t_i)] eta_j = x_i gamma_i m1 m2/(2 rho) ----
    t11, t12, t21, t22 = modified_sonine.tau_matrix(P, c1, c2) if msa else collision.tau_matrix(P)
    te1 = z1 if gauss else 0.0 * z1
    te2 = z2 if gauss else 0.0 * z2
    e1, e2 = _solve2(t11 - 0.5 * cz - te1, t12, t21, t22 - 0.5 * cz - te2,
                     x1 * g1 * m1 * m2 / (2.0 * rho), x2 * g2 * m1 * m2 / (2.0 * rho))
    eta = e1 + e2

    # ---- heat flux, unknowns beta_i = x_i b_i, alpha_i = x_i a_i ----
    if msa:
        G11, G12, G21, G22, W11, W12, W21, W22 = modified_sonine.heat_matrices(P, c1, c2)
    else:
        G11, G12, G21, G22, W11, W12, W21, W22 = collision.heat_matrices(P)
    zero = 0.0 * z1
    ta1, ta2 = (zero, zero) if free else (z1, z2)
    tb1, tb2 = (1.5 * z1, 1.5 * z2) if gauss else (zero, zero)
    aA1, aA2 = XA / T1, -XA / T2
    aB1, aB2 = XB / T1, -XB / T2
    aC1, aC2 = XC / T1, -XC / T2
    dl2 = -(g - 1.0 + x1 * dg) / den  # d ln gamma_2/dx1
    dl1 = dg / g + dl2
    # sources x_i s_i^X (projections of Eqs. 4.17-4.19 on S_i; c_i terms vanish if Maxwellian)
    sA1 = -x1 * dl1 - 0.5 * c1 * (1.0 + 2.0 * x1 * dl1) - 0.5 * x1 * dc1
    sA2 = -x2 * dl2 - 0.5 * c2 * (-1.0 + 2.0 * x2 * dl2) - 0.5 * x2 * dc2
    sB1, sB2 = -x1 * c1 / (2.0 * p), -x2 * c2 / (2.0 * p)
    sC1, sC2 = -x1 * (1.0 + 0.5 * c1) / T, -x2 * (1.0 + 0.5 * c2) / T
    rB1 = sB1 - (W11 * aB1 + W12 * aB2) + (cz + ta1) * aB1
    rB2 = sB2 - (W21 * aB1 + W22 * aB2) + (cz + ta2) * aB2
    rC1 = sC1 - (W11 * aC1 + W12 * aC2) + (cz + ta1) * aC1
    rC2 = sC2 - (W21 * aC1 + W22 * aC2) + (cz + ta2) * aC2
    if free:
        # (G - 5z/2) bB - z bC = rB ;  (z/2) bB + (G - z) bC = rC  (T/p = 1).  With A = G - 5z/2 and
        # E = G - z (they commute), H = A E + z^2/2 = (G - 2z)(G - 3z/2) and
        #   H bB = E rB + z rC,   H bC = A rC - (z/2) rB
        # (only H must be invertible: the true first-Sonine singularity, scheme notes Sec. 6).
        z = zeta
        A11, A12, A21, A22 = G11 - 2.5 * z, G12, G21, G22 - 2.5 * z
        E11, E22 = G11 - z, G22 - z
        H11 = A11 * E11 + A12 * G21 + 0.5 * z * z
        H12 = A11 * G12 + A12 * E22
        H21 = A21 * E11 + A22 * G21
        H22 = A21 * G12 + A22 * E22 + 0.5 * z * z
        bB1, bB2 = _solve2(H11, H12, H21, H22, E11 * rB1 + G12 * rB2 + z * rC1, G21 * rB1 + E22 * rB2 + z * rC2)
        bC1, bC2 = _solve2(H11, H12, H21, H22, A11 * rC1 + A12 * rC2 - 0.5 * z * rB1,
                           A21 * rC1 + A22 * rC2 - 0.5 * z * rB2)
    else:
        bB1, bB2 = _solve2(G11 - tb1, G12, G21, G22 - tb2, rB1, rB2)
        bC1, bC2 = _solve2(G11 - tb1, G12, G21, G22 - tb2, rC1, rC2)
    rA1 = sA1 - (W11 * aA1 + W12 * aA2) + (cz + ta1) * aA1 + dcz * (p * bB1 + T * bC1)
    rA2 = sA2 - (W21 * aA1 + W22 * aA2) + (cz + ta2) * aA2 + dcz * (p * bB2 + T * bC2)
    bA1, bA2 = _solve2(G11 - 1.5 * cz - tb1, G12, G21, G22 - 1.5 * cz - tb2, rA1, rA2)
    # Q^X = sum_i (d+2) n_i T_i^2 (a_i + b_i)/(2 m_i);  -T^2 D'' = Q^A, -L = Q^B, -lambda = Q^C
    f1 = (d + 2) * T1 * T1 / (2.0 * m1)
    f2 = (d + 2) * T2 * T2 / (2.0 * m2)
    D_dprime = -(f1 * (aA1 + bA1) + f2 * (aA2 + bA2)) / T  # D''* = T D''
    L = -(f1 * (aB1 + bB1) + f2 * (aB2 + bB2))
    lam = -(f1 * (aC1 + bC1) + f2 * (aC2 + bC2))

    # ---- first-Sonine denominators (scheme notes Sec. 6) ----
    gc1 = 2.0 * zeta if free else tb1
    gc2 = 2.0 * zeta if free else tb2
    margin = _eig2_min_real(G11 - gc1, G12, G21, G22 - gc2) / np.abs(_eig2_min_real(G11, G12, G21, G22))
    vmin = _eig2_min_real(t11 - 0.5 * cz - te1, t12, t21, t22 - 0.5 * cz - te2)
    mass = nu - zeta if free else nu - 0.5 * cz - tV
    return D, D_p, D_prime, eta, D_dprime, L, lam, nu, margin, vmin, mass
