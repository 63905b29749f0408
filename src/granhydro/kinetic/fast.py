"""Compiled per-point evaluation of the kinetic core (optional; needs numba).

The formulas are not re-implemented here: :mod:`granhydro.kinetic.collision`,
:mod:`granhydro.kinetic.first_sonine` and the generated integrals are plain arithmetic, and this
module compiles *copies* of those same source files with ``numba.njit`` (a hook in each file
swaps its decorator and its imports).  What is compiled-only is the per-point driver: the
scalar Illinois root solve for ln(T1/T2), the complex-step branch derivatives, and the loop
over points (``prange``, both cores).  The numpy path stays the reference; tests assert that
the two agree to round-off.

Use ``transport_coefficients(mixture, ..., backend="numba")``.  The first call compiles (about
10-20 s; cached on disk by numba afterwards).
"""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import numpy as np

__all__ = ["available", "evaluate"]

_COMPILED = None
N_OUT = 23


def available() -> bool:
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def _load_copy(name: str, inject: dict):
    path = pathlib.Path(__file__).with_name(f"{name}.py")
    spec = importlib.util.spec_from_file_location(f"granhydro.kinetic._jit_{name}", path,
                                                  submodule_search_locations=None)
    mod = importlib.util.module_from_spec(spec)
    mod.__package__ = "granhydro.kinetic"
    mod.__dict__.update(inject)
    sys.modules[spec.name] = mod  # so that numba's on-disk cache can find the module again
    spec.loader.exec_module(mod)
    return mod


def _compile():
    import numba
    from numba import prange

    njit = numba.njit(cache=True, nogil=True)
    integrals = _load_copy("_collision_integrals", {"_JIT": {"njit": njit}})
    msa_integrals = _load_copy("_msa_integrals", {"_JIT": {"njit": njit}})
    col = _load_copy("collision", {"_JIT": {"integrals": integrals, "njit": njit}})
    msa = _load_copy("modified_sonine", {"_JIT": {"integrals": integrals, "msa_integrals": msa_integrals,
                                                  "njit": njit}})
    fs = _load_copy("first_sonine", {"_JIT": {"collision": col, "modified_sonine": msa, "njit": njit}})
    state_functions = col.state_functions
    transport_kernel = fs.transport_kernel
    H = 1e-30

    @njit
    def cond(dim, drv, son, x, t, mu, s1, s2, a11, a22, a12):
        return state_functions(dim, drv, son, x, t, mu, s1, s2, a11, a22, a12)[0]

    @njit
    def root(dim, drv, son, x, mu, s1, s2, a11, a22, a12, center, start):
        lo, hi = center - start, center + start
        flo = cond(dim, drv, son, x, lo, mu, s1, s2, a11, a22, a12)
        fhi = cond(dim, drv, son, x, hi, mu, s1, s2, a11, a22, a12)
        width = start
        while flo * fhi > 0.0 and width < 64.0:
            width *= 2.0
            lo, hi = center - width, center + width
            flo = cond(dim, drv, son, x, lo, mu, s1, s2, a11, a22, a12)
            fhi = cond(dim, drv, son, x, hi, mu, s1, s2, a11, a22, a12)
        if flo * fhi > 0.0 or not (np.isfinite(flo) and np.isfinite(fhi)):
            return np.nan
        if flo == 0.0:
            return lo
        if fhi == 0.0:
            return hi
        if flo > fhi:
            lo, hi, flo, fhi = hi, lo, fhi, flo
        t = 0.5 * (lo + hi)
        side = 0
        for _ in range(100):
            a, b = (lo, hi) if lo < hi else (hi, lo)
            tn = (lo * fhi - hi * flo) / (fhi - flo)
            if not (np.isfinite(tn) and a < tn < b):
                tn = 0.5 * (lo + hi)
            f = cond(dim, drv, son, x, tn, mu, s1, s2, a11, a22, a12)
            step = abs(tn - t)
            t = tn
            if f < 0.0:
                if side == -1:
                    fhi *= 0.5
                lo, flo, side = tn, f, -1
            else:
                if side == 1:
                    flo *= 0.5
                hi, fhi, side = tn, f, 1
            if f == 0.0 or step < 1e-14 * (1.0 + abs(tn)) or abs(hi - lo) < 1e-14 * (1.0 + abs(tn)):
                break
        return t

    @numba.njit(cache=True, parallel=True)
    def evaluate_all(dim, drv, approx, x1, mu, s1, s2, a11, a22, a12, out):
        son = approx > 0  # sonine and modified_sonine share the cumulant homogeneous state
        for k in prange(x1.shape[0]):
            x = x1[k]
            t = root(dim, drv, False, x, mu[k], s1[k], s2[k], a11[k], a22[k], a12[k], 0.0, 1.0)
            if son and np.isfinite(t):
                t = root(dim, drv, True, x, mu[k], s1[k], s2[k], a11[k], a22[k], a12[k], t, 0.125)
            if not np.isfinite(t):
                out[k, :] = np.nan
                continue
            F, z, g1, g2, z1, z2, c1, c2 = state_functions(dim, drv, son, x, t, mu[k], s1[k], s2[k], a11[k],
                                                           a22[k], a12[k])
            sx = state_functions(dim, drv, son, x + 1j * H, t + 0j, mu[k], s1[k], s2[k], a11[k], a22[k], a12[k])
            st = state_functions(dim, drv, son, x + 0j, t + 1j * H, mu[k], s1[k], s2[k], a11[k], a22[k], a12[k])
            dtdx = -sx[0].imag / st[0].imag
            g = np.exp(t)
            dg = g * dtdx
            dz = (sx[1].imag + dtdx * st[1].imag) / H
            dc1 = (sx[6].imag + dtdx * st[6].imag) / H
            dc2 = (sx[7].imag + dtdx * st[7].imag) / H
            res = transport_kernel(dim, drv, approx, x, mu[k], s1[k], s2[k], a11[k], a22[k], a12[k], g, g1, g2, z, z1,
                                   z2, c1, c2, dg, dz, dc1, dc2)
            state = (g, g1, g2, z, z1, z2, c1, c2, dg, dz, dc1, dc2)
            for j in range(12):
                out[k, j] = state[j]
            for j in range(11):
                out[k, 12 + j] = res[j]

    return evaluate_all


def evaluate(mixture, driving_code: int, approximation_code: int) -> np.ndarray:
    """Per-point state and coefficients, shape mixture.shape + (23,).

    ``approximation_code``: 0 maxwellian, 1 sonine, 2 modified_sonine
    (:data:`granhydro.kinetic.mixture.APPROXIMATION_CODES`):

    [gamma, gamma_1, gamma_2, zeta*, zeta_1*, zeta_2*, c_1, c_2, dgamma/dx1, dzeta*/dx1, dc_1/dx1,
     dc_2/dx1, D*, D_p*, D'*, eta*, D''*, L*, lambda*, nu_D*, heat margin, viscosity margin,
     mass margin]; rows where no temperature ratio exists are NaN.
    """
    global _COMPILED
    if _COMPILED is None:
        _COMPILED = _compile()
    m = mixture
    arrays = [np.ascontiguousarray(np.ravel(np.broadcast_to(a, m.shape)), dtype=float)
              for a in (m.x_1, m.mu_12, m.sigma_1, m.sigma_2, m.alpha_11, m.alpha_22, m.alpha_12)]
    out = np.empty((arrays[0].size, N_OUT))
    _COMPILED(m.dim, driving_code, int(approximation_code), *arrays, out)
    return out.reshape(m.shape + (N_OUT,))
