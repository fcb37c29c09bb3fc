#!/usr/bin/env python
"""Throughput of the annealers (moves/s, energy evaluations/s) against recomputing the energy from scratch.

    python benches/bench_anneal.py [--seconds 3] [--out BENCHMARKS.md]

Annealers: `_core.Annealer` (net-preserving swaps, s = 2; also with 20 % nested digit flips) and
`_core.FlipAnnealer` (nested digit flips, s = 3), each started from the catalog's net. One move evaluates one energy change: the pairs of the
moved points closer than the target, found on the one-point-per-cell grid. The peers evaluate the same
quantity a move needs without the incremental bookkeeping: the squared toroidal minimum distance of the
whole net, by `scipy.spatial.cKDTree` (periodic `boxsize`, `query(k=2)`) and by `tmsnets.min_distance2`.
The ratio column is incremental evaluations per second over the peer's evaluations per second. Every
kernel runs round-robin on one thread; the load of the machine goes into the report.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import time

import numpy as np
from scipy.spatial import cKDTree

import tmsnets as tn
from tmsnets import _core, catalog
from report import emit


def rate(fn, seconds):
    """Calls of fn per second over about `seconds` (at least 3 calls)."""
    k, t0 = 0, time.perf_counter()
    while k < 3 or time.perf_counter() - t0 < seconds:
        fn()
        k += 1
    return k / (time.perf_counter() - t0)


def ckdtree_d2(pts, m):
    tree = cKDTree(pts.astype(np.float64), boxsize=float(2**m))
    d, _ = tree.query(pts, k=2)
    return int(round(float(d[:, 1].min()) ** 2))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="time per measurement")
    ap.add_argument("--out", default=None, help="append the Markdown section to this file")
    args = ap.parse_args(argv)
    _core.set_num_threads(1)
    rows = []
    cases = [("swap (anneal.rs)", 2, m, dict()) for m in (10, 14)]
    cases += [("swap + 20 % flips (anneal.rs)", 2, m, dict(flip=0.2)) for m in (10, 14)]
    cases += [("flips (flip.rs)", 3, m, dict()) for m in (8, 10, 12, 14)]
    cases += [("flips, target gap 0.001 (flip.rs)", 3, m, dict(gap=0.001)) for m in (12, 14)]
    for name, s, m, kw in cases:
        # From the catalog's net: a realistic state (few improvements left, so few O(n) rebuilds).
        pts = catalog.entry_points(catalog.best(m, s)).astype(np.uint32)
        pts = pts[np.argsort(pts[:, 0])]
        if s == 2:
            ann = _core.Annealer(m, pts[:, 1].tolist(), seed=1, chains=1, **kw)
        else:
            ann = _core.FlipAnnealer(m, 3, pts.ravel().tolist(), seed=1, chains=1, **kw)
        ann.run(20_000)  # past the start: a target above the start net's d2
        batch = 20_000
        m0, t0 = ann.moves, time.perf_counter()
        mv0 = getattr(ann, "moved", 0)
        while time.perf_counter() - t0 < args.seconds:
            ann.run(batch)
        dt = time.perf_counter() - t0
        moves = (ann.moves - m0) / dt
        moved = (getattr(ann, "moved", 0) - mv0) / dt if s == 3 else None
        assert ckdtree_d2(pts, m) == tn.min_distance2(pts, m)
        kd = rate(lambda: ckdtree_d2(pts, m), args.seconds / 3)
        tm = rate(lambda: tn.min_distance2(pts, m), args.seconds / 3)
        rows.append((name, s, m, moves, moved, kd, tm))
        print(name, s, m, f"{moves:.3g}", moved and f"{moved:.3g}", f"{kd:.3g}", f"{tm:.3g}", file=sys.stderr)
    load = open("/proc/loadavg").read().split()[:3] if os.path.exists("/proc/loadavg") else []
    out = ["", "## Annealer throughput (`benches/bench_anneal.py`)", "",
           f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.processor() or platform.machine()}, "
           f"1 thread, load average {' '.join(load)} (2 cores shared with other jobs: absolute rates are low, the "
           f"ratios hold). Command: `python benches/bench_anneal.py --seconds {args.seconds:g}`.", "",
           "A move evaluates one energy change (the pairs of its moved points below the target). The peers "
           "compute the whole net's toroidal d2 once, which is what a move costs without incremental "
           "bookkeeping.", "",
           "| annealer | s | m | moves = energy evaluations / s | moved points / s | cKDTree d2 / s | "
           "tmsnets d2 / s | ratio to cKDTree | ratio to tmsnets |", "|---|---|---|---|---|---|---|---|---|"]
    for name, s, m, moves, moved, kd, tm in rows:
        out.append(f"| {name} | {s} | {m} | {moves:.3g} | {'' if moved is None else f'{moved:.3g}'} | {kd:.3g} | "
                   f"{tm:.3g} | {moves / kd:.3g} | {moves / tm:.3g} |")
    text = "\n".join(out) + "\n"
    emit(text, args.out)


if __name__ == "__main__":
    main()
