"""xoshiro256** random numbers for the compiled DSMC kernels (explicit state, no globals).

Each replica owns a ``uint64[4]`` state array, seeded from a ``numpy.random.SeedSequence``
(:func:`seed_state`), so a run is reproducible whatever thread executes it.  Reference:
D. Blackman and S. Vigna, "Scrambled linear pseudorandom number generators", ACM TOMS 47,
36 (2021).  Uniforms use the top 53 bits.  Normals: the ziggurat method with 256 layers
(G. Marsaglia and W. W. Tsang, "The ziggurat method for generating random variables",
J. Stat. Softw. 5(8), 2000; layer layout of J. A. Doornik, "An improved ziggurat method to
generate normal random samples", 2005), exact: every layer is a box of equal area V, points in
the part of a box under exp(-x^2/2) are accepted (the wedge test evaluates the density itself),
and the base layer's tail beyond R is sampled exactly by Marsaglia's exponential rejection.
One 64-bit draw gives the layer (low 8 bits) and the abscissa (top 53 bits), independent bits.
"""

from __future__ import annotations

import math

import numpy as np
from numba import int64, njit, uint64


def _ziggurat_tables(layers: int = 256, r: float = 3.6541528853610088):
    """x_i (i = 0..layers, x_0 = V/f(R), x_1 = R, x_layers = 0) and f(x_i), f(x) = exp(-x^2/2).

    Layer i >= 1 is the box [0, x_i] x [f(x_i), f(x_(i+1))] of area V; layer 0 is [0, x_0] x [0, f(R)]
    (its part beyond R stands for the tail, of area V - R f(R)).  R and V are Marsaglia-Tsang's
    256-layer R (with V = R f(R) + int_R^inf f exactly, the recursion closes: the top box has area
    V to ~1e-13 relative, checked in tests/dsmc/test_engine.py)."""
    x = np.zeros(layers + 1)
    f = lambda z: np.exp(-0.5 * z * z)  # noqa: E731
    v = r * math.exp(-0.5 * r * r) + math.sqrt(math.pi / 2.0) * math.erfc(r / math.sqrt(2.0))  # V = R f(R) + tail
    x[0] = v / f(r)
    x[1] = r
    for i in range(1, layers - 1):
        x[i + 1] = np.sqrt(-2.0 * np.log(v / x[i] + f(x[i])))
    x[layers] = 0.0
    return x, f(x)


ZIG_X, ZIG_F = _ziggurat_tables()
ZIG_V = float(ZIG_X[0] * ZIG_F[1])  # area of every layer
ZIG_R = float(ZIG_X[1])
# x_(i+1)/x_i: |u| below it is inside the curve for every height of layer i (the fast path)
ZIG_RATIO = np.append(ZIG_X[1:] / ZIG_X[:-1], 0.0)



def seed_state(seq: np.random.SeedSequence) -> np.ndarray:
    """A non-zero xoshiro256 state from a SeedSequence (SplitMix-quality entropy from numpy)."""
    st = seq.generate_state(4, dtype=np.uint64)
    if not st.any():
        st[0] = 1
    return st


@njit(inline="always", cache=True)
def xoshiro(s0, s1, s2, s3):
    """One xoshiro256** step on a state held in registers (same sequence as :func:`next_u64`)."""
    x = s1 * uint64(5)
    result = ((x << uint64(7)) | (x >> uint64(57))) * uint64(9)
    t = s1 << uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = (s3 << uint64(45)) | (s3 >> uint64(19))
    return result, s0, s1, s2, s3


@njit(inline="always", cache=True)
def next_u64(st):
    """One xoshiro256** step on the state array (the step of :func:`xoshiro`, written out: loading and storing
    the four words around a call to it ran slower in the lazy-noise loop, measured)."""
    r, st[0], st[1], st[2], st[3] = xoshiro(st[0], st[1], st[2], st[3])
    return r


@njit(inline="always", cache=True)
def uniform(st):
    """Uniform double in [0, 1)."""
    return float(int64(next_u64(st) >> uint64(11))) * (1.0 / 9007199254740992.0)


@njit(cache=True, _nrt=False)
def _normal_slow(st, i, x):
    """The rare ziggurat branches (~1.2 % of draws): tail (layer 0) or wedge test; nan = reject."""
    if i == 0:  # tail x > R (Marsaglia 1964): a = -ln(U1)/R, accept if -2 ln(U2) > a^2
        while True:
            a = -np.log(1.0 - uniform(st)) / ZIG_R
            b = -np.log(1.0 - uniform(st))
            if b + b > a * a:
                return ZIG_R + a if x > 0.0 else -(ZIG_R + a)
    y = ZIG_F[i] + uniform(st) * (ZIG_F[i + 1] - ZIG_F[i])
    if y < np.exp(-0.5 * x * x):
        return x
    return np.nan


@njit(inline="always", cache=True)
def normal(st):
    """One standard normal (ziggurat, 256 layers, exact); :func:`normal_registers` is the same draw with the
    state in registers (this one through it measured 0.83x against 1.06x the issue-9 kernel in the lazy-noise
    loop, d = 3 stochastic thermostat, at load ~10: within the noise of that machine, so the original is kept)."""
    while True:
        r = next_u64(st)
        i = int64(r & uint64(255))
        u = float(int64(r >> uint64(11))) * (2.0 / 9007199254740992.0) - 1.0  # [-1, 1)
        if abs(u) < ZIG_RATIO[i]:
            return u * ZIG_X[i]
        z = _normal_slow(st, i, u * ZIG_X[i])
        if z == z:
            return z


@njit(inline="always", cache=True)
def normal_registers(s0, s1, s2, s3, st):
    """:func:`normal` with the state in registers (the same sequence); ``st`` carries it through the rare
    slow branch.  Returns (z, s0, s1, s2, s3)."""
    while True:
        r, s0, s1, s2, s3 = xoshiro(s0, s1, s2, s3)
        i = int64(r & uint64(255))
        u = float(int64(r >> uint64(11))) * (2.0 / 9007199254740992.0) - 1.0  # [-1, 1)
        if abs(u) < ZIG_RATIO[i]:
            return u * ZIG_X[i], s0, s1, s2, s3
        st[0], st[1], st[2], st[3] = s0, s1, s2, s3
        z = _normal_slow(st, i, u * ZIG_X[i])
        s0, s1, s2, s3 = st[0], st[1], st[2], st[3]
        if z == z:
            return z, s0, s1, s2, s3


@njit(inline="always", cache=True)
def fill_normals(buf, m, st):
    """buf[:m] = m standard normals: the draws of m :func:`normal` calls, in the same order and bit for bit,
    in one loop with the state in registers.  The fast path always stores and advances the count by its
    acceptance flag, and only the rare slow branch (~1.2 %) leaves the loop body: measured 3.4 ns a normal
    against 6.6 ns for separate :func:`normal_registers` calls (20000 x 3 normals, AMD EPYC, /tmp micro-
    benchmark of session 11; scripts/ab_dsmc_speed.py has the column's whole-step A/B)."""
    s0, s1, s2, s3 = st[0], st[1], st[2], st[3]
    j = 0
    while j < m:
        r, s0, s1, s2, s3 = xoshiro(s0, s1, s2, s3)
        i = int64(r & uint64(255))
        u = float(int64(r >> uint64(11))) * (2.0 / 9007199254740992.0) - 1.0  # [-1, 1)
        x = u * ZIG_X[i]
        buf[j] = x
        ok = abs(u) < ZIG_RATIO[i]
        if not ok:
            st[0], st[1], st[2], st[3] = s0, s1, s2, s3
            z = _normal_slow(st, i, x)
            s0, s1, s2, s3 = st[0], st[1], st[2], st[3]
            if z == z:
                buf[j] = z
                ok = True
        j += 1 if ok else 0
    st[0], st[1], st[2], st[3] = s0, s1, s2, s3


@njit(inline="always", cache=True)
def normal_pair(st):
    """Two independent standard normals."""
    a = normal(st)
    return a, normal(st)


@njit(cache=True)
def uniforms(st, n):
    """n uniforms (for tests of the generator)."""
    out = np.empty(n)
    for i in range(n):
        out[i] = uniform(st)
    return out


@njit(cache=True)
def normals(st, n):
    """n standard normals (for tests of the generator)."""
    out = np.empty(n)
    for i in range(n):
        out[i] = normal(st)
    return out
