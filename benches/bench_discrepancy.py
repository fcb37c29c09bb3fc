#!/usr/bin/env python
"""Benchmark of tmsnets.discrepancy against scipy.stats.qmc.discrepancy, measured in one run.

    python benches/bench_discrepancy.py [--quick] [--append BENCHMARKS.md]

1. n = 2^16, s = 2 (the paper's new construction, m = 16): each method, tmsnets against scipy
   (workers = all cores, as tmsnets uses), the ratio and the relative difference of the values.
2. n = 2^20, s = 2: each method (target: at most 2 s on 2 cores).
3. Growth: n = 2^10..2^20 (s = 2), the slope of log(time) against log(n); scipy's on 2^10..2^14.
4. s = 3 (the points of sobol(m, 3)): tmsnets for n = 2^10..2^18, scipy at 2^12 and 2^14.

Times are medians of a few repeats (one for scipy's slowest cases); the load (/proc/loadavg) is reported.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import shlex
import statistics
import sys
import time

import numpy as np
import scipy
from scipy.stats import qmc

import tmsnets as tn
from tmsnets.discrepancy import METHODS, discrepancies, discrepancy_direct
from report import log

HERE = os.path.dirname(os.path.abspath(__file__))


def timed(f, repeat, cpu=False):
    """Median wall time (and, if asked, median CPU time of all threads) of f() and its value."""
    ts, cs, v = [], [], None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        v = f()
        ts.append(time.perf_counter() - t)
        cs.append(time.process_time() - c)
    return (statistics.median(ts), statistics.median(cs), v) if cpu else (statistics.median(ts), v)


def load():
    try:
        return open("/proc/loadavg").read().split()[0]
    except OSError:
        return "?"


def net(name, m, s=2):
    pts = tn.construction(name, m, s).points()
    return pts, pts / 2.0**m


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller sizes (a smoke run)")
    ap.add_argument("--append", default=None, help="append the markdown section to this file")
    args = ap.parse_args(argv)
    big, mid, s3max = (16, 12, 12) if args.quick else (20, 16, 18)
    out = []
    out.append(f"\n## L2 discrepancies: tmsnets.discrepancy against scipy.stats.qmc.discrepancy ({datetime.date.today()})\n")
    out.append(f"`{shlex.join(['python', 'benches/bench_discrepancy.py', *(argv if argv is not None else sys.argv[1:])])}`; "
               f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, scipy {scipy.__version__}, "
               f"load average at start {load()} (the machine is shared: times are under that load).\n")

    # 1. 2^mid points against scipy.
    pts, x = net("new", mid)
    out.append(f"\n### n = 2^{mid}, s = 2 (new construction), every method\n")
    out.append("| method | tmsnets (s) | scipy workers=-1 (s) | ratio | value | rel. difference to scipy |\n|---|---|---|---|---|---|\n")
    ratios = {}
    for method in METHODS:
        t_ours, v = timed(lambda: tn.discrepancy(pts, mid, method), 5)
        log(f"2^{mid} {method}: tmsnets {t_ours:.4f}s; scipy ...")
        t_sc, ref = timed(lambda: qmc.discrepancy(x, method=method, workers=-1), 1)
        ratios[method] = t_sc / t_ours
        out.append(f"| {method} | {t_ours:.4f} | {t_sc:.2f} | {t_sc / t_ours:.0f}× | {v:.6e} | {abs(v - ref) / v:.1e} |\n")
    out.append("\nThe values differ from scipy's by what scipy loses to rounding: it adds the n² = 4·10^9 pair terms "
               "(each about 1) one by one into a double, while CD, WD and MD of this net are about 10^-9, i.e. below "
               "the rounding of that sum; L2-star (summed per row by scipy, and a square root) keeps 7 digits. "
               "tmsnets is checked against exact rational values (tests/test_discrepancy.py) and, here, against its own "
               "O(n²) double-double direct sum.\n")
    if not args.quick:
        t_d, v_d = timed(lambda: discrepancy_direct(x, "WD"), 1)
        v_f = tn.discrepancy(pts, mid, "WD")
        out.append(f"\nWD by the direct O(n²) double-double sum (`discrepancy_direct`, {t_d:.0f} s): {v_d!r}; the fast "
                   f"kernel: {v_f!r} (relative difference {abs(v_f - v_d) / v_d:.1e}); scipy: "
                   f"{qmc.discrepancy(x, method='WD', workers=-1)!r}.\n")

    # 2. 2^big points.
    pts, _ = net("new", big)
    out.append(f"\n### n = 2^{big}, s = 2 (new construction)\n\n| method | tmsnets wall (s), median of 3 | CPU of all threads (s) | value |\n|---|---|---|---|\n")
    for method in METHODS:
        t, c, v = timed(lambda: tn.discrepancy(pts, big, method), 3, cpu=True)
        log(f"2^{big} {method}: {t:.3f}s wall, {c:.3f}s cpu")
        out.append(f"| {method} | {t:.3f} | {c:.3f} | {v:.6e} |\n")
    t_all, c_all, _ = timed(lambda: discrepancies(pts, big), 3, cpu=True)
    out.append(f"| all four at once (`discrepancies`, in parallel) | {t_all:.3f} | {c_all:.3f} | |\n")
    out.append("\nOn a loaded machine the wall time is mostly waiting for a core; the CPU time is the cost. "
               "The s = 2 Fenwick pass is sequential, the rest (tensors, contractions, sums) runs on all cores.\n")

    # 3. growth.
    out.append("\n### Growth with n (s = 2, new construction)\n\n| n | " + " | ".join(METHODS) + " |\n" + "|---" * (len(METHODS) + 1) + "|\n")
    ms = list(range(10, big + 1))
    times = {k: [] for k in METHODS}
    for m in ms:
        p, _ = net("new", m)
        row = []
        for method in METHODS:
            t, _ = timed(lambda: tn.discrepancy(p, m, method), 5 if m < 18 else 3)
            times[method].append(t)
            row.append(f"{t:.4f}")
        out.append(f"| 2^{m} | " + " | ".join(row) + " |\n")
    slopes = {k: np.polyfit(np.log(2.0 ** np.array(ms)), np.log(v), 1)[0] for k, v in times.items()}
    sc_ms = list(range(10, 15 if not args.quick else 13))
    sc_t = []
    for m in sc_ms:
        _, xx = net("new", m)
        sc_t.append(timed(lambda: qmc.discrepancy(xx, method="CD", workers=-1), 1)[0])
    sc_slope = np.polyfit(np.log(2.0 ** np.array(sc_ms)), np.log(sc_t), 1)[0]
    out.append("\nFitted exponent (log time against log n, n = 2^10..2^%d): " % big
               + ", ".join(f"{k} {v:.2f}" for k, v in slopes.items())
               + f"; scipy CD over 2^10..2^{sc_ms[-1]}: {sc_slope:.2f}. (At small n fixed costs flatten the fit; "
               "n log n alone would give about 1.1 over this range.)\n")

    # 4. s = 3.
    out.append("\n### s = 3 (sobol(m, 3) points)\n\n| n | " + " | ".join(METHODS) + " | scipy CD | ratio CD |\n"
               + "|---" * (len(METHODS) + 3) + "|\n")
    for m in range(10, s3max + 1, 2):
        p, xx = net("sobol", m, 3)
        row = [f"{timed(lambda: tn.discrepancy(p, m, k), 3)[0]:.4f}" for k in METHODS]
        if m <= 14:
            t_sc = timed(lambda: qmc.discrepancy(xx, method="CD", workers=-1), 1)[0]
            row += [f"{t_sc:.3f}", f"{t_sc / float(row[1]):.0f}×"]
        else:
            row += ["—", "—"]
        log(f"s=3 2^{m}: {row}")
        out.append(f"| 2^{m} | " + " | ".join(row) + " |\n")
    out.append(f"\nLoad average at the end {load()}.\n")
    text = "".join(out)
    print(text)
    if args.append:
        with open(args.append, "a") as f:
            f.write(text)
    return ratios


if __name__ == "__main__":
    main()
