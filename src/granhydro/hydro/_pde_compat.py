"""Every py-pde call that depends on its version lives here (pinned: py-pde 0.59.0).

py-pde 0.59 quirks handled here:
* the compiled-RHS hook is ``PDEBase.make_evolution_rate(self, state, backend)``; the older
  ``_make_pde_rhs_numba(self, state)`` still exists but is deprecated (DeprecationWarning) and
  merely forwards to it; ``make_pde_rhs_numba`` on the PDE is also deprecated.
* the numba backend wraps whatever the hook returns in ``numba.jit`` unless it is already a
  numba dispatcher (``is_jitted``); a wrapper that *closes over* arrays would freeze them as
  compile-time constants, so the hook returns a dispatcher whose body calls the shared,
  disk-cached kernel (see :func:`bind_kernel`).
* the explicit fixed-step solvers compile their own stepper around the RHS for every solve (a
  py-pde cost independent of our kernel); the ``scipy`` solver calls the RHS from Python and
  forwards keyword arguments (``method``, ``rtol``, ``atol``, ``jac_sparsity``) to solve_ivp.
* ``FileStorage(..., keep_opened=False)`` closes the HDF5 file after every write, so a killed
  run leaves a readable file.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pde

__all__ = ["PDEBase", "periodic_grid_1d", "state_collection", "file_storage", "callback_tracker", "solve",
           "bind_kernel", "PDE_VERSION", "EVOLUTION_RATE_HOOK"]

PDEBase = pde.PDEBase
PDE_VERSION = pde.__version__
EVOLUTION_RATE_HOOK = "make_evolution_rate"  # py-pde 0.59; older releases: _make_pde_rhs_numba(state)


def periodic_grid_1d(length: float, n_cells: int) -> pde.CartesianGrid:
    """Uniform periodic grid on [0, length) with cell centres (i + 1/2) dx."""
    return pde.CartesianGrid([(0.0, float(length))], [int(n_cells)], periodic=True)


def state_collection(grid, data: np.ndarray, labels) -> pde.FieldCollection:
    fields = [pde.ScalarField(grid, np.array(row, dtype=float), label=lab) for row, lab in zip(data, labels)]
    return pde.FieldCollection(fields)


def file_storage(path, info: dict) -> pde.FileStorage:
    return pde.FileStorage(str(path), info=info, write_mode="truncate", keep_opened=False)


def callback_tracker(func, interval: float):
    return pde.CallbackTracker(func, interrupts=float(interval))


def solve(eq, state, t_end: float, *, solver: str, dt: float | None, trackers: list, **kwargs):
    """eq.solve over (0, t_end) with the numba backend; returns (final_state, info)."""
    return eq.solve(state, t_range=(0.0, float(t_end)), dt=dt, tracker=trackers, backend="numba",
                    solver=solver, ret_info=True, **kwargs)


def bind_kernel(kernel, params: np.ndarray, coefs: np.ndarray):
    """A numba dispatcher rhs(state_data, t) = kernel(state_data, params, coefs).

    ``params`` and ``coefs`` are reached through a tiny jitted *getter* created per binding,
    returning the arrays it was given as arguments of an outer call -- numba would otherwise
    freeze closure arrays as constants.  Here we use the documented idiom of passing them as
    default-free arguments via ``functools.partial``-like closure over a *tuple held in a numba
    typed container*: the per-mixture cost is compiling this two-line trampoline only.
    """
    box = nb.typed.List()
    box.append(params)
    box.append(coefs.reshape(-1))
    shape = coefs.shape

    @nb.njit
    def rhs(state_data, t):  # pragma: no cover - compiled
        return kernel(state_data, box[0], box[1].reshape(shape))

    return rhs
