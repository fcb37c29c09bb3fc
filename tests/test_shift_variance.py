"""The shift-variance figure of merit against its definition (float brute force over pairs) and against
its Fourier series (the mean squared error of the randomly shifted rule, truncated)."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings, strategies as st

import tmsnets as tn
from tmsnets import shift_variance as sv


def random_net(m, seed):
    """A random (0,m,2)-net: the digital net of a random t = 0 matrix C2 (rejection sampling)."""
    rng = np.random.default_rng(seed)
    while True:
        c2 = [int(v) for v in rng.integers(0, 2**m, m)]
        if tn.is_t0(c2, m):
            return tn.digital_net([tn.anti_identity(m), c2], m)


def p_direct(points, m):
    """-1 + 1/n² Σ_{i,j} Π_k (1 + 2π² B2({x_ik - x_jk})), in floats, pair by pair."""
    x = np.asarray(points, dtype=np.float64) / 2**m
    n = len(x)
    total = 0.0
    for i in range(n):
        d = (x - x[i]) % 1.0
        b = d * d - d + 1.0 / 6.0
        total += float(np.prod(1 + 2 * math.pi**2 * b, axis=1).sum())
    return total / n**2 - 1


def p_fourier(points, m, H):
    """Σ_{0 < |h|_inf <= H} |S(h)|² / Π max(1, |h_k|)², S(h) = 1/n Σ_i exp(2πi h·x_i)."""
    x = np.asarray(points, dtype=np.float64) / 2**m
    h = np.arange(-H, H + 1)
    hx, hy = np.meshgrid(h, h, indexing="ij")
    phase = np.exp(2j * np.pi * (hx[..., None] * x[:, 0] + hy[..., None] * x[:, 1]))
    s = np.abs(phase.mean(-1)) ** 2
    w = 1.0 / (np.maximum(1, np.abs(hx)) ** 2 * np.maximum(1, np.abs(hy)) ** 2)
    s[H, H] = 0.0
    return float((s * w).sum())


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 6), st.integers(0, 2**32 - 1))
def test_figure_of_merit_is_its_definition(m, seed):
    pts = random_net(m, seed)
    assert math.isclose(sv.figure_of_merit(pts, m), p_direct(pts, m), rel_tol=1e-9, abs_tol=1e-12)
    # each coordinate of a (0,m,2)-net is a permutation of the grid: S1 = 1/6 (times 6N²: N²)
    assert sv.single_terms(pts, m) == (2 ** (2 * m), 2 ** (2 * m))


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 2**32 - 1))
def test_figure_of_merit_works_for_any_point_set(n, seed):
    rng = np.random.default_rng(seed)
    m = 4
    pts = rng.integers(0, 2**m, (n % 20 + 1, 2))  # duplicates and all
    assert math.isclose(sv.figure_of_merit(pts, m), p_direct(pts, m), rel_tol=1e-9, abs_tol=1e-12)


def test_figure_of_merit_is_the_shift_averaged_fourier_sum():
    for m in (2, 3):
        pts = random_net(m, m)
        # the tail of the series beyond H is O(1/H): the truncated sum approaches from below
        a, b = p_fourier(pts, m, 200), p_fourier(pts, m, 400)
        exact = sv.figure_of_merit(pts, m)
        assert a < b < exact + 1e-12 and exact - b < 0.5 * (exact - a) + 1e-3


def test_cross_term_ranks_what_the_figure_ranks():
    m = 5
    nets = [tn.construction(name, m).points() for name in ("hammersley", "lp", "sobol", "new")]
    by_cross = sorted(range(4), key=lambda k: sv.cross_term(nets[k], m))
    by_p = sorted(range(4), key=lambda k: sv.figure_of_merit(nets[k], m))
    assert by_cross == by_p
    # and it tells (0,m,2)-nets apart (S1 cannot: it is the same for all)
    assert len({sv.cross_term(p, m) for p in nets}) > 1


def test_shipped_search_results_are_what_they_claim():
    """Every shipped shiftvar net and cascade3 net, recomputed: t, d2, the figure of merit, the cascade's
    (0,m,3) triples (by the core's exact t of digital nets)."""
    from tmsnets import results
    from tmsnets.search import cascade, shiftvar

    ms = [m for m in range(2, 17) if results.path(shiftvar.RESULTS.format(m=m)).exists()]
    assert set(range(2, 9)) <= set(ms)
    for m in ms:
        r = shiftvar.load(m)
        pts = tn.digital_net(r["matrices"], m)
        assert tn.digital_t_value(r["matrices"], m) == 0 == r["t"]
        assert tn.min_distance2(pts, m) == r["d2"]
        assert sv.cross_term(pts, m) == r["cross_term"] <= r["start_cross_term"]
        # no worse than the construction it starts from
        assert r["cross_term"] <= sv.cross_term(tn.construction("new", m).points(), m)
    for m in range(2, 17):
        r = cascade.load(m)
        assert tn.min_distance2(tn.digital_net(r["matrices"], m), m) == r["d2"]
        assert tn.digital_t_value(cascade.cascade_matrices(*r["matrices"], m, 3), m) == 0 == r["cascade_t3"]
