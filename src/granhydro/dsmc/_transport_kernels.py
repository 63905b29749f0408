"""Compiled (numba) kernels for the transport measurements of :mod:`granhydro.dsmc.transport`.

A homogeneous DSMC step for a binary gas of smooth inelastic hard disks/spheres, with three
optional features the bare homogeneous engine does not need:

* **tracer mode**: species 1 are test particles at x_1 -> 0. They collide only with species 2
  (never with each other) and the gas partner is left unchanged, so the gas never feels them
  (the exact tracer limit of the Boltzmann equation, review Sec. 6);
* a constant **force** F on species 1 only (along x), for the mobility chi_11 (Eq. 6.1);
* a **shear** term of uniform shear flow in the Lagrangian frame, dV_x/dt = -a V_y (review
  Eqs. 10.1-10.4), with exact bookkeeping of the viscous work.

Units are chosen by the caller; the kernels only see masses, diameters sigma_ij, restitution
coefficients alpha_ij and the per-pair rate weights w_ij (number density represented by one
simulated partner of species j).

Collision rule (review Eq. 2.4): v_k' = v_k - mu_ji (1 + alpha_ij)(sigma.g) sigma,
v_l' = v_l + mu_ij (1 + alpha_ij)(sigma.g) sigma, g = v_k - v_l, with the impact direction
weighted by Theta(sigma.g)(sigma.g): sigma.g_hat = sqrt(1 - b^2) with b uniform in the unit
(d-1)-ball. Candidate pairs come from the exact majorant g_max = s_max,i + s_max,j (largest
speeds at the start of the step; a larger g, possible after a collision within the step, is
counted in ``stats[STAT_VIOLATIONS]`` and raises the majorant: its bias is negligible).
Candidate count per step and pair type: N_pairs w_ij B_d sigma_ij^(d-1) g_max dt, with the
fractional part carried to the next step; B_d = pi^((d-1)/2)/Gamma((d+1)/2) is the
cosine-weighted solid angle (pi in 3D, 2 in 2D).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# driving codes
FREE, GAUSSIAN, STOCHASTIC = 0, 1, 2

# indices of the running statistics vector
STAT_COLL_11, STAT_COLL_12, STAT_COLL_22 = 0, 1, 2
STAT_ENERGY_LOSS = 3  # collisional energy change of the interacting particles (<= 0)
STAT_SHEAR_WORK = 4  # work of the shear term on all particles
STAT_LOG_RESCALE = 5  # sum of ln(lambda) of the Gaussian rescaling
STAT_VIOLATIONS = 6  # candidate pairs with g > g_max
STAT_CANDIDATES = 7
STAT_TIME = 8
STAT_TRACER_ENERGY = 9  # energy change of tracers in tracer collisions
N_STATS = 10


@njit(cache=True)
def _max_speed(v, start, stop, dim):
    s = 0.0
    for k in range(start, stop):
        q = 0.0
        for c in range(dim):
            q += v[k, c] * v[k, c]
        if q > s:
            s = q
    return math.sqrt(s)


@njit(cache=True)
def _impact(gh, dim, rng, out):
    """Unit impact vector sigma with sigma.g_hat = t > 0 weighted by t (hard disks/spheres)."""
    if dim == 2:
        b = 2.0 * rng.random() - 1.0
        t = math.sqrt(1.0 - b * b)
        out[0] = t * gh[0] - b * gh[1]
        out[1] = t * gh[1] + b * gh[0]
        return t
    t = math.sqrt(rng.random())
    st = math.sqrt(max(0.0, 1.0 - t * t))
    phi = 2.0 * math.pi * rng.random()
    # orthonormal pair (e1, e2) perpendicular to gh
    if abs(gh[0]) < 0.9:
        ax, ay, az = 1.0, 0.0, 0.0
    else:
        ax, ay, az = 0.0, 1.0, 0.0
    # e1 = a x gh normalised
    e1x = ay * gh[2] - az * gh[1]
    e1y = az * gh[0] - ax * gh[2]
    e1z = ax * gh[1] - ay * gh[0]
    nrm = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
    e1x /= nrm
    e1y /= nrm
    e1z /= nrm
    e2x = gh[1] * e1z - gh[2] * e1y
    e2y = gh[2] * e1x - gh[0] * e1z
    e2z = gh[0] * e1y - gh[1] * e1x
    cp, sp = math.cos(phi), math.sin(phi)
    out[0] = t * gh[0] + st * (cp * e1x + sp * e2x)
    out[1] = t * gh[1] + st * (cp * e1y + sp * e2y)
    out[2] = t * gh[2] + st * (cp * e1z + sp * e2z)
    return t


@njit(cache=True)
def collide(v, n1, n2, tracer, dim, masses, sigma_pow, alpha, weights, b_d, dt, carry, rng, stats):
    """One collision stage of duration dt (NTC with an exact majorant, sequential updates).

    v: (n1 + n2, dim) velocities, species 1 first. carry: (3,) fractional candidate counts.
    sigma_pow[i, j] = sigma_ij^(d-1); weights[i, j]: rate weight per pair.
    """
    smax = np.empty(2)
    smax[0] = _max_speed(v, 0, n1, dim)
    smax[1] = _max_speed(v, n1, n1 + n2, dim)
    g = np.empty(dim)
    gh = np.empty(dim)
    sig = np.empty(dim)
    for ptype in range(3):
        if ptype == 0:
            i, j = 0, 0
        elif ptype == 1:
            i, j = 0, 1
        else:
            i, j = 1, 1
        ni = n1 if i == 0 else n2
        nj = n1 if j == 0 else n2
        if i == j:
            if tracer and i == 0:
                continue
            npairs = 0.5 * ni * (ni - 1.0)
        else:
            npairs = 1.0 * ni * nj
        if npairs <= 0.0:
            continue
        gmax = smax[i] + smax[j]
        if gmax <= 0.0:
            continue
        expected = npairs * weights[i, j] * b_d * sigma_pow[i, j] * gmax * dt + carry[ptype]
        ncand = int(expected)
        carry[ptype] = expected - ncand
        off_i = 0 if i == 0 else n1
        off_j = 0 if j == 0 else n1
        mi, mj = masses[i], masses[j]
        mu_ji = mj / (mi + mj)
        mu_ij = mi / (mi + mj)
        a = alpha[i, j]
        update_partner = not (tracer and i == 0 and j == 1)
        for _ in range(ncand):
            # uniform picks from one double each (Generator.integers is ~7x slower in numba)
            k = off_i + min(int(rng.random() * ni), ni - 1)
            if i == j:
                l = off_j + min(int(rng.random() * (nj - 1)), nj - 2)
                if l >= k:
                    l += 1
            else:
                l = off_j + min(int(rng.random() * nj), nj - 1)
            gg = 0.0
            for c in range(dim):
                g[c] = v[k, c] - v[l, c]
                gg += g[c] * g[c]
            gn = math.sqrt(gg)
            if gn > gmax:
                stats[STAT_VIOLATIONS] += 1.0
                gmax = gn
            if rng.random() * gmax >= gn:
                continue
            for c in range(dim):
                gh[c] = g[c] / gn
            t = _impact(gh, dim, rng, sig)
            s = t * gn  # sigma . g > 0
            imp = (1.0 + a) * s
            if update_partner:
                for c in range(dim):
                    v[k, c] -= mu_ji * imp * sig[c]
                    v[l, c] += mu_ij * imp * sig[c]
                stats[STAT_ENERGY_LOSS] -= 0.5 * (1.0 - a * a) * mi * mu_ji * s * s
            else:
                e0 = 0.0
                e1 = 0.0
                for c in range(dim):
                    e0 += v[k, c] * v[k, c]
                    v[k, c] -= mu_ji * imp * sig[c]
                    e1 += v[k, c] * v[k, c]
                stats[STAT_TRACER_ENERGY] += 0.5 * mi * (e1 - e0)
            stats[ptype] += 1.0
        stats[STAT_CANDIDATES] += ncand


@njit(cache=True)
def _kinetic_temperature(v, start, stop, dim, mass):
    s = 0.0
    for k in range(start, stop):
        for c in range(dim):
            s += v[k, c] * v[k, c]
    return mass * s / (dim * (stop - start))


@njit(cache=True)
def step(v, r, n1, n2, tracer, dim, masses, sigma_pow, alpha, weights, b_d, dt, carry, driving, t_target, xi2,
         force, shear, shear_grows, rng, stats):
    """One time step: half drift, collisions, driving, shear, half drift. Returns the shear rate.

    Positions r (n1, dim) of species 1 are integrated only when r.shape[0] == n1 > 0.
    driving: FREE, GAUSSIAN (shift to the centre-of-mass frame of the momentum-carrying
    particles, then rescale all velocities so that the temperature of the reference set --
    species 2 in tracer mode, all particles otherwise -- is t_target; the tracer gets the same
    factor, as in the HCS in scaled variables) or STOCHASTIC (Gaussian kicks of
    variance xi2 dt per component on every particle, Eq. 3.6 with the common covariance of
    Eq. 3.7; the mass-weighted mean kick of the momentum-carrying particles is removed).
    shear_grows: multiply the shear rate by the Gaussian rescaling factor (free cooling at a
    fixed physical shear rate, seen in scaled variables).
    """
    n = n1 + n2
    track = r.shape[0] == n1 and n1 > 0
    half = 0.5 * dt
    if track:
        for k in range(n1):
            for c in range(dim):
                r[k, c] += half * v[k, c]
    if force != 0.0:
        dv = half * force / masses[0]
        for k in range(n1):
            v[k, 0] += dv
    collide(v, n1, n2, tracer, dim, masses, sigma_pow, alpha, weights, b_d, dt, carry, rng, stats)
    if shear != 0.0:
        w = 0.0
        for k in range(n):
            m = masses[0] if k < n1 else masses[1]
            vx, vy = v[k, 0], v[k, 1]
            nvx = vx - shear * dt * vy
            if not (tracer and k < n1):
                w += 0.5 * m * (nvx * nvx - vx * vx)
            v[k, 0] = nvx
        stats[STAT_SHEAR_WORK] += w
    if driving == GAUSSIAN:
        # The rescaling multiplies any centre-of-mass velocity of the momentum-carrying
        # particles by lambda each step (an exponential instability at rate zeta/2 seeded by
        # round-off), so first shift every particle to that frame (Eq. 3.5 acts on V = v - u).
        mom = np.zeros(dim)
        mtot = 0.0
        for k in range(n1 if tracer else 0, n):
            m = masses[0] if k < n1 else masses[1]
            for c in range(dim):
                mom[c] += m * v[k, c]
            mtot += m
        for k in range(n):
            for c in range(dim):
                v[k, c] -= mom[c] / mtot
        if tracer:
            tcur = _kinetic_temperature(v, n1, n, dim, masses[1])
        else:
            s = 0.0
            for k in range(n):
                m = masses[0] if k < n1 else masses[1]
                for c in range(dim):
                    s += m * v[k, c] * v[k, c]
            tcur = s / (dim * n)
        lam = math.sqrt(t_target / tcur)
        for k in range(n):
            for c in range(dim):
                v[k, c] *= lam
        stats[STAT_LOG_RESCALE] += math.log(lam)
        if shear_grows:
            shear *= lam
    elif driving == STOCHASTIC:
        sd = math.sqrt(xi2 * dt)
        mom = np.zeros(dim)
        mtot = 0.0
        for k in range(n):
            m = masses[0] if k < n1 else masses[1]
            carries = not (tracer and k < n1)
            for c in range(dim):
                dvk = sd * rng.standard_normal()
                v[k, c] += dvk
                if carries:
                    mom[c] += m * dvk
            if carries:
                mtot += m
        start = n1 if tracer else 0
        for k in range(start, n):
            for c in range(dim):
                v[k, c] -= mom[c] / mtot
    if force != 0.0:
        dv = half * force / masses[0]
        for k in range(n1):
            v[k, 0] += dv
    if track:
        for k in range(n1):
            for c in range(dim):
                r[k, c] += half * v[k, c]
    stats[STAT_TIME] += dt
    return shear


@njit(cache=True)
def run_tracer(v, r, n1, n2, dim, masses, sigma_pow, alpha, weights, b_d, dt, carry, driving, t_target, xi2, force,
               steps_per_sample, n_samples, stride, r_hist, v_hist, state, msd, vacf, lag_count, sums, rng, stats):
    """Advance a tracer-mode system by n_samples * steps_per_sample steps, sampling as it goes.

    Ring buffers r_hist, v_hist: (K + 1, n1, dim); state[0] = head, state[1] = filled,
    state[2] = sample counter. Every ``stride``-th sample adds, for lags k = 0..K,
    sum_tracers |r(t) - r(t - k)|^2 to msd[k] and sum v(t).v(t - k) to vacf[k].
    sums: [sum over samples of mean v_1x, mean T_1, T_2 (reference gas), count].
    """
    kmax = r_hist.shape[0] - 1
    n = n1 + n2
    for _s in range(n_samples):
        for _ in range(steps_per_sample):
            step(v, r, n1, n2, True, dim, masses, sigma_pow, alpha, weights, b_d, dt, carry, driving, t_target,
                 xi2, force, 0.0, False, rng, stats)
        head = state[0]
        for k in range(n1):
            for c in range(dim):
                r_hist[head, k, c] = r[k, c]
                v_hist[head, k, c] = v[k, c]
        filled = min(state[1] + 1, kmax + 1)
        state[1] = filled
        if state[2] % stride == 0:
            for lag in range(filled):
                idx = head - lag
                if idx < 0:
                    idx += kmax + 1
                sm = 0.0
                sv = 0.0
                for k in range(n1):
                    for c in range(dim):
                        dr = r[k, c] - r_hist[idx, k, c]
                        sm += dr * dr
                        sv += v[k, c] * v_hist[idx, k, c]
                msd[lag] += sm
                vacf[lag] += sv
                lag_count[lag] += n1
        state[2] += 1
        state[0] = head + 1 if head < kmax else 0
        sx = 0.0
        for k in range(n1):
            sx += v[k, 0]
        sums[0] += sx / n1
        # T_1 relative to the tracer mean velocity (drift removed)
        mx = sx / n1
        st = 0.0
        for k in range(n1):
            st += (v[k, 0] - mx) ** 2
            for c in range(1, dim):
                st += v[k, c] * v[k, c]
        sums[1] += masses[0] * st / (dim * n1)
        sums[2] += _kinetic_temperature(v, n1, n, dim, masses[1])
        sums[3] += 1.0


@njit(cache=True)
def run_mixture(v, n1, n2, dim, masses, sigma_pow, alpha, weights, b_d, dt, carry, driving, t_target, xi2, shear,
                shear_grows, steps_per_sample, n_samples, pressure, sums, rng, stats):
    """Advance a full binary mixture (no tracers), accumulating its partial pressure tensors.

    pressure: (2, dim, dim) sums over samples of P_i / V in units where the total number
    density is 1: P_i,kl = (1/N) sum_{k in i} m_i V_k V_l. sums: [sum of shear rate, sum of
    shear rate times T (for the reduced shear rate), count, sum T, sum P_xy/(n T a)].
    Returns the (possibly grown) shear rate.
    """
    n = n1 + n2
    empty = np.empty((0, dim))
    for _s in range(n_samples):
        for _ in range(steps_per_sample):
            shear = step(v, empty, n1, n2, False, dim, masses, sigma_pow, alpha, weights, b_d, dt, carry, driving,
                         t_target, xi2, 0.0, shear, shear_grows, rng, stats)
        pxy = 0.0
        et = 0.0
        for k in range(n):
            sp = 0 if k < n1 else 1
            m = masses[sp]
            for a in range(dim):
                for b in range(dim):
                    pressure[sp, a, b] += m * v[k, a] * v[k, b] / n
                et += m * v[k, a] * v[k, a]
            pxy += m * v[k, 0] * v[k, 1]
        temp = et / (dim * n)
        sums[0] += shear
        sums[1] += temp
        sums[2] += 1.0
        if shear != 0.0:
            sums[3] += (pxy / n) / (temp * shear)
    return shear
