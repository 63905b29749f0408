"""granhydro.hydro: nonlinear Navier-Stokes equations of the binary mixture in py-pde (review Sec. 8).

The only package that imports py-pde and numba (version-sensitive calls: :mod:`._pde_compat`).
Scaled equations and scheme: :mod:`.equations`; PDE class: :mod:`.pde_1d`; compiled kernels:
:mod:`._kernels`; coefficient tables: :mod:`.tables`; the ``hcs_1d`` scene: :mod:`.box1d`.
"""

from .box1d import BoxResult, run_box_1d
from .equations import box_parameters, discrete_matrices, field_names, rhs_numpy
from .pde_1d import HCSBox1D
from .tables import coefficient_table

__all__ = ["BoxResult", "HCSBox1D", "box_parameters", "coefficient_table", "discrete_matrices", "field_names",
           "rhs_numpy", "run_box_1d"]
