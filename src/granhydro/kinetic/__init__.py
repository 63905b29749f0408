"""granhydro.kinetic: homogeneous states and Navier-Stokes transport coefficients.

Pure numpy/scipy (no py-pde, numba, h5py or matplotlib); every function broadcasts over
arrays of mixture parameters.  Equation numbers refer to V. Garzo, "Kinetic Theory for
Binary Granular Mixtures at Low-Density" (the review in shared/references).
"""

from .homogeneous import HomogeneousState, RootError, homogeneous_state
from .mixture import APPROXIMATIONS, DRIVINGS, Mixture, ParameterError
from .relations import (EinsteinRatios, OnsagerCoefficients, bne_control_parameter, einstein_ratios,
                        onsager_coefficients, segregation_effect, thermal_diffusion_factor)
from .transport import (DimensionalCoefficients, TransportCoefficients, TransportWarning, dimensional_coefficients,
                        transport_coefficients, valid_composition_range)
from .tracer import TracerDiffusion, tracer_diffusion

__all__ = [
    "APPROXIMATIONS", "DRIVINGS", "DimensionalCoefficients", "EinsteinRatios", "HomogeneousState", "Mixture",
    "OnsagerCoefficients", "ParameterError", "RootError", "TransportCoefficients", "TransportWarning",
    "bne_control_parameter", "dimensional_coefficients", "einstein_ratios", "homogeneous_state",
    "onsager_coefficients", "segregation_effect", "thermal_diffusion_factor", "transport_coefficients",
    "valid_composition_range",
    "TracerDiffusion", "tracer_diffusion",
]
