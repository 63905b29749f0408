r"""The pseudo-spectral box in logarithmic rows (``scene.variables = "log"``): core and py-pde PDE.

:class:`LogSpectralCore` is :class:`.stepping.SpectralCore` with the rows z = (ln n~, x_1, w_x, w_y,
ln T~) of :mod:`.equations_log`: the same split d_tau Z = L_z Z + N(Z) per Fourier mode, L_z the HCS
linearisation of the log rate (the conservative one conjugated by the Jacobian of the change of
rows: the same eigenvalues, Eqs. 8.28 and 8.20), the same SBDF2 (with the same stabilising
diffusion sigma, bounds per row from :func:`..finite_volume.equations_2d.reference_diffusivities`:
n -> ln n, x_1; g -> w; T -> ln T) and ETDRK4 schemes, the same CFL rule and dealiasing, and the
same solver "granhydro-spectral" (:class:`.stepping.SpectralSolver`), which needs no change: it
moves a physical state through ``core.hat`` (here: conservative rows -> log rows -> masked
spectrum) and ``core.phys`` (back), and the core keeps its log spectrum between output intervals
(``hat`` of the state ``phys`` just returned gives back that spectrum, not a re-projection), so a
run is the same whatever the output interval.

Step size: the CFL rule of the conservative box (dt = cfl h/max(|w| + c_s), re-chosen every output
interval) plus a rate rule, dt <= cfl RATE_LIMIT/r with r the largest |d ln n~/d tau|, |d ln T~/d tau|
over the cells in the previous interval: ln n~ and ln T~ change by at most cfl RATE_LIMIT per step.
Through the smooth phase r is small and the CFL rule decides; in the collapse ln n~ at the cluster
changes faster than sound crosses a cell and the rate rule takes over (measured in
benchmarks/spectral_log.json).

Filter (``spectral_filter``, ``scene.spectral_filter``; :func:`.equations.filter_transfer`): the
state spectrum is multiplied by sigma(m) after every step (inside the compiled steppers, and after
the SBDF2 start step), "none" by default.  Measured on the early-collapsing seed-13 state (issue 14
section 2, benchmarks/cluster_sensitivity.json keys ``spectral_filter``, ``spectral_filter_smooth``):
"exp16" on top of the 2/3 rule stops the 256^2 runaway but leaves the peak density 13 % off over
tau = 48-52; "hou-li" on the full band helps 128^2 and not 256^2 (docs/guide/spectral-box.md).
"hyper16"/"hyper36" are no per-step filter: a damping rate -nu(m) (:func:`.equations.damping_rate`)
on the diagonal of the linear operator, integrated by the scheme, so the damping per unit time does
not depend on the step (benchmarks/cluster_sensitivity.json key ``spectral_damping``: 256^2 hyper16
at cfl 0.25 and 0.125 agree to 2 % in peak n over tau = 48-51, 4 % over 48-52).

What changes: n~ and T~ are e^{z}, positive by construction; int n~_i and int g are conserved only
to the truncation error (the log rows are not densities); the exact propagation of the k = 0 mode
of g (conservative core) has no counterpart, the mean of w is not the total momentum.
"""

from __future__ import annotations

import numpy as np

from ..boxes import Box2DParameters
from . import _kernels as K
from . import _kernels_log as KL
from .equations import damping_rate, filter_transfer, linear_operator
from .equations_log import from_log, hcs_linear_coefficients_log, to_log
from .stepping import SCHEMES, SpectralBox, SpectralCore, _compiled_rate_1d

__all__ = ["LogSpectralCore", "LogSpectralBox"]

MAX_SPEED = 1e3  # cap of the CFL signal speed [v0H]; sound speeds of the collapse runs stay below ~5
# dt <= cfl RATE_LIMIT / max|d ln n, ln T / d tau|: at cfl = 0.5, ln n, ln T change <= 0.025 per step.  0.1 until
# issue 14's checks: the 256^2 hyper16 run of the early-collapsing seed-13 state from tau = 44 was then 22 % off
# the 384^2 reference over tau = 48-52 at cfl 0.5 and 5.7 % at cfl 0.25; with 0.05 it is 5.6 % at cfl 0.5, in
# 1308 steps against 1428 (the collapse is rate-limited; the smooth phase keeps its CFL steps)
# (benchmarks/cluster_defaults.json, docs/guide/cluster-regime.md)
RATE_LIMIT = 0.05


def _compiled_rate_log_1d(z: np.ndarray, bp1) -> np.ndarray:
    """The compiled log rate (no dealiasing) of 1D log rows (5, N) in physical space (for the linearisation)."""
    return _compiled_rate_1d(z, bp1, rhs_hat=KL.rhs_hat_log)


class LogSpectralCore(SpectralCore):
    """:class:`SpectralCore` in the log rows (module docstring).  ``hat``/``phys`` map conservative
    physical rows (n1, n2, gx, gy, T) to the core's state spectrum and back, as for the conservative
    core; ``hat_log``/``phys_log`` are the plain transforms of log rows."""

    variables = "log"

    def __init__(self, bp: Box2DParameters, shape: tuple[int, int], *, scheme: str = "etdrk4",
                 dealias: str = "2/3", linear: bool = True, spectral_filter: str = "none"):
        super().__init__(bp, shape, scheme=scheme, dealias=dealias, linear=False)
        self.spectral_filter = spectral_filter
        self.filt = np.ascontiguousarray(filter_transfer((self.Nx, self.Ny), spectral_filter))
        self.m1, self.m2 = float(self.params[2]), float(self.params[3])
        if linear:
            self.coeffs = hcs_linear_coefficients_log(bp, rate=_compiled_rate_log_1d)
            self.LH = np.ascontiguousarray(linear_operator(self.coeffs, self.kx, self.ky))
            self.Lop = self.LH
        # hyperviscous damping ("hyper16"/"hyper36"): -nu on the diagonal of the linear operator,
        # integrated by the scheme (the kernels take nu to keep it out of the explicit part)
        self.nu = np.ascontiguousarray(damping_rate((self.Nx, self.Ny), spectral_filter, self.spacing))
        if np.any(self.nu):
            LH = np.array(self.LH, copy=True)
            idx = np.arange(5)
            LH[..., idx, idx] -= self.nu[..., None]
            self.LH = np.ascontiguousarray(LH)
            self.Lop = self.LH
        self._last = None  # (conservative rows returned by phys, the spectrum they came from)
        self.change_rate = 0.0  # max |d ln n/d tau|, |d ln T/d tau| over the cells in the last advance

    # -- transforms -----------------------------------------------------------------------------
    def hat_log(self, z5: np.ndarray) -> np.ndarray:
        return K.to_hat(np.ascontiguousarray(z5, dtype=float)) * self.mask[None]

    def phys_log(self, U: np.ndarray) -> np.ndarray:
        return K.to_phys(np.ascontiguousarray(U), self.Nx, self.Ny)

    def hat(self, y5: np.ndarray) -> np.ndarray:
        """Spectrum of the log rows of the conservative rows y5; the cached spectrum when y5 is what
        :meth:`phys` last returned (unchanged since)."""
        if self._last is not None and self._last[0].shape == y5.shape and np.array_equal(self._last[0], y5):
            return self._last[1].copy()
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.hat_log(to_log(np.asarray(y5, dtype=float), self.m1, self.m2))

    def phys(self, U: np.ndarray) -> np.ndarray:
        y = from_log(self.phys_log(U), self.m1, self.m2)
        self._last = (y.copy(), np.array(U, copy=True))
        return y

    def rate(self, U: np.ndarray) -> np.ndarray:
        return KL.rate_hat_log(U, self.kx, self.ky, self.kxf, self.kyf, self.mask, self.params, self.coefs,
                               self.Nx, self.Ny, self.Mx, self.My)

    def warm_up(self) -> None:
        """Call every compiled entry point once on a tiny grid (compilation outside timed stepping)."""
        tiny = LogSpectralCore(self.bp, (4, 4 if self.Ny > 1 else 1), scheme=self.scheme, dealias=self.dealias,
                               linear=False, spectral_filter=self.spectral_filter)
        y = np.zeros((5, tiny.Nx, tiny.Ny))
        y[0], y[1], y[4] = self.bp.x_1H, 1.0 - self.bp.x_1H, 1.0
        U = tiny.hat(y)
        tiny.phys(U)
        for sch in SCHEMES:
            tiny.scheme = sch
            tiny.reset()
            tiny.advance(U, 1e-3, 2)

    # -- stepping -------------------------------------------------------------------------------
    def advance(self, U: np.ndarray, dt: float, steps: int) -> np.ndarray:
        """``steps`` steps of size dt from the log spectrum U (not modified)."""
        U = np.ascontiguousarray(U)
        last = getattr(self, "_dt_last", None)
        if last is not None and abs(dt - last) <= 1e-10 * last:
            dt = last
        self._dt_last = dt
        if self.scheme == "etdrk4":
            self.n_rate += 4 * steps
            Unew = KL.etdrk4_steps_log(U, self._etd_ops(dt), self.Lop, self.kx, self.ky, self.kxf, self.kyf,
                                       self.mask, self.params, self.coefs, self.Nx, self.Ny, self.Mx, self.My,
                                       int(steps), self.filt, self.nu)
        else:
            Unew = self._sbdf2(U, dt, steps)
        rows = np.ascontiguousarray(np.stack([U[0], U[4], Unew[0], Unew[4]]))
        z = K.to_phys(rows, self.Nx, self.Ny)
        with np.errstate(all="ignore"):
            change = float(np.max(np.abs(z[2:] - z[:2]))) / (dt * steps)
        self.change_rate = change if np.isfinite(change) else 0.0
        return Unew

    def _sbdf2(self, U: np.ndarray, dt: float, steps: int) -> np.ndarray:
        if self._ops_key != ("bdf-L",):
            self._hist, self._inv_cache, self._ops_key = None, {}, ("bdf-L",)
        self.n_rate += steps
        if self._hist is None:  # IMEX Crank-Nicolson/Heun start, as the conservative core
            Nu = self.rate(U) - K._mv(self.Lop, U) - self.nu[None] * U
            Us = K._mv(self._bdf_inv(1.0, dt), U + dt * Nu)
            Ns = self.rate(Us) - K._mv(self.Lop, Us) - self.nu[None] * Us
            self.n_rate += 1
            Unew = K._mv(self._bdf_inv(1.0, 0.5 * dt), U + 0.5 * dt * (Nu + Ns) + 0.5 * dt * K._mv(self.Lop, U))
            Unew = Unew * self.filt[None]
            self._hist = (U, Nu, dt)
            U, steps = Unew, steps - 1
            if steps == 0:
                return U
        Up, Np, dtp = self._hist
        w = dt / dtp
        args = (self.kx, self.ky, self.kxf, self.kyf, self.mask, self.params, self.coefs, self.Nx, self.Ny,
                self.Mx, self.My)
        if abs(w - 1.0) > 1e-12:
            a0, a1, a2 = (1 + 2 * w) / (1 + w), 1 + w, w * w / (1 + w)
            U, Up, Np = KL.sbdf2_steps_log(U, Up, Np, self._bdf_inv(a0, dt), self.Lop, a1, a2, w, dt, *args, 1,
                                           self.filt, self.nu)
            steps -= 1
        if steps > 0:
            U, Up, Np = KL.sbdf2_steps_log(U, Up, Np, self._bdf_inv(1.5, dt), self.Lop, 2.0, 0.5, 1.0, dt, *args,
                                           int(steps), self.filt, self.nu)
        self._hist = (Up, Np, dt)
        return U


class LogSpectralBox(SpectralBox):
    """:class:`SpectralBox` stepping the log rows (its state, outputs and solver as the conservative
    box's; ``evolution_rate`` stays the conservative numpy reference, the same physics)."""

    variables = "log"
    core_class = LogSpectralCore

    def __init__(self, bp: Box2DParameters, shape: tuple[int, int], transverse: bool = True, *,
                 scheme: str = "etdrk4", dealias: str = "2/3", spectral_filter: str = "none"):
        super().__init__(bp, shape, transverse, scheme=scheme, dealias=dealias, spectral_filter=spectral_filter)

    def max_signal_speed(self, y5: np.ndarray) -> float:
        """The speed of the CFL rule dt = cfl h/speed: max(|w| + c_s) as the conservative box's, raised
        to h r/RATE_LIMIT, r = max |d ln n/d tau|, |d ln T/d tau| over the cells in the last interval
        (``core.change_rate``), so that dt <= cfl RATE_LIMIT/r as well: in the collapse ln n at the
        cluster changes faster than the sound-crossing rule follows (module docstring).  Over the
        finite cells, capped at MAX_SPEED: past the model's collapse e^{z} overflows (n~, T~ -> inf)
        before any row turns NaN, and an infinite speed would give dt = 0 (a ZeroDivisionError instead
        of the blow-up report the next check makes)."""
        with np.errstate(all="ignore"):
            m1, m2, d = self.params[2], self.params[3], self.params[4]
            rho = m1 * y5[0] + m2 * y5[1]
            X = rho / (y5[0] + y5[1])
            cs = np.sqrt((d + 2.0) / d * 0.5 * m1 * m2 * np.maximum(y5[4], 0.0) / X)
            s = np.hypot(y5[2], y5[3]) / rho + cs
        s = s[np.isfinite(s)]
        speed = float(s.max()) if s.size else MAX_SPEED
        h = min(self.spacing) if not self.one_d else self.spacing[0]
        return float(min(max(speed, h * self.core.change_rate / RATE_LIMIT), MAX_SPEED))
