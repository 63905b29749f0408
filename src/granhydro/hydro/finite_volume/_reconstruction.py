r"""High-order face reconstructions for the finite-volume boxes (compiled, inlined into the kernels).

WENO5-Z (Borges, Carmona, Costa & Don, J. Comput. Phys. 227 (2008) 3191-3211, Eqs. 2.2-2.4 and 2.14;
the candidate stencils and smoothness indicators of Jiang & Shu, J. Comput. Phys. 126 (1996) 202-228,
Eqs. 2.10, 3.1-3.2).  From the five cell averages v_{i-2} .. v_{i+2}, the value at the face x_{i+1/2}
seen from cell i (its "plus" face) is  sum_k omega_k q_k  with the third-order candidates

    q_0 = ( 2 v_{i-2} - 7 v_{i-1} + 11 v_i    ) / 6
    q_1 = (  -v_{i-1} + 5 v_i     +  2 v_{i+1}) / 6
    q_2 = ( 2 v_i     + 5 v_{i+1} -    v_{i+2}) / 6,

the smoothness indicators

    beta_0 = 13/12 (v_{i-2} - 2 v_{i-1} + v_i)^2     + 1/4 (v_{i-2} - 4 v_{i-1} + 3 v_i)^2
    beta_1 = 13/12 (v_{i-1} - 2 v_i     + v_{i+1})^2 + 1/4 (v_{i-1} - v_{i+1})^2
    beta_2 = 13/12 (v_i     - 2 v_{i+1} + v_{i+2})^2 + 1/4 (3 v_i - 4 v_{i+1} + v_{i+2})^2,

and the Z weights  alpha_k = d_k [1 + (tau_5/(beta_k + eps))^p],  tau_5 = |beta_0 - beta_2|,
omega_k = alpha_k / sum alpha,  d = (1/10, 6/10, 3/10).  p = 2 (Don & Borges, J. Comput. Phys. 250
(2013) 347-372: fifth order also at first-order critical points, i.e. at smooth maxima, where
p = 1 drops to fourth).  eps: 1e-40 in the papers (scale-free data); here eps = EPS_REL x (the
stencil's mean square) + 1e-300, so that the weights do not depend on the units of the variable
(velocities of 1e-4 and densities of 10 are treated alike) and round-off in a uniform state gives
the linear weights.  EPS_REL = 0.1 (1e-12 until issue 14's measurements): the weights stay near the
linear (fifth-order, least dissipative) ones wherever the relative variation over the stencil is below
~0.3, and turn to the smooth side only at stronger gradients.  Measured on cases/hcs_2d_collapse.toml
from its tau = 40 state at 128^2 with the central-upwind flux (benchmarks/cluster_sensitivity.json,
"discretization_experiments"): peak n 3.5 % low over tau 48-51 and 9.3 % over 48-52 against 4.0 % and
11.6 % with 1e-12, for 5 rejected (non-positive) IMEX steps instead of 3; the linear weights
themselves give 3.3 % and 8.8 % but 14 rejected steps, and a cluster edge is a near-discontinuity
that WENO must still see.  The Zhang-Shu limiter below keeps positivity whatever the weights.  The face x_{i-1/2} seen from cell i (its "minus" face) is the mirror image,
``weno5z(v_{i+2}, v_{i+1}, v_i, v_{i-1}, v_{i-2})``.

Positivity (Zhang & Shu, J. Comput. Phys. 229 (2010) 3091-3120, Sec. 3, and the survey Proc. R.
Soc. A 467 (2011) 2752-2776, Sec. 2-3).  With the two face values u^-, u^+ of a cell of average u,
a polynomial of degree 2 with these face values and this average exists; the 3-point Gauss-Lobatto
rule (weights 1/6, 2/3, 1/6, exact for degree 3) gives its centre value u* = (u - (u^- + u^+)/6)/(2/3).
A forward-Euler step of a monotone (e.g. Rusanov) flux on these face values keeps the average >= 0
under a CFL number 1/6 (1D; 2D with dimension-by-dimension faces, the sum over both directions)
provided u^-, u^+, u* >= 0.  The scaling limiter enforces it without touching smooth data:

    theta = min(1, (u - m_floor)/(u - min(u^-, u^+, u*))),   u^± <- u + theta (u^± - u),

(this leaves u* - u scaled by the same theta), with m_floor = FLOOR u here (the papers take 1e-13;
a fraction of the cell's own value keeps face states well inside the admissible set for the larger
IMEX steps, whose positivity is in any case guarded by step rejection, :mod:`granhydro.hydro.imex`).
theta < 1 only where a face or centre value would fall below FLOOR times the average -- i.e. at the
edge of a near-void -- so smooth maxima (clusters) keep the full WENO5-Z accuracy; that is the
difference to MUSCL-type limiters, which clip every extremum to first order.
"""

from __future__ import annotations

import numba as nb

__all__ = ["weno5z", "zhang_shu_theta", "EPS_REL", "FLOOR"]

EPS_REL = 0.1  # eps of the Z weights, relative to the stencil's mean square (module docstring; was 1e-12)
FLOOR = 0.05  # Zhang-Shu: face and centre values kept >= FLOOR x the cell average


@nb.njit(cache=True, inline="always")
def weno5z(vm2, vm1, v0, vp1, vp2):  # pragma: no cover - compiled
    """WENO5-Z (p = 2) value at the face between v0 and vp1 (module docstring)."""
    q0 = (2.0 * vm2 - 7.0 * vm1 + 11.0 * v0) / 6.0
    q1 = (-vm1 + 5.0 * v0 + 2.0 * vp1) / 6.0
    q2 = (2.0 * v0 + 5.0 * vp1 - vp2) / 6.0
    a = vm2 - 2.0 * vm1 + v0
    b = vm2 - 4.0 * vm1 + 3.0 * v0
    b0 = 13.0 / 12.0 * a * a + 0.25 * b * b
    a = vm1 - 2.0 * v0 + vp1
    b = vm1 - vp1
    b1 = 13.0 / 12.0 * a * a + 0.25 * b * b
    a = v0 - 2.0 * vp1 + vp2
    b = 3.0 * v0 - 4.0 * vp1 + vp2
    b2 = 13.0 / 12.0 * a * a + 0.25 * b * b
    eps = EPS_REL * 0.2 * (vm2 * vm2 + vm1 * vm1 + v0 * v0 + vp1 * vp1 + vp2 * vp2) + 1e-300
    t5 = abs(b0 - b2)
    r0 = t5 / (b0 + eps)
    r1 = t5 / (b1 + eps)
    r2 = t5 / (b2 + eps)
    a0 = 0.1 * (1.0 + r0 * r0)
    a1 = 0.6 * (1.0 + r1 * r1)
    a2 = 0.3 * (1.0 + r2 * r2)
    return (a0 * q0 + a1 * q1 + a2 * q2) / (a0 + a1 + a2)


@nb.njit(cache=True, inline="always")
def zhang_shu_theta(u, um, up):  # pragma: no cover - compiled
    """Scaling factor theta in [0, 1] of the Zhang-Shu limiter for a cell of average u > 0 with face
    values um, up (module docstring): the limited faces are u + theta (u^± - u)."""
    centre = (u - (um + up) / 6.0) * 1.5
    m = min(um, up, centre)
    floor = FLOOR * u
    if m >= floor:
        return 1.0
    if u <= 0.0:
        return 0.0
    return (u - floor) / (u - m)
