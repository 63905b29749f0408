r"""Time stepping of the pseudo-spectral boxes and their py-pde PDE (the solver "granhydro-spectral"
that drives them: :mod:`..solvers.spectral`).

Split d_tau U = L U + N(U), N = rate(U) - L U, per Fourier mode; L is the HCS linearisation
(:func:`.equations.linear_operator`: diffusion *and* the linear coupling -- sound, cooling,
composition -- of Eq. 8.28, a 5 x 5 matrix per wave vector), so that near the HCS the explicit
part N is quadratic in the perturbation and carries no stiffness.

Schemes (``scheme``):

* "etdrk4" (default in 1D): exponential time differencing RK4 (Cox & Matthews 2002) in Kassam &
  Trefethen's form; the matrix functions e^{L h}, phi_1..phi_3(L h) per wavenumber from one
  exponential of the augmented block matrix [[L h, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], 0]
  (Sidje 1998; Al-Mohy & Higham 2011), whose first block row is [e^{Lh}, phi_1, phi_2, phi_3].
  A linear mode is propagated exactly (its growth error is the nonlinear remainder only);
  fourth order in the nonlinear part; four rate evaluations per step.
* "sbdf2" (default in 2D): variable-step IMEX BDF2 (as :mod:`..imex`, with the matrix L instead of
  a scalar diffusivity) plus a stabilising diagonal diffusion sigma_f |k|^2, sigma_f = bound of
  the row's local diffusivity over the state minus its HCS value (:func:`..finite_volume.
  equations_2d.reference_diffusivities`): voids (n~ < 1) are stiffer than the HCS, and SBDF2 is
  stable in the stiff limit only if the implicit diffusivity is >= 3/4 of the true one.  One
  rate evaluation per step; (a0 I - dt L)^-1 per wavenumber recomputed only when dt or sigma
  changes.

Adaptive dt (``cfl`` > 0): at every output interval dt = min(dt_max, cfl min(dx, dy)/max(|w| + c_s))
(c_s the adiabatic sound speed), rounded so that a whole number of steps fills the interval.

Positivity (``positivity_floor``, default 1e-3): after each output interval, cells where n_i or
T~ fell below the floor times the row's mean are lifted to it, the species rows conservatively
(the lifted amount taken from the other cells in proportion to their excess), so species numbers
stay conserved to round-off; the solver info counts the cells touched (``limited_cells``).
Measured: this does not carry the 2D cluster run past tau ~ 52.5 (256^2, Fig. 7 mixture); neither
did 3/2 padding, no dealiasing, a Hou-Li filter, spectral vanishing viscosity or a smaller CFL
(README fragment of issue 11).
"""

from __future__ import annotations

import functools
import logging
import math

import numpy as np
import scipy.linalg

from .. import _pde_compat as compat
from ..boxes import Box2DParameters, field_names
from ..solvers.spectral import SIGMA_MARGIN, SpectralSolver, positivity_limit  # noqa: F401  (moved; old imports)
from . import _kernels as K
from .equations import dealias_mask, hcs_linear_coefficients, linear_operator, padded_shape, rhs_numpy, wavenumbers

__all__ = ["SCHEMES", "SpectralCore", "SpectralBox", "phi_functions"]

log = logging.getLogger(__name__)

SCHEMES = ("etdrk4", "sbdf2")


def _phi_scalar(z: np.ndarray, p: int) -> list[np.ndarray]:
    """[e^z, phi_1(z), ..., phi_p(z)], phi_j(z) = (e^z - sum_{m<j} z^m/m!)/z^j, Taylor series for |z| < 1."""
    z = np.asarray(z, dtype=complex)
    out = [np.exp(z)]
    small = np.abs(z) < 1.0
    zs = np.where(small, z, 0.0)
    zb = np.where(small, 1.0, z)
    for j in range(1, p + 1):
        series = np.zeros_like(z)
        term = np.full_like(z, 1.0 / math.factorial(j))
        for m in range(25):  # sum_m z^m/(m + j)!
            series += term
            term = term * zs / (m + j + 1)
        direct = (np.exp(zb) - sum(zb**m / math.factorial(m) for m in range(j))) / zb**j
        out.append(np.where(small, series, direct))
    return out


def phi_functions(A: np.ndarray, p: int = 3) -> list[np.ndarray]:
    """[e^A, phi_1(A), ..., phi_p(A)] for a batch of square matrices A (..., n, n).

    By eigendecomposition A = V diag(lambda) V^-1 where V is well conditioned (cond < 1e6); else
    (near an exceptional point, where two branches merge) from one exponential of the augmented
    matrix [[A, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], 0] (Sidje 1998; Al-Mohy & Higham 2011)."""
    shape = A.shape
    n = shape[-1]
    A2 = A.reshape(-1, n, n)
    lam, V = np.linalg.eig(A2)
    cond = np.linalg.cond(V)
    good = np.isfinite(cond) & (cond < 1e6)
    out = [np.empty(A2.shape, dtype=complex) for _ in range(p + 1)]
    if good.any():
        Vg, Vi = V[good], np.linalg.inv(V[good])
        for b, ph in enumerate(_phi_scalar(lam[good], p)):
            out[b][good] = (Vg * ph[:, None, :]) @ Vi
    if (~good).any():
        bad = A2[~good]
        W = np.zeros((bad.shape[0], (p + 1) * n, (p + 1) * n), dtype=complex)
        W[:, :n, :n] = bad
        eye = np.eye(n)
        for b in range(p):
            W[:, b * n:(b + 1) * n, (b + 1) * n:(b + 2) * n] = eye
        E = scipy.linalg.expm(W)
        for b in range(p + 1):
            out[b][~good] = E[:, :n, b * n:(b + 1) * n]
    return [np.ascontiguousarray(o.reshape(shape)) for o in out]


def _compiled_rate_1d(y: np.ndarray, bp1, rhs_hat=K.rhs_hat) -> np.ndarray:
    """The compiled rate (no dealiasing) of a 1D state (5, N) in physical space (for the linearisation);
    ``rhs_hat`` is the rate of the rows (``_kernels.rhs_hat``, or ``_kernels_log.rhs_hat_log`` for log rows)."""
    N = y.shape[1]
    dx = float(bp1.params[0])
    kx, ky = wavenumbers(N, dx), wavenumbers(1, dx, real=True)
    params = np.ascontiguousarray(np.append(bp1.params[:6], dx))
    coefs = np.ascontiguousarray(bp1.table.coefficients)
    U = K.to_hat(np.ascontiguousarray(y[:, :, None]))
    return K.to_phys(rhs_hat(U, kx, ky, params, coefs, N, 1), N, 1)[:, :, 0]


class SpectralCore:
    """The compiled pseudo-spectral rate and its steppers on a (Nx, Ny) grid (Ny = 1: a 1D box)."""

    def __init__(self, bp: Box2DParameters, shape: tuple[int, int], *, scheme: str = "etdrk4",
                 dealias: str = "2/3", linear: bool = True):
        if scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {', '.join(SCHEMES)}, got {scheme!r}")
        self.bp, self.scheme, self.dealias = bp, scheme, dealias
        self.Nx, self.Ny = int(shape[0]), int(shape[1])
        dx, dy = float(bp.params[0]), float(bp.params[6])
        self.spacing = (dx, dy)
        self.params = np.ascontiguousarray(bp.params, dtype=float)
        self.coefs = np.ascontiguousarray(bp.table.coefficients, dtype=float)
        self.kx, self.ky = wavenumbers(self.Nx, dx), wavenumbers(self.Ny, dy, real=True)
        self.Mx, self.My = padded_shape((self.Nx, self.Ny), dealias)
        Lx, Ly = self.Nx * dx, self.Ny * dy
        self.kxf, self.kyf = wavenumbers(self.Mx, Lx / self.Mx), wavenumbers(self.My, Ly / self.My, real=True)
        self.mask = np.ascontiguousarray(dealias_mask((self.Nx, self.Ny), dealias))
        self.linear = bool(linear)
        self.k2 = np.add.outer(self.kx**2, self.ky**2)
        self.sigma = np.zeros(5)
        self._Lop = None  # L_HCS (plus the stabilising diffusion of set_sigma), see Lop
        self._ops_key = None
        self._hist = None  # SBDF2: (U_prev, N_prev, dt_prev)
        self.n_rate = 0

    # -- the HCS linear operator (built on first use: its linearisation calls the compiled rate, so
    #    warm_up builds it, inside the timed compile) -------------------------------------------
    @functools.cached_property
    def coeffs(self):
        """(A0, A1, A2) of the HCS linearisation (:func:`.equations.hcs_linear_coefficients` of the
        compiled rate), or None for a core without linear operator."""
        return hcs_linear_coefficients(self.bp, rate=_compiled_rate_1d) if self.linear else None

    @functools.cached_property
    def LH(self) -> np.ndarray:
        """L_HCS(k) per wave vector, shape (Nx, Ny//2 + 1, 5, 5) complex (zero without linear operator)."""
        if self.coeffs is None:
            return np.ascontiguousarray(np.zeros((self.Nx, self.ky.size, 5, 5), complex))
        return np.ascontiguousarray(linear_operator(self.coeffs, self.kx, self.ky))

    @property
    def Lop(self) -> np.ndarray:
        """The implicit/exponential operator: L_HCS - diag(sigma) |k|^2 (:meth:`set_sigma`)."""
        return self.LH if self._Lop is None else self._Lop

    @Lop.setter
    def Lop(self, value: np.ndarray) -> None:
        self._Lop = value

    # -- transforms -----------------------------------------------------------------------------
    def hat(self, y5: np.ndarray) -> np.ndarray:
        return K.to_hat(np.ascontiguousarray(y5, dtype=float)) * self.mask[None]

    def phys(self, U: np.ndarray) -> np.ndarray:
        return K.to_phys(np.ascontiguousarray(U), self.Nx, self.Ny)

    def rate(self, U: np.ndarray) -> np.ndarray:
        return K.rate_hat(U, self.kx, self.ky, self.kxf, self.kyf, self.mask, self.params, self.coefs,
                          self.Nx, self.Ny, self.Mx, self.My)

    def warm_up(self) -> None:
        """Call the compiled entry points of this core's scheme once on a tiny grid (compilation outside
        the timed stepping).  Only this scheme: the other one's stepper is never called in a run, and
        compiling it cost ~20 % of a first spectral run (measured, empty numba cache)."""
        tiny = SpectralCore(self.bp, (4, 4 if self.Ny > 1 else 1), scheme=self.scheme, dealias=self.dealias,
                            linear=False)
        y = np.zeros((5, tiny.Nx, tiny.Ny))
        y[0], y[1], y[4] = self.bp.x_1H, 1.0 - self.bp.x_1H, 1.0
        U = tiny.hat(y)
        tiny.phys(U)
        tiny.advance(U, 1e-3, 2)
        self.LH  # noqa: B018 - the linearisation: compiled rate on an 8-cell box (types as above: no new compile)

    # -- stepping -------------------------------------------------------------------------------
    def reset(self) -> None:
        self._hist = None
        self._ops_key = None

    def set_sigma(self, sigma) -> None:
        """Stabilising extra diffusivity per row (SBDF2): L = L_HCS - diag(sigma) |k|^2."""
        sigma = np.maximum(np.asarray(sigma, dtype=float), 0.0)
        if np.array_equal(sigma, self.sigma):
            return
        self.sigma = sigma
        extra = np.zeros(self.LH.shape)
        idx = np.arange(5)
        extra[..., idx, idx] = -self.k2[..., None] * sigma
        self.Lop = np.ascontiguousarray(self.LH + extra)
        self._ops_key = None

    def _etd_ops(self, dt):
        key = ("etd", dt)
        if self._ops_key != key:
            E, p1, p2, p3 = phi_functions(self.Lop * dt)
            E2, q1 = phi_functions(self.Lop * (0.5 * dt), p=1)
            self._ops = (E, E2, 0.5 * dt * q1, dt * (p1 - 3 * p2 + 4 * p3), dt * (p2 - 2 * p3), dt * (4 * p3 - p2))
            self._ops = np.ascontiguousarray(np.array(self._ops))
            self._ops_key = key
        return self._ops

    def _bdf_inv(self, a0, dt):
        key = ("bdf", a0, dt)
        cache = getattr(self, "_inv_cache", {})
        if key not in cache:
            if len(cache) > 4:
                cache.clear()
            cache[key] = np.ascontiguousarray(np.linalg.inv(a0 * np.eye(5) - dt * self.Lop))
            self._inv_cache = cache
        return cache[key]

    def advance(self, U: np.ndarray, dt: float, steps: int) -> np.ndarray:
        """``steps`` steps of size dt from spectrum U (not modified)."""
        U = np.ascontiguousarray(U)
        last = getattr(self, "_dt_last", None)
        if last is not None and abs(dt - last) <= 1e-10 * last:
            dt = last  # the same step up to the round-off of t_end - t_start: keep the propagators
        self._dt_last = dt
        if self.scheme == "etdrk4":
            self.n_rate += 4 * steps
            return K.etdrk4_steps(U, self._etd_ops(dt), self.Lop, self.kx, self.ky, self.kxf, self.kyf, self.mask,
                                  self.params, self.coefs, self.Nx, self.Ny, self.Mx, self.My, int(steps))
        # the k = 0 modes of g obey d G/d tau = (zeta*_H/2) G exactly (Eq. 2.10; no flux): propagate
        # them exactly, so that int g e^{-zeta_H tau/2} is conserved to round-off (BDF2 would be O(dt^2))
        G_exact = U[2:4, 0, 0] * math.exp(0.5 * float(self.params[1]) * dt * steps)
        U = self._sbdf2(U, dt, steps)
        U[2:4, 0, 0] = G_exact
        return U

    def _sbdf2(self, U: np.ndarray, dt: float, steps: int) -> np.ndarray:
        if self._ops_key != ("bdf-L",):  # L changed: history of N = rate - L U is stale
            self._hist, self._inv_cache, self._ops_key = None, {}, ("bdf-L",)
        self.n_rate += steps
        if self._hist is None:  # start (no history): IMEX Crank-Nicolson/Heun, second order
            Nu = self.rate(U) - K._mv(self.Lop, U)
            Us = K._mv(self._bdf_inv(1.0, dt), U + dt * Nu)
            Ns = self.rate(Us) - K._mv(self.Lop, Us)
            self.n_rate += 1
            Unew = K._mv(self._bdf_inv(1.0, 0.5 * dt), U + 0.5 * dt * (Nu + Ns) + 0.5 * dt * K._mv(self.Lop, U))
            self._hist = (U, Nu, dt)
            U, steps = Unew, steps - 1
            if steps == 0:
                return U
        Up, Np, dtp = self._hist
        w = dt / dtp
        if abs(w - 1.0) > 1e-12:  # one variable-step step, then constant steps
            a0, a1, a2 = (1 + 2 * w) / (1 + w), 1 + w, w * w / (1 + w)
            U, Up, Np = K.sbdf2_steps(U, Up, Np, self._bdf_inv(a0, dt), self.Lop, a1, a2, w, dt, self.kx, self.ky,
                                      self.kxf, self.kyf, self.mask, self.params, self.coefs, self.Nx, self.Ny,
                                      self.Mx, self.My, 1)
            steps -= 1
        if steps > 0:
            U, Up, Np = K.sbdf2_steps(U, Up, Np, self._bdf_inv(1.5, dt), self.Lop, 2.0, 0.5, 1.0, dt, self.kx,
                                      self.ky, self.kxf, self.kyf, self.mask, self.params, self.coefs, self.Nx,
                                      self.Ny, self.Mx, self.My, int(steps))
        self._hist = (Up, Np, dt)
        return U


class SpectralBox(compat.KernelPDE):
    """The pseudo-spectral box as a py-pde PDE (state rows as the finite-volume boxes'); its only
    solver is "granhydro-spectral".  ``evolution_rate`` is the numpy reference (:func:`rhs_numpy`)."""

    check_implementation = False
    core_class = SpectralCore  # the rows' compiled core (the log box sets LogSpectralCore)

    def __init__(self, bp: Box2DParameters, shape: tuple[int, int], transverse: bool = True, *,
                 scheme: str = "etdrk4", dealias: str = "2/3", **core_options):
        super().__init__()
        self.box = bp
        self.one_d = int(shape[1]) == 1
        self.transverse = bool(transverse) or not self.one_d
        self.labels = field_names(self.transverse)
        self.params = np.ascontiguousarray(bp.params, dtype=float)
        self.coefs = np.ascontiguousarray(bp.table.coefficients, dtype=float)
        self.spacing = (float(self.params[0]), float(self.params[6]))
        self.core = self.core_class(bp, shape, scheme=scheme, dealias=dealias, **core_options)
        self.diagnostics: dict = {}

    def evolution_rate(self, state, t: float = 0.0):
        rate = state.copy()
        rate.data[...] = rhs_numpy(np.asarray(state.data), self.box.box if self.one_d else self.box)
        return rate

    def warm_up(self, state) -> None:
        self.core.warm_up()  # every compiled entry point, on a tiny grid

    def to5(self, y: np.ndarray) -> np.ndarray:
        """State rows as the kernel's (5, Nx, Ny) (1D: Ny = 1; gy = 0 if not transverse)."""
        if not self.one_d:
            return np.asarray(y, dtype=float)
        full = np.zeros((5, y.shape[-1], 1))
        rows = [0, 1, 2, 3, 4] if self.transverse else [0, 1, 2, 4]
        full[rows, :, 0] = y
        return full

    def from5(self, y5: np.ndarray) -> np.ndarray:
        if not self.one_d:
            return y5
        rows = [0, 1, 2, 3, 4] if self.transverse else [0, 1, 2, 4]
        return y5[rows, :, 0]

    def max_signal_speed(self, y5: np.ndarray) -> float:
        m1, m2, d = self.params[2], self.params[3], self.params[4]
        rho = m1 * y5[0] + m2 * y5[1]
        X = rho / (y5[0] + y5[1])
        cs = np.sqrt((d + 2.0) / d * 0.5 * m1 * m2 * np.maximum(y5[4], 0.0) / X)
        return float(np.max(np.hypot(y5[2], y5[3]) / rho + cs))
