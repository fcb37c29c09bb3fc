"""The shipped sequences, written by `tmsnets sequence build`: loading, checking and taking prefixes.

Three families of long sets: "balanced" (data/m16-set{0..4}.npy, m20-set0.npy), every prefix as good
as the others; "early" (data/early-m16-set{0..4}.npy), whose first 256 points are the best 256-point
sequence found (every r_k >= 0.359 for k <= 8) at a small price in the levels above; and "full"
(data/full-m16-set{0..4}.npy), whose full 2^16 points stay a good fixed-size net (r_16 >= 0.8) at the
price of the prefixes; and the best short sequences found, data/short-m{4..10}.npy."""
from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from .analysis import MAX_M, as_sequence

DATA_DIR = Path(__file__).resolve().parent / "data"
ENV = "TMSNETS_SEQUENCE_DATA"  # another folder of set files instead of the shipped one (tests, own sets)


def sets_dir() -> Path:
    """Where the set files are: $TMSNETS_SEQUENCE_DATA if set, else the shipped data folder."""
    return Path(os.environ[ENV]) if os.environ.get(ENV) else DATA_DIR
FAMILIES = {"balanced": "", "early": "early-", "full": "full-"}  # family -> file name prefix
_NAME = re.compile(r"^(full-|early-)?m(\d+)-set(\d+)\.npy$")


def _family_prefix(family: str) -> str:
    if family not in FAMILIES:
        raise ValueError(f"unknown sequence family '{family}' ({', '.join(FAMILIES)})")
    return FAMILIES[family]


def _label(family: str) -> str:
    return "sequence" if family == "balanced" else f"{family}-family sequence"


def available_sets(data_dir: Path | None = None, family: str = "balanced") -> list[tuple[int, int, Path]]:
    """(M, set, path) of every shipped set file of `family` (balanced, early or full), sorted."""
    prefix = _family_prefix(family)
    d = Path(data_dir) if data_dir else sets_dir()
    out = []
    for p in d.glob(f"{prefix}m*-set*.npy") if d.is_dir() else []:
        mt = _NAME.match(p.name)
        if mt and (mt.group(1) or "") == prefix:
            out.append((int(mt.group(2)), int(mt.group(3)), p))
    return sorted(out)


def load_set(path) -> np.ndarray:
    """A shipped set file as a checked uint32 (2^M, 2) array."""
    path = Path(path)
    a = np.load(path, allow_pickle=False)
    if a.dtype != np.uint32:
        raise ValueError(f"{path}: a shipped set is uint32, got {a.dtype}")
    try:
        return as_sequence(a)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None


_SHORT = re.compile(r"^short-m(\d+)\.npy$")


def available_shorts(data_dir: Path | None = None) -> dict[int, Path]:
    """M -> path of every shipped short sequence file (short-m{M}.npy), in order of M."""
    d = Path(data_dir) if data_dir else sets_dir()
    have = {int(mt.group(1)): p for p in (d.glob("short-m*.npy") if d.is_dir() else []) if (mt := _SHORT.match(p.name))}
    return dict(sorted(have.items()))


def short(m: int, data_dir: Path | None = None) -> np.ndarray:
    """The best sequence of exactly 2^m points found (data/short-m{m}.npy; m = 4..10), for a sample count
    that never grows past 2^m: a prefix of a longer set is a worse sequence of 2^m points, since it also
    serves every longer prefix. ValueError if none is shipped for this m."""
    m = int(m)
    have = available_shorts(data_dir)
    if m not in have:
        raise ValueError(f"no short sequence of 2^{m} points is shipped (shipped: "
                         f"{', '.join(f'm = {k}' for k in have) or 'none'})")
    a = load_set(have[m])
    if len(a) != 2**m:
        raise ValueError(f"{have[m]}: holds {len(a)} points, not 2^{m}")
    return a


def best(m: int, set: int = 0, data_dir: Path | None = None, family: str = "balanced") -> np.ndarray:  # noqa: A002 (the brief's name)
    """The first 2^m points of shipped set `set` of `family`: a prefix of the m16 set for m ≤ 16, of
    the m20 set for 16 < m ≤ 20 (balanced); "early" sets are 2^16 points whose first 256 keep every
    r_k >= 0.359, "full" sets 2^16 points whose whole keeps r_16 >= 0.8.
    ValueError if m is out of range or the set is not shipped."""
    m, k = int(m), int(set)
    if not 1 <= m <= MAX_M:
        raise ValueError(f"m must be in 1..{MAX_M}, got {m}")
    prefix = _family_prefix(family)
    have = {(mm, kk): p for mm, kk, p in available_sets(data_dir, family)}
    size = next((mm for mm in (16, 20) if mm >= m and (mm, k) in have), None)
    if size is None:
        shipped = ", ".join(f"{prefix}m{mm}-set{kk}" for mm, kk in sorted(have)) or "none"
        raise ValueError(f"no shipped {_label(family)} set {k} with at least 2^{m} points (shipped: {shipped}; "
                         f"`tmsnets sequence build` makes them)")
    return np.ascontiguousarray(load_set(have[(size, k)])[: 2**m])
