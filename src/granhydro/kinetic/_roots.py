"""Vectorised bracketing root finder (Illinois variant of regula falsi), no per-point loops."""

from __future__ import annotations

import numpy as np

__all__ = ["RootError", "bracketed_root"]


class RootError(ArithmeticError):
    """No sign change found for the temperature-ratio condition."""


def bracketed_root(func, n: int, center=0.0, start=1.0, max_abs=64.0, xtol=1e-14, maxiter=100):
    """Roots of ``n`` increasing-through-zero scalar functions, evaluated together.

    ``func(t, idx)`` returns f_k(t) for the points k in the index array ``idx`` (t has the
    shape of idx): only unconverged points are re-evaluated.  The bracket
    center +- start is doubled where needed (half-width up to max_abs), so the sign change
    nearest to ``center`` is found first, then Illinois steps run until the step or the
    bracket width is below xtol (1 + |t|).  Returns (t, ok); points without a sign change are NaN.
    """
    all_idx = np.arange(n)
    center = np.broadcast_to(np.asarray(center, dtype=float), (n,)).copy()
    lo = center - start
    hi = center + start
    flo = func(lo, all_idx)
    fhi = func(hi, all_idx)
    width = start
    need = np.nonzero((np.sign(flo) == np.sign(fhi)) & (flo != 0) & (fhi != 0))[0]
    while need.size and width < max_abs:
        width *= 2.0
        lo[need], hi[need] = center[need] - width, center[need] + width
        flo[need] = func(lo[need], need)
        fhi[need] = func(hi[need], need)
        sub = (np.sign(flo[need]) == np.sign(fhi[need])) & (flo[need] != 0) & (fhi[need] != 0)
        need = need[sub]
    ok = np.ones(n, dtype=bool)
    ok[need] = False
    swap = flo > fhi  # orient so that f(lo) < 0 < f(hi)
    lo, hi = np.where(swap, hi, lo), np.where(swap, lo, hi)
    flo, fhi = np.where(swap, fhi, flo), np.where(swap, flo, fhi)
    t = np.where(flo == 0, lo, np.where(fhi == 0, hi, 0.5 * (lo + hi)))
    side = np.zeros(n, dtype=np.int8)
    active = np.nonzero(ok & (flo != 0) & (fhi != 0))[0]
    for _ in range(maxiter):
        if not active.size:
            break
        a, b, fa, fb = lo[active], hi[active], flo[active], fhi[active]
        tn = (a * fb - b * fa) / (fb - fa)
        tn = np.where(np.isfinite(tn) & (tn > a) & (tn < b), tn, 0.5 * (a + b))
        f = func(tn, active)
        neg = f < 0
        sd = side[active]
        # Illinois: halve the retained end's value when the same end is replaced twice running
        fa_new = np.where(neg, f, np.where(sd == 1, 0.5 * fa, fa))
        fb_new = np.where(neg, np.where(sd == -1, 0.5 * fb, fb), f)
        lo[active] = np.where(neg, tn, a)
        hi[active] = np.where(neg, b, tn)
        flo[active], fhi[active] = fa_new, fb_new
        side[active] = np.where(neg, -1, 1)
        step = np.abs(tn - t[active])
        t[active] = tn
        conv = (step < xtol * (1.0 + np.abs(tn))) | (hi[active] - lo[active] < xtol * (1.0 + np.abs(tn))) | (f == 0)
        active = active[~conv]
    t = np.where(ok, t, np.nan)
    return t, ok
