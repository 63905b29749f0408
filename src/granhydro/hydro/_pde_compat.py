"""Every py-pde call that depends on its version lives here (pinned: py-pde 0.59.0).

py-pde 0.59 facts this module relies on (checked against pde/pdes/base.py, pde/backends/numba):
* The compiled-RHS hook is ``PDEBase.make_evolution_rate(self, state, backend)``.  The older
  ``_make_pde_rhs_numba(self, state)`` still exists but is deprecated (DeprecationWarning) and
  just forwards to it; a ``make_pde_rhs_numba`` method on the PDE is deprecated too.
* The numba backend passes whatever the hook returns through ``numba.jit`` unless it already is a
  dispatcher; a python closure over arrays is compiled with those arrays frozen as constants,
  i.e. recompiled for every mixture.  So the hook returns a two-line trampoline (compiled per
  mixture, ~0.2 s) around the shared kernel -- see :func:`trampoline`.
* py-pde's explicit solvers ("euler", "runge-kutta") compile their own stepper around the RHS at
  every solve; "scipy" calls the RHS from Python and forwards keyword arguments (``method``,
  ``rtol``, ``atol``, ``jac_sparsity``, ``first_step``) to scipy.integrate.solve_ivp.
* :class:`SharedKernelRK4` (registered as solver "granhydro-rk4") is a SolverBase whose stepper
  calls the module-level, disk-cached RK4 loop with parameters as arguments: nothing is compiled
  per mixture or per run.  It runs under py-pde's Controller, so trackers and storage work.  A PDE
  with an ``rk4_steps`` attribute (the 2D box) supplies its own compiled RK4 loop.
* ``FileStorage(..., keep_opened=False)`` closes the HDF5 file after every write, so a killed run
  leaves a readable file; ``info`` must be JSON-serialisable (stored as attributes).  Its
  ``end_writing`` then fails on the closed file (AttributeError) -- patched in
  :class:`_ClosingFileStorage`.
"""

from __future__ import annotations

import functools
import json

import numba as nb
import numpy as np
import pde
from pde.solvers.base import SolverBase
from pde.trackers.base import FinishedSimulation  # raised by a tracker: stop the run, successfully

try:  # the errors py-pde 0.59 raises when a solver gives up (solve_ivp failure, implicit iteration)
    from pde.solvers.base import ConvergenceError
    from pde.solvers.scipy import ScipySolverError
    SolverFailure = (ScipySolverError, ConvergenceError)
except ImportError:  # pragma: no cover - other py-pde versions
    SolverFailure = (RuntimeError,)

from .finite_volume._kernels_1d import rk4_steps

__all__ = ["PDEBase", "PDE_VERSION", "FinishedSimulation", "SolverBase", "SharedKernelRK4", "periodic_grid_1d", "periodic_grid_2d", "bounded_grid_1d",
           "state_collection", "file_storage", "callback_tracker", "progress_tracker", "solve",
           "GuardedScipySolver", "StalledSolver", "KernelPDE", "trampoline_kernel"]

PDEBase = pde.PDEBase
PDE_VERSION = pde.__version__


def periodic_grid_1d(length: float, n_cells: int) -> pde.CartesianGrid:
    """Uniform periodic grid on [0, length) with cell centres (i + 1/2) dx."""
    return pde.CartesianGrid([(0.0, float(length))], [int(n_cells)], periodic=True)


def bounded_grid_1d(length: float, n_cells: int) -> pde.CartesianGrid:
    """Uniform non-periodic grid on [0, length] (the column; walls are handled by the kernel's fluxes)."""
    return pde.CartesianGrid([(0.0, float(length))], [int(n_cells)], periodic=False)


def periodic_grid_2d(lengths, n_cells) -> pde.CartesianGrid:
    """Uniform fully periodic 2D grid [0, Lx) x [0, Ly); data axes (x, y)."""
    return pde.CartesianGrid([(0.0, float(lengths[0])), (0.0, float(lengths[1]))],
                             [int(n_cells[0]), int(n_cells[1])], periodic=[True, True])


def progress_tracker(interval: float):
    """py-pde's tqdm progress bar (to stderr), updated every ``interval`` of simulated time."""
    return pde.trackers.ProgressTracker(interrupts=float(interval))


def state_collection(grid, data: np.ndarray, labels) -> pde.FieldCollection:
    fields = [pde.ScalarField(grid, np.array(row, dtype=float), label=lab) for row, lab in zip(data, labels)]
    return pde.FieldCollection(fields)


class _ClosingFileStorage(pde.FileStorage):
    """FileStorage(keep_opened=False) whose end_writing works in py-pde 0.59.

    0.59's ``end_writing`` writes the info attributes to ``self._file`` even though
    keep_opened=False has already closed it (AttributeError: 'NoneType' has no 'attrs'); reopen
    the file first.
    """

    def _append_data(self, data, time) -> None:
        # 0.59 re-reads "data_length" from the file's attributes when it reopens the file, but
        # those are only written by end_writing: stale (or absent) in between, so every frame
        # after the first would overwrite the same slot of an existing file.  Trust the datasets.
        if not self.keep_opened:
            self._open("appending")
            self._data_length = int(self._times.shape[0])
            self.info["data_length"] = self._data_length
        super()._append_data(data, time)

    def end_writing(self) -> None:
        if self._is_writing and not self.keep_opened and self._file is None:
            self._open("appending")
        super().end_writing()


def file_storage(path, info: dict, append: bool = False) -> pde.FileStorage:
    """HDF5 storage that closes the file after every frame (readable after a kill); ``append``
    continues an existing file (resume)."""
    return _ClosingFileStorage(str(path), info=info, write_mode="append" if append else "truncate",
                               keep_opened=False)


def drop_frames_from(path, t_from: float) -> None:
    """Remove the stored frames at tau >= t_from (before a resumed run appends from t_from)."""
    import h5py

    with h5py.File(path, "a") as f:
        keep = int(np.count_nonzero(np.asarray(f["times"]) < t_from - 1e-9 * max(1.0, abs(t_from))))
        f["times"].resize((keep,))
        f["data"].resize((keep, *f["data"].shape[1:]))
        f.attrs["data_length"] = json.dumps(keep)


def was_interrupted(info: dict) -> bool:
    """True if py-pde's controller stopped on KeyboardInterrupt (Ctrl-C, or SIGTERM via hydro.runs)."""
    ctrl = info.get("controller", {}) if isinstance(info, dict) else {}
    return ctrl.get("stop_reason") == "User interrupted simulation"


def read_storage(path):
    return pde.FileStorage(str(path), write_mode="readonly")


def callback_tracker(func, interval: float):
    return pde.CallbackTracker(func, interrupts=float(interval))


def trampoline_kernel(kernel, params: np.ndarray, coefs: np.ndarray):
    """numba dispatcher rhs(state_data, t) -> kernel(state_data, params, coefs) for any shared kernel.

    Compiled per mixture (~0.2 s): build it once per PDE (:class:`KernelPDE`) and reuse it."""

    @nb.njit
    def rhs(state_data, t):  # pragma: no cover - compiled
        return kernel(state_data, params, coefs)

    return rhs


class KernelPDE(PDEBase):
    """A PDE whose compiled RHS is ``rhs_kernel(state_data, params, coefs)`` (a shared module-level
    kernel): the per-mixture trampoline is built once (:attr:`rhs_dispatcher`), warmed up outside the
    timed stepping and handed to py-pde's numba backend unchanged (it is already a dispatcher)."""

    rhs_kernel = None  # set by subclasses: staticmethod(kernel)

    @functools.cached_property
    def rhs_dispatcher(self):
        return trampoline_kernel(type(self).rhs_kernel, self.params, self.coefs)

    def make_evolution_rate(self, state, backend):  # py-pde 0.59 hook
        return self.rhs_dispatcher


class SharedKernelRK4(SolverBase):
    """Fixed-step classical RK4 with the shared compiled kernel (no per-run compilation)."""

    name = "granhydro-rk4"

    def make_stepper(self, state, dt=None):
        if dt is None:
            raise ValueError("solver granhydro-rk4 needs a time step dt")
        self._select_backend(state)
        self.info.update(dt=float(dt), steps=0, dt_adaptive=False, stochastic=False)
        params, coefs = self.pde.params, self.pde.coefs
        steps_fn = getattr(self.pde, "rk4_steps", rk4_steps)

        def stepper(st, t_start: float, t_end: float) -> float:
            steps = max(1, round((t_end - t_start) / dt))
            steps_fn(st.data, params, coefs, float(dt), steps)
            self.info["steps"] += steps
            return t_start + steps * dt

        return stepper


class StalledSolver(SolverFailure[0]):
    """scipy's step size collapsed: time stopped advancing between tracker times."""


class GuardedScipySolver(pde.solvers.ScipySolver):
    """py-pde's ``scipy`` solver (scipy.integrate.solve_ivp) with two guards in its RHS wrapper.

    solve_ivp runs from one tracker time to the next without returning, so py-pde's trackers
    (including :func:`granhydro.hydro.runs.interrupt_tracker`) cannot see a stop request or a
    collapsing step size until that interval is crossed -- a stiff blow-up could crawl for hours
    and ignore SIGTERM (measured: a free column with m1/m2 = 100 at t ~ 0).  Here every RHS call
    (a) raises KeyboardInterrupt once ``stop`` is set (the controller then ends the run as
    interrupted, state at the last tracker time), and (b) every ``window`` calls checks that t
    advanced by at least ``stall_fraction`` of the interval; if not it raises
    :class:`StalledSolver` naming t.  Same call convention and info as py-pde's ScipySolver.
    """

    name = "granhydro-scipy"

    def __init__(self, pde, backend: str = "auto", *, stop=None, window: int = 5000, stall_fraction: float = 1e-6,
                 **kwargs):
        super().__init__(pde, backend=backend, **kwargs)
        self._stop, self._window, self._stall = stop, int(window), float(stall_fraction)

    def make_stepper(self, state, dt=None):
        from scipy import integrate

        shape = state.data.shape
        self.info.update(dt=dt, steps=0, stochastic=False)
        self._select_backend(state)
        rhs = self.backend.make_pde_rhs(self.pde, state)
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
                raise SolverFailure[0](sol.message)
            self.info["steps"] += sol.nfev
            st.data[:] = sol.y.reshape(shape)
            return sol.t[0]

        return stepper


def solve(eq, state, t_end: float, *, solver: str, dt: float | None, trackers: list, t_start: float = 0.0,
          stop=None, **kwargs):
    """eq.solve over (t_start, t_end) with the numba backend; returns (final_state, info).

    ``solver="scipy"`` runs :class:`GuardedScipySolver` (``stop``: the flag of
    :func:`granhydro.hydro.runs.interrupt_guard`, polled inside solve_ivp)."""
    solver_obj = SharedKernelRK4 if solver == SharedKernelRK4.name else solver
    if solver == "scipy":
        solver_obj = GuardedScipySolver
        kwargs["stop"] = stop
    return eq.solve(state, t_range=(float(t_start), float(t_end)), dt=dt, tracker=trackers, backend="numba",
                    solver=solver_obj, ret_info=True, **kwargs)
