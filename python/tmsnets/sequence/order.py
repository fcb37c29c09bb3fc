"""Ordering a (0,m,2)-net into a progressive (0,2)-sequence: the orders that exist, and the best one.

Why the order is (almost) forced. The first and the second half of a (0,2)-sequence of 2^k points are
(0,k-1,2)-nets, so each elementary interval of volume 2^-(k-1) (which holds exactly two points of the
full net) holds one point of each half. Join the two points of every such interval by an edge (k
perfect matchings, one per interval shape): a split into two nets is exactly a 2-colouring of this
graph. It exists iff the graph is bipartite, and then each connected component can only swap its two
colours. Recursing into both halves gives every order of the net whose aligned blocks are all nets
(blocks of equal content and the order inside blocks that no prefix sees aside). For the nets we met
the graph is connected at every level, so the only freedom is which half comes first: a binary tree
of 2^(m+1) - 1 subsets, searched exhaustively here (every subset's d2 once, then the best path), so
the prefix chain returned is the best any ordering of the net can give (`optimal`).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .. import _core
from .analysis import BITS, as_sequence

_HEX = math.sqrt(3) / 2
_MAX_ENUMERATED = 6  # components whose 2^(c-1) colourings are all tried; more are coloured greedily


class NotOrderable(ValueError):
    """The net is not the point set of any (0,2)-sequence: some block cannot be split into two nets."""


@dataclass(frozen=True)
class Ordering:
    points: np.ndarray  # (2^m, 2) uint32 on the 2^32 grid, in sequence order
    order: np.ndarray  # indices into the input: points == input[order]
    s: tuple[int, ...]  # s_k = d2_k · 2^k of the prefix of 2^k points, k = 1..m (d2 on the 2^32 grid)
    optimal: bool  # True when every split was forced up to the swap, so the chain is the best possible

    @property
    def r(self) -> list[float]:
        """r_k = d2_k · 2^k · √3/2 on the unit torus, k = 1..m."""
        return [s * 2.0 ** -64 * _HEX for s in self.s]


def _split(pts: np.ndarray, k: int) -> list[np.ndarray]:
    """Every split (as a boolean mask of the first half) of a (0,k,2)-net of 2^k points into two
    (0,k-1,2)-nets: both colour choices of each component (up to 2^_MAX_ENUMERATED), or one greedy
    choice beyond. Raises NotOrderable when there is none."""
    n = len(pts)
    x = pts[:, 0].astype(np.uint64)
    y = pts[:, 1].astype(np.uint64)
    rows, cols = [], []
    for d1 in range(k):
        d2 = k - 1 - d1
        key = ((x >> np.uint64(BITS - d1)) << np.uint64(d2)) | (y >> np.uint64(BITS - d2)) if d1 else \
            (y >> np.uint64(BITS - d2))
        o = np.argsort(key, kind="stable")
        ks = key[o]
        if np.any(ks[0::2] != ks[1::2]) or np.any(ks[1:-1:2] == ks[2::2]):
            raise NotOrderable(f"a block of {n} points is not a (0,{k},2)-net")
        a, b = o[0::2], o[1::2]
        # the double cover: vertex v in colour 0 is v, in colour 1 is v + n; an edge changes colour
        rows += [a, a + n]
        cols += [b + n, b]
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    g = coo_matrix((np.ones(len(r), dtype=np.int8), (r, c)), shape=(2 * n, 2 * n))
    _, lab = connected_components(g, directed=False)
    if np.any(lab[:n] == lab[n:]):
        raise NotOrderable(f"a block of {n} points cannot be split into two (0,{k - 1},2)-nets "
                           "(its interval-pair graph has an odd cycle)")
    comp = np.minimum(lab[:n], lab[n:])
    colour = lab[:n] > lab[n:]
    ids = np.unique(comp)
    if len(ids) == 1:
        return [colour, ~colour]
    if len(ids) <= _MAX_ENUMERATED:
        masks = []
        for flips in itertools.product([False, True], repeat=len(ids)):
            flip = np.zeros(n, dtype=bool)
            for cid, f in zip(ids, flips):
                if f:
                    flip |= comp == cid
            masks.append(colour ^ flip)
        return masks
    # greedy: flip a component when that raises the smaller of the two halves' d2
    best = colour.copy()
    for cid in ids:
        trial = best ^ (comp == cid)
        if _balance(pts, trial) > _balance(pts, best):
            best = trial
    return [best, ~best]


def _d2(pts: np.ndarray) -> int:
    return int(_core.min_distance2(np.ascontiguousarray(pts), BITS, True)[0])


def _balance(pts: np.ndarray, mask: np.ndarray) -> int:
    return min(_d2(pts[mask]), _d2(pts[~mask]))


def order_net(points, bits: int = BITS) -> Ordering:
    """The best progressive order of a (0,m,2)-net: a permutation of its points such that every
    aligned block of 2^k points is a (0,k,2)-net, with the prefix chain chosen to maximise the
    smallest s_k = d2_k · 2^k first, then the next smallest (k = 1..m). `points` as for
    `analyze_sequence` (integers below 2^bits); raises NotOrderable when no such order exists."""
    seq = as_sequence(points, bits)
    if bits < BITS:
        seq = seq << np.uint32(BITS - bits)
    n = len(seq)
    m = n.bit_length() - 1
    # the colouring below keeps every half a net only when the whole set is one
    if _core.point_set_t(np.ascontiguousarray(seq >> np.uint32(BITS - m)), m) != 0:
        raise NotOrderable(f"the {n} points are not a (0,{m},2)-net")
    optimal = True

    def best(idx: np.ndarray, k: int):
        """(sorted s of the best prefix chain inside this block, its order) for a block of 2^k points."""
        nonlocal optimal
        if k == 0:
            return (), idx
        masks = _split(seq[idx], k)
        optimal &= len(masks) == 2
        s_here = _d2(seq[idx]) << k
        # the complement of every split is a split too: each half's best order is also the order of
        # the other half when that one comes second
        halves = {mask.tobytes(): best(idx[mask], k - 1) for mask in masks}

        def chain(mask):
            return tuple(sorted(halves[mask.tobytes()][0] + (s_here,)))

        first = max(masks, key=chain)
        return chain(first), np.concatenate([halves[first.tobytes()][1], halves[(~first).tobytes()][1]])

    _, order = best(np.arange(n), m)
    ordered = seq[order]
    s = tuple(_d2(ordered[: 1 << k]) << k for k in range(1, m + 1))
    return Ordering(points=ordered, order=order, s=s, optimal=optimal)
