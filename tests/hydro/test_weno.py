"""The high-order cluster-regime fluxes of the 2D box ("weno5z", "weno5z-cu"): WENO5-Z face values of
fifth order, fifth order of the Euler part on a smooth wave (numpy = compiled and conservation for every
upwind flux: test_clusters.py), positivity under the Zhang-Shu limiter on a violent state, smooth shear-mode growth, the sampling
cadence of short runs."""

import math

import numpy as np
import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")

from granhydro.hydro.finite_volume._kernels_2d import rhs_hcs_2d  # noqa: E402
from granhydro.hydro.finite_volume._reconstruction import weno5z, zhang_shu_theta  # noqa: E402
from granhydro.hydro.finite_volume.equations_2d import box_parameters_2d, rhs_numpy_2d  # noqa: E402
from granhydro.hydro.scenes.box2d import run_box_2d  # noqa: E402

from box2d_cases import FIG7, MIXTURES, noise_case, shear_growth, violent_state  # noqa: E402
WENO = ("weno5z", "weno5z-cu")


def _cell_averages(f, N, L=1.0, order=8):
    """Exact (Gauss-Legendre, 8 points) cell averages of f on N periodic cells of [0, L)."""
    x, w = np.polynomial.legendre.leggauss(order)
    dx = L / N
    left = np.arange(N) * dx
    return sum(0.5 * wk * f(left + 0.5 * dx * (xk + 1.0)) for xk, wk in zip(x, w))


def test_weno5z_face_values_are_fifth_order_also_at_smooth_extrema():
    """Face values from cell averages of a profile with extrema (sin + a bump): error / 2^5 per halving."""
    def f(x):
        return 2.0 + np.sin(2 * np.pi * x) + 0.5 * np.exp(np.cos(4 * np.pi * x))

    err = []
    for N in (40, 80, 160):
        v = _cell_averages(f, N)
        faces = np.array([weno5z(v[i - 2], v[i - 1], v[i], v[(i + 1) % N], v[(i + 2) % N]) for i in range(N)])
        minus = np.array([weno5z(v[(i + 2) % N], v[(i + 1) % N], v[i], v[i - 1], v[i - 2]) for i in range(N)])
        x = np.arange(N) / N
        err.append(max(np.max(np.abs(faces - f(x + 1.0 / N))), np.max(np.abs(minus - f(x)))))
    rates = [math.log2(err[i] / err[i + 1]) for i in range(2)]
    assert min(rates) > 4.5, (err, rates)


def test_zhang_shu_scaling_leaves_smooth_cells_alone_and_lifts_a_near_void():
    assert zhang_shu_theta(1.0, 0.9, 0.95) == 1.0  # a smooth maximum is not touched
    th = zhang_shu_theta(0.1, -0.05, 0.4)  # a face value below zero at the edge of a void
    assert 0.0 < th < 1.0
    um, up = 0.1 + th * (-0.05 - 0.1), 0.1 + th * (0.4 - 0.1)
    centre = (0.1 - (um + up) / 6.0) * 1.5
    assert min(um, up, centre) >= 0.05 * 0.1 * (1 - 1e-12)  # FLOOR x the average
    assert abs((um + up) / 6.0 + 2.0 / 3.0 * centre - 0.1) < 1e-15  # the average is kept


def _euler_params(bp):
    """The box with every transport coefficient and the cooling set to zero: the Euler equations."""
    params = bp.params.copy()
    params[1] = 0.0  # zeta*_H
    return params, np.zeros_like(bp.table.coefficients)


@pytest.mark.parametrize("flux", WENO)
@pytest.mark.parametrize("axis", [0, 1])
def test_euler_part_is_fifth_order_on_an_entropy_wave(flux, axis):
    """n = 1 + 0.3 sin(2 pi s/L) advected at w = 0.4 with uniform pressure (T = 1/n): exact cell-average
    rates -w [u(s+) - u(s-)]/dx for n_1, n_2, T, -w^2 [rho(s+) - rho(s-)]/dx for g; error order ~5."""
    L, w0 = 10.0, 0.4
    m1, m2 = None, None
    err = []
    for N in (16, 32, 64):
        bp = box_parameters_2d(FIG7, L / N, L / N, flux=flux)
        m1, m2 = bp.params[2], bp.params[3]
        x1 = 0.2

        def n(s):
            return 1.0 + 0.3 * np.sin(2 * np.pi * s / L)

        rows = {"n1": lambda s: x1 * n(s), "n2": lambda s: (1 - x1) * n(s), "T": lambda s: 1.0 / n(s)}
        avg = {k: _cell_averages(f, N, L) for k, f in rows.items()}
        y = np.empty((5, N, N))
        shape = (N, 1) if axis == 0 else (1, N)
        y[0], y[1], y[4] = (np.broadcast_to(avg[k].reshape(shape), (N, N)) for k in ("n1", "n2", "T"))
        rho = m1 * y[0] + m2 * y[1]
        y[2 + axis] = rho * w0
        y[3 - axis] = 0.0
        params, coefs = _euler_params(bp)
        r = rhs_hcs_2d(y, params, coefs)
        s = np.arange(N) * L / N
        dx = L / N
        exact = {k: -w0 * (f(s + dx) - f(s)) / dx for k, f in rows.items()}
        rho_f = (lambda s_: m1 * rows["n1"](s_) + m2 * rows["n2"](s_))
        exact_g = -w0 * w0 * (rho_f(s + dx) - rho_f(s)) / dx
        got = {k: (r[i][:, 0] if axis == 0 else r[i][0, :]) for k, i in (("n1", 0), ("n2", 1), ("T", 4))}
        g = r[2 + axis][:, 0] if axis == 0 else r[2 + axis][0, :]
        err.append(max([np.max(np.abs(got[k] - exact[k])) for k in got] + [np.max(np.abs(g - exact_g))]))
        assert np.max(np.abs(r[3 - axis])) < 1e-12  # no transverse momentum
    rates = [math.log2(err[i] / err[i + 1]) for i in range(2)]
    assert rates[-1] > 4.5, (err, rates)


@pytest.mark.parametrize("mix", MIXTURES)
def test_weno_keeps_densities_and_temperature_positive_on_a_violent_state(mix, rng):
    """Forward Euler at dt = dx/(12 max(|w| + c_s)) (the Zhang-Shu bound for 2D, Gauss-Lobatto weight 1/6):
    n_1, n_2, T stay > 0 with the limiter; without it (FLOOR check below) the WENO faces go negative."""
    dx = 1.0
    for trial in range(3):
        y, a = violent_state(mix, 32, rng)
        dt = dx / (12.0 * a)
        for flux in WENO:
            bp = box_parameters_2d(mix, dx, dx, flux=flux)
            new = y + dt * rhs_hcs_2d(y, bp.params, bp.table.coefficients)
            for row in (0, 1, 4):
                assert np.all(new[row] > 0.0), (trial, flux, row, new[row].min())
    # the limiter is needed there: somewhere at the blob's edge an unlimited WENO5-Z face value of n_1 falls
    # below FLOOR times its own cell's average (where the Zhang-Shu scaling acts)
    from granhydro.hydro.finite_volume._reconstruction import FLOOR

    worst = np.inf
    for j in range(y.shape[2]):
        v = y[0][:, j]
        N = v.size
        for i in range(N):
            up = weno5z(v[i - 2], v[i - 1], v[i], v[(i + 1) % N], v[(i + 2) % N])
            um = weno5z(v[(i + 2) % N], v[(i + 1) % N], v[i], v[i - 1], v[i - 2])
            worst = min(worst, up / v[i], um / v[i])
    assert worst < FLOOR, worst


def test_weno_shear_mode_grows_at_s_perp_with_second_order_convergence():
    """The shear mode's growth rate (Eq. 8.20) with the WENO5-Z flux: the Euler part adds O(dx^5) jumps,
    the central viscous stress keeps the error O(dx^2) (the central scheme's own).  Measured: relative
    errors 3.7e-3, 1.05e-3, 2.7e-4 at N = 16, 32, 64."""
    err = []
    for N in (16, 32, 64):
        sim, theory = shear_growth(FIG7, N, "weno5z")
        err.append(abs(sim - theory) / abs(theory))
    assert err[0] / err[1] > 3.2 and err[1] / err[2] > 3.5, err
    assert err[2] < 5e-4, err


def test_short_run_is_not_stepped_at_the_sampling_interval():
    """Issue 14: run.t_end = 1 with n_samples = 600 (the collapse case's) took 600 steps of 1/600, the
    sampling interval, instead of the CFL step ~0.13 (every sample time ends a step).  Now the samples
    are thinned to one per CFL step and the run takes ~t_end/dt_cfl steps."""
    case = noise_case(amplitude=0.01, run={"t_end": 1.0, "n_samples": 600, "cfl": 0.5},
                      output={"snapshots": 60, "figures": False})
    s = run_box_2d(case).summary
    dt_cfl = 0.5 * (40.0 / 32) / 1.2  # cfl dx / (|w| + c_s) with c_s ~ 1.2 for this mixture
    assert s["status"] == "ok" and abs(s["t_reached"] - 1.0) < 1e-9
    assert s["run"]["steps"] <= 2 * math.ceil(1.0 / dt_cfl), s["run"]
    assert s["run"]["sample_interval"] > 1.0 / 600
    # a long run keeps its requested cadence
    case["run"].update(t_end=4.0, n_samples=4)
    s = run_box_2d(case).summary
    assert abs(s["run"]["sample_interval"] - 1.0) < 1e-12 and len(s["history"]["tau"]) == 5


@pytest.mark.slow
def test_collapse_case_at_128_keeps_the_peak_density_of_the_converged_reference(root):
    """cases/hcs_2d_collapse.toml at 128^2 (default scheme, ~1-3 min): peak n within 5 % (measured 4.54 %, issue 14's
    target; 5.5 % with the previous AUTO_UPWIND = "weno5z" and WENO epsilon 1e-12) of the converged
    reference (512^2 from a 256^2 frame at tau = 40, its history stored in benchmarks/cluster_collapse.json)
    up to tau = 51, rms |w| within 1.5 % (0.2 % from tau = 40 on; the early difference is the 128^2 grid's
    damping of the band-limited noise) and mean T within 0.2 % to tau = 52, and the run reaches tau > 52.5 and stops
    cleanly ("unresolved"); species numbers conserved to round-off."""
    import json

    from granhydro.cases import load_case

    ref = json.loads((root / "benchmarks" / "cluster_collapse.json").read_text())["reference_history"]
    res = run_box_2d(load_case(root / "cases" / "hcs_2d_collapse.toml").data)
    s, h = res.summary, res.history
    assert s["status"] == "unresolved" and s["t_reached"] > 52.5, s["message"]
    assert s["flux_switch_tau"] is not None and 38.0 < s["flux_switch_tau"] < 45.0
    assert s["conservation"]["n1_max_relative_drift"] < 1e-12 and s["conservation"]["n2_max_relative_drift"] < 1e-12
    t, tr = np.asarray(h["tau"]), np.asarray(ref["tau"])
    for key, start, upto, tol in (("n_max", 0.0, 51.0, 0.05), ("w_rms", 0.0, 52.0, 0.015), ("w_rms", 40.0, 52.0, 0.002),
                                  ("T_mean", 0.0, 52.0, 0.002)):
        sel = (t >= start) & (t <= upto)
        r = np.exp(np.interp(t[sel], tr, np.log(ref[key]))) if key == "n_max" else np.interp(t[sel], tr, ref[key])
        err = np.max(np.abs(np.asarray(h[key])[sel] / r - 1.0))
        assert err < tol, (key, err)
