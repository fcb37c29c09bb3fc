"""The point sets the tmsnets_direct integrator draws its 2-D sample dimensions from, by name.

Every pixel sample needs two 2-D points: pair 0 moves the camera ray inside the pixel square, pair 1
picks the point on the emitter. A point set gives, for every lane of the wavefront (lane = pixel·spp + j,
j the sample index inside the pixel), one point per pair, as Dr.Jit arrays.

Our sets are tables of spp points in 32-bit fixed point (value·2^-32), decorrelated as pbrt-v4 pads its
samplers: for every pixel and pair, the sample index j is scrambled by a seeded bijection of [0, spp)
(so pixel position and emitter position are paired at random) and the whole set is moved by a toroidal
shift hashed from (seed, pixel, pair) — a translation on the torus keeps every toroidal distance, so
each pixel sees a net with the d2 of its table. Mitsuba's own samplers (``mitsuba:*``) are called in
exactly the order Mitsuba's ``direct`` integrator calls them, so every sampler runs through the same
light-transport code.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

import numpy as np

import mitsuba as mi
import drjit as dr

MITSUBA_SAMPLERS = ("independent", "stratified", "multijitter", "ldsampler", "orthogonal")
_INV32 = 2.0**-24  # (x >> 8) * 2^-24 is x·2^-32 rounded down to float32: always < 1


def _mix32(*words: int) -> int:
    """A 32-bit hash of Python ints (splitmix64 finaliser), for the per-render keys."""
    h = 0x9E3779B97F4A7C15
    for w in words:
        h = (h ^ (int(w) & 0xFFFFFFFFFFFFFFFF)) * 0xBF58476D1CE4E5B9 & 0xFFFFFFFFFFFFFFFF
        h ^= h >> 31
        h = h * 0x94D049BB133111EB & 0xFFFFFFFFFFFFFFFF
        h ^= h >> 29
    return h & 0xFFFFFFFF


def _key(seed: int, pair: int, salt: int) -> mi.UInt32:
    # Opaque, so that a new seed reuses the compiled kernel.
    return dr.opaque(mi.UInt32, _mix32(seed, pair, salt))


def _tea(a, key):
    # 8 rounds: with Mitsuba's default of 4, TEA of consecutive indices is visibly correlated (lag-1
    # correlation 0.44 over 2^16 indices; 8 rounds: below 0.01), which would correlate the samples of
    # a pixel and the shifts of neighbouring pixels.
    return mi.sample_tea_32(a, key, 8)


def _lowbias32(x):
    """Wellons' lowbias32 integer hash (a bijection of uint32), vectorised."""
    x = x ^ (x >> 16)
    x = x * 0x7FEB352D
    x = x ^ (x >> 15)
    x = x * 0x846CA68B
    return x ^ (x >> 16)


def permute_pow2(i, mask, p):
    """A seeded bijection of [0, mask] (mask = 2^k - 1), Kensler's hash chain ("Correlated Multi-Jittered
    Sampling", 2013) for power-of-two lengths: every step maps the low k bits one-to-one, so no cycle
    walking is needed and the length stays an opaque variable (one kernel for every spp)."""
    i = i ^ p
    i = i * 0xE170893D
    i = i ^ (p >> 16)
    i = i ^ ((i & mask) >> 4)
    i = i ^ (p >> 8)
    i = i * 0x0929EB3F
    i = i ^ (p >> 23)
    i = i ^ ((i & mask) >> 1)
    i = i * (1 | (p >> 27))
    i = i * 0x6935FA69
    i = i ^ ((i & mask) >> 11)
    i = i * 0x74DCB303
    i = i ^ ((i & mask) >> 2)
    i = i * 0x9E501CC3
    i = i ^ ((i & mask) >> 2)
    i = i * 0xC860A3DF
    i = i & mask
    i = i ^ (i >> 5)
    return (i + p) & mask


def to_unit(x):
    """uint32 fixed point -> float32 in [0, 1)."""
    return mi.Float(x >> 8) * _INV32


def _log2_exact(n: int) -> int | None:
    return n.bit_length() - 1 if n > 0 and n & (n - 1) == 0 else None


class Lanes:
    """The wavefront: lane = pixel·spp + j."""

    def __init__(self, n_pixels: int, spp: int):
        self.n_pixels, self.spp = n_pixels, spp
        idx = dr.arange(mi.UInt32, n_pixels * spp)
        k = _log2_exact(spp)
        if k is not None:
            self.pixel = idx >> dr.opaque(mi.UInt32, k)
        else:
            self.pixel = idx // dr.opaque(mi.UInt32, spp)
        self.j = idx - self.pixel * dr.opaque(mi.UInt32, spp)
        self.idx = idx


class _Stream:
    """The 2-D points of one render, handed out pair after pair (``next_2d``)."""

    def __init__(self, fn: Callable[[int], mi.Point2f]):
        self._fn, self._pair = fn, 0

    def next_2d(self) -> mi.Point2f:
        p = self._fn(self._pair)
        self._pair += 1
        return p


@dataclass(frozen=True)
class PointSet:
    name: str
    doc: str
    kind: str  # "table" | "owen" | "random" | "jittered" | "mitsuba"
    table: Callable[[int, int, int], np.ndarray] | None = None  # (m, pair, seed) -> uint32 (2^m, 2)
    sampler: str | None = None

    @property
    def needs_pow2(self) -> bool:
        return self.kind in ("table", "owen")

    def sample_count(self, spp: int) -> int:
        """The spp this set renders with (Mitsuba's samplers round some counts), or ValueError."""
        spp = int(spp)
        if spp < 1:
            raise ValueError(f"spp must be at least 1, got {spp}")
        if self.needs_pow2 and (_log2_exact(spp) is None or spp < 2):
            raise ValueError(f"point set '{self.name}' is a (0,m,2)-net: spp must be a power of two "
                             f"(at least 2), got {spp}")
        if self.kind == "mitsuba":
            return _mitsuba_sampler(self.sampler, spp).sample_count()
        return spp

    def prepare(self, spp: int, seed: int = 0, pairs: int = 2) -> int:
        """Check spp and build the host-side tables now (a clear ValueError before any rendering);
        returns the spp this set renders with."""
        spp = self.sample_count(spp)
        if self.kind == "table":
            for pair in range(pairs):
                self.table_arrays(_log2_exact(spp), pair, int(seed))
        return spp

    def stream(self, lanes: Lanes, seed: int) -> _Stream:
        spp, seed = lanes.spp, int(seed)
        if self.kind == "mitsuba":
            s = _mitsuba_sampler(self.sampler, spp)
            if s.sample_count() != spp:
                raise ValueError(f"{self.name} renders {s.sample_count()} spp, not {spp}")
            s.set_samples_per_wavefront(spp)
            s.seed(seed, lanes.n_pixels * spp)
            return _Stream(lambda pair: s.next_2d())
        if self.kind == "random":
            return _Stream(lambda pair: _random_pair(lanes, seed, pair))
        if self.kind == "jittered":
            return _Stream(lambda pair: _jittered_pair(lanes, seed, pair))
        m = _log2_exact(spp)
        if self.kind == "owen":
            return _Stream(lambda pair: _owen_pair(lanes, m, seed, pair))
        return _Stream(lambda pair: _table_pair(lanes, self.table_arrays(m, pair, seed), seed, pair))

    def table_arrays(self, m: int, pair: int, seed: int):
        t = _cached_table(self.name, m, pair, seed if self._table_uses_seed else 0)
        return mi.UInt32(t[:, 0]), mi.UInt32(t[:, 1])

    @property
    def _table_uses_seed(self) -> bool:
        return self.name == "pmj02bn"

    def base_points(self, m: int, pair: int = 0, seed: int = 0) -> np.ndarray:
        """The table of a 'table' set as uint32 (2^m, 2) fixed point (for d_min and the tests)."""
        if self.kind == "owen":
            return _sobol_table(m)
        if self.kind != "table":
            raise ValueError(f"point set '{self.name}' has no fixed table")
        return _cached_table(self.name, m, pair, seed if self._table_uses_seed else 0)


def _net_fixed(pts: np.ndarray, m: int) -> np.ndarray:
    """Integer points on the 2^m grid -> 32-bit fixed point."""
    return (np.asarray(pts, dtype=np.uint64) << np.uint64(32 - m)).astype(np.uint32)


def _construction_points(name: str, m: int) -> np.ndarray:
    import tmsnets as tn

    return tn.construction(name, m).points()


def _best_points(m: int) -> np.ndarray:
    from tmsnets import catalog

    return catalog.entry_points(catalog.best(m))


def _sequence_module():
    try:
        from tmsnets import sequence
    except ImportError as e:
        raise ValueError("this point set needs tmsnets.sequence, which this build does not have") from e
    return sequence


@functools.lru_cache(maxsize=256)
def _cached_table(name: str, m: int, pair: int, seed: int) -> np.ndarray:
    t = np.ascontiguousarray(_TABLES[name](m, pair, seed), dtype=np.uint32)
    if t.shape != (2**m, 2):
        raise ValueError(f"point set '{name}' gave shape {t.shape} for m = {m}, expected ({2**m}, 2)")
    t.setflags(write=False)
    return t


# (m, pair, seed) -> uint32 (2^m, 2), 32-bit fixed point. One entry per table set.
_TABLES: dict[str, Callable[[int, int, int], np.ndarray]] = {
    "best": lambda m, pair, seed: _net_fixed(_best_points(m), m),
    "new": lambda m, pair, seed: _net_fixed(_construction_points("new", m), m),
    "gk08": lambda m, pair, seed: _net_fixed(_construction_points("gk08", m), m),
    "sequence": lambda m, pair, seed: _sequence_module().best(m, pair),
    "sequence-full": lambda m, pair, seed: _sequence_module().best(m, pair, family="full"),
    "sequence-early": lambda m, pair, seed: _sequence_module().best(m, pair, family="early"),
    "pmj02bn": lambda m, pair, seed: _sequence_module().baseline("pmj02bn", m, _mix32(seed, pair, 7)),
}


def _table_pair(lanes: Lanes, table, seed: int, pair: int) -> mi.Point2f:
    x, y = _table_pair_u32(lanes, table, seed, pair)
    return mi.Point2f(to_unit(x), to_unit(y))


def _table_pair_u32(lanes: Lanes, table, seed: int, pair: int):
    tx, ty = table
    mask = dr.opaque(mi.UInt32, lanes.spp - 1)
    perm_seed, _ = _tea(lanes.pixel, _key(seed, pair, 1))
    j = permute_pow2(lanes.j, mask, perm_seed)
    sx, sy = _tea(lanes.pixel, _key(seed, pair, 2))
    x = dr.gather(mi.UInt32, tx, j) + sx  # uint32 arithmetic wraps: a toroidal shift
    y = dr.gather(mi.UInt32, ty, j) + sy
    return x, y


def _owen(v, m: int, key):
    """Nested uniform (Owen) scrambling of a 32-bit fixed-point coordinate whose low 32-m bits are 0:
    digit i (from the top) is flipped by a hash of the digits above it; the digits below m of the
    input are all 0, so the scrambled ones are uniform bits hashed from the whole m-digit prefix."""
    out = mi.UInt32(0)
    for i in range(m):
        prefix = (v >> (32 - i)) if i else mi.UInt32(0)
        flip = _lowbias32((prefix | (1 << i)) ^ key) >> 31
        out = out | ((((v >> (31 - i)) & 1) ^ flip) << (31 - i))
    if m < 32:
        tail = _lowbias32(((v >> (32 - m)) | (1 << m)) ^ key ^ 0x5BD1E995)
        out = out | (tail >> m)
    return out


@functools.lru_cache(maxsize=32)
def _sobol_table(m: int) -> np.ndarray:
    return _net_fixed(_construction_points("sobol", m), m)


def _owen_pair(lanes: Lanes, m: int, seed: int, pair: int) -> mi.Point2f:
    x, y = _owen_pair_u32(lanes, m, seed, pair)
    return mi.Point2f(to_unit(x), to_unit(y))


def _owen_pair_u32(lanes: Lanes, m: int, seed: int, pair: int):
    t = _sobol_table(m)
    tx, ty = mi.UInt32(t[:, 0]), mi.UInt32(t[:, 1])
    perm_seed, _ = _tea(lanes.pixel, _key(seed, pair, 3))
    j = permute_pow2(lanes.j, dr.opaque(mi.UInt32, lanes.spp - 1), perm_seed)
    kx, ky = _tea(lanes.pixel, _key(seed, pair, 4))
    x = _owen(dr.gather(mi.UInt32, tx, j), m, kx)
    y = _owen(dr.gather(mi.UInt32, ty, j), m, ky)
    return x, y


def _random_pair(lanes: Lanes, seed: int, pair: int) -> mi.Point2f:
    x, y = _tea(lanes.idx, _key(seed, pair, 5))
    return mi.Point2f(to_unit(x), to_unit(y))


def _grid(n: int) -> tuple[int, int]:
    """The most nearly square a × b = n (a ≥ b)."""
    b = int(np.floor(np.sqrt(n)))
    while n % b:
        b -= 1
    return n // b, b


def _jittered_pair(lanes: Lanes, seed: int, pair: int) -> mi.Point2f:
    a, b = _grid(lanes.spp)
    perm_seed, _ = _tea(lanes.pixel, _key(seed, pair, 6))
    if _log2_exact(lanes.spp) is not None:
        c = permute_pow2(lanes.j, dr.opaque(mi.UInt32, lanes.spp - 1), perm_seed)
    else:
        c = mi.permute_kensler(lanes.j, lanes.spp, perm_seed)
    cx = c % dr.opaque(mi.UInt32, a)
    cy = c // dr.opaque(mi.UInt32, a)
    ux, uy = _tea(lanes.idx, _key(seed, pair, 7))
    # (c + u) / a can round up to 1 in float32; clamp with a select (dr.minimum on floats hits an
    # instruction-selection bug of LLVM 15 on x86).
    one_minus = 1.0 - 2.0**-24
    x = (mi.Float(cx) + to_unit(ux)) / dr.opaque(mi.Float, a)
    y = (mi.Float(cy) + to_unit(uy)) / dr.opaque(mi.Float, b)
    return mi.Point2f(dr.select(x < one_minus, x, one_minus), dr.select(y < one_minus, y, one_minus))


@functools.lru_cache(maxsize=64)
def _mitsuba_sampler_proto(variant: str, name: str, spp: int):
    return mi.load_dict({"type": name, "sample_count": spp})


def _mitsuba_sampler(name: str, spp: int):
    return _mitsuba_sampler_proto(mi.variant(), name, spp).clone()


POINT_SETS: dict[str, PointSet] = {
    "best": PointSet("best", "the catalog's (0,m,2)-net of the size (largest known d_min)", "table"),
    "new": PointSet("new", "the paper's new construction", "table"),
    "gk08": PointSet("gk08", "Part II's permutation net", "table"),
    "sobol-owen": PointSet("sobol-owen", "Sobol' (0,m,2)-net, Owen-scrambled per pixel", "owen"),
    "random": PointSet("random", "independent uniform points (hashed)", "random"),
    "jittered": PointSet("jittered", "one uniform point per cell of the most square a×b grid", "jittered"),
    "sequence": PointSet("sequence", "tmsnets' progressive (0,2)-sequence", "table"),
    "sequence-full": PointSet("sequence-full", "tmsnets' (0,2)-sequence whose full 2^16 points keep r >= 0.8", "table"),
    "sequence-early": PointSet("sequence-early", "tmsnets' (0,2)-sequence whose first 256 points keep r >= 0.359", "table"),
    "pmj02bn": PointSet("pmj02bn", "progressive multi-jittered (0,2) with blue noise", "table"),
    **{f"mitsuba:{s}": PointSet(f"mitsuba:{s}", f"Mitsuba's '{s}' sampler", "mitsuba", sampler=s)
       for s in MITSUBA_SAMPLERS},
}


SEQUENCE_FAMILIES = {"sequence": "balanced", "sequence-full": "full", "sequence-early": "early"}


def _sequence_sets_present(family: str) -> bool:
    """Whether the data folder holds the 2^16-point sets 0 and 1 of `family` (one per dimension pair)."""
    have = {(m, k) for m, k, _ in _sequence_module().available_sets(family=family)}
    return {(16, 0), (16, 1)} <= have


def available() -> list[str]:
    """The names that work in this build: sequence and pmj02bn need tmsnets.sequence, and sequence and
    sequence-full and sequence-early their shipped sets (2^16 points, sets 0 and 1) in the data folder."""
    names = []
    for n in POINT_SETS:
        if n in (*SEQUENCE_FAMILIES, "pmj02bn"):
            try:
                if n in SEQUENCE_FAMILIES and not _sequence_sets_present(SEQUENCE_FAMILIES[n]):
                    continue
                _sequence_module()
            except ValueError:
                continue
        names.append(n)
    return names


def get(name: str) -> PointSet:
    try:
        return POINT_SETS[name]
    except KeyError:
        raise ValueError(f"unknown point set '{name}' (known: {', '.join(POINT_SETS)})") from None
