"""xoshiro256** random numbers for the compiled DSMC kernels (explicit state, no globals).

Each replica owns a ``uint64[4]`` state array, seeded from a ``numpy.random.SeedSequence``
(:func:`seed_state`), so a run is reproducible whatever thread executes it.  Reference:
D. Blackman and S. Vigna, "Scrambled linear pseudorandom number generators", ACM TOMS 47,
36 (2021).  Uniforms use the top 53 bits; normals the Marsaglia polar method.
"""

from __future__ import annotations

import numpy as np
from numba import int64, njit, uint64



def seed_state(seq: np.random.SeedSequence) -> np.ndarray:
    """A non-zero xoshiro256 state from a SeedSequence (SplitMix-quality entropy from numpy)."""
    st = seq.generate_state(4, dtype=np.uint64)
    if not st.any():
        st[0] = 1
    return st


@njit(inline="always", cache=True)
def next_u64(st):
    s0, s1, s2, s3 = st[0], st[1], st[2], st[3]
    x = s1 * uint64(5)
    result = ((x << uint64(7)) | (x >> uint64(57))) * uint64(9)
    t = s1 << uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = (s3 << uint64(45)) | (s3 >> uint64(19))
    st[0], st[1], st[2], st[3] = s0, s1, s2, s3
    return result


@njit(inline="always", cache=True)
def uniform(st):
    """Uniform double in [0, 1)."""
    return float(int64(next_u64(st) >> uint64(11))) * (1.0 / 9007199254740992.0)


@njit(inline="always", cache=True)
def normal_pair(st):
    """Two independent standard normals (Marsaglia polar method)."""
    while True:
        u = 2.0 * uniform(st) - 1.0
        v = 2.0 * uniform(st) - 1.0
        s = u * u + v * v
        if 0.0 < s < 1.0:
            f = np.sqrt(-2.0 * np.log(s) / s)
            return u * f, v * f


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
    for i in range(0, n, 2):
        a, b = normal_pair(st)
        out[i] = a
        if i + 1 < n:
            out[i + 1] = b
    return out
