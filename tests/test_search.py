"""The searches: equal to plain enumeration for small m, the paper's results, and a driver that
survives threads, Ctrl-C, kill -9 and many machines with the same answer."""
import itertools
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import tmsnets as tn
from reference import brute_d2, net_points

CLI = [sys.executable, "-m", "tmsnets"]


def search(*args):
    r = subprocess.run([*CLI, "search", *map(str, args), "--json", "--no-progress"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def plain_matrix_search(m, keep):
    """Every m×m matrix, no pruning, with the slow reference distance."""
    best, opt = 0, []
    for bits in range(2 ** (m * m)):
        cols = [(bits >> (l * m)) & (2**m - 1) for l in range(m)]
        if not keep(cols):
            continue
        d2 = brute_d2(net_points([tn.anti_identity(m), cols], m), m)[0]
        if d2 > best:
            best, opt = d2, []
        if d2 == best:
            opt.append(cols)
    return best, sorted(opt)


@pytest.mark.parametrize("m", [2, 3, 4])
def test_t0_search_equals_plain_enumeration(m):
    best, opt = plain_matrix_search(m, lambda c: tn.is_t0(c, m))
    r = search("matrix", "--m", m, "--floor", 1)
    assert (r["d2"], r["matrices"], r["complete"]) == (best, opt, True)


@pytest.mark.parametrize("m", [2, 3])
def test_any_t_search_equals_plain_enumeration(m):
    best, opt = plain_matrix_search(m, lambda c: tn._core.is_invertible(c, m))
    r = search("matrix", "--m", m, "--any-t", "--floor", 1)
    assert (r["d2"], r["matrices"]) == (best, opt)
    assert r["t"] == [tn.digital_t_value([tn.anti_identity(m), c], m) for c in opt]


def test_paper_results_m5_m6_and_table2():
    r5 = search("matrix", "--m", 5)
    assert r5["d2"] == 29 and r5["count"] == 2 and r5["complete"]
    for name in ("fig9a", "fig9b"):
        assert list(tn.construction(name, 5).matrices[1]) in r5["matrices"]
    r6 = search("matrix", "--m", 6)
    assert r6["d2"] == 52 and r6["count"] == 10
    assert list(tn.construction("eq4-m6", 6).matrices[1]) in r6["matrices"]
    # The optima are closed under the axis swap C2 -> J C2^-1 J.
    assert sorted(tn._core.swap_axes(c, 6) for c in r6["matrices"]) == r6["matrices"]
    # Table 2: without t = 0, m = 6 reaches 65 with t > 0; for m <= 5 nothing beats the t = 0 maximum.
    a6 = search("matrix", "--m", 6, "--any-t")
    assert a6["d2"] == 65 and min(a6["t"]) >= 1
    for m, d2 in [(2, 2), (3, 8), (4, 13), (5, 29)]:
        assert search("matrix", "--m", m, "--any-t")["d2"] == d2


@pytest.mark.parametrize("m", [4, 5, 6])
def test_t0_search_reproduces_every_committed_optimum(m):
    # The core visits one net of each axis-swap pair and reports both: the list must still be the
    # full one the committed results (made before that reduction) hold.
    from tmsnets import results

    want = results.load(f"matrix-t0-m{m}.json")
    r = search("matrix", "--m", m)
    assert (r["d2"], r["matrices"], r["t"]) == (want["d2"], want["matrices"], want["t"])


def test_floor_above_the_maximum_finds_nothing():
    r = search("matrix", "--m", 5, "--floor", 30)
    assert r["d2"] is None and r["count"] == 0 and r["complete"]


def test_restricted_search_reproduces_fig12():
    r7 = search("restricted", "--m", 7)
    assert r7["d2"] == 98 and list(tn.construction("fig12-m7", 7).matrices[1]) in r7["matrices"]
    r9 = search("restricted", "--m", 9)
    assert r9["d2"] == 392 and list(tn.construction("fig12-m9", 9).matrices[1]) in r9["matrices"]
    # Fig. 12's m = 8 matrix grows from a 6x6 inner matrix: the restricted search around eq. (4)'s C^(6)
    # reaches the same 208.
    assert search("restricted", "--m", 8)["d2"] == 208


def test_same_answer_for_1_and_2_threads():
    a = search("matrix", "--m", 6, "--floor", 40, "--threads", 1)
    b = search("matrix", "--m", 6, "--floor", 40, "--threads", 2, "--batch", 7)
    assert a["stats"]["threads"] == 1 and b["stats"]["threads"] == 2
    assert (a["d2"], a["matrices"]) == (b["d2"], b["matrices"])
    # --threads also holds when the command computes its default floor with the core first.
    for kind in ("matrix", "matrix3", "permutation"):
        assert search(kind, "--m", 4, "--threads", 1)["stats"]["threads"] == 1, kind


def _start_search(tmp_path, ckpt, extra=()):
    args = ["search", "matrix", "--m", 6, "--floor", 1, "--threads", 1, "--batch", 4, "--depth", 3,
            "--checkpoint", ckpt, "--json", "--no-progress", *extra]
    return subprocess.Popen([*CLI, *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_progress(ckpt, proc, min_done=2):
    for _ in range(600):
        if ckpt.exists():
            try:
                d = json.loads(ckpt.read_text())
                if sum(b - a for a, b in d["done"]) >= min_done:
                    return d
            except ValueError:
                pass
        assert proc.poll() is None, "the search ended before it could be interrupted"
        time.sleep(0.02)
    raise AssertionError("no checkpoint progress")


@pytest.fixture(scope="module")
def reference_m6():
    return search("matrix", "--m", 6, "--floor", 1, "--depth", 3)


def test_kill_9_then_resume_gives_the_identical_result(tmp_path, reference_m6):
    ckpt = tmp_path / "ck.json"
    p = _start_search(tmp_path, ckpt)
    done_before = _wait_for_progress(ckpt, p)
    p.send_signal(signal.SIGKILL)
    p.wait()
    r = search("matrix", "--m", 6, "--floor", 1, "--depth", 3, "--batch", 4, "--checkpoint", ckpt, "--resume")
    assert (r["d2"], r["matrices"], r["complete"]) == (reference_m6["d2"], reference_m6["matrices"], True)
    assert r["stats"]["shards_done"] == r["stats"]["shards"] > sum(b - a for a, b in done_before["done"])


def test_ctrl_c_saves_and_resumes(tmp_path, reference_m6):
    ckpt = tmp_path / "ck.json"
    p = _start_search(tmp_path, ckpt)
    _wait_for_progress(ckpt, p)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130 and "resume" in err and "Traceback" not in err
    saved = json.loads(ckpt.read_text())
    assert 0 < sum(b - a for a, b in saved["done"]) < saved["total"]
    r = search("matrix", "--m", 6, "--floor", 1, "--depth", 3, "--batch", 4, "--checkpoint", ckpt, "--resume")
    assert (r["d2"], r["matrices"], r["complete"]) == (reference_m6["d2"], reference_m6["matrices"], True)


def test_resume_refuses_another_search(tmp_path):
    ckpt = tmp_path / "ck.json"
    search("matrix", "--m", 4, "--checkpoint", ckpt)
    r = subprocess.run([*CLI, "search", "matrix", "--m", "5", "--checkpoint", str(ckpt), "--resume", "--json"],
                       capture_output=True, text=True)
    assert r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1 and "another search" in r.stderr


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_dask_scheduler_and_two_workers_give_the_same_answer(tmp_path):
    bindir = Path(sys.executable).parent
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, RAYON_NUM_THREADS="1", MPLCONFIGDIR=str(tmp_path))
    env.pop("MALLOC_TRIM_THRESHOLD_", None)
    procs = [subprocess.Popen([str(bindir / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen([str(bindir / "dask"), "worker", addr, "--nthreads", "1", "--no-nanny",
                                           "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL))
        from distributed import Client
        with Client(addr, timeout=60) as client:  # the workers retry until the scheduler is up
            client.wait_for_workers(2, timeout=60)
        local = search("matrix", "--m", 6, "--floor", 40)
        dist = search("matrix", "--m", 6, "--floor", 40, "--dask", addr, "--batch", 16)
        assert (dist["d2"], dist["matrices"], dist["complete"]) == (local["d2"], local["matrices"], True)
    finally:
        for p in reversed(procs):  # workers first: a worker whose scheduler is gone waits to reconnect
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def test_bad_search_input():
    for args in (["matrix", "--m", 0], ["matrix", "--m", 20], ["matrix", "--m", 4, "--threads", 0],
                 ["matrix", "--m", 4, "--resume"], ["restricted", "--m", 3], ["matrix", "--m", 4, "--floor", 0]):
        r = subprocess.run([*CLI, "search", *map(str, args), "--json"], capture_output=True, text=True)
        assert r.returncode != 0, args
        assert len(r.stderr.strip().splitlines()) == 1 and r.stderr.startswith("tmsnets: error"), (args, r.stderr)


def plain_permutation_search(m):
    """Every permutation of 0..2^m, kept if it is a (0,m,2)-net by counting elementary intervals."""
    from reference import brute_t

    best, opt = 0, []
    for y in itertools.permutations(range(2**m)):
        pts = np.stack([np.arange(2**m), y], axis=1)
        if brute_t(pts, m) != 0:
            continue
        d2 = brute_d2(pts, m)[0]
        if d2 > best:
            best, opt = d2, []
        if d2 == best:
            opt.append(list(y))
    return best, sorted(opt)


@pytest.mark.parametrize("m", [1, 2, 3])
def test_permutation_search_equals_plain_enumeration(m):
    best, opt = plain_permutation_search(m)
    r = search("permutation", "--m", m, "--floor", 1)
    assert (r["d2"], r["nets"], r["complete"]) == (best, opt, True)


def test_permutation_search_certifies_m5():
    # The paper's Sect. 3.4: over ALL (0,5,2)-nets the maximum is 32, above every matrix net (29).
    r = search("permutation", "--m", 5)
    assert r["d2"] == 32 and r["complete"] and r["count"] >= 1
    for y in r["nets"]:
        pts = np.stack([np.arange(32), y], axis=1)
        assert tn.t_value(pts, 5) == 0 and tn.min_distance2(pts, 5) == 32
    assert list(tn.gk08(5).y) in r["nets"]


def plain_matrix3_search(m):
    """Every pair (C2, C3) with C1 = J, kept if t = 0, with the slow reference distance."""
    best, opt = 0, []
    j = tn.anti_identity(m)
    mats = list(itertools.product(range(2**m), repeat=m))
    for c2 in mats:
        for c3 in mats:
            if tn.digital_t_value([j, list(c2), list(c3)], m) != 0:
                continue
            d2 = brute_d2(net_points([j, list(c2), list(c3)], m), m)[0]
            if d2 > best:
                best, opt = d2, []
            if d2 == best:
                opt.append([list(c2), list(c3)])
    return best, sorted(opt)


@pytest.mark.parametrize("m", [2, 3])
def test_matrix3_search_equals_plain_enumeration(m):
    best, opt = plain_matrix3_search(m)
    r = search("matrix3", "--m", m, "--floor", 1)
    assert (r["s"], r["d2"], r["matrices"], r["complete"]) == (3, best, opt, True)
    assert r["t"] == [0] * len(opt)


def test_matrix3_search_resumes_and_refuses_bad_input(tmp_path):
    ck = tmp_path / "m5.json"
    full = search("matrix3", "--m", 5, "--batch", 50, "--checkpoint", ck)
    assert full["d2"] == 82 and full["complete"]  # results/matrix3-t0-m5.json
    again = search("matrix3", "--m", 5, "--batch", 50, "--checkpoint", ck, "--resume")
    assert (again["d2"], again["matrices"]) == (full["d2"], full["matrices"])
    r = subprocess.run([*CLI, "search", "matrix3", "--m", "11", "--json"], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("tmsnets: error")


def brute_shift_family_best(m):
    """Every translation-invariant permutation net of m by brute force: all offsets g for every (p, b)."""
    from tmsnets.search.families import b_values
    from reference import brute_t

    best = 0
    n = 2**m
    for p in range(m):
        for b in b_values(m, p):
            for g in itertools.product(range(n), repeat=2**p):
                y = [0] * n
                for d, g0 in enumerate(g):
                    for t in range(n >> p):
                        y[d + (t << p)] = (g0 + ((t * b) << p)) % n
                if len(set(y)) != n:
                    continue
                pts = np.stack([np.arange(n), y], axis=1)
                if brute_t(pts, m) == 0:
                    best = max(best, brute_d2(pts, m)[0])
    return best


@pytest.mark.parametrize("m", [2, 3])
def test_shift_family_search_equals_brute_force(m):
    r = search("shift", "--m", m, "--floor", 1)
    assert r["complete"] and r["d2"] == brute_shift_family_best(m)
    assert search("shift", "--m", m, "--floor", r["d2"] + 1)["d2"] is None


def test_shift_family_search_m5_reaches_the_certified_maximum():
    # Part II's odd-m nets are translation invariant: at m = 5 the family holds a net with d2 = 32,
    # the maximum over all (0,5,2)-nets (the permutation search).
    r = search("shift", "--m", 5, "--floor", 1)
    assert r["d2"] == 32 and r["complete"] and r["stats"]["families"] == r["stats"]["of"]
    pts = np.stack([np.arange(32), r["nets"][0]], axis=1)
    assert tn.t_value(pts, 5) == 0 and tn.min_distance2(pts, 5) == 32
