"""Digital (0,m,2)-nets with the smallest shift-variance figure of merit found (tmsnets.shift_variance).

The path-traced objective study (docs/results/pathtracing.md) found that this figure of merit — the
worst-case mean squared error of the net under a random toroidal shift, for smooth periodic integrands —
ranks the image error of padded, toroidally shifted nets better than d_min. This search looks for nets
that minimise it: a seeded hill climb over the rows of C2 (C1 = J), each move flipping one bit of C2
and kept only if C2 still gives t = 0 and the figure of merit does not grow. Not exhaustive: the
result is the best found, with its seed and moves, re-checked (t, d2, figure of merit) when loaded.
"""
from __future__ import annotations

import numpy as np

from .. import api, results, shift_variance

RESULTS = "shiftvar-m{m}.json"


def _points(c2: list[int], m: int) -> np.ndarray:
    return api.digital_net([api.anti_identity(m), c2], m)


def search(m: int, moves: int = 400, seed: int = 0) -> dict:
    """Start from the paper's new construction (a good figure of merit already) and climb."""
    rng = np.random.default_rng(seed)
    cur = list(api.construction("new", m).matrices[1])
    cur_v = shift_variance.cross_term(_points(cur, m), m)
    start_v = cur_v
    for _ in range(moves):
        nb = list(cur)
        col, bit = int(rng.integers(m)), int(rng.integers(m))
        nb[col] ^= 1 << bit
        if not api.is_t0(nb, m):
            continue
        v = shift_variance.cross_term(_points(nb, m), m)
        if v <= cur_v:
            cur, cur_v = nb, v
    pts = _points(cur, m)
    return {"m": m, "matrices": [api.anti_identity(m), cur], "cross_term": cur_v, "start_cross_term": start_v,
            "figure_of_merit": shift_variance.figure_of_merit(pts, m), "d2": api.min_distance2(pts, m),
            "t": api.digital_t_value([api.anti_identity(m), cur], m),
            "method": f"hill climb over single bit flips of C2 from 'new' (seed {seed}, {moves} moves)"}


def load(m: int) -> dict:
    """The shipped search result for m (written by ``python -m tmsnets.search.shiftvar``)."""
    return results.require(RESULTS.format(m=m), f"shiftvar net for m = {m}",
                           f"python -m tmsnets.search.shiftvar --m {m}")


def main(argv=None) -> int:
    return results.search_per_m(argv, "search digital (0,m,2)-nets for the smallest shift variance",
                                "tmsnets.search.shiftvar", search, RESULTS, {"moves": 400},
                                lambda r: f"figure of merit {r['figure_of_merit']:.5f} (from {r['start_cross_term']} "
                                          f"to {r['cross_term']}), d2 {r['d2']}, t {r['t']}", range(2, 11))


if __name__ == "__main__":
    raise SystemExit(main())
