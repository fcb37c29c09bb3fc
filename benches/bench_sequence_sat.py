#!/usr/bin/env python
"""Benchmark of the SAT proofs about (0,2)-sequences against the branch and bound, in one run.

    python benches/bench_sequence_sat.py [--bb-seconds 300] [--long] [--out FILE]

Both decide the same question on the same cells (is there a flip assignment whose every pair of
cells, read by its farthest points, is far enough apart?): `tmsnets sequence bound` by branch and
bound (one thread, a subprocess stopped after --bb-seconds; the time is its own, without the
interpreter's start), `tmsnets sequence sat` by CaDiCaL (building the clauses included), and the
same with `--lazy` (pairs added only when a model violates them: the pairs and clauses it needed).
Same answers are asserted where they finish; wall times, their ratio and the size of the clauses
are printed as a Markdown section (for BENCHMARKS.md). --long adds the proofs that take minutes.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time

from tmsnets.search import sat
from report import emit, log

QUICK = [(4, "0.8", 5), (4, "0.75", 7), (5, "0.7", 6), (6, "0.7", 6), (4, "0.72", 8), (5, "0.65", 8)]
LONG = [(4, "0.7", 9), (5, "0.62", 9), (6, "0.6", 8), (8, "0.5", 8)]


def branch_and_bound(m, r, cells, limit):
    cmd = [sys.executable, "-m", "tmsnets", "sequence", "bound", "--m", str(m), "--r", r, "--cells", str(cells),
           "--threads", "1", "--no-progress", "--json"]
    t = time.perf_counter()
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=limit, check=True).stdout
    except subprocess.TimeoutExpired:
        return None, time.perf_counter() - t
    res = json.loads(out)
    return res["proved"], res["stats"]["seconds"]  # the search's own time, not the interpreter's start


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bb-seconds", type=float, default=300)
    ap.add_argument("--long", action="store_true")
    ap.add_argument("--out", help="append the Markdown section to this file")
    a = ap.parse_args()
    lines = [f"`python benches/bench_sequence_sat.py --bb-seconds {a.bb_seconds:g}{' --long' if a.long else ''}` on "
             f"{platform.machine()}, {os.cpu_count()} CPUs, load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} at the start.", "",
             "| points | r | cells | variables | clauses | SAT | SAT s | branch and bound | B&B s | B&B / SAT "
             "| lazy: pairs | lazy: clauses | lazy s | lazy / SAT |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m, r, cells in QUICK + (LONG if a.long else []):
        res = sat.solve_sequence(m, r, cells)
        answer = {"unsat": "proved", "sat": "not refuted"}.get(res.status, "unknown")
        skip_bb = (m, r, cells) in LONG
        proved, tb = (None, float("nan")) if skip_bb else branch_and_bound(m, r, cells, a.bb_seconds)
        if proved is not None:
            assert proved == res.proved, (m, r, cells)
        bb = "not run" if skip_bb else (f"stopped at {a.bb_seconds:g} s" if proved is None else ("proved" if proved else "not refuted"))
        ratio = "" if skip_bb else (f"> {tb / res.seconds:.0f}×" if proved is None else f"{tb / res.seconds:.1f}×")
        lazy = sat.solve_sequence(m, r, cells, lazy=True)
        assert lazy.status == res.status, (m, r, cells)
        lines.append(f"| {2**m} | {r} | {cells} | {res.nvars} | {res.nclauses} | {answer} | {res.seconds:.2f} | {bb} | "
                     f"{'' if skip_bb else f'{tb:.2f}'} | {ratio} | {lazy.pairs[0]} of {lazy.pairs[1]} | {lazy.nclauses} | "
                     f"{lazy.seconds:.2f} | {lazy.seconds / res.seconds:.2f}× |")
        log(lines[-1])
    text = "\n".join(lines) + "\n"
    emit(text, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
