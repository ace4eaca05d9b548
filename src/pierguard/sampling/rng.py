"""A small explicit-state generator for compiled code (xoshiro256+, Blackman & Vigna 2018).

Compiled loops cannot use a NumPy ``Generator``; they carry this four-word state
instead, seeded from one, so no global random state exists anywhere.
"""

from __future__ import annotations

import numpy as np
from numba import njit, uint64


@njit(cache=True, inline="always")
def _rotl(x, k):
    return (x << uint64(k)) | (x >> uint64(64 - k))


@njit(cache=True)
def next_u64(state):
    """Advance ``state`` in place and return the next 64-bit output."""
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    result = s0 + s3
    t = s1 << uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 45)
    state[0], state[1], state[2], state[3] = s0, s1, s2, s3
    return result


@njit(cache=True)
def uniform(state):
    """A double in [0, 1) from the top 53 bits of the next output."""
    return (next_u64(state) >> uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True)
def unit_ball(state):
    """A point ``(x, y, z)`` uniform in the unit 3-ball (rejection from the cube)."""
    while True:
        x = 2.0 * uniform(state) - 1.0
        y = 2.0 * uniform(state) - 1.0
        z = 2.0 * uniform(state) - 1.0
        if x * x + y * y + z * z <= 1.0:
            return x, y, z


def seed_state(rng: int | np.random.Generator | None) -> np.ndarray:
    """A fresh xoshiro256+ state, shape (4,) uint64, drawn from ``np.random.default_rng(rng)``.

    The words are full 64-bit values (never all zero) and the first 16 outputs are
    discarded, so the first draws are as uniform as the rest.
    """
    generator = np.random.default_rng(rng)
    state = generator.integers(0, 2**64, size=4, dtype=np.uint64, endpoint=False)
    while not state.any():
        state = generator.integers(0, 2**64, size=4, dtype=np.uint64, endpoint=False)
    for _ in range(16):
        next_u64(state)
    return state
