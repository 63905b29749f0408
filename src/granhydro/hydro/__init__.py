"""granhydro.hydro: nonlinear Navier-Stokes equations of the binary mixture in py-pde (review Sec. 8).

The only package that imports py-pde and numba (version-sensitive calls: :mod:`._pde_compat`).
Scaled equations and scheme: :mod:`.equations`; PDE class: :mod:`.pde_1d`; compiled kernels:
:mod:`._kernels`; coefficient tables: :mod:`.tables`; the ``hcs_1d`` scene: :mod:`.box1d`.
Fully periodic 2D box: :mod:`.equations_2d`, :mod:`._kernels_2d`, :mod:`.pde_2d`, the ``hcs_2d`` scene
:mod:`.box2d` (figures :mod:`.figures_2d`); IMEX solver "granhydro-imex": :mod:`.imex`.
"""

from .box1d import BoxResult, run_box_1d
from .box2d import BlowUp, run_box_2d
from .imex import IMEXSolver
from .pde_2d import HCSBox2D
from .equations import box_parameters, discrete_matrices, field_names, rhs_numpy
from .pde_1d import HCSBox1D
from .tables import coefficient_table

__all__ = ["BlowUp", "BoxResult", "HCSBox1D", "HCSBox2D", "IMEXSolver", "run_box_2d", "box_parameters", "coefficient_table", "discrete_matrices", "field_names",
           "rhs_numpy", "run_box_1d"]
