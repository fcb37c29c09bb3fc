"""A scipy.stats.qmc engine that draws a shipped (0,2)-sequence progressively, randomised by a
toroidal shift (keeps every prefix's toroidal d2) or Owen scrambling (keeps the sequence property)."""
from __future__ import annotations

import numpy as np
from scipy.stats import qmc

from .. import _core
from ..engine import TMSNetEngine
from .analysis import BITS
from .sets import best, short

SCRAMBLES = ("shift", "owen", None)


class TMSSequenceEngine(TMSNetEngine):
    """The points of shipped sequence `set` in order, as floats value · 2^-32 in [0, 1)^2.

    Parameters
    ----------
    d : int
        Dimension (2).
    set : int
        Which shipped set (0..4).
    m : int
        At most 2^m points before ``reset`` (16: the m16 sets; up to 20 if an m20 set is shipped).
    scramble : "shift", "owen" or None
        "shift": a random toroidal shift on the 2^32 grid (Cranley–Patterson; every prefix keeps its
        toroidal minimum distance). "owen": Owen scrambling of the 32 digits (every aligned block stays
        a net, distances change). None: the points as shipped.
    family : "balanced", "early", "full" or "short"
        "balanced" (default): every prefix about as good as the others; "early": the first 256 points
        keep every r_k >= 0.359 (for low sample counts), the longer prefixes a little less; "full": the
        full 2^16 points keep r_16 >= 0.8 (a good fixed-size net), the prefixes less; "short": the best
        sequence of exactly 2^m points found (one per m, so set 0), for a sample count that never
        passes 2^m (see the data README).
    rng, seed : seed of the randomisation, as for scipy's engines.

    ``random(n)`` continues the sequence; ``random_base2(k)`` returns the next aligned block of 2^k
    points, which is a (0,k,2)-net (with "shift": a net translated by the shift, i.e. every
    elementary interval moved by the shift holds one point); it needs the points drawn so far to be a
    multiple of 2^k.
    """

    def __init__(self, d: int = 2, set: int = 0, *, m: int = 16, scramble: str | None = "shift",  # noqa: A002
                 family: str = "balanced", optimization=None, rng=None, seed=None):
        if rng is None:
            rng = seed
        if d != 2:
            raise ValueError(f"the shipped sequences are two-dimensional, got d = {d}")
        if scramble not in SCRAMBLES:
            raise ValueError(f"scramble must be 'shift', 'owen' or None, got {scramble!r}")
        # The net engine's draw bookkeeping (_check, reset, fast_forward) is reused; its net is not.
        qmc.QMCEngine.__init__(self, d=d, optimization=optimization, rng=rng)
        self.set, self.m, self.scramble, self.family = int(set), int(m), scramble, family
        if family == "short":
            if self.set != 0:
                raise ValueError(f"the short sequences are one per m: set must be 0, got {self.set}")
            self._base = short(self.m)
        else:
            self._base = best(self.m, self.set, family=family)
        self._draw_shift()

    def _draw_shift(self) -> None:
        """Draw the randomisation (at construction and on reset)."""
        if self.scramble == "shift":
            self.shift = self.rng.integers(0, 2**BITS, size=2, dtype=np.uint64).astype(np.uint32)
            pts = _core.toroidal_shift(self._base, self.shift, BITS)
        elif self.scramble == "owen":
            self.owen_seed = int(self.rng.integers(0, 2**63))
            pts = _core.owen_scramble(self._base, BITS, self.owen_seed)
        else:
            pts = self._base
        self.integer_points = pts
        self._points = pts / float(2**BITS)

    def _random(self, n: int = 1, *, workers: int = 1) -> np.ndarray:
        n = int(n)
        self._check(n)
        return self._points[self.num_generated:self.num_generated + n].copy()

    def random_base2(self, m: int) -> np.ndarray:
        n = 2 ** int(m)
        if self.num_generated % n:
            raise ValueError(f"an aligned block of 2^{m} points starts at a multiple of {n}: "
                             f"{self.num_generated} points drawn so far")
        return self.random(n)
