"""Benchmark the exhaustive searches: time and nodes per m, pruning against plain enumeration,
1 vs 2 threads, and how the cost grows with m. Writes a markdown section to stdout (or --out).

    python benches/bench_search.py [--quick] [--out FILE]

Plain enumeration = every candidate of the space evaluated (2^(m(m-1)) t = 0 matrices, the invertible
matrices for --any-t, all (2^m)! permutations, all 2^(2m^2) pairs (C2, C3) for matrix3); the ratio is
candidates / nodes visited. Each search starts from its default floor (the best known net's d2).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from report import emit

CLI = [sys.executable, "-m", "tmsnets", "search"]


def run(args, threads):
    t = time.perf_counter()
    r = subprocess.run([*CLI, *map(str, args), "--json", "--no-progress", "--threads", str(threads)],
                       capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t
    return json.loads(r.stdout), wall


def invertible_count(m):
    return math.prod(2**m - 2**k for k in range(m))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=None, help="append the Markdown section to this file")
    a = ap.parse_args()
    cases = [("matrix t=0", ["matrix", "--m", m], 2 ** (m * (m - 1))) for m in range(3, 7 if a.quick else 8)]
    cases += [("matrix t=0, floor 1", ["matrix", "--m", m, "--floor", 1], 2 ** (m * (m - 1))) for m in range(3, 7)]
    cases += [("matrix any t", ["matrix", "--m", m, "--any-t"], invertible_count(m)) for m in range(3, 7)]
    cases += [("restricted", ["restricted", "--m", m], None) for m in range(7, 10 if a.quick else 11)]
    cases += [("permutation", ["permutation", "--m", m], math.factorial(2**m)) for m in range(2, 5 if a.quick else 6)]
    cases += [("matrix3 (0,m,3)", ["matrix3", "--m", m], 2 ** (2 * m * m)) for m in range(2, 6 if a.quick else 7)]
    lines = [f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
             f"load before: {open('/proc/loadavg').read().split()[:3]}; {time.strftime('%Y-%m-%d')}",
             "", "| search | m | d2 | optima | nodes | candidates / nodes | s (2 threads) | s (1 thread) | speed-up |",
             "|---|---|---|---|---|---|---|---|---|"]
    for label, args, cands in cases:
        r2, w2 = run(args, 2)
        r1, w1 = run(args, 1) if r2["stats"]["seconds"] > 0.2 else (r2, w2)
        nodes = r2["stats"]["nodes"]
        ratio = f"{cands / nodes:.3g}" if cands else "—"
        s2, s1 = r2["stats"]["seconds"], r1["stats"]["seconds"]
        sp = f"{s1 / s2:.2f}" if r1 is not r2 and s2 > 0 else "—"
        lines.append(f"| {label} | {args[2]} | {r2['d2']} | {r2['count']} | {nodes} | {ratio} | {s2:.3f} | "
                     f"{s1:.3f} | {sp} |")
        print(lines[-1], file=sys.stderr)
    lines.append("")
    lines.append(f"load after: {open('/proc/loadavg').read().split()[:3]}")
    text = "\n".join(lines) + "\n"
    emit(text, a.out)


if __name__ == "__main__":
    main()
