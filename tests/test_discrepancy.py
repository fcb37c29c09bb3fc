"""The fast L2 discrepancies equal scipy.stats.qmc.discrepancy, and the exact value, on random sets and the paper's nets."""
import json
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.stats import qmc

import tmsnets as tn
from tmsnets.discrepancy import METHODS, discrepancies, discrepancy_direct

EPS = np.finfo(float).eps
# The largest pair-kernel factor of each method: scipy's rounding error in a sum of n² terms is
# about eps · n · B^s (a random walk of n² roundings of relative size eps on a sum of size n² B^s).
BOUND = {"L2-star": 1.0, "CD": 1.5, "WD": 1.5, "MD": 1.875}


def scipy_tol(method, n, s, value):
    if method == "L2-star":  # scipy's error sits under a square root: d(sqrt v) = dv / (2 sqrt v)
        return 1e-10 * value + 32 * EPS * n * BOUND[method] ** s / (2 * value)
    return 1e-10 * abs(value) + 32 * EPS * n * BOUND[method] ** s


def exact_fraction(x, method):
    """scipy's formula (_qmc_cy.pyx) in exact rational arithmetic (floats are dyadic rationals)."""
    n, s = x.shape
    f = [[Fraction(float(v)) for v in row] for row in x]
    half = Fraction(1, 2)

    def pair(a, b):
        d = abs(a - b)
        if method == "CD":
            return 1 + half * abs(a - half) + half * abs(b - half) - half * d
        if method == "WD":
            return Fraction(3, 2) - d + d * d
        if method == "MD":
            return Fraction(15, 8) - abs(a - half) / 4 - abs(b - half) / 4 - Fraction(3, 4) * d + d * d / 2
        return 1 - max(a, b)

    def single(a):
        w = abs(a - half)
        return {"CD": 1 + w / 2 - w * w / 2, "MD": Fraction(5, 3) - w / 4 - w * w / 4, "L2-star": 1 - a * a, "WD": 0}[method]

    def prod(vals):
        p = Fraction(1)
        for v in vals:
            p *= v
        return p

    pairs = sum(prod(pair(a, b) for a, b in zip(f[i], f[j])) for i in range(n) for j in range(n)) / n**2
    singles = sum(prod(single(a) for a in f[i]) for i in range(n)) / n
    return from_means(method, s, singles, pairs)


def from_means(method, s, singles, pairs):
    """The discrepancy from the exact mean single and pair terms (scipy's definitions; L2-star is the root)."""
    if method == "CD":
        return float(Fraction(13, 12) ** s - 2 * singles + pairs)
    if method == "WD":
        return float(pairs - Fraction(4, 3) ** s)
    if method == "MD":
        return float(Fraction(19, 12) ** s - 2 * singles + pairs)
    return float(Fraction(1, 3) ** s - Fraction(2) ** (1 - s) * singles + pairs) ** 0.5


def exact_grid(a, m, method):
    """The same formula for integer points on the 2^m grid, pair products as exact int64 numerators."""
    a = np.asarray(a, dtype=np.int64)
    n, s = a.shape
    X = 2**m
    w = np.abs(2 * a - X)  # w = |2a − X| / (2X)
    d = np.abs(a[:, None, :] - a[None, :, :])
    # Numerators over 8X² (pairs) and 48X² (singles), as in the Rust reference.
    if method == "CD":
        k = 8 * X * X + 2 * X * w[:, None, :] + 2 * X * w[None, :, :] - 4 * X * d
        g = 48 * X * X + 12 * X * w - 6 * w * w
    elif method == "WD":
        k, g = 12 * X * X - 8 * X * d + 8 * d * d, None
    elif method == "MD":
        k = 15 * X * X - X * w[:, None, :] - X * w[None, :, :] - 6 * X * d + 4 * d * d
        g = 80 * X * X - 6 * X * w - 3 * w * w
    else:
        k = 8 * X * (X - np.maximum(a[:, None, :], a[None, :, :]))
        g = 48 * (X * X - a * a)
    assert (16 * X * X) ** s * n < 2**62 and (128 * X * X) ** s < 2**62, "int64 would overflow"
    pairs = Fraction(sum(int(r) for r in np.prod(k, axis=2).sum(axis=1)), (8 * X * X) ** s * n * n)
    singles = Fraction(0) if g is None else Fraction(sum(int(v) for v in np.prod(g, axis=1)), (48 * X * X) ** s * n)
    return from_means(method, s, singles, pairs)


def rel(a, b):
    return abs(a - b) / abs(b)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 40), s=st.integers(1, 4), seed=st.integers(0, 2**32 - 1), grid=st.sampled_from([0, 2, 3, 30]),
       method=st.sampled_from(METHODS))
def test_equals_exact_rational_value(n, s, seed, grid, method):
    """Small sets, also on coarse grids (ties and duplicate points): the exact value, and scipy's."""
    rng = np.random.default_rng(seed)
    x = rng.random((n, s))
    if grid:
        x = np.floor(x * 2**grid) / 2**grid
    e = exact_fraction(x, method)
    assert rel(tn.discrepancy(x, method=method), e) < 1e-13
    assert abs(qmc.discrepancy(x, method=method) - e) <= scipy_tol(method, n, s, e)


@settings(max_examples=12, deadline=None)
@given(n=st.integers(2, 4096), s=st.sampled_from([2, 3, 4]), seed=st.integers(0, 2**32 - 1), ties=st.booleans())
def test_equals_scipy_on_random_sets(n, s, seed, ties):
    rng = np.random.default_rng(seed)
    x = rng.random((n, s))
    if ties:  # repeated coordinate values and repeated points
        x = np.floor(x * 64) / 64
        x[::5] = x[0]
    if s == 4:
        n = min(n, 1500)  # the direct O(n²) path; keep the test short
        x = x[:n]
    ours = discrepancies(x)
    for method in METHODS:
        ref = qmc.discrepancy(x, method=method)
        assert abs(ours[method] - ref) <= scipy_tol(method, n, s, ref), (method, ours[method], ref)


@pytest.mark.parametrize("name", ["new", "gk08", "lp", "hammersley"])
def test_paper_nets_exact_and_scipy(name):
    for m in range(4, 11):
        pts = tn.construction(name, m).points()
        ours = discrepancies(pts, m)
        floats = discrepancies(pts / 2.0**m)
        for method in METHODS:
            assert ours[method] == floats[method]  # the grid and the float path read the same numbers
            assert rel(ours[method], exact_grid(pts, m, method)) < 1e-12, (name, m, method)
            ref = qmc.discrepancy(pts / 2.0**m, method=method)
            # scipy's own rounding dominates here: the exact value is far closer to ours than to scipy's
            assert abs(ours[method] - ref) <= scipy_tol(method, 2**m, 2, ref), (name, m, method, ours[method], ref)


def test_three_dimensional_nets_exact():
    for m in range(2, 7):
        pts = tn.construction("sobol", m, 3).points()
        for method in METHODS:
            assert rel(tn.discrepancy(pts, m, method), exact_grid(pts, m, method)) < 1e-12


def test_direct_reference_and_integer_dtypes():
    pts = tn.construction("new", 8).points()
    x = pts / 256.0
    for method in METHODS:
        v = tn.discrepancy(pts, 8, method)
        assert rel(v, discrepancy_direct(x, method)) < 1e-13
        for dt in (np.int64, np.uint16, np.int32):
            assert tn.discrepancy(pts.astype(dt), 8, method) == v


@pytest.mark.parametrize("points, m, method, msg", [
    (np.array([[0.5, 1.0]]), None, "CD", r"\[0, 1\)"),
    (np.array([[0.5, -0.1]]), None, "CD", r"\[0, 1\)"),
    (np.array([[0.5, np.nan]]), None, "CD", "NaN"),
    (np.array([[0.5, np.inf]]), None, "WD", "NaN or infinity"),
    (np.array([0.5, 0.2]), None, "CD", "2-D"),
    (np.zeros((0, 2)), None, "CD", "non-empty"),
    (np.zeros((2, 2, 2)), None, "CD", "2-D"),
    (np.array([[0.5, 0.25]]), None, "XD", "unknown discrepancy method"),
    (np.array([[1, 2]]), None, "CD", "give m"),
    (np.array([[1, 4]]), 2, "CD", r"\[0, 2\^2\)"),
    (np.array([[1, -1]]), 2, "CD", r"\[0, 2\^2\)"),
    (np.array([[0.5, 0.25]]), 4, "CD", "integers on the 2\\^m grid"),
    (np.array([[1, 2]]), 0, "CD", "m must be"),
    (np.array([[1, 2]]), 33, "CD", "m must be"),
])
def test_bad_input(points, m, method, msg):
    with pytest.raises(ValueError, match=msg):
        tn.discrepancy(points, m, method)


def run(*args):
    return subprocess.run([sys.executable, "-m", "tmsnets", *map(str, args)], capture_output=True, text=True)


def test_cli_analyze_discrepancy(tmp_path):
    r = run("analyze", "--construction", "gk08", "--m", "7", "--json", "--discrepancy")
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)["discrepancy"]
    pts = tn.construction("gk08", 7).points()
    assert set(got) == set(METHODS)
    for method in METHODS:
        assert got[method] == pytest.approx(exact_grid(pts, 7, method), rel=1e-12)
    f = tmp_path / "p.txt"
    np.savetxt(f, pts, fmt="%d")
    r = run("analyze", f, "--m", "7", "--json", "--discrepancy")
    assert r.returncode == 0 and json.loads(r.stdout)["discrepancy"] == got
    assert "discrepancy" not in json.loads(run("analyze", f, "--m", "7", "--json").stdout)


def test_tradeoff_small_m(tmp_path):
    from tmsnets.paper import tradeoff as pt

    res = pt.write_tradeoff(tmp_path, min_m=4, max_m=6)
    rows = res["rows"]
    assert [(r["m"], r["net"]) for r in rows] == [(m, name) for m in range(4, 7) for name in pt.NETS]
    for r in rows:
        pts = pt._points(r["net"], r["m"])
        assert r["d2"] == tn.min_distance2(pts, r["m"])
        assert r["WD"] == tn.discrepancy(pts, r["m"], "WD") and r["L2-star"] == tn.discrepancy(pts, r["m"], "L2-star")
        assert r["n_sqrt_WD"] == pytest.approx(r["n"] * r["WD"] ** 0.5)
        assert r["dmin_sqrt_n"] == pytest.approx((r["d2"] / r["n"]) ** 0.5)
    concl = res["conclusion"]
    assert -1 <= concl["rho_wd"] <= 1 and concl["top_wd_ratio_worst"] >= 1.0
    assert f"{concl['rho_wd']:+.2f}" in concl["text"]
    md, png = res["files"]
    assert md.read_text().count("\n| ") == len(rows) + 1 and concl["text"] in md.read_text()
    assert png.stat().st_size > 10_000
    with pytest.raises(ValueError):
        pt.tradeoff_rows(5, 4)
