"""Every catalog entry is re-verified by the core kernels, so a wrong entry cannot ship."""
import json
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

import tmsnets as tn
from tmsnets import catalog
from reference import brute_d2


@pytest.mark.parametrize("entry", catalog.load(), ids=lambda e: f"m{e['m']}-s{e['s']}")
def test_every_entry_verifies(entry):
    t, d2 = catalog.verify(entry)
    assert t == 0
    if entry["m"] <= 10:
        assert brute_d2(catalog.entry_points(entry), entry["m"])[0] == d2
    assert entry["method"] and "date" in entry


def test_catalog_is_at_least_the_published_values():
    # docs/conventions.md: Part II gives 2^m for odd m; for even m the best of the seed's matrices and Part II.
    for m in range(2, 21):
        e = catalog.best(m)
        published = max(tn.construction("new", m).d2(), tn.construction("gk08", m).d2())
        assert e["d2"] >= published, m


def test_a_wrong_entry_is_caught():
    e = dict(catalog.best(6))
    e["d2"] += 1
    with pytest.raises(ValueError):
        catalog.verify(e)


def test_best_cli_json():
    for m in (4, 9):
        r = subprocess.run([sys.executable, "-m", "tmsnets", "best", "--m", str(m), "--json"], capture_output=True,
                           text=True)
        assert r.returncode == 0, r.stderr
        d = json.loads(r.stdout)
        assert d["m"] == m and d["t"] == 0
        if "matrices" in d:
            pts = tn.digital_net(d["matrices"], m)
        else:
            pts = np.stack([np.arange(2**m), d["y"]], axis=1)
        assert tn.min_distance2(pts, m) == d["d2"]
    r = subprocess.run([sys.executable, "-m", "tmsnets", "best", "--m", "40", "--json"], capture_output=True, text=True)
    assert r.returncode != 0 and r.stderr.startswith("tmsnets: error")


def test_records_table_and_optimality_proofs():
    from tmsnets.paper import tables

    # m = 6: the complete permutation search at floor 54 found nothing, and the catalog holds 53.
    assert "optimal over all (0,m,2)-nets" in tables.optimality(6, 2, 53)
    assert tables.optimality(6, 2, 52) == ""  # 52 is not the maximum
    assert tables.optimality(7, 2, 130) == ""  # no complete search at m = 7
    assert "matrix nets" in tables.optimality(5, 3, 82)
    rec = tables.records(7)
    assert [r["m"] for r in rec["s2"]] == list(range(2, 8))
    for r in rec["s2"]:
        assert r["best"] >= r["published"]  # the catalog never falls below the published constructions
    md = tables.records_markdown(rec)
    assert "| 6 |" in md and "53 (0.717)" in md


def test_results_are_package_data():
    """The committed results live inside the package (shipped in the wheel by pyproject's include), so an
    installed tmsnets finds them: the m = 7 search the paper reads, and every catalog entry's source."""
    import tmsnets
    from tmsnets import results

    pkg = Path(tmsnets.__file__).resolve().parent
    assert results.DIR.parent == pkg
    assert results.load("matrix-t0-m7.json")["complete"]
    for e in catalog.load():
        if e.get("source"):
            assert (pkg / e["source"]).is_file(), e["source"]


def test_the_m8_matrix_search_result_rechecks():
    """results/matrix-t0-m8.json (the complete t = 0 search, floor 208): a sample of its optima
    recomputed by the kernels (t by counting every elementary interval, d2 by the grid), none repeated."""
    import random

    from tmsnets import results

    r = results.load("matrix-t0-m8.json")
    assert r["complete"] and r["d2"] == 208 and r["count"] == len(r["matrices"])
    assert len({tuple(c) for c in r["matrices"]}) == len(r["matrices"])
    for c2 in random.Random(8).sample(r["matrices"], 12):
        pts = tn.digital_net([tn.anti_identity(8), c2], 8)
        assert tn.t_value(pts, 8) == 0
        assert tn.min_distance2(pts, 8) == 208
