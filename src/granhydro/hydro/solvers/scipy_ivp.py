"""Solver "scipy": py-pde's scipy.integrate.solve_ivp route, with a stop and a stall guard."""

from __future__ import annotations

import numpy as np

from .. import _pde_compat as compat
from .base import RegisteredSolver

__all__ = ["GuardedScipySolver", "StalledSolver"]


class StalledSolver(compat.SolverFailure[0]):
    """scipy's step size collapsed: time stopped advancing between tracker times."""


def _python_rhs(eq):
    """rhs(y, t) -> eq.rhs_kernel(y, params, coefs) called from Python, for a PDE with a shared kernel.

    solve_ivp calls the right-hand side from Python anyway, so py-pde's compiled trampoline (which
    freezes params and coefs into a per-mixture compile, and compiles the kernel a second time for
    their read-only type) buys nothing here: measured on the column, half of its first compile."""
    kernel = getattr(type(eq), "rhs_kernel", None)
    if kernel is None:
        return None
    params, coefs = eq.params, eq.coefs

    def rhs(y, t):  # C order: solve_ivp may hand over a strided view, which would compile an 'A' signature
        return kernel(np.ascontiguousarray(y), params, coefs)

    return rhs


class GuardedScipySolver(RegisteredSolver, compat.ScipySolver):
    """py-pde's ``scipy`` solver (scipy.integrate.solve_ivp) with two guards in its RHS wrapper.

    solve_ivp runs from one tracker time to the next without returning, so py-pde's trackers
    (including :class:`granhydro.hydro.trackers.InterruptTracker`) cannot see a stop request or a
    collapsing step size until that interval is crossed -- a stiff blow-up could crawl for hours
    and ignore SIGTERM (measured: a free column with m1/m2 = 100 at t ~ 0).  Here every RHS call
    (a) raises KeyboardInterrupt once ``stop`` is set (the controller then ends the run as
    interrupted, state at the last tracker time), and (b) every ``window`` calls checks that t
    advanced by at least ``stall_fraction`` of the interval; if not it raises
    :class:`StalledSolver` naming t.  Same call convention and info as py-pde's ScipySolver.
    Registered for ``run.solver = "scipy"`` (py-pde name "granhydro-scipy").
    """

    name = "granhydro-scipy"
    names = ("scipy",)
    error_controlled = True
    polls_stop = True
    live_parameters = False  # scene policy: one flux for the whole run (py-pde's trampoline froze params)

    def __init__(self, pde, backend: str = "auto", *, stop=None, window: int = 5000, stall_fraction: float = 1e-6,
                 **kwargs):
        super().__init__(pde, backend=backend, **kwargs)
        self._stop, self._window, self._stall = stop, int(window), float(stall_fraction)

    @classmethod
    def plan(cls, run: dict, steps) -> tuple[None, dict]:
        """No dt (solve_ivp chooses); method, rtol, atol from the case or the scene's defaults; the
        scene's Jacobian pattern for the implicit methods (scipy ignores it for LSODA, and warns)."""
        kwargs = {key: type(default)(run.get(key, default)) for key, default in steps.scipy.items()}
        if kwargs.get("method") in ("BDF", "Radau") and steps.jac_sparsity is not None:
            kwargs["jac_sparsity"] = steps.jac_sparsity()
        return None, kwargs

    @classmethod
    def warm_up(cls, eq, state) -> None:
        y = np.ascontiguousarray(state.data)  # solve_ivp hands over contiguous arrays
        if _python_rhs(eq) is not None:
            eq.rhs_kernel(y, eq.params, eq.coefs)
        else:
            eq.rhs_dispatcher(y, 0.0)  # the dispatcher py-pde's numba backend makes

    def make_stepper(self, state, dt=None):
        from scipy import integrate

        shape = state.data.shape
        self.info.update(dt=dt, steps=0, stochastic=False)
        self._select_backend(state)
        rhs = _python_rhs(self.pde) or self.backend.make_pde_rhs(self.pde, state)
        stop, window, stall = self._stop, self._window, self._stall
        span = [1.0]
        mark = {"calls": 0, "t": -np.inf}

        def rhs_helper(t, y_flat):
            if stop:
                raise KeyboardInterrupt(f"signal {stop.signum}")
            mark["calls"] += 1
            if mark["calls"] % window == 0:
                if t - mark["t"] < stall * span[0]:
                    raise StalledSolver(f"time step collapsed at t = {t:.6g}: t advanced {t - mark['t']:.3g} "
                                        f"in the last {window} RHS evaluations")
                mark["t"] = t
            out = rhs(y_flat.reshape(shape), t).ravel()  # the kernels return the full state shape
            if np.any(np.isnan(out)):
                raise RuntimeError(f"Encountered Not-A-Number (NaN) in evolution at t = {t:.6g}")
            return out

        def stepper(st, t_start, t_end):
            if dt is not None:
                self.solver_params["first_step"] = min(t_end - t_start, dt)
            span[0] = max(t_end - t_start, 1e-300)
            mark["t"], mark["calls"] = t_start, 0  # a full window of calls inside this interval before judging
            sol = integrate.solve_ivp(rhs_helper, t_span=(t_start, t_end), y0=np.ravel(st.data), t_eval=[t_end],
                                      **self.solver_params)
            if not sol.success:
                raise compat.SolverFailure[0](sol.message)
            self.info["steps"] += sol.nfev
            st.data[:] = sol.y.reshape(shape)
            return sol.t[0]

        return stepper
