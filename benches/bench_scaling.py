#!/usr/bin/env python
"""One thread against two for every search and annealer: the same fixed work (a whole exhaustive
search, or a fixed number of moves per chain) timed with --threads 1 and --threads 2.

    python benches/bench_scaling.py [--repeats 2] [--quick] [--only TEXT,...] [--out FILE]

Each run is a fresh `tmsnets` subprocess; wall seconds are the search's own when it reports them,
else the subprocess's. Runs alternate 1, 2, 1, 2, ... so that a change of load hits both alike; the
best of the repeats is reported. The result of each pair is compared (same d2 / same final state), so
a speed-up that changed the answer would fail here.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from report import emit

CLI = [sys.executable, "-m", "tmsnets"]


def cases(quick: bool):
    moves = 300_000 if quick else 20_000_000
    yield "matrix t=0, m = 7", ["search", "matrix", "--m", "7", "--no-progress", "--json"]
    yield "matrix t=0 any t, m = 6", ["search", "matrix", "--m", "6", "--any-t", "--floor", "1", "--no-progress", "--json"]
    yield "restricted, m = 10", ["search", "restricted", "--m", "10", "--no-progress", "--json"]
    yield "matrix3 (0,m,3), m = 6", ["search", "matrix3", "--m", "6", "--no-progress", "--json"]
    yield "permutation, m = 5, floor 26", ["search", "permutation", "--m", "5", "--floor", "26", "--no-progress", "--json"]
    yield (f"improve (swaps), m = 12, 2 chains × {moves}",
           ["improve", "--m", "12", "--moves", str(moves), "--chains", "2", "--seed", "1", "--no-progress", "--json",
            "-o", "{tmp}/improve.json", "--force"])
    yield (f"improve3 (flips), m = 10, 2 chains × {moves // 40}",
           ["improve3", "--m", "10", "--moves", str(moves // 40), "--chains", "2", "--seed", "1", "--no-progress",
            "--json", "-o", "{tmp}/improve3.json"])
    yield (f"sequence build, m = 12, 2 sets × {moves // 2}",
           ["sequence", "build", "--m", "12", "--moves", str(moves // 2), "--sets", "2", "--seed", "1", "--json",
            "-o", "{tmp}/seq.npy"])


def answer(out: dict):
    """What must not depend on the thread count."""
    if "results" in out:  # sequence build
        return [r["s"] for r in out["results"]]
    keys = ("d2", "count", "best", "optima", "y", "z", "nets")
    return {k: out[k] for k in keys if k in out}


def run(args, threads, tmp):
    args = [a.replace("{tmp}", tmp) for a in args]
    t = time.perf_counter()
    r = subprocess.run([*CLI, *args, "--threads", str(threads)], capture_output=True, text=True)
    wall = time.perf_counter() - t
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed: {r.stderr.strip()[-400:]}")
    out = json.loads(r.stdout)
    seconds = out.get("stats", {}).get("seconds") or out.get("seconds") or wall
    return float(seconds), answer(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=None, help="append the Markdown section to this file")
    ap.add_argument("--only", default=None, help="run only the cases whose label contains this text (comma-separated)")
    a = ap.parse_args()
    load = open("/proc/loadavg").read().split()[:3]
    lines = [f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, load before {' '.join(load)}. "
             f"Command: `python benches/bench_scaling.py --repeats {a.repeats}{' --quick' if a.quick else ''}`.", "",
             "| work | 1 thread (s) | 2 threads (s) | speed-up | same answer |", "|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for label, args in cases(a.quick):
            if a.only and not any(w in label for w in a.only.split(",")):
                continue
            t1 = t2 = float("inf")
            answers = set()
            for _ in range(a.repeats):
                s1, r1 = run(args, 1, tmp)
                s2, r2 = run(args, 2, tmp)
                t1, t2 = min(t1, s1), min(t2, s2)
                answers.add(json.dumps(r1, sort_keys=True))
                answers.add(json.dumps(r2, sort_keys=True))
            lines.append(f"| {label} | {t1:.2f} | {t2:.2f} | {t1 / t2:.2f}× | {'yes' if len(answers) == 1 else 'NO'} |")
            print(lines[-1], file=sys.stderr, flush=True)
    lines.append(f"\nload after: {' '.join(open('/proc/loadavg').read().split()[:3])}")
    text = "\n".join(lines) + "\n"
    emit(text, a.out)


if __name__ == "__main__":
    main()
