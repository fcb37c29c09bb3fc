"""The ``tmsnets`` Mitsuba 3 sampler: our nets for every dimension any integrator asks for.

``import tmsnets.mitsuba`` registers it; then ``<sampler type="tmsnets">`` works in any scene, with
Mitsuba's own ``path``, ``direct``, ``volpath``, ``prb``, ``aov`` and ours::

    <sampler type="tmsnets">
        <string name="strategy" value="padded"/>    <!-- padded | cascade | zsobol -->
        <string name="points" value="best"/>        <!-- which net: best, cascade3, sobol, pmj02bn, ... -->
        <string name="randomize" value="toroidal"/> <!-- toroidal | owen | digital -->
        <integer name="group" value="3"/>           <!-- cascade: dimensions per group (0: one cascade) -->
        <integer name="sample_count" value="64"/>
        <integer name="seed" value="0"/>
    </sampler>

A pixel's samples are the spp points of one net (spp is rounded up to a power of two, with Mitsuba's
warning, as its ``ldsampler`` does). The sampler hands out *dimensions* d = 0, 1, 2, …: ``next_1d``
takes one, ``next_2d`` two. How the net's coordinates feed them is the strategy:

- ``padded`` is the default (with ``points="best"``, ``randomize="toroidal"``); see below.
- ``cascade``: a (0,m,2)-net given as y = σ(x) (every net with t = 0 is one: σ is a
  permutation of the 2^m grid) feeds dimension d with σ^d(x): then every *consecutive* pair of
  dimensions (d, d+1) is the same point set, the net itself — after Paulin et al., "Cascaded Sobol'
  Sampling" (2021), where each consecutive 2-D projection is a (0,m,2)-net. The index j of the sample
  is the same along a cascade, so the structure across pairs is kept. For most nets the pairs two
  apart, (x, σ²(x)), are degenerate (t = m - 1); the nets ``pascal`` and ``cascade3`` (see
  ``tmsnets.search.cascade``) make every three consecutive dimensions a (0,m,3)-net, but their
  dimensions three apart coincide. So the cascade runs in groups of ``group`` dimensions (default 3:
  the (0,m,3)-net of three consecutive dimensions), each group with its own index shuffle, as
  padding does for pairs; ``group`` 0 is one cascade over every dimension. A 2-D request that would
  straddle two groups starts the next group instead (one dimension is skipped), so that every 2-D
  request an integrator makes is a (0,m,2)-net. ``points="best3"`` feeds a
  group with the catalog's (0,m,3)-net of largest 3-D d_min instead.
- ``padded``: each request gets the net with its own per-pixel, per-dimension index shuffle and
  randomisation (pbrt-v4's PaddedSobol and PMJ02BN samplers; ``points="sobol"`` with Owen
  scrambling is PaddedSobol). 1-D requests use the net's x, a stratified projection.
- ``zsobol``: a baseline, pbrt-v4's default ZSobol sampler (after Ahmed & Wonka 2020): Owen-scrambled
  Sobol' whose index runs along a Morton curve of the pixels, base-4 digits permuted per dimension.
  It needs the film width (property ``film_width``; ``tmsnets render`` and the experiment set it).

Randomisations (every one makes each sample uniform in [0,1)^d, so every strategy is unbiased):
``owen`` — nested scrambling (the hash-based scrambler of Laine and Karras as in pbrt-v4), keeps t;
``digital`` — a random XOR shift, keeps t; ``toroidal`` — a random Cranley–Patterson rotation, keeps
every toroidal distance (d_min) but not the strata.

The dimension index and each lane's sample index in its pixel are Dr.Jit variables of the object,
so Mitsuba's symbolic loops carry them as loop state: every bounce gets its own dimensions. One
cascade (``group`` 0) serves ``DIMENSIONS`` distinct dimensions; past that it cycles through them
again with new randomisation (unbiased, but correlated with the first ones: no integrator here comes
close). A render is one pass: more than 2^32 samples, or an integrator's ``samples_per_pass`` below
spp, is refused.
"""
from __future__ import annotations

import functools
import itertools

import numpy as np

import drjit as dr
import mitsuba as mi

from . import pointsets
from .plugins import register_once
from .pointsets import _log2_exact, _lowbias32, _mix32, permute_pow2, to_unit

STRATEGIES = ("cascade", "padded", "zsobol")
RANDOMIZATIONS = ("owen", "digital", "toroidal")
# Nets by name: the catalog's and constructions' (0,m,2)-nets, and our progressive sequences.
CONSTRUCTIONS = ("sobol", "lp", "hammersley")
# pascal: C1 = J, C2 = Sobol's Pascal matrix, whose cascade keeps every 3 consecutive dimensions a
# (0,m,3)-net; cascade3: the linear scramble of it with the largest d_min found (search/cascade.py).
CASCADE_NETS = ("pascal", "cascade3")
# shiftvar: the digital net with the smallest shift-variance figure of merit found (search/shiftvar.py).
POINTS = ("best", "new", "gk08", *CONSTRUCTIONS, *CASCADE_NETS, "shiftvar", "pmj02bn", "sequence", "sequence-full",
          "sequence-early", "best3")
NETS3 = ("best3",)  # (0,m,3)-nets: the catalog's largest 3-D d_min; only for a cascade in groups of <= 3
# The defaults: padded with the best net and a toroidal shift, the most even variant in the path-traced
# experiments (docs/results/pathtracing.md); `group` is the cascade's.
DEFAULTS = {"strategy": "padded", "points": "best", "randomize": "toroidal", "group": 3}
DIMENSIONS = 128  # distinct dimensions of a cascade
MAX_M = {"cascade": 16, "padded": 16, "zsobol": 31}


def _choice(props, name: str, known) -> str:
    value = props.get(name, DEFAULTS[name]) if name in props else DEFAULTS[name]
    value = str(value)
    if value not in known:
        raise ValueError(f"tmsnets sampler: unknown {name} '{value}' (known: {', '.join(known)})")
    return value


@functools.lru_cache(maxsize=64)
def net_table(points: str, m: int) -> np.ndarray:
    """The net `points` of 2^m points as uint32 (2^m, 2), 32-bit fixed point (value·2^-32)."""
    if points in NETS3:
        return cascade_table(points, m, 3)[:2].T.copy()
    if points in CONSTRUCTIONS:
        import tmsnets as tn

        t = pointsets._net_fixed(tn.construction(points, m).points(), m)
    elif points in (*CASCADE_NETS, "shiftvar"):
        import tmsnets as tn
        from ..search import cascade, shiftvar

        if points == "pascal":
            mats = [tn.anti_identity(m), cascade.pascal(m)]
        else:
            mats = (cascade if points == "cascade3" else shiftvar).load(m)["matrices"]
        t = pointsets._net_fixed(tn.digital_net(mats, m), m)
    elif points in pointsets._TABLES:
        t = np.array(pointsets._cached_table(points, m, 0, 0))
    else:
        raise ValueError(f"tmsnets sampler: unknown points '{points}' (known: {', '.join(POINTS)})")
    t = np.ascontiguousarray(t, dtype=np.uint32)
    t.setflags(write=False)
    return t


def net_permutation(points: str, m: int) -> tuple[np.ndarray, np.ndarray]:
    """(x, σ): the net's x on the 2^m grid in table order, and σ with y = σ(x) for every point
    (a ValueError if two points share a column: then it is no (0,m,2)-net)."""
    t = net_table(points, m).astype(np.uint64) >> np.uint64(32 - m)
    x, y = t[:, 0].astype(np.int64), t[:, 1].astype(np.int64)
    if len(np.unique(x)) != len(x) or len(np.unique(y)) != len(y):
        raise ValueError(f"'{points}' at m = {m} has two points in one column or row: not a (0,m,2)-net")
    sigma = np.empty(len(x), dtype=np.int64)
    sigma[x] = y
    return x, sigma


@functools.lru_cache(maxsize=16)
def cascade_table(points: str, m: int, dims: int = DIMENSIONS) -> np.ndarray:
    """uint32 (dims, 2^m): dimension d of sample j is σ^d(x_j), on the grid, in 32-bit fixed point
    (for a 3-D net: its coordinates, dims <= 3)."""
    if points in NETS3:
        if dims > 3:
            raise ValueError(f"tmsnets sampler: '{points}' is a (0,m,3)-net: a cascade group of at most 3")
        from tmsnets import catalog

        p = catalog.entry_points(catalog.best(m, 3)).T[:dims].astype(np.uint64)
        out = (p << np.uint64(32 - m)).astype(np.uint32)
        out.setflags(write=False)
        return out
    x, sigma = net_permutation(points, m)
    rows = np.empty((dims, len(x)), dtype=np.int64)
    rows[0] = x
    for d in range(1, dims):
        rows[d] = sigma[rows[d - 1]]
    out = (rows.astype(np.uint64) << np.uint64(32 - m)).astype(np.uint32)
    out.setflags(write=False)
    return out


def fast_owen(v, seed):
    """Nested scrambling of uint32 fixed-point values (Laine and Karras's hash on reversed bits, as
    pbrt-v4's FastOwenScrambler): bit k of the output depends on bits 0..k of the reversed input
    only, so every elementary interval maps to one of the same shape."""
    v = dr.brev(v)
    v = v ^ (v * 0x3D20ADEA)
    v = v + seed
    v = v * (seed >> 16 | 1)
    v = v ^ (v * 0x05526C56)
    v = v ^ (v * 0x53A22864)
    return dr.brev(v)


def randomize(v, key, how: str):
    """Randomise uint32 fixed-point values `v` with the 32-bit `key`: owen, digital (XOR) or toroidal (+)."""
    if how == "owen":
        return fast_owen(v, key)
    if how == "digital":
        return v ^ key
    return v + key  # toroidal: uint32 arithmetic wraps around the torus


def _hash(a, b):
    """A 32-bit hash of two words (uint32 arrays or Python ints)."""
    if isinstance(b, int):
        b = mi.UInt32((b * 0x9E3779B9 + 0x7F4A7C15) & 0xFFFFFFFF)
    else:
        b = b * 0x9E3779B9 + 0x7F4A7C15
    return _lowbias32(a ^ _lowbias32(b))


def _morton2(x):
    """Spread the low 16 bits of x to the even bit positions."""
    x = x & 0x0000FFFF
    x = (x | (x << 8)) & 0x00FF00FF
    x = (x | (x << 4)) & 0x0F0F0F0F
    x = (x | (x << 2)) & 0x33333333
    return (x | (x << 1)) & 0x55555555


# Sobol' dimension 1 (the Pascal matrix mod 2) in pbrt's 32-bit convention: column b has bit 31-k set
# iff binomial(b, k) is odd.
_SOBOL1 = [sum(1 << (31 - k) for k in range(b + 1) if (b & k) == k) for b in range(32)]
_PERMS4 = list(itertools.permutations(range(4)))  # the 24 orders of 4 digits


def _make_class():
    """The sampler class of the current variant (Mitsuba's classes exist once a variant is set)."""

    class TmsnetsSampler(mi.Sampler):
        """Mitsuba sampler ``tmsnets`` (see the module text)."""

        def __init__(self, props=None):
            props = props if props is not None else mi.Properties()
            super().__init__(props)
            self.strategy = _choice(props, "strategy", STRATEGIES)
            self.points = _choice(props, "points", POINTS)
            self.randomization = _choice(props, "randomize", RANDOMIZATIONS)
            if self.strategy == "zsobol" and (("points" in props and self.points != "sobol")
                                              or ("randomize" in props and self.randomization != "owen")):
                raise ValueError("tmsnets sampler: zsobol is Owen-scrambled Sobol' (pbrt-v4's ZSobol): "
                                 "it takes no other points or randomize")
            if self.strategy == "zsobol":
                self.points, self.randomization = "sobol", "owen"
            self.group = int(props.get("group", DEFAULTS["group"])) if "group" in props else DEFAULTS["group"]
            if not 0 <= self.group <= DIMENSIONS:
                raise ValueError(f"tmsnets sampler: group must be in 0..{DIMENSIONS} (0: one cascade), got {self.group}")
            if self.points in NETS3 and not 1 <= self.group <= 3 and self.strategy == "cascade":
                raise ValueError(f"tmsnets sampler: '{self.points}' is a (0,m,3)-net: it needs group 1, 2 or 3")
            self.base_seed = int(props.get("seed", 0)) if "seed" in props else 0
            self.film_width = int(props.get("film_width", 0)) if "film_width" in props else 0
            self.set_sample_count(self.sample_count())
            self.dimension = dr.opaque(mi.UInt32, 0)
            self.lane_sample = mi.UInt32(0)
            self.pixel_key = mi.UInt32(0)
            self.morton = mi.UInt32(0)
            self._wavefront = 0
            self._tables = None

        # -- configuration -------------------------------------------------------------------------
        def _copy_config(self):
            cls = type(self)
            s = cls.__new__(cls)
            p = mi.Properties()
            p["sample_count"] = self.sample_count()
            p["strategy"], p["points"], p["randomize"] = self.strategy, self.points, self.randomization
            p["seed"], p["film_width"], p["group"] = self.base_seed, self.film_width, self.group
            cls.__init__(s, p)
            return s

        def set_sample_count(self, spp):
            spp = int(spp)
            n = max(2, 1 << max(spp - 1, 0).bit_length())  # a net of one point has no structure to keep
            if n != spp:
                mi.Log(mi.LogLevel.Warn, f"tmsnets sampler: sample count should be a power of two (at least 2), "
                       f"rounding to {n}")
            m = n.bit_length() - 1
            if m > MAX_M[self.strategy]:
                raise ValueError(f"tmsnets sampler: {self.strategy} serves at most 2^{MAX_M[self.strategy]} spp, "
                                 f"got {spp}")
            super().set_sample_count(n)
            self._tables = None

        def _prepare(self):
            """The Dr.Jit tables of the current sample count (built once per count)."""
            if self._tables is None:
                m = self.m
                if self.strategy == "cascade":
                    c = cascade_table(self.points, m, self.group or DIMENSIONS)
                    self._tables = (mi.UInt32(c.ravel()),)
                elif self.strategy == "padded":
                    t = net_table(self.points, m)
                    self._tables = (mi.UInt32(t[:, 0]), mi.UInt32(t[:, 1]))
                else:
                    self._tables = (mi.UInt32([v for p in _PERMS4 for v in p]),)
            return self._tables

        @property
        def m(self) -> int:
            return self.sample_count().bit_length() - 1

        # -- Mitsuba's sampler contract --------------------------------------------------------------
        def fork(self):
            return self._copy_config()

        def clone(self):
            s = self._copy_config()
            if self._wavefront:
                s.seed(0, self._wavefront)  # sets the wavefront (also in Mitsuba's base); the state follows
                for name in ("dimension", "lane_sample", "pixel_key", "morton"):
                    setattr(s, name, type(getattr(self, name))(getattr(self, name)))
                s._base4_digits = getattr(self, "_base4_digits", 0)
            return s

        def seed(self, seed, wavefront_size=0xFFFFFFFF):
            if wavefront_size == 0xFFFFFFFF:
                if not self._wavefront:
                    raise ValueError("tmsnets sampler: seed() needs the wavefront size the first time")
                wavefront_size = self._wavefront
            super().seed(seed, wavefront_size)
            self._wavefront = int(wavefront_size)
            spp = self.sample_count()
            self._prepare()
            lane = dr.arange(mi.UInt32, self._wavefront)
            k = dr.opaque(mi.UInt32, self.m)
            pixel = lane >> k
            self.lane_sample = lane - (pixel << k)
            # Opaque: a new seed must not change the kernel (else every render compiles it again).
            seed_value = mi.UInt32(seed) if dr.is_array_v(seed) else mi.UInt32(int(seed) & 0xFFFFFFFF)
            seed_word = seed_value ^ _mix32(self.base_seed, 0x746D73)
            dr.make_opaque(seed_word)
            if self.strategy != "zsobol":
                self.pixel_key = _hash(pixel, seed_word)
            else:  # pbrt's ZSobol scrambles per dimension only: its pixels differ by their Morton index
                self.pixel_key = _hash(dr.zeros(mi.UInt32, self._wavefront), seed_word)
                n_pix = self._wavefront // spp
                w = self.film_width
                if w <= 0:  # no width given: a square film, or else the pixel index as the curve
                    r = int(round(n_pix ** 0.5))
                    w = r if r * r == n_pix else 0
                if w > 0:
                    py = pixel // dr.opaque(mi.UInt32, w)
                    px = pixel - py * dr.opaque(mi.UInt32, w)
                    self.morton = _morton2(px) | (_morton2(py) << 1)
                    res_bits = (max(w, -(-n_pix // w)) - 1).bit_length()
                    pixel_bits = 2 * res_bits
                else:
                    self.morton = mi.UInt32(pixel)
                    pixel_bits = (n_pix - 1).bit_length()
                    pixel_bits += pixel_bits & 1
                self._base4_digits = min(16, pixel_bits // 2 + (self.m + 1) // 2)
            self.dimension = dr.opaque(mi.UInt32, 0)

        def advance(self):
            raise ValueError("tmsnets sampler renders one pass: it cannot serve samples_per_pass below spp "
                             "or a wavefront over 2^32 samples (use fewer pixels or spp)")

        def schedule_state(self):
            dr.schedule(self.dimension, self.lane_sample, self.pixel_key, self.morton)

        def to_string(self):
            return (f"TmsnetsSampler[strategy = {self.strategy}, points = {self.points}, "
                    f"randomize = {self.randomization}, group = {self.group}, sample_count = {self.sample_count()}]")

        def next_1d(self, active=True):
            return to_unit(self._coordinates(1, active)[0])

        def next_2d(self, active=True):
            x, y = self._coordinates(2, active)
            return mi.Point2f(to_unit(x), to_unit(y))

        # -- the strategies ------------------------------------------------------------------------------
        def _coordinates(self, count: int, active):
            """`count` consecutive dimensions of the current sample, as uint32 fixed point."""
            if not self._wavefront:
                raise ValueError("tmsnets sampler: next_1d/next_2d before seed()")
            d = self.dimension
            if self.strategy == "cascade" and self.group >= 2 and count == 2:
                # A 2-D request never straddles two groups: it would pair two shuffled dimensions.
                r = d - (d // self.group) * self.group
                d = dr.select(r == self.group - 1, d + 1, d)
            self.dimension = d + count
            j = self.lane_sample  # one pass: the lane's sample index in its pixel is the sample index
            n = self.sample_count()
            if self.strategy == "cascade":
                (table,) = self._prepare()
                out = []
                for c in range(count):
                    dim = d + c
                    if self.group:  # a cascade per group of dimensions, the groups padded
                        g = dim // self.group
                        row = dim - g * self.group
                        jj = permute_pow2(j, dr.opaque(mi.UInt32, n - 1), _hash(self.pixel_key, g ^ 0x3C6EF372))
                    else:
                        row, jj = dim & (DIMENSIONS - 1), j
                    v = dr.gather(mi.UInt32, table, row * n + jj, active)
                    out.append(randomize(v, _hash(self.pixel_key, dim), self.randomization))
                return out
            if self.strategy == "padded":
                tx, ty = self._prepare()
                perm = permute_pow2(j, dr.opaque(mi.UInt32, n - 1), _hash(self.pixel_key, d ^ 0x5A5A0000))
                if count == 1:  # a 1-D request: the net's x, a stratified projection
                    return [randomize(dr.gather(mi.UInt32, tx, perm, active), _hash(self.pixel_key, d), self.randomization)]
                x = dr.gather(mi.UInt32, tx, perm, active)
                y = dr.gather(mi.UInt32, ty, perm, active)
                return [randomize(x, _hash(self.pixel_key, d), self.randomization),
                        randomize(y, _hash(self.pixel_key, d + 1), self.randomization)]
            return self._zsobol(d, count, j)

        def _zsobol(self, d, count, j):
            """pbrt-v4's ZSobolSampler: the sample index is the Morton index of (pixel, sample) with its
            base-4 digits permuted by a hash of the digits above and of the dimension."""
            (perms,) = self._prepare()
            log2spp = self.m
            morton_index = (self.morton << log2spp) | j
            odd = log2spp & 1
            dim_salt = d * 0x55555555
            index = mi.UInt32(0)
            for i in range(self._base4_digits - 1, odd - 1, -1):
                shift = 2 * i - odd
                digit = (morton_index >> shift) & 3
                higher = morton_index >> (shift + 2) if shift + 2 < 32 else dr.zeros(mi.UInt32, 1)
                p = (_lowbias32(higher ^ dim_salt) >> 24) % 24
                index = index | (dr.gather(mi.UInt32, perms, p * 4 + digit) << shift)
            if odd:
                index = index | ((morton_index & 1) ^ (_lowbias32((morton_index >> 1) ^ dim_salt) & 1))
            key = _hash(self.pixel_key, d)
            x = fast_owen(dr.brev(index), key)
            if count == 1:
                return [x]
            y = mi.UInt32(0)
            for b in range(min(32, 2 * self._base4_digits)):
                y = y ^ dr.select(((index >> b) & 1) != 0, mi.UInt32(_SOBOL1[b]), mi.UInt32(0))
            return [x, fast_owen(y, _hash(key, 0x68E31DA4))]

    return TmsnetsSampler


_CLASSES: dict[str, type] = {}


def register() -> None:
    """Register the ``tmsnets`` sampler in the current (llvm_* or cuda_*) variant, once per variant."""
    register_once("sampler", "tmsnets", _make_class, _CLASSES)


def describe(props: dict | None = None) -> dict:
    """The sampler dict for a scene: ``{"type": "tmsnets", ...}`` with the defaults filled in."""
    d = {"type": "tmsnets", **DEFAULTS}
    d.update(props or {})
    if d["strategy"] != "cascade":
        d.pop("group", None)
    if d["strategy"] == "zsobol":  # pbrt's ZSobol: Owen-scrambled Sobol', nothing to choose
        for k, v in (("points", "sobol"), ("randomize", "owen")):
            if (props or {}).get(k, v) != v:
                raise ValueError("zsobol is Owen-scrambled Sobol' (pbrt-v4's ZSobol): it takes no other "
                                 "points or randomize")
            d[k] = v
    for name, known in (("strategy", STRATEGIES), ("points", POINTS), ("randomize", RANDOMIZATIONS)):
        if d[name] not in known:
            raise ValueError(f"unknown {name} '{d[name]}' (known: {', '.join(known)})")
    return d
