"""Fourier pseudo-spectral discretization of the periodic HCS boxes (``scene.discretization = "spectral"``).

:mod:`.equations`: numpy reference right-hand side, dealiasing, the HCS linear operator L(k);
:mod:`._kernels`: the rate (numpy.fft around a compiled pointwise loop) and ETDRK4/SBDF2 steppers;
:mod:`.stepping`: the time-stepping core and the py-pde PDE :class:`SpectralBox`; its solver
"granhydro-spectral" is :class:`granhydro.hydro.solvers.spectral.SpectralSolver` (re-exported here).
:mod:`.equations_log`, :mod:`._kernels_log`, :mod:`.stepping_log`: the same box in the log rows
(ln n, x1, w, ln T; ``scene.variables = "log"``, the hcs_2d default): n and T positive by
construction, species numbers conserved to the truncation error only (docs/guide/spectral-box.md).
"""

from .stepping import SpectralBox, SpectralCore, SpectralSolver
from .stepping_log import LogSpectralBox, LogSpectralCore

__all__ = ["SpectralBox", "SpectralCore", "SpectralSolver", "LogSpectralBox", "LogSpectralCore"]
