"""Experiment (issue 14): is the second-order central Navier-Stokes part what limits the 128^2 collapse?

A fourth-order finite-volume form of the 2D box in numpy (not a package scheme): cell averages are
deconvolved to point values (u = u_bar - (1/24) delta^2 u_bar per axis), the Navier-Stokes face fluxes
J_1, Q and the viscous stress are evaluated at face centres from 4th-order interpolation and staggered
4th-order derivatives of those point values and face-averaged with the transverse (1/24) delta^2
correction; the WENO5-Z face states (of 4th-order cell averages of w) are deconvolved along the face
before the same Rusanov / central-upwind flux; the T~ row and its sources are taken at points and
averaged back.  ``--order`` checks the order on a smooth field against the independent transcription of
tests/hydro/test_equation_audit.py (cell averages by exact sinc filtering); ``--run DIR`` runs the
collapse case from a tau = 40 state with this rate in place of the compiled kernel (one numpy call
~0.1-0.3 s at 128^2).

    PYTHONPATH=src python scripts/cluster_fv4_experiment.py --order
    PYTHONPATH=src nice -n 10 python scripts/cluster_fv4_experiment.py --run /tmp/fv4 --state /tmp/cs/s256_t40.h5

Measured (benchmarks/cluster_sensitivity.json, "discretization_experiments"): the rate is 4th order
(error 5.9e-5, 3.0e-6, 1.7e-7 at 32^2, 64^2, 128^2, against 3.1e-3, 7.7e-4, 1.9e-4 for the package
scheme), yet from the tau = 40 state at 128^2 its peak n is no closer to the 512^2 reference (5.2 %
low over tau 48-51 against 4.0 % for the compiled weno5z-cu run): the order of the smooth terms is not
what limits 128^2 in the cluster.
"""

import pathlib

import numpy as np
from granhydro.hydro.tables import evaluate_table
from granhydro.hydro.finite_volume.equations_2d import _bounded_diffusion, _face_states, _numerical_flux

ROOT = pathlib.Path(__file__).resolve().parents[1]


def sh(a, k, ax):
    return np.roll(a, -k, axis=ax)


def d2(a, ax):
    return sh(a, 1, ax) - 2.0 * a + sh(a, -1, ax)


def deconv(a):
    return a - (d2(a, 0) + d2(a, 1)) / 24.0


def conv(a):
    return a + (d2(a, 0) + d2(a, 1)) / 24.0


def interp4(a, ax):  # point values at cells -> point value at face i+1/2
    return (-sh(a, -1, ax) + 9.0 * a + 9.0 * sh(a, 1, ax) - sh(a, 2, ax)) / 16.0


def dstag4(a, ax, h):  # point values at cells -> derivative at face i+1/2
    return (sh(a, -1, ax) - 27.0 * a + 27.0 * sh(a, 1, ax) - sh(a, 2, ax)) / (24.0 * h)


def cdiff4(a, ax, h):
    return (-sh(a, 2, ax) + 8.0 * sh(a, 1, ax) - 8.0 * sh(a, -1, ax) + sh(a, -2, ax)) / (12.0 * h)


def guard(pt, line, positive):
    if not positive:
        return pt
    return np.where(pt > 0.5 * line, pt, line)


def rhs_fv4(y, bp, order_sources=True):
    dx, zH, m1, m2, d, _, dy = bp.params[:7]
    mode = int(bp.params[7] + 0.5)
    theta_H, h = 0.5 * m1 * m2, (dx, dy)
    yp = np.array([deconv(a) for a in y]) if order_sources else y.copy()
    for r in (0, 1, 4):  # positivity guard of the deconvolution
        yp[r] = np.where(yp[r] > 0.5 * y[r], yp[r], y[r])
    n1, n2, gx, gy, T = yp
    n = n1 + n2
    rho = m1 * n1 + m2 * n2
    x1, wx, wy, p = n1 / n, gx / rho, gy / rho, n * T
    # cell-average primitive values for the WENO reconstruction (as the 2nd-order scheme)
    N1, N2, GX, GY, TT = y
    RHO = m1 * N1 + m2 * N2
    WX, WY = (conv(wx), conv(wy)) if order_sources else (GX / RHO, GY / RHO)
    div = [np.zeros_like(n) for _ in range(4)]
    divJ, divQ, divTw, divw = (np.zeros_like(n) for _ in range(4))
    for ax in (0, 1):
        tr = 1 - ax
        n1f, n2f, Tf = interp4(n1, ax), interp4(n2, ax), interp4(T, ax)
        nf = n1f + n2f
        Xf, sT, pf = (m1 * n1f + m2 * n2f) / nf, np.sqrt(Tf), nf * Tf
        _, D, Dp, Dq, eta_s, Dd, L, lam = evaluate_table(bp.table, n1f / nf)
        eta = eta_s * Xf * sT
        gx1, gT, glnp = dstag4(x1, ax, h[ax]), dstag4(T, ax, h[ax]), dstag4(p, ax, h[ax]) / pf
        J1 = -(m2 / Xf) * sT * (D * gx1 + Dp * glnp + Dq * gT / Tf)
        Q = -(Dd * Tf * sT * gx1 + L * Tf * sT * glnp + lam * sT * gT)
        wn, wt = (wx, wy) if ax == 0 else (wy, wx)
        dn_wn, dn_wt = dstag4(wn, ax, h[ax]), dstag4(wt, ax, h[ax])
        dt_wt, dt_wn = interp4(cdiff4(wt, tr, h[tr]), ax), interp4(cdiff4(wn, tr, h[tr]), ax)
        vnn = -eta * (2.0 * dn_wn - (2.0 / d) * (dn_wn + dt_wt))
        vnt = -eta * (dn_wt + dt_wn)
        # Euler part: WENO face states (line averages) -> face-centre points -> flux -> face average
        Lq, Rq = _face_states(N1, N2, WX, WY, TT, ax, m1, m2, d, mode)
        Lq = [guard(q - d2(q, tr) / 24.0, q, f not in (2, 3)) for f, q in enumerate(Lq)]
        Rq = [guard(q - d2(q, tr) / 24.0, q, f not in (2, 3)) for f, q in enumerate(Rq)]
        F4, FT, wface, spd = _numerical_flux(Lq, Rq, ax, m1, m2, d, mode)
        F = list(F4) + [FT]
        J1, Q = _bounded_diffusion(J1, Q, N1, N2, TT, ax, spd, m1, m2, d)
        vis = (vnn, vnt) if ax == 0 else (vnt, vnn)
        fl = (F[0] + J1, F[1] - (m1 / m2) * J1, F[2] + vis[0], F[3] + vis[1])

        def back(fpt):  # face-centre point flux -> face average -> cell-average divergence
            fa = fpt + d2(fpt, tr) / 24.0
            return (fa - sh(fa, -1, ax)) / h[ax]

        for r in range(4):
            div[r] += back(fl[r])
        divJ += back(J1)
        divQ += back(Q)
        divTw += back(F[4])
        divw += back(wface)
    out = np.empty_like(y)
    out[0], out[1] = -div[0], -div[1]
    out[2] = -div[2] + 0.5 * zH * GX
    out[3] = -div[3] + 0.5 * zH * GY
    # T row at points, then back to cell averages
    dJ, dQ, dTw, dw = (deconv(a) for a in (divJ, divQ, divTw, divw))
    a_, b_, c_, e_ = cdiff4(wx, 0, dx), cdiff4(wy, 0, dx), cdiff4(wx, 1, dy), cdiff4(wy, 1, dy)
    coef = evaluate_table(bp.table, x1)
    eta_c = coef[4] * (rho / n) * np.sqrt(T)
    phi = eta_c * (2 * a_**2 + 2 * e_**2 + (b_ + c_) ** 2 - (2.0 / d) * (a_ + e_) ** 2)
    rate = (-dTw + T * dw + (T / n) * (1.0 - m1 / m2) * dJ - 2.0 / (d * n) * (dQ + p * (a_ + e_) - phi / theta_H)
            + zH * T - n * np.sqrt(T) * coef[0] * T)
    out[4] = conv(rate)
    return out


def _order_check() -> None:
    import sys

    sys.path.insert(0, str(ROOT / "tests" / "hydro"))
    import test_equation_audit as A
    from granhydro.hydro.boxes import box_parameters_2d

    def cellavg(a, m):
        Nf = a.shape[-1]
        N = Nf // m
        k = np.fft.fftfreq(Nf) * Nf
        s = np.sinc(k / N)
        full = np.real(np.fft.ifft2(np.fft.fft2(a, axes=(-2, -1)) * s[:, None] * s[None, :], axes=(-2, -1)))
        return full[..., (m - 1) // 2::m, (m - 1) // 2::m]

    mix = A.MIXTURES["fig7"]
    for N in (32, 64, 128):
        f = A.scaled_field(3 * N, mix[4])
        ref = cellavg(A.reference_rate(mix, f, 3 * N), 3)
        y = cellavg(A.box_state(mix, f)[0], 3)
        bp = box_parameters_2d(A.Mixture.create(*mix[:4], mix[4]), A.L_BOX / N, A.L_BOX / N, flux="weno5z-cu")
        print(f"N = {N}: package scheme {A._err(A.rhs_numpy_2d(y, bp), ref):.2e}, fv4 {A._err(rhs_fv4(y, bp), ref):.2e}")


def _run(out: str, state: str, flux: str) -> None:
    from granhydro import cli
    from granhydro.hydro.finite_volume import pde_2d
    from granhydro.hydro.finite_volume._kernels_2d import rhs_hcs_2d

    def explicit_rate(self, y):
        if self.params[7] >= 2:
            return rhs_fv4(y, self.box.__class__(box=self.box.box, params=self.params))
        return rhs_hcs_2d(y, self.params, self.coefs)

    pde_2d.HCSBox2D.explicit_rate = explicit_rate
    cli.main(["run", str(ROOT / "cases" / "hcs_2d_collapse.toml"), "--out", out, "--overwrite",
              "--set", f'initial.path="{state}"', "--set", f'scene.flux="{flux}"', "--set", "output.figures=false"])


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--order", action="store_true")
    ap.add_argument("--run", default=None)
    ap.add_argument("--state", default="/tmp/cs/s256_t40.h5")
    ap.add_argument("--flux", default="weno5z-cu")
    a = ap.parse_args()
    if a.order:
        _order_check()
    if a.run:
        _run(a.run, a.state, a.flux)
