"""The command line: the names acceptance checks call, and one clear line for every bad input."""
import json
import subprocess
import sys

import numpy as np
import pytest

import tmsnets as tn
from reference import brute_d2


def run(*args, input=None):
    return subprocess.run([sys.executable, "-m", "tmsnets", *map(str, args)], capture_output=True, text=True, input=input)


def ok(*args):
    r = run(*args)
    assert r.returncode == 0, r.stderr
    return r.stdout


def fails(*args):
    r = run(*args)
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tmsnets: error:"), r.stderr
    assert "Traceback" not in r.stderr
    return lines[0]


def test_help_everywhere():
    for cmd in ([], ["points"], ["analyze"], ["table1"], ["export"], ["paper"], ["constructions"]):
        assert "Usage" in ok(*cmd, "--help")


@pytest.mark.parametrize("name,m", [("new", 6), ("lp", 5), ("hammersley", 4), ("gk08", 7), ("fig7", 3)])
def test_analyze_construction_json(name, m):
    r = json.loads(ok("analyze", "--construction", name, "--m", m, "--json"))
    pts = tn.construction(name, m).points()
    assert r["m"] == m and r["n"] == 2**m and r["t"] == 0
    assert r["d2_torus"] == brute_d2(pts, m, True)[0]
    assert r["d2_euclid"] == brute_d2(pts, m, False)[0]


@pytest.mark.parametrize("fmt", ["txt", "csv", "npy", "json"])
@pytest.mark.parametrize("integer", [True, False])
def test_points_roundtrip_through_analyze(tmp_path, fmt, integer):
    f = tmp_path / f"p.{fmt}"
    ok("points", "-c", "new", "--m", 8, "--format", fmt, *(["--integer"] if integer else []), "-o", f)
    r = json.loads(ok("analyze", f, "--m", 8, "--json"))
    assert (r["t"], r["d2_torus"]) == (0, 208)


def test_points_to_stdout_and_randomised():
    out = ok("points", "-c", "lp", "--m", 4, "--integer")
    pts = np.array([[int(v) for v in l.split()] for l in out.splitlines()])
    assert np.array_equal(pts, tn.larcher_pillichshammer(4).points())
    sh = ok("points", "-c", "lp", "--m", 4, "--integer", "--shift-seed", 5)
    pts2 = np.array([[int(v) for v in l.split()] for l in sh.splitlines()])
    assert tn.min_distance2(pts2, 4) == tn.min_distance2(pts, 4) and not np.array_equal(pts, pts2)


def test_table1_json_has_paper_columns():
    rows = json.loads(ok("table1", "--max-m", 10, "--json"))
    assert [r["m"] for r in rows] == list(range(2, 11))
    assert all(r["new_match"] and r["lp_match"] and r["hammersley_match"] for r in rows)


def test_export_formats():
    j = json.loads(ok("export", "-c", "new", "--m", 6, "--format", "json"))
    assert j["matrices"] == [list(c) for c in tn.new_construction(6).matrices]
    rows = ok("export", "-c", "fig7", "--m", 3, "--format", "rows")
    assert "1 0 1\n0 1 0\n1 0 0" in rows
    h = ok("export", "-c", "new", "--m", 4, "--format", "c-header")
    assert "uint32_t" in h and "0x" in h


def test_export_then_analyze_matrices(tmp_path):
    f = tmp_path / "net.json"
    ok("export", "-c", "new", "--m", 7, "--format", "json", "-o", f)
    r = json.loads(ok("analyze", "--matrices", f, "--json"))
    assert (r["m"], r["t"], r["d2_torus"]) == (7, 0, 100)


def write(tmp_path, text, name="p.txt"):
    f = tmp_path / name
    f.write_text(text)
    return f


def test_bad_inputs_give_one_line(tmp_path):
    fails("analyze", "-c", "nope", "--m", 4, "--json")
    fails("analyze", "-c", "new", "--m", 0, "--json")
    fails("analyze", "-c", "new", "--m", 40, "--json")
    fails("analyze", "-c", "fig7", "--m", 4, "--json")
    fails("analyze", tmp_path / "missing.txt", "--m", 2)
    fails("analyze", write(tmp_path, ""), "--m", 2)
    fails("analyze", write(tmp_path, "0 0\n1 1\n2 2\n"), "--m", 2)  # wrong count
    fails("analyze", write(tmp_path, "0 0\n1 1\n2\n3 3\n"), "--m", 2)  # ragged
    fails("analyze", write(tmp_path, "0 0\n1 1\n2 4\n3 3\n"), "--m", 2)  # off the grid
    fails("analyze", write(tmp_path, "0 0\n0.25 0.5\n0.5 1.0\n0.75 0.25\n"), "--m", 2)  # outside [0,1)
    fails("analyze", write(tmp_path, "0 0\n0.25 0.5\n0.5 0.3\n0.75 0.25\n"), "--m", 2)  # not a multiple
    fails("analyze", write(tmp_path, "0 0\n1 x\n2 2\n3 3\n"), "--m", 2)  # not a number
    fails("analyze", write(tmp_path, "0 0\n1 1\n2 2\n3 3\n"))  # no --m
    fails("analyze", "--matrices", write(tmp_path, '{"m": 3, "matrices": [[1, 2]]}', "bad.json"))
    fails("analyze", "--matrices", write(tmp_path, '{"m": 3, "matrices": [[1, 2, 9], [1, 2, 4]]}', "bad2.json"))
    fails("points", "-c", "new", "--m", 4, "--format", "xls")
    fails("points", "-c", "new", "--m", "four")
    fails("table1", "--max-m", 99)
    fails("export", "-c", "gk08", "--m", 5)


def test_singular_matrix_where_required(tmp_path):
    # A singular C2 is reported as such and analyses as t > 0, never as a (0,m,2)-net.
    f = write(tmp_path, json.dumps({"m": 3, "matrices": [[1, 2, 4], [4, 4, 1]]}), "sing.json")
    r = json.loads(ok("analyze", "--matrices", f, "--json"))
    assert r["t"] > 0 and r["invertible"] == [True, False]


def test_the_command_line_starts_without_scipy_stats_or_matplotlib():
    # Every CLI call pays for what tmsnets.cli imports: those two cost ~1 s and only some commands need them.
    code = ("import sys, tmsnets.cli; heavy = sorted(m for m in sys.modules "
            "if m.split('.')[0] == 'matplotlib' or m.startswith('scipy.stats')); print(heavy)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "[]"
