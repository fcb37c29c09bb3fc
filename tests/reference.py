"""Slow, obviously-correct reference implementations, written independently of the Rust core."""
from __future__ import annotations

import itertools

import numpy as np


def x_j(cols, i):
    """The paper's x_j(i) loop: XOR of the columns selected by the set bits of i."""
    result, k = 0, 0
    while i:
        if i & 1:
            result ^= cols[k]
        i >>= 1
        k += 1
    return result


def net_points(matrices, m):
    return np.array([[x_j(c, i) for c in matrices] for i in range(2**m)], dtype=np.int64)


def brute_d2(points, m, torus=True):
    """Minimum squared distance over all pairs, and how many pairs attain it."""
    p = np.asarray(points, dtype=np.int64)
    n = len(p)
    best, count = None, 0
    for i in range(n):
        d = np.abs(p[i + 1:] - p[i])
        if torus:
            d = np.minimum(d, 2**m - d)
        d2 = (d * d).sum(axis=1)
        if len(d2) == 0:
            continue
        lo = int(d2.min())
        c = int((d2 == lo).sum())
        if best is None or lo < best:
            best, count = lo, c
        elif lo == best:
            count += c
    return best, count


def brute_t(points, m):
    """Smallest t such that every elementary interval of volume 2^(t-m) holds exactly 2^t points."""
    p = np.asarray(points, dtype=np.int64)
    s = p.shape[1]
    for t in range(m + 1):
        k = m - t
        ok = True
        for d in itertools.product(range(k + 1), repeat=s):
            if sum(d) != k:
                continue
            cells = {}
            for pt in p:
                key = tuple(int(x) >> (m - dj) for x, dj in zip(pt, d))
                cells[key] = cells.get(key, 0) + 1
            if len(cells) != 2**k or any(v != 2**t for v in cells.values()):
                ok = False
                break
        if ok:
            return t
    raise AssertionError("unreachable")


def radical_inverse_grid(d, bits, m):
    """2^m · phi_2(d) for d < 2^bits: the van der Corput radical inverse of d, on the 2^m grid."""
    r = 0
    for k in range(bits):
        if d >> k & 1:
            r += 2 ** (m - 1 - k)
    return r


def gk08_points(m):
    """Part II's permutation (0,m,2)-nets straight from its definitions (Grünschloß & Keller, MCQMC 2008,
    Sect. 3.2), as a set of points (u, v): odd m from Eqs. (4)-(5), u = 2^m phi_2(d) + d + w 2^f,
    v = d + w 2^f (f = floor(m/2), 0 <= d < 2^f, 0 <= w < 2^ceil(m/2)); even m >= 4 from Sect. 3.2.2,
    2^h diagonals d, u = 2^m phi_2(d) + floor(d/4) + 2^(h-2) (w+1), v = d + w 2^h (h = m/2)."""
    n = 2**m
    pts = set()
    if m % 2 == 1:
        f, c = m // 2, m - m // 2
        for d in range(2**f):
            for w in range(2**c):
                pts.add(((radical_inverse_grid(d, f, m) + d + w * 2**f) % n, (d + w * 2**f) % n))
    else:
        h = m // 2
        for d in range(2**h):
            for w in range(2**h):
                pts.add(((radical_inverse_grid(d, h, m) + d // 4 + 2 ** (h - 2) * (w + 1)) % n, (d + w * 2**h) % n))
    return pts


def welch(a, b):
    """Per pixel and channel: Welch's t of the means of renders a and b (stacks of images), and its
    degrees of freedom."""
    ma, mb = a.mean(0), b.mean(0)
    va, vb = a.var(0, ddof=1) / len(a), b.var(0, ddof=1) / len(b)
    se2 = va + vb
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(se2 > 0, (ma - mb) / np.sqrt(se2), np.where(ma == mb, 0.0, np.inf))
        dof = np.where(se2 > 0, se2**2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1)), 1.0)
    return t, np.maximum(dof, 1.0)


def same_expectation(a, b, alpha=1e-4):
    """Bonferroni over every pixel and channel (family-wise error alpha), and a chi-square test of the
    sum of t^2 (sensitive to a small shift everywhere). Returns (ok, worst p, chi2 p)."""
    from scipy import stats

    t, dof = welch(a, b)
    p = 2 * stats.t.sf(np.abs(t), dof)
    n = p.size
    z2 = stats.norm.isf(stats.t.sf(np.abs(t), dof)) ** 2  # t -> equivalent normal, squared
    chi_p = stats.chi2.sf(z2.sum(), n)
    return bool(p.min() > alpha / n and chi_p > alpha), float(p.min() * n), float(chi_p)
