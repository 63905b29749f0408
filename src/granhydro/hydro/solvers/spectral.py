r"""Solver "granhydro-spectral": the py-pde face of the pseudo-spectral boxes' stepping core.

The schemes (ETDRK4, SBDF2 with the HCS linear operator), the adaptive dt and the positivity limiter
are described in :mod:`..spectral.stepping`, which holds the core (:class:`..spectral.stepping.SpectralCore`)
and the PDE (:class:`..spectral.stepping.SpectralBox`); this solver calls the core once per output
interval and applies the conservative positivity limiter (:func:`positivity_limit`) after it.
"""

from __future__ import annotations

import math

import numpy as np

from .base import RegisteredSolver

__all__ = ["SpectralSolver", "positivity_limit", "SIGMA_MARGIN"]

SIGMA_MARGIN = 2.0  # stabilising diffusion: margin over the measured excess diffusivity (SBDF2)


def positivity_limit(y5: np.ndarray, floor: float) -> int:
    """Lift n_1, n_2 and T~ to ``floor`` times their box means where they fell below, in place;
    the species rows conservatively (the added amount is taken from the cells above the floor in
    proportion to their excess, so int n_i is unchanged to round-off).  Returns the cells touched."""
    touched = 0
    for r in (0, 1, 4):
        a = y5[r]
        mean = float(a.mean())
        if mean <= 0.0:  # an absent species (pure gas): nothing to keep positive
            continue
        lo = floor * mean
        low = a < lo
        if not low.any():
            continue
        touched += int(low.sum())
        if r == 4:
            a[low] = lo
            continue
        deficit = float(np.sum(lo - a[low]))
        excess = np.where(low, 0.0, a - lo)
        a[low] = lo
        a -= deficit * excess / float(excess.sum())
    return touched



class SpectralSolver(RegisteredSolver):
    """py-pde solver "granhydro-spectral" for :class:`SpectralBox` (module docstring).

    Args: ``cfl`` > 0: adaptive dt (see module docstring), capped by ``dt_max``; 0: dt fixed.
    ``stabilise`` (SBDF2): add the stabilising diffusion sigma."""

    name = "granhydro-spectral"
    step_limit = "implicit"  # the linear part is propagated exactly (ETDRK4) or implicitly (SBDF2)
    adapts_step = True

    def __init__(self, pde, *, backend="auto", cfl: float = 0.0, dt_max: float = math.inf, stabilise: bool = True,
                 positivity_floor: float = 1e-3):
        super().__init__(pde, backend=backend)
        self.cfl, self.dt_max, self.stabilise = float(cfl), float(dt_max), bool(stabilise)
        self.floor = float(positivity_floor)

    def make_stepper(self, state, dt=None):
        if dt is None:
            raise ValueError("solver granhydro-spectral needs a time step dt")
        self._select_backend(state)
        eq = self.pde
        core = eq.core
        self.info.update(dt=float(dt), steps=0, dt_adaptive=self.cfl > 0, stochastic=False, scheme=core.scheme,
                         dealias=core.dealias, rate_evaluations=0,
                         **({"spectral_filter": core.spectral_filter} if hasattr(core, "spectral_filter") else {}))
        h = min(eq.spacing) if not eq.one_d else eq.spacing[0]
        current = {"dt": float(dt)}
        hcs_bound = None
        if core.scheme == "sbdf2" and self.stabilise:
            from ..finite_volume.equations_2d import reference_diffusivities

            def bounds(y5):
                return reference_diffusivities(y5, eq.box).per_field()
            y_h = np.zeros((5, 1, 1))
            y_h[0], y_h[1], y_h[4] = eq.box.x_1H, 1.0 - eq.box.x_1H, 1.0
            hcs_bound = bounds(y_h)

        def stepper(st, t_start: float, t_end: float) -> float:
            y5 = eq.to5(st.data)
            span = t_end - t_start
            dt_want = current["dt"]
            if self.cfl > 0:
                dt_want = min(self.dt_max, self.cfl * h / max(eq.max_signal_speed(y5), 1e-300))
            steps = max(1, math.ceil(span / dt_want - 1e-9))
            dt_now = span / steps
            if hcs_bound is not None:  # raise sigma when the state needs more, lower it when far too much
                sig = np.maximum(bounds(y5) - hcs_bound, 0.0)
                sig[sig < 0.05 * hcs_bound] = 0.0
                if np.any(sig > core.sigma) or (core.sigma.any() and np.all(SIGMA_MARGIN * sig <= 0.25 * core.sigma)):
                    core.set_sigma(SIGMA_MARGIN * sig)
            if core._hist is not None and not (0.5 <= dt_now / core._hist[2] <= 2.0):
                core.reset()
            try:
                U = core.advance(core.hat(y5), dt_now, steps)
            except ArithmeticError as exc:  # e.g. ZeroDivisionError in the compiled pointwise fluxes
                from ..runs import BlowUp

                n5 = y5[0] + y5[1] if y5.shape[0] == 5 else y5[0]
                raise BlowUp(f"blow-up in the spectral step from tau = {t_start:.6g} (dt = {dt_now:.3g}): {exc} in the "
                             f"pointwise fluxes (n~ or T~ underflowed; at tau = {t_start:.6g} peak n~ = "
                             f"{float(np.max(n5)):.3g}, min T~ = {float(np.min(y5[4])):.3g}): the collapse is no "
                             f"longer resolved at this grid") from exc
            y_new = core.phys(U)
            if self.floor > 0 and np.all(np.isfinite(y_new)):
                touched = positivity_limit(y_new, self.floor)
                if touched:
                    self.info["limited_cells"] = self.info.get("limited_cells", 0) + touched
                    self.info.setdefault("limiter_first_tau", t_end)
            st.data[...] = eq.from5(y_new)
            current["dt"] = dt_now
            self.info["steps"] += steps
            self.info["dt"] = dt_now
            self.info["rate_evaluations"] = core.n_rate
            self.info["sigma"] = core.sigma.tolist()
            return t_start + span

        return stepper
