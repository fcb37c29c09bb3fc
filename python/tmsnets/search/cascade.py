"""Nets for the cascade: (0,m,2)-nets whose every three consecutive cascade dimensions form a (0,m,3)-net.

The ``tmsnets`` sampler's cascade feeds dimension d with σ^d(x), where y = σ(x) is a (0,m,2)-net: every
consecutive pair is that net. For most nets the pairs two apart, (x, σ²(x)), are nearly degenerate
(t = m - 1 for the max-d_min nets, Sobol' and the paper's construction: pixel x and lens x would be
correlated). One net avoids it: C1 = J, C2 = P (the Pascal matrix mod 2, Sobol's second matrix), whose
cascade (J, PJ·J, (PJ)²·J) is a (0,m,3)-net for every m (checked exactly by ``digital_t_value``).
A linear scramble L (lower triangular, unit diagonal: output digit k depends on input digits 1..k)
applied to every dimension keeps every projection's t, so the nets (L·J, L·P) keep the (0,m,3)
triples; their 2-D toroidal d_min varies with L. ``search`` maximises it over L: exhaustively for
m ≤ 6 (2^(m(m-1)/2) scrambles), by a seeded hill climb of single and double bit flips otherwise.
"""
from __future__ import annotations

import itertools

import numpy as np

from .. import api, results


def _rows(cols, m: int) -> np.ndarray:
    """Columns (m-bit ints, row 1 = MSB) -> 0/1 matrix R[k, l]."""
    return np.array([[(c >> (m - 1 - k)) & 1 for c in cols] for k in range(m)], dtype=np.int64)


def _cols(r: np.ndarray) -> list[int]:
    m = r.shape[0]
    return [int(sum(int(r[k, l]) << (m - 1 - k) for k in range(m))) for l in range(m)]


def pascal(m: int) -> list[int]:
    """C2 = P: c[k][l] = binomial(l, k) mod 2 (0-based), Sobol's second generator matrix."""
    return list(api.construction("sobol", m).matrices[1])


def cascade_matrices(c1: list[int], c2: list[int], m: int, s: int) -> list[list[int]]:
    """The first s generator matrices of the cascade of the net (C1, C2): C_{k+1} = (C2·C1^-1)·C_k."""
    a, b = _rows(c1, m), _rows(c2, m)
    inv = _inverse_f2(a)
    step = b @ inv % 2
    mats = [a]
    for _ in range(s - 1):
        mats.append(step @ mats[-1] % 2)
    return [_cols(x) for x in mats]


def _inverse_f2(a: np.ndarray) -> np.ndarray:
    m = a.shape[0]
    aug = np.concatenate([a % 2, np.eye(m, dtype=np.int64)], axis=1)
    for c in range(m):
        piv = next(r for r in range(c, m) if aug[r, c])
        aug[[c, piv]] = aug[[piv, c]]
        for r in range(m):
            if r != c and aug[r, c]:
                aug[r] ^= aug[c]
    return aug[:, m:]


def scrambled(bits, m: int) -> tuple[list[int], list[int]]:
    """(L·J, L·P) for the strictly-lower entries `bits` of L (row-major)."""
    L = np.eye(m, dtype=np.int64)
    for (k, i), b in zip(_lower(m), bits):
        L[k, i] = b
    return _cols(L @ _rows(api.anti_identity(m), m) % 2), _cols(L @ _rows(pascal(m), m) % 2)


def _lower(m: int) -> list[tuple[int, int]]:
    return [(k, i) for k in range(m) for i in range(k)]


def d2(bits, m: int) -> int:
    c1, c2 = scrambled(bits, m)
    return api.min_distance2(api.digital_net([c1, c2], m), m)


def search(m: int, iterations: int = 60_000, seed: int = 0) -> dict:
    """The scramble L with the largest toroidal d2 found (exhaustive for m <= 6): a dict with the two
    matrices, d2, the t of the cascade's first three dimensions, and how it was found."""
    n = len(_lower(m))
    if n <= 15:
        best = max(itertools.product((0, 1), repeat=n), key=lambda b: (d2(b, m), tuple(-x for x in b)))
        method, evaluated = "exhaustive over every linear scramble", 2**n
    else:
        rng = np.random.default_rng(seed)
        cur = rng.integers(0, 2, n)
        cur_d2 = d2(cur, m)
        best, best_d2 = cur.copy(), cur_d2
        for _ in range(iterations):
            nb = cur.copy()
            nb[rng.integers(n)] ^= 1
            if rng.random() < 0.3:
                nb[rng.integers(n)] ^= 1
            v = d2(nb, m)
            if v >= cur_d2:
                cur, cur_d2 = nb, v
            if v > best_d2:
                best, best_d2 = nb.copy(), v
        method, evaluated = f"hill climb over linear scrambles (seed {seed}, {iterations} moves)", iterations + 1
    c1, c2 = scrambled(best, m)
    mats3 = cascade_matrices(c1, c2, m, 3)
    return {"m": m, "matrices": [c1, c2], "d2": api.min_distance2(api.digital_net([c1, c2], m), m),
            "t": api.digital_t_value([c1, c2], m), "cascade_t3": api.digital_t_value(mats3, m),
            "method": method, "evaluated": evaluated}


RESULTS = "cascade3-m{m}.json"


def load(m: int) -> dict:
    """The shipped search result for m (written by ``python -m tmsnets.search.cascade``)."""
    return results.require(RESULTS.format(m=m), f"cascade3 net for m = {m}",
                           f"python -m tmsnets.search.cascade --m {m}")


def main(argv=None) -> int:
    return results.search_per_m(argv, "search the linear scrambles of (J, P) for the largest d_min",
                                "tmsnets.search.cascade", search, RESULTS, {"iterations": 20_000},
                                lambda r: f"d2 {r['d2']}, t {r['t']}, cascade t3 {r['cascade_t3']}", range(2, 17))


if __name__ == "__main__":
    raise SystemExit(main())
