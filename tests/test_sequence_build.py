"""tmsnets sequence build: the annealed sets are (0,2)-sequences (counted by a slow reference here), their
prefix d2 are exact, the runs are reproducible (seed, threads, resume after Ctrl-C), bad input is refused,
and the shipped sets are re-verified."""
import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from tmsnets import _core
from tmsnets.sequence import build, r_values

DATA = Path(__file__).resolve().parents[1] / "python" / "tmsnets" / "sequence" / "data"


def is_sequence_slow(p: np.ndarray) -> bool:
    """Every aligned block of 2^k points (every k, every block) holds one point per elementary interval of
    volume 2^-k, every shape (a, k-a): counted, one (block, interval) key per point."""
    p = np.asarray(p, dtype=np.uint64)
    n = len(p)
    m = n.bit_length() - 1
    assert n == 1 << m
    idx = np.arange(n, dtype=np.uint64)
    for k in range(m + 1):
        block = idx >> np.uint64(k)
        for a in range(k + 1):
            cx = p[:, 0] >> np.uint64(32 - a) if a else np.zeros(n, np.uint64)
            cy = p[:, 1] >> np.uint64(32 - (k - a)) if k - a else np.zeros(n, np.uint64)
            key = (block << np.uint64(k)) | (cx << np.uint64(k - a)) | cy
            if np.bincount(key.astype(np.int64), minlength=n).max() != 1:
                return False
    return True


def prefix_d2_brute(p: np.ndarray, k: int) -> int:
    """Toroidal minimum squared distance of the first 2^k points on the 2^32 grid, over all pairs."""
    q = np.asarray(p[: 1 << k], dtype=np.int64)
    best = None
    for i in range(len(q) - 1):
        d = np.abs(q[i + 1:] - q[i]).astype(np.uint64)
        d = np.minimum(d, np.uint64(1 << 32) - d)
        d2 = int((d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]).min())
        best = d2 if best is None else min(best, d2)
    return best


def test_reference_catches_broken_sequences():
    ok = build(5, moves=2000, seed=1, progress=False)[0]["points"]
    assert is_sequence_slow(ok)
    bad = ok.copy()
    bad[3, 1] ^= np.uint32(1 << 31)  # its pair block (points 2, 3) now shares a y half
    assert not is_sequence_slow(bad)
    with pytest.raises(ValueError, match="not a \\(0,2\\)-sequence"):
        _core.check_sequence(bad)


@settings(max_examples=8, deadline=None)
@given(m=st.integers(2, 7), seed=st.integers(0, 2**32), moves=st.integers(0, 30_000))
def test_small_builds_are_sequences_with_exact_prefix_d2(m, seed, moves):
    for r in build(m, sets=2, moves=moves, seed=seed, progress=False, grow=seed % 3):
        p = r["points"]
        assert p.dtype == np.uint32 and p.shape == (1 << m, 2)
        assert is_sequence_slow(p)
        assert r["s"] == [prefix_d2_brute(p, k) << k for k in range(1, m + 1)]
        assert r["r"] == pytest.approx([s * math.sqrt(3) / 2 / 2**64 for s in r["s"]])


def test_annealing_improves_on_the_scrambled_start():
    r = build(6, moves=300_000, seed=2, progress=False)[0]
    start = build(6, moves=0, seed=2, progress=False)[0]
    assert min(r["r"]) > min(start["r"]) and min(r["r"]) > 0.3


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "tmsnets", "sequence", "build", *map(str, args)],
                          capture_output=True, text=True, **kw)


def test_reproducible_for_a_seed_and_any_thread_count(tmp_path):
    outs = []
    for threads in (1, 2):
        o = tmp_path / f"t{threads}-{{set}}.npy"
        res = _cli("--m", 7, "--sets", 3, "--moves", 40_000, "--seed", 5, "--threads", threads, "-o", o, "--json")
        assert res.returncode == 0, res.stderr
        outs.append([np.load(tmp_path / f"t{threads}-{k}.npy") for k in range(3)])
        assert json.loads(res.stdout)["results"][0]["moves"] == 40_000
    for a, b in zip(*outs):
        assert np.array_equal(a, b)
    assert not np.array_equal(outs[0][0], outs[0][1])  # the sets are independent
    other = build(7, sets=1, moves=40_000, seed=6, progress=False)[0]["points"]
    assert not np.array_equal(other, outs[0][0])


def test_ctrl_c_writes_the_checkpoint_and_resume_equals_an_uninterrupted_run(tmp_path):
    ck = tmp_path / "run.ck"
    args = ("--m", 8, "--sets", 2, "--seed", 9, "--grow", 2, "--checkpoint", ck)
    proc = subprocess.Popen([sys.executable, "-m", "tmsnets", "sequence", "build", *map(str, args),
                             "--moves", "50000000", "-o", str(tmp_path / "x.npy")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.monotonic()
        while not ck.exists() and time.monotonic() - t0 < 60:  # written at the start of the run
            time.sleep(0.1)
        time.sleep(2.0)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "resume with --resume" in err and ck.exists()
    words = np.frombuffer(ck.read_bytes()[8 + int.from_bytes(ck.read_bytes()[:8], "little"):], dtype=np.uint64)
    done = [s[0] for s in _core.SequenceOptimizer.restore(words.tolist()).status()]
    assert 0 < min(done) < 50_000_000
    total = max(done) + 5_000
    res = _cli(*args, "--resume", "--moves", total, "-o", tmp_path / "resumed.npy")
    assert res.returncode == 0, res.stderr
    res = _cli(*args[:-2], "--moves", total, "-o", tmp_path / "straight.npy")
    assert res.returncode == 0, res.stderr
    for k in range(2):
        assert np.array_equal(np.load(tmp_path / f"resumed-set{k}.npy"), np.load(tmp_path / f"straight-set{k}.npy"))


def test_sigterm_in_a_background_job_checkpoints_like_ctrl_c(tmp_path):
    ck = tmp_path / "bg.ck"
    # a background job of a non-interactive shell starts with SIGINT ignored; kill sends SIGTERM
    proc = subprocess.Popen([sys.executable, "-m", "tmsnets", "sequence", "build", "--m", "8", "--moves", "50000000",
                             "--checkpoint", str(ck), "-o", str(tmp_path / "x.npy")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    try:
        t0 = time.monotonic()
        while not ck.exists() and time.monotonic() - t0 < 60:
            time.sleep(0.1)
        time.sleep(1.5)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()  # never leave a runaway child on the shared cores
    assert proc.returncode == 130, err
    assert "resume with --resume" in err and "Traceback" not in err
    # the checkpoint knows its start: resuming without it, or with another, is refused by name
    start = tmp_path / "s.npy"
    np.save(start, build(8, moves=10, seed=1, progress=False)[0]["points"])
    args = ("--m", 8, "--moves", 10, "--checkpoint", ck, "-o", tmp_path / "y.npy")
    assert _cli(*args, "--start", start).returncode == 0
    for extra in ((), ("--start", start, "--start-scramble", 2)):
        res = _cli(*args, "--resume", *extra)
        assert res.returncode == 2 and "different run" in res.stderr and "start" in res.stderr, res.stderr


@pytest.mark.parametrize("args, msg", [
    (["--m", 0, "--moves", 10, "-o", "x.npy"], "--m must be in 1..20"),
    (["--m", 21, "--moves", 10, "-o", "x.npy"], "--m must be in 1..20"),
    (["--m", 5, "--moves", 10, "--seconds", 1, "-o", "x.npy"], "not both"),
    (["--m", 5, "-o", "x.npy"], "give --moves"),
    (["--m", 5, "--moves", 10, "--resume", "-o", "x.npy"], "--resume needs an existing --checkpoint"),
    (["--m", 5, "--moves", 10, "--sets", 0, "-o", "x.npy"], "--sets must be at least 1"),
    (["--m", 5, "--moves", 10, "--threads", 0, "-o", "x.npy"], "--threads must be at least 1"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, msg):
    res = _cli(*args, cwd=tmp_path)
    assert res.returncode == 2
    assert res.stderr.startswith("tmsnets: error:") and msg in res.stderr
    assert "Traceback" not in res.stderr


@pytest.mark.parametrize("floor", ["0", "1", "1.5", "-0.2", "abc"])
def test_a_floor_outside_0_1_is_refused(tmp_path, floor):
    res = _cli("--m", 5, "--moves", 10, "--floor", floor, "-o", "x.npy", cwd=tmp_path)
    assert res.returncode == 2 and res.stderr.startswith("tmsnets: error:") and "--floor" in res.stderr, res.stderr
    assert "Traceback" not in res.stderr


@given(st.integers(1, 999_999))
@settings(max_examples=200, deadline=None)
def test_floor_s_is_the_least_s_reaching_r(n):
    from fractions import Fraction

    from tmsnets.sequence.build import floor_s
    r = f"0.{n:06d}"
    want = Fraction(r)
    s = floor_s(r)
    # r = s · 2^-64 · √3/2 >= want  <=>  3 s^2 >= (2 want 2^64)^2, decided in exact rationals here
    reach = lambda v: 3 * v * v * want.denominator**2 >= (2 * want.numerator * 2**64) ** 2  # noqa: E731
    assert reach(s) and not reach(s - 1)


def test_a_floor_keeps_the_full_set_while_the_prefixes_improve():
    import tmsnets as tn
    from tmsnets.sequence.build import floor_s
    from tmsnets.sequence.order import order_net
    # The paper's (0,6,2)-net in its best progressive order: r_6 = 0.704, its prefixes down to 0.271.
    start = order_net(tn.construction("new", 6).points(), 6)
    assert start.r[-1] > 0.70 > min(start.r)
    runs = {f: build(6, moves=60_000, seed=5, progress=False, start=start.points, coarse=3, grow=8,  # the CLI defaults
                     floor=None if f is None else floor_s(f))[0] for f in (None, "0.70")}
    kept, free = runs["0.70"], runs[None]
    assert is_sequence_slow(kept["points"])
    assert prefix_d2_brute(kept["points"], 6) << 6 >= floor_s("0.70")  # the full set kept the floor, recomputed
    assert min(kept["r"]) > min(start.r)  # while the prefixes improved
    assert free["r"][-1] < 0.70 < kept["r"][-1]  # without the floor the annealer trades the full set down


def test_held_levels_keep_the_start_while_the_levels_above_improve():
    # The shipped 256-point sequence (every r_k >= 0.359) extended to 2^10 points: held, its eight levels
    # stay at least as they were (recomputed by brute force) while levels 9 and 10 rise from the
    # extension's 0.01; free, the annealer trades the first levels for the ones above.
    short = np.load(DATA / "short-m8.npy")
    runs = {h: build(10, moves=200_000, seed=6, progress=False, start=short, hold=h)[0] for h in (0, 8)}
    held, free = runs[8], runs[0]
    assert is_sequence_slow(held["points"])
    for k in range(1, 9):
        assert prefix_d2_brute(held["points"], k) >= prefix_d2_brute(short, k)
    start = _core.extend_sequence(short, 10, 6)
    assert min(held["r"][8:]) > 4 * min(r_values(_core.sequence_prefix_quality(start))[8:])  # the levels above improved
    assert min(free["r"][:8]) < min(held["r"][:8])


@pytest.mark.parametrize("args, msg", [(["--hold", 6], "--hold must be in 0..5"), (["--hold", -1], "--hold must be in 0..5"),
                                       (["--hold", 2], "needs --start")])
def test_bad_hold_is_refused(tmp_path, args, msg):
    res = _cli("--m", 5, "--moves", 10, *args, "-o", "x.npy", cwd=tmp_path)
    assert res.returncode == 2 and res.stderr.startswith("tmsnets: error:") and msg in res.stderr, res.stderr


def test_hold_above_a_shorter_start_is_refused(tmp_path):
    res = _cli("--m", 6, "--moves", 10, "--start", DATA / "short-m4.npy", "--hold", 5, "-o", "x.npy", cwd=tmp_path)
    assert res.returncode == 2 and "--hold 5 needs a start of at least 2^5 points, got 16" in res.stderr, res.stderr
    assert _cli("--m", 6, "--moves", 10, "--start", DATA / "short-m4.npy", "--hold", 4, "-o", "x.npy", cwd=tmp_path).returncode == 0


def test_kept_levels_stay_above_their_floors(tmp_path):
    # --keep K:R is a staircase of floors: from the shipped 256-point sequence extended to 2^10 points, levels
    # 1..4 stay at r_k >= 0.4 and 5..8 at >= 0.3 (recomputed by brute force), where a free run drops to 0.26.
    from tmsnets.sequence.build import floor_s
    short = DATA / "short-m8.npy"
    res = _cli("--m", 10, "--moves", 200_000, "--seed", 6, "--start", short, "--keep", "8:0.3", "--keep", "4:0.4",
               "-o", tmp_path / "kept.npy", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["results"][0]["keep_met"] is True and "warning" not in res.stderr
    kept = np.load(tmp_path / "kept.npy")
    assert is_sequence_slow(kept)
    for k in range(1, 9):
        assert prefix_d2_brute(kept, k) << k >= floor_s("0.4" if k <= 4 else "0.3"), k
    free = build(10, moves=200_000, seed=6, progress=False, start=np.load(short))[0]
    assert min(free["r"][:8]) < 0.3


def test_the_staircase_script_keeps_its_floors_and_the_held_prefix(tmp_path):
    # scripts/sequence-staircase.sh (the early and balanced families' recipe) at a few moves per stage:
    # 2^16 points, a (0,2)-sequence (counted), short-m8's eight levels kept (brute force), and every level
    # below each stage at least the floor the stage printed.
    import os
    from tmsnets.sequence.build import floor_s
    script = Path(__file__).resolve().parents[1] / "scripts" / "sequence-staircase.sh"
    env = dict(os.environ, TMSNETS=f"{sys.executable} -m tmsnets", PYTHON=sys.executable, MOVES="20000 20000 20000")
    res = subprocess.run(["bash", script, "t", "5", DATA / "short-m8.npy"], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    p, short8 = np.load(tmp_path / "t-16.npy"), np.load(DATA / "short-m8.npy")
    assert p.shape == (1 << 16, 2) and is_sequence_slow(p)
    for k in range(1, 9):
        assert prefix_d2_brute(p, k) >= prefix_d2_brute(short8, k), k
    s = [int(v) for v in _core.sequence_prefix_quality(p)]
    last = [line for line in res.stdout.splitlines() if " M=16 " in line][-1]  # the stage that was kept
    top, floor = last.split(" keep ")[1].split()[0].split(":")
    assert int(top) == 14 and all(s[k] >= floor_s(floor) for k in range(14))


@pytest.mark.parametrize("spec", ["8", "x:0.3", "8:", "8:1.5", "0:0.3", "6:0.3"])
def test_bad_keep_is_refused(tmp_path, spec):
    res = _cli("--m", 5, "--moves", 10, "--keep", spec, "-o", "x.npy", cwd=tmp_path)
    assert res.returncode == 2 and res.stderr.startswith("tmsnets: error:") and "--keep takes K:R" in res.stderr, res.stderr


def test_a_keep_floor_not_reached_is_reported(tmp_path):
    res = _cli("--m", 5, "--moves", 2000, "--keep", "5:0.9", "-o", tmp_path / "x.npy", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["results"][0]["keep_met"] is False and "misses the --keep floor" in res.stderr


def test_a_floor_not_reached_is_reported(tmp_path):
    # Scrambled Sobol' at m = 5 is far below r_5 = 0.9 (beyond every (0,5,2)-net): the run says so.
    res = _cli("--m", 5, "--moves", 2000, "--floor", "0.9", "-o", tmp_path / "x.npy", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)["results"][0]
    assert out["floor_met"] is False and "did not reach the floor" in res.stderr
    res = _cli("--m", 5, "--moves", 2000, "--floor", "0.01", "-o", tmp_path / "y.npy", "--json")
    assert json.loads(res.stdout)["results"][0]["floor_met"] is True and "floor" not in res.stderr


def test_checkpoint_of_another_run_is_refused(tmp_path):
    ck = tmp_path / "a.ck"
    assert _cli("--m", 5, "--moves", 100, "--seed", 1, "--checkpoint", ck, "-o", tmp_path / "a.npy").returncode == 0
    res = _cli("--m", 5, "--moves", 200, "--seed", 2, "--checkpoint", ck, "--resume", "-o", tmp_path / "b.npy")
    assert res.returncode == 2 and "different run" in res.stderr
    ck.write_bytes(b"garbage")
    res = _cli("--m", 5, "--moves", 200, "--seed", 1, "--checkpoint", ck, "--resume", "-o", tmp_path / "b.npy")
    assert res.returncode == 2 and res.stderr.startswith("tmsnets: error:")


def test_a_start_sequence_is_where_the_sets_begin_and_is_checked(tmp_path):
    start = build(6, moves=5_000, seed=3, progress=False)[0]["points"]
    np.save(tmp_path / "start.npy", start)
    (tmp_path / "start.json").write_text(json.dumps({"points": start.tolist()}))
    zero = build(6, moves=0, seed=8, progress=False, start=start)[0]
    assert np.array_equal(zero["points"], start)  # no move yet: the start itself, re-measured
    res = _cli("--m", 6, "--sets", 2, "--moves", 20_000, "--seed", 8, "--start", tmp_path / "start.json",
               "-o", tmp_path / "out.npy", "--json")
    assert res.returncode == 0, res.stderr
    from_json = [np.load(tmp_path / f"out-set{k}.npy") for k in range(2)]
    direct = build(6, sets=2, moves=20_000, seed=8, progress=False, start=start, coarse=3, grow=8)  # the CLI defaults
    for p, r in zip(from_json, direct):
        assert np.array_equal(p, r["points"]) and is_sequence_slow(p)
        assert min(r["r"]) >= min(zero["r"])  # the best state is never worse than the start
    bad = start.copy()
    bad[1] = bad[0] ^ np.uint32(1)  # points 0 and 1 in one quadrant
    np.save(tmp_path / "bad.npy", bad)
    for path, msg in ((tmp_path / "bad.npy", "not a (0,2)-sequence"), (tmp_path / "start.npy", "more than 2^5")):
        res = _cli("--m", 5 if msg == "more than 2^5" else 6, "--moves", 10, "--start", path, "-o", tmp_path / "x.npy")
        assert res.returncode == 2 and res.stderr.startswith("tmsnets: error:") and msg in res.stderr, res.stderr
        assert "Traceback" not in res.stderr


def test_a_scrambled_start_differs_per_set_in_its_leading_digits_only():
    start = build(6, moves=5_000, seed=3, progress=False)[0]["points"]
    sets = build(6, sets=3, moves=0, seed=5, progress=False, start=start, start_scramble=4)
    for r in sets:
        p = r["points"]
        assert is_sequence_slow(p)
        assert ((p ^ start) & np.uint32((1 << 28) - 1) == 0).all()  # digits 5..32 as in the start
    assert len({r["points"].tobytes() for r in sets}) == 3
    with pytest.raises(ValueError, match="0..32"):
        build(6, moves=0, progress=False, start=start, start_scramble=33)


def test_a_shorter_start_is_extended_and_kept_as_the_prefix(tmp_path):
    short = build(5, moves=20_000, seed=4, progress=False)[0]
    long = _core.extend_sequence(short["points"], 8, 3)
    assert long.shape == (256, 2) and np.array_equal(long[:32], short["points"]) and is_sequence_slow(long)
    r = build(8, moves=0, seed=3, progress=False, start=short["points"])[0]
    assert np.array_equal(r["points"], long) and r["s"][:5] == short["s"]
    swapped = short["points"][[1, 0] + list(range(2, 32))]  # a sequence still, not in Sobol's order
    assert is_sequence_slow(swapped)
    e = _core.extend_sequence(swapped, 8)  # relabelled first: every prefix keeps its points
    assert is_sequence_slow(e)
    for k in range(1, 6):
        assert sorted(map(tuple, e[:1 << k].tolist())) == sorted(map(tuple, swapped[:1 << k].tolist()))
    with pytest.raises(ValueError, match=r"not a \(0,2\)-sequence"):
        _core.extend_sequence(short["points"][[0, 2, 1] + list(range(3, 32))], 8)  # no longer a sequence


SHIPPED = sorted(DATA.glob("m*-set*.npy")) + sorted(DATA.glob("full-m*-set*.npy")) + sorted(DATA.glob("early-m*-set*.npy"))
FULL = sorted(DATA.glob("full-m*-set*.npy"))
EARLY = sorted(DATA.glob("early-m*-set*.npy"))


def set_m(path) -> int:
    """M of a shipped set file (m16-set0.npy, full-m16-set3.npy)."""
    return int(path.name.rsplit("-set", 1)[0].rsplit("m", 1)[1])


@pytest.mark.skipif(not SHIPPED, reason="no shipped sets")
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_sets_are_sequences_with_the_recorded_prefix_d2(path):
    p = np.load(path)
    m = set_m(path)
    assert p.dtype == np.uint32 and p.shape == (1 << m, 2)
    assert is_sequence_slow(p)
    s = [int(v) for v in _core.sequence_prefix_quality(p)]
    assert s[:10] == [prefix_d2_brute(p, k) << k for k in range(1, 11)]
    recorded = json.loads((DATA / "sets.json").read_text())[path.name]
    assert [int(v) for v in recorded["s"]] == s
    assert recorded["r"] == [round(v, 4) for v in r_values(s)]


BALANCED = sorted(DATA.glob("m16-set*.npy"))


@pytest.mark.skipif(not BALANCED, reason="no balanced sets shipped")
@pytest.mark.parametrize("path", BALANCED, ids=lambda p: p.name)
def test_balanced_sets_keep_every_prefix_above_the_readme_claim(path):
    """The README's claim for the balanced family, every r_k >= 0.11 (k = 1..16), decided exactly on the
    prefix d2 measured afresh: r = s 2^-64 sqrt(3)/2 >= 11/100  <=>  3 (100 s)^2 >= 4 * 11^2 * 2^128."""
    s = [int(v) for v in _core.sequence_prefix_quality(np.load(path))]
    assert all(3 * (100 * v) ** 2 >= (4 * 121) << 128 for v in s)


@pytest.mark.skipif(not FULL, reason="no full-family sets shipped")
@pytest.mark.parametrize("path", FULL, ids=lambda p: p.name)
def test_full_family_sets_keep_the_whole_set_a_good_net(path):
    """The full family's claim, r_16 >= 0.8 for the whole set, decided exactly on d2 measured afresh:
    r = d2 n 2^-64 sqrt(3)/2 >= 4/5  <=>  75 (d2 n)^2 >= 64 * 2^128."""
    p = np.load(path)
    d2 = int(_core.min_distance2(p, 32, True)[0])
    assert 75 * (d2 * len(p)) ** 2 >= 64 << 128
    assert min(r_values([int(v) for v in _core.sequence_prefix_quality(p)])) > 0.01  # its prefixes are not left to chance


@pytest.mark.skipif(not EARLY, reason="no early-family sets shipped")
@pytest.mark.parametrize("path", EARLY, ids=lambda p: p.name)
def test_early_family_sets_keep_the_best_short_sequence_as_their_prefix(path):
    """The early family's claim: its first 256 points are as good as the best 256-point sequence shipped,
    level by level (d2 of every prefix k <= 8 by brute force, against short-m8's), and the levels above
    are not left to chance."""
    p, short8 = np.load(path), np.load(DATA / "short-m8.npy")
    for k in range(1, 9):
        assert prefix_d2_brute(p, k) >= prefix_d2_brute(short8, k), k
    assert min(r_values([int(v) for v in _core.sequence_prefix_quality(p)])) > 0.05


def best_xor_chain(p: np.ndarray) -> tuple[list[int], list[int]]:
    """(the prefix chain s_1..s_m as it is, the best chain of any reordering i -> i ^ c).

    i -> i ^ c maps aligned blocks onto aligned blocks, so the reordered set is a sequence again and its
    prefix of 2^k points is the aligned block holding index c: the chain of c is s of the blocks c >> k.
    Every block's d2 is measured once (by the core's grid kernel); chains are compared sorted, exactly."""
    n, m = len(p), len(p).bit_length() - 1
    q = [None] + [[int(_core.min_distance2(np.ascontiguousarray(p[b << k:(b + 1) << k]), 32, True)[0]) << k
                   for b in range(n >> k)] for k in range(1, m + 1)]
    cs = np.arange(0, n, 2)
    approx = np.min([np.array(q[k], dtype=float)[cs >> k] for k in range(1, m + 1)], axis=0)
    now = [q[k][0] for k in range(1, m + 1)]
    best = sorted(now)
    for c in cs[approx >= min(now) * (1 - 1e-9)]:  # a better chain has at least as large a minimum
        best = max(best, sorted(q[k][int(c) >> k] for k in range(1, m + 1)))
    return now, best


@pytest.mark.skipif(not SHIPPED, reason="no shipped sets")
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_sets_are_in_their_best_prefix_order(path):
    """datatable --reorder (order_net) left no better prefix chain among the index-XOR reorderings:
    checked here by another method, every aligned block measured on its own."""
    now, best = best_xor_chain(np.load(path))
    assert sorted(now) == best


def test_best_xor_chain_finds_a_better_order():
    # A scrambled Sobol' sequence in Sobol's order is not in its best prefix order; the XOR found is.
    p = build(6, moves=0, seed=4, progress=False)[0]["points"]
    now, best = best_xor_chain(p)
    assert best > sorted(now)
    from tmsnets.sequence.order import order_net
    o = order_net(p)
    assert is_sequence_slow(o.points) and sorted(o.s) == best


def partners_slow(p: np.ndarray, L: int):
    """The literal definition: for each new point, the earlier point whose L-1 leading digits it shares."""
    h, lead = 1 << (L - 1), lambda v: int(v) >> (32 - (L - 1))
    return tuple(np.array([next(j for j in range(h) if lead(p[j, c]) == lead(p[i, c])) for i in range(h, 2 * h)])
                 for c in (0, 1))


W_L = [1, 1, 7, 1, 19, 21, 127, 1, 259, 261, 1807]  # L = 2..12, as the README gives them


@pytest.mark.parametrize("name", ["pmj02", "pmj02bn", "sobol", "sobol-owen"])
def test_new_points_complete_rectangles_of_earlier_pairs(name):
    """Every level of every (0,2)-sequence we have adds the missing corners of axis-parallel rectangles
    spanned by pairs of earlier points: checked on the baselines, whose constructions (pmj02's strata
    choices, pmj02bn's best candidates) know nothing of Sobol's pairs. In Sobol's labelling (the order
    `extend` relabels to) the pair of label j is j ^ w_L."""
    from tmsnets.sequence import baseline
    from tmsnets.sequence.analysis import is_rectangle_completion, partners
    for seed in range(2):
        p = baseline(name, 12, seed)
        q = _core.extend_sequence(p, 12)  # the same sequence in Sobol's labelling
        for L in range(2, 13):
            px, qy = partners(p, L)
            if L <= 6:
                sx, sy = partners_slow(p, L)
                assert np.array_equal(px, sx) and np.array_equal(qy, sy)
            assert is_rectangle_completion(p, L)
            px, qy = partners(q, L)
            by_x = np.empty_like(px)
            by_x[px] = np.arange(len(px))
            assert np.array_equal(qy[by_x], np.arange(len(px)) ^ W_L[L - 2])


@pytest.mark.skipif(not SHIPPED, reason="no shipped sets")
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_sets_complete_rectangles(path):
    from tmsnets.sequence.analysis import is_rectangle_completion
    p = np.load(path)
    assert all(is_rectangle_completion(p, L) for L in range(2, len(p).bit_length()))


def test_the_rectangle_test_can_say_no():
    from tmsnets.sequence.analysis import is_rectangle_completion, partners
    # Old point j in x- and y-strip j (width 1/4); new point j in x-strip j, y-strip cycle[j]: a 3-cycle
    # pairs no rectangle. Each strip holds one point of each half, in opposite halves of the strip.
    cycle = [1, 2, 0, 3]
    pts = [[j << 30, j << 30] for j in range(4)] + [[j << 30 | 1 << 29, cycle[j] << 30 | 1 << 29] for j in range(4)]
    assert [list(v) for v in partners(pts, 3)] == [[0, 1, 2, 3], cycle]
    assert not is_rectangle_completion(pts, 3)
    pts[4:8] = [[j << 30 | 1 << 29, (j ^ 1) << 30 | 1 << 29] for j in range(4)]  # pairs (0 1), (2 3)
    assert is_rectangle_completion(pts, 3)
    with pytest.raises(ValueError, match="not both"):
        partners([[0, 0]] * 8, 3)
    with pytest.raises(ValueError, match="level must be in 2..3"):
        partners(pts, 4)
    with pytest.raises(ValueError, match="an integer"):
        partners(pts, 2.5)
    with pytest.raises(ValueError, match="at least 4 points"):
        partners(pts[:2], 2)
    with pytest.raises(ValueError, match="level must be in 2..2"):
        partners([[v >> 31 for v in q] for q in pts], 3, bits=1)


@pytest.mark.skipif(not SHIPPED, reason="no shipped sets")
def test_shipped_sets_are_owen_scrambles_of_sobol_in_its_labelling():
    """extend accepts only what, relabelled as Sobol' labels its points, is an Owen scramble of Sobol'."""
    for path in SHIPPED:
        p = np.load(path)
        m = len(p).bit_length() - 1
        e = _core.extend_sequence(p, m, 5)  # relabelled only: refused unless an Owen scramble of Sobol'
        assert e.shape == p.shape and is_sequence_slow(e[:1 << 12])
        for k in (4, 10, m):
            assert sorted(map(tuple, e[:1 << k].tolist())) == sorted(map(tuple, p[:1 << k].tolist()))


SHORT = sorted(DATA.glob("short-m*.npy"))


@pytest.mark.skipif(not SHORT, reason="no short sequences shipped")
@pytest.mark.parametrize("path", SHORT, ids=lambda p: p.name)
def test_short_sequences_are_sequences_with_the_recorded_prefix_d2(path):
    p = np.load(path)
    m = int(path.name[len("short-m"):-len(".npy")])
    assert p.dtype == np.uint32 and p.shape == (1 << m, 2) and is_sequence_slow(p)
    s = [prefix_d2_brute(p, k) << k for k in range(1, m + 1)]
    recorded = json.loads((DATA / "short.json").read_text())[path.name]
    assert [int(v) for v in recorded["s"]] == s
    assert recorded["r"] == [round(v, 4) for v in r_values(s)]
    now, best = best_xor_chain(p)
    assert sorted(now) == best  # in its best prefix order too
    if m in (6, 7):  # the data README's claim: 64 and 128 points with every r_k >= 0.5
        assert min(r_values(s)) >= 0.5


@pytest.mark.skipif(not SHORT, reason="no short sequences shipped")
def test_best_short_from_the_command_line(tmp_path):
    from tmsnets.cli import main
    from tmsnets.sequence import short
    m = int(SHORT[0].name[len("short-m"):-len(".npy")])
    out = tmp_path / "s.json"
    assert main(["sequence", "best", "--m", str(m), "--short", "--format", "json", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["points"] == short(m).tolist()
    assert main(["sequence", "best", "--m", "3", "--short"]) != 0
    assert main(["sequence", "best", "--m", str(m), "--short", "--set", "1"]) != 0


@given(st.integers(0, 6), st.integers(1, 400), st.integers(1, 400))
@settings(max_examples=300, deadline=None)
def test_least_s_for_r_is_the_least_by_a_scan(bits, p, q):
    # on small grids the least s with s 4^-bits √3/2 >= r is found by counting up, in exact integers
    from fractions import Fraction

    from tmsnets.bounds import least_s_for_r
    dec = f"{min(p, q) / max(p, q):.12f}"  # a decimal string in (0, 1], as the command line gives it
    r = Fraction(dec)
    s = least_s_for_r(dec, bits)
    reach = lambda v: 3 * v * v * r.denominator**2 >= 4 * r.numerator**2 * 16**bits  # noqa: E731
    first = next(v for v in range(0, 2 * 4**bits + 2) if reach(v))  # r <= 1: s <= 2 4^bits / √3
    assert s == first
