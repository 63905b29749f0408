"""Scene ``hcs_2d``: the HCS in a fully periodic square 2D box (vortices, then density clusters).

Units as in the 1D box (Eq. 8.13): s in HCS mean free paths, tau in HCS collision times, fields
n~_i, g = rho~ w, T~ (:mod:`.equations_2d`).  Perturbations ~ exp(i k.s + s tau).

Box.  ``scene.length`` > 0 is L; 0 (default) sizes it from the mixture:
L = boxes * 2 pi / min(k_perp_c, k_par_c) (``granhydro.linear.critical_wavenumbers``; Eq. 8.21 and
the longitudinal threshold), so that several unstable wavelengths of both kinds fit.

Initial conditions ([initial].mode):
* "noise": (rho, theta, Pi, w_x, w_y) are independent Gaussian random fields, band-limited to
  |k| <= 2 max(k_perp_c, k_par_c) (the rest is damped at once anyway), each scaled to rms
  ``amplitude``; drawn from ``numpy.random.default_rng(seed)`` as Fourier coefficients on the
  box's integer wave vectors, so the same seed gives the same field on every grid (convergence
  studies); the mean momentum is removed (the k = 0 momentum mode grows at zeta*/2 too).
* "transverse": w_y = amplitude cos(k s_x), k = 2 pi n/L (shear mode, Eq. 8.17, for tests).
* "file": the state file ``initial.path`` (layout and resampling: :mod:`..states`); its
  ``length`` is the box side when ``scene.length`` = 0, and must agree with a nonzero one.

Run.  ``run.t_end`` > 0, or 0: t_end = scene.efolds * 2/zeta*_H (e-folding times of the fastest
linear growth, s_perp(0) = zeta*/2).  Solver "granhydro-imex" (default; dt adaptive with
``run.cfl`` unless ``run.dt`` > 0), "granhydro-rk4" (fixed dt from the RK4 diffusive/acoustic
limit times cfl), or "scipy".  A blow-up (non-finite value, n_i < 0 or T~ <= 0) stops the run
with :class:`BlowUp` naming time, field and location; frames written so far stay in fields.h5.
Every run that wrote frames also gets ``fields.xdmf`` (+ ``fields_xdmf.h5``), an XDMF sidecar that
ParaView, VisIt and meshio open (:mod:`granhydro.hydro.xdmf`; ``fields.h5`` itself is unchanged).

Advective flux ``scene.flux``: "auto" (default), "weno5z" (WENO5-Z face states with the Zhang-Shu
positivity scaling and the Rusanov flux on the Euler part), "weno5z-cu" (the same with the
Kurganov-Noelle-Petrova central-upwind flux), "muscl" (the earlier positivity-preserving
MUSCL-Rusanov) or "central" (the scheme whose linearisation is exactly Eq. 8.20 at the modified
wavenumber; it loses positivity in the cluster regime); :mod:`..finite_volume.equations_2d`.  "auto"
runs the central flux while the flow is subsonic and switches to AUTO_UPWIND = "weno5z-cu", for the rest
of the run, at the first check where the local Mach number exceeds FLUX_SWITCH_MACH = 1 (supersonic flow
relative to the cold clusters forms shocklets; on cases/hcs_2d_collapse.toml this is tau ~ 41).  Why:
in the smooth phase the central flux is as accurate and 2.5x cheaper per RHS; in the cluster regime
WENO5-Z keeps the density maxima that the MUSCL limiter clipped, and the central-upwind flux, whose
numerical viscosity is below Rusanov's, keeps them best: at 128^2 peak n within 4.5 % of the converged
512^2 reference up to tau = 51 and 9.5 % up to 52 (with the WENO epsilon EPS_REL = 0.1; "weno5z" at
the earlier 1e-12: 5.5 % and 13.3 %), at equal cost; rejected (non-positive) steps, each redone at half
the step: 7 of 497 over the 128^2 run, 60 of 1033 at 256^2 (measured, benchmarks/cluster_collapse.json;
docs/guide/cluster-regime.md).  The switch time is
``summary["flux_switch_tau"]``.  With run.solver = "scipy" (parameters frozen into its compiled
trampoline) "auto" means AUTO_UPWIND throughout.

Sampling.  Every sample time (t_end/run.n_samples) ends a step, so a sampling interval below half the
initial adaptive step would set dt (run.t_end = 1 with the collapse case's n_samples = 600 took 600
steps of 1/600 against a CFL step of 0.24).  Then the run samples at the largest divisor
frame_interval/k that is >= the step (frame_interval = t_end/output.snapshots; every frame stays a
sample, and py-pde, which fires a tracker up to half a step early when it stops for another one, sees
commensurate trackers), or once per step if frames are denser than that (``summary["run"]
["sample_interval"]``).

The cluster regime.  Free cooling forms clusters that, in the dilute Navier-Stokes model, end in a
finite-time density collapse.  The run follows them while the grid resolves them and then stops
cleanly, before the numerics decide the outcome:
* status "unresolved": once the densest cell holds more than twice the mean density (a cluster,
  not noise), the cluster's width sigma = [(n_max - <n>)/kappa]^(1/2) (kappa the
  largest curvature -d^2 n/ds^2 at the density maximum, 3-point Hessian; sigma is the standard
  deviation for a Gaussian peak) has fallen below ``scene.min_cluster_cells`` (default
  MIN_CLUSTER_CELLS = 1.0) cells.  On cell averages this sigma is not the width: a Gaussian of standard
  deviation 0.8 cells reads 1.0, 0.67 cells read 0.9, and a one-cell spike 1/sqrt(2) ~ 0.71, the floor
  (tests/hydro/test_clusters.py).  With the MUSCL flux a collapsing cluster narrowed to sigma ~ 1.3-1.5
  cells and stayed pinned there (the earlier default 1.5); WENO5-Z pins it at 0.95-1.1 cells while the
  peak keeps growing (seed 13 at 256^2: 1.00-1.05 from tau = 52.3 to 53.1, peak n 21.5 -> 25.5; the
  bundled state at 128^2: 0.96-1.13 from tau = 53.25 to 55.5, peak n 12.6 -> 38).  The default stops
  at the plateau, where the grid no longer resolves the collapse: there the 256^2 peak is already 10 %
  and more below a 384^2 run (-12 % at tau = 52.5, -18 % at 53, seed 13), and 0.9 would let the bundled
  128^2 run go on to tau = 56 and 62 n_H with its width pinned (the 512^2 reference: 28 n_H at
  tau = 54).  On the plateau the stop time is set by small differences (two 256^2 runs of seed 13 whose
  peak n agree to 0.14 % stopped at tau = 52.62 and 53.15); benchmarks/cluster_defaults.json,
  docs/guide/cluster-regime.md "Where the run stops".  So the stop waits: it fires once the width has
  stayed below the threshold on every sample for ``scene.cluster_stop_persist`` (default
  CLUSTER_STOP_PERSIST: 0.2 tau for finite volumes, 0 for the Fourier box, which runs away once narrower
  than a cell); a single narrow sample on the plateau no longer decides the stop (the 256^2 run of
  seed 13 dipped to 0.99 at tau = 52.74, was wide again at 52.92, and narrow for good from 53.10;
  0.3 would let the bundled 128^2 run, whose width oscillates about 1 on its plateau, go on to 56 and
  61 n_H; benchmarks/cluster_stop_persist.json).  The 128^2 run of the bundled state reaches
  tau ~ 53 and the 256^2 run tau > 53 (cases/hcs_2d_collapse.toml, benchmarks/cluster_collapse.json);
  the spectral box (log rows) takes the same default: its 128^2 peak n stays within 5.5 % of 256^2 over
  tau = 48-52 and it runs away once the cluster is narrower than about one cell
  (benchmarks/spectral_log.json, docs/guide/spectral-box.md);
* status "unresolved" also, optionally, when the fraction of the power of ln n~ in the outer fifth of
  the 2/3-rule Fourier band (:func:`spectral_tail`, recorded as ``history.spectral_tail`` for every
  discretization) exceeds ``scene.max_spectral_tail`` (default MAX_SPECTRAL_TAIL = 0, off for both
  discretizations: on an early-collapsing state the 256^2 Fourier box's tail exceeds the 128^2 one,
  a growth of its highest modes, not resolution, so a threshold would stop the finer grid first;
  benchmarks/cluster_sensitivity.json, early_collapse; docs/guide/cluster-regime.md);
* status "knudsen": the local Knudsen number max_cells l(s) |grad ln n~|, with the local mean
  free path l = 1/n~ (dilute gas, in HCS mean free paths), exceeds ``scene.max_knudsen`` (0 = off);
* status "stopped": the local Mach number |w|/(Theta T~/X)^(1/2) exceeds ``scene.max_mach``
  (0 = off, the default; earlier versions stopped there).

Diagnostics (every t_end/n_samples): species numbers, momentum * exp(-zeta_H tau/2), kinetic
energy E = <rho w^2>/2 split into longitudinal and transverse parts by an FFT Helmholtz projection
of sqrt(rho) w (so E_par + E_perp = E exactly), rms and max |vorticity| (d_x w_y - d_y w_x,
spectral derivative of the samples, :func:`granhydro.hydro.states.vorticity`), density contrast max(n)/<n> and rms(n/<n> - 1), rms(x_1 - x_1H), min n, T;
peak n~, mean T~, rms |w|; species in clusters: the mole fraction of the dense cells (n~ > 2<n~>),
sum n~_1/sum n~ over them, against the box's, their area fraction, and the correlation coefficient
of x_1 with n~ over the cells; the cluster width (cells) and the local Knudsen number above.

Discretization (``scene.discretization``): "finite_volume" (default) or "spectral"
(:mod:`..spectral`: Fourier pseudo-spectral, SBDF2 with the HCS linear operator implicit and CFL-
adaptive dt, 2/3 dealiasing, conservative positivity limiter; solver granhydro-spectral).  The
spectral box steps ``scene.variables`` = "log" (default here: rows ln n~, x_1, w, ln T~,
:mod:`..spectral.equations_log`; n~, T~ > 0 by construction, it follows the cluster collapse past
tau = 53; species numbers drift at the truncation error) or "conservative" (n~_1, n~_2, g, T~:
species numbers and momentum to round-off; loses positivity at tau ~ 50-52.5 in the collapse).
Measured in benchmarks/spectral_log.json (docs/guide/spectral-box.md).
"""

from __future__ import annotations

import json
import logging
import math
import pathlib
import time
from dataclasses import dataclass, field

import numpy as np

from ..._compile_clock import RunClock
from ...linear import critical_wavenumbers, dispersion_matrices
from .. import _pde_compat as compat
from .. import runs
from .. import states
from .. import xdmf
from ..tables import hcs_reference
from ...cases import discretization_of, variables_of
from ..boxes import check_well_posed, state_from_linear
from ..finite_volume.equations_2d import FIELDS_2D, FLUXES, box_parameters_2d
from ..finite_volume.pde_2d import HCSBox2D
from ..solvers import StepPlan, solve, solver_class
from ..solvers.imex import IMEX_RECHECK  # noqa: F401  (moved there)
from ..trackers import BlowUpTracker, InterruptTracker

__all__ = ["BlowUp", "Box2DResult", "Box2DSetup", "run_box_2d", "cluster_stop_time", "diagnostics_2d", "initial_state_2d"]

log = logging.getLogger(__name__)

RK4_RADIUS = 2.78
FLUX_SWITCH_MACH = 1.0  # scene.flux = "auto": central -> AUTO_UPWIND once the local Mach number exceeds this
AUTO_UPWIND = "weno5z-cu"  # the cluster-regime flux of scene.flux = "auto" (docs/guide/cluster-regime.md)
# defaults of the two "unresolved" stops per scene.discretization (module docstring; docs/guide/cluster-regime.md)
MIN_CLUSTER_CELLS = {"finite_volume": 1.0, "spectral": 1.0}  # scene.min_cluster_cells absent (module docstring)
# scene.cluster_stop_persist absent: the width must stay below min_cluster_cells over this long (tau) before the
# stop fires (module docstring; benchmarks/cluster_stop_persist.json)
CLUSTER_STOP_PERSIST = {"finite_volume": 0.2, "spectral": 0.0}
MAX_SPECTRAL_TAIL = {"finite_volume": 0.0, "spectral": 0.0}  # scene.max_spectral_tail (0 = off)
DEFAULT_SPECTRAL_FILTER = "hyper16-mfp"  # scene.spectral_filter absent (log rows; "none" until issue 14's checks: docs/guide/cluster-regime.md)
DEFAULT_SOLVER = {"spectral": "granhydro-spectral", "finite_volume": "granhydro-imex"}  # run.solver absent
SOLVERS_2D = ("granhydro-imex", "granhydro-rk4", "scipy", "granhydro-spectral")  # the registered solvers this scene takes
SCIPY_DEFAULTS = {"method": "RK45", "rtol": 1e-6, "atol": 1e-9}  # run.solver = "scipy" in this scene


BlowUp = runs.BlowUp  # one exception type for every scene (granhydro.hydro.runs)


@dataclass
class Box2DResult:
    summary: dict
    history: dict
    final_state: np.ndarray = field(repr=False)


HISTORY_WRITE_S = 2.0  # history.json is rewritten at least this often (wall s) while a run goes on

def cluster_stop_time(tau, width_cells, contrast, min_cells: float, persist: float):
    """Where the ``scene.min_cluster_cells`` stop fires on a sampled history: the first sample at which a
    cluster (density contrast > 2) has been narrower than ``min_cells`` cells on every sample since the start
    of that unbroken run of narrow samples, for at least ``persist`` (tau).  None if it never fires (or
    ``min_cells`` = 0).  The run's tracker applies the same rule sample by sample."""
    if not min_cells > 0:
        return None
    since = None
    for t, w, c in zip(tau, width_cells, contrast):
        if c > 2.0 and w < min_cells:
            since = float(t) if since is None else since
            if t - since >= persist - 1e-9 * max(1.0, abs(t)):
                return float(t)
        else:
            since = None
    return None


def cluster_width(n: np.ndarray, dx: float) -> float:
    """Width sigma [same units as dx] of the densest cluster: [(n_max - <n>)/kappa]^(1/2), kappa the
    largest eigenvalue of -Hessian(n) at the maximum (3-point differences); inf if not a peak."""
    i, j = np.unravel_index(int(np.argmax(n)), n.shape)
    N1, N2 = n.shape
    ip, im, jp, jm = (i + 1) % N1, (i - 1) % N1, (j + 1) % N2, (j - 1) % N2
    nxx = (n[ip, j] - 2.0 * n[i, j] + n[im, j]) / dx**2
    nyy = (n[i, jp] - 2.0 * n[i, j] + n[i, jm]) / dx**2
    nxy = (n[ip, jp] - n[ip, jm] - n[im, jp] + n[im, jm]) / (4.0 * dx**2)
    kappa = -(0.5 * (nxx + nyy) - math.sqrt(0.25 * (nxx - nyy) ** 2 + nxy**2))  # largest of -H's eigenvalues
    excess = float(n[i, j] - n.mean())
    return math.sqrt(excess / kappa) if kappa > 0 and excess > 0 else math.inf


def spectral_tail(n: np.ndarray) -> float:
    """Fraction [-] of the fluctuation power of ln n~ in the outer fifth of the 2/3-rule Fourier band.

    With m the integer wave vector (|m_x|, |m_y| < N/3 kept by the spectral box's dealiasing), the
    power sum |c_m|^2 of ln n~ over the shell 4N/15 <= max(|m_x|, |m_y|) < N/3, divided by its sum
    over every kept m != 0.  A resolved field has a spectrum that falls off exponentially, so this
    is tiny (< 1e-20 for the band-limited initial noise); it grows by orders of magnitude once the
    collapsing cluster is narrower than the grid can represent.  The resolution stop of the Fourier
    box (``scene.max_spectral_tail``; the cell-width stop of the finite-volume box has no meaning
    for a Fourier representation of ln n~, in which the box evolves).
    """
    N1, N2 = n.shape
    c = np.fft.rfft2(np.log(np.maximum(n, 1e-300)))
    mx = np.abs(np.fft.fftfreq(N1) * N1)[:, None]
    my = np.abs(np.fft.rfftfreq(N2) * N2)[None, :]
    m = np.maximum(mx, my * (N2 > 1))
    keep = (3 * mx < N1) & (3 * my < max(N2, 2))
    keep[0, 0] = False
    w = np.where(my == 0, 1.0, 2.0) if N2 % 2 else np.where((my == 0) | (2 * my == N2), 1.0, 2.0)  # rfft halves
    power = w * np.abs(c) ** 2
    total = float(np.sum(power[keep]))
    shell = keep & (15 * m >= 4 * N1)
    return float(np.sum(power[shell]) / total) if total > 0 else 0.0


def species_in_clusters(y: np.ndarray) -> dict:
    """Mole fraction of the dense cells (n~ > 2<n~>) against the box's, their area fraction, and the
    correlation coefficient of x_1 with n~ over the cells (None where undefined)."""
    n = y[0] + y[1]
    dense = n > 2.0 * n.mean()
    x1 = y[0] / n
    sx, sn = float(np.std(x1)), float(np.std(n))
    corr = float(np.mean((x1 - x1.mean()) * (n - n.mean())) / (sx * sn)) if sx > 0 and sn > 0 else None
    return {"x1_mean": float(y[0].sum() / n.sum()),
            "x1_dense": float(y[0][dense].sum() / n[dense].sum()) if dense.any() else None,
            "dense_fraction": float(dense.mean()), "x1_n_correlation": corr}


def diagnostics_2d(y: np.ndarray, m1: float, m2: float, x_1H: float, dx: float) -> dict:
    """Scalar diagnostics of one state (module docstring); all [-] in the scaled units."""
    n = y[0] + y[1]
    rho = m1 * y[0] + m2 * y[1]
    wx, wy = y[2] / rho, y[3] / rho
    v = np.sqrt(rho) * np.array([wx, wy])
    V = np.fft.fft2(v, axes=(-2, -1))
    N1, N2 = n.shape
    kx = np.fft.fftfreq(N1)[:, None]
    ky = np.fft.fftfreq(N2)[None, :]
    k2 = kx**2 + ky**2
    k2[0, 0] = 1.0
    proj = (kx * V[0] + ky * V[1]) / k2
    Vpar = np.array([kx * proj, ky * proj])
    norm = 0.5 / (N1 * N2) ** 2
    e_par = float(norm * np.sum(np.abs(Vpar) ** 2))
    e_tot = float(0.5 * np.mean(v[0] ** 2 + v[1] ** 2))
    vort = states.vorticity(wx, wy, dx)
    nm = n.mean()
    gl = np.hypot(np.roll(n, -1, 0) - np.roll(n, 1, 0), np.roll(n, -1, 1) - np.roll(n, 1, 1)) / (2.0 * dx * n)
    return {"kinetic_energy": e_tot, "kinetic_energy_longitudinal": e_par,
            "kinetic_energy_transverse": e_tot - e_par,
            "vorticity_rms": float(np.sqrt(np.mean(vort**2))), "vorticity_max": float(np.max(np.abs(vort))),
            "density_contrast_max": float(n.max() / nm), "density_contrast_rms": float(np.std(n) / nm),
            "x1_rms": float(np.sqrt(np.mean((y[0] / n - x_1H) ** 2))),
            "n_min": float(n.min()), "T_min": float(y[4].min()), "T_max": float(y[4].max()),
            "mach_max": float(np.max(np.hypot(wx, wy) / np.sqrt(np.maximum(y[4], 1e-300) * 0.5 * m1 * m2 * n / rho))),
            "n_max": float(n.max()), "T_mean": float(y[4].mean()), "w_rms": float(np.sqrt(np.mean(wx**2 + wy**2))),
            "cluster_width_cells": cluster_width(n, dx) / dx, "knudsen_max": float(np.max(gl / n)),
            "spectral_tail": spectral_tail(n), **species_in_clusters(y)}


def check_state(y: np.ndarray, t: float, dx: float) -> None:
    """Raise :class:`BlowUp` at the first non-finite value, negative density or non-positive T~."""
    runs.check_state(y, t, FIELDS_2D, dx)


def initial_state_2d(mode: str, init: dict, bp, N: int, L: float, k_band: float, rng) -> np.ndarray:
    """State (5, N, N) for [initial].mode "noise" or "transverse" (module docstring)."""
    dx = L / N
    x1H, (m1, m2) = bp.x_1H, bp.params[2:4]
    amp = float(init.get("amplitude", 1e-2))
    zero = np.zeros((N, N))
    rho = theta = Pi = wx = wy = zero
    if mode == "file":  # the file's state as it is (no mean-momentum removal)
        return states.initial_rows(init["path"], 2, N, m1, m2, x1H)
    if mode == "transverse":
        s = (np.arange(N) + 0.5) * dx
        k = 2.0 * math.pi * int(init.get("n", 1)) / L
        wy = amp * np.cos(k * s)[:, None] * np.ones((1, N))
    elif mode == "noise":
        # Fourier coefficients on the integer wave vectors m with |2 pi m/L| <= k_band, drawn in a
        # fixed order: the same seed gives the same physical field on every grid (N > 2 m_max).
        m_max = int(k_band * L / (2.0 * math.pi))
        ms = np.arange(-m_max, m_max + 1)
        MX, MY = np.meshgrid(ms, ms, indexing="ij")
        sel = (MX**2 + MY**2) * (2.0 * math.pi / L) ** 2 <= k_band**2
        sel &= (MX != 0) | (MY != 0)
        if 2 * m_max >= N:
            raise ValueError(f"scene.n_cells = {N} cannot represent the initial noise band |k| <= {k_band:.3g} "
                             f"(needs n_cells > {2 * m_max})")
        fields = []
        for _ in range(5):
            c = rng.standard_normal(int(sel.sum())) + 1j * rng.standard_normal(int(sel.sum()))
            spec = np.zeros((N, N), dtype=complex)
            spec[MX[sel] % N, MY[sel] % N] = c
            f = np.real(np.fft.ifft2(spec))
            fields.append(amp * f / max(float(np.std(f)), 1e-300))
        rho, theta, Pi, wx, wy = fields
    else:
        raise ValueError(f"initial.mode must be 'noise', 'transverse' or 'file' for scene hcs_2d, got {mode!r}")
    y = state_from_linear(x1H, m1, m2, rho, theta, Pi, (wx, wy))
    y[2:4] -= y[2:4].mean(axis=(1, 2), keepdims=True)  # zero total momentum
    return y


@dataclass(frozen=True)
class Box2DSetup:
    """What a validated ``hcs_2d`` case resolves to before anything is built (:func:`_setup`)."""

    mixture: object  # granhydro.kinetic.Mixture
    transport: object  # HCS transport coefficients (granhydro.kinetic.transport_coefficients)
    approximation: str
    k_perp: float  # transverse critical wavenumber k_perp_c [1/l] (nan if none)
    k_par: float  # longitudinal critical wavenumber k_par_c [1/l] (nan if none)
    k_max: float  # the larger finite one
    length: float  # box side L [mean free paths]
    n_cells: int  # cells per side
    warnings: list  # kinetic-theory warnings, as messages
    initial: dict  # the case's [initial] section
    run: dict  # the case's [run] section


def _setup(case: dict) -> Box2DSetup:
    scene, init, run = case["scene"], case.get("initial", {}), case.get("run", {})
    mix, tc, approximation, kin_warnings = hcs_reference(case)
    kc = critical_wavenumbers(tc)
    k_perp, k_par = float(kc.transverse), float(kc.longitudinal)
    ks = [k for k in (k_perp, k_par) if np.isfinite(k) and k > 0]
    if not ks:
        raise ValueError("the HCS of this mixture has no unstable band (zeta* <= 0?): nothing to simulate")
    L = float(scene.get("length", 0.0))
    if init.get("mode") == "file":
        L = states.check_length(init["path"], L)
    if L <= 0.0:
        L = float(scene.get("boxes", 4.0)) * 2.0 * math.pi / min(ks)
    N = int(scene.get("n_cells", 128))
    return Box2DSetup(mix, tc, approximation, k_perp, k_par, max(ks), L, N, kin_warnings, init, run)


def box_length(case: dict) -> float:
    """The box length L [mean free paths] the runner uses for a validated case (scene.length = 0: auto)."""
    return float(_setup(case).length)


def rk4_dt(eq: HCSBox2D, y: np.ndarray, cfl: float) -> float:
    """cfl * 2.78 / (kappa_max (4/dx^2 + 4/dy^2) + c sqrt(1/dx^2 + 1/dy^2) + zeta-like O(1))."""
    dx, dy = eq.spacing
    lam = (float(np.max(eq.diffusivities(y))) * (4 / dx**2 + 4 / dy**2)
           + eq.max_signal_speed(y) * math.hypot(1 / dx, 1 / dy) + 2.0 * float(eq.params[1]))
    return cfl * RK4_RADIUS / lam


def _adaptive_dt(eq, y: np.ndarray, cfl: float, dx: float, zH: float) -> float:
    """The adaptive IMEX step at state y: min(cfl dx/max(|w| + c_s), cfl/max local cooling rate, 0.2/zeta*_H)
    (the limits of :class:`granhydro.hydro.imex.IMEXSolver`)."""
    dt = min(cfl * dx / max(eq.max_signal_speed(y), 1e-300), 0.2 / zH)
    if hasattr(eq, "max_source_rate"):
        dt = min(dt, cfl / max(eq.max_source_rate(y), 1e-300))
    return dt if np.isfinite(dt) and dt > 0 else math.inf


def sample_count(span: float, interval: float, dt: float) -> int | None:
    """None if the sampling interval (t_end/run.n_samples) is at least half the step dt (it then costs at
    most twice the steps, and keeps the requested cadence for the collapse, where dt soon falls far below
    it); else the number of samples over ``span`` that keeps them one step apart (each sample time ends a
    step), >= 1."""
    if not (np.isfinite(dt) and dt > 0) or interval >= 0.5 * dt:
        return None
    return max(1, math.floor(span / dt * (1 + 1e-9)))


def run_box_2d(case: dict, out_dir=None, progress: bool = False, resume: runs.ResumePoint | None = None,
               extra_trackers=(), overwrite: bool = False) -> Box2DResult:
    """Run scene ``hcs_2d``; write fields.h5, summary.json and figures to out_dir (if given).

    Raises :class:`BlowUp` after writing summary.json (status "blow_up") and the figures of the
    frames stored so far; :class:`.runs.Interrupted` on Ctrl-C/SIGTERM (status "interrupted").
    ``resume`` continues from a stored frame (the multistep IMEX solver restarts with its
    one-step starter, so the result agrees with an uninterrupted run to the solver tolerance).
    An existing non-empty ``out_dir`` is refused (FileExistsError) unless ``overwrite`` or ``resume``.
    """
    clock = RunClock()  # every numba compilation of the run goes into the printed compile time
    runs.check_output_dir(out_dir, overwrite or resume is not None)
    su = _setup(case)
    mix, tc, approximation, k_perp, k_par, k_max = su.mixture, su.transport, su.approximation, su.k_perp, su.k_par, su.k_max
    L, N, kin_warnings, init, run = su.length, su.n_cells, su.warnings, su.initial, su.run
    dx = L / N
    disc = discretization_of(case)
    check_well_posed(dispersion_matrices(tc), dx, kin_warnings, discretization=disc)
    if k_max > 10.0 * math.pi / dx:
        raise ValueError(f"the linearised equations have growing modes up to beyond the grid scale for this mixture "
                         f"(k_perp_c = {k_perp:.3g}, k_par_c = {k_par:.3g} > 10 pi/dx = {10 * math.pi / dx:.3g}); "
                         f"{'; '.join(kin_warnings) or 'see granhydro dispersion'}")
    if math.pi / dx < 2.0 * k_max:
        raise ValueError(f"scene.n_cells = {N} is too small for this box: the grid Nyquist wavenumber pi/dx = "
                         f"{math.pi / dx:.3g} must exceed 2 max(k_perp_c, k_par_c) = {2 * k_max:.3g} "
                         f"(use n_cells >= {math.ceil(2 * k_max * L / math.pi)})")
    flux = str(case["scene"].get("flux", "auto"))
    solver = str(run.get("solver", DEFAULT_SOLVER[disc]))
    if solver not in SOLVERS_2D:
        raise ValueError(f"run.solver must be granhydro-imex, granhydro-rk4 or scipy for scene hcs_2d, got {solver!r}")
    stepper = solver_class(solver)
    if flux == "auto" and not stepper.live_parameters:
        flux = AUTO_UPWIND  # e.g. scipy: params frozen into the compiled trampoline, no switch possible
    bp = box_parameters_2d(mix, dx, dx, approximation=approximation, flux="central" if flux == "auto" else flux)
    eq = _equation(disc, bp, N, case)
    grid = compat.periodic_grid_2d((L, L), (N, N))
    mode = init.get("mode", "noise")
    rng = np.random.default_rng(int(init.get("seed", 0)))
    y0 = initial_state_2d(mode, init, bp, N, L, 2.0 * k_max, rng)
    y_initial = y0  # the run's own start (the sampling cadence is chosen from it, also on a resume)
    t_start = 0.0
    if resume is not None:
        y0, t_start = resume.start(y0)
    state = compat.state_collection(grid, y0, eq.labels)
    zH = bp.zeta_H
    t_end = float(run.get("t_end", 0.0))
    if t_end <= 0.0:
        t_end = float(case["scene"].get("efolds", 12.0)) * 2.0 / zH
    if mode == "file" and resume is None:  # a state file's tau starts the clock
        t_start = states.check_start(init["path"], t_end)
    n_samples = int(run.get("n_samples", 200))
    interval = t_end / n_samples
    cfl = float(run.get("cfl", 0.5))
    with np.errstate(invalid="ignore", divide="ignore"):  # an unphysical y0 is reported at tau = 0
        speed = eq.max_signal_speed(y0)
    speed = speed if np.isfinite(speed) and speed > 0 else 1.0
    if solver in ("granhydro-imex", "granhydro-spectral"):
        # every sample time ends a step (py-pde's controller stops the stepper there), so a sampling
        # interval below the step makes the sampling, not the CFL limit, set dt (issue 14: t_end = 1 with
        # the collapse case's n_samples = 600 took 600 steps of 1/600 instead of ~4 of the CFL step 0.24)
        with np.errstate(invalid="ignore", divide="ignore"):
            dt_cfl = float(run.get("dt", 0.0)) or _adaptive_dt(eq, y_initial, cfl, dx, zH)
        t_origin = t_start if resume is None or mode != "file" else states.check_start(init["path"], t_end)
        t_origin = 0.0 if mode != "file" else t_origin
        n_eff = sample_count(t_end - t_origin, interval, dt_cfl) if t_end > t_origin else None
        if n_eff is not None:  # (the cadence of the whole run, from its own start: a resume keeps it)
            frame_dt0 = t_end / max(int(case.get("output", {}).get("snapshots", 24)), 1)
            new = frame_dt0 / max(1, math.floor(frame_dt0 / dt_cfl)) if frame_dt0 >= dt_cfl else \
                (t_end - t_origin) / n_eff
            # (samples a divisor of the frame interval: py-pde fires a tracker up to half a step early when
            # the controller stops for another one, so incommensurate trackers would shift the samples)
            log.info("run.n_samples = %d would sample every %.3g, below the step %.3g: sampling every %.3g",
                     n_samples, interval, dt_cfl, new)
            interval = new

    def explicit_dt() -> float:  # RK4's diffusive/acoustic limit (interval if the state gives none)
        with np.errstate(invalid="ignore", divide="ignore"):
            dt = rk4_dt(eq, y0, cfl)
        return dt if np.isfinite(dt) and dt > 0 else interval

    steps = StepPlan(interval, {"explicit": explicit_dt, "implicit": lambda: min(cfl * dx / speed, 0.2 / zH)},
                     adaptive={"cfl": cfl, "dt_max": 0.2 / zH}, scipy=SCIPY_DEFAULTS)
    dt, solver_kwargs = stepper.plan(run, steps)

    m1, m2 = bp.params[2], bp.params[3]
    hist: dict = {"tau": [], "n1": [], "n2": [], "gx": [], "gy": [], "g_abs": []}
    if resume is not None and resume.history:
        keep = [i for i, t in enumerate(resume.history.get("tau", [])) if t < t_start - 1e-9 * max(1.0, t_start)]
        hist = {k: [v[i] for i in keep] for k, v in resume.history.items()}
    n_frames = int(case.get("output", {}).get("snapshots", 24))
    frame_dt = t_end / max(n_frames, 1)
    if frame_dt < interval:  # frames end steps as samples do: never more often than the samples
        frame_dt = interval
    hist_path = None if out_dir is None else pathlib.Path(out_dir) / "history.json"
    n_kept = len(hist["tau"])  # samples of a resumed run before its start
    written = [time.monotonic()]
    max_mach = float(case["scene"].get("max_mach", 0.0))
    min_cells = float(case["scene"].get("min_cluster_cells", MIN_CLUSTER_CELLS[disc]))
    persist = float(case["scene"].get("cluster_stop_persist", CLUSTER_STOP_PERSIST[disc]))
    below_since: list = []  # tau of the first sample of the current run of samples narrower than min_cells
    max_tail = float(case["scene"].get("max_spectral_tail", MAX_SPECTRAL_TAIL[disc]))
    max_kn = float(case["scene"].get("max_knudsen", 0.0))
    stopped: list = []  # (status, message) of a clean early stop
    last: list = []  # the latest checked state (for the figures after an early stop)

    switched: list = []  # tau of the central -> AUTO_UPWIND switch of scene.flux = "auto"
    wall: list = []  # perf_counter at the start of the timed stepping

    def record(st, t):
        y = np.asarray(st.data)
        hist["tau"].append(float(t))
        last[:] = [y.copy()]
        hist["n1"].append(float(y[0].sum() * dx * dx))
        hist["n2"].append(float(y[1].sum() * dx * dx))
        damp = math.exp(-0.5 * zH * t)
        hist["gx"].append(float(y[2].sum() * dx * dx * damp))
        hist["gy"].append(float(y[3].sum() * dx * dx * damp))
        hist["g_abs"].append(float(np.abs(y[2:4]).sum() * dx * dx * damp))
        diag = diagnostics_2d(y, m1, m2, bp.x_1H, dx)
        diag["stepping_s"] = time.perf_counter() - wall[0] if wall else 0.0  # wall time since the stepping began
        for key, val in diag.items():
            hist.setdefault(key, []).append(val)
        if flux == "auto" and not switched and disc == "finite_volume" and diag["mach_max"] > FLUX_SWITCH_MACH:
            eq.params[7] = FLUXES[AUTO_UPWIND]  # the compiled RHS reads params as data at every call
            switched.append(float(t))
            log.info("tau = %.4g: local Mach %.3g > %g, flux central -> %s", t, diag["mach_max"], FLUX_SWITCH_MACH,
                     AUTO_UPWIND)
        now = time.monotonic()
        # at every frame (resume), and also at the first sample after the start (a first result a step or
        # two after the compile) and every HISTORY_WRITE_S of wall time between frames (a resume drops the
        # samples after its frame)
        if hist_path is not None and (abs(t / frame_dt - round(t / frame_dt)) < 1e-6 or len(hist["tau"]) == n_kept + 2
                                      or now - written[0] >= HISTORY_WRITE_S):
            runs.write_json_atomic(hist_path, hist)
            written[0] = now
        narrow = min_cells > 0 and diag["density_contrast_max"] > 2.0 and diag["cluster_width_cells"] < min_cells
        if not narrow:
            below_since.clear()
        elif not below_since:
            below_since.append(float(t))
        if max_mach > 0 and diag["mach_max"] > max_mach:
            stopped.append(("stopped", f"stopped at tau = {t:.6g}: local Mach number |w|/(Theta T/X)^(1/2) = "
                                       f"{diag['mach_max']:.3g} > scene.max_mach = {max_mach:g}"))
        elif narrow and t - below_since[0] >= persist - 1e-9 * max(1.0, t):
            since = (f" (narrower than that since tau = {below_since[0]:.6g}, scene.cluster_stop_persist = {persist:g})"
                     if persist > 0 else "")
            stopped.append(("unresolved", f"stopped at tau = {t:.6g}: the densest cluster (peak n = {diag['n_max']:.3g} "
                                          f"n_H) is sigma = {diag['cluster_width_cells']:.3g} cells wide, below "
                                          f"scene.min_cluster_cells = {min_cells:g}{since}: the grid no longer resolves "
                                          f"the collapse (refine scene.n_cells to follow it further)"))
        elif max_tail > 0 and diag["spectral_tail"] > max_tail:
            stopped.append(("unresolved", f"stopped at tau = {t:.6g}: the outer fifth of the Fourier band holds "
                                          f"{diag['spectral_tail']:.3g} of the power of ln n~ (peak n = "
                                          f"{diag['n_max']:.3g} n_H), above scene.max_spectral_tail = {max_tail:g}: "
                                          f"the grid no longer resolves the collapse (refine scene.n_cells to "
                                          f"follow it further)"))
        elif max_kn > 0 and diag["knudsen_max"] > max_kn:
            stopped.append(("knudsen", f"stopped at tau = {t:.6g}: local Knudsen number l |grad ln n| = "
                                       f"{diag['knudsen_max']:.3g} > scene.max_knudsen = {max_kn:g} (l = 1/n~ mean free "
                                       f"paths): Navier-Stokes hydrodynamics no longer applies there"))
        if stopped:
            raise compat.FinishedSimulation(stopped[0][1])

    trackers = [BlowUpTracker(FIELDS_2D, dx, interval), compat.callback_tracker(record, interval), *extra_trackers]
    out = None
    if out_dir is not None:
        out = pathlib.Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        meta = {"case": json.dumps(case), "parameters": json.dumps({
            "length": L, "n_cells": N, "dx": dx, "solver": solver, "zeta_H": zH, "x_1H": bp.x_1H,
            "k_perp_c": k_perp, "k_par_c": k_par, "fields": list(eq.labels), "py_pde": compat.PDE_VERSION,
            "units": "s in l = v0H/nu0H, tau in 1/nu0H; n_i/n_H, g = rho w/(n_H (m1+m2) v0H), T/T_H"})}
        if resume is None:
            (out / "fields.h5").unlink(missing_ok=True)
        else:  # the frame at t_start is written again by the storage tracker
            compat.drop_frames_from(out / "fields.h5", t_start)
        trackers.append(compat.file_storage(out / "fields.h5", meta, append=resume is not None).tracker(frame_dt))
        runs.start_record(out, case, resumed_from=None if resume is None else t_start)
    if progress:
        trackers.append(compat.progress_tracker(interval))

    clock.warm_up_start()  # compile (or load from the disk cache) outside the timed stepping
    eq.warm_up(state)  # the discretization's compiled entry points, then the solver's own
    stepper.warm_up(eq, state)
    clock.warm_up_end()
    status, message, info, final_state = "ok", "", {}, state
    clock.stepping_start()
    wall[:] = [time.perf_counter()]
    try:
        with runs.interrupt_guard() as stop:
            trackers.append(InterruptTracker(stop, interval))
            final_state, info = solve(eq, state, t_end, solver=solver, dt=dt, trackers=trackers, t_start=t_start,
                                      stop=stop, **solver_kwargs)
    except BlowUp as exc:
        status, message = "blow_up", str(exc)
        info = dict(getattr(eq, "diagnostics", {}))
    clock.stepping_end()
    compile_s, stepping_s = clock.compile_s, clock.stepping_s
    if stopped:
        status, message = stopped[0]
    elif status == "ok" and compat.was_interrupted(info):
        t_reached = hist["tau"][-1] if hist["tau"] else t_start
        status = "interrupted"
        message = (f"interrupted at tau = {t_reached:.6g}; continue with granhydro run --resume {out_dir}")
    # py-pde evolves a copy of ``state``: the final state is what solve returns (or, after a
    # blow-up, the last state that passed the checks)
    final = np.array(final_state.data) if status != "blow_up" else (last[0] if last else np.array(state.data))
    summary = _summary(case, mix, approximation, L, N, dx, solver, dt, t_end, info, compile_s, stepping_s,
                       hist, zH, k_perp, k_par, kin_warnings, status, message,
                       flux_switch_tau=switched[0] if switched else None, sample_interval=interval)
    summary["resumed_from_tau"] = None if resume is None else t_start  # as hcs_1d's summary.json
    summary["numba_compile_s"] = clock.numba_compile_s
    if out is not None:
        if hist_path is not None:  # every sample, also those after the last frame (an early stop ends between frames)
            runs.write_json_atomic(hist_path, hist)
        runs.write_json_atomic(out / "summary.json", summary)
        runs.finish_record(out, case, status, message, hist["tau"][-1] if hist["tau"] else t_start)
        if case.get("output", {}).get("figures", True) and hist["tau"]:
            from .figures_2d import plot_history, plot_snapshots
            plot_snapshots(out / "fields.h5", out / "snapshots.png", m1, m2, dx,
                           final=(hist["tau"][-1], last[0]) if last else None,
                           shared=bool(case.get("output", {}).get("shared_colour_scale", False)))
            plot_history(hist, zH, out / "history.png")
        if (out / "fields.h5").is_file():  # ParaView/VisIt/meshio open fields.xdmf (granhydro.hydro.xdmf)
            xdmf.try_write(xdmf.write_run_xdmf, out)
    if status == "blow_up":
        raise BlowUp(message)
    if status == "interrupted":
        raise runs.Interrupted(message)
    return Box2DResult(summary=summary, history=hist, final_state=final)


def _equation(disc: str, bp, N: int, case: dict):
    """The PDE object of the chosen discretization (finite volume: HCSBox2D; spectral: SpectralBox)."""
    if disc != "spectral":
        return HCSBox2D(bp)
    from ..spectral import SpectralBox
    from ..spectral.stepping_log import LogSpectralBox

    scheme = str(case.get("run", {}).get("scheme", "sbdf2"))
    if variables_of(case) != "log":
        return SpectralBox(bp, (N, N), scheme=scheme, dealias=str(case["scene"].get("dealias", "2/3")))
    filt = spectral_filter_of(case)
    # the Hou-Li filter replaces the 2/3 truncation (full band); the exponential ones sit on top of it
    dealias = str(case["scene"].get("dealias", "none" if filt == "hou-li" else "2/3"))
    return LogSpectralBox(bp, (N, N), scheme=scheme, dealias=dealias, spectral_filter=filt)


def spectral_filter_of(case: dict) -> str:
    """scene.spectral_filter of a log-variable spectral case (absent: DEFAULT_SPECTRAL_FILTER)."""
    return str(case["scene"].get("spectral_filter", DEFAULT_SPECTRAL_FILTER))


def _summary(case, mix, approximation, L, N, dx, solver, dt, t_end, info, compile_s, stepping_s, hist, zH,
             k_perp, k_par, kin_warnings, status, message, flux_switch_tau=None, sample_interval=None) -> dict:
    n1, n2 = np.array(hist["n1"]), np.array(hist["n2"])
    g = np.array([hist["gx"], hist["gy"]])
    sinfo = info.get("solver", {}) if info else {}
    steps = int(sinfo.get("steps", 0))
    cons = {}
    if n1.size:
        gabs = max(max(hist["g_abs"]), 1e-300)
        cons = {"n1_max_relative_drift": runs.relative_drift(n1, n1[0] + n2[0]),
                "n2_max_relative_drift": runs.relative_drift(n2, n1[0] + n2[0]),
                "momentum_max_drift": float(np.max(np.abs(g - g[:, :1]))),
                "momentum_max_drift_relative_to_L1": float(np.max(np.abs(g - g[:, :1])) / gabs),
                "note": "momentum as int g d^2s * exp(-zeta_H tau/2) (Eq. 2.10 scaled), relative to max int |g|"}
    keys = ("kinetic_energy", "kinetic_energy_longitudinal", "kinetic_energy_transverse", "vorticity_rms",
            "vorticity_max", "density_contrast_max", "density_contrast_rms", "x1_rms", "n_min", "T_min", "T_max", "mach_max",
            "n_max", "T_mean", "w_rms", "cluster_width_cells", "knudsen_max", "spectral_tail", "x1_mean", "x1_dense", "dense_fraction",
            "x1_n_correlation", "stepping_s")
    last = {k: hist[k][-1] for k in ("x1_mean", "x1_dense", "dense_fraction", "x1_n_correlation", "n_max")
            if hist.get(k)}
    return {
        "scene": "hcs_2d", "status": status, "message": message, "mixture": mix.as_dict(),
        "approximation": approximation,
        "grid": {"length": L, "n_cells": [N, N], "dx": dx, "k_perp_c_L_over_2pi": k_perp * L / (2 * math.pi),
                 "k_par_c_L_over_2pi": k_par * L / (2 * math.pi)},
        "run": {"solver": solver, "dt": sinfo.get("dt", dt), "t_end": t_end, "steps": steps,
                "sample_interval": sample_interval, "vorticity_derivative": "spectral",
                "dt_adaptive": bool(sinfo.get("dt_adaptive", False)), "kappa": sinfo.get("kappa"),
                "discretization": discretization_of(case), "rejected_steps": int(sinfo.get("rejected_steps", 0)),
                **({k: sinfo[k] for k in ("scheme", "dealias", "spectral_filter", "sigma") if k in sinfo} if "dealias" in sinfo else {}),
                **({"variables": variables_of(case)} if discretization_of(case) == "spectral" else {})},
        "compile_time_s": compile_s, "stepping_time_s": stepping_s,
        "stepping_time_per_cell_step_s": stepping_s / max(steps * N * N, 1),
        "conservation": cons,
        "t_reached": hist["tau"][-1] if hist["tau"] else None, "flux": (str(case["scene"].get("flux", "auto"))
                                                                if discretization_of(case) == "finite_volume" else None),
        "flux_switch_tau": flux_switch_tau,
        "peak_density": max(hist["n_max"]) if hist.get("n_max") else None,
        "species_in_clusters": {**last, "note": "x1_dense = sum n1/sum n over cells with n > 2<n> (final state)"},
        "history": {"tau": hist["tau"], **{k: hist.get(k, []) for k in keys}},
        "zeta_star_H": zH, "k_critical": {"transverse": k_perp, "longitudinal": k_par}, "warnings": kin_warnings,
        "units": "s in l = v0H/nu0H, tau in 1/nu0H; energies per unit area in n_H (m1+m2) v0H^2",
    }
