"""Packing bounds on the minimum distance: hexagonal (s = 2) and FCC (s = 3), on the 2^m grid."""
from __future__ import annotations

import math
from fractions import Fraction


def hexagonal_d2(m: int) -> float:
    """The hexagonal packing bound on d2 for 2^m points on the torus of side 2^m: 2^(m+1)/sqrt(3)."""
    return 2 ** (m + 1) / math.sqrt(3)


def hexagonal_d2_floor(m: int) -> int:
    """The largest integer d2 allowed by the hexagonal bound, in exact arithmetic: 3 d2^2 <= 4^(m+1)."""
    d = math.isqrt(4 ** (m + 1) // 3)
    while 3 * (d + 1) ** 2 <= 4 ** (m + 1):
        d += 1
    while 3 * d * d > 4 ** (m + 1):
        d -= 1
    return d


def fcc_d2(m: int) -> float:
    """The FCC (densest sphere packing) bound on d2 for 2^m points on the 3-torus of side 2^m:
    d_min^3 <= sqrt(2)/n, so d2 <= 4^m (sqrt(2)/2^m)^(2/3) = 2^((4m+1)/3)."""
    return 4**m * (math.sqrt(2) / 2**m) ** (2 / 3)


def bound_d2(m: int, s: int = 2) -> float:
    """The packing bound on d2 for s = 2 (hexagonal) or s = 3 (FCC)."""
    if s == 2:
        return hexagonal_d2(m)
    if s == 3:
        return fcc_d2(m)
    raise ValueError(f"packing bounds are known here for s = 2 and 3, got s = {s}")


def packing_fraction(d2: int, m: int, s: int = 2) -> float:
    """d2 as a fraction of the packing bound of its dimension."""
    return d2 / bound_d2(m, s)


def least_s_for_r(r, bits: int = 32) -> int:
    """The least integer s = d2 · n (d2 on the 2^bits grid, n points) whose packing fraction
    r = s · 4^-bits · √3/2 is at least the decimal r (a string or number, r > 0), exactly:
    the least s with 3 s^2 >= 4 r^2 16^bits."""
    t = Fraction(str(r))
    if t <= 0:
        raise ValueError(f"r must be positive, got {r}")
    num, den = 4 * t.numerator**2 << (4 * bits), 3 * t.denominator**2
    x = -(-num // den)  # s^2 >= num/den  <=>  s^2 >= ceil(num/den), s^2 being an integer
    return math.isqrt(x - 1) + 1
