"""granhydro.dsmc: DSMC of the homogeneous inelastic Boltzmann equation (review Secs. 2-3).

A Bird-type direct simulation Monte Carlo of a binary mixture of smooth inelastic hard disks
(d = 2) or spheres (d = 3), homogeneous (no cells), with masses, diameters and the three
alpha_ij taken from the same :class:`granhydro.kinetic.Mixture` as the kinetic core.  It checks
the *kinetic theory itself*: the first-Sonine numbers of :func:`granhydro.kinetic.homogeneous_state`
against the Boltzmann equation they approximate.  Imports only ``granhydro.kinetic``, numpy
and numba (compiled with ``cache=True``; parameters are data, so one compiled kernel serves
every mixture, dimension and driving).

Units (those of the kinetic core): n = 1, sigma_12 = 1, m_1 + m_2 = 1; the reference
temperature T_ref = m_1 m_2/(2(m_1 + m_2)) has v0 = 1 and nu0 = n sigma_12^(d-1) v0 = 1.

Engine (:class:`Simulation`, one replica)
-----------------------------------------
Collision pairs come from an exact majorant (null-collision / event-form NTC): pair type
(i, j) has candidate rate  w_ij sigma_ij^(d-1) B_d (vmax_i + vmax_j)/V  (w_ij = N_i N_j or
N_i^2/2, B_d = 2 for disks, pi for spheres), a candidate collides with probability
|g|/(vmax_i + vmax_j), and vmax_i, the exact largest speed of species i, is updated after every
velocity change.  So the per-pair collision frequency is exactly n_j sigma_ij^(d-1) B_d <|g|>,
for both species, with no time-step error.  The random generator is an explicit xoshiro256**
state per replica, seeded from ``numpy.random.SeedSequence``: runs are reproducible.

Thermostats (``Simulation(..., thermostat=...)``):
  * ``"gaussian"``: Eq. (3.5) with the common zeta: all velocities carry a global factor that
    holds the gas energy fixed.  In the scaled velocity c = v/v0(t) this *is* the homogeneous
    cooling state (free cooling with continuous rescaling; review below Eq. 3.5), so
    ``driving="free"`` and ``"gaussian"`` run the same Markov chain.
  * ``"stochastic"``: Eq. (3.6), white noise with the same acceleration covariance
    xi2 = T_i zeta_i/m_i for every species (so the steady state obeys Eq. 3.7).  Applied
    lazily and exactly: a particle gets the Gaussian Wiener increment of variance xi2 dt per
    component for the whole time since it was last touched.  The gas momentum random walk is
    removed at every chunk boundary.
  * ``"none"``: free evolution in true time (Haff's law).

Extension points (for transport from DSMC, issue 9 part 2):
  (a) uniform shear in the Lagrangian frame: ``shear_rate=a`` streams v_x -= a v_y dt between
      collisions (lazily, exact since v_y is unchanged), thermostat ``"none"``;
  (b) a constant external force on one species: ``force=F/m`` (a d-vector for species 1, or
      a (2, d) array), applied lazily as v += (F/m) dt (exact, also under the Gaussian factor);
  (c) tracer particles: ``tracer_particles=N_t`` makes species 1 a passive tracer of N_t
      particles that collides with species 2 (alpha_12, masses and sizes from the mixture)
      without changing it, and never with itself (Boltzmann-Lorentz limit x_1 -> 0);
  (d) per-particle velocities over time: ``sim.velocities()`` (true units, (N, d), species in
      ``sim.species``), ``sim.positions()`` with ``track_positions=True`` (free-flight positions
      for mean-square displacements), and ``sim.run_chunks(n, duration=dt, callback=f)``, which
      calls ``f(sim)`` after every chunk (the per-step hook).
  ``sim.advance(duration, max_collisions)`` is the primitive step; ``sim.temperatures()``
  returns (T_1, T_2); ``sim.time`` is the true time in 1/nu0(T_ref).

Measurements (:func:`run_homogeneous`) add replicas in parallel threads, block averages and
jackknife errors, theory from the kinetic core (approximation "sonine") and figures.
"""

from .engine import THERMOSTATS, Simulation, collision_kernel_constant, compile_kernels
from .homogeneous import DEFAULTS, DSMCResult, jackknife, run_homogeneous, sonine_marginal, sonine_speed_distribution

__all__ = ["DEFAULTS", "DSMCResult", "Simulation", "THERMOSTATS", "collision_kernel_constant", "compile_kernels",
           "jackknife", "run_homogeneous", "sonine_marginal", "sonine_speed_distribution"]

# transport from DSMC (issue 9 part 2): tracer diffusion/mobility, steady USF, shear viscosity
from .transport import (ShearFlowMeasurement, ShearViscosityMeasurement, TracerTransport,  # noqa: E402
                        shear_flow, shear_viscosity, tracer_transport)

__all__ += ["ShearFlowMeasurement", "ShearViscosityMeasurement", "TracerTransport", "shear_flow",
            "shear_viscosity", "tracer_transport"]
