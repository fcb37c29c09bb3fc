"""The exact analysis of a sequence (every prefix's t, d2 and r_k, every aligned block, the worst
prefix), and turning arrays and files into sequences: 2^M points, (N, 2) uint32 on the 2^32 grid."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .. import _core

BITS = 32
MAX_M = 20
_HEX = math.sqrt(3) / 2  # d2·n·√3/2 on the unit torus is the fraction of the hexagonal packing bound


def as_sequence(points, bits: int = BITS) -> np.ndarray:
    """A C-contiguous uint32 (2^M, 2) array, 1 ≤ M ≤ 20: integers below 2^bits, or floats in [0, 1)
    that are multiples of 2^-bits. ValueError with a clear message otherwise."""
    bits = int(bits)
    if not 1 <= bits <= 32:
        raise ValueError(f"bits must be in 1..32, got {bits}")
    try:
        a = np.asarray(points)
    except ValueError:
        raise ValueError("the points are ragged: every point needs 2 coordinates") from None
    if a.dtype == object or a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"a sequence is an array of 2-D points, shape (N, 2); got shape {a.shape}")
    n = a.shape[0]
    if n < 2 or n & (n - 1):
        raise ValueError(f"a sequence has N = 2^M points (M ≥ 1), got {n}")
    if n > 2**MAX_M:
        raise ValueError(f"a sequence has at most 2^{MAX_M} points, got {n}")
    if a.dtype.kind == "f":
        if not np.all(np.isfinite(a)) or a.min() < 0 or a.max() >= 1:
            raise ValueError("float coordinates must lie in [0, 1)")
        scaled = a.astype(np.float64) * float(2**bits)
        if np.any(scaled != np.floor(scaled)):
            raise ValueError(f"float coordinates must be multiples of 2^-{bits}")
        a = scaled.astype(np.uint64)
    elif a.dtype.kind in "iu":
        if a.min() < 0 or int(a.max()) >= 2**bits:
            raise ValueError(f"integer coordinates must lie in [0, 2^{bits})")
    elif a.dtype.kind == "b" or a.dtype.kind not in "iuf":
        raise ValueError(f"coordinates must be numbers, got dtype {a.dtype}")
    return np.ascontiguousarray(a, dtype=np.uint32)


def read_sequence(path, bits: int = BITS) -> np.ndarray:
    """A sequence from a point file: .npy (integers or floats), .json (a list of points or
    {"points": [...]}) or text/CSV, coordinates below 2^bits or floats that are multiples of 2^-bits."""
    from ..io import points as pointsio

    path = Path(path)
    if path.suffix == ".npy" and path.is_file():
        try:
            a = np.load(path, allow_pickle=False)
        except (ValueError, OSError) as e:
            raise ValueError(f"{path}: not a readable .npy file ({e})") from None
        try:
            return as_sequence(a, bits)
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None
    pts = pointsio.read_points(path, int(bits), need_net=False)
    try:
        return as_sequence(pts, bits)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None


@dataclass(frozen=True)
class PrefixStats:
    """The prefix of n = 2^k points: t by counting, exact toroidal d2 on the 2^bits grid (None for one
    point), how many pairs attain it, the first such pair, and r = d2·n·√3/2 / 4^bits."""

    k: int
    n: int
    t: int
    d2: int | None
    pairs: int | None
    pair: tuple[int, int] | None
    r: float | None


@dataclass(frozen=True)
class WorstPrefix:
    """The prefix (of any length n ≥ 2) with the smallest d_min·√n: d2·n exactly, and where."""

    n: int
    bits: int
    d2: int
    d2n: int
    pair: tuple[int, int]

    @property
    def dmin_sqrt_n(self) -> float:
        """d_min·√n on the unit torus."""
        return math.sqrt(self.d2n) / 2**self.bits

    @property
    def r(self) -> float:
        """d2·n·√3/2 on the unit torus: the fraction of the hexagonal packing bound."""
        return self.d2n * _HEX / 4**self.bits


@dataclass(frozen=True)
class SequenceAnalysis:
    m: int
    bits: int
    prefixes: tuple[PrefixStats, ...]
    bad_blocks: tuple[int | None, ...]
    worst: WorstPrefix

    @property
    def n(self) -> int:
        return 2**self.m

    @property
    def is_sequence(self) -> bool:
        """Whether every aligned block of 2^k points, every k ≤ M, is a (0,k,2)-net."""
        return all(b is None for b in self.bad_blocks)

    @property
    def first_bad_block(self) -> tuple[int, int] | None:
        """(k, block index) of the first block that is not a net: smallest k, then smallest index."""
        return next(((k, b) for k, b in enumerate(self.bad_blocks) if b is not None), None)

    @property
    def r(self) -> list[float | None]:
        """r_k for k = 0..M (None for k = 0)."""
        return [p.r for p in self.prefixes]

    def to_dict(self) -> dict:
        d = {"m": self.m, "n": self.n, "bits": self.bits, "is_sequence": self.is_sequence,
             "first_bad_block": list(self.first_bad_block) if self.first_bad_block else None,
             "prefixes": [asdict(p) for p in self.prefixes],
             "worst_prefix": {**asdict(self.worst), "dmin_sqrt_n": self.worst.dmin_sqrt_n, "r": self.worst.r}}
        for p in d["prefixes"]:
            p["pair"] = list(p["pair"]) if p["pair"] else None
        d["worst_prefix"]["pair"] = list(self.worst.pair)
        return d


def analyze_sequence(points, bits: int = BITS) -> SequenceAnalysis:
    """Every power-of-two prefix's t, exact toroidal d2 and r_k; whether every aligned block of every
    size is a net (and the first that is not); the worst d_min·√n over every prefix n = 2..N."""
    a = as_sequence(points, bits)
    m, b, prefixes, bad, (wn, wd2, wd2n, wi, wj) = _core.sequence_analyze(a, int(bits))
    stats = []
    for k, t, dist in prefixes:
        n = 2**k
        if dist is None:
            stats.append(PrefixStats(k, n, t, None, None, None, None))
        else:
            d2, count, i, j = dist
            stats.append(PrefixStats(k, n, t, int(d2), int(count), (int(i), int(j)), d2 * n * _HEX / 4**b))
    return SequenceAnalysis(int(m), int(b), tuple(stats), tuple(bad), WorstPrefix(int(wn), int(b), int(wd2), int(wd2n), (int(wi), int(wj))))


def partners(points, level: int, bits: int = BITS) -> tuple[np.ndarray, np.ndarray]:
    """For the points first in prefix `level` L ≥ 2 (indices 2^(L-1) .. 2^L - 1): the earlier point in the
    same x-strip of width 2^-(L-1) and the earlier one in the same y-strip (indices below 2^(L-1)).

    Both halves of the first 2^L points are (0,L-1,2)-nets, so each such strip holds exactly one earlier
    point and one new one, in opposite halves of the strip: a new point lies within 2^-(L-1) of its
    x-partner's x and of its y-partner's y. ValueError if the points are fewer than 2^L, or if a strip
    holds two points of one half (this checks only the strips, not that the points are a sequence)."""
    a = as_sequence(points, bits)
    top = a.shape[0].bit_length() - 1
    if isinstance(level, bool) or not isinstance(level, (int, np.integer)):
        raise ValueError(f"level must be an integer, got {level!r}")
    L = int(level)
    if top < 2:
        raise ValueError(f"partners need at least 4 points, got {a.shape[0]}")
    if not 2 <= L <= min(top, int(bits) + 1):
        raise ValueError(f"level must be in 2..{min(top, int(bits) + 1)}, got {level}")
    h, shift = 1 << (L - 1), bits - (L - 1)
    out = []
    for c in (0, 1):
        old, new = a[:h, c] >> shift, a[h:2 * h, c] >> shift
        if len(np.unique(old)) != h or len(np.unique(new)) != h:
            raise ValueError(f"the two halves of the first {2 * h} points are not both (0,{L - 1},2)-nets: "
                             f"a strip of width 2^-{L - 1} holds two points of one half")
        strip = np.empty(h, dtype=np.int64)
        strip[old] = np.arange(h)
        out.append(strip[new])
    return out[0], out[1]


def is_rectangle_completion(points, level: int, bits: int = BITS) -> bool:
    """Whether the new points of `level` pair up as the missing corners of rectangles: if new point i has
    x-partner p and y-partner q, the new point whose x-partner is q has y-partner p (see `partners`)."""
    px, qy = partners(points, level, bits)
    by_x = np.empty_like(px)
    by_x[px] = np.arange(len(px))
    return bool(np.all(qy[by_x[qy]] == px))
