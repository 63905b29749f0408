"""Shared builders of the 2D-box tests (test_clusters.py, test_weno.py): the review's Fig. 7 and a disk
mixture, the shear-mode growth measurement and the small noise cases."""

from __future__ import annotations

import math

import numpy as np

from granhydro.hydro.finite_volume._kernels_2d import rk4_steps_2d
from granhydro.hydro.finite_volume.equations_2d import box_parameters_2d
from granhydro.hydro.scenes.box2d import initial_state_2d
from granhydro.kinetic import Mixture, transport_coefficients
from granhydro.linear import critical_wavenumbers, transverse_mode

FIG7 = Mixture.create(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=0.9, x_1=0.2)
MIXTURES = [FIG7, Mixture.create(dim=2, mass_ratio=0.5, size_ratio=2.0, alpha_11=0.95, alpha_22=0.7,
                                 alpha_12=0.8, x_1=0.6)]
FIG7_SECTION = {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2}


def shear_growth(mix, N: int, flux: str) -> tuple[float, float]:
    """(measured, theory) growth rate of w_y = A cos(k s_x), k = k_perp_c/2, in the 2D box (fields
    independent of s_y, RK4 steps); theory = s_perp(k) of Eq. (8.20)."""
    tc = transport_coefficients(mix, "free")
    k_c = float(critical_wavenumbers(tc).transverse)
    L = 2 * math.pi / (0.5 * k_c)
    dx = L / N
    y = initial_state_2d("transverse", {"amplitude": 1e-6, "n": 1}, box_parameters_2d(mix, dx), N, L, 1.0, None)
    y = np.ascontiguousarray(y[:, :, :4])
    bp = box_parameters_2d(mix, dx, L / 4, flux=flux)
    k, s = 2 * math.pi / L, (np.arange(N) + 0.5) * dx
    m1, m2 = bp.params[2:4]
    per = max(1, math.ceil(1.0 / min(0.05, dx**2)))
    t, a = [], []
    for i in range(12):
        y = rk4_steps_2d(y, bp.params, bp.table.coefficients, 1.0 / per, per)
        t.append(i + 1.0)
        a.append(2 * np.mean(y[3] / (m1 * y[0] + m2 * y[1]) * np.cos(k * s)[:, None]))
    return float(np.polyfit(t[3:], np.log(a[3:]), 1)[0]), float(transverse_mode(tc, k))


def violent_state(mix, N, rng):
    """A dense cold blob (n ~ 20, T ~ 0.05) in a hot dilute gas (n ~ 0.05) with converging jets at
    Mach ~ 3-10 and a noisy composition: the central flux empties cells at any step size."""
    s = (np.arange(N) + 0.5) / N
    X, Y = np.meshgrid(s, s, indexing="ij")
    blob = (X - 0.5) ** 2 + (Y - 0.5) ** 2 < 0.04
    n = np.where(blob, 20.0, 0.05) * np.exp(0.3 * rng.standard_normal((N, N)))
    x1 = np.clip(float(mix.x_1) + 0.15 * rng.standard_normal((N, N)), 1e-3, 1 - 1e-3)
    T = np.exp(rng.standard_normal((N, N))) * np.where(blob, 0.05, 1.0)
    wx = 3.0 * np.sign(0.5 - X) * rng.random((N, N))
    wy = 3.0 * np.sign(0.5 - Y) * rng.random((N, N))
    m1, m2 = float(mix.mu_12), float(mix.mu_21)
    n1, n2 = x1 * n, (1 - x1) * n
    rho = m1 * n1 + m2 * n2
    return np.array([n1, n2, rho * wx, rho * wy, T]), float(np.max(np.hypot(wx, wy) + np.sqrt(
        (mix.dim + 2.0) / mix.dim * 0.5 * m1 * m2 * T * n / rho)))


def noise_case(*, amplitude: float = 0.08, run: dict | None = None, output: dict | None = None, **scene) -> dict:
    """A validated-shape hcs_2d case: Fig. 7 mixture, 32^2 cells, L = 40, band-limited noise (seed 2);
    ``scene`` keys override the scene section, ``run``/``output`` replace those sections' defaults."""
    return {"mixture": dict(FIG7_SECTION),
            "scene": {"kind": "hcs_2d", "n_cells": 32, "length": 40.0, "driving": "free",
                      "approximation": "maxwellian", **scene},
            "initial": {"mode": "noise", "amplitude": amplitude, "seed": 2},
            "run": {"t_end": 60.0, "n_samples": 120} if run is None else run,
            "output": {"snapshots": 2, "figures": False} if output is None else output}
