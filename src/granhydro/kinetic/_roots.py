"""Vectorised bracketing root finder (Illinois variant of regula falsi), no per-point loops."""

from __future__ import annotations

import numpy as np

__all__ = ["RootError", "bracketed_root"]


class RootError(ArithmeticError):
    """No sign change found for the temperature-ratio condition."""


def bracketed_root(func, shape, start=1.0, max_abs=60.0, xtol=1e-13, maxiter=200):
    """Root of an increasing-through-zero function ``func(t)`` (t arrays of ``shape``).

    Widens [-start, start] by doubling until the sign changes (up to |t| = max_abs), then
    iterates the Illinois method on every point at once.  Returns (t, ok) where ok marks the
    points with a sign change; points without one are left as NaN.
    """
    lo = np.full(shape, -start)
    hi = np.full(shape, start)
    flo = func(lo)
    fhi = func(hi)
    width = start
    while True:
        bad = np.sign(flo) == np.sign(fhi)
        bad &= ~((flo == 0) | (fhi == 0))
        if not bad.any() or width >= max_abs:
            break
        width *= 2.0
        lo = np.where(bad, -width, lo)
        hi = np.where(bad, width, hi)
        flo = np.where(bad, func(lo), flo)  # evaluated everywhere: vectorised, simple
        fhi = np.where(bad, func(hi), fhi)
    ok = ~bad
    # orient so that f(lo) < 0 < f(hi)
    swap = flo > fhi
    lo, hi = np.where(swap, hi, lo), np.where(swap, lo, hi)
    flo, fhi = np.where(swap, fhi, flo), np.where(swap, flo, fhi)
    side = np.zeros(shape, dtype=int)
    t = np.where(flo == 0, lo, np.where(fhi == 0, hi, 0.5 * (lo + hi)))
    done = (flo == 0) | (fhi == 0) | ~ok
    for _ in range(maxiter):
        denom = fhi - flo
        t_new = np.where(denom != 0, (lo * fhi - hi * flo) / np.where(denom != 0, denom, 1.0), 0.5 * (lo + hi))
        t_new = np.clip(t_new, np.minimum(lo, hi), np.maximum(lo, hi))
        t = np.where(done, t, t_new)
        f = func(t)
        neg = f < 0
        # replace lo where f<0, hi where f>0; Illinois halving of the retained end
        flo_new = np.where(neg, f, np.where(side == 1, 0.5 * flo, flo))
        fhi_new = np.where(~neg, f, np.where(side == -1, 0.5 * fhi, fhi))
        lo = np.where(done, lo, np.where(neg, t, lo))
        hi = np.where(done, hi, np.where(neg, hi, t))
        flo = np.where(done, flo, flo_new)
        fhi = np.where(done, fhi, fhi_new)
        side = np.where(neg, -1, 1)
        done |= (np.abs(hi - lo) < xtol * (1.0 + np.abs(t))) | (f == 0)
        if done.all():
            break
    t = np.where(ok, t, np.nan)
    return t, ok
