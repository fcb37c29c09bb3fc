#!/usr/bin/env python
"""Benchmark of the proofs about (0,2)-sequences, in one run.

    python benches/bench_sequence_bound.py [--scan-up-to 16] [--levels 20] [--out FILE]

1. The forced pairing of every level L (`tmsnets sequence space`): every pairing of the new points
   of a 2^L-point (0,2)-sequence with the old ones, found by walking the y digits (what the command
   runs) against the obviously-correct scan of every candidate pair, same answers checked; wall
   time per level, the ratio, and the growth per level.
2. The upper bounds of `tmsnets sequence bound` quoted in the README: time, nodes, shards.
Prints a Markdown section (for BENCHMARKS.md); `--out` also writes it to a file.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time

from tmsnets import _core
from tmsnets.search import driver
from report import emit, log

PROOFS = [(4, "0.8", 5), (4, "0.75", 7), (5, "0.7", 6), (6, "0.7", 6)]


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=int, default=20)
    ap.add_argument("--scan-up-to", type=int, default=16, help="the scan is O(n^2): stop it at this level")
    ap.add_argument("--out", help="append the Markdown section to this file")
    a = ap.parse_args()
    lines = [f"`python benches/bench_sequence_bound.py --levels {a.levels} --scan-up-to {a.scan_up_to}` on "
             f"{platform.machine()}, {os.cpu_count()} CPUs, load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} at the start.", "",
             "| level L | new points | w_L | digit walk, s | scan of every pair, s | scan / walk | walk: growth per level |",
             "|---|---|---|---|---|---|---|"]
    prev = None
    for level in range(2, a.levels + 1):
        walk, tw = timed(lambda: _core.sequence_pairings(level, 4))
        assert len(walk) == 1, f"level {level}: {len(walk)} pairings"
        w = walk[0][0]
        scan_cell = ratio = ""
        if level <= a.scan_up_to:
            scan, ts = timed(lambda: _core.sequence_pairings(level, 4, scan=True))
            assert scan == walk, f"level {level}: the scan and the walk disagree"
            scan_cell, ratio = f"{ts:.4f}", f"{ts / max(tw, 1e-9):.1f}×"
        growth = f"{tw / prev:.1f}×" if prev and prev > 1e-3 else ""
        prev = tw
        lines.append(f"| {level} | {1 << (level - 1)} | {w} | {tw:.4f} | {scan_cell} | {ratio} | {growth} |")
        log(lines[-1])
    lines += ["", "| proof | nodes | pruned | shards | wall s | threads |", "|---|---|---|---|---|---|"]
    for m, r, cells in PROOFS:
        spec = driver.SearchSpec(kind="sequence-bound", m=m, target=r, cells=cells, floor=1, depth=12, batch=8)
        res, t = timed(lambda: driver.run(spec, progress=False))
        assert res["proved"], (m, r, cells)
        st = res["stats"]
        lines.append(f"| no 2^{m}-point sequence has every r_k ≥ {r} (cells {cells}) | {st['nodes']} | {st['pruned']} | "
                     f"{st['shards']} | {t:.2f} | {st['threads']} |")
        log(lines[-1])
    text = "\n".join(lines) + "\n"
    emit(text, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
