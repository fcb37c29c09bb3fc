"""The shipped sequences (data/m16-set{0..4}.npy, m20-set0.npy, and the best short ones found,
data/short-m{4..8}.npy; written by `tmsnets sequence build`): loading, checking and taking prefixes."""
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
_NAME = re.compile(r"^m(\d+)-set(\d+)\.npy$")


def available_sets(data_dir: Path | None = None) -> list[tuple[int, int, Path]]:
    """(M, set, path) of every shipped set file, sorted."""
    d = Path(data_dir) if data_dir else sets_dir()
    out = []
    for p in d.glob("m*-set*.npy") if d.is_dir() else []:
        mt = _NAME.match(p.name)
        if mt:
            out.append((int(mt.group(1)), int(mt.group(2)), p))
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


def short(m: int, data_dir: Path | None = None) -> np.ndarray:
    """The best sequence of exactly 2^m points found (data/short-m{m}.npy; m = 4..8), for a sample count
    that never grows past 2^m: a prefix of a longer set is a worse sequence of 2^m points, since it also
    serves every longer prefix. ValueError if none is shipped for this m."""
    m = int(m)
    d = Path(data_dir) if data_dir else sets_dir()
    have = {int(mt.group(1)): p for p in (d.glob("short-m*.npy") if d.is_dir() else []) if (mt := _SHORT.match(p.name))}
    if m not in have:
        raise ValueError(f"no short sequence of 2^{m} points is shipped (shipped: "
                         f"{', '.join(f'm = {k}' for k in sorted(have)) or 'none'})")
    a = load_set(have[m])
    if len(a) != 2**m:
        raise ValueError(f"{have[m]}: holds {len(a)} points, not 2^{m}")
    return a


def best(m: int, set: int = 0, data_dir: Path | None = None) -> np.ndarray:  # noqa: A002 (the brief's name)
    """The first 2^m points of shipped set `set`: a prefix of the m16 set for m ≤ 16, of the m20 set
    for 16 < m ≤ 20. ValueError if m is out of range or the set is not shipped."""
    m, k = int(m), int(set)
    if not 1 <= m <= MAX_M:
        raise ValueError(f"m must be in 1..{MAX_M}, got {m}")
    have = {(mm, kk): p for mm, kk, p in available_sets(data_dir)}
    size = next((mm for mm in (16, 20) if mm >= m and (mm, k) in have), None)
    if size is None:
        shipped = ", ".join(f"m{mm}-set{kk}" for mm, kk in sorted(have)) or "none"
        raise ValueError(f"no shipped sequence set {k} with at least 2^{m} points (shipped: {shipped}; "
                         f"`tmsnets sequence build` makes them)")
    return np.ascontiguousarray(load_set(have[(size, k)])[: 2**m])
