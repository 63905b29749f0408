"""granhydro.analysis: growth-rate sweeps, convergence ladders and their figures.

* :mod:`.growth` -- simulated growth rates of single HCS modes against the dispersion relation
  (review Sec. 8, Eqs. 8.20 and 8.28), one branch over several wavenumbers.
* :mod:`.convergence` -- a case over a ladder of grids and solver tolerances: error against the
  eigenvalue (or the finest run) versus wall time and grid spacing, observed order.
* :mod:`.scenes` -- one dispatcher from a validated case of any scene kind to its runner's summary
  (and the vectorised transport records); :mod:`.sweep_spec`, :mod:`.sweep`, :mod:`.sweep_plot` --
  ``granhydro sweep``: parameter sweeps on dask.distributed, resumable, with tables and figures.

Deviation from STYLE.md's "analysis never runs PDEs": both modules drive runs, but only through
the scene runners of :mod:`granhydro.hydro` (``run_box_1d`` and the runner registry in
:mod:`.convergence`), imported lazily, so ``import granhydro.analysis`` stays free of py-pde,
numba and matplotlib.  The fitting, tables and figures are plain numpy/matplotlib.
"""

__all__ = ["growth", "convergence", "scenes", "sweep", "sweep_spec", "sweep_plot"]
