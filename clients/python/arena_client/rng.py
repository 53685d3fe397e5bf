"""Seeded random numbers, bit-identical to the C++ ``arena::Rng`` (server/include/arena/core/rng.h).

xoshiro256** seeded by SplitMix64 from (seed, stream); ``uniform()`` is ``(next >> 11) * 2**-53``; ``normal()`` is
the Marsaglia polar method keeping the spare value.  A Python controller seeded like a C++ one draws the same
numbers, so where the arithmetic allows it behaves identically.
"""
from __future__ import annotations

import math

_MASK = (1 << 64) - 1


def splitmix64(state: int):
    """One SplitMix64 step: returns (new_state, output)."""
    state = (state + 0x9E3779B97F4A7C15) & _MASK
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return state, z ^ (z >> 31)


def _rotl(x: int, k: int) -> int:
    return ((x << k) | (x >> (64 - k))) & _MASK


class Rng:
    """A deterministic generator: xoshiro256** with uniform and Gaussian draws.

    Seeded from a run seed and a stream id (e.g. robot index and purpose), both taken modulo 2**64.
    """

    def __init__(self, seed: int = 0, stream: int = 0):
        s = (seed & _MASK) ^ (((stream & _MASK) * 0xD1342543DE82EF95 + 0x2545F4914F6CDD1D) & _MASK)
        words = []
        for _ in range(4):
            s, w = splitmix64(s)
            words.append(w)
        self._s = words
        self._spare = 0.0
        self._has_spare = False

    def next(self) -> int:
        """Next raw 64-bit value."""
        s = self._s
        result = (_rotl((s[1] * 5) & _MASK, 7) * 9) & _MASK
        t = (s[1] << 17) & _MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = _rotl(s[3], 45)
        return result

    def uniform(self, lo: float = 0.0, hi: float = 1.0) -> float:
        """Uniform double in [lo, hi) (``lo + (hi - lo) * u`` with u in [0, 1), as the C++ computes it)."""
        u = (self.next() >> 11) * 1.1102230246251565e-16  # 0x1.0p-53
        if lo == 0.0 and hi == 1.0:
            return u
        return lo + (hi - lo) * u

    def normal(self) -> float:
        """Standard normal draw (Marsaglia polar method; the spare value is kept)."""
        if self._has_spare:
            self._has_spare = False
            return self._spare
        while True:
            u = self.uniform(-1.0, 1.0)
            v = self.uniform(-1.0, 1.0)
            s = u * u + v * v
            if not (s >= 1.0 or s == 0.0):
                break
        f = math.sqrt(-2.0 * math.log(s) / s)
        self._spare = v * f
        self._has_spare = True
        return u * f

    def state_digest(self) -> int:
        """Mixes the generator's whole state into a hash (for determinism checks)."""
        s = self._s
        return s[0] ^ _rotl(s[1], 13) ^ _rotl(s[2], 29) ^ _rotl(s[3], 41)
