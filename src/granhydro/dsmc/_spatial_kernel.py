"""Compiled kernels of the spatial DSMC (numba, ``cache=True``, ``nogil=True``): parameters are data.

One compiled :func:`run_steps` serves every mixture, dimension, boundary condition and driving.
Layout and units are described in :mod:`granhydro.dsmc.spatial`; in short:

* ``pos[N]``: the position along the one resolved axis (the column's z, the box's x), in [0, L);
  ``vel[N, 3]``: velocities, component 0 along that axis (d = 2: component 2 stays exactly 0);
  ``spec[N]``: species index.  Velocities are stored as u = v/s with a global scale s
  (``sc[SCALE]``; s = 1 unless ``scaled`` is set, the free-cooling scaled frame).
* A step of length dtau (scaled time; dtau = dt when s = 1): stream every particle (constant
  acceleration along axis 0, exact parabolic flights, exact wall-hit times, wall rules), sort by
  (cell, species) (counting sort into ping-pong buffers, so the arrays stay cell-ordered), collide
  cell by cell (:func:`collide_cell`), apply the driving cell by cell, sample.

Collision scheme per cell: the exact-majorant ("null collision") selection of the homogeneous engine
(:mod:`granhydro.dsmc._kernel`, Bird 1994 Sec. 11.1 in event form), with the cell's own populations:
pair type p = (i, j) has majorant rate R_p = w_p pref_p (vmax_i + vmax_j), pref_p =
F sigma_ij^(d-1) B_d/dz (F = physical particles represented per simulated particle, per unit
transverse area, in the units of the scene), w_p = N_i N_j (i != j) or N_i (N_i - 1)/2 (i = j:
Bird's N(N-1) form, unbiased for Poisson cell populations, <N(N-1)> = <N>^2), vmax_k the exact
largest |u| of species k in the cell (recomputed each step, raised after every collision), so
|g| <= vmax_i + vmax_j and the thinning (accept with |g|/(vmax_i + vmax_j)) is exact.  Candidates
are spaced 1/R in time from a uniform random phase, so their expected number in a step is R dtau
exactly.  Collision rule: Eq. (2.3) inverted, copied from :func:`granhydro.dsmc._kernel.advance`
(kept identical on purpose; the coordinator unifies the two copies).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._rng import normal, uniform

# boundary rules at each end of the axis
BC_DIFFUSE, BC_SPECULAR, BC_PERIODIC = 0, 1, 2
# bulk drivings
DRIVE_FREE, DRIVE_STOCHASTIC = 0, 1
# how the dissipated energy is returned (stochastic driving)
KICKS_EXPECTED, KICKS_EXACT = 0, 1
# slots of the float state sc
T_REAL, TAU, SCALE, E_REF, E_LOST, E_INJECTED, E_UNRETURNED = range(7)
N_SCALARS = 7
# slots of the integer counters cnt
CANDIDATES, COLLISIONS, WALL_HITS, STEPS, SAMPLES, LONE_CELLS = range(6)
N_COUNTERS = 6
# sample fields per (cell, species): count, sum u_a (3), sum u_a^2 (3), sum u_0 u_1, sum pos
F_N, F_U0, F_U1, F_U2, F_UU0, F_UU1, F_UU2, F_U01, F_POS = range(9)
N_FIELDS = 9
# wall accumulators wacc[end, k]: end 0 = low (z = 0), 1 = high; k: hits, energy in (true units), momentum to wall
W_HITS, W_ENERGY, W_MOMENTUM = range(3)


@njit(cache=True, nogil=True)
def collide_cell(vel, off, pa, pb, pref, alpha, mua, mub, mred, dim, dtau, rng, vmax, cum, cnt, pair_cnt):
    """Collisions of one cell over a step dtau: the cell's particles of species k are off[k]:off[k+1].

    ``vmax[k]`` must hold the exact largest |u| of species k in the cell (updated here); ``cum`` is
    scratch of pa.size.  Returns the kinetic energy dissipated (u units, i.e. times s^2 in true units).
    This is the homogeneous engine's collision loop for one cell (the homogeneous gas is one cell).
    """
    npt = pa.size
    rate = 0.0
    for p in range(npt):
        i = pa[p]
        j = pb[p]
        ni = off[i + 1] - off[i]
        if i == j:
            w = 0.5 * ni * (ni - 1)
        else:
            w = ni * (off[j + 1] - off[j])
        rate += w * pref[p] * (vmax[i] + vmax[j])
        cum[p] = rate
    if rate <= 0.0:
        return 0.0
    loss_tot = 0.0
    t = uniform(rng) / rate
    ncand = 0
    ncoll = 0
    while t < dtau:
        ncand += 1
        r = uniform(rng) * rate
        p = 0
        while p < npt - 1 and r >= cum[p]:
            p += 1
        i = pa[p]
        j = pb[p]
        ni = off[i + 1] - off[i]
        a = off[i] + int(uniform(rng) * ni)
        if a >= off[i + 1]:
            a = off[i + 1] - 1
        if i == j:
            b = off[i] + int(uniform(rng) * (ni - 1))
            if b >= off[i + 1] - 1:
                b = off[i + 1] - 2
            if b >= a:
                b += 1
        else:
            nj = off[j + 1] - off[j]
            b = off[j] + int(uniform(rng) * nj)
            if b >= off[j + 1]:
                b = off[j + 1] - 1
        gx = vel[a, 0] - vel[b, 0]
        gy = vel[a, 1] - vel[b, 1]
        gz = vel[a, 2] - vel[b, 2]
        gm = np.sqrt(gx * gx + gy * gy + gz * gz)
        gmax = vmax[i] + vmax[j]
        if gm > 0.0 and uniform(rng) * gmax < gm:
            # --- collision rule, as in _kernel.advance ---
            hx, hy, hz = gx / gm, gy / gm, gz / gm
            if dim == 3:
                while True:
                    bx = 2.0 * uniform(rng) - 1.0
                    by = 2.0 * uniform(rng) - 1.0
                    b2 = bx * bx + by * by
                    if b2 < 1.0:
                        break
                ct = np.sqrt(1.0 - b2)
                if abs(hx) < 0.6:
                    e1x, e1y, e1z = 0.0, hz, -hy
                else:
                    e1x, e1y, e1z = -hz, 0.0, hx
                nrm = 1.0 / np.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
                e1x *= nrm
                e1y *= nrm
                e1z *= nrm
                e2x = hy * e1z - hz * e1y
                e2y = hz * e1x - hx * e1z
                e2z = hx * e1y - hy * e1x
                sx = ct * hx + bx * e1x + by * e2x
                sy = ct * hy + bx * e1y + by * e2y
                sz = ct * hz + bx * e1z + by * e2z
            else:
                bx = 2.0 * uniform(rng) - 1.0
                ct = np.sqrt(1.0 - bx * bx)
                sx = ct * hx - bx * hy
                sy = ct * hy + bx * hx
                sz = 0.0
            gn = gm * ct
            f = (1.0 + alpha[p]) * gn
            fa = mua[p] * f
            vel[a, 0] -= fa * sx
            vel[a, 1] -= fa * sy
            vel[a, 2] -= fa * sz
            fb = mub[p] * f
            vel[b, 0] += fb * sx
            vel[b, 1] += fb * sy
            vel[b, 2] += fb * sz
            loss_tot += 0.5 * mred[p] * (1.0 - alpha[p] * alpha[p]) * gn * gn
            changed = False
            v2 = vel[a, 0] ** 2 + vel[a, 1] ** 2 + vel[a, 2] ** 2
            if v2 > vmax[i] * vmax[i]:
                vmax[i] = np.sqrt(v2)
                changed = True
            v2 = vel[b, 0] ** 2 + vel[b, 1] ** 2 + vel[b, 2] ** 2
            if v2 > vmax[j] * vmax[j]:
                vmax[j] = np.sqrt(v2)
                changed = True
            ncoll += 1
            pair_cnt[p] += 1
            if changed:  # the majorant grew: new rate from here on (exact thinning)
                rate = 0.0
                for p2 in range(npt):
                    i2 = pa[p2]
                    j2 = pb[p2]
                    n2 = off[i2 + 1] - off[i2]
                    if i2 == j2:
                        w = 0.5 * n2 * (n2 - 1)
                    else:
                        w = n2 * (off[j2 + 1] - off[j2])
                    rate += w * pref[p2] * (vmax[i2] + vmax[j2])
                    cum[p2] = rate
        t += 1.0 / rate
    cnt[CANDIDATES] += ncand
    cnt[COLLISIONS] += ncoll
    return loss_tot


@njit(cache=True, nogil=True)
def kick_cell(vel, lo, hi, spec, mass, dim, energy, kicks, rng, buf):
    """Return ``energy`` (u units) to particles lo:hi as white-noise kicks of one common variance
    for every species (the same acceleration variance, Eq. 3.6), the cell momentum unchanged.

    Kicks a eta_q - a sum_r m_r eta_r/M (eta standard normal per component): the mass-weighted mean
    is removed, so the cell momentum is unchanged and every particle still gets the same kick
    variance (up to the O(1/N_cell) projection common to all).  ``kicks`` = KICKS_EXPECTED: a^2 =
    2 E/(d (M - sum m^2/M)), so the *expected* energy input equals E (white noise of Eq. 3.6 with
    xi^2 dt = a^2 set by the cell's dissipation); KICKS_EXACT: a solves a^2 A + a B = E with the
    drawn kicks (A = sum m |eta - eta_bar|^2/2, B = sum m u.(eta - eta_bar)), so the input is E
    exactly.  Returns the energy actually injected (u units); cells with < 2 particles get nothing.
    """
    n = hi - lo
    if n < 2 or energy <= 0.0:
        return 0.0
    mt = 0.0
    m2 = 0.0
    px = 0.0
    py = 0.0
    pz = 0.0
    for q in range(lo, hi):
        m = mass[spec[q]]
        ex = normal(rng)
        ey = normal(rng)
        ez = normal(rng) if dim == 3 else 0.0
        buf[q - lo, 0] = ex
        buf[q - lo, 1] = ey
        buf[q - lo, 2] = ez
        mt += m
        m2 += m * m
        px += m * ex
        py += m * ey
        pz += m * ez
    px /= mt
    py /= mt
    pz /= mt
    A = 0.0
    B = 0.0
    for q in range(lo, hi):
        m = mass[spec[q]]
        ex = buf[q - lo, 0] - px
        ey = buf[q - lo, 1] - py
        ez = buf[q - lo, 2] - pz
        buf[q - lo, 0] = ex
        buf[q - lo, 1] = ey
        buf[q - lo, 2] = ez
        A += 0.5 * m * (ex * ex + ey * ey + ez * ez)
        B += m * (vel[q, 0] * ex + vel[q, 1] * ey + vel[q, 2] * ez)
    if kicks == KICKS_EXACT:
        if A <= 0.0:
            return 0.0
        a = 2.0 * energy / (B + np.sqrt(B * B + 4.0 * A * energy))  # positive root of A a^2 + B a - E = 0
    else:
        a = np.sqrt(2.0 * energy / (dim * (mt - m2 / mt)))
    for q in range(lo, hi):
        vel[q, 0] += a * buf[q - lo, 0]
        vel[q, 1] += a * buf[q - lo, 1]
        vel[q, 2] += a * buf[q - lo, 2]
    return a * a * A + a * B


@njit(cache=True, nogil=True)
def _wall_emit(vel, q, k, end, bc, sdev, rng, dim):
    """Wall rule for particle q of species k hitting end 0 (low) or 1 (high); velocity in u units."""
    if bc[end] == BC_SPECULAR:
        vel[q, 0] = -vel[q, 0]
    else:  # diffuse: flux-weighted Maxwellian normal component, Maxwellian tangential ones
        sd = sdev[end, k]
        vn = sd * np.sqrt(-2.0 * np.log(1.0 - uniform(rng)))
        vel[q, 0] = vn if end == 0 else -vn
        vel[q, 1] = sd * normal(rng)
        vel[q, 2] = sd * normal(rng) if dim == 3 else 0.0


@njit(cache=True, nogil=True)
def stream(pos, vel, spec, mass, accel, length, bc, sdev, dim, dtau, scale, rescale, rng, cnt, wacc):
    """Move every particle over dtau (u units): exact parabolic flights under accel[k] (along axis 0,
    already divided by s^2), exact wall-hit times, wall rules at each end; velocities are first
    multiplied by ``rescale`` (the scaled frame).  Returns the kinetic energy after the step (u units)."""
    n = pos.size
    e_tot = 0.0
    for q in range(n):
        k = spec[q]
        if rescale != 1.0:
            vel[q, 0] *= rescale
            vel[q, 1] *= rescale
            vel[q, 2] *= rescale
        z = pos[q]
        vz = vel[q, 0]
        g = -accel[k]  # g > 0: acceleration towards the low end
        trem = dtau
        while True:
            znew = z + vz * trem - 0.5 * g * trem * trem
            # does the flight reach the high end within trem?  (concave for g >= 0)
            hit_hi = False
            if vz > 0.0:
                if g > 0.0:
                    tpk = vz / g
                    zmax = z + 0.5 * vz * tpk if tpk < trem else znew
                    hit_hi = zmax >= length
                else:
                    hit_hi = znew >= length
            if hit_hi:
                h = length - z
                disc = vz * vz - 2.0 * g * h
                if disc < 0.0:
                    disc = 0.0
                tau = 2.0 * h / (vz + np.sqrt(disc))
                if tau > trem:
                    tau = trem
                vhit = vz - g * tau
                trem -= tau
                if bc[1] == BC_PERIODIC:
                    z = 0.0
                    vz = vhit
                    continue
                m = mass[k]
                e_in = 0.5 * m * (vhit * vhit + vel[q, 1] ** 2 + vel[q, 2] ** 2)
                vel[q, 0] = vhit
                _wall_emit(vel, q, k, 1, bc, sdev, rng, dim)
                e_out = 0.5 * m * (vel[q, 0] ** 2 + vel[q, 1] ** 2 + vel[q, 2] ** 2)
                wacc[1, W_HITS] += 1.0
                wacc[1, W_ENERGY] += (e_out - e_in) * scale * scale
                wacc[1, W_MOMENTUM] += m * (vhit - vel[q, 0]) * scale
                cnt[WALL_HITS] += 1
                z = length
                vz = vel[q, 0]
                continue
            if znew < 0.0:
                # time to reach the low end: positive root of z + vz t - g t^2/2 = 0
                if g > 0.0:
                    disc = vz * vz + 2.0 * g * z
                    sq = np.sqrt(disc)
                    tau = 2.0 * z / (sq - vz) if vz < 0.0 else (vz + sq) / g
                else:
                    tau = -z / vz
                if tau > trem:
                    tau = trem
                vhit = vz - g * tau
                trem -= tau
                if bc[0] == BC_PERIODIC:
                    z = length
                    vz = vhit
                    if z >= length:  # keep pos in [0, L)
                        z = np.nextafter(length, 0.0)
                    continue
                m = mass[k]
                e_in = 0.5 * m * (vhit * vhit + vel[q, 1] ** 2 + vel[q, 2] ** 2)
                vel[q, 0] = vhit
                _wall_emit(vel, q, k, 0, bc, sdev, rng, dim)
                e_out = 0.5 * m * (vel[q, 0] ** 2 + vel[q, 1] ** 2 + vel[q, 2] ** 2)
                wacc[0, W_HITS] += 1.0
                wacc[0, W_ENERGY] += (e_out - e_in) * scale * scale
                wacc[0, W_MOMENTUM] += m * (vel[q, 0] - vhit) * scale
                cnt[WALL_HITS] += 1
                z = 0.0
                vz = vel[q, 0]
                continue
            z = znew
            vz = vz - g * trem
            break
        if z >= length:
            z = np.nextafter(length, 0.0) if bc[1] != BC_PERIODIC else z - length
        if z < 0.0:
            z = 0.0
        pos[q] = z
        vel[q, 0] = vz
        e_tot += 0.5 * mass[k] * (vz * vz + vel[q, 1] ** 2 + vel[q, 2] ** 2)
    return e_tot


@njit(cache=True, nogil=True)
def sort_cells(pos, vel, spec, pos2, vel2, spec2, n_species, n_cells, length, cs):
    """Counting sort by key = cell * S + species into (pos2, vel2, spec2); cs[key] = start offsets."""
    nk = n_cells * n_species
    for i in range(nk + 1):
        cs[i] = 0
    inv = n_cells / length
    n = pos.size
    for q in range(n):
        c = int(pos[q] * inv)
        if c >= n_cells:
            c = n_cells - 1
        cs[c * n_species + spec[q] + 1] += 1
    for i in range(nk):
        cs[i + 1] += cs[i]
    # cs[key] now holds the start; use a running fill pointer in cs shifted copy
    fill = cs[:nk].copy()
    for q in range(n):
        c = int(pos[q] * inv)
        if c >= n_cells:
            c = n_cells - 1
        key = c * n_species + spec[q]
        r = fill[key]
        fill[key] = r + 1
        pos2[r] = pos[q]
        vel2[r, 0] = vel[q, 0]
        vel2[r, 1] = vel[q, 1]
        vel2[r, 2] = vel[q, 2]
        spec2[r] = spec[q]


@njit(cache=True, nogil=True)
def sample_cells(pos, vel, cs, n_species, n_cells, f, acc):
    """Add every particle to acc[cell, species, field] (fields F_*: count, sums of u, u^2, u_0 u_1, pos);
    velocities are multiplied by f first (the pending rescale of the scaled frame, else 1)."""
    f2 = f * f
    for c in range(n_cells):
        for k in range(n_species):
            key = c * n_species + k
            for q in range(cs[key], cs[key + 1]):
                acc[c, k, F_N] += 1.0
                acc[c, k, F_U0] += vel[q, 0] * f
                acc[c, k, F_U1] += vel[q, 1] * f
                acc[c, k, F_U2] += vel[q, 2] * f
                acc[c, k, F_UU0] += vel[q, 0] * vel[q, 0] * f2
                acc[c, k, F_UU1] += vel[q, 1] * vel[q, 1] * f2
                acc[c, k, F_UU2] += vel[q, 2] * vel[q, 2] * f2
                acc[c, k, F_U01] += vel[q, 0] * vel[q, 1] * f2
                acc[c, k, F_POS] += pos[q]


@njit(cache=True, nogil=True)
def collide_cells(vel, cs, n_species, n_cells, pa, pb, pref, alpha, mua, mub, mred, dim, dtau, rng, vmax, cum, cnt,
                  pair_cnt, closs):
    """Collide every cell over dtau (:func:`collide_cell`); closs[c] = energy the cell dissipated (u units).

    Returns the total dissipated energy.  The arrays are (cell, species)-sorted, cs the start offsets."""
    cell_off = np.zeros(n_species + 1, dtype=np.int64)
    tot = 0.0
    for c in range(n_cells):
        base = c * n_species
        for k in range(n_species + 1):
            cell_off[k] = cs[base + k]
        for k in range(n_species):
            vm = 0.0
            for q in range(cell_off[k], cell_off[k + 1]):
                v2 = vel[q, 0] ** 2 + vel[q, 1] ** 2 + vel[q, 2] ** 2
                if v2 > vm:
                    vm = v2
            vmax[k] = np.sqrt(vm)
        loss = collide_cell(vel, cell_off, pa, pb, pref, alpha, mua, mub, mred, dim, dtau, rng, vmax, cum, cnt,
                            pair_cnt)
        closs[c] = loss
        tot += loss
    return tot


@njit(cache=True, nogil=True)
def drive_cells(vel, spec, cs, n_species, n_cells, mass, dim, kicks, rng, closs, buf, sc, cnt):
    """The locally balanced stochastic driving: return closs[c] to cell c as kicks (:func:`kick_cell`).

    Returns the energy injected (u units); books E_INJECTED / E_UNRETURNED (true units) in sc."""
    s2 = sc[SCALE] * sc[SCALE]
    tot = 0.0
    for c in range(n_cells):
        loss = closs[c]
        if loss > 0.0:
            lo = cs[c * n_species]
            hi = cs[(c + 1) * n_species]
            if hi - lo < 2:
                sc[E_UNRETURNED] += loss * s2
                cnt[LONE_CELLS] += 1
            else:
                gained = kick_cell(vel, lo, hi, spec, mass, dim, loss, kicks, rng, buf)
                sc[E_INJECTED] += gained * s2
                tot += gained
    return tot


@njit(cache=True, nogil=True)
def run_steps(pos, vel, spec, mass, n_species, pa, pb, pref, alpha, mua, mub, mred, dim, length, n_cells,
              accel, bc, sdev, driving, kicks, scaled, dtau, n_steps, sample_every, acc, rng, sc, cnt, pair_cnt,
              wacc, cs):
    """``n_steps`` steps of length dtau; samples into ``acc`` after every ``sample_every``-th step (0: never).

    pos, vel, spec are cell-sorted on return (and ``cs`` holds the (cell, species) start offsets).
    Mutates every array argument; returns nothing.  See the module docstring for the step.
    """
    n = pos.size
    pos2 = np.empty_like(pos)
    vel2 = np.empty_like(vel)
    spec2 = np.empty_like(spec)
    pa_ = pos
    va_ = vel
    sa_ = spec
    pb_ = pos2
    vb_ = vel2
    sb_ = spec2
    swapped = False
    npt = pa.size
    cum = np.empty(max(npt, 1))
    vmax = np.zeros(n_species)
    closs = np.zeros(n_cells)
    buf = np.empty((n + 1, 3))
    acc_eff = np.empty(n_species)
    s = sc[SCALE]
    rescale = 1.0
    for step in range(n_steps):
        for k in range(n_species):
            acc_eff[k] = accel[k] / (s * s)  # dv = a dt, dt = dtau/s, v = s u  ->  du = (a/s^2) dtau
        e_u = stream(pa_, va_, sa_, mass, acc_eff, length, bc, sdev, dim, dtau, s, rescale, rng, cnt, wacc)
        sc[T_REAL] += dtau / s
        sc[TAU] += dtau
        sort_cells(pa_, va_, sa_, pb_, vb_, sb_, n_species, n_cells, length, cs)
        pa_, pb_ = pb_, pa_
        va_, vb_ = vb_, va_
        sa_, sb_ = sb_, sa_
        swapped = not swapped
        loss_step = collide_cells(va_, cs, n_species, n_cells, pa, pb, pref, alpha, mua, mub, mred, dim, dtau, rng,
                                  vmax, cum, cnt, pair_cnt, closs)
        sc[E_LOST] += loss_step * s * s
        if driving == DRIVE_STOCHASTIC:
            loss_step -= drive_cells(va_, sa_, cs, n_species, n_cells, mass, dim, kicks, rng, closs, buf, sc, cnt)
        e_after = e_u - loss_step
        if scaled:
            # scaled frame: multiply u by f at the start of the next stream so that the kinetic energy in u
            # units returns to E_REF; the true velocities v = s u are unchanged (s -> s/f)
            if e_after > 0.0:
                rescale = np.sqrt(sc[E_REF] / e_after)
                s /= rescale
                sc[SCALE] = s
        cnt[STEPS] += 1
        if sample_every > 0 and (cnt[STEPS] % sample_every) == 0:
            sample_cells(pa_, va_, cs, n_species, n_cells, rescale if scaled else 1.0, acc)
            cnt[SAMPLES] += 1
    if scaled and rescale != 1.0:  # apply the pending rescale so that stored u match sc[SCALE]
        for q in range(n):
            va_[q, 0] *= rescale
            va_[q, 1] *= rescale
            va_[q, 2] *= rescale
    if swapped:
        for q in range(n):
            pos[q] = pa_[q]
            vel[q, 0] = va_[q, 0]
            vel[q, 1] = va_[q, 1]
            vel[q, 2] = va_[q, 2]
            spec[q] = sa_[q]
