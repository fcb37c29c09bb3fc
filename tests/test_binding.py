"""The binding layer itself (crates/tmsnets-py): core errors arrive as Python exceptions with the
core's message, long calls release the GIL (another Python thread runs meanwhile) and stop on a
StopToken set from another thread, integer arrays of any width are read without a Python-side copy,
and the search results are objects with named fields that survive pickling (Dask)."""
import pickle
import threading
import time
import tracemalloc

import numpy as np
import pytest

import tmsnets as tn
from tmsnets import _core
from reference import brute_d2

DTYPES = [np.uint8, np.uint16, np.uint32, np.uint64, np.int8, np.int16, np.int32, np.int64]


@pytest.mark.parametrize("call, message", [
    (lambda: _core.Search("matrix", 0), "m must be in 1..=32"),
    (lambda: _core.Search("matrix", 16), "m ≤ 15"),
    (lambda: _core.Search("nope", 4), "unknown search kind 'nope'"),
    (lambda: _core.Search("matrix", 5, "sideways"), "unknown matrix search space 'sideways'"),
    (lambda: _core.Search("matrix", 6, "restricted"), "needs the inner matrix"),
    (lambda: _core.Search("permutation", 11), "1 ≤ m ≤ 10"),
    (lambda: _core.Search("matrix", 4).run([[99]], 1), "[99] is not a valid shard prefix"),
    (lambda: _core.min_distance2(np.array([[0, 16], [1, 1]], dtype=np.int64), 4), "coordinate 16 is off the 2^4 grid"),
    (lambda: _core.min_distance2(np.array([[0, -1], [1, 1]], dtype=np.int32), 4), "coordinate -1 is off the 2^4 grid"),
    (lambda: _core.min_distance2(np.zeros(4, dtype=np.uint32), 4), "points must be a 2-D integer numpy array"),
    (lambda: _core.min_distance2(np.zeros((4, 2)), 4), "dtype float64"),
    (lambda: _core.point_set_t(np.array([[0, 0], [1, 2**40]], dtype=np.uint64), 1), "off the 2^1 grid"),
    (lambda: _core.construction("sobol", 4, 0), "sobol is available for s = 1..=21201"),
    (lambda: _core.sobol_direction_columns(2, 1, [1, 4], 5), "must be odd"),
    (lambda: _core.digital_t([[1, 2]], 3), "matrix 1"),
])
def test_core_errors_are_value_errors_with_the_message(call, message):
    with pytest.raises(ValueError) as e:
        call()
    assert message in str(e.value)


def _long_search():
    """m = 8 shards at floor 1: nothing is pruned by distance, minutes of work (the searches keep
    getting faster, so a size that once took seconds may now finish before the test looks)."""
    s = _core.Search("matrix", 8)
    return s, s.shards(2)[:64]


def test_the_gil_is_released_during_a_long_search():
    s, shards = _long_search()
    token = _core.StopToken()
    out = {}
    worker = threading.Thread(target=lambda: out.setdefault("r", s.run(shards, 1, token)))
    worker.start()
    ticks, start = 0, time.time()
    while worker.is_alive() and time.time() - start < 0.5:  # runs only if the search does not hold the GIL
        ticks += 1
        time.sleep(0.001)
    still_running = worker.is_alive()
    token.stop()
    worker.join(timeout=30)
    assert still_running, "the search ended within 0.5 s: the test needs a longer one"
    assert ticks > 50, f"the main thread ran only {ticks} times in 0.5 s of search"
    # what finished before the stop is still right
    for o in out["r"]:
        if o.complete and o.best is not None:
            assert all(tn.min_distance2(tn.digital_net([tn.anti_identity(8), c], 8), 8) == o.best for c in o.optima)


def test_a_stop_token_set_from_another_thread_ends_the_shards():
    s, shards = _long_search()
    token = _core.StopToken()
    out = {}
    worker = threading.Thread(target=lambda: out.setdefault("r", s.run(shards, 1, token)))
    start = time.time()
    worker.start()
    time.sleep(0.3)
    assert not token.stopped
    token.stop()
    worker.join(timeout=30)
    assert not worker.is_alive() and time.time() - start < 30
    assert token.stopped and not all(o.complete for o in out["r"])
    # A new token is independent of the stopped one: shards run to completion under it.
    small = _core.Search("matrix", 4)
    assert all(o.complete for o in small.run(small.shards(1), 1, _core.StopToken()))


def test_shard_outcomes_have_named_fields_and_pickle():
    s = _core.Search("permutation", 4)
    r = s.run(s.shards(1), 13)
    assert [o.best for o in r if o.best is not None] and all(o.complete for o in r)
    o = next(o for o in r if o.best is not None)
    assert o.best == 13 and o.nodes > 0 and o.leaves == len(o.optima) >= 1
    for y in o.optima:
        assert brute_d2(np.stack([np.arange(16), y], axis=1), 4)[0] == 13
    back = pickle.loads(pickle.dumps(o))
    assert (back.best, back.optima, back.nodes, back.pruned, back.leaves, back.complete) == \
        (o.best, o.optima, o.nodes, o.pruned, o.leaves, o.complete)
    assert "best=13" in repr(o) and "complete=True" in repr(o)


@pytest.mark.parametrize("dtype", DTYPES)
def test_every_integer_width_gives_the_uint32_answer(dtype):
    m = 6 if np.iinfo(dtype).max < 2**10 else 10
    pts = tn.construction("new", m).points()
    a = pts.astype(dtype)
    assert tn.min_distance(a, m) == tn.min_distance(pts, m)
    assert tn.t_value(a, m) == tn.t_value(pts, m) == 0
    # Strided and Fortran-ordered views read the same points.
    assert tn.min_distance2(np.asfortranarray(a), m) == tn.min_distance2(pts, m)
    assert tn.min_distance2(a[:, ::-1], m) == tn.min_distance2(pts[:, ::-1], m)
    assert (tn.randomize.cranley_patterson(a, m, seed=1) == tn.randomize.cranley_patterson(pts, m, seed=1)).all()
    assert (tn.randomize.owen_scramble(a, m, 3) == tn.randomize.owen_scramble(pts, m, 3)).all()


def test_int64_points_are_not_copied_on_the_python_side():
    m = 16
    pts = tn.construction("new", m).points().astype(np.int64)
    want = tn.min_distance2(pts.astype(np.uint32), m)
    tracemalloc.start()
    try:
        got = tn.min_distance2(pts, m)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert got == want
    # A conversion (the old min/max pass and astype) would allocate at least n·s·4 bytes here.
    assert peak < pts.size * 4 // 8, f"{peak} bytes allocated by Python while measuring {pts.nbytes} bytes of points"


def test_type_stubs_cover_the_core():
    """python/tmsnets/_core.pyi names every public function and class of the compiled core, and nothing else."""
    import ast
    from pathlib import Path

    import tmsnets
    from tmsnets import _core

    tree = ast.parse((Path(tmsnets.__file__).parent / "_core.pyi").read_text())
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert stubbed == public, (sorted(public - stubbed), sorted(stubbed - public))


def _annealers():
    """One constructor per annealer class, from a small valid start."""
    pts = tn.construction("gk08", 4).points()
    return {
        "Annealer": lambda **kw: _core.Annealer(4, pts[:, 1].tolist(), **kw),
        "FlipAnnealer": lambda **kw: _core.FlipAnnealer(4, 2, pts.ravel().tolist(), **kw),
        "SequenceOptimizer": lambda **kw: _core.SequenceOptimizer(4, **kw),
    }


@pytest.mark.parametrize("name", ["Annealer", "FlipAnnealer", "SequenceOptimizer"])
def test_annealer_options_are_keywords(name):
    """The annealers' options: None is the core's default, an unknown keyword a TypeError, a bad value a
    ValueError with the reason."""
    make = _annealers()[name]
    assert make(t_hi=None, cycle=None).params == make().params
    given = make(cycle=77, focus=0.5).params
    assert 77 in given and 0.5 in given and given != make().params
    with pytest.raises(TypeError, match="unexpected keyword argument 'cycles'"):
        make(cycles=10)
    with pytest.raises(TypeError, match="cycle"):
        make(cycle="many")
    with pytest.raises(ValueError, match="focus in \\[0, 1\\]"):
        make(focus=2.0)
