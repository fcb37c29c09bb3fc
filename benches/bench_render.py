#!/usr/bin/env python
"""Benchmark of the tmsnets sampler and the tmsnets_direct integrator against Mitsuba's own, in one run.

    python benches/bench_render.py [--quick] [--size 128] [--spp 256] [--repeats 7] [--experiment DIR] [--out BENCHMARKS.md]
    python benches/bench_render.py --path-only [--repeats 7] [--out BENCHMARKS.md]   # part 0 alone

0. Time per render of Mitsuba's `path` (max_depth 5, 64 spp) with the tmsnets sampler (its strategies)
   and with Mitsuba's `independent` and `ldsampler`, round-robin, first render not timed; the ratio
   is to `independent` in the same run (the issue's budget: at most 1.3).

1. Time per render of tmsnets_direct (points best, sobol-owen, random, mitsuba:independent) and of
   Mitsuba's C++ `direct` integrator (emitter_samples=1, bsdf_samples=0: the same estimator) on the
   same scenes, spp and image size. Renders run round-robin (a change of load hits all alike); the
   first render of each (kernel compilation) is not timed; the median of the rest is reported with
   the ratio to `direct`.
2. The render experiment's MSE ratios (tmsnets.paper.render: read from DIR/render_results.json, or run
   with default settings into DIR when it is missing), against mitsuba:independent and against
   Mitsuba's best own sampler, geometric means over spp 4..1024.

The machine, its load (/proc/loadavg) and the command go into the report; with --out the section is
appended at the end of BENCHMARKS.md.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import shlex
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from report import emit, log

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
POINTS = ("best", "sobol-owen", "random", "mitsuba:independent")


def loadavg() -> str:
    try:
        return Path("/proc/loadavg").read_text().split()[0]
    except OSError:
        return "?"


def round_robin(loaded: dict, spp: int, repeats: int) -> dict[str, list[float]]:
    """Seconds per render of each loaded scene, `repeats` rounds in turn (a change of load hits all
    alike); a first round compiles the kernels and is not timed."""
    import drjit as dr
    import mitsuba as mi

    times = {k: [] for k in loaded}
    for r in range(repeats + 1):
        for k, sc in loaded.items():
            t0 = time.perf_counter()
            img = mi.render(sc, spp=spp, seed=r)
            dr.eval(img)
            dr.sync_thread()
            if r:
                times[k].append(time.perf_counter() - t0)
    return times


def bench_speed(size: int, spp: int, repeats: int) -> list[dict]:
    import drjit as dr
    import mitsuba as mi

    import tmsnets.mitsuba as tm

    mi.set_log_level(mi.LogLevel.Error)
    rows = []
    for scene in tm.scenes.SCENES:
        variants = {"mitsuba direct": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0}}
        variants.update({f"tmsnets_direct {p}": {"type": "tmsnets_direct", "points": p} for p in POINTS})
        loaded = {k: mi.load_dict(tm.scenes.builtin(scene, size, size, v)) for k, v in variants.items()}
        times = round_robin(loaded, spp, repeats)
        base = statistics.median(times["mitsuba direct"])
        for k, ts in times.items():
            med = statistics.median(ts)
            rows.append({"scene": scene, "integrator": k, "median_s": med, "ratio": med / base,
                         "msamples_per_s": size * size * spp / med / 1e6})
            log(f"{scene:12s} {k:36s} {med:7.3f} s  x{med / base:5.2f}")
    return rows


PATH_SAMPLERS = {
    "independent": {"type": "independent"},
    "ldsampler": {"type": "ldsampler"},
    "tmsnets default (padded best toroidal)": {"type": "tmsnets"},
    "tmsnets cascade of cascade3, owen": {"type": "tmsnets", "strategy": "cascade", "points": "cascade3", "randomize": "owen"},
    "tmsnets zsobol": {"type": "tmsnets", "strategy": "zsobol"},
}


def bench_path(size: int, spp: int, repeats: int) -> list[dict]:
    import drjit as dr
    import mitsuba as mi

    import tmsnets.mitsuba as tm

    mi.set_log_level(mi.LogLevel.Error)
    rows = []
    for scene in tm.scenes.SCENES:
        loaded = {}
        for k, v in PATH_SAMPLERS.items():
            d = tm.scenes.builtin(scene, size, size, {"type": "path", "max_depth": 5})
            d["sensor"]["sampler"] = dict(v, sample_count=spp, **({"film_width": size} if v["type"] == "tmsnets" else {}))
            loaded[k] = mi.load_dict(d)
        times = round_robin(loaded, spp, repeats)
        base = statistics.median(times["independent"])
        for k, ts in times.items():
            med = statistics.median(ts)
            rows.append({"scene": scene, "sampler": k, "median_s": med, "ratio": med / base})
            log(f"path {scene:12s} {k:32s} {med:7.3f} s  x{med / base:5.2f}")
    return rows


def path_report(rows: list[dict], size: int, spp: int, repeats: int) -> list[str]:
    L = ["", f"### Path tracing: time per render of Mitsuba's `path` ({size}×{size}, {spp} spp, max_depth 5, "
         f"median of {repeats}, round-robin)", "",
         "| scene | sampler | median s | ratio to independent |", "|---|---|---|---|"]
    for r in rows:
        L.append(f"| {r['scene']} | {r['sampler']} | {r['median_s']:.3f} | {r['ratio']:.2f} |")
    return L


def experiment_ratios(folder: Path) -> dict:
    f = folder / "render_results.json"
    if not f.exists():
        from tmsnets.paper import render as paper_render

        log(f"running the render experiment into {folder} ...")
        paper_render.run(folder)
    return json.loads(f.read_text())


def geo_ratio(per: dict, a: str, b: str, spps: list[int]) -> float:
    from tmsnets.paper.render import _at

    return float(np.exp(np.mean([math.log(_at(per[a]["spp"], per[a]["mse"], n)[0] / _at(per[b]["spp"], per[b]["mse"], n)[0])
                                 for n in spps])))


def report(speed: list[dict], res: dict | None, args, seconds: float, path_rows: list[dict] | None = None) -> str:
    import drjit as dr
    import mitsuba as mi

    L = ["", f"## Rendering: tmsnets_direct against Mitsuba's direct ({datetime.date.today().isoformat()})", "",
         f"`{' '.join(shlex.quote(a) for a in ['python', 'benches/bench_render.py', *sys.argv[1:]])}` — "
         f"Mitsuba {mi.__version__}, Dr.Jit {dr.__version__}, variant {mi.variant()}, {platform.processor() or platform.machine()}, "
         f"{os.cpu_count()} cores, load average {loadavg()} at the end, {seconds:.0f} s.", "",
         f"### Time per render ({args.size}×{args.size} pixels, {args.spp} spp, median of {args.repeats}, round-robin)", "",
         "Mitsuba's `direct` with emitter_samples=1, bsdf_samples=0 is the same estimator in C++; the ratio is "
         "tmsnets_direct's time over it in the same run.", "",
         "| scene | integrator | median s | Msamples/s | ratio to direct |", "|---|---|---|---|---|"]
    for r in speed:
        L.append(f"| {r['scene']} | {r['integrator']} | {r['median_s']:.3f} | {r['msamples_per_s']:.2f} | {r['ratio']:.2f} |")
    if path_rows:
        L += path_report(path_rows, args.path_size, 64, args.repeats)
    if res is not None:
        cfg = res["settings"]
        L += ["", f"### Image error (tmsnets.paper.render: {cfg['size']}×{cfg['size']}, seeds {cfg['seeds']}, "
              f"spp {cfg['spps'][0]}…{cfg['spps'][-1]}, reference {cfg['ref_renders']}×{cfg['ref_spp']} spp)", "",
              f"From `paper_render.run(DIR)` with its default settings: {res.get('seconds', '?')} s wall, "
              f"{res.get('cpu_seconds', '?')} s CPU (load average {loadavg()}); the full tables, figures and the "
              "computed conclusion are DIR/render_table.md, render_mse.png and render_crops.png.", "",
              "Geometric mean over the spp of the MSE ratio (below 1: lower error than the peer); slope of log MSE "
              "against log spp.", "",
              "| scene | set | slope | vs mitsuba:independent | vs Mitsuba's best own sampler |", "|---|---|---|---|---|"]
        for scene, sr in res["scenes"].items():
            per = sr["sets"]
            mb = res["conclusion"][scene]["mitsuba_best"]
            for p in per:
                L.append(f"| {scene} | {p} | {per[p]['slope']:+.2f} | {geo_ratio(per, p, 'mitsuba:independent', cfg['spps']):.3f} | "
                         f"{geo_ratio(per, p, mb, cfg['spps']):.3f} ({mb}) |")
        from tmsnets.paper.render import conclusion_text

        L += [""] + conclusion_text(res)
    return "\n".join(L) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--quick", action="store_true", help="small sizes, few repeats, no experiment")
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--spp", type=int, default=256)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--experiment", type=Path, default=None, help="folder of the render experiment's results")
    ap.add_argument("--out", type=Path, default=None, help="append the section to this markdown file")
    ap.add_argument("--path-only", action="store_true", help="only Mitsuba's path with the samplers (part 0)")
    args = ap.parse_args()
    if args.quick:
        args.size, args.spp, args.repeats = 32, 16, 2
    t0 = time.time()
    args.path_size = 32 if args.quick else 64
    path_rows = bench_path(args.path_size, 64, args.repeats)
    if args.path_only:
        import drjit as dr
        import mitsuba as mi

        head = [f"## Rendering: the tmsnets sampler in Mitsuba's path ({datetime.date.today().isoformat()})", "",
                f"`{' '.join(shlex.quote(a) for a in ['python', 'benches/bench_render.py', *sys.argv[1:]])}` — "
                f"Mitsuba {mi.__version__}, Dr.Jit {dr.__version__}, LLVM {'.'.join(map(str, dr.detail.llvm_version()))}, "
                f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, load average {loadavg()} at the end, "
                f"{time.time() - t0:.0f} s. The first render of each (kernel compilation) is not timed."]
        emit("\n".join(["", *head, *path_report(path_rows, args.path_size, 64, args.repeats)]) + "\n", args.out)
        return 0
    speed = bench_speed(args.size, args.spp, args.repeats)
    res = None if args.quick and args.experiment is None else experiment_ratios(args.experiment or Path("paper-out/render"))
    text = report(speed, res, args, time.time() - t0, path_rows)
    emit(text, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
