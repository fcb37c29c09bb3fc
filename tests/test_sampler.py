"""The ``tmsnets`` Mitsuba sampler (tmsnets.mitsuba.sampler) against Mitsuba itself and against brute force:
the sampler contract (seeds, fork, clone, dimensions, symbolic loops), each pixel's points are the net
they claim (checked by counting elementary intervals and by matching shifts, independently of tmsnets'
kernels), unbiasedness with Mitsuba's ``path`` against its ``independent`` sampler, and bad input."""
from __future__ import annotations

import numpy as np
import pytest

mi = pytest.importorskip("mitsuba")
dr = pytest.importorskip("drjit")
if not dr.has_backend(dr.JitBackend.LLVM):
    pytest.skip("Dr.Jit's LLVM backend (libLLVM) is not available", allow_module_level=True)

from hypothesis import given, settings, strategies as st  # noqa: E402
from scipy import stats  # noqa: E402

import tmsnets as tn  # noqa: E402
import tmsnets.mitsuba as tm  # noqa: E402
from tmsnets.mitsuba import sampler as tms  # noqa: E402
from reference import same_expectation, welch  # noqa: E402,F401

mi.set_log_level(mi.LogLevel.Error)

PATH = {"type": "path", "max_depth": 5}
# zsobol is pbrt's ZSobol: Owen-scrambled Sobol' only (other randomisations are refused, tested below).
CONFIGS = [(s, r) for s in tms.STRATEGIES for r in tms.RANDOMIZATIONS if s != "zsobol" or r == "owen"]
# Nets the cascade runs as y = σ(x): the (0,m,2)-nets, and where the sampler has them the cascade nets
# whose three consecutive dimensions are a (0,m,3)-net.
CHAIN_NETS = tuple(p for p in getattr(tms, "CASCADE_NETS", ()) if p in tms.POINTS)
NET_POINTS = ("best", "sobol", "lp", "new") + CHAIN_NETS
# A cascade may run in groups of dimensions (property ``group``, 0: one cascade over every dimension).
GROUPED = "group" in tms.DEFAULTS
GROUPS = (None, 0, 1, 2, 3) if GROUPED else (None,)  # None: the default
# The requests of the brute-force tests: next_2d, next_2d, next_1d, next_2d -> dimensions 0..6.
CALLS = (2, 2, 1, 2)
PAIRS_2D = ((0, 1), (2, 3), (5, 6))  # the pairs one next_2d call hands out
N_DIMS = sum(CALLS)


# -- helpers ------------------------------------------------------------------------------------------
def box(sampler: dict, size: int = 16, bright: float = 1.0, integrator: dict = PATH) -> dict:
    d = tm.scenes.cornell_box(size, size, dict(integrator))
    d["sensor"]["sampler"] = dict(sampler)
    if bright != 1.0:
        rad = d["light"]["emitter"]["radiance"]
        rad["value"] = [v * bright for v in rad["value"]]
    return d


def render(scene, seed: int, spp: int = 0) -> np.ndarray:
    return np.asarray(mi.render(scene, seed=seed, spp=spp), dtype=np.float64)


def renders(sampler: dict, n: int, seed0: int, bright: float = 1.0) -> np.ndarray:
    sc = mi.load_dict(box(sampler, bright=bright))
    return np.stack([render(sc, seed0 + k) for k in range(n)])


def tmsnets(spp: int = 16, **kw) -> dict:
    if kw.get("strategy") == "zsobol":  # pbrt's ZSobol takes neither (it is Owen-scrambled Sobol')
        kw = {k: v for k, v in kw.items() if k not in ("points", "randomize")}
    return {"type": "tmsnets", "sample_count": spp, **kw}


def load_sampler(strategy, randomize, points, m, group=None, **kw):
    d = {"type": "tmsnets", "sample_count": 2**m, "strategy": strategy, "randomize": randomize, "points": points}
    if strategy == "zsobol":  # pbrt's ZSobol takes neither (it is Owen-scrambled Sobol')
        d.pop("randomize"), d.pop("points")
    if group is not None:
        d["group"] = group
    return mi.load_dict({**d, **kw})


def effective_group(strategy, group) -> int:
    if strategy != "cascade":
        return 0
    return tms.DEFAULTS.get("group", 0) if group is None else group


def true_dims(calls, strategy, group) -> list[int]:
    """The sampler dimension of each output of `calls`: in a cascade in groups of g >= 2, a 2-D request
    that would straddle two groups starts the next one (a model of the rule, written independently)."""
    g, d, out = effective_group(strategy, group), 0, []
    for c in calls:
        if c == 2 and g >= 2 and d % g == g - 1:
            d += 1
        out += list(range(d, d + c))
        d += c
    return out


def cascade_blocks(group, dims: int | None = None, calls=CALLS) -> list[list[int]]:
    """Dimensions 0..dims-1 split into the cascades that share the sample index: groups of `group`
    consecutive dimensions, or without groups (group 0) one cascade of DIMENSIONS distinct dimensions
    (past them it starts again)."""
    g = (tms.DEFAULTS.get("group", 0) if group is None else group) or tms.DIMENSIONS
    used = set(true_dims(calls, "cascade", group))
    dims = max(used) + 1 if dims is None else dims
    blocks = [[d for d in range(a, min(a + g, dims)) if d in used] for a in range(0, dims, g)]
    return [b for b in blocks if b]


def net_pairs(strategy: str, group) -> list[tuple[int, int]]:
    """The dimension pairs that are the net: a cascade's consecutive dimensions, else one request's."""
    if strategy != "cascade":
        return list(PAIRS_2D)
    return [(b[i], b[i + 1]) for b in cascade_blocks(group) for i in range(len(b) - 1) if b[i + 1] == b[i] + 1]


def draw(s, calls=CALLS) -> np.ndarray:
    """The sampler's outputs for the requests `calls` (1 = next_1d, 2 = next_2d) as float64
    (dimensions, lanes)."""
    out = []
    for c in calls:
        if c == 1:
            out.append(np.asarray(s.next_1d(), dtype=np.float64))
        else:
            p = np.asarray(s.next_2d(), dtype=np.float64)
            out += [p[0], p[1]]
    return np.stack(out)


def pixel_dims(strategy, randomize, points, m, seed, n_pixels, calls=CALLS, group=None) -> np.ndarray:
    """float64 (n_pixels, 2^m, dimensions): each pixel's samples (lanes pixel·spp .. pixel·spp + spp - 1),
    at their sampler dimensions (a dimension skipped by the group rule is NaN)."""
    s = load_sampler(strategy, randomize, points, m, group)
    s.seed(seed, n_pixels * 2**m)
    v = draw(s, calls)
    assert v.shape == (sum(calls), n_pixels * 2**m)
    assert np.all((v >= 0) & (v < 1))
    v = placed_from(v, calls, strategy, group)
    return v.T.reshape(n_pixels, 2**m, v.shape[0])


def placed_from(v, calls, strategy, group) -> np.ndarray:
    dims = true_dims(calls, strategy, group)
    out = np.full((max(dims) + 1, v.shape[1]), np.nan)
    out[dims] = v
    return out


def to_grid(v, m: int) -> np.ndarray:
    """Floats (uint32 fixed point >> 8, times 2^-24) -> the 2^m grid: floor is exact for m <= 24."""
    v = np.asarray(v, dtype=np.float64)
    return np.floor(np.where(np.isnan(v), -1.0, v) * 2**m).astype(np.int64)  # NaN: a skipped dimension


def is_0m2_net(x, y, m: int) -> bool:
    """Brute force: every elementary interval [a/2^k, (a+1)/2^k) x [b/2^(m-k), (b+1)/2^(m-k)) of area
    2^-m holds exactly one of the points (x, y in [0, 1), floats)."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if len(x) != 2**m:
        return False
    for k in range(m + 1):
        a = np.floor(x * 2**k).astype(np.int64)
        b = np.floor(y * 2 ** (m - k)).astype(np.int64)
        counts = np.zeros((2**k, 2 ** (m - k)), dtype=np.int64)
        np.add.at(counts, (a, b), 1)
        if not np.all(counts == 1):
            return False
    return True


def is_0m3_net(p, m: int) -> bool:
    """Brute force in 3-D: every elementary box of volume 2^-m (widths 2^-k1, 2^-k2, 2^-k3, k1+k2+k3 = m)
    holds exactly one of the points p (2^m, 3)."""
    p = np.asarray(p, dtype=np.float64)
    if len(p) != 2**m:
        return False
    for k1 in range(m + 1):
        for k2 in range(m + 1 - k1):
            k = (k1, k2, m - k1 - k2)
            cells = [np.floor(p[:, i] * 2 ** k[i]).astype(np.int64) for i in range(3)]
            idx = (cells[0] * 2 ** k[1] + cells[1]) * 2 ** k[2] + cells[2]
            if not np.all(np.bincount(idx, minlength=2**m) == 1):
                return False
    return True


def stratified_1d(v, m: int) -> bool:
    """One value in every interval [k/2^m, (k+1)/2^m)."""
    return np.array_equal(np.sort(to_grid(v, m)), np.arange(2**m))


def min_torus_d2(p) -> float:
    """Brute force over all pairs: the smallest squared toroidal distance of points p (n, 2)."""
    p = np.asarray(p, dtype=np.float64)
    d = np.abs(p[:, None, :] - p[None, :, :])
    d = np.minimum(d, 1.0 - d)
    d2 = (d**2).sum(-1)
    np.fill_diagonal(d2, np.inf)
    return float(d2.min())


def net_points(points: str, m: int) -> np.ndarray:
    """The net's integer points on the 2^m grid, (2^m, 2)."""
    return (tms.net_table(points, m).astype(np.int64) >> (32 - m)).astype(np.int64)


def chain(points: str, m: int, dims: int) -> np.ndarray:
    """(2^m, dims): (u, σ(u), σ²(u), ...) for every u on the grid, σ read off the net (y = σ(x))."""
    net = net_points(points, m)
    sigma = np.full(2**m, -1, dtype=np.int64)
    sigma[net[:, 0]] = net[:, 1]
    assert np.all(sigma >= 0)
    rows = [np.arange(2**m)]
    for _ in range(dims - 1):
        rows.append(sigma[rows[-1]])
    return np.stack(rows, axis=1)


def _encode(pts, m):
    pts = np.asarray(pts, dtype=np.int64)
    return np.sort((pts << (m * np.arange(pts.shape[1]))).sum(axis=1))


def matching_shift(pix, net, m: int, how: str):
    """A shift s (one per column) with pix = net XOR s (how = 'xor') or pix = net + s mod 2^m
    (how = 'add') as point sets, or None. Brute force over the candidates that take net point q to
    the pixel's first point."""
    want = _encode(net, m)
    for q in net:
        if how == "xor":
            s = pix[0] ^ q
            moved = pix ^ s
        else:
            s = (pix[0] - q) % 2**m
            moved = (pix - s) % 2**m
        if np.array_equal(_encode(moved, m), want):
            return s
    return None


# -- the oracles themselves ----------------------------------------------------------------------------
def test_brute_force_oracles():
    m = 4
    net = net_points("best", m)
    assert is_0m2_net((net[:, 0] + 0.5) / 2**m, (net[:, 1] + 0.5) / 2**m, m)
    diag = np.arange(2**m) / 2**m
    assert not is_0m2_net(diag, diag, m)  # every 1-D projection stratified, no (0,m,2)-net
    bad = net.copy()
    bad[[0, 8], 1] = bad[[8, 0], 1]  # (0, 0), (8, 15) -> (0, 15), (8, 0): (4, 14) shares a cell
    assert not is_0m2_net(bad[:, 0] / 2**m, bad[:, 1] / 2**m, m)
    assert not stratified_1d(np.r_[diag[:-1], 0.0], m)
    s = np.array([5, 9])
    found = matching_shift(net ^ s, net, m, "xor")
    assert found is not None and np.array_equal(_encode(net ^ found, m), _encode(net ^ s, m))
    found = matching_shift((net + s) % 2**m, net, m, "add")
    assert found is not None and np.array_equal(_encode((net + found) % 2**m, m), _encode((net + s) % 2**m, m))
    assert matching_shift(bad, net, m, "add") is None and matching_shift(bad, net, m, "xor") is None
    # the chain of the net: consecutive columns are the net, column 0 is every grid value
    c = chain("best", m, 4)
    assert np.array_equal(np.sort(c[:, 0]), np.arange(2**m))
    for d in range(3):
        assert np.array_equal(_encode(c[:, [d, d + 1]], m), _encode(net, m))
    # the d2 of the net, brute force on the torus, against the catalog's
    assert round(min_torus_d2(net / 2**m) * 4**m) == tn.catalog.best(m)["d2"]


# -- 1. the contract ---------------------------------------------------------------------------------
@pytest.mark.parametrize("strategy,randomize", CONFIGS)
def test_same_seed_same_image_other_seed_other_image(strategy, randomize):
    cfg = tmsnets(16, strategy=strategy, randomize=randomize)
    sc = mi.load_dict(box(cfg))
    a = render(sc, 3)
    assert a.shape == (16, 16, 3) and np.all(np.isfinite(a)) and a.mean() > 0
    assert np.array_equal(a, render(sc, 3))  # bitwise, the same scene rendered again
    assert np.array_equal(a, render(mi.load_dict(box(cfg)), 3))  # and a scene loaded afresh
    b = render(sc, 4)
    assert not np.array_equal(a, b)
    assert np.mean(a != b) > 0.5  # most pixels change, not one corner
    # the sampler's own seed property is part of the seed
    c = render(mi.load_dict(box(dict(cfg, seed=1))), 3)
    assert np.mean(a != c) > 0.5


@pytest.mark.parametrize("strategy", ["cascade", "padded"])
def test_randomization_changes_the_image(strategy):
    imgs = {r: render(mi.load_dict(box(tmsnets(16, strategy=strategy, randomize=r))), 3) for r in tms.RANDOMIZATIONS}
    for r, q in [("owen", "digital"), ("owen", "toroidal"), ("digital", "toroidal")]:
        assert np.mean(imgs[r] != imgs[q]) > 0.5, (r, q)


@pytest.mark.parametrize("strategy,randomize,points", [("cascade", "owen", "best"), ("padded", "digital", "lp"),
                                                       ("zsobol", "owen", "sobol"), ("cascade", "toroidal", "new")])
def test_fork_is_unseeded_with_the_same_configuration(strategy, randomize, points):
    group = 2 if GROUPED and strategy == "cascade" else None  # not the default: fork must copy it
    s = load_sampler(strategy, randomize, points, 5, group, seed=9)
    s.seed(7, 4 * 32)
    draw(s)
    f = s.fork()
    assert type(f) is type(s) and f is not s
    assert (f.strategy, f.points, f.randomization, f.sample_count(), f.base_seed) == (strategy, points, randomize, 32, 9)
    assert getattr(f, "group", None) == getattr(s, "group", None)
    if group is not None:
        assert f.group == group
    with pytest.raises(Exception, match="before seed"):
        f.next_2d()  # unseeded
    # the same configuration: seeded alike, the fork hands out what a fresh sampler does
    fresh = load_sampler(strategy, randomize, points, 5, group, seed=9)
    f.seed(7, 4 * 32)
    fresh.seed(7, 4 * 32)
    assert np.array_equal(draw(f), draw(fresh))
    # and the original is unaffected by the fork
    ref = load_sampler(strategy, randomize, points, 5, group, seed=9)
    ref.seed(7, 4 * 32)
    draw(ref)
    assert np.array_equal(draw(s), draw(ref))


@pytest.mark.parametrize("strategy", tms.STRATEGIES)
def test_clone_of_an_unseeded_sampler_has_the_same_configuration(strategy):
    s = load_sampler(strategy, "digital", "lp", 4, seed=2)
    c = s.clone()
    want = ("sobol", "owen") if strategy == "zsobol" else ("lp", "digital")  # zsobol has no choice
    assert (c.strategy, c.points, c.randomization, c.sample_count(), c.base_seed) == (strategy, *want, 16, 2)
    assert getattr(c, "group", None) == getattr(s, "group", None)
    s.seed(5, 3 * 16)
    c.seed(5, 3 * 16)
    assert np.array_equal(draw(s), draw(c))


@pytest.mark.parametrize("strategy", tms.STRATEGIES)
def test_clone_of_a_seeded_sampler_continues_its_stream(strategy):
    s = load_sampler(strategy, "owen", "best", 4)
    s.seed(7, 3 * 16)
    s.next_2d()
    s.next_1d()
    c = s.clone()
    for _ in range(3):
        assert np.array_equal(np.asarray(s.next_2d()), np.asarray(c.next_2d()))
        assert np.array_equal(np.asarray(s.next_1d()), np.asarray(c.next_1d()))


def test_prb_forward_gradient_agrees_with_the_independent_sampler():
    def grads(sampler):
        out = []
        sc = mi.load_dict(box(sampler, integrator={"type": "prb", "max_depth": 4}))
        params = mi.traverse(sc)
        key = "red.reflectance.value"
        dr.enable_grad(params[key])
        params.update()
        for seed in range(1, 7):
            img = mi.render(sc, params, seed=seed)
            dr.forward(params[key])
            out.append(np.asarray(dr.grad(img), dtype=np.float64).sum(axis=(0, 1)))
        return np.array(out)

    a, b = grads(tmsnets(64)), grads({"type": "independent", "sample_count": 64})
    t = (a.mean(0) - b.mean(0)) / np.sqrt(a.var(0, ddof=1) / len(a) + b.var(0, ddof=1) / len(b))
    assert np.all(np.abs(t) < 6), (a.mean(0), b.mean(0), t)


@pytest.mark.parametrize("strategy", tms.STRATEGIES)
def test_dimensions_advance(strategy):
    s = load_sampler(strategy, "owen", "best", 4)
    s.seed(1, 4 * 16)
    a, b = np.asarray(s.next_2d()), np.asarray(s.next_2d())
    c, d = np.asarray(s.next_1d()), np.asarray(s.next_1d())
    assert np.mean(a != b) > 0.9 and np.mean(c != d) > 0.9 and np.mean(a[0] != c) > 0.9
    assert np.mean(a[0] != a[1]) > 0.9  # the two coordinates of one request differ too


@pytest.mark.parametrize("strategy", tms.STRATEGIES)
def test_symbolic_and_evaluated_loops_render_the_same_image(strategy):
    # Mitsuba's path integrator runs its bounces in a symbolic loop: the dimension must be loop state
    # (a Python counter would hand every bounce the same dimensions in the symbolic loop only).
    sc = mi.load_dict(box(tmsnets(16, strategy=strategy), size=8))
    old = dr.flag(dr.JitFlag.SymbolicLoops)
    try:
        dr.set_flag(dr.JitFlag.SymbolicLoops, True)
        a = render(sc, 5)
        dr.set_flag(dr.JitFlag.SymbolicLoops, False)
        b = render(sc, 5)
    finally:
        dr.set_flag(dr.JitFlag.SymbolicLoops, old)
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)


# -- 2. each pixel's points are the net they claim (brute force) -----------------------------------------
def _pixels_differ(px) -> bool:
    return any(not np.array_equal(px[0], p) for p in px[1:])


def test_cascade_nets_have_every_three_consecutive_dimensions_a_0m3_net():
    # the claim behind the cascade nets (pascal, cascade3), brute force on their chains u, σ(u), σ²(u), ...
    for points in CHAIN_NETS:
        for m in range(2, 9):
            c = chain(points, m, 5)
            for d in range(3):
                assert is_0m3_net((c[:, d:d + 3] + 0.5) / 2**m, m), (points, m, d)
    # while for most (0,m,2)-nets (x, σ(x), σ²(x)) is not one (the oracle can fail)
    assert not is_0m3_net((chain("sobol", 6, 3) + 0.5) / 2**6, 6)


def test_every_2d_request_of_the_default_cascade_is_a_net():
    # the group rule moves a 2-D request that would straddle two groups into the next group: every
    # request of CALLS (next_2d, next_2d, next_1d, next_2d) is one of the cascade's net pairs
    dims = true_dims(CALLS, "cascade", None)
    requests, k = [], 0
    for c in CALLS:
        if c == 2:
            requests.append((dims[k], dims[k + 1]))
        k += c
    assert set(requests) <= set(net_pairs("cascade", None)), requests
    px = pixel_dims("cascade", "owen", tms.DEFAULTS["points"], 6, 5, 2)
    for p in px:
        for d0, d1 in requests:
            assert is_0m2_net(p[:, d0], p[:, d1], 6), (d0, d1)


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(["cascade", "padded"]), st.sampled_from(["digital", "toroidal"]), st.sampled_from(NET_POINTS),
       st.integers(2, 8), st.integers(0, 2**32 - 1), st.integers(1, 4), st.sampled_from(GROUPS))
def test_shifts_give_each_pixel_the_net(strategy, randomize, points, m, seed, n_pixels, group):
    """digital: the pixel's points XOR a shift are the net; toroidal: plus a shift mod 1. The net's
    points sit on the 2^m grid and a shift moves them all by the same sub-cell offset (no carry), so
    on the grid the pixel's points are the net XOR / plus an integer shift, exactly."""
    how = "xor" if randomize == "digital" else "add"
    px = pixel_dims(strategy, randomize, points, m, seed, n_pixels, group=group if strategy == "cascade" else None)
    net = net_points(points, m)
    assert is_0m2_net((net[:, 0] + 0.5) / 2**m, (net[:, 1] + 0.5) / 2**m, m)  # the oracle's net is one
    d2_net = min_torus_d2(net / 2**m)
    for p, g in zip(px, to_grid(px, m)):
        for d0, d1 in net_pairs(strategy, group):
            assert matching_shift(g[:, [d0, d1]], net, m, how) is not None, (d0, d1)
            if how == "add":  # a toroidal shift keeps d_min: the pixel's float points have the net's
                assert abs(np.sqrt(min_torus_d2(p[:, [d0, d1]])) - np.sqrt(d2_net)) < 1e-6, (d0, d1)
        for d in true_dims(CALLS, strategy, group):  # every dimension alone (one is a next_1d) is stratified
            assert stratified_1d(p[:, d], m), d
        if strategy == "cascade":
            # sample j runs along one chain u, σ(u), σ²(u), ... through every dimension of its cascade
            for b in cascade_blocks(group):
                rows = chain(points, m, b[-1] - b[0] + 1)[:, [d - b[0] for d in b]]
                assert matching_shift(g[:, b], rows, m, how) is not None, b
    if n_pixels > 1:
        assert _pixels_differ(px)


@pytest.mark.parametrize("strategy,group", [("padded", None)] + [("cascade", g) for g in GROUPS if g != 0])
@pytest.mark.parametrize("randomize", ["digital", "toroidal"])
def test_requests_and_groups_have_their_own_index_shuffle(strategy, group, randomize):
    # each request (padded) or each group (a cascade in groups) shuffles the sample index: the first
    # dimensions of two of them, both the net's x, are (nearly always) no shift of each other sample by
    # sample. Without a shuffle every pixel would be; a uniform shuffle of 2^m, m >= 3, almost never
    # (the hash-based shuffles reach few permutations of 8: ~0.5 % of pixels at m = 3).
    blocks = cascade_blocks(group) if strategy == "cascade" else [[0, 1], [2, 3]]
    if len(blocks) < 2:
        return  # one cascade over every dimension: nothing shuffled
    for m in (3, 5):
        px = pixel_dims(strategy, randomize, "best", m, 11, 64, group=group)
        g = to_grid(px, m)
        a, b = g[:, :, blocks[0][0]], g[:, :, blocks[1][0]]
        diff = a ^ b if randomize == "digital" else (a - b) % 2**m
        aligned = np.mean([len(np.unique(r)) == 1 for r in diff])
        assert aligned < 0.05, (m, aligned)


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(tms.STRATEGIES), st.sampled_from(NET_POINTS), st.integers(2, 8),
       st.integers(0, 2**32 - 1), st.integers(1, 5), st.sampled_from(GROUPS))
def test_owen_scrambling_gives_each_pixel_a_0m2_net(strategy, points, m, seed, n_pixels, group):
    group = group if strategy == "cascade" else None
    px = pixel_dims(strategy, "owen", points, m, seed, n_pixels, group=group)
    for p in px:
        for d0, d1 in net_pairs(strategy, group):
            assert is_0m2_net(p[:, d0], p[:, d1], m), (d0, d1)
        for d in true_dims(CALLS, strategy, group):  # every dimension alone (one is a next_1d) is stratified
            assert stratified_1d(p[:, d], m), d
        if strategy == "cascade" and points in CHAIN_NETS:  # and their triples are (0,m,3)-nets
            for b in cascade_blocks(group):
                for i in range(len(b) - 2):
                    assert is_0m3_net(p[:, b[i:i + 3]], m), b[i:i + 3]
    # nested scrambling reaches the digits below the grid too
    assert np.any(to_grid(px, 24) % 2 ** (24 - m) != 0)
    if n_pixels > 1:
        assert _pixels_differ(px)


@pytest.mark.parametrize("points", tms.POINTS)
def test_every_points_name_gives_each_pixel_nets(points):
    nets3 = getattr(tms, "NETS3", ())
    for strategy in ("cascade", "padded"):
        for m in (3, 5):
            px = pixel_dims(strategy, "owen", points, m, 77, 2)
            for p in px:
                for d0, d1 in net_pairs(strategy, None):
                    assert is_0m2_net(p[:, d0], p[:, d1], m), (strategy, m, d0, d1)
                if strategy == "cascade" and (points in CHAIN_NETS or points in nets3):
                    for b in cascade_blocks(None):
                        for i in range(len(b) - 2):
                            assert is_0m3_net(p[:, b[i:i + 3]], m), (m, b[i:i + 3])


@pytest.mark.parametrize("strategy,randomize", CONFIGS)
def test_1d_requests_are_stratified(strategy, randomize):
    m = 5
    px = pixel_dims(strategy, randomize, "best", m, 123, 3, calls=(1, 1, 2, 1, 1, 1))
    for p in px:
        for d in true_dims((1, 1, 2, 1, 1, 1), strategy, None):
            assert stratified_1d(p[:, d], m), d


@pytest.mark.parametrize("group", GROUPS[:2])
def test_cascade_dimensions_far_out(group):
    # past DIMENSIONS (one cascade) or in the later groups: still stratified, the cascade's pairs still
    # nets, and new randomisation (dimension DIMENSIONS is no copy of dimension 0)
    m, total = 4, tms.DIMENSIONS + 6
    s = load_sampler("cascade", "owen", "best", m, group)
    s.seed(3, 2 * 2**m)
    calls = (2,) * (total // 2)
    v = placed_from(draw(s, calls), calls, "cascade", group)
    used = true_dims(calls, "cascade", group)
    total = max(used) + 1
    pairs = [(b[i], b[i + 1]) for b in cascade_blocks(group, total, calls) for i in range(len(b) - 1)
             if b[i] >= tms.DIMENSIONS - 4 and b[i + 1] == b[i] + 1]
    assert len(pairs) >= 3
    for lanes in (slice(0, 2**m), slice(2**m, 2 ** (m + 1))):
        for d in used:
            if d >= tms.DIMENSIONS - 4:
                assert stratified_1d(v[d, lanes], m), d
        for d0, d1 in pairs:
            assert is_0m2_net(v[d0, lanes], v[d1, lanes], m), (d0, d1)
        assert not np.array_equal(v[0, lanes], v[tms.DIMENSIONS, lanes])


# -- 3. unbiased with Mitsuba's path -------------------------------------------------------------------
@pytest.fixture(scope="module")
def references():
    """Mitsuba's independent sampler on the 16x16 Cornell box: 8 renders at 1024 spp, and 8 at 512 spp
    of the same box with a light 4 % brighter."""
    ref = renders({"type": "independent", "sample_count": 1024}, 8, 1000)
    bright = renders({"type": "independent", "sample_count": 512}, 8, 2000, bright=1.04)
    return ref, bright


@pytest.mark.parametrize("strategy,randomize", [("cascade", "owen"), ("padded", "owen"), ("zsobol", "owen"),
                                                ("cascade", "digital"), ("cascade", "toroidal")])
def test_path_is_unbiased_against_mitsubas_independent(references, strategy, randomize):
    ref, bright = references
    a = renders(tmsnets(64, strategy=strategy, randomize=randomize), 8, 10)
    ok, p_min, chi_p = same_expectation(a, ref)
    assert ok, (p_min, chi_p)
    # the test has power: a light 4 % brighter is told apart
    assert not same_expectation(a, bright)[0]


# -- 4. bad input ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name,bad,known", [("strategy", "halton", tms.STRATEGIES), ("points", "nope", tms.POINTS),
                                            ("randomize", "cranley", tms.RANDOMIZATIONS)])
def test_unknown_names_are_refused_with_the_known_ones(name, bad, known):
    with pytest.raises(Exception) as e:
        mi.load_dict({"type": "tmsnets", name: bad})
    msg = str(e.value)
    assert f"unknown {name} '{bad}'" in msg
    for k in known:
        assert k in msg, k


def test_sample_count_rounds_up_to_a_power_of_two():
    assert mi.load_dict(tmsnets(48)).sample_count() == 64
    assert mi.load_dict(tmsnets(64)).sample_count() == 64
    assert mi.load_dict(tmsnets(65)).sample_count() == 128
    s = mi.load_dict(tmsnets(16))
    s.set_sample_count(24)
    assert s.sample_count() == 32
    # and in a scene
    sc = mi.load_dict(box(tmsnets(48), size=4))
    assert sc.sensors()[0].sampler().sample_count() == 64
    with pytest.raises(Exception, match="at most 2"):
        mi.load_dict(tmsnets(2**17, strategy="cascade"))


@pytest.mark.skipif(not GROUPED, reason="this sampler has no group property")
@pytest.mark.parametrize("group", [-1, tms.DIMENSIONS + 1])
def test_group_out_of_range_is_refused(group):
    with pytest.raises(Exception, match="group must be in"):
        mi.load_dict({"type": "tmsnets", "group": group})


# -- 5. the command line -------------------------------------------------------------------------------
def _cli(*args, cwd=None):
    import subprocess
    import sys

    exe = [sys.executable, "-m", "tmsnets", "render", *args]
    return subprocess.run(exe, capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.mark.parametrize("flag,bad,known", [("--strategy", "spiral", "cascade, padded, zsobol"),
                                            ("--points", "nope", "best, new"),
                                            ("--randomize", "shuffle", "owen, digital, toroidal")])
def test_cli_refuses_unknown_names_in_one_line(tmp_path, flag, bad, known):
    r = _cli("--scene", "cornell-box", "--integrator", "path", "--spp", "4", flag, bad, "-o", str(tmp_path / "a.png"))
    assert r.returncode == 2
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and bad in err[0] and known in err[0], r.stderr


def test_cli_refuses_more_than_2_32_samples_in_one_line(tmp_path):
    for integ in ("path", "tmsnets_direct"):
        r = _cli("--scene", "cornell-box", "--integrator", integ, "--spp", "2", "--size", "100000",
                 "-o", str(tmp_path / "a.png"))
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert "2^32" in r.stderr


def test_cli_renders_an_xml_scene_with_path_and_the_tmsnets_sampler(tmp_path):
    import json

    scene = tmp_path / "scene.xml"
    scene.write_text("""<scene version="3.0.0">
  <sensor type="perspective"><transform name="to_world"><lookat origin="0,0,4" target="0,0,0" up="0,1,0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film>
    <sampler type="independent"><integer name="sample_count" value="4"/></sampler></sensor>
  <shape type="sphere"><bsdf type="diffuse"/></shape>
  <shape type="rectangle"><transform name="to_world"><translate value="0,0,3"/></transform>
    <emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>
</scene>""")
    out = tmp_path / "img.npy"
    r = _cli("--scene", str(scene), "--integrator", "path", "--spp", "16", "--seed", "3", "-o", str(out), "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["sampler"]["type"] == "tmsnets" and info["spp"] == 16 and info["integrator"] == "path"
    major = int(str(info["llvm"]).split(".")[0])
    assert major >= 16  # scripts/install.sh makes sure of it: Mitsuba's path aborts with LLVM 15
    img = np.load(out)
    assert img.shape[:2] == (8, 8) and np.isfinite(img).all() and img.mean() > 0
    # the same command renders the same image
    out2 = tmp_path / "img2.npy"
    assert _cli("--scene", str(scene), "--integrator", "path", "--spp", "16", "--seed", "3", "-o", str(out2)).returncode == 0
    assert np.array_equal(img, np.load(out2))
    # spp that is no power of two rounds up, with a note
    r = _cli("--scene", str(scene), "--integrator", "path", "--spp", "12", "-o", str(out2), "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["spp"] == 16 and "16 spp" in r.stderr


def test_what_llvm_15_aborted_renders_with_the_llvm_dr_jit_uses():
    # directional and constant emitters, a cylinder, the gaussian filter and `path`: each aborted inside
    # Mitsuba with libLLVM 15; scripts/install.sh makes sure of >= 16
    assert dr.detail.llvm_version()[0] >= 16
    T = mi.ScalarTransform4f
    d = {"type": "scene", "integrator": {"type": "path", "max_depth": 4},
         "sensor": {"type": "perspective", "to_world": T().look_at(origin=[0, 0, 5], target=[0, 0, 0], up=[0, 1, 0]),
                    "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "gaussian"}},
                    "sampler": tmsnets(16)},
         "sun": {"type": "directional", "direction": [0, 0, -1]}, "sky": {"type": "constant"},
         "rod": {"type": "cylinder", "radius": 0.5, "bsdf": {"type": "diffuse"}}}
    img = render(mi.load_dict(d), 1)
    assert np.isfinite(img).all() and img.mean() > 0


@pytest.mark.parametrize("integrator", [{"type": "direct"}, {"type": "volpath", "max_depth": 4},
                                        {"type": "aov", "aovs": "dd:depth,nn:sh_normal"},
                                        {"type": "tmsnets_direct", "points": "best"}])
def test_mitsubas_other_integrators_render_with_the_sampler(integrator):
    sc = mi.load_dict(box(tmsnets(16), size=8, integrator=integrator))
    a, b = render(sc, 4), render(sc, 4)
    assert np.isfinite(a).all() and a.mean() > 0 and np.array_equal(a, b)
