"""Composition tables of the reduced HCS coefficients, for interpolation inside the compiled RHS.

For a dilute mixture every reduced quantity of Eqs. (8.18), (8.23), (8.26), (8.27) depends on the
local state only through the mole fraction x_1 = n_1/n (the mixture parameters mass_ratio,
size_ratio, alpha_ij and d are fixed): the n and T dependence is carried entirely by the
prefactors n v0^2/nu0 etc.  So the kinetic core is evaluated once on a uniform grid of
``n_points`` values x_1 in [0, 1] (vectorised: milliseconds) and each coefficient is replaced by
its not-a-knot cubic spline.  Error ~ (5/384) h^4 max|f''''| with h = 1/(n_points - 1): below
1e-12 relative for the default 2049 points (tests/hydro/test_tables.py checks < 1e-9 at random
off-grid x_1), far below the O((k dx)^2) discretisation error of the flux scheme.

Rows of :attr:`CoefficientTable.coefficients` (all [-], in the order of ``COEFFICIENTS``):
zeta* (Eq. 2.7.2), D*, D_p*, D'* (Eq. 8.26), eta* (Eq. 8.18), D''*, L*, lambda* (Eq. 8.27).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ..kinetic import Mixture, ParameterError, TransportWarning, transport_coefficients

__all__ = ["COEFFICIENTS", "CoefficientTable", "coefficient_table", "evaluate_table", "hcs_reference"]

COEFFICIENTS = ("zeta", "D", "D_p", "D_prime", "eta", "D_dprime", "L", "lambda")


@dataclass(frozen=True)
class CoefficientTable:
    """Piecewise-cubic coefficients on a uniform x_1 grid.

    ``coefficients[c, p, j]`` is the p-th power coefficient (p = 0 highest, cubic) of coefficient
    c on interval j = [x_j, x_{j+1}], x_j = j h: f(x) = sum_p c[c, p, j] (x - x_j)^(3 - p).
    Shape (8, 4, n_points - 1), C-contiguous float64: passed to the compiled kernel as data.
    """

    h: float
    coefficients: np.ndarray
    x_1_grid: np.ndarray
    values: np.ndarray
    clamp: tuple = (0.0, 1.0)
    valid_range: tuple | None = None


def hcs_reference(case: dict):
    """(mixture, HCS transport coefficients, approximation, warning messages) of a validated case."""
    from ..cases import mixture_from_section

    mix = mixture_from_section(case["mixture"])
    approximation = case["scene"].get("approximation", "maxwellian")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TransportWarning)
        tc = transport_coefficients(mix, "free", approximation)
    return mix, tc, approximation, [str(w.message) for w in caught]


def coefficient_table(mix: Mixture, n_points: int = 2049, approximation: str = "maxwellian",
                      driving: str = "free", clamp: tuple = (0.0, 1.0),
                      valid_range: tuple | None = None) -> CoefficientTable:
    """Tabulate zeta*(x_1) and the seven reduced NS coefficients of the ``driving`` reference state
    (free cooling, the HCS, by default; the column also uses the stochastic thermostat's).

    Only the mixture's species parameters are used (its x_1 is ignored).  ``clamp`` = (a, b): the
    table holds the coefficients at clip(x_1, a, b) (D_p* and D'* times x_1 x_2/(x_c (1 - x_c)), keeping
    the x_1 x_2 factor that makes the pressure and thermal diffusion of a vanishing species vanish,
    so densities stay positive), so a scene whose composition could wander past
    a first Sonine breakdown (where coefficients vanish or diverge) keeps finite, positive ones
    (the column passes :func:`granhydro.column.clamp_range` of
    :func:`granhydro.kinetic.valid_composition_range` and reports whether a profile left it).
    Without a clamp, points where the approximation breaks down are kept as they are; non-finite
    values raise :class:`ParameterError`.  ``valid_range`` is only recorded (for reports).
    """
    if np.ndim(mix.x_1) != 0:
        raise ParameterError("coefficient_table needs a single mixture (scalar parameters)")
    if n_points < 9:
        raise ParameterError(f"n_points must be >= 9, got {n_points}")
    x = np.linspace(0.0, 1.0, n_points)
    xc = np.clip(x, *clamp)
    tc = transport_coefficients(mix.with_x_1(xc), driving, approximation, on_invalid="ignore")  # never warns
    vals = np.array([tc.state.zeta_star, tc.D_star, tc.D_p_star, tc.D_prime_star, tc.eta_star,
                     tc.D_dprime_star, tc.L_star, tc.lambda_star], dtype=float)
    if np.any(xc != x):  # D_p*, D'* vanish like x_1 x_2 (Eq. 8.26): keep that factor past the clamp
        scale = np.divide(x * (1.0 - x), xc * (1.0 - xc), out=np.ones_like(x), where=xc != x)
        vals[2:4] *= scale
    if not np.all(np.isfinite(vals)):
        bad = COEFFICIENTS[int(np.argwhere(~np.isfinite(vals))[0, 0])]
        raise ParameterError(f"coefficient {bad} is not finite somewhere on x_1 in [0, 1] for this mixture")
    coefs = np.ascontiguousarray(CubicSpline(x, vals, axis=1, bc_type="not-a-knot").c.transpose(2, 0, 1))
    return CoefficientTable(h=float(x[1] - x[0]), coefficients=coefs, x_1_grid=x, values=vals,
                            clamp=(float(clamp[0]), float(clamp[1])), valid_range=valid_range)


def evaluate_table(table: CoefficientTable, x_1) -> np.ndarray:
    """Spline values, shape (8,) + x_1.shape; x_1 is clamped to [0, 1] (numpy twin of the kernel)."""
    c = table.coefficients
    x = np.clip(np.asarray(x_1, dtype=float), 0.0, 1.0)
    j = np.minimum((x / table.h).astype(np.int64), c.shape[2] - 1)
    t = x - j * table.h
    return ((c[:, 0, j] * t + c[:, 1, j]) * t + c[:, 2, j]) * t + c[:, 3, j]
