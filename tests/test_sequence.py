"""Progressive (0,2)-sequences: the analysis against brute force, the baselines, the shipped sets,
exports, the engine and the command line."""
import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.stats import qmc

import tmsnets as tn
from test_cli import ok, run
from tmsnets import sequence as sq
from tmsnets.sequence import exports as sx
from tmsnets.sequence import sets as ss

SEQ_M = 16
BASELINE_SEEDS = (11, 12, 13, 14, 15)


# --- slow, obviously correct references (Python integers, the literal definitions) -------------------

def torus_d2(p, q, bits):
    n = 2**bits
    dx, dy = abs(int(p[0]) - int(q[0])), abs(int(p[1]) - int(q[1]))
    return min(dx, n - dx) ** 2 + min(dy, n - dy) ** 2


def brute_min_d2(pts, bits):
    """(d2, pairs at d2, first pair) over all pairs."""
    best, count, pair = None, 0, None
    for i in range(len(pts)):
        for j in range(i + 1, len(pts)):
            d = torus_d2(pts[i], pts[j], bits)
            if best is None or d < best:
                best, count, pair = d, 1, (i, j)
            elif d == best:
                count += 1
    return best, count, pair


def cells(pts, bits, a, b):
    return [(int(x) >> (bits - a), int(y) >> (bits - b)) for x, y in pts]


def brute_t(pts, bits):
    """Smallest t: every elementary interval of volume 2^(t-k) holds 2^t of the 2^k points."""
    k = int(math.log2(len(pts)))
    for t in range(k + 1):
        kk = k - t
        if all(len(set(cells(pts, bits, a, kk - a))) == 2**kk
               and max(np.unique(np.array(cells(pts, bits, a, kk - a)), axis=0, return_counts=True)[1]) == 2**t
               for a in range(kk + 1)):
            return t


def brute_is_net(block, bits):
    k = int(math.log2(len(block)))
    return all(len(set(cells(block, bits, a, k - a))) == len(block) for a in range(k + 1))


def brute_bad_blocks(pts, bits):
    m = int(math.log2(len(pts)))
    out = []
    for k in range(m + 1):
        bad = [b for b in range(len(pts) >> k) if not brute_is_net(pts[b << k:(b + 1) << k], bits)]
        out.append(bad[0] if bad else None)
    return out


def brute_worst(pts, bits):
    """min over n = 2..N of n · d2(first n points), first n attaining it."""
    d, best = None, None
    for i in range(1, len(pts)):
        for j in range(i):
            e = torus_d2(pts[i], pts[j], bits)
            d = e if d is None else min(d, e)
        if best is None or d * (i + 1) < best[1]:
            best = (i + 1, d * (i + 1))
    return best


# --- the analysis ---------------------------------------------------------------------------------

@st.composite
def small_sequences(draw):
    """A baseline (a (0,2)-sequence), possibly perturbed, or random points; on 1..32-bit grids."""
    m = draw(st.integers(1, 6))
    bits = draw(st.integers(m, 32))
    kind = draw(st.sampled_from(["baseline", "flip", "random", "clustered", "duplicate"]))
    seed = draw(st.integers(0, 2**32))
    rng = np.random.default_rng(seed)
    if kind == "random" or kind == "clustered":
        pts = rng.integers(0, 2**bits, size=(2**m, 2), dtype=np.uint64)
        if kind == "clustered":
            pts >>= np.uint64(bits // 2)
        return pts.astype(np.uint32), bits
    name = draw(st.sampled_from(sq.BASELINES))
    pts = sq.baseline(name, m, seed) >> np.uint32(32 - bits)
    if kind == "flip":
        i, j, b = rng.integers(len(pts)), rng.integers(2), rng.integers(bits)
        pts[i, j] ^= np.uint32(1 << int(b))
    elif kind == "duplicate" and m >= 1:
        pts[-1] = pts[rng.integers(len(pts) - 1)]
    return np.ascontiguousarray(pts), bits


@settings(max_examples=120, deadline=None)
@given(small_sequences())
def test_analysis_matches_brute_force(case):
    pts, bits = case
    a = sq.analyze_sequence(pts, bits)
    lst = [tuple(map(int, p)) for p in pts]
    assert a.m == int(math.log2(len(pts))) and a.bits == bits
    for p in a.prefixes:
        pre = lst[: 2**p.k]
        assert p.n == 2**p.k and p.t == brute_t(pre, bits)
        if p.k == 0:
            assert p.d2 is None and p.r is None
            continue
        assert (p.d2, p.pairs, p.pair) == brute_min_d2(pre, bits)
        assert p.r == pytest.approx(p.d2 * p.n * math.sqrt(3) / 2 / 4**bits)
    assert list(a.bad_blocks) == brute_bad_blocks(lst, bits)
    assert a.is_sequence == all(b is None for b in brute_bad_blocks(lst, bits))
    assert (a.worst.n, a.worst.d2n) == brute_worst(lst, bits)
    i, j = a.worst.pair
    assert j == a.worst.n - 1 and torus_d2(lst[i], lst[j], bits) == a.worst.d2 == a.worst.d2n // a.worst.n


def test_first_bad_block_is_located():
    pts = sq.baseline("sobol", 6, 0)
    pts[37, 1] ^= np.uint32(1 << 31)  # breaks the level-1 block 18 (points 36, 37) and every block above it
    a = tn.analyze_sequence(pts)
    assert not a.is_sequence and a.first_bad_block == (1, 18)
    assert [a.bad_blocks[k] for k in range(7)] == [None, 18, 9, 4, 2, 1, 0]
    assert a.prefixes[6].t > 0 and all(p.t == 0 for p in a.prefixes[:6])


def test_catalog_net_prefixes_are_not_nets():
    from tmsnets.paper.sequences import catalog_as_sequence

    a = sq.analyze_sequence(catalog_as_sequence(10))
    assert a.prefixes[10].t == 0 and a.prefixes[10].d2 == tn.min_distance2(tn.catalog.entry_points(tn.catalog.best(10)), 10) << 44
    assert all(p.t > 0 for p in a.prefixes[2:10]) and not a.is_sequence


def test_floats_and_integers_are_the_same_sequence():
    pts = sq.baseline("pmj02", 8, 3)
    a, b = sq.analyze_sequence(pts), sq.analyze_sequence(pts / 2.0**32)
    assert a == b


@pytest.mark.parametrize("bad,msg", [
    (np.zeros((3, 2), np.uint32), r"2\^M points"),
    (np.zeros((4, 3), np.uint32), "shape"),
    (np.zeros(8, np.uint32), "shape"),
    (np.zeros((1, 2), np.uint32), r"2\^M points"),
    (np.full((4, 2), 2**32, np.int64), r"2\^32"),
    (np.full((4, 2), -1, np.int64), r"2\^32"),
    (np.full((4, 2), 0.3), "multiples"),
    (np.full((4, 2), 1.0), r"\[0, 1\)"),
    ([[0, 1], [2]], "ragged"),
    (np.zeros((2**21, 2), np.uint32), "at most"),
])
def test_bad_sequences_are_refused(bad, msg):
    with pytest.raises(ValueError, match=msg):
        sq.analyze_sequence(bad)


def test_analysis_of_2_to_the_20():
    pts = sq.baseline("sobol-owen", 20, 5)
    a = sq.analyze_sequence(pts)
    assert a.is_sequence and [p.t for p in a.prefixes] == [0] * 21
    for k in (12, 16, 20):
        assert a.prefixes[k].d2 == tn.min_distance2(pts[: 2**k], 32)
    assert a.worst.d2n <= min(p.d2 * p.n for p in a.prefixes[1:])


# --- the baselines --------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["pmj02", "pmj02bn", "sobol", "sobol-owen"])
def test_baselines_are_02_sequences_by_counting(name):
    pts = [tuple(map(int, p)) for p in sq.baseline(name, 7, 4)]
    assert all(b is None for b in brute_bad_blocks(pts, 32))
    assert sq.analyze_sequence(sq.baseline(name, 14, 4)).is_sequence


def test_baselines_are_seeded_and_sobol_is_sobol():
    assert np.array_equal(sq.baseline("pmj02bn", 10, 1), sq.baseline("pmj02bn", 10, 1))
    assert not np.array_equal(sq.baseline("pmj02bn", 10, 1), sq.baseline("pmj02bn", 10, 2))
    s = sq.baseline("sobol", 8)
    sob = tn.sobol(8).points().astype(np.uint64)  # the (0,8,2)-net of the first 2^8 Sobol' points, 8 bits
    assert np.array_equal(s >> np.uint32(24), sob)
    x = np.array([int(f"{i:032b}"[::-1], 2) for i in range(256)], dtype=np.uint32)
    assert np.array_equal(s[:, 0], x)  # x is the bit-reversed index
    with pytest.raises(ValueError, match="unknown baseline"):
        sq.baseline("halton", 4)
    with pytest.raises(ValueError, match="1..20"):
        sq.baseline("pmj02", 21)


def test_pmj02bn_spreads_points_more_than_pmj02():
    # Best candidate: the mean r_k over k = 1..12 and a few seeds is larger than pmj02's.
    def mean_r(name):
        return np.mean([np.mean(sq.analyze_sequence(sq.baseline(name, 12, s)).r[1:]) for s in range(4)])
    assert mean_r("pmj02bn") > mean_r("pmj02")


# --- shipped sets: loader, exports, engine (on temporary sets made from a baseline) ----------------

@pytest.fixture(scope="module")
def set_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("sets")
    for k, seed in enumerate(BASELINE_SEEDS):
        np.save(d / f"m16-set{k}.npy", sq.baseline("sobol-owen", SEQ_M, seed))
    for k in range(2):  # a full family of two sets, told apart from the balanced ones by its file names
        np.save(d / f"full-m16-set{k}.npy", sq.baseline("sobol-owen", SEQ_M, 1000 + k))
        np.save(d / f"early-m16-set{k}.npy", sq.baseline("sobol-owen", SEQ_M, 2000 + k))  # and an early one
    np.save(d / "short-m6.npy", sq.baseline("sobol-owen", 6, 3000))  # and one short sequence
    return d


@pytest.fixture
def sets_env(set_dir, monkeypatch):
    monkeypatch.setenv(ss.ENV, str(set_dir))
    return set_dir


def test_best_is_a_prefix_of_the_set(sets_env):
    full = np.load(sets_env / "m16-set2.npy")
    for m in (1, 5, 16):
        assert np.array_equal(sq.best(m, 2), full[: 2**m])
    with pytest.raises(ValueError, match="no shipped sequence set 7"):
        sq.best(4, 7)
    with pytest.raises(ValueError, match="at least 2\\^17"):
        sq.best(17)
    with pytest.raises(ValueError, match="1..20"):
        sq.best(0)


def test_bad_set_files_are_refused(tmp_path):
    np.save(tmp_path / "m16-set0.npy", np.zeros((5, 2), np.uint32))
    with pytest.raises(ValueError, match="2\\^M points"):
        sq.best(2, data_dir=tmp_path)
    np.save(tmp_path / "m16-set0.npy", np.zeros((4, 2), np.int64))
    with pytest.raises(ValueError, match="uint32"):
        sq.best(2, data_dir=tmp_path)


def test_exports_round_trip(sets_env):
    stack = np.stack([np.load(sets_env / f"m16-set{k}.npy") for k in range(5)])
    header = sq.export("c-header")
    assert "static const uint32_t TMSNets02Samples[5][65536][2] = {" in header
    assert np.array_equal(sx.parse_c_header(header), stack)
    assert np.array_equal(np.load(io.BytesIO(sq.export("npy"))), stack)
    data = json.loads(sq.export("json"))
    assert data["m"] == 16 and data["bits"] == 32 and np.array_equal(np.array(data["sets"], dtype=np.uint32), stack)
    with pytest.raises(ValueError, match="C identifier"):
        sq.export("c-header", name="bad name")
    with pytest.raises(ValueError, match="unknown export format"):
        sq.export("xml")


def test_c_header_compiles_and_reads_back(sets_env, tmp_path):
    import shutil

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    sq.export("c-header", tmp_path / "t.h")
    (tmp_path / "t.c").write_text('#include <stdio.h>\n#include "t.h"\nint main(void){\n'
                                  'printf("%u %u %u\\n", TMSNets02Samples[3][12345][0], TMSNets02Samples[3][12345][1],'
                                  ' TMSNETS02SAMPLES_SETS); return 0; }\n')
    subprocess.run([cc, "-O0", "-o", str(tmp_path / "t"), str(tmp_path / "t.c")], check=True)
    out = subprocess.run([str(tmp_path / "t")], capture_output=True, text=True, check=True).stdout.split()
    p = np.load(sets_env / "m16-set3.npy")[12345]
    assert out == [str(p[0]), str(p[1]), "5"]


def test_engine_continues_the_sequence_and_keeps_distances(sets_env):
    base = sq.best(16, 1)
    e = sq.TMSSequenceEngine(set=1, scramble=None)
    assert isinstance(e, qmc.QMCEngine)
    a, b = e.random(100), e.random(28)
    assert np.array_equal(np.vstack([a, b]), base[:128] / 2.0**32)
    s = sq.TMSSequenceEngine(set=1, scramble="shift", seed=7)
    pts = s.integer_points
    for k in (4, 9, 16):
        assert tn.min_distance2(pts[: 2**k], 32) == tn.min_distance2(base[: 2**k], 32)
    assert np.array_equal(s.random(64) * 2.0**32, pts[:64].astype(np.float64))
    o = sq.TMSSequenceEngine(set=1, scramble="owen", seed=7)
    assert sq.analyze_sequence(o.integer_points).is_sequence and not np.array_equal(o.integer_points, base)
    # reproducible for a seed, different for another; reset gives the same points again
    assert np.array_equal(sq.TMSSequenceEngine(set=1, scramble="owen", seed=7).random(32), o.random(32))
    assert not np.array_equal(sq.TMSSequenceEngine(set=1, scramble="owen", seed=8).integer_points, o.integer_points)
    first = o.reset().random(32)
    assert np.array_equal(first, sq.TMSSequenceEngine(set=1, scramble="owen", seed=7).random(32))


def test_engine_random_base2_gives_aligned_nets(sets_env):
    # Owen scrambling keeps nets; a toroidal shift gives a net translated by the shift u.
    for scramble in (None, "owen", "shift"):
        e = sq.TMSSequenceEngine(set=0, scramble=scramble, seed=3)
        u = e.shift.astype(np.uint64) if scramble == "shift" else np.zeros(2, np.uint64)
        for k in (3, 3, 4, 5, 6):  # 8, 16, 32, 64, 128: every block aligned
            blk = (e.random_base2(k) * 2.0**32).astype(np.uint64)
            assert tn.t_value(((blk - u) % 2**32) >> np.uint64(32 - k), k) == 0
        if scramble == "shift":
            assert tn.t_value(blk >> np.uint64(26), 6) > 0  # the shifted block itself is not a net
    e.random(1)
    with pytest.raises(ValueError, match="aligned block"):
        e.random_base2(2)
    e.fast_forward(2**16 - e.num_generated)
    with pytest.raises(ValueError, match="points"):
        e.random(1)
    with pytest.raises(ValueError, match="scramble"):
        sq.TMSSequenceEngine(scramble="xor")
    with pytest.raises(ValueError, match="two-dimensional"):
        sq.TMSSequenceEngine(d=3)


# --- the command line -----------------------------------------------------------------------------

def fails(*args):
    """Exit code 2 and one line `tmsnets: error: ...`."""
    r = run(*args)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and lines[0].startswith("tmsnets: error:"), r.stderr
    return lines[0]


def test_cli_analyze_sequence(tmp_path):
    pts = sq.baseline("pmj02bn", 9, 2)
    for name, write in [("s.npy", lambda p: np.save(p, pts)),
                        ("s.txt", lambda p: p.write_text("\n".join(f"{x} {y}" for x, y in pts.tolist()))),
                        ("f.csv", lambda p: p.write_text("\n".join(f"{x / 2**32!r},{y / 2**32!r}" for x, y in pts.tolist()))),
                        ("s.json", lambda p: p.write_text(json.dumps({"points": pts.tolist()})))]:
        write(tmp_path / name)
        r = json.loads(ok("analyze", "--sequence", tmp_path / name, "--json"))
        a = sq.analyze_sequence(pts)
        assert r["is_sequence"] and r["m"] == 9 and r["kind"] == "sequence"
        assert [p["d2"] for p in r["prefixes"]] == [p.d2 for p in a.prefixes]
        assert r["worst_prefix"]["d2n"] == a.worst.d2n
    assert "(0,2)-sequence: yes" in ok("analyze", "--sequence", tmp_path / "s.npy")
    assert "d2_torus" in ok("analyze", "--construction", "new", "--m", "4", "--json")  # the old command is intact


def test_cli_bad_input(tmp_path, sets_env):
    (tmp_path / "ragged.txt").write_text("0 0\n1 2 3\n")
    (tmp_path / "three.txt").write_text("0 0\n1 2\n3 3\n")
    (tmp_path / "big.txt").write_text("0 0\n4294967296 1\n")
    (tmp_path / "frac.txt").write_text("0.1 0.2\n0.5 0.5\n")
    np.save(tmp_path / "wide.npy", np.zeros((4, 3), np.uint32))
    for f in ("ragged.txt", "three.txt", "big.txt", "frac.txt", "wide.npy", "missing.txt"):
        fails("analyze", "--sequence", tmp_path / f)
    fails("analyze", "--sequence", tmp_path / "three.txt", "--construction", "new")
    for m in (0, 21, 17):
        fails("sequence", "best", "--m", m)
    fails("sequence", "best", "--m", 4, "--set", 9)


def test_cli_best_and_export(tmp_path, sets_env):
    full = np.load(sets_env / "m16-set3.npy")
    j = json.loads(ok("sequence", "best", "--m", 5, "--set", 3, "--format", "json"))
    assert j == {"m": 5, "bits": 32, "set": 3, "points": full[:32].tolist()}
    txt = ok("sequence", "best", "--m", 4, "--set", 3, "--integer")
    assert np.array_equal(np.loadtxt(io.StringIO(txt), dtype=np.uint64), full[:16])
    flt = np.loadtxt(io.StringIO(ok("sequence", "best", "--m", 4, "--set", 3, "--format", "csv")), delimiter=",")
    assert np.array_equal(flt * 2.0**32, full[:16].astype(np.float64))
    ok("sequence", "best", "--m", 6, "--format", "npy", "--integer", "-o", tmp_path / "b.npy")
    assert np.array_equal(np.load(tmp_path / "b.npy"), np.load(sets_env / "m16-set0.npy")[:64])
    ok("sequence", "export", "--format", "c-header", "-o", tmp_path / "t.h")
    assert np.array_equal(sx.parse_c_header((tmp_path / "t.h").read_text())[3], full)
    ok("sequence", "export", "--format", "npy", "-o", tmp_path / "all.npy")
    assert np.load(tmp_path / "all.npy").shape == (5, 65536, 2)
    assert "Usage" in ok("sequence", "--help") and "Usage" in ok("sequence", "export", "--help")


def test_the_full_family_is_its_own_sets(tmp_path, sets_env):
    full1 = np.load(sets_env / "full-m16-set1.npy")
    assert [k for m, k, _ in ss.available_sets()] == [0, 1, 2, 3, 4]  # the balanced family only
    assert [k for m, k, _ in ss.available_sets(family="full")] == [0, 1]
    assert np.array_equal(sq.best(7, 1, family="full"), full1[:128])
    with pytest.raises(ValueError, match="no shipped full-family sequence set 2"):
        sq.best(4, 2, family="full")
    with pytest.raises(ValueError, match="unknown sequence family"):
        sq.best(4, family="widest")
    j = json.loads(ok("sequence", "best", "--m", 5, "--set", 1, "--full", "--format", "json"))
    assert j == {"m": 5, "bits": 32, "set": 1, "points": full1[:32].tolist(), "family": "full"}
    assert "no shipped full-family sequence set 3" in fails("sequence", "best", "--m", 5, "--set", 3, "--full")
    assert "--short and --full" in fails("sequence", "best", "--m", 5, "--short", "--full")
    ok("sequence", "export", "--format", "npy", "--full", "-o", tmp_path / "full.npy")
    assert np.array_equal(np.load(tmp_path / "full.npy"), np.stack([np.load(sets_env / f"full-m16-set{k}.npy") for k in range(2)]))
    assert json.loads(sq.export("json", family="full"))["family"] == "full"
    header = sq.export("c-header", family="full")
    assert "r >= 0.8" in header.split("*/")[0] and "TMSNets02FullSamples[2][65536][2]" in header
    with pytest.raises(ValueError, match="unknown sequence family"):
        sx.c_header(np.zeros((1, 4, 2), np.uint32), family="widest")
    e = sq.TMSSequenceEngine(set=1, scramble=None, family="full")
    assert np.array_equal(e.random(64), full1[:64] / 2.0**32)


def test_the_early_family_is_its_own_sets(tmp_path, sets_env):
    early0 = np.load(sets_env / "early-m16-set0.npy")
    assert [k for m, k, _ in ss.available_sets(family="early")] == [0, 1]
    assert np.array_equal(sq.best(9, 0, family="early"), early0[:512])
    j = json.loads(ok("sequence", "best", "--m", 4, "--early", "--format", "json"))
    assert j == {"m": 4, "bits": 32, "set": 0, "points": early0[:16].tolist(), "family": "early"}
    assert "--full and --early" in fails("sequence", "best", "--m", 5, "--full", "--early")
    assert "--short and --early" in fails("sequence", "best", "--m", 5, "--short", "--early")
    assert "--full and --early" in fails("sequence", "export", "--full", "--early")
    header = ok("sequence", "export", "--early")
    assert "TMSNets02EarlySamples[2][65536][2]" in header
    assert np.array_equal(sx.parse_c_header(header), np.stack([early0, np.load(sets_env / "early-m16-set1.npy")]))
    e = sq.TMSSequenceEngine(set=0, scramble=None, family="early")
    assert np.array_equal(e.random(32), early0[:32] / 2.0**32)


def test_the_engine_draws_a_short_sequence_and_no_further(sets_env):
    short6 = np.load(sets_env / "short-m6.npy")
    e = sq.TMSSequenceEngine(m=6, scramble=None, family="short")
    assert np.array_equal(e.random(40), short6[:40] / 2.0**32)
    with pytest.raises(ValueError, match="2\\^6 = 64 points: 40 drawn"):
        e.random(25)
    s = sq.TMSSequenceEngine(m=6, scramble="shift", family="short", seed=5)
    assert np.array_equal(s.integer_points, (short6.astype(np.uint64) + s.shift) % 2**32)  # every point moved by one shift
    with pytest.raises(ValueError, match="set must be 0"):
        sq.TMSSequenceEngine(m=6, set=1, family="short")
    with pytest.raises(ValueError, match="no short sequence of 2\\^16 points is shipped \\(shipped: m = 6\\)"):
        sq.TMSSequenceEngine(family="short")


def test_cli_without_sets(tmp_path, monkeypatch):
    monkeypatch.setenv(ss.ENV, str(tmp_path))
    assert "no shipped sequence" in fails("sequence", "best", "--m", 4)
    assert "no shipped sequence" in fails("sequence", "export", "--format", "npy")
    assert "no shipped full-family sequence" in fails("sequence", "best", "--m", 4, "--full")
    assert "no shipped full-family sequence" in fails("sequence", "export", "--format", "npy", "--full")


# --- the comparison -------------------------------------------------------------------------------

def test_integration_errors_are_the_shifted_quadrature_rmse():
    # the harness against a direct loop: every shift, every instance, the exact integral
    from tmsnets.paper.experiment import _rng, make_integrands
    from tmsnets.paper.sequences import errors_markdown, integration_errors

    seqs = {"pmj02bn": sq.baseline("pmj02bn", 6, 1), "sobol": sq.baseline("sobol", 6)}
    errs = integration_errors(seqs, ks=(3, 6), replicates=5, seed=11, instances=4)
    shifts = _rng(11, 7).random((5, 2))
    for f in make_integrands(4, 11):
        for i, k in enumerate((3, 6)):
            pts = seqs["sobol"][: 2**k] / 2.0**32
            sq_err = [(f((pts[:, 0] + u[0]) % 1.0, (pts[:, 1] + u[1]) % 1.0).mean(axis=0) - f.exact) ** 2 for u in shifts]
            assert errs["sobol"][f.name][i] == pytest.approx(math.sqrt(np.mean(sq_err)), rel=1e-12)
    md = errors_markdown(errs, ks=(3, 6))
    ratio = [math.exp(np.mean([math.log(errs["sobol"][f][i] / errs["pmj02bn"][f][i]) for f in errs["sobol"]]))
             for i in range(2)]
    assert f"| sobol | {ratio[0]:.2f} | {ratio[1]:.2f} |" in md


def test_comparison_writes_table_and_figures(tmp_path, sets_env):
    from tmsnets.paper.sequences import compare

    res = compare(tmp_path, max_k=10, spectrum_ks=(6, 8))
    names = [r["name"] for r in res["rows"]]
    assert names[:9] == [f"tmsnets set {k}" for k in range(5)] + [f"tmsnets {f} set {k}" for f in ("early", "full") for k in (0, 1)]
    assert {"pmj02", "pmj02bn", "sobol", "sobol-owen", "catalog net m=10"} <= set(names)
    for r in res["rows"]:
        assert len(r["r"]) == 10 and r["is_sequence"] == (not r["name"].startswith("catalog"))
    md = (tmp_path / "sequence_rk.md").read_text()
    sob = next(r for r in res["rows"] if r["name"] == "sobol")
    assert f"| sobol | {sob['r'][0]:.3f} |" in md and all(p.exists() and p.stat().st_size > 0 for p in res["paths"])
    # the discrepancies next to them are scipy's, of the same prefixes
    from scipy.stats import qmc as _qmc
    pts = sq.baseline("sobol", 10)[:2**8] / 2.0**32
    d = res["discrepancy"]["sobol"]
    assert len(d["WD"]) == 2 and d["WD"][1] == pytest.approx(_qmc.discrepancy(pts, method="WD"), rel=1e-9)
    assert d["L2-star"][1] == pytest.approx(_qmc.discrepancy(pts, method="L2-star"), rel=1e-9)
    assert "| sequence | WD k=4 | WD k=8 | L2-star k=4 | L2-star k=8 |" in md
    # the short sequences' table: smallest r_k over k = 1..6 by brute force over pairs, for the short
    # sequence and for the best balanced set's first 64 points
    def smallest_r(pts):
        lst = [tuple(map(int, q)) for q in pts[:64]]
        return min(brute_min_d2(lst[: 2**k], 32)[0] * 2**k / 2.0**64 * math.sqrt(3) / 2 for k in range(1, 7))
    short6 = smallest_r(np.load(sets_env / "short-m6.npy"))
    best6 = max(smallest_r(np.load(sets_env / f"m16-set{k}.npy")) for k in range(5))
    assert f"| 64 | {short6:.3f} | {best6:.3f} |" in md


# --- the shipped sets (fails until the five m16 sets are in python/tmsnets/sequence/data) ----------

def test_shipped_sets_are_02_sequences_with_the_distances_they_claim():
    shipped = [(m, k, p) for m, k, p in ss.available_sets(ss.DATA_DIR)]
    m16 = [k for m, k, _ in shipped if m == 16]
    assert sorted(m16)[:5] == [0, 1, 2, 3, 4], f"expected m16-set0..4.npy in {ss.DATA_DIR}, found {shipped}"
    for m, k, path in shipped:
        pts = ss.load_set(path)
        assert pts.shape == (2**m, 2)
        a = sq.analyze_sequence(pts)
        assert a.is_sequence, f"{path.name}: first block that is not a net: {a.first_bad_block}"
        lst = [tuple(map(int, p)) for p in pts[:256]]
        assert all(b is None for b in brute_bad_blocks(lst, 32))  # counted literally for 2^8 points
        for p in a.prefixes[1:]:
            if p.k <= 8:
                assert (p.d2, p.pairs, p.pair) == brute_min_d2(lst[: p.n], 32)
            assert p.d2 == tn.min_distance2(pts[: p.n], 32)
