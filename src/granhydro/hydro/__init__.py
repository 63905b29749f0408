"""granhydro.hydro: nonlinear Navier-Stokes equations of the binary mixture in py-pde (review Sec. 8, 9).

The only package that imports py-pde (version-sensitive calls: :mod:`._pde_compat`). Layout:

* :mod:`.scenes`: what a user runs, independent of how derivatives are taken: the periodic HCS boxes
  ``hcs_1d`` (:mod:`.scenes.box1d`) and ``hcs_2d`` (:mod:`.scenes.box2d`, figures
  :mod:`.scenes.figures_2d`) and the heated ``column`` (:mod:`.scenes.column`).
* :mod:`.finite_volume`: the conservative finite-volume discretization of the scaled equations
  (numpy reference right-hand sides ``equations_*``, compiled kernels ``_kernels_*``, py-pde PDE
  classes ``pde_1d``/``pde_2d``).
* shared by every scene and discretization: coefficient tables (:mod:`.tables`), the run life
  cycle (blow-up checks, interrupts, resume records: :mod:`.runs`), the IMEX time integrator
  "granhydro-imex" (:mod:`.imex`) and the py-pde glue (:mod:`._pde_compat`).
"""

from .scenes.box1d import BoxResult, run_box_1d
from .scenes.box2d import BlowUp, run_box_2d
from .scenes.column import run_column
from .imex import IMEXSolver
from .finite_volume.pde_2d import HCSBox2D
from .finite_volume.equations_1d import box_parameters, discrete_matrices, field_names, rhs_numpy
from .finite_volume.pde_1d import HCSBox1D
from .tables import coefficient_table

__all__ = ["BlowUp", "BoxResult", "HCSBox1D", "HCSBox2D", "IMEXSolver", "box_parameters", "coefficient_table",
           "discrete_matrices", "field_names", "rhs_numpy", "run_box_1d", "run_box_2d", "run_column"]
