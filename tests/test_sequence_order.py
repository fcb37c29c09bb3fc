"""order_net against a brute force that tries every subset as the first half (no graph colouring)."""
import itertools
import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import tmsnets as tn
from tmsnets import results
from tmsnets.sequence.order import NotOrderable, order_net

B = 32


def _is_net(pts, k):
    """Every elementary interval of volume 2^-k holds exactly one point (counted directly)."""
    if len(pts) != 1 << k:
        return False
    for d1 in range(k + 1):
        d2 = k - d1
        cells = {(int(x) >> (B - d1) if d1 else 0, int(y) >> (B - d2) if d2 else 0) for x, y in pts}
        if len(cells) != len(pts):
            return False
    return True


def _d2(pts):
    best = None
    for (ax, ay), (bx, by) in itertools.combinations([(int(x), int(y)) for x, y in pts], 2):
        dx, dy = abs(ax - bx), abs(ay - by)
        dx, dy = min(dx, 2**B - dx), min(dy, 2**B - dy)
        d = dx * dx + dy * dy
        best = d if best is None or d < best else best
    return best


def _splits(pts, k):
    """Every (A, rest) with A and rest (0,k-1,2)-nets, A of the first 2^(k-1) points."""
    idx = range(len(pts))
    for a in itertools.combinations(idx, len(pts) // 2):
        sa = set(a)
        first = [pts[i] for i in a]
        rest = [pts[i] for i in idx if i not in sa]
        if _is_net(first, k - 1) and _is_net(rest, k - 1):
            yield first, rest


def _orderable(pts, k):
    return k == 0 or any(_orderable(a, k - 1) and _orderable(b, k - 1) for a, b in _splits(pts, k))


def _best_chain(pts, k):
    """The lexicographically best sorted prefix chain over every valid order, or None."""
    if k == 0:
        return ()
    here = _d2(pts) << k
    best = None
    for a, rest in _splits(pts, k):
        chain = _best_chain(a, k - 1)
        if chain is None or not _orderable(rest, k - 1):
            continue
        c = tuple(sorted(chain + (here,)))
        best = c if best is None or c > best else best
    return best


def _grid(y, m):
    return np.stack([np.arange(1 << m), np.asarray(y)], axis=1).astype(np.uint64) << np.uint64(B - m)


def _owen(pts, rng):
    """A random nested digit flip of both coordinates (keeps every net a net)."""
    out = pts.astype(np.uint64).copy()
    for c in range(2):
        v = out[:, c].copy()
        flipped = v.copy()
        for d in range(B):
            node = v >> np.uint64(B - d) if d else np.zeros_like(v)
            bits = {int(n): int(rng.integers(2)) for n in np.unique(node)}
            flip = np.array([bits[int(n)] for n in node], dtype=np.uint64)
            flipped ^= flip << np.uint64(B - 1 - d)
        out[:, c] = flipped
    return out


def _m4_nets():
    return [net if isinstance(net, list) else net["y"] for net in json.loads(results.path("permutation-m4.json").read_text())["nets"]]


def _check(pts, k):
    expected = _best_chain([tuple(p) for p in pts], k)
    if expected is None:
        with pytest.raises(NotOrderable):
            order_net(pts)
        return
    o = order_net(pts)
    assert tn.analyze_sequence(o.points).is_sequence
    assert sorted(map(tuple, o.points.tolist())) == sorted(map(tuple, np.asarray(pts).tolist()))
    assert np.array_equal(o.points, np.asarray(pts, dtype=np.uint32)[o.order])
    assert o.optimal
    assert tuple(sorted(o.s)) == expected


@pytest.mark.parametrize("which", [0, 5, 11, 23, 40, 59])
def test_order_of_the_m4_optima_matches_brute_force(which):
    nets = _m4_nets()
    _check(_grid(nets[which % len(nets)], 4), 4)


def test_some_m4_optima_are_not_orderable_and_some_are():
    outcomes = set()
    for y in _m4_nets()[:30]:
        try:
            order_net(_grid(y, 4))
            outcomes.add(True)
        except NotOrderable:
            outcomes.add(False)
    assert outcomes == {True, False}


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 59), st.integers(0, 2**32 - 1))
def test_order_of_scrambled_nets_matches_brute_force(which, seed):
    nets = _m4_nets()
    _check(_owen(_grid(nets[which % len(nets)], 4), np.random.default_rng(seed)), 4)


@settings(max_examples=5, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_a_shuffled_sequence_is_ordered_again(seed):
    seq = tn.sequence.baseline("sobol-owen", 8, seed=seed % 1000)
    shuffled = seq[np.random.default_rng(seed).permutation(len(seq))]
    o = order_net(shuffled)
    assert tn.analyze_sequence(o.points).is_sequence
    # the original order is one of the orders order_net chose among, so it cannot be better
    a = tn.analyze_sequence(seq)
    original = sorted(p.d2 << p.k for p in a.prefixes[1:])
    assert tuple(sorted(o.s)) >= tuple(original)


def test_not_a_net_is_refused():
    y = list(range(16))  # the diagonal: not a (0,4,2)-net
    with pytest.raises(NotOrderable, match="not a"):
        order_net(_grid(y, 4))


def test_cli_orders_a_catalog_net_and_refuses_one_that_has_no_order(tmp_path, capsys):
    from tmsnets.cli import main

    out = tmp_path / "o.json"
    assert main(["sequence", "order", "--m", "5", "--json", "-o", str(out)]) in (0, None)
    r = json.loads(capsys.readouterr().out)["r"]
    a = tn.analyze_sequence(json.loads(out.read_text())["points"])
    assert a.is_sequence and [round(x, 6) for x in a.r[1:]] == r
    assert main(["sequence", "order", "--m", "8"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tmsnets: error:") and "cannot be split" in err and len(err.splitlines()) == 1
