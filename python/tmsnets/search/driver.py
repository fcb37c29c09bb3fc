"""The search driver: shards, progress, checkpoints, Ctrl-C, deterministic merge, Dask.

A search tree is cut into shards (disjoint prefixes, enumerated in a fixed order). Shards run in
batches of a fixed size, each batch in parallel on all cores (rayon, in the Rust core; two batches in
flight, so no core waits for a batch's last shard) or as tasks on Dask workers. Pruning never drops a
candidate whose d2 reaches the floor (the t = 0 matrix search skips one net of each axis-swap pair but
reports it with the other), so the answer — the largest d2 and every optimum — is the same for any
number of threads or machines and any batch order; only the
node counts depend on how early good floors are found.

After each batch the checkpoint is written atomically (temporary file + rename), so a search killed
at any moment, even with kill -9, resumes from the last checkpoint without losing or counting twice
any shard. Ctrl-C asks the running shards to stop, keeps the ones that finished and saves.
"""
from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FuturesTimeout
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .. import _core, verify

KINDS = ("matrix", "permutation", "matrix3", "sequence-bound")
SPACES = ("t0", "any-t", "restricted")


@dataclass(frozen=True)
class SearchSpec:
    """What is searched; two runs with the same spec give the same answer."""

    kind: str  # "matrix", "permutation" or "matrix3" (the 3-D search: C1 = J; C2, C3 with t = 0)
    m: int
    space: str = "t0"  # matrix searches: "t0", "any-t", "restricted"
    inner: tuple[int, ...] | None = None  # restricted: C^(m-2) columns
    floor: int = 1  # only nets with d2 >= floor are kept (a floor above the maximum finds nothing)
    depth: int = 2  # shard prefix length
    batch: int = 64  # shards per batch
    target: str | None = None  # sequence-bound: the r every prefix must reach (a decimal string)
    cells: int | None = None  # sequence-bound: cell depth of the relaxation (cells of side 2^-cells)

    def validate(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown search kind '{self.kind}' ({', '.join(KINDS)})")
        if self.kind == "matrix" and self.space not in SPACES:
            raise ValueError(f"unknown matrix search space '{self.space}' ({', '.join(SPACES)})")
        if self.floor < 1:
            raise ValueError(f"the floor must be at least 1, got {self.floor}")
        if self.batch < 1 or self.depth < 0:
            raise ValueError("batch must be >= 1 and depth >= 0")


def core_search(spec: SearchSpec):
    """The core's search object for a spec (one binding for every kind: `_core.Search`)."""
    inner = list(spec.inner) if spec.inner else None
    return _core.Search(spec.kind, spec.m, spec.space if spec.kind == "matrix" else "t0", inner,
                        spec.target, spec.cells)


def shards(spec: SearchSpec) -> list[list[int]]:
    return core_search(spec).shards(spec.depth)


def run_batch(spec: SearchSpec, prefixes: list[list[int]], floor: int, stop=None) -> list:
    """Run shards (in parallel in this process, until `stop`, a `_core.StopToken`, is set); one
    `_core.ShardOutcome` (best, optima, nodes, pruned, leaves, complete) per shard."""
    return core_search(spec).run(prefixes, floor, stop)


def _run_batch_task(spec_dict: dict, prefixes: list[list[int]], floor: int) -> list:
    """A Dask task: runs on a worker with tmsnets installed."""
    d = dict(spec_dict)
    if d.get("inner") is not None:
        d["inner"] = tuple(d["inner"])
    return run_batch(SearchSpec(**d), prefixes, floor)


@dataclass
class SearchState:
    """What a checkpoint holds: which shards are done and what they found."""

    spec: dict
    total: int
    done: list[bool]
    best: int | None = None
    optima: list[list[int]] = field(default_factory=list)
    nodes: int = 0
    pruned: int = 0
    leaves: int = 0
    seconds: float = 0.0

    def add(self, index: int, result) -> None:
        """Count a finished shard (a `_core.ShardOutcome`); incomplete ones stay to do."""
        if not result.complete or self.done[index]:
            return
        self.done[index] = True
        self.nodes += result.nodes
        self.pruned += result.pruned
        self.leaves += result.leaves
        best = result.best
        if best is None:
            return
        if self.best is None or best > self.best:
            self.best, self.optima = best, [list(o) for o in result.optima]
        elif best == self.best:
            self.optima.extend(list(o) for o in result.optima)

    @property
    def n_done(self) -> int:
        return sum(self.done)

    def to_json(self) -> dict:
        # Done shards as index ranges [start, end) to keep the file small.
        ranges, start = [], None
        for i, d in enumerate(self.done + [False]):
            if d and start is None:
                start = i
            elif not d and start is not None:
                ranges.append([start, i])
                start = None
        return {
            "version": 1, "spec": self.spec, "total": self.total, "done": ranges, "best": self.best,
            "optima": self.optima, "nodes": self.nodes, "pruned": self.pruned, "leaves": self.leaves,
            "seconds": self.seconds,
        }

    @classmethod
    def from_json(cls, data: dict) -> "SearchState":
        done = [False] * data["total"]
        for a, b in data["done"]:
            done[a:b] = [True] * (b - a)
        return cls(spec=data["spec"], total=data["total"], done=done, best=data["best"], optima=data["optima"],
                   nodes=data["nodes"], pruned=data["pruned"], leaves=data["leaves"], seconds=data["seconds"])


def write_atomic(path, data: str | bytes) -> None:
    """Write a file whole or not at all (a checkpoint must survive a kill mid-write): a temporary
    file beside it, flushed to disk, then renamed over it."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def save_checkpoint(path: Path, state: SearchState) -> None:
    write_atomic(path, json.dumps(state.to_json()))


def load_checkpoint(path: Path, spec: SearchSpec, total: int) -> SearchState:
    try:
        data = json.loads(path.read_text())
        state = SearchState.from_json(data)
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise ValueError(f"cannot resume from checkpoint {path}: {e}") from None
    if state.spec != _spec_json(spec) or state.total != total:
        raise ValueError(f"checkpoint {path} belongs to another search ({state.spec}); remove it or drop --resume")
    return state


def _spec_json(spec: SearchSpec) -> dict:
    d = asdict(spec)
    d["inner"] = list(spec.inner) if spec.inner else None
    return d


class Progress:
    """A progress bar on stderr (tqdm) with nodes, pruned and the best so far."""

    def __init__(self, total: int, initial: int, enabled: bool):
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=initial, unit="shard", file=sys.stderr, dynamic_ncols=True,
                            smoothing=0.1)

    def update(self, n: int, state: SearchState) -> None:
        if self.bar is not None:
            self.bar.set_postfix(best=state.best, nodes=f"{state.nodes:.3g}", pruned=f"{state.pruned:.3g}",
                                 refresh=False)
            self.bar.update(n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


class Interrupted(Exception):
    """Ctrl-C: the state was saved; the search can be resumed."""

    def __init__(self, state: SearchState, checkpoint: Path | None):
        self.state, self.checkpoint = state, checkpoint
        where = f"; resume with --resume --checkpoint {checkpoint}" if checkpoint else " (no checkpoint was given)"
        super().__init__(f"interrupted after {state.n_done} of {state.total} shards{where}")


class TerminateAsInterrupt:
    """Inside: `kill` (SIGTERM) takes the Ctrl-C path, so a long run checkpoints and stops rather than
    dying. The current SIGINT handler runs (the driver's stop flag, or Python's KeyboardInterrupt); when
    SIGINT is ignored, as in a shell's background job, KeyboardInterrupt is raised directly."""

    def __init__(self):
        self._old = None

    @staticmethod
    def _handler(signum, frame):
        h = signal.getsignal(signal.SIGINT)
        if callable(h):
            h(signal.SIGINT, frame)
        else:
            raise KeyboardInterrupt

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGTERM, self._handler)
        return self

    def __exit__(self, *exc):
        if self._old is not None:
            signal.signal(signal.SIGTERM, self._old)
        return False


class StopOnSigint:
    """While active, Ctrl-C sets `token` (a `_core.StopToken` that the core's running calls were
    given) instead of raising in the middle of a checkpoint; the driver then saves and raises
    Interrupted. A second Ctrl-C aborts at once."""

    def __init__(self):
        self.requested = False
        self.token = _core.StopToken()
        self._old = None

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        self.token.stop()

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handler)
        self._term = TerminateAsInterrupt().__enter__()
        return self

    def __exit__(self, *exc):
        self._term.__exit__(*exc)
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
        return False


def call_in_thread(fn, *args):
    """Run fn in a thread and wait in short steps, so that the main thread can take Ctrl-C."""
    box = {}

    def target():
        try:
            box["value"] = fn(*args)
        except BaseException as e:  # re-raised in the main thread
            box["error"] = e

    t = threading.Thread(target=target, daemon=True)
    t.start()
    while t.is_alive():
        t.join(0.1)
    if "error" in box:
        raise box["error"]
    return box["value"]


def run(spec: SearchSpec, *, checkpoint: str | Path | None = None, resume: bool = False, dask: str | None = None,
        progress: bool = True) -> dict:
    """Run a search to the end (or to Ctrl-C, raising Interrupted after saving) and return its result."""
    spec.validate()
    plan = shards(spec)
    total = len(plan)
    ckpt = Path(checkpoint) if checkpoint else None
    if resume:
        if ckpt is None or not ckpt.exists():
            raise ValueError("--resume needs an existing --checkpoint FILE")
        state = load_checkpoint(ckpt, spec, total)
    else:
        state = SearchState(spec=_spec_json(spec), total=total, done=[False] * total)
    bar = Progress(total, state.n_done, progress)
    start = time.time() - state.seconds
    todo = [i for i in range(total) if not state.done[i]]
    batches = [todo[i:i + spec.batch] for i in range(0, len(todo), spec.batch)]
    try:
        with StopOnSigint() as sigint:
            if dask:
                _run_dask(spec, plan, batches, state, dask, ckpt, bar, start, sigint)
            else:
                _run_local(spec, plan, batches, state, ckpt, bar, start, sigint)
    finally:
        bar.close()
    state.seconds = time.time() - start
    if ckpt:
        save_checkpoint(ckpt, state)
    return finish(spec, state)


def _record(batch, results, state, ckpt, bar, start):
    """Count a finished batch, write the checkpoint, move the progress bar."""
    for i, r in zip(batch, results):
        state.add(i, r)
    state.seconds = time.time() - start
    if ckpt:
        save_checkpoint(ckpt, state)
    bar.update(sum(1 for i in batch if state.done[i]), state)


def _run_local(spec, plan, batches, state, ckpt, bar, start, sigint):
    """Two batches in flight, so that the core left idle by a batch's last shard already works on the
    next one. Batch j ≥ 2 is given the best after batches 0..j-2 (it is submitted once batch j-2 is
    added; batch 1 waits for batch 0), never whatever happens to have finished: node counts stay a
    function of the input."""
    in_flight = []  # (batch, future), oldest first

    def collect():
        batch, future = in_flight.pop(0)
        while True:  # wait in short steps so that the main thread can take Ctrl-C
            try:
                results = future.result(timeout=0.1)
                break
            except FuturesTimeout:
                continue
        _record(batch, results, state, ckpt, bar, start)

    with ThreadPoolExecutor(max_workers=2) as pool:
        try:
            for j, batch in enumerate(batches):
                if len(in_flight) == 2 or j == 1:  # the first batch alone: its best is the next floors' start
                    collect()
                if sigint.requested:
                    break
                floor = max(spec.floor, state.best or 0)
                in_flight.append((batch, pool.submit(run_batch, spec, [plan[i] for i in batch], floor, sigint.token)))
            while in_flight:
                collect()
        finally:
            if in_flight:  # an error: stop the running batch before leaving
                sigint.token.stop()
    if sigint.requested:
        raise Interrupted(state, ckpt)


def _run_dask(spec, plan, batches, state, address, ckpt, bar, start, sigint):
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if address == "local":
        import dask

        # The nanny's MALLOC_TRIM_THRESHOLD_ slows numeric work here; one rayon thread per worker.
        dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None})
        os.environ["RAYON_NUM_THREADS"] = "1"
        cluster = LocalCluster(n_workers=os.cpu_count() or 2, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(address, timeout=30)
    spec_dict = _spec_json(spec)
    try:
        in_flight = max(2, 2 * len(client.scheduler_info().get("workers", {})))
        pending = list(batches)
        futures = {}

        def submit_next():
            if pending:
                b = pending.pop(0)
                floor = max(spec.floor, state.best or 0)
                f = client.submit(_run_batch_task, spec_dict, [plan[i] for i in b], floor, pure=False)
                futures[f] = b

        for _ in range(in_flight):
            submit_next()
        ac = as_completed(list(futures))
        for f in ac:
            b = futures.pop(f)
            _record(b, f.result(), state, ckpt, bar, start)
            if sigint.requested:
                for f in futures:
                    f.cancel()
                raise Interrupted(state, ckpt)
            before = len(futures)
            submit_next()
            if len(futures) > before:
                ac.add(next(reversed(futures)))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _sort_key(v):
    return tuple(v)


def finish(spec: SearchSpec, state: SearchState) -> dict:
    """The result object: optima deduplicated, sorted, re-checked by the core kernels."""
    if spec.kind == "sequence-bound":
        return _finish_bound(spec, state)
    optima = sorted({tuple(o) for o in state.optima}, key=_sort_key)
    if spec.kind == "permutation":
        expanded = set()
        for y in optima:
            expanded.update(tuple(v) for v in _core.permutation_orbit(spec.m, list(y)))
        optima = sorted(expanded)
    m = spec.m
    out = {
        "m": m, "s": 3 if spec.kind == "matrix3" else 2, "kind": spec.kind, "d2": state.best, "count": len(optima),
        "complete": state.n_done == state.total, "floor": spec.floor,
    }
    if spec.kind == "matrix":
        out["space"] = spec.space
        if spec.inner:
            out["inner"] = list(spec.inner)
    ts = []
    for o in optima:
        # Re-check every optimum independently of the search: t and d2 from the core kernels.
        if spec.kind in ("matrix", "matrix3"):
            # matrix3 optima are C2 columns followed by C3 columns.
            mats = [[1 << l for l in range(m)]] + [list(o[k:k + m]) for k in range(0, len(o), m)]
            t, d2 = verify.digital(mats, m)
        else:
            t, d2 = verify.permutation(o, m)
        must_t0 = spec.kind == "permutation" or spec.space != "any-t"
        if d2 != state.best or (must_t0 and t != 0):
            raise RuntimeError(f"search result failed its re-check: {o} has t={t}, d2={d2}, reported {state.best}")
        ts.append(t)
    if spec.kind == "matrix3":
        out["matrices"] = [[list(o[:m]), list(o[m:])] for o in optima]  # [C2, C3] per optimum
    else:
        out["matrices" if spec.kind == "matrix" else "nets"] = [list(o) for o in optima]
    out["t"] = ts
    out["stats"] = {"nodes": state.nodes, "pruned": state.pruned, "leaves": state.leaves, "shards": state.total,
                    "shards_done": state.n_done, "seconds": round(state.seconds, 3),
                    "threads": _core.num_threads()}
    return out


def _finish_bound(spec: SearchSpec, state: SearchState) -> dict:
    """The sequence bound: proved when every shard ran to its end without a leaf. A leaf is only a
    configuration the relaxation cannot refute; it is placed at its cell centres and measured."""
    complete = state.n_done == state.total
    out = {"m": spec.m, "kind": spec.kind, "target": spec.target, "cells": spec.cells, "complete": complete,
           "proved": complete and state.best is None}
    if state.optima:
        leaf = min(state.optima, key=_sort_key)  # the same leaf whatever the order shards finished in
        pts = np.array(core_search(spec).realize(leaf), dtype=np.uint32)
        s = _core.sequence_prefix_quality(pts)
        r = [float(v) * 3 ** 0.5 / 2 / 2.0 ** 64 for v in s]
        out["leaf"] = {"r": [round(v, 4) for v in r], "min_r": round(min(r), 4), "points": pts.tolist()}
    out["stats"] = {"nodes": state.nodes, "pruned": state.pruned, "leaves": state.leaves, "shards": state.total,
                    "shards_done": state.n_done, "seconds": round(state.seconds, 3), "threads": _core.num_threads()}
    return out
