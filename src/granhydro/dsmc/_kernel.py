"""The one DSMC collision loop (numba, ``cache=True``, ``nogil=True``): parameters are data.

One compiled :func:`advance` serves every mixture, dimension, driving and mode: species, pair
tables and modes are arrays and integers, never compile-time constants.  The candidates of one cell
are run by :func:`collide_cell`, the one collision loop of the package: the homogeneous gas is one
cell of it (``advance`` without lazy streaming, weights N_i N_j and N_i^2/2 in ``pref``), and every
cell of the spatial core (:mod:`._spatial_kernel`, Poisson weights N_i (N_i - 1)/2, a random phase
per step) calls the same compiled function.  The lazy-streaming modes (force, shear, noise) run
:func:`_advance_streaming`, one candidate at a time, with the same candidate draw (:func:`_candidate`)
and collision rule (:func:`_collide`).

Particle store (one for every measurement, :class:`granhydro.dsmc.engine.Simulation`):
``vel[N, 3]`` holds u = v/s, with v the true velocity and s = ``sc[SCALE]`` a global factor
(s = 1 except under the Gaussian thermostat, where s keeps the gas energy fixed, so that
rescaling all velocities costs O(1)).  For d = 2 the third column stays exactly 0.  Particles
are sorted by species: species k occupies ``off[k]:off[k+1]`` (species-contiguous blocks: a
particle of species k is drawn as off[k] + one multiply-shift).  ``passive[k]`` flags a tracer
species, ``pos`` the free-flight positions (``track``), ``tlast``/``ilast``/``jlast`` each
particle's streaming clock.  The row layout vel[N, 3] was kept: a candidate reads two 24-byte
rows (two to four cache lines), three component arrays would cost six (reasoned, not measured;
the measured gains came from the draws and the batching below).

Collision scheme (majorant / null-collision, "no-time-counter" in event form; Bird,
*Molecular Gas Dynamics and the Direct Simulation of Gas Flows*, 1994, Sec. 11.1):
pair type p = (i, j) has majorant rate R_p = pref_p * bound * (vmax_i + vmax_j) with
pref_p = w_p sigma_ij^(d-1) B_d / V, w_p = N_i N_j (i != j) or N_i^2/2 (i = j), and
B_d = int dsigma Theta(sigma.g)(sigma.g)/|g| = pi^((d-1)/2)/Gamma((d+1)/2) (2 for disks, pi
for spheres), so that the per-particle collision frequency of species i with j is exactly
n_j sigma_ij^(d-1) B_d <|g|> (Eq. 2.2; the Boltzmann frequency with n_i = N_i/V).  Candidates
arrive at the total rate R = sum_p R_p (deterministic spacing 1/(s R)); a candidate picks p
with probability R_p/R, a random i-particle and a distinct random j-particle, and collides
with probability |g|/(bound (vmax_i + vmax_j)).  ``vmax`` is the exact largest speed of each
species (kept up to date after every velocity change), so |g| <= vmax_i + vmax_j is a true
majorant and the thinning is exact; only lazily streamed particles (force, shear, noise) can
exceed it, and then the candidate collides and the bound grows (counted in ``cnt[EXCEED]``).

Layout of one candidate (why it costs ~13 ns rejected, against ~28 ns before; measured in
``scripts/bench_dsmc.py``): two xoshiro draws with the state in registers -- one 53-bit uniform r
on [0, R) gives the pair type (a branch-free count of cum_p <= r) *and* the thinning variate
(r - cum_(p-1))/pref_p, uniform on [0, bound (vmax_i + vmax_j)) given p, so the majorant is never
recomputed per candidate; one 64-bit draw gives both particles (32 bits each, Lemire's exact
multiply-shift).  Candidates are drawn in batches of up to BATCH that share no particle (a
batch ends before the first candidate that repeats one, which then opens the next batch):
within a batch no collision changes another candidate's velocities, so |g|^2 and the test
thr^2 < |g|^2 (no square root) run ahead in a branch-free loop and the sequential pass visits
only the accepted candidates, in order, at their exact event times.  A change of the majorant
drops the rest of the batch (a drop decided by the past: the chain is that of a one-at-a-time
loop).  With lazy streaming every candidate is visited and streamed first; free-flight positions
alone are settled only for the two particles of a collision (their velocities change only there).

No reference counting in the loops (``_nrt=False`` on every kernel that allocates nothing, and no row
views of the pair tables): numba puts an NRT incref/decref pair (an atomic each) on an array handed to a
helper or sliced into a view inside a loop -- per cell and step in the spatial core, per normal draw in
the kicks.  Without them, same chain bit for bit, the 3D and 2D HCS ran 1.16x and 1.15x and the 3D
stochastic thermostat 1.13x faster than 59571e1 (A/B in one process, scripts/ab_dsmc_speed.py); the
spatial core's share is in the final A/B of benchmarks/dsmc_speed.json.

Collision rule (Eq. 2.3 inverted): sigma is drawn with weight Theta(sigma.g)(sigma.g), and
v_a' = v_a - mu_ba (1 + alpha_ab)(sigma.g) sigma,  v_b' = v_b + mu_ab (1 + alpha_ab)(sigma.g) sigma,
mu_ab = m_a/(m_a + m_b); the energy lost is (1 - alpha_ab^2) m_a m_b/(2(m_a + m_b)) (sigma.g)^2.
A passive species (tracer) changes, its partner does not (Boltzmann-Lorentz limit).

Modes of the loop (lazy streaming between collisions, exact for each term alone, applied when a
particle is touched, and to all particles by :func:`sync_all`): constant acceleration
``accel[k]`` (v += a dt), Lagrangian uniform shear (v_x -= a v_y dt, exact since v_y is
unchanged; with ``sc[SHEAR_PHYS]`` the rate is a fixed physical one seen in the HCS frame,
v_x -= a s v_y dt), white noise of variance ``xi2[k] dt`` per Cartesian component (Eq. 3.6: the
Wiener increment over any interval is exactly Gaussian; one ziggurat normal per component,
:func:`._rng.normal`), free-flight positions (``track``).  The work of the streaming terms is
``sc[W_ACC]``, the collisional loss ``sc[DE_ACC]`` (true units).  Under the Gaussian thermostat
with lazy streaming, s uses each particle's energy as last touched (all are brought up to date
at every chunk boundary): a lag of O(a*^2) per collision time, 1e-4 at a* = 0.05.
"""

from __future__ import annotations

import numpy as np
from numba import int64, njit, uint64

from ._rng import normal
from ._rng import xoshiro as _xoshiro

# slots of the float state vector sc
T_NOW, T_NEXT, SCALE, E_U, E_REF, I_INV, DE_ACC, J_S, SHEAR, BOUND, E_VMAX, SHEAR_PHYS, W_ACC = range(13)
N_SCALARS = 13
RESCALE_AT = 1.1  # Gaussian thermostat: rescale u (O(N)) once the gas energy in u units fell by this factor
# slots of the integer counters cnt (then one collision counter per pair type)
CANDIDATES, COLLISIONS, EXCEED, PAIR0 = 0, 1, 2, 3
BATCH = 64  # candidates drawn ahead (see advance)

MODE_NONE, MODE_GAUSSIAN, MODE_STOCHASTIC = 0, 1, 2


@njit(cache=True, nogil=True, _nrt=False)
def majorant(pa, pb, pref, vmax, bound, cum):
    """Cumulative majorant rates of the pair types (u units); returns the total."""
    tot = 0.0
    for p in range(pa.size):
        tot += pref[p] * bound * (vmax[pa[p]] + vmax[pb[p]])
        cum[p] = tot
    return tot


# rows of the float pair table ptab[row, p] and of the integer one itab[row, p] (see pair_tables)
P_PREF, P_IPREF, P_CUM, P_CLO, P_KA, P_KB, P_LOSS = range(7)
N_PTAB = 7
I_OA, I_OB, I_NA, I_NB, I_SAME = range(5)
N_ITAB = 5
# why collide_cell returned: t_end reached, max_collisions reached, the gas cooled (rescale u, then call again)
STOP_END, STOP_MAX, STOP_RESCALE = 0, 1, 2


@njit(cache=True, nogil=True, _nrt=False)
def pair_tables(off, pa, pb, pref, alpha, mua, mub, mred, cell_weights, ptab, itab):
    """Fill the pair tables of :func:`collide_cell` for the species blocks ``off`` (species k is off[k]:off[k+1]).

    ``cell_weights`` False: ``pref[p]`` already holds w_p sigma_ij^(d-1) B_d/V (the homogeneous gas, w_p =
    N_i N_j or N_i^2/2, set by the caller).  True: ``pref[p]`` is per unit weight and the weights of a cell
    with Poisson populations are applied here, w_p = N_i N_j (i != j) or N_i (N_i - 1)/2 (Bird 1994,
    Sec. 11.1: <N(N-1)> = <N>^2).  Rows: P_PREF (weighted prefactor), P_IPREF (its inverse), P_KA/P_KB
    (mu_ba (1 + alpha), mu_ab (1 + alpha)), P_LOSS ((1 - alpha^2) m_a m_b/(2(m_a + m_b))); I_OA/I_OB first
    index of the a and b species, I_NA/I_NB their counts (b excludes a when i = j), I_SAME (i = j)."""
    for p in range(pa.size):
        i = pa[p]
        j = pb[p]
        ni = off[i + 1] - off[i]
        same = 1 if i == j else 0
        w = 1.0
        if cell_weights:
            w = 0.5 * ni * (ni - 1) if same else float(ni * (off[j + 1] - off[j]))
        pr = w * pref[p]
        ptab[P_PREF, p] = pr
        ptab[P_IPREF, p] = 1.0 / pr if pr > 0.0 else 0.0
        ptab[P_KA, p] = mua[p] * (1.0 + alpha[p])
        ptab[P_KB, p] = mub[p] * (1.0 + alpha[p])
        ptab[P_LOSS, p] = 0.5 * mred[p] * (1.0 - alpha[p] * alpha[p])
        itab[I_OA, p] = off[i]
        itab[I_OB, p] = off[j]
        itab[I_NA, p] = ni
        itab[I_SAME, p] = same
        itab[I_NB, p] = off[j + 1] - off[j] - same


@njit(cache=True, nogil=True, _nrt=False)
def majorant_table(pa, pb, ptab, vmax, bound):
    """Cumulative majorant rates into ptab[P_CUM] (and cum_(p-1) into ptab[P_CLO]); returns the total."""
    tot = 0.0
    for p in range(pa.size):
        ptab[P_CLO, p] = tot
        tot += ptab[P_PREF, p] * bound * (vmax[pa[p]] + vmax[pb[p]])
        ptab[P_CUM, p] = tot
    return tot


@njit(inline="always", cache=True)
def _candidate(s0, s1, s2, s3, rate, ptab, itab, npt):
    """Draw one candidate with two xoshiro draws: its pair type p, particles a, b and squared thinning variate.

    (1) One 53-bit uniform r on [0, R): the pair type p (probability R_p/R, a branch-free count of
    cum_q <= r: the pair type is random, a search loop mispredicts) and, from the remainder, the thinning
    variate: conditional on p, r - cum_(p-1) is uniform on [0, R_p) (Devroye 1986, Non-Uniform Random
    Variate Generation, Sec. II.2), so thr = (r - cum_(p-1))/pref_p is uniform on [0, bound (vmax_i +
    vmax_j)) and the candidate collides when thr < |g|.  (2) One 64-bit draw: the two particles, 32 bits
    each, by Lemire's multiply-shift with its exact rejection (D. Lemire, ACM Trans. Model. Comput. Simul.
    29(1), 2019; a redraw has probability < n/2^32); for i = j, b is uniform over the other N_i - 1.
    The tables are indexed in place (ptab[P_CUM, q], ...): row views cost an NRT incref/decref pair each
    per call of the loop, i.e. per cell and step in the spatial core (module docstring)."""
    r64, s0, s1, s2, s3 = _xoshiro(s0, s1, s2, s3)
    r = float(int64(r64 >> uint64(11))) * (rate / 9007199254740992.0)
    p = 0
    for q in range(npt - 1):
        p += r >= ptab[P_CUM, q]
    ni = itab[I_NA, p]
    nj = itab[I_NB, p]
    mask32 = uint64(0xFFFFFFFF)
    while True:
        r64, s0, s1, s2, s3 = _xoshiro(s0, s1, s2, s3)
        ma = (r64 >> uint64(32)) * uint64(ni)
        mb = (r64 & mask32) * uint64(nj)
        la = ma & mask32
        lb = mb & mask32
        if la >= uint64(ni) and lb >= uint64(nj):
            break
        if la >= (uint64(4294967296) - uint64(ni)) % uint64(ni) and \
                lb >= (uint64(4294967296) - uint64(nj)) % uint64(nj):
            break
    a = itab[I_OA, p] + int64(ma >> uint64(32))
    b = itab[I_OB, p] + int64(mb >> uint64(32))
    b += itab[I_SAME, p] & (b >= a)
    thr = (r - ptab[P_CLO, p]) * ptab[P_IPREF, p]
    return p, a, b, thr * thr, s0, s1, s2, s3


@njit(inline="always", cache=True)
def _impulse(gx, gy, gz, g2, dim, s0, s1, s2, s3):
    """The impact direction sigma (weight Theta(sigma.g)(sigma.g)) as J = (sigma.g) sigma, and (sigma.g)^2.

    d = 3: u uniform on the unit sphere (Marsaglia 1972, two 32-bit halves of one draw, rejection from the
    square: 21 % redraws); sigma = (g_hat + u)/|g_hat + u| is then cosine-weighted on the hemisphere about
    g_hat (the sphere g_hat + u passes through the origin, so the polar angle of sigma is half that of u:
    cos^2 theta is uniform), and J = (w.g) w/|w|^2 with w = g + |g| u needs no orthonormal frame; since
    |w|^2 = 2 w.g for |u| = 1, J = w/2 and (sigma.g)^2 = J.g (no division).
    d = 2: b = sin(theta) uniform on [-1, 1): J = cos(theta) [cos(theta) g + b g_perp]."""
    r64, s0, s1, s2, s3 = _xoshiro(s0, s1, s2, s3)
    if dim == 3:
        mask32 = uint64(0xFFFFFFFF)
        while True:
            ux = float(int64(r64 >> uint64(32))) * (2.0 / 4294967296.0) - 1.0
            uy = float(int64(r64 & mask32)) * (2.0 / 4294967296.0) - 1.0
            q2 = ux * ux + uy * uy
            if q2 < 1.0:
                break
            r64, s0, s1, s2, s3 = _xoshiro(s0, s1, s2, s3)
        gm = np.sqrt(g2)
        h = np.sqrt(1.0 - q2) * gm
        wz = 0.5 * gm * (1.0 - 2.0 * q2)
        # J = (w.g) w/|w|^2 = w/2 exactly (|w|^2 = 2 |g|^2 (1 + n.g_hat) = 2 w.g, n = w/|g| - g_hat), and
        # (sigma.g)^2 = w.g/2 = J.g: no division (the same draws as the former c = w.g/|w|^2 form, which
        # differs only in the last bits: 3D HCS 1.08x faster, scripts/ab_dsmc_speed.py)
        jx = 0.5 * gx + h * ux
        jy = 0.5 * gy + h * uy
        jz = 0.5 * gz + wz
        gn2 = jx * gx + jy * gy + jz * gz
    else:
        bb = float(int64(r64 >> uint64(11))) * (2.0 / 9007199254740992.0) - 1.0
        ct2 = 1.0 - bb * bb
        ct = np.sqrt(ct2)
        jx, jy, jz, gn2 = ct2 * gx - ct * bb * gy, ct2 * gy + ct * bb * gx, 0.0, ct2 * g2
    return jx, jy, jz, gn2, s0, s1, s2, s3


@njit(inline="always", cache=True)
def _collide(vel, a, b, p, i, j, gx, gy, gz, g2, dim, ptab, passive, vmax, cref, s0, s1, s2, s3):
    """The collision rule (Eq. 2.3 inverted) on particles a (species i) and b (species j): draws sigma,
    updates both velocities (b unchanged if species i is passive), raises vmax (speeds relative to the
    reference velocity ``cref``).  Returns the energy lost (u units; 0 for a passive pair), whether a vmax
    grew, and the RNG state."""
    jx, jy, jz, gn2, s0, s1, s2, s3 = _impulse(gx, gy, gz, g2, dim, s0, s1, s2, s3)
    fa = ptab[P_KA, p]  # mu_ba (1 + alpha_ab)
    vax = vel[a, 0] - fa * jx
    vay = vel[a, 1] - fa * jy
    vaz = vel[a, 2] - fa * jz
    vel[a, 0] = vax
    vel[a, 1] = vay
    vel[a, 2] = vaz
    cx, cy, cz = cref[0], cref[1], cref[2]
    va2 = (vax - cx) ** 2 + (vay - cy) ** 2 + (vaz - cz) ** 2
    vb2 = 0.0
    loss = 0.0
    if not passive[i]:
        fb = ptab[P_KB, p]  # mu_ab (1 + alpha_ab)
        vbx = vel[b, 0] + fb * jx
        vby = vel[b, 1] + fb * jy
        vbz = vel[b, 2] + fb * jz
        vel[b, 0] = vbx
        vel[b, 1] = vby
        vel[b, 2] = vbz
        vb2 = (vbx - cx) ** 2 + (vby - cy) ** 2 + (vbz - cz) ** 2
        loss = ptab[P_LOSS, p] * gn2  # (1 - alpha^2) m_a m_b/(2(m_a + m_b)) (sigma.g)^2
    changed = False
    if va2 > vmax[i] * vmax[i]:
        vmax[i] = np.sqrt(va2)
        changed = True
    if vb2 > vmax[j] * vmax[j]:
        vmax[j] = np.sqrt(vb2)
        changed = True
    return loss, changed, s0, s1, s2, s3


@njit(inline="always", cache=True)
def _load_clock(sc):
    """The loop state kept in sc between calls: t, next candidate time, s, E_u, E_ref, I, DE, J."""
    return sc[T_NOW], sc[T_NEXT], sc[SCALE], sc[E_U], sc[E_REF], sc[I_INV], sc[DE_ACC], sc[J_S]


@njit(inline="always", cache=True)
def _store_clock(sc, t, tn, s, eu, iinv, de, js):
    sc[T_NOW] = t
    sc[T_NEXT] = tn
    sc[SCALE] = s
    sc[E_U] = eu
    sc[I_INV] = iinv
    sc[DE_ACC] = de
    sc[J_S] = js


@njit(cache=True, nogil=True, error_model="numpy", _nrt=False)
def collide_cell(vel, pos, jlast, pa, pb, ptab, itab, passive, vmax, cref, cbi, cthr, stamp, dim, gauss, track,
                 phase, rng, sc, pcoll, t_end, max_collisions):
    """The one collision loop: candidates of one cell (or of the whole homogeneous gas) up to t_end.

    The cell's particles of species k are a block (``pair_tables`` holds the blocks and the weighted
    prefactors); ``vmax[k]`` must be the exact largest |u - cref| of species k in the cell (kept exact here),
    for any fixed reference velocity ``cref`` (3,): |g| <= |u_a - cref| + |u_b - cref| is then the majorant.
    Cells take their mean velocity (a tighter bound where the gas flows); the homogeneous gas takes 0.
    State in ``sc`` (slots T_NOW, T_NEXT, SCALE, E_U, E_REF, I_INV, DE_ACC, J_S, BOUND, E_VMAX as in
    :func:`advance`): candidates are spaced 1/(s R) from T_NEXT (``phase``: from T_NOW plus a uniform
    fraction of a spacing, the random phase of a cell's step); ``gauss``: the Gaussian factor s follows
    every loss (E_U -= loss, s = sqrt(E_REF/E_U)); ``track``: free-flight positions settled at each
    collision (clock J_S).  DE_ACC accumulates the loss times s^2 (true units).  Stops at t_end, after
    ``max_collisions`` collisions, or when the energy in u units fell below E_VMAX/RESCALE_AT (the caller
    rescales and calls again); returns (collisions, candidates, STOP_*).  cbi (4, BATCH), cthr (BATCH),
    stamp (N + 1, uint16; stamp[N] holds the batch label) are scratch that persists between calls.

    Batches: up to BATCH candidates are drawn ahead; a batch ends before the first candidate that shares
    a particle with an earlier one of the same batch (that candidate opens the next batch, so no draw is
    lost or chosen by its value).  Within a batch no collision can change another candidate's particles,
    so their |g|^2 and the thinning test thr^2 < |g|^2 run ahead in a branch-free loop (its loads overlap)
    and the sequential pass visits only the accepted ones, in order, at their exact event times.  When the
    majorant changes, the rest of the batch is dropped: a drop decided by the past leaves the
    undrawn-in-effect candidates independent of it, so the chain is that of the one-at-a-time loop.
    With a finite t_end (a cell's step) a batch holds no more candidates than fall before t_end (a bound
    set by the past, like a drop): a cell of the column meets ~30 candidates a step, so a full batch drew
    up to a batch of candidates past t_end for nothing (measured, scripts/ab_dsmc_speed.py in session 11:
    the 3D column 0.96-0.99 and the box 0.97 of the time; same law, other draws).
    """
    npt = pa.size
    n = stamp.size - 1
    t, tn, s, eu, eref, iinv, de, js = _load_clock(sc)
    bound = sc[BOUND]
    e_vmax = sc[E_VMAX]
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    rate = majorant_table(pa, pb, ptab, vmax, bound)
    ncoll = 0
    ncand = 0
    status = STOP_END
    if rate <= 0.0:  # nothing can collide: pure streaming up to t_end
        if t_end < np.inf:
            iinv += (t_end - t) / s
            js += (t_end - t) * s
            t = t_end
        sc[T_NOW] = t
        sc[I_INV] = iinv
        sc[J_S] = js
        return 0, 0, STOP_END
    irate = 1.0 / rate
    dt = irate / s
    dtc = irate / np.sqrt(eref) if eref > 0.0 else 0.0  # Gaussian: dt = dtc sqrt(E_u)
    s_stale = False
    if phase:
        r64, s0, s1, s2, s3 = _xoshiro(s0, s1, s2, s3)
        tn = t + float(int64(r64 >> uint64(11))) * (dt / 9007199254740992.0)
    elif tn < t:
        tn = t + dt
    # cbi rows: 0 pair type, 1 and 2 the particles, 3 the accepted candidates (indexed in place, no row views)
    bid = int64(stamp[n])
    carry = False  # c_*[0] holds the candidate that ended the previous batch
    carry_p, carry_a, carry_b, carry_thr = 0, 0, 0, 0.0
    done = False
    while not done:
        # -- draw a batch --
        bid += 1
        if bid == 65536:  # uint16 stamps (they stay in L1): restart the labels
            stamp[:n] = 0
            bid = 1
        nb = 0
        nacc = 0
        carry_flag = False
        if carry:
            a = cbi[1, 0]
            b = cbi[2, 0]
            stamp[a] = bid
            stamp[b] = bid
            cbi[3, 0] = 0
            nb = 1
            gx = vel[a, 0] - vel[b, 0]
            gy = vel[a, 1] - vel[b, 1]
            gz = vel[a, 2] - vel[b, 2]
            nacc += cthr[0] < gx * gx + gy * gy + gz * gz  # its test at its own turn (after the last batch)
            carry = False
        # no more candidates than the step still holds: candidate k of the batch comes at tn + k dt, so
        # k <= (t_end - tn)/dt (a bound fixed by the past, so ending the batch there leaves the chain's law
        # unchanged, as a drop does; the draws past t_end were discarded unused)
        nbmax = BATCH
        if t_end < np.inf:
            room = (t_end - tn) / dt
            if room < BATCH - 1:
                nbmax = max(int(room) + 1, 1)
        while nb < nbmax:
            p, a, b, thr2, s0, s1, s2, s3 = _candidate(s0, s1, s2, s3, rate, ptab, itab, npt)
            if stamp[a] == bid or stamp[b] == bid:  # shares a particle: it opens the next batch
                carry_p, carry_a, carry_b, carry_thr = p, a, b, thr2
                carry_flag = True
                break
            stamp[a] = bid
            stamp[b] = bid
            cbi[0, nb] = p
            cbi[1, nb] = a
            cbi[2, nb] = b
            cthr[nb] = thr2
            gx = vel[a, 0] - vel[b, 0]
            gy = vel[a, 1] - vel[b, 1]
            gz = vel[a, 2] - vel[b, 2]
            cbi[3, nacc] = nb
            nacc += thr2 < gx * gx + gy * gy + gz * gz  # branch-free compaction
            nb += 1
        # -- the sequential pass: candidate k of the batch happens at tn + (k - knext) dt --
        knext = 0
        drop = False
        for m in range(nacc):
            k = cbi[3, m]
            tk = tn + (k - knext) * dt
            if tk > t_end:
                done = True
                break
            if track:  # s is constant since the last visit: exact for the skipped rejected candidates too
                iinv += (tk - t) / s
                js += (tk - t) * s
            t = tk
            ncand += k - knext + 1
            knext = k + 1
            tn = t + dt
            p = cbi[0, k]
            a = cbi[1, k]
            b = cbi[2, k]
            if track:
                # velocities change only here, so a and b fly freely since their last collision (or chunk
                # boundary) and are settled now
                for q in (a, b):
                    dj = js - jlast[q]
                    pos[q, 0] += vel[q, 0] * dj
                    pos[q, 1] += vel[q, 1] * dj
                    pos[q, 2] += vel[q, 2] * dj
                    jlast[q] = js
            gx = vel[a, 0] - vel[b, 0]
            gy = vel[a, 1] - vel[b, 1]
            gz = vel[a, 2] - vel[b, 2]
            loss, changed, s0, s1, s2, s3 = _collide(vel, a, b, p, pa[p], pb[p], gx, gy, gz,
                                                     gx * gx + gy * gy + gz * gz, dim, ptab, passive, vmax,
                                                     cref, s0, s1, s2, s3)
            if gauss:
                de += loss * (eref / eu)  # s^2 = E_ref/E_u before the loss
                eu -= loss
                if eu > 0.0:
                    # s = sqrt(E_ref/E_u) is only needed where it is used (s_stale); the candidate
                    # spacing 1/(s R) = sqrt(E_u/E_ref)/R costs one square root
                    dt = dtc * np.sqrt(eu)
                    tn = t + dt
                    if track:
                        s = np.sqrt(eref / eu)
                    else:
                        s_stale = True
            else:
                eu -= loss
                de += loss * s * s
            ncoll += 1
            pcoll[p] += 1
            if eu * RESCALE_AT < e_vmax:  # the gas cooled in u units: the caller rescales u (O(N))
                status = STOP_RESCALE
                done = True
                break
            if changed:
                rate = majorant_table(pa, pb, ptab, vmax, bound)
                irate = 1.0 / rate
                dtc = irate / np.sqrt(eref) if eref > 0.0 else 0.0
                if s_stale:
                    s = np.sqrt(eref / eu)
                    s_stale = False
                dt = irate / s
                tn = t + dt
                drop = True
            if ncoll >= max_collisions:
                status = STOP_MAX
                done = True
            if drop or done:
                break
        if not (drop or done):
            # the rejected candidates after the last visited one
            tl = tn + (nb - 1 - knext) * dt
            if tl > t_end:
                done = True
            else:
                if track:
                    iinv += (tl - t) / s
                    js += (tl - t) * s
                ncand += nb - knext
                t = tl
                tn = t + dt
        if drop:
            carry = False
        elif carry_flag:
            cbi[0, 0], cbi[1, 0], cbi[2, 0], cthr[0] = carry_p, carry_a, carry_b, carry_thr
            carry = True
    if status == STOP_END and t_end < np.inf:
        # stopped by t_end: count the candidates with times in (t, t_end] and set the first one after it
        while tn <= t_end:
            ncand += 1
            tn += dt
        if track:
            iinv += (t_end - t) / s
            js += (t_end - t) * s
        t = t_end
    if s_stale:
        s = np.sqrt(eref / eu)
    if status == STOP_RESCALE:
        tn = -np.inf  # the next call starts a fresh spacing at t (the majorant changes with the rescale)
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    stamp[n] = bid
    _store_clock(sc, t, tn, s, eu, iinv, de, js)
    return ncoll, ncand, status


@njit(cache=True, nogil=True, _nrt=False)
def _rescale(vel, pos, jlast, off, mass, passive, vmax, gauss, track, sc):
    """The gas cooled in u units: rescale u (Gaussian thermostat; O(N), exact in c = v/v0) and recompute the
    exact per-species vmax so that the acceptance stays high (also without the thermostat, factor 1)."""
    s = sc[SCALE]
    eref = sc[E_REF]
    js = sc[J_S]
    fsc = s if gauss else 1.0
    if track:  # positions integrate s u dt: settle them before u changes scale
        for q in range(vel.shape[0]):
            dj = js - jlast[q]
            pos[q, 0] += vel[q, 0] * dj
            pos[q, 1] += vel[q, 1] * dj
            pos[q, 2] += vel[q, 2] * dj
            jlast[q] = js
    # the gas momentum (zero up to round-off) is removed first: a thermostat acting on
    # lab-frame velocities would amplify it exponentially (Eq. 3.5 acts on peculiar velocities)
    remove_drift(vel, off, mass, passive)
    eu = 0.0  # recomputed exactly: a tracked sum would carry its round-off through every rescale
    for k in range(off.size - 1):
        vm = 0.0
        for q in range(off[k], off[k + 1]):
            vel[q, 0] *= fsc
            vel[q, 1] *= fsc
            vel[q, 2] *= fsc
            v2 = vel[q, 0] ** 2 + vel[q, 1] ** 2 + vel[q, 2] ** 2
            if v2 > vm:
                vm = v2
            if not passive[k]:
                eu += 0.5 * mass[k] * v2
        vmax[k] = np.sqrt(vm)
    sc[SCALE] = np.sqrt(eref / eu) if gauss else s
    sc[E_U] = eu
    sc[E_VMAX] = eu


def advance(vel, pos, tlast, ilast, jlast, spec, off, mass, passive, pa, pb, pref, alpha, mua, mub, mred, vmax,
            accel, xi2, dim, mode, stream, track, rng, sc, cnt, t_end, max_collisions):
    """Run candidates until the time t_end or max_collisions collisions (whichever first).

    Mutates vel, pos, tlast, ilast, jlast, vmax, rng, sc and cnt in place.  Returns the number
    of collisions done.  Physics: Bird (1994) Sec. 11.1 with the exact majorant (module
    docstring).  Without lazy streaming the homogeneous gas is one cell of :func:`collide_cell`
    (weights N_i N_j and N_i^2/2 in ``pref``); with it (force, shear, noise) every candidate is
    streamed before its test, one at a time, with the same candidate draw and collision rule.

    A Python-level choice among four compiled drivers, one per loop version (:func:`_advance_free`,
    :func:`_advance_gauss`, :func:`_advance_tracked`, :func:`_advance_lazy`): each compiles only its own
    collide_cell specialisation (or the streaming loop), so that a run compiles the loop it uses and
    nothing else (the homogeneous cooling state on a fresh clone: one of the four, 2/3 of the former
    compile of the one entry point that held all of them; ``scripts/profile_compile.py``).  The drivers
    are the former branches of this function, verbatim: the same Markov chain bit for bit."""
    if stream:
        return _advance_lazy(vel, pos, tlast, ilast, jlast, off, pa, pb, pref, alpha, mua, mub, mred, mass, passive,
                             vmax, accel, xi2, dim, mode == MODE_GAUSSIAN, track, rng, sc, cnt, t_end, max_collisions)
    if track:
        drive = _advance_tracked
    elif mode == MODE_GAUSSIAN:
        drive = _advance_gauss
    else:
        drive = _advance_free
    return drive(vel, pos, jlast, off, pa, pb, pref, alpha, mua, mub, mred, mass, passive, vmax, dim,
                 mode == MODE_GAUSSIAN, track, rng, sc, cnt, t_end, max_collisions)


@njit(cache=True, nogil=True)
def _tables(off, pa, pb, pref, alpha, mua, mub, mred):
    """The pair tables of the homogeneous gas (one cell: weights in ``pref``) and the per-pair collision
    counts of one :func:`advance` call."""
    npt = pa.size
    ptab = np.empty((N_PTAB, npt))
    itab = np.empty((N_ITAB, npt), dtype=np.int64)
    pair_tables(off, pa, pb, pref, alpha, mua, mub, mred, False, ptab, itab)
    return ptab, itab, np.zeros(npt, dtype=np.int64)


@njit(cache=True, nogil=True)
def _count(cnt, ncoll, ncand, nexc, pcoll):
    cnt[CANDIDATES] += ncand
    cnt[COLLISIONS] += ncoll
    cnt[EXCEED] += nexc
    for p in range(pcoll.size):
        cnt[PAIR0 + p] += pcoll[p]
    return ncoll


# The three drivers of collide_cell differ only in its flags (loop versioning by call site: without
# positions, track False in every homogeneous run but free flights, the literal flags let LLVM fold the
# clock and position branches out of the hot loop; measured: the runtime track flag cost 3-8 % per
# collision against the former loop, benchmarks/dsmc_kernel_check.json ab_former_loop).  The tracked
# driver passes runtime flags (the spatial core inlines its own copy with literal flags: ._spatial_kernel.collide_cells).
@njit(cache=True, nogil=True)
def _advance_free(vel, pos, jlast, off, pa, pb, pref, alpha, mua, mub, mred, mass, passive, vmax, dim, gauss, track,
                  rng, sc, cnt, t_end, max_collisions):
    """:func:`advance` of a gas without thermostat and positions (literal flags False, False, False)."""
    ptab, itab, pcoll = _tables(off, pa, pb, pref, alpha, mua, mub, mred)
    n = vel.shape[0]
    cref = np.zeros(3)  # speeds are bounded about 0 (the gas drift is removed)
    cbi = np.empty((4, BATCH), dtype=np.int64)
    cthr = np.empty(BATCH)
    stamp = np.zeros(n + 1, dtype=np.uint16)
    ncoll = 0
    ncand = 0
    while True:
        nc, nd, status = collide_cell(vel, pos, jlast, pa, pb, ptab, itab, passive, vmax, cref, cbi, cthr,
                                      stamp, dim, False, False, False, rng, sc, pcoll, t_end,
                                      max_collisions - ncoll)
        ncoll += nc
        ncand += nd
        if status != STOP_RESCALE:
            break
        _rescale(vel, pos, jlast, off, mass, passive, vmax, gauss, track, sc)
    return _count(cnt, ncoll, ncand, 0, pcoll)


@njit(cache=True, nogil=True)
def _advance_gauss(vel, pos, jlast, off, pa, pb, pref, alpha, mua, mub, mred, mass, passive, vmax, dim, gauss, track,
                   rng, sc, cnt, t_end, max_collisions):
    """:func:`advance` under the Gaussian thermostat without positions (literal flags True, False, False)."""
    ptab, itab, pcoll = _tables(off, pa, pb, pref, alpha, mua, mub, mred)
    n = vel.shape[0]
    cref = np.zeros(3)
    cbi = np.empty((4, BATCH), dtype=np.int64)
    cthr = np.empty(BATCH)
    stamp = np.zeros(n + 1, dtype=np.uint16)
    ncoll = 0
    ncand = 0
    while True:
        nc, nd, status = collide_cell(vel, pos, jlast, pa, pb, ptab, itab, passive, vmax, cref, cbi, cthr,
                                      stamp, dim, True, False, False, rng, sc, pcoll, t_end,
                                      max_collisions - ncoll)
        ncoll += nc
        ncand += nd
        if status != STOP_RESCALE:
            break
        _rescale(vel, pos, jlast, off, mass, passive, vmax, gauss, track, sc)
    return _count(cnt, ncoll, ncand, 0, pcoll)


@njit(cache=True, nogil=True)
def _advance_tracked(vel, pos, jlast, off, pa, pb, pref, alpha, mua, mub, mred, mass, passive, vmax, dim, gauss, track,
                     rng, sc, cnt, t_end, max_collisions):
    """:func:`advance` with free-flight positions (runtime flags; any thermostat without lazy streaming)."""
    ptab, itab, pcoll = _tables(off, pa, pb, pref, alpha, mua, mub, mred)
    n = vel.shape[0]
    cref = np.zeros(3)
    cbi = np.empty((4, BATCH), dtype=np.int64)
    cthr = np.empty(BATCH)
    stamp = np.zeros(n + 1, dtype=np.uint16)
    no_phase = n < 0
    ncoll = 0
    ncand = 0
    while True:
        nc, nd, status = collide_cell(vel, pos, jlast, pa, pb, ptab, itab, passive, vmax, cref, cbi, cthr,
                                      stamp, dim, gauss, track, no_phase, rng, sc, pcoll, t_end,
                                      max_collisions - ncoll)
        ncoll += nc
        ncand += nd
        if status != STOP_RESCALE:
            break
        _rescale(vel, pos, jlast, off, mass, passive, vmax, gauss, track, sc)
    return _count(cnt, ncoll, ncand, 0, pcoll)


@njit(cache=True, nogil=True)
def _advance_lazy(vel, pos, tlast, ilast, jlast, off, pa, pb, pref, alpha, mua, mub, mred, mass, passive, vmax,
                  accel, xi2, dim, gauss, track, rng, sc, cnt, t_end, max_collisions):
    """:func:`advance` with lazy streaming (force, shear, noise): :func:`_advance_streaming`."""
    ptab, itab, pcoll = _tables(off, pa, pb, pref, alpha, mua, mub, mred)
    cref = np.zeros(3)
    ncoll, ncand, nexc = _advance_streaming(vel, pos, tlast, ilast, jlast, pa, pb, ptab, itab, mass, passive,
                                            vmax, cref, accel, xi2, dim, gauss, track, rng, sc, pcoll, t_end,
                                            max_collisions)
    return _count(cnt, ncoll, ncand, nexc, pcoll)


@njit(cache=True, nogil=True, _nrt=False)
def _advance_streaming(vel, pos, tlast, ilast, jlast, pa, pb, ptab, itab, mass, passive, vmax, cref, accel, xi2,
                       dim, gauss, track, rng, sc, pcoll, t_end, max_collisions):
    """The loop with lazy streaming (force, shear, noise): every candidate is visited, its two particles
    streamed up to its time, then tested (capped thinning: a streamed particle may outrun vmax, then it
    collides and the bound grows; counted).  Returns (collisions, candidates, exceedances)."""
    npt = pa.size
    t, tn, s, eu, eref, iinv, de, js = _load_clock(sc)
    shear = sc[SHEAR]
    shear_phys = sc[SHEAR_PHYS] != 0.0
    bound = sc[BOUND]
    wst = sc[W_ACC]
    rate = majorant_table(pa, pb, ptab, vmax, bound)
    if rate <= 0.0:  # nothing can collide: pure streaming up to t_end
        if t_end < np.inf:
            sc[I_INV] += (t_end - t) / s
            sc[J_S] += (t_end - t) * s
            sc[T_NOW] = t_end
        return 0, 0, 0
    irate = 1.0 / rate
    dt = irate / s
    dtc = irate / np.sqrt(eref) if eref > 0.0 else 0.0
    if tn < t:
        tn = t + dt
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    ncoll = 0
    ncand = 0
    nexc = 0
    while tn <= t_end and ncoll < max_collisions:
        iinv += (tn - t) / s
        js += (tn - t) * s
        t = tn
        ncand += 1
        tn = t + dt
        p, a, b, thr2, s0, s1, s2, s3 = _candidate(s0, s1, s2, s3, rate, ptab, itab, npt)
        i = pa[p]
        j = pb[p]
        changed = False
        gb = bound * (vmax[i] + vmax[j])  # the majorant of |g| this candidate was drawn with
        # lazy streaming of both particles up to t (inlined: a numba call with a dozen array
        # arguments costs ~100 ns in reference counting), then their positions
        rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
        de_touch = 0.0
        for side in range(2):
            q = a if side == 0 else b
            kq = i if side == 0 else j
            u0x, u0y, u0z = vel[q, 0], vel[q, 1], vel[q, 2]
            dtp = t - tlast[q]
            if dtp > 0.0:
                di = iinv - ilast[q]
                ux = u0x + accel[kq, 0] * di
                uy = u0y + accel[kq, 1] * di
                uz = u0z + accel[kq, 2] * di
                ux -= shear * uy * ((js - jlast[q]) if shear_phys else dtp)
                if xi2[kq] > 0.0:
                    sd = np.sqrt(xi2[kq] * dtp) / s
                    ux += sd * normal(rng)
                    uy += sd * normal(rng)
                    if dim == 3:
                        uz += sd * normal(rng)
                vel[q, 0] = ux
                vel[q, 1] = uy
                vel[q, 2] = uz
            tlast[q] = t
            ilast[q] = iinv
            if track:
                dj = js - jlast[q]
                pos[q, 0] += 0.5 * (u0x + vel[q, 0]) * dj
                pos[q, 1] += 0.5 * (u0y + vel[q, 1]) * dj
                pos[q, 2] += 0.5 * (u0z + vel[q, 2]) * dj
            jlast[q] = js
            if not passive[kq]:
                de_touch += 0.5 * mass[kq] * (vel[q, 0] ** 2 + vel[q, 1] ** 2 + vel[q, 2] ** 2 - u0x * u0x - u0y * u0y
                                             - u0z * u0z)
            v2 = vel[q, 0] ** 2 + vel[q, 1] ** 2 + vel[q, 2] ** 2
            if v2 > vmax[kq] * vmax[kq]:
                vmax[kq] = np.sqrt(v2)
                changed = True
        s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
        eu += de_touch
        wst += de_touch * s * s
        if gauss and eu > 0.0:
            s = np.sqrt(eref / eu)
            dt = irate / s
            tn = t + dt
        gx = vel[a, 0] - vel[b, 0]
        gy = vel[a, 1] - vel[b, 1]
        gz = vel[a, 2] - vel[b, 2]
        g2 = gx * gx + gy * gy + gz * gz
        if g2 > gb * gb:
            nexc += 1  # a lazily streamed particle outran vmax: the candidate collides (capped thinning)
        if thr2 < g2:
            loss, ch, s0, s1, s2, s3 = _collide(vel, a, b, p, i, j, gx, gy, gz, g2, dim, ptab, passive, vmax,
                                                cref, s0, s1, s2, s3)
            changed = changed or ch
            if gauss:
                if loss > 0.0:
                    de += loss * (eref / eu)
                    eu -= loss
                    if eu > 0.0:
                        dt = dtc * np.sqrt(eu)
                        tn = t + dt
                        s = np.sqrt(eref / eu)
            else:
                eu -= loss
                de += loss * s * s
            ncoll += 1
            pcoll[p] += 1
        if changed:
            rate = majorant_table(pa, pb, ptab, vmax, bound)
            irate = 1.0 / rate
            dtc = irate / np.sqrt(eref) if eref > 0.0 else 0.0
            dt = irate / s
            tn = t + dt
    if ncoll < max_collisions and t_end < np.inf:
        iinv += (t_end - t) / s
        js += (t_end - t) * s
        t = t_end
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    _store_clock(sc, t, tn, s, eu, iinv, de, js)
    sc[W_ACC] = wst
    return ncoll, ncand, nexc


@njit(cache=True, nogil=True, _nrt=False)
def sync_all(vel, pos, tlast, ilast, jlast, spec, mass, passive, accel, xi2, dim, stream, track, rng, sc):
    """Bring every particle to the current time (lazy streaming and positions); same code as in advance.

    Written twice on purpose (here and in :func:`_advance_streaming`): the same block as an
    ``inline="always"`` helper gave bit-identical results but ran 1.2x (free cooling) to 2.3x (stochastic
    thermostat) slower in advance (measured when it was written; measured again for the one-loop change:
    0.58x the issue-9 kernel with the helper in both places, 0.87x with it in sync_all only, 1.03x
    without, d = 3 stochastic thermostat).  A change to the streaming must be made in both places."""
    t, iinv, js, s, shear = sc[T_NOW], sc[I_INV], sc[J_S], sc[SCALE], sc[SHEAR]
    shear_phys = sc[SHEAR_PHYS] != 0.0
    de_touch = 0.0
    for q in range(vel.shape[0]):
        k = spec[q]
        u0x, u0y, u0z = vel[q, 0], vel[q, 1], vel[q, 2]
        if stream:
            dtp = t - tlast[q]
            if dtp > 0.0:
                di = iinv - ilast[q]
                ux = u0x + accel[k, 0] * di
                uy = u0y + accel[k, 1] * di
                uz = u0z + accel[k, 2] * di
                ux -= shear * uy * ((js - jlast[q]) if shear_phys else dtp)
                if xi2[k] > 0.0:
                    sd = np.sqrt(xi2[k] * dtp) / s
                    ux += sd * normal(rng)
                    uy += sd * normal(rng)
                    if dim == 3:
                        uz += sd * normal(rng)
                vel[q, 0] = ux
                vel[q, 1] = uy
                vel[q, 2] = uz
            tlast[q] = t
            ilast[q] = iinv
        if track:
            dj = js - jlast[q]
            pos[q, 0] += 0.5 * (u0x + vel[q, 0]) * dj
            pos[q, 1] += 0.5 * (u0y + vel[q, 1]) * dj
            pos[q, 2] += 0.5 * (u0z + vel[q, 2]) * dj
        jlast[q] = js
        if not passive[k]:
            de_touch += 0.5 * mass[k] * (vel[q, 0] ** 2 + vel[q, 1] ** 2 + vel[q, 2] ** 2 - u0x * u0x - u0y * u0y
                                         - u0z * u0z)
    sc[E_U] += de_touch
    sc[W_ACC] += de_touch * s * s


@njit(cache=True, nogil=True, _nrt=False)
def remove_drift(vel, off, mass, passive):
    """Subtract the gas centre-of-mass velocity from every gas particle (passive tracers keep theirs).

    Same arithmetic as the former numpy version (row-by-row momentum sum) in one pass, without
    the boolean-mask copies that cost ~1 ms per call at N = 10^4."""
    px = 0.0
    py = 0.0
    pz = 0.0
    mt = 0.0
    for k in range(off.size - 1):
        if not passive[k]:
            mk = mass[k]
            for q in range(off[k], off[k + 1]):
                px += mk * vel[q, 0]
                py += mk * vel[q, 1]
                pz += mk * vel[q, 2]
            mt += mk * (off[k + 1] - off[k])
    if mt <= 0.0:
        return
    px /= mt
    py /= mt
    pz /= mt
    for k in range(off.size - 1):
        if not passive[k]:
            for q in range(off[k], off[k + 1]):
                vel[q, 0] -= px
                vel[q, 1] -= py
                vel[q, 2] -= pz


@njit(cache=True, nogil=True, _nrt=False)
def species_moments(vel, off, dim, out):
    """Per species k: out[k] = (sum u^2, sum u^4, sum u_x, sum u_y, sum u_z, max |u|^2) in u units."""
    for k in range(off.size - 1):
        s2 = 0.0
        s4 = 0.0
        mx = 0.0
        my = 0.0
        mz = 0.0
        vm = 0.0
        for q in range(off[k], off[k + 1]):
            v2 = vel[q, 0] ** 2 + vel[q, 1] ** 2 + vel[q, 2] ** 2
            s2 += v2
            s4 += v2 * v2
            mx += vel[q, 0]
            my += vel[q, 1]
            mz += vel[q, 2]
            if v2 > vm:
                vm = v2
        out[k, 0] = s2
        out[k, 1] = s4
        out[k, 2] = mx
        out[k, 3] = my
        out[k, 4] = mz
        out[k, 5] = vm


@njit(cache=True, nogil=True)
def accumulate_histograms(vel, off, scale_k, cmax, hist_speed, hist_comp):
    """Histogram the reduced speeds c = |v|/v0 and the components c_x (all d axes) per species.

    scale_k[k] converts u to c for species k; bins are uniform on [0, cmax) (speed) and
    [-cmax, cmax) (components); overflow is dropped (counted by the caller from N)."""
    nb = hist_speed.shape[1]
    nbc = hist_comp.shape[1]
    for k in range(off.size - 1):
        f = scale_k[k]
        for q in range(off[k], off[k + 1]):
            cx, cy, cz = vel[q, 0] * f, vel[q, 1] * f, vel[q, 2] * f
            c = np.sqrt(cx * cx + cy * cy + cz * cz)
            ib = int(c / cmax * nb)
            if ib < nb:
                hist_speed[k, ib] += 1.0
            for comp in (cx, cy):
                ic = int((comp + cmax) / (2.0 * cmax) * nbc)
                if 0 <= ic < nbc:
                    hist_comp[k, ic] += 1.0
