"""The variance of a point set under a random toroidal shift, for smooth periodic integrands, exactly.

A Cranley–Patterson rotation (toroidal shift) by a uniform u keeps every toroidal distance of a net, and
it is the randomisation under which d_min is the net's own. For an integrand f in the Korobov space of
smoothness 1 (Fourier coefficients weighted by prod_k max(1, |h_k|)^-2, weight 1 per coordinate), the
worst-case mean squared error of the shifted rule over the unit ball is the classic figure of merit

    P(X) = -1 + 1/n² Σ_{i,j} Π_k (1 + 2π² B2({x_ik - x_jk})),   B2(t) = t² - t + 1/6,

(the P_2 of lattice rules, Sloan & Joe 1994, for any point set). With c = 2π² it is
c·(S1x + S1y)/n² + c²·S2/n² where S1x = Σ_{i,j} B2(Δx_ij) (likewise y) and S2 = Σ_{i,j} B2(Δx)·B2(Δy).
Every (0,m,2)-net has a permutation of the grid in each coordinate, so S1x = S1y = 1/6 for all of them:
the nets differ only in S2, which on the 2^m grid is an integer over (6N²)², N = 2^m. Smaller is better.
"""
from __future__ import annotations

import numpy as np


def _b2_scaled(a: np.ndarray, n: int, dtype=object) -> np.ndarray:
    """6N²·B2(a/N) = 6a² - 6aN + N², an integer, for grid differences a in [0, N); |value| <= N²."""
    a = a.astype(dtype)
    return 6 * a * a - 6 * a * n + n * n


def cross_term(points, m: int) -> int:
    """36 N⁴ · S2 = Σ_{i,j} 6N²B2(Δx_ij) · 6N²B2(Δy_ij), exactly (Python integers), for integer points
    (n, 2) on the 2^m grid. O(n²) pairs, vectorised by rows."""
    p = np.asarray(points, dtype=np.int64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError("cross_term takes points of shape (n, 2)")
    n_grid = 1 << m
    # A product is at most N⁴ in size, a row sums n of them: int64 holds a row exactly while
    # n·N⁴ < 2^63; the rows are added as Python integers.
    dtype = np.int64 if len(p) * n_grid**4 < 2**62 else object
    total = 0
    for i in range(len(p)):
        dx = (p[:, 0] - p[i, 0]) % n_grid
        dy = (p[:, 1] - p[i, 1]) % n_grid
        total += int(np.sum(_b2_scaled(dx, n_grid, dtype) * _b2_scaled(dy, n_grid, dtype)))
    return total


def single_terms(points, m: int) -> tuple[int, int]:
    """(6N²·S1x, 6N²·S1y), exactly: the sums of 6N²B2 over every pair's difference in one coordinate."""
    p = np.asarray(points, dtype=np.int64)
    n_grid = 1 << m
    out = []
    for k in range(2):
        counts = np.bincount(p[:, k] % n_grid, minlength=n_grid).astype(object)
        # Σ_{i,j} f(x_i - x_j) = Σ_a f(a) · #{(i, j): x_i - x_j = a}: a cyclic autocorrelation of the counts
        total = 0
        for a in range(n_grid):
            pairs = int(np.sum(counts * np.roll(counts, a)))
            total += pairs * int(6 * a * a - 6 * a * n_grid + n_grid * n_grid)
        out.append(total)
    return out[0], out[1]


def figure_of_merit(points, m: int) -> float:
    """P(X) = c(S1x + S1y)/n² + c²S2/n², c = 2π², from the exact sums (a float for display)."""
    n = len(points)
    n_grid = 1 << m
    s1x, s1y = single_terms(points, m)
    c = 2 * np.pi**2
    return float(c * (s1x + s1y) / (6 * n_grid**2) / n**2 + c**2 * cross_term(points, m) / (36 * n_grid**4) / n**2)
