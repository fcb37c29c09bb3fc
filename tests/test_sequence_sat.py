"""tmsnets sequence sat: the SAT encoding decides what the branch and bound decides (two different
algorithms over the same cells), real sequences satisfy it, its constructions are real sequences
that reach their target, and bad input is refused."""
import json

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings, strategies as st
from pysat.solvers import Solver

from tmsnets import _core
from tmsnets.cli import cli
from tmsnets.search import sat
from tmsnets.sequence import analyze_sequence, r_values
from test_sequence_build import is_sequence_slow


def sat_cli(*args):
    res = CliRunner().invoke(cli, ["sequence", "sat", "--no-progress", "--json", *args])
    assert res.exit_code == 0, res.output
    return json.loads(res.output)


def bound_cli(*args):
    # in-process, so no --threads: the core's pool may already be started by an earlier test, and
    # the bound's answer does not depend on the threads
    res = CliRunner().invoke(cli, ["sequence", "bound", "--no-progress", "--json", *args])
    assert res.exit_code == 0, res.output
    return json.loads(res.output)


def test_sat_and_branch_and_bound_agree():
    # Both read every cell by its farthest points: unsatisfiable exactly when the tree has no leaf.
    answers = []
    for m, cells, r in [(3, 4, "0.85"), (3, 4, "0.9"), (3, 5, "0.6"), (3, 5, "0.85"), (3, 5, "0.9"),
                        (4, 5, "0.75"), (4, 5, "0.8"), (4, 6, "0.8"), (5, 6, "0.7")]:
        proved = bound_cli("--m", str(m), "--r", r, "--cells", str(cells))["proved"]
        res = sat.solve_sequence(m, r, cells)
        assert res.status in ("sat", "unsat")
        assert res.proved == proved, (m, cells, r)
        answers.append(proved)
    assert answers.count(True) >= 4 and answers.count(False) >= 4


def test_proofs_at_the_measured_targets():
    assert sat.solve_sequence(4, "0.75", 7).proved
    assert sat.solve_sequence(5, "0.7", 6).proved
    assert sat.solve_sequence(6, "0.7", 6).proved
    # The configuration the cells cannot refute is realized and measured.
    res = sat.solve_sequence(4, "0.65", 6)
    assert res.status == "sat" and res.points is not None and len(res.r) == 4


def test_lazy_pairs_give_the_same_answers_as_every_pair():
    # Lazy rounds add only the pairs the models violate: the same status as the whole encoding (a
    # proof stays a proof, a construction reaches its target), with fewer pairs somewhere.
    fewer = 0
    for m, cells, r, construct in [(3, 5, "0.6", False), (3, 5, "0.85", False), (4, 5, "0.8", False),
                                   (4, 6, "0.65", False), (5, 6, "0.7", False), (4, 6, "0.4", True),
                                   (4, 6, "0.62", True), (5, 7, "0.45", True)]:
        whole = sat.solve_sequence(m, r, cells, construct=construct)
        lazy = sat.solve_sequence(m, r, cells, construct=construct, lazy=True)
        assert lazy.status == whole.status and lazy.proved == whole.proved, (m, cells, r, construct)
        assert whole.pairs == (whole.pairs[1], (1 << m) * ((1 << m) - 1) // 2)
        assert lazy.pairs[0] <= lazy.pairs[1] == whole.pairs[1]
        fewer += lazy.pairs[0] < lazy.pairs[1]
        if lazy.status == "sat":
            assert lazy.rounds >= 1 and analyze_sequence(lazy.points).is_sequence
            # The last model violates no pair: the whole encoding admits its flips.
            full = _core.SequenceCnf(m, r, cells, construct)
            assert full.admits(full.literals_of(lazy.points))
            if construct:
                assert lazy.reaches and min(lazy.r) >= float(r)
    assert fewer >= 3


@settings(max_examples=10, deadline=None)
@given(m=st.integers(3, 5), seed=st.integers(0, 2**32))
def test_real_sequences_satisfy_the_clauses(m, seed):
    # An Owen scramble of Sobol' (Sobol's labelling) passes at any target up to its smallest r_k:
    # its own flips, as assumptions, leave the clauses satisfiable.
    pts = _core.sequence_baseline("sobol-owen", m, seed)
    r = min(r_values(_core.sequence_prefix_quality(pts)))
    target = f"{max(int(r * 1000) - 1, 1) / 1000:.3f}"
    cnf = _core.SequenceCnf(m, target, m + 2)
    lits = cnf.literals_of(_normalize(pts))
    assert all(lits[v] < 0 for v in _symmetry_vars(cnf))
    assert cnf.admits(lits)
    with Solver(name=sat.SOLVER, bootstrap_with=_clauses(cnf)) as s:
        assert s.solve(assumptions=lits)


def _normalize(pts):
    # The clauses fix the depth-0 and the depth-1 prefix-0 flip of each axis at 0; the digit
    # complement and the translation by 1/2 (which keep every distance) take any sequence there.
    # Label 0 has every unscrambled digit 0, so its digits are the flips of prefix 0.
    pts = pts.copy()
    for a in (0, 1):
        if (int(pts[0, a]) >> 30) & 1:
            pts[:, a] = np.uint32(0xFFFFFFFF) - pts[:, a]
        if (int(pts[0, a]) >> 31) & 1:
            pts[:, a] ^= np.uint32(1 << 31)
    return pts


def _clauses(cnf):
    a = cnf.clauses()
    ends = np.flatnonzero(a == 0)
    return [a[s:e].tolist() for s, e in zip(np.r_[0, ends[:-1] + 1], ends)]


def _symmetry_vars(cnf):
    # Flip variables are numbered axis by axis, depth by depth: depth 0 and depth 1 prefix 0 come
    # first on each axis.
    per_axis = cnf.nflips // 2
    return [0, 1, per_axis, per_axis + 1]


def test_symmetry_flips_are_the_first_of_each_axis():
    cnf = _core.SequenceCnf(3, "0.5", 4)
    cl = _clauses(cnf)
    units = sorted(-c[0] for c in cl if len(c) == 1 and -cnf.nflips <= c[0] < 0)
    assert units == [v + 1 for v in _symmetry_vars(cnf)]


@settings(max_examples=6, deadline=None)
@given(m=st.integers(3, 4), r=st.sampled_from(["0.3", "0.4", "0.5"]))
def test_constructions_are_sequences_that_reach_the_target(m, r):
    res = sat.solve_sequence(m, r, m + 4, construct=True)
    assert res.status == "sat"
    assert is_sequence_slow(res.points)
    a = analyze_sequence(res.points)
    assert a.is_sequence
    assert all(sat.reaches(p.d2, p.n, r) for p in a.prefixes if p.k >= 1)
    assert res.reaches and min(res.r) >= float(r)


def test_reaches_is_exact():
    # Against r = d2 n √3/2 / 2^64 in 60-digit decimals, on a window around the boundary.
    import decimal

    decimal.getcontext().prec = 60
    sqrt3 = decimal.Decimal(3).sqrt()
    for n, target in [(16, "0.5"), (32, "0.691"), (256, "0.75"), (2**16, "0.123456")]:
        t = decimal.Decimal(target)
        mid = int(t * 2 / sqrt3 * 2**64 / n)
        hits = []
        for d2 in range(mid - 5, mid + 6):
            r = decimal.Decimal(d2 * n) * sqrt3 / 2 / 2**64
            assert sat.reaches(d2, n, target) == (r >= t), (n, target, d2)
            hits.append(r >= t)
        assert hits[0] is False and hits[-1] is True


def test_cnf_and_proof_files(tmp_path):
    cnf_path, proof_path, out = tmp_path / "a.cnf", tmp_path / "a.drat", tmp_path / "r.json"
    res = CliRunner().invoke(cli, ["sequence", "sat", "--no-progress", "--m", "4", "--r", "0.8", "--cells", "5",
                                   "--cnf", str(cnf_path), "--proof", str(proof_path), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert res.output.startswith("proved: no (0,2)-sequence of 2^4 points")
    lines = cnf_path.read_text().splitlines()
    nv, nc = map(int, lines[0].split()[2:])
    clauses = [list(map(int, ln.split()))[:-1] for ln in lines[1:]]
    assert len(clauses) == nc and max(abs(x) for c in clauses for x in c) <= nv
    with Solver(name=sat.SOLVER, bootstrap_with=clauses) as s:
        assert s.solve() is False
    assert proof_path.read_text().strip().endswith("0")
    assert json.loads(out.read_text())["proved"] is True


def test_construct_writes_a_sequence_file(tmp_path):
    out = tmp_path / "s.json"
    got = sat_cli("--m", "3", "--r", "0.5", "--cells", "8", "--construct", "-o", str(out))
    assert got["status"] == "sat" and got["reaches"]
    res = CliRunner().invoke(cli, ["analyze", "--sequence", str(out), "--json"])
    assert res.exit_code == 0, res.output
    a = json.loads(res.output)
    assert a["is_sequence"]


@pytest.mark.parametrize("args,msg", [
    (["--m", "11", "--r", "0.5"], "--m must be in 2..10"),
    (["--m", "4", "--r", "1.5"], "the target r must be in (0, 1]"),
    (["--m", "4", "--r", "abc"], "decimal fraction"),
    (["--m", "4", "--r", "0.5", "--cells", "3"], "the cell depth must be in"),
    (["--m", "4", "--r", "0.5", "--seconds", "-1"], "--seconds must be positive"),
    (["--m", "4", "--r", "0.5", "--construct", "--proof", "p.drat"], "--proof is for proofs"),
    (["--m", "4", "--r", "0.5", "--lazy", "--proof", "p.drat"], "not with --lazy"),
])
def test_bad_input(args, msg):
    res = CliRunner().invoke(cli, ["sequence", "sat", "--no-progress", *args])
    assert res.exit_code == 2
    assert msg in res.output and "Traceback" not in res.output


def test_seconds_bound_a_solve_that_takes_longer():
    # 64 points at 0.6 take CaDiCaL about 20 s to refute; with a 1 s budget the solve stops between
    # conflict slices (PySAT's CaDiCaL has no interrupt and holds the GIL for a whole call) and says so.
    res = sat.solve_sequence(6, "0.6", 8, seconds=1)
    assert res.status == "unknown" and not res.proved
    # the budget bounds the solve, not the building of the clauses: one slice past 1 s at most
    # (a slice of 500 conflicts takes milliseconds here; the margin is for a loaded machine)
    assert res.solve_seconds < 6, res.solve_seconds


def test_lazy_checkpoint_keeps_the_pairs_and_resume_starts_from_them(tmp_path):
    ck = tmp_path / "ck.json"
    first = sat.solve_sequence(6, "0.65", 7, lazy=True, checkpoint=ck)
    saved = json.loads(ck.read_text())
    assert first.proved and saved["rounds"] == first.rounds >= 2
    assert {k: saved[k] for k in ("m", "target", "cells", "construct")} == {"m": 6, "target": "0.65", "cells": 7, "construct": False}
    assert len(saved["pairs"]) == first.pairs[0] and len({tuple(p) for p in saved["pairs"]}) == first.pairs[0]
    # A run stopped after a few rounds (here: one that kept only its first two rounds' pairs) resumes
    # from them: the same answer, those pairs not found again.
    partial = dict(saved, rounds=2, pairs=saved["pairs"][:40])
    ck.write_text(json.dumps(partial))
    again = sat.solve_sequence(6, "0.65", 7, lazy=True, checkpoint=ck, resume=True)
    assert again.proved and again.rounds >= 2
    final = [tuple(p) for p in json.loads(ck.read_text())["pairs"]]
    assert final[:40] == [tuple(p) for p in partial["pairs"]] and len(set(final)) == len(final) == again.pairs[0]
    # Refused: another question, a broken file, a checkpoint without lazy, resume without a checkpoint.
    with pytest.raises(ValueError, match="another question"):
        sat.solve_sequence(6, "0.7", 7, lazy=True, checkpoint=ck, resume=True)
    (tmp_path / "bad.json").write_text(json.dumps(dict(partial, pairs=[[3, 2]])))
    with pytest.raises(ValueError, match="not pairs"):
        sat.solve_sequence(6, "0.65", 7, lazy=True, checkpoint=tmp_path / "bad.json", resume=True)
    with pytest.raises(ValueError, match="with lazy"):
        sat.solve_sequence(6, "0.65", 7, checkpoint=ck)
    res = CliRunner().invoke(cli, ["sequence", "sat", "--m", "4", "--r", "0.5", "--lazy", "--resume"])
    assert res.exit_code == 2 and "--resume needs --checkpoint" in res.output
    res = CliRunner().invoke(cli, ["sequence", "sat", "--m", "4", "--r", "0.5", "--checkpoint", str(ck)])
    assert res.exit_code == 2 and "add --lazy" in res.output


def _ctrl_c_at_a_terminal():
    """SIGINT as at a terminal: pytest started as a shell's background job would pass it on ignored."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_keeps_the_lazy_pairs_and_resume_loads_them(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    ck = tmp_path / "ck.json"
    cmd = [sys.executable, "-m", "tmsnets", "sequence", "sat", "--m", "7", "--r", "0.5", "--cells", "8", "--lazy",
           "--checkpoint", str(ck)]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_ctrl_c_at_a_terminal)
    t = time.time()
    while not ck.exists() and p.poll() is None and time.time() - t < 120:
        time.sleep(0.1)
    assert p.poll() is None, p.communicate()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130 and "--resume" in err and "Traceback" not in err, err
    kept = len(json.loads(ck.read_text())["pairs"])
    assert kept > 0
    r = subprocess.run(cmd + ["--resume", "--seconds", "0.5"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"clauses, {kept} of 8128 pairs" in r.stderr.splitlines()[0] or f", {kept} of" in r.stderr, r.stderr


def test_ctrl_c_stops_a_whole_solve_cleanly(tmp_path):
    # Repeatedly, at different moments: Ctrl-C never leaves a traceback, a hang or a crash (PySAT's own
    # handler would longjmp out of CaDiCaL; the slices run off the main thread to avoid it).
    import signal
    import subprocess
    import sys
    import time

    stopped = 0
    for delay in (1.0, 1.7, 2.4):
        p = subprocess.Popen([sys.executable, "-m", "tmsnets", "sequence", "sat", "--m", "6", "--r", "0.6", "--cells", "8"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_ctrl_c_at_a_terminal)
        time.sleep(delay)
        if p.poll() is not None:
            continue
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        assert p.returncode == 130 and "Traceback" not in err and err.strip().splitlines()[-1].startswith("tmsnets:"), err
        stopped += 1
    assert stopped >= 2  # the solve takes about 10 s: most of the signals meet it running
