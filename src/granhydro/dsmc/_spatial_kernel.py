"""Compiled kernels of the spatial DSMC (numba, ``cache=True``, ``nogil=True``): parameters are data.

One compiled :func:`run_steps` serves every mixture, dimension, boundary condition and driving.
Layout and units are described in :mod:`granhydro.dsmc.spatial`; in short:

* ``pos[N]``: the position along the one resolved axis (the column's z, the box's x), in [0, L);
  ``vel[N, 3]``: velocities, component 0 along that axis (d = 2: component 2 stays exactly 0);
  ``spec[N]``: species index.  Velocities are stored as u = v/s with a global scale s
  (``sc[SCALE]``; s = 1 unless ``scaled`` is set, the free-cooling scaled frame).
* A step of length dtau (scaled time; dtau = dt when s = 1): stream every particle (constant
  acceleration along axis 0, exact parabolic flights, exact wall-hit times, wall rules) and, in the same
  pass, the (cell, species) key of every particle and the key counts; sort by key (one counting-sort
  scatter into ping-pong buffers, which also sums u per key, so the arrays stay cell-ordered); collide cell by cell (:func:`granhydro.dsmc._kernel.collide_cell`, the one collision
  loop of the package); apply the driving cell by cell; sample.

Collision scheme per cell: the exact-majorant ("null collision") selection of the homogeneous engine
(Bird 1994 Sec. 11.1 in event form), with the cell's own populations: the same compiled
:func:`granhydro.dsmc._kernel.collide_cell` serves the homogeneous gas (one cell, weights N_i N_j and
N_i^2/2) and every cell here, with pair type p = (i, j) of majorant rate R_p = w_p pref_p (vmax_i +
vmax_j), pref_p = F sigma_ij^(d-1) B_d/dz (F = physical particles represented per simulated particle,
per unit transverse area, in the units of the scene), w_p = N_i N_j (i != j) or N_i (N_i - 1)/2 (i = j:
Bird's N(N-1) form, unbiased for Poisson cell populations, <N(N-1)> = <N>^2), vmax_k the exact largest
|u - ubar| of species k in the cell about the cell's mean velocity ubar (raised after every collision),
so |g| <= vmax_i + vmax_j and the thinning (accept with |g|/(vmax_i + vmax_j)) is exact.  Candidates are spaced 1/R in time from
a uniform random phase, so their expected number in a step is R dtau exactly.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._kernel import BATCH, E_VMAX, I_OA, I_OB, N_ITAB, N_PTAB, N_SCALARS as K_SCALARS, collide_cell, pair_tables
from ._kernel import BOUND as K_BOUND
from ._kernel import DE_ACC as K_DE_ACC
from ._kernel import SCALE as K_SCALE
from ._kernel import T_NOW as K_T_NOW
from ._rng import fill_normals, normal, uniform

# The one collision loop, collide_cell, compiled into the cell loop of collide_cells (the same Python function,
# inlined): no call per cell (~100 arguments once the arrays are unpacked) and literal flags (no Gaussian
# factor, no positions, a random phase) whose branches LLVM folds.  Same chain bit for bit; measured
# (scripts/ab_dsmc_speed.py): the 2D column shaped like cases/column_dsmc.toml (30 particles a cell) 0.943 of
# the time, the 3D column 0.982, the box 0.995; the spatial kernels' cold compile unchanged (16.7 s against
# 17.7 s of CPU time, load ~3)
_collide_cell_inline = njit(inline="always", cache=True, nogil=True, error_model="numpy")(collide_cell.py_func)

# boundary rules at each end of the axis
BC_DIFFUSE, BC_SPECULAR, BC_PERIODIC = 0, 1, 2
# bulk drivings
DRIVE_FREE, DRIVE_STOCHASTIC = 0, 1
# how the dissipated energy is returned (stochastic driving)
KICKS_EXPECTED, KICKS_EXACT = 0, 1
# when it is returned: SPLIT_LIE all of it right after the collisions (stream, collide, kick); SPLIT_STRANG half
# right after the collisions and half after the next flight, before the next collisions (stream, kick/2, collide,
# kick/2: the symmetric composition, Strang splitting of collisions and heating); SPLIT_PAIRED, in pairs of steps,
# (stream, collide) then (stream, kick, collide, kick): the first step's loss returned after the second flight,
# the second's right after its collisions, one kick pass per step on average (the pair is time-symmetric about
# each of its two collision stages, so second order as Strang's, at Lie's cost)
SPLIT_LIE, SPLIT_STRANG, SPLIT_PAIRED = 0, 1, 2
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


@njit(cache=True, nogil=True, _nrt=False)
def kick_cell(vel, cs, base, n_species, mass, dim, energy, kicks, rng, buf):
    """Return ``energy`` (u units) to the particles of one cell as white-noise kicks of one common variance
    for every species (the same acceleration variance, Eq. 3.6), the cell momentum unchanged.

    The cell's species blocks are cs[base + k]:cs[base + k + 1] (k < n_species; the (cell, species) sort).
    Kicks a (xi_q - P), xi_q = s_k eta_q (eta standard normal per component, s_k a per-species scale),
    P = sum_r m_r xi_r/M: the mass-weighted mean is removed, so the cell momentum is unchanged.  The
    removal alone would leave particle q the variance a^2 (1 - 2 m_q/M + sum_r m_r^2/M^2) per component:
    less for the heavier species, by O(m_q/M) = O(1/N_cell), which broke the *common* acceleration
    variance of Eq. (3.6) in sparse cells (the bundled column's top cells hold ~12 particles, ~2 of them
    heavy: 0.66 of the light species' share; x1_top10 then moved +3.5 % from 30 to 60 particles per
    cell, 11 SE, benchmarks/dsmc_column_seeds_particles_x2.json).  So the scales are chosen to make every
    particle's variance exactly a^2: s_k^2 = 1/((1 + G)(1 - 2 m_k/M)), G = sum_k N_k m_k^2/(M^2 (1 - 2 m_k/M))
    (then s_k^2 (1 - 2 m_k/M) + sum_r m_r^2 s_r^2/M^2 = 1 for every k), possible when no particle holds half
    the cell's mass; in a cell where one does (e.g. one heavy and two light particles) s_k = 1 (the plain
    removal).  One species: s^2 = N/(N - 1), the same kicks as the plain removal.  ``kicks`` =
    KICKS_EXPECTED: a^2 = 2 E/(d M) (plain removal: 2 E/(d (M - sum m^2/M))), so the *expected* energy
    input equals E (white noise of Eq. 3.6 with xi^2 dt = a^2 set by the cell's dissipation);
    KICKS_EXACT: a solves a^2 A + a B = E with the drawn kicks (A = sum m |xi - P|^2/2,
    B = sum m u.(xi - P)), so the input is E exactly.  Returns the energy actually injected, a^2 A + a B (u units); cells with < 2 particles get
    nothing.  The kicks are Gaussian: two-point kicks (eta = +-1, one random bit per component, the simplified
    weak Euler increments of Kloeden & Platen Eq. 14.1.5) were measured at 0.89x the time per particle-step
    of a 3D column but shifted the bundled column's x1_top10 by +0.68 % (2.9 SE over 10 + 9 seeds), since
    few particles share a dilute cell's dissipated energy and the kicks are not small there; the option was
    removed (benchmarks/dsmc_column_seeds_two_point.json, merge ffb54fc).  The cell's d (hi - lo) normals are
    drawn first into ``buf`` (``fill_normals``, flat: particle lo + r at buf[d r : d r + d]; the same draws, in the
    same order, as one normal per component); then two passes: the kicks with the sums A, B from the raw
    moments, taken per species block (one mass: no per-particle mass load, the masses applied once per block);
    then the mean removal.  KICKS_EXPECTED knows a before the kicks, so the first pass adds a eta to u at once
    and the second subtracts the common a eta_bar; KICKS_EXACT keeps the scaled eta in ``buf`` until a is known.
    """
    lo = cs[base]
    hi = cs[base + n_species]
    if hi - lo < 2 or energy <= 0.0:
        return 0.0
    mt = 0.0
    m2 = 0.0
    for k in range(n_species):
        nk = cs[base + k + 1] - cs[base + k]
        mt += nk * mass[k]
        m2 += nk * mass[k] * mass[k]
    expected = kicks != KICKS_EXACT
    # per-species scales giving every particle the common variance after the mean removal (docstring)
    g = 0.0
    equal = True
    for k in range(n_species):
        nk = cs[base + k + 1] - cs[base + k]
        if nk > 0:
            den = 1.0 - 2.0 * mass[k] / mt
            if den <= 0.0:
                equal = False
            else:
                g += nk * mass[k] * mass[k] / (mt * mt * den)
    if equal:
        a = np.sqrt(2.0 * energy / (dim * mt)) if expected else 0.0
    else:
        a = np.sqrt(2.0 * energy / (dim * (mt - m2 / mt))) if expected else 0.0
    fill_normals(buf, dim * (hi - lo), rng)  # eta of particle lo + r in buf[dim r : dim r + dim] (docstring)
    px = 0.0  # sum m eta
    py = 0.0
    pz = 0.0
    e2 = 0.0  # sum m |eta|^2
    ue = 0.0  # sum m u.eta
    qx = 0.0  # sum m u
    qy = 0.0
    qz = 0.0
    for k in range(n_species):
        bx = 0.0
        by = 0.0
        bz = 0.0
        be = 0.0
        bu = 0.0
        bqx = 0.0
        bqy = 0.0
        bqz = 0.0
        sk = 1.0
        if equal and cs[base + k + 1] > cs[base + k]:
            sk = np.sqrt(1.0 / ((1.0 + g) * (1.0 - 2.0 * mass[k] / mt)))
        for q in range(cs[base + k], cs[base + k + 1]):
            j = dim * (q - lo)
            ex = buf[j] * sk
            ey = buf[j + 1] * sk
            ez = buf[j + 2] * sk if dim == 3 else 0.0
            vx = vel[q, 0]
            vy = vel[q, 1]
            vz = vel[q, 2]
            if expected:
                vel[q, 0] = vx + a * ex
                vel[q, 1] = vy + a * ey
                vel[q, 2] = vz + a * ez
            else:
                buf[j] = ex
                buf[j + 1] = ey
                if dim == 3:
                    buf[j + 2] = ez
            bx += ex
            by += ey
            bz += ez
            be += ex * ex + ey * ey + ez * ez
            bu += vx * ex + vy * ey + vz * ez
            bqx += vx
            bqy += vy
            bqz += vz
        m = mass[k]
        px += m * bx
        py += m * by
        pz += m * bz
        e2 += m * be
        ue += m * bu
        qx += m * bqx
        qy += m * bqy
        qz += m * bqz
    px /= mt
    py /= mt
    pz /= mt
    A = 0.5 * (e2 - mt * (px * px + py * py + pz * pz))  # sum m |eta - eta_bar|^2 / 2
    B = ue - (qx * px + qy * py + qz * pz)  # sum m u.(eta - eta_bar)
    if expected:
        dx = a * px
        dy = a * py
        dz = a * pz
        for q in range(lo, hi):
            vel[q, 0] -= dx
            vel[q, 1] -= dy
            vel[q, 2] -= dz
    else:
        if A <= 0.0:
            return 0.0
        a = 2.0 * energy / (B + np.sqrt(B * B + 4.0 * A * energy))  # positive root of A a^2 + B a - E = 0
        for q in range(lo, hi):
            j = dim * (q - lo)
            vel[q, 0] += a * (buf[j] - px)
            vel[q, 1] += a * (buf[j + 1] - py)
            if dim == 3:
                vel[q, 2] += a * (buf[j + 2] - pz)
    return a * a * A + a * B


@njit(cache=True, nogil=True, _nrt=False)
def _wall_hit(vel, q, k, end, vhit, mass, bc, sdev, rng, dim, scale, cnt, wacc):
    """Particle q of species k hits end 0 (low) or 1 (high) with normal velocity vhit (u units): the wall
    rule, then the books wacc[end] (hits, energy into the gas and momentum to the wall, true units)."""
    m = mass[k]
    e_in = 0.5 * m * (vhit * vhit + vel[q, 1] ** 2 + vel[q, 2] ** 2)
    if bc[end] == BC_SPECULAR:
        vel[q, 0] = -vhit
    else:  # diffuse: flux-weighted Maxwellian normal component, Maxwellian tangential ones
        sd = sdev[end, k]
        vn = sd * np.sqrt(-2.0 * np.log(1.0 - uniform(rng)))
        vel[q, 0] = vn if end == 0 else -vn
        vel[q, 1] = sd * normal(rng)
        vel[q, 2] = sd * normal(rng) if dim == 3 else 0.0
    e_out = 0.5 * m * (vel[q, 0] ** 2 + vel[q, 1] ** 2 + vel[q, 2] ** 2)
    wacc[end, W_HITS] += 1.0
    wacc[end, W_ENERGY] += (e_out - e_in) * scale * scale
    wacc[end, W_MOMENTUM] += m * abs(vhit - vel[q, 0]) * scale
    cnt[WALL_HITS] += 1


@njit(cache=True, nogil=True, _nrt=False)
def stream(pos, vel, spec, mass, accel, length, bc, sdev, dim, dtau, scale, rescale, drift, rng, cnt, wacc,
           n_species, n_cells, key, cs, mom, books=True):
    """Move every particle over dtau (u units): exact parabolic flights under accel[k] (along axis 0,
    already divided by s^2), exact wall-hit times, wall rules at each end; velocities are first
    replaced by (u - drift) * ``rescale`` (the scaled frame).  In the same pass: key[q] = cell * S +
    species, cs[key + 1] += 1 (cs must be zero on entry) and mom = sum m u after the step.  Returns the
    kinetic energy after the step (u units).  ``books`` = False (a literal from :func:`run_steps` outside the
    scaled frame, where neither is used, rescale = 1 and drift = 0): no energy, no momentum, no rescale
    (returns 0; the same positions and velocities bit for bit, fewer operations per particle)."""
    n = pos.size
    e_tot = 0.0
    inv = n_cells / length
    h2 = 0.5 * dtau * dtau
    d0, d1, d2 = drift[0], drift[1], drift[2]
    px = 0.0
    py = 0.0
    pz = 0.0
    for q in range(n):
        k = spec[q]
        if books:
            vz = (vel[q, 0] - d0) * rescale
            vy = (vel[q, 1] - d1) * rescale
            vw = (vel[q, 2] - d2) * rescale
            vel[q, 1] = vy
            vel[q, 2] = vw
        else:
            vz = vel[q, 0]
            vy = 0.0
            vw = 0.0
        z = pos[q]
        g = -accel[k]  # g >= 0: acceleration towards the low end
        znew = z + vz * dtau - g * h2
        if znew >= 0.0 and z + vz * dtau < length:
            # no wall within the step: z(t) <= z + vz t (g >= 0) stays below L, and the concave z(t) is
            # >= 0 at both ends of the step, so inside it (the common case, one branch)
            z = znew
            vz = vz - g * dtau
        else:
            vel[q, 0] = vz
            z, vz = _flight_with_walls(pos, vel, q, k, z, vz, g, mass, length, bc, sdev, dim, dtau, scale, rng,
                                       cnt, wacc)
            if books:
                vy = vel[q, 1]
                vw = vel[q, 2]
        pos[q] = z
        vel[q, 0] = vz
        if books:
            m = mass[k]
            e_tot += 0.5 * m * (vz * vz + vy * vy + vw * vw)
            px += m * vz
            py += m * vy
            pz += m * vw
        c = int(z * inv)
        if c >= n_cells:
            c = n_cells - 1
        kk = c * n_species + k
        key[q] = kk
        cs[kk + 1] += 1
    mom[0] = px
    mom[1] = py
    mom[2] = pz
    return e_tot


@njit(cache=True, nogil=True, _nrt=False)
def _flight_with_walls(pos, vel, q, k, z, vz, g, mass, length, bc, sdev, dim, dtau, scale, rng, cnt, wacc):
    """The flight of particle q over dtau when it may meet a wall: exact parabolic pieces between exact
    hit times, the wall rule at each hit.  Returns the final (z, vz); vel[q, 1:] hold the tangential ones."""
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
            _wall_hit(vel, q, k, 1, vhit, mass, bc, sdev, rng, dim, scale, cnt, wacc)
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
            _wall_hit(vel, q, k, 0, vhit, mass, bc, sdev, rng, dim, scale, cnt, wacc)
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
    return z, vz


@njit(cache=True, nogil=True, _nrt=False)
def sort_cells(pos, vel, spec, key, pos2, vel2, spec2, cs, fill, usum):
    """Counting sort by key (from :func:`stream`, with the key counts in cs[key + 1]) into (pos2, vel2,
    spec2); on return cs[key] holds the start offsets and usum[key] the sum of u over each key.

    Three passes: the destinations (the one chain through fill, kept in ``key``, which is not needed after),
    the scatter (independent stores), then usum over each sorted block, which adds in the source order of
    the former one-pass form, so the same sums bit for bit (measured: 6.3 against 8.2 ns a particle on a
    3D column's post-flight keys, session 11)."""
    nk = fill.size
    for i in range(nk):
        cs[i + 1] += cs[i]
        fill[i] = cs[i]
    n = pos.size
    for q in range(n):
        kk = key[q]
        r = fill[kk]
        fill[kk] = r + 1
        key[q] = r
    for q in range(n):
        r = key[q]
        pos2[r] = pos[q]
        vel2[r, 0] = vel[q, 0]
        vel2[r, 1] = vel[q, 1]
        vel2[r, 2] = vel[q, 2]
        spec2[r] = spec[q]
    for i in range(nk):
        sx = 0.0
        sy = 0.0
        sz = 0.0
        for r in range(cs[i], cs[i + 1]):
            sx += vel2[r, 0]
            sy += vel2[r, 1]
            sz += vel2[r, 2]
        usum[i, 0] = sx
        usum[i, 1] = sy
        usum[i, 2] = sz


@njit(cache=True, nogil=True, _nrt=False)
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




@njit(cache=True, nogil=True, _nrt=False)
def collide_cells(vel, cs, n_species, n_cells, pa, pb, pref, alpha, mua, mub, mred, dim, dtau, rng, usum, cnt,
                  pair_cnt, closs, work):
    """Collide every cell over dtau with the one collision loop (:func:`._kernel.collide_cell`, Poisson
    cell weights, a random phase per cell); closs[c] = energy the cell dissipated (u units).

    The arrays are (cell, species)-sorted, cs the start offsets, usum the sum of u per (cell, species) from
    the sort.  The majorant of a cell is taken about its mean velocity ubar: vmax_k = max |u - ubar| over
    species k, exact (|g| <= |u_a - ubar| + |u_b - ubar|), and much tighter than max |u| where the gas
    flows (the clustering HCS box).  ``work`` holds the scratch (:func:`collision_scratch`).  Returns the
    total dissipated energy."""
    ptab, itab, cbi, cthr, stamp, csc, vmax, cell_off, passive, dpos, djl, cref = work
    for k in range(csc.size):
        csc[k] = 0.0
    csc[K_SCALE] = 1.0
    csc[K_BOUND] = 1.0
    csc[E_VMAX] = -np.inf  # never a global rescale inside a cell
    tot = 0.0
    ncand = 0
    no_limit = np.iinfo(np.int64).max
    for c in range(n_cells):
        base = c * n_species
        for k in range(n_species + 1):
            cell_off[k] = cs[base + k] - cs[base]
        lo = cs[base]
        ncell = cs[base + n_species] - lo
        cx = 0.0
        cy = 0.0
        cz = 0.0
        for k in range(n_species):
            cx += usum[base + k, 0]
            cy += usum[base + k, 1]
            cz += usum[base + k, 2]
        if ncell > 0:
            cx /= ncell
            cy /= ncell
            cz /= ncell
        cref[0] = cx
        cref[1] = cy
        cref[2] = cz
        for k in range(n_species):
            # two interleaved maxima (even and odd particles): two independent compare chains instead of
            # one; a maximum does not depend on the order, so vmax is the same number
            vm = 0.0
            vm1 = 0.0
            q = lo + cell_off[k]
            qe = lo + cell_off[k + 1]
            while q + 1 < qe:
                v2 = (vel[q, 0] - cx) ** 2 + (vel[q, 1] - cy) ** 2 + (vel[q, 2] - cz) ** 2
                w2 = (vel[q + 1, 0] - cx) ** 2 + (vel[q + 1, 1] - cy) ** 2 + (vel[q + 1, 2] - cz) ** 2
                vm = v2 if v2 > vm else vm
                vm1 = w2 if w2 > vm1 else vm1
                q += 2
            if q < qe:
                v2 = (vel[q, 0] - cx) ** 2 + (vel[q, 1] - cy) ** 2 + (vel[q, 2] - cz) ** 2
                vm = v2 if v2 > vm else vm
            vmax[k] = np.sqrt(vm1 if vm1 > vm else vm)
        pair_tables(cell_off, pa, pb, pref, alpha, mua, mub, mred, True, ptab, itab)
        for p in range(pa.size):  # particle indices of the cell's blocks
            itab[I_OA, p] += lo
            itab[I_OB, p] += lo
        csc[K_T_NOW] = 0.0
        csc[K_DE_ACC] = 0.0
        nc, nd, st = _collide_cell_inline(vel, dpos, djl, pa, pb, ptab, itab, passive, vmax, cref, cbi, cthr, stamp,
                                          dim, False, False, True, rng, csc, pair_cnt, dtau, no_limit)
        ncand += nd
        cnt[COLLISIONS] += nc
        loss = csc[K_DE_ACC]
        closs[c] = loss
        tot += loss
    cnt[CANDIDATES] += ncand
    return tot


def collision_scratch(n: int, n_species: int, npt: int):
    """Scratch arrays of :func:`collide_cells` for n particles, S species and npt pair types."""
    return (np.empty((N_PTAB, npt)), np.empty((N_ITAB, npt), dtype=np.int64), np.empty((4, BATCH), dtype=np.int64),
            np.empty(BATCH), np.zeros(n + 1, dtype=np.uint16), np.zeros(K_SCALARS), np.zeros(n_species),
            np.zeros(n_species + 1, dtype=np.int64), np.zeros(n_species, dtype=np.bool_), np.zeros((1, 3)),
            np.zeros(1), np.zeros(3))


@njit(cache=True, nogil=True, _nrt=False)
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
                gained = kick_cell(vel, cs, c * n_species, n_species, mass, dim, loss, kicks, rng, buf)
                sc[E_INJECTED] += gained * s2
                tot += gained
    return tot


@njit(cache=True, nogil=True)
def run_steps(pos, vel, spec, mass, n_species, pa, pb, pref, alpha, mua, mub, mred, dim, length, n_cells,
              accel, bc, sdev, driving, kicks, split, scaled, dtau, n_steps, sample_every, acc, rng, sc, cnt, pair_cnt,
              wacc, cs, work, bufs):
    """``n_steps`` steps of length dtau; samples into ``acc`` after every ``sample_every``-th step (0: never).

    pos, vel, spec are cell-sorted on return (and ``cs`` holds the (cell, species) start offsets).
    ``work`` is :func:`collision_scratch`, ``bufs`` = :func:`step_buffers` (pos2, vel2, spec2, key, fill, usum,
    closs, the flat kick buffer, pending; allocated once per replica).  ``pending[c]`` (``bufs[BUF_PENDING]``) is
    the part of cell c's last dissipation still to be returned before the next collisions, carried from one call
    to the next: half of it with SPLIT_STRANG, all of it after the first step of a pair with SPLIT_PAIRED.
    Mutates every array argument; returns nothing.  See the module docstring.
    """
    n = pos.size
    pos2, vel2, spec2, key, fill, usum, closs, buf, pending = bufs
    strang = driving == DRIVE_STOCHASTIC and split == SPLIT_STRANG
    paired = driving == DRIVE_STOCHASTIC and split == SPLIT_PAIRED
    pa_ = pos
    va_ = vel
    sa_ = spec
    pb_ = pos2
    vb_ = vel2
    sb_ = spec2
    swapped = False
    acc_eff = np.empty(n_species)
    s = sc[SCALE]
    rescale = 1.0
    drift = np.zeros(3)
    mom = np.zeros(3)
    mtot = 0.0
    for q in range(n):
        mtot += mass[spec[q]]
    # a periodic gas in the scaled frame: its centre-of-mass velocity (zero up to round-off) is removed at
    # every rescale, else the rescale, which acts on lab-frame u, amplifies it as 1/s(t) until it holds the
    # whole energy (measured: from 1e-13 to 95 % of the energy by tau ~ 100 in a 3D box at alpha = 0.8);
    # Eq. (3.5) acts on peculiar velocities
    fix_drift = scaled and bc[0] == BC_PERIODIC
    for step in range(n_steps):
        for k in range(n_species):
            acc_eff[k] = accel[k] / (s * s)  # dv = a dt, dt = dtau/s, v = s u  ->  du = (a/s^2) dtau
        cs[:] = 0
        if scaled:
            e_u = stream(pa_, va_, sa_, mass, acc_eff, length, bc, sdev, dim, dtau, s, rescale, drift, rng, cnt, wacc,
                         n_species, n_cells, key, cs, mom, True)
        else:  # e_u and mom serve the scaled frame only
            e_u = stream(pa_, va_, sa_, mass, acc_eff, length, bc, sdev, dim, dtau, s, rescale, drift, rng, cnt, wacc,
                         n_species, n_cells, key, cs, mom, False)
        sc[T_REAL] += dtau / s
        sc[TAU] += dtau
        sort_cells(pa_, va_, sa_, key, pb_, vb_, sb_, cs, fill, usum)
        pa_, pb_ = pb_, pa_
        va_, vb_ = vb_, va_
        sa_, sb_ = sb_, sa_
        swapped = not swapped
        gain_first = 0.0
        # paired: the first step of a pair (even count) only collides, the second kicks, collides and kicks
        second = (cnt[STEPS] % 2) == 1
        sample_now = sample_every > 0 and ((cnt[STEPS] + 1) % sample_every) == 0
        if strang or (paired and second):  # the pending energy (half or all of the last step's dissipation), to
            # the particles now in each cell
            gain_first = drive_cells(va_, sa_, cs, n_species, n_cells, mass, dim, kicks, rng, pending, buf, sc, cnt)
        # paired: the pair is symmetric about its collision stages, so its sample is the mean of the states just
        # before and just after the second step's collisions (moments are linear in f: second order); sample_every
        # is even (SpatialDSMC.run), so sampling steps are second steps
        sample_pair = paired and sample_now and second
        if sample_pair:
            sample_cells(pa_, va_, cs, n_species, n_cells, 1.0, acc)
        loss_step = collide_cells(va_, cs, n_species, n_cells, pa, pb, pref, alpha, mua, mub, mred, dim, dtau, rng,
                                  usum, cnt, pair_cnt, closs, work)
        if sample_pair:
            sample_cells(pa_, va_, cs, n_species, n_cells, 1.0, acc)
            cnt[SAMPLES] += 2
        sc[E_LOST] += loss_step * s * s
        loss_step -= gain_first
        if driving == DRIVE_STOCHASTIC:
            # what waits for the next flight: half of this step's loss (strang), all of it after the first step of a
            # pair and nothing after the second (paired); the rest is returned now
            if strang:
                for c in range(n_cells):
                    closs[c] *= 0.5
                    pending[c] = closs[c]
            elif paired:
                for c in range(n_cells):
                    pending[c] = 0.0 if second else closs[c]
            if not (paired and not second):
                loss_step -= drive_cells(va_, sa_, cs, n_species, n_cells, mass, dim, kicks, rng, closs, buf, sc,
                                         cnt)
        e_after = e_u - loss_step
        if scaled:
            # scaled frame: multiply u by f at the start of the next stream so that the kinetic energy in u
            # units returns to E_REF; the true velocities v = s u are unchanged (s -> s/f)
            if fix_drift:  # collisions and kicks conserve momentum: mom is the momentum after the step
                for a in range(3):
                    drift[a] = mom[a] / mtot
                e_after -= 0.5 * mtot * (drift[0] ** 2 + drift[1] ** 2 + drift[2] ** 2)
            if e_after > 0.0:
                rescale = np.sqrt(sc[E_REF] / e_after)
                s /= rescale
                sc[SCALE] = s
        cnt[STEPS] += 1
        if sample_now and not paired:
            sample_cells(pa_, va_, cs, n_species, n_cells, rescale if scaled else 1.0, acc)
            cnt[SAMPLES] += 1
    if scaled and rescale != 1.0:  # apply the pending rescale (and drift removal) so that stored u match sc[SCALE]
        for q in range(n):
            va_[q, 0] = (va_[q, 0] - drift[0]) * rescale
            va_[q, 1] = (va_[q, 1] - drift[1]) * rescale
            va_[q, 2] = (va_[q, 2] - drift[2]) * rescale
    if swapped:
        for q in range(n):
            pos[q] = pa_[q]
            vel[q, 0] = va_[q, 0]
            vel[q, 1] = va_[q, 1]
            vel[q, 2] = va_[q, 2]
            spec[q] = sa_[q]


BUF_PENDING = 8  # index of ``pending`` in the tuple of step_buffers


def step_buffers(n: int, n_species: int, n_cells: int):
    """The per-replica buffers of :func:`run_steps` (allocated once, not per call); ``bufs[BUF_PENDING]`` is
    the dissipated energy per cell still to be returned (u units)."""
    nk = n_cells * n_species
    return (np.empty(n), np.empty((n, 3)), np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64),
            np.empty(nk, dtype=np.int64), np.empty((nk, 3)), np.zeros(n_cells), np.empty(3 * (n + 1)), np.zeros(n_cells))
