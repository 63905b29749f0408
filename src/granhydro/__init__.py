"""granhydro: Navier-Stokes hydrodynamics of dilute binary granular mixtures.

Layers: ``granhydro.kinetic`` (numpy/scipy: homogeneous states, transport coefficients,
relations, uniform shear flow) <- ``granhydro.cli``.  Equation numbers cite Garzo's review.
"""

__version__ = "0.1.0"
