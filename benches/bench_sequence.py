#!/usr/bin/env python
"""Benchmark of the progressive (0,2)-sequence analysis and of the shipped sets, in one run.

    python benches/bench_sequence.py [--repeats 5] [--out FILE]

1. `tmsnets.analyze_sequence` (every prefix's t and d2, every aligned block, the worst prefix) at
   2^16 and 2^20 points, against peers doing parts of it: scipy's cKDTree (toroidal, boxsize) for
   the d2 of the 2^k prefixes, and numpy (np.bincount over block-tagged interval keys) for the check
   that every aligned block of every size is a net. Wall and CPU time, median of the repeats, round
   robin; the machine load beside them.
2. r_k (k = 1..16) of every shipped set against pmj02bn and Sobol' (plain and Owen), as ratios, and
   the worst d_min·√n over all prefixes. Without shipped sets the section says so and compares the
   other baselines.
Prints a Markdown section (for BENCHMARKS.md); `--out` also writes it to a file.
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import resource
import statistics
import sys
import time

import numpy as np
from scipy.spatial import cKDTree

import tmsnets as tn
from tmsnets import sequence as sq
from report import emit, log


def cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed(funcs: dict, repeats: int) -> dict:
    """Round robin: per name, (median wall, median CPU) over the repeats."""
    wall = {k: [] for k in funcs}
    cpus = {k: [] for k in funcs}
    for _ in range(repeats):
        for name, f in funcs.items():
            t, c = time.perf_counter(), cpu()
            f()
            wall[name].append(time.perf_counter() - t)
            cpus[name].append(cpu() - c)
    return {k: (statistics.median(wall[k]), statistics.median(cpus[k])) for k in funcs}


def kdtree_prefix_d2(pts: np.ndarray) -> list[float]:
    """Peer: toroidal nearest neighbours of every 2^k prefix with cKDTree (float64, box 2^32)."""
    out = []
    f = pts.astype(np.float64)
    for k in range(1, int(math.log2(len(pts))) + 1):
        p = f[: 2**k]
        d, _ = cKDTree(p, boxsize=2.0**32).query(p, k=2)
        out.append(float(d[:, 1].min()) ** 2)
    return out


def numpy_blocks_ok(pts: np.ndarray) -> bool:
    """Peer: every aligned block of every size is a net: the keys (block start | interval in the block)
    lie in [0, n), and all n differ iff np.bincount finds no key twice."""
    n = len(pts)
    m = int(math.log2(n))
    x, y = pts[:, 0].astype(np.uint64), pts[:, 1].astype(np.uint64)
    idx = np.arange(n, dtype=np.uint64)
    for k in range(1, m + 1):
        blk = (idx >> np.uint64(k)) << np.uint64(k)
        for a in range(k + 1):
            key = blk | ((x >> np.uint64(32 - a)) << np.uint64(k - a)) | (y >> np.uint64(32 - (k - a)))
            if np.bincount(key.astype(np.intp), minlength=n).max() != 1:
                return False
    return True


def section_timing(repeats: int) -> list[str]:
    lines = ["| points | sequence | tmsnets analyze_sequence: wall / CPU s | cKDTree, d2 of the 2^k prefixes only | "
             "numpy, block check only | ratio (cKDTree + numpy) / tmsnets, wall |",
             "|---|---|---|---|---|---|"]
    for m in (16, 20):
        pts = sq.baseline("sobol-owen", m, 1)
        a = sq.analyze_sequence(pts)
        kd = kdtree_prefix_d2(pts)
        assert a.is_sequence == numpy_blocks_ok(pts)
        for p, d in zip(a.prefixes[1:], kd):
            assert abs(p.d2 - d) <= 1e-9 * p.d2 + 1, (p.k, p.d2, d)  # the peer is float64: agree to rounding
        log(f"timing m = {m} ...")
        r = timed({"tmsnets": lambda: sq.analyze_sequence(pts), "kdtree": lambda: kdtree_prefix_d2(pts),
                   "numpy": lambda: numpy_blocks_ok(pts)}, repeats if m == 16 else max(1, repeats // 2))
        (tw, tc), (kw, kc), (nw, nc) = r["tmsnets"], r["kdtree"], r["numpy"]
        lines.append(f"| 2^{m} | Sobol' + Owen (seed 1) | {tw:.3f} / {tc:.3f} | {kw:.3f} / {kc:.3f} | {nw:.3f} / {nc:.3f} | "
                     f"{(kw + nw) / tw:.1f} |")
    return lines


def fmt_ratio(a, b) -> str:
    return "∞" if b == 0 else f"{a / b:.2f}"


def section_rk(seed: int) -> list[str]:
    K = 16
    refs = {"pmj02bn": sq.baseline("pmj02bn", K, seed), "sobol": sq.baseline("sobol", K),
            "sobol-owen": sq.baseline("sobol-owen", K, seed)}
    shipped = {f"set {k}": sq.best(K, k) for m, k, _ in sq.available_sets() if m == 16}
    for family in ("early", "full"):
        shipped.update({f"{family} set {k}": sq.best(K, k, family=family)
                        for m, k, _ in sq.available_sets(family=family) if m == 16})
    lines = []
    if not shipped:
        lines.append("No shipped sets in python/tmsnets/sequence/data: the pmj02 baseline stands in for them below.")
        shipped = {"pmj02 (stand-in)": sq.baseline("pmj02", K, seed)}
    ana = {name: sq.analyze_sequence(p) for name, p in {**shipped, **refs}.items()}
    lines += ["", "r_k = d_min² · n · √3/2 of the first n = 2^k points (fraction of the hexagonal packing bound):", "",
              "| sequence | " + " | ".join(f"r_{k}" for k in range(1, K + 1)) + " | worst r over all prefixes (n) |",
              "|---|" + "---|" * (K + 1)]
    for name, a in ana.items():
        lines.append(f"| {name} | " + " | ".join(f"{r:.3f}" for r in a.r[1:]) + f" | {a.worst.r:.5f} ({a.worst.n}) |")
    lines += ["", "Ratios r_k(shipped) / r_k(peer); geometric mean over k = 1..16 and the smallest ratio:", "",
              "| sequence | vs pmj02bn: geo. mean, min | vs Sobol': geo. mean, min | vs Sobol'+Owen: geo. mean, min | "
              "worst-prefix ratio vs pmj02bn |", "|---|---|---|---|---|"]
    for name in shipped:
        cells = []
        for ref in ("pmj02bn", "sobol", "sobol-owen"):
            rat = [a / b if b else math.inf for a, b in zip(ana[name].r[1:], ana[ref].r[1:])]
            fin = [v for v in rat if math.isfinite(v) and v > 0]
            geo = math.exp(statistics.mean(math.log(v) for v in fin)) if fin else math.nan
            cells.append(f"{geo:.2f}, {min(rat):.2f}")
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {fmt_ratio(ana[name].worst.d2n, ana['pmj02bn'].worst.d2n)} |")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0, help="seed of the pmj02bn and Owen baselines")
    ap.add_argument("--out", default=None, help="append the Markdown section to this file")
    a = ap.parse_args(argv)
    load = open("/proc/loadavg").read().split()[:3] if os.path.exists("/proc/loadavg") else ["?"]
    head = [f"## Progressive (0,2)-sequences: analysis time and r_k against pmj02bn and Sobol' ({time.strftime('%Y-%m-%d')})",
            "", f"`python benches/bench_sequence.py --repeats {a.repeats} --seed {a.seed}` on {platform.machine()}, "
            f"{os.cpu_count()} CPUs, {tn._core.num_threads()} rayon threads, load average {' '.join(load)} at the start "
            "(the machine is shared: wall times are inflated by the load; CPU time is the process's user + system time).",
            ""]
    text = "\n".join(head + section_timing(a.repeats) + [""] + section_rk(a.seed)) + "\n"
    emit("\n" + text, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
