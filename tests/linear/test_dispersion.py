"""Dispersion relation of the HCS (review Sec. 8): limits, symmetries, reference values, and an
independent finite-difference linearisation of the nonlinear equations (8.5)-(8.8)."""

import subprocess
import sys

import numpy as np
import pytest

from granhydro.kinetic import Mixture, ParameterError, dimensional_coefficients, transport_coefficients
from granhydro.linear import (critical_wavenumbers, dispersion_matrices, eigenmode, longitudinal_modes,
                              transverse_mode)

FIG7 = dict(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=0.9, x_1=0.2)
MIXTURES = [
    FIG7,
    dict(dim=3, mass_ratio=0.3, size_ratio=1.7, alpha_11=0.8, alpha_22=0.95, alpha_12=0.7, x_1=0.65),
    dict(dim=2, mass_ratio=2.5, size_ratio=0.8, alpha=0.7, x_1=0.4),
    dict(dim=2, mass_ratio=0.5, size_ratio=1.5, alpha_11=0.9, alpha_22=0.75, alpha_12=0.85, x_1=0.1),
]


def _tc(kw):
    return transport_coefficients(Mixture.create(**kw))


@pytest.fixture(scope="module")
def fig7():
    return _tc(FIG7)


@pytest.mark.parametrize("kw", MIXTURES)
def test_k0_spectrum(kw):
    """Eq. (8.29): s^(0) = (zeta*/2, 0, 0, -zeta*/2), largest first; transverse zeta*/2."""
    tc = _tc(kw)
    z = float(tc.state.zeta_star)
    s = longitudinal_modes(tc, 0.0).eigenvalues
    np.testing.assert_allclose(s, [z / 2, 0, 0, -z / 2], atol=1e-13)
    assert float(transverse_mode(tc, 0.0)) == pytest.approx(z / 2, rel=1e-14)


def test_worked_example(fig7):
    """scheme notes Sec. 10 (Fig. 7 case, Maxwellian): k_perp_c, k_par_c to 1e-8."""
    kc = critical_wavenumbers(fig7)
    assert float(kc.transverse) == pytest.approx(1.1465813567, abs=1e-8)
    assert float(kc.longitudinal) == pytest.approx(0.7381491933, abs=1e-8)
    assert float(transverse_mode(fig7, kc.transverse)) == pytest.approx(0.0, abs=1e-14)
    assert longitudinal_modes(fig7, kc.longitudinal).growth_rates.max() == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("kw", MIXTURES)
def test_zero_modes_decay_as_k_squared(kw):
    tc = _tc(kw)
    k = np.array([1e-3, 2e-3])
    s = longitudinal_modes(tc, k).eigenvalues[:, 1:3]  # the two modes that start at 0
    assert np.all(s.real < 0)
    np.testing.assert_allclose(s[1].real / s[0].real, 4.0, rtol=2e-3)
    assert np.all(np.abs(s.imag) <= 1e-3 * np.abs(s.real))


@pytest.mark.parametrize("kw", MIXTURES)
def test_single_crossing_below_transverse(kw):
    """max Re s(k) starts at zeta*/2, crosses zero once, at k_par_c < k_perp_c (Sec. 8)."""
    tc = _tc(kw)
    kc = critical_wavenumbers(tc)
    kp, kl = float(kc.transverse), float(kc.longitudinal)
    k = np.linspace(0.0, 3 * kp, 1201)
    g = longitudinal_modes(tc, k).growth_rates.max(axis=-1)
    changes = np.flatnonzero(np.diff(np.sign(g)) != 0)
    assert len(changes) == 1
    assert k[changes[0]] <= kl <= k[changes[0] + 1]
    assert 0 < kl < kp


def test_threshold_branch_is_velocity_branch(fig7):
    """Follow the branch that starts at zeta*/2 (eigenvector w_par) by continuation: it is the
    largest one all the way and it is the one crossing zero at k_par_c."""
    kl = float(critical_wavenumbers(fig7).longitudinal)
    ks = np.linspace(0.0, kl, 400)
    modes = longitudinal_modes(fig7, ks)
    np.testing.assert_allclose(np.abs(modes.eigenvectors[0][:, 0]), [0, 0, 0, 1], atol=1e-12)
    s = modes.eigenvalues[0, 0]
    for row in modes.eigenvalues[1:]:
        j = int(np.argmin(np.abs(row - s)))
        assert j == 0
        s = row[j]
    assert abs(s) < 1e-10
    v = eigenmode(fig7, kl, 0).vector  # heat mode at constant pressure: theta, rho; Pi ~ w ~ 0
    assert abs(v[1]) > 0.95 and abs(v[2]) < 1e-3 and abs(v[3]) < 1e-3


@pytest.mark.parametrize("dim,alpha", [(2, 0.8), (3, 0.9), (3, 0.6)])
def test_mechanically_equivalent_is_one_component(dim, alpha):
    """Equal masses and sizes: s = -D* k^2 with the self-diffusion D* = 1/[2K_d(1+alpha)^2], and a
    3x3 block equal to the one-component problem (Brey, Dufty, Kim & Santos, PRE 58, 4638
    (1998)) in (delta n/n, theta, w_par), built from the closed forms of scheme notes Sec. 5."""
    mix = Mixture.create(dim=dim, mass_ratio=1.0, size_ratio=1.0, alpha=alpha, x_1=0.3)
    tc = transport_coefficients(mix)
    d, a, Kd = dim, alpha, mix.K_d
    z = Kd * (1 - a * a)
    eta = 1 / (4 * (Kd * (1 + a) * (2 * d + 3 - 3 * a) / (d + 2) - z / 2))
    nu_k = 4 * Kd * (1 + a) / (d + 2) * ((d - 1) / 2 + 3 * (d + 8) * (1 - a) / 16)
    kappa = (d + 2) / (8 * (nu_k - 2 * z))
    L = z * kappa / (nu_k - 1.5 * z)
    D = 1 / (2 * Kd * (1 + a) ** 2)
    for k in (0.0, 0.3, 0.9, 2.0):
        one = np.array([  # continuity; temperature (zeta ~ n T^1/2, q = -kappa grad T - mu grad n); momentum
            [0, 0, -1j * k],
            [-z - 2 / d * L * k**2, -z / 2 - 2 / d * kappa * k**2, -2j / d * k],
            [-0.25j * k, -0.25j * k, z / 2 - 2 * (d - 1) / d * eta * k**2],  # p/(rho v0^2) = 1/4
        ])
        expect = np.concatenate([np.linalg.eigvals(one), [-D * k**2]])
        got = longitudinal_modes(tc, k).eigenvalues
        assert max(np.min(np.abs(got - e)) for e in expect) < 1e-12  # same spectrum
        assert max(np.min(np.abs(expect - g)) for g in got) < 1e-12
        M = dispersion_matrices(tc).at(k)
        assert np.abs(M[1:, 0]).max() < 1e-14 and np.abs(M[0, 1:]).max() < 1e-14  # composition decouples
        assert M[0, 0] == pytest.approx(-D * k**2, abs=1e-14)


@pytest.mark.parametrize("kw", MIXTURES)
def test_relabelling_invariance(kw):
    """1 <-> 2: rho_2 = -(x_1/x_2) rho_1, so M' = S M S^-1 with S = diag(-x_1/x_2, 1, 1, 1)."""
    tc = _tc(kw)
    mix = tc.mixture
    tc2 = transport_coefficients(mix.swapped())
    x1 = float(mix.x_1)
    S = np.diag([-x1 / (1 - x1), 1, 1, 1])
    for k in (0.0, 0.4, 1.3):
        M, M2 = dispersion_matrices(tc).at(k), dispersion_matrices(tc2).at(k)
        np.testing.assert_allclose(M2, S @ M @ np.linalg.inv(S), atol=1e-12)
    k = np.linspace(0, 2, 9)
    np.testing.assert_allclose(longitudinal_modes(tc2, k).eigenvalues, longitudinal_modes(tc, k).eigenvalues,
                               atol=1e-10)
    kc, kc2 = critical_wavenumbers(tc), critical_wavenumbers(tc2)
    assert float(kc2.longitudinal) == pytest.approx(float(kc.longitudinal), rel=1e-10)
    assert float(kc2.transverse) == pytest.approx(float(kc.transverse), rel=1e-12)


def test_eigenvectors_and_sorting(fig7):
    k = np.linspace(0, 4, 41)
    modes = longitudinal_modes(fig7, k)
    M = dispersion_matrices(fig7).at(k)
    res = M @ modes.eigenvectors - modes.eigenvectors * modes.eigenvalues[:, None, :]
    assert np.max(np.abs(res)) < 1e-12
    assert np.all(np.diff(modes.growth_rates, axis=-1) <= 1e-12)
    assert np.any(np.abs(modes.eigenvalues.imag) > 0.1)  # a sound-like pair at larger k
    np.testing.assert_array_equal(np.sort_complex(modes.eigenvalues), np.sort_complex(modes.eigenvalues.conj()))
    for b in range(4):
        em = eigenmode(fig7, 1.2, b)
        assert np.linalg.norm(em.vector) == pytest.approx(1.0)
        j = int(np.argmax(np.abs(em.vector)))
        assert em.vector[j].imag == 0 and em.vector[j].real > 0
        np.testing.assert_allclose(dispersion_matrices(fig7).at(1.2) @ em.vector, em.rate * em.vector, atol=1e-12)
        assert em.rate == pytest.approx(modes.eigenvalues[np.argmin(np.abs(k - 1.2)), b], abs=1e-13)


def test_vectorised_over_mixtures_and_k():
    tc = transport_coefficients(Mixture.create(dim=3, mass_ratio=[1.0, 2.0, 4.0], alpha=0.9, x_1=0.2))
    k = np.array([0.1, 0.5, 1.0])
    modes = longitudinal_modes(tc, k)
    assert modes.eigenvalues.shape == (3, 4)
    for i in range(3):
        one = transport_coefficients(Mixture.create(dim=3, mass_ratio=[1.0, 2.0, 4.0][i], alpha=0.9, x_1=0.2))
        np.testing.assert_allclose(modes.eigenvalues[i], longitudinal_modes(one, k[i]).eigenvalues, atol=1e-13)
    kc = critical_wavenumbers(tc)
    assert kc.longitudinal.shape == (3,) and kc.longitudinal[2] == pytest.approx(0.7381491933, abs=1e-8)
    assert transverse_mode(tc, k).shape == (3,)


def test_elastic_has_no_unstable_band():
    tc = _tc(dict(dim=3, mass_ratio=2.0, alpha=1.0, x_1=0.5))
    kc = critical_wavenumbers(tc)
    assert float(kc.transverse) == 0.0 and float(kc.longitudinal) == 0.0
    assert longitudinal_modes(tc, np.linspace(0.01, 2, 20)).growth_rates.max() < 0


def test_bad_input():
    with pytest.raises(ParameterError, match="driving"):
        critical_wavenumbers(transport_coefficients(Mixture.create(**FIG7), driving="gaussian"))
    with pytest.raises(ParameterError, match="branch"):
        eigenmode(_tc(FIG7), 0.5, 4)


def test_linear_imports_no_heavy_packages():
    code = ("import sys, granhydro.linear; "
            "print([m for m in ('pde', 'numba', 'h5py', 'matplotlib') if m in sys.modules])")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == "[]"


# ---- independent check: finite-difference linearisation of the nonlinear equations ----

def _nonlinear_rhs(y, par, kr):
    """d/dt of (x_1, T, p, u_x, u_y) in 1D (dimensional, user units), periodic with one wavelength
    2 pi/kr: Eqs. (8.5)-(8.8), i.e. the balances (8.1)-(8.4) with the fluxes (4.3)-(4.5), local
    coefficients from dimensional_coefficients.  Spectral derivatives along the last axis."""
    x1, T, p, ux, uy = y
    d, m1, m2 = par["dim"], par["m_1"], par["m_2"]
    N = x1.shape[-1]
    ik = 1j * kr * np.fft.fftfreq(N, 1.0 / N)

    def dx(f):
        return np.fft.ifft(ik * np.fft.fft(f, axis=-1), axis=-1).real

    n = p / T
    n1, n2 = x1 * n, (1 - x1) * n
    rho = m1 * n1 + m2 * n2
    c = dimensional_coefficients(d, m1, m2, par["sigma_1"], par["sigma_2"], *par["alphas"], n1, n2, T,
                                 on_invalid="raise")
    j1 = -(m1 * m2 * n / rho) * c.D * dx(x1) - (rho / p) * c.D_p * dx(p) - (rho / T) * c.D_prime * dx(T)  # (4.3)
    q = -T**2 * c.D_dprime * dx(x1) - c.L * dx(p) - c.lambda_ * dx(T)  # (4.4)
    Pxx = p - c.eta * (2 - 2 / d) * dx(ux)  # (4.5)
    Pxy = -c.eta * dx(uy)
    work = Pxx * dx(ux) + Pxy * dx(uy)  # P : grad u
    return np.array([
        -ux * dx(x1) - rho / (n**2 * m1 * m2) * dx(j1),  # (8.1)
        -ux * dx(T) + (T / n) * (1 / m1 - 1 / m2) * dx(j1) - 2 / (d * n) * (dx(q) + work) - c.zeta * T,  # (8.4)
        -ux * dx(p) - p * dx(ux) - 2 / d * (dx(q) + work) - c.zeta * p,  # (8.2)
        -ux * dx(ux) - dx(Pxx) / rho,  # (8.3)
        -ux * dx(uy) - dx(Pxy) / rho,
    ])


@pytest.mark.parametrize("kw,k", [(FIG7, 0.7), (MIXTURES[1], 1.1), (MIXTURES[2], 0.45), (MIXTURES[3], 1.6)])
def test_matrices_against_finite_difference_linearisation(kw, k):
    """Rebuild M(k) and s_perp(k) column by column from the nonlinear equations around the HCS.

    Odd units on purpose (m_2 = 1.3, sigma_2 = 0.7, n = 0.9, T = 1.6) so that any slip in the
    reductions (8.13), (8.15), (8.18), (8.26), (8.27) shows up."""
    mix = Mixture.create(**kw)
    d, mu, w, x1 = mix.dim, float(mix.mass_ratio), float(mix.size_ratio), float(mix.x_1)
    m2, s2, nH, TH = 1.3, 0.7, 0.9, 1.6
    par = dict(dim=d, m_1=mu * m2, m_2=m2, sigma_1=w * s2, sigma_2=s2,
               alphas=(float(mix.alpha_11), float(mix.alpha_22), float(mix.alpha_12)))
    v0 = np.sqrt(2 * TH * (par["m_1"] + m2) / (par["m_1"] * m2))
    nu0 = nH * (0.5 * (par["sigma_1"] + s2)) ** (d - 1) * v0
    kr = k * nu0 / v0  # s = (nu0/v0) r, Eq. (8.13)
    N = 12
    r = np.arange(N) * 2 * np.pi / (kr * N)
    base = np.array([x1, TH, nH * TH, 0.0, 0.0])
    scale = np.array([x1, TH, nH * TH, v0, v0])  # Eq. (8.15)
    eps = 1e-6
    trig = np.array([np.cos(kr * r), np.sin(kr * r)])
    y = np.empty((5, 5, 2, 2, N))  # (field, column, +-, cos/sin, r)
    for j in range(5):
        for a, sgn in enumerate((1, -1)):
            y[:, j, a] = base[:, None, None]
            y[j, j, a] += sgn * eps * scale[j] * trig
    f = _nonlinear_rhs(y, par, kr)
    zeta = float(dimensional_coefficients(d, par["m_1"], m2, par["sigma_1"], s2, *par["alphas"], x1 * nH,
                                          (1 - x1) * nH, TH).zeta)
    shift = np.array([0.0, zeta, zeta, zeta / 2, zeta / 2])  # d/dt of the scales: dT_H/dt = -zeta T_H, ...
    dz = (f[:, :, 0] - f[:, :, 1]) / (2 * eps) / scale[:, None, None, None]
    dz += np.diag(shift)[:, :, None, None] * trig  # + zeta z_j on the diagonal only
    dz /= nu0  # d/dtau
    resp = dz[..., 0, :] + 1j * dz[..., 1, :]  # response to e_j exp(i k s)
    Mfd = np.mean(resp * np.exp(-1j * kr * r), axis=-1)  # Fourier coefficient: column j of M(k)
    tc = transport_coefficients(mix)
    M = dispersion_matrices(tc).at(k)
    np.testing.assert_allclose(Mfd[:4, :4], M, atol=1e-8 * np.abs(M).max())  # observed: 2e-11 .. 2e-10
    assert Mfd[4, 4] == pytest.approx(float(transverse_mode(tc, k)), abs=1e-8)
    assert np.max(np.abs(Mfd[4, :4])) < 1e-8 and np.max(np.abs(Mfd[:4, 4])) < 1e-8  # transverse decouples


@pytest.mark.parametrize("x1,near", [(0.0, 1e-8), (1.0, 1.0 - 1e-8)])
def test_pure_species_dispersion_is_the_limit(x1, near):
    """Eqs. (8.23)-(8.25) at x1 = 0 or 1 exactly (the rho column uses the tracer-limit D_p*/x1, D'*/x1):
    the four modes equal those at x1 -> 0/1, and one of them is tracer diffusion, s = -D* k^2."""
    from granhydro.kinetic import Mixture, transport_coefficients
    from granhydro.linear import longitudinal_modes

    k = np.array([0.1, 0.4, 0.9])
    a = transport_coefficients(Mixture(3, 4.0, 1.5, 0.9, 0.8, 0.85, x1), "free")
    b = transport_coefficients(Mixture(3, 4.0, 1.5, 0.9, 0.8, 0.85, near), "free")
    sa, sb = longitudinal_modes(a, k).eigenvalues, longitudinal_modes(b, k).eigenvalues
    assert np.all(np.isfinite(sa))
    assert np.allclose(sa, sb, rtol=1e-6, atol=1e-8)
    tracer = -float(a.D_star) * k**2
    assert np.all(np.min(np.abs(sa - tracer[:, None]), axis=1) < 1e-10)
