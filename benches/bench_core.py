#!/usr/bin/env python
"""Benchmarks of the tmsnets core against real peers, measured in one run.

    python benches/bench_core.py [--quick] [--out BENCHMARKS.md]

Sections (see BENCHMARKS.md for the numbers of the last full run):

1. Toroidal and Euclidean minimum distance of a 2^20-point (0,20,2)-net (constructions "new" and
   "gk08") with ``tmsnets.min_distance`` against ``scipy.spatial.cKDTree`` (build + ``query(k=2)``),
   checked to give the same integer d2, and against one pass over the points' memory.
2. Generating 2^26 points (s = 2, uint32 and float64) with ``tmsnets.digital_net`` against numpy
   filling the same amount of freshly allocated memory.
3. How each cost grows with m (10..26): min distance (net and random points), generation, cKDTree.
4. The exact t of a digital net (``digital_t_value``, m = 32) and the elementary-interval t
   (``t_value``, m = 10..20).
5. 1 thread against 2 threads (``RAYON_NUM_THREADS`` in a subprocess; rayon reads it once).

Every time is the median of several repeats (fewer for the largest sizes); kernels that are compared
run round-robin, so that a change of machine load hits all of them alike. The machine, the load
(/proc/loadavg and the CPU used by other processes) and the exact command go into the report.
"""
from __future__ import annotations

import argparse
import datetime
import gc
import json
import math
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time
import timeit

import numpy as np
import scipy
from scipy.spatial import cKDTree

import tmsnets as tn
from report import log

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


# ----------------------------------------------------------------------------- timing helpers


class Sample:
    """Wall-clock times (s) of the repeats of one measurement, with the CPU time and page faults."""

    def __init__(self):
        self.wall: list[float] = []
        self.cpu: list[float] = []
        self.minflt: list[int] = []

    @property
    def median(self) -> float:
        return statistics.median(self.wall)

    @property
    def spread(self) -> str:
        return f"{min(self.wall) * 1e3:.3g}–{max(self.wall) * 1e3:.3g} ms"

    @property
    def cpu_util(self) -> float:
        """Median CPU seconds per wall second of the process during the call (≈ threads kept busy)."""
        return statistics.median(c / w for c, w in zip(self.cpu, self.wall) if w > 0)

    @property
    def faults(self) -> int:
        return int(statistics.median(self.minflt))

    def to_json(self):
        return {"wall": self.wall, "cpu": self.cpu, "minflt": self.minflt}


def _minflt() -> int:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


def run_once(f, sample: Sample):
    gc.collect()
    gc.disable()
    try:
        f0, c0, t0 = _minflt(), time.process_time(), time.perf_counter()
        out = f()
        t1, c1, f1 = time.perf_counter(), time.process_time(), _minflt()
    finally:
        gc.enable()
    sample.wall.append(t1 - t0)
    sample.cpu.append(c1 - c0)
    sample.minflt.append(f1 - f0)
    return out


def compare(funcs: dict, repeats: int, budget: float | None = None, warmup: bool = True, keep: bool = False):
    """Run the callables round-robin ``repeats`` times (fewer if a round would blow ``budget`` s).

    Returns ({name: Sample}, {name: last result} if keep). With ``warmup`` each callable runs once
    untimed first (callers turn it off for calls of seconds).
    """
    samples = {k: Sample() for k in funcs}
    results = {}
    start = time.perf_counter()
    last_round = 0.0
    for r in range(repeats):
        if last_round > 0.3 and WAITER.left > 0:  # a long round: start it, too, with the CPUs free if we can
            WAITER.wait(window=0.3)
        round_start = time.perf_counter()
        for k, f in funcs.items():
            if r == 0 and warmup:
                out = f()
                del out
            out = run_once(f, samples[k])
            if keep:
                results[k] = out
            del out
        last_round = time.perf_counter() - round_start
        elapsed = time.perf_counter() - start
        per_round = elapsed / (r + 1)
        if budget is not None and elapsed + per_round > budget:
            break
    return samples, results


def fit_exponent(ms: list[int], times: list[float]) -> float:
    """Least-squares slope of log(time) against log(n = 2^m): 1 means linear in n."""
    x = np.array(ms, dtype=float) * math.log(2)
    y = np.log(np.array(times, dtype=float))
    if len(x) < 2:
        return float("nan")
    return float(np.polyfit(x, y, 1)[0])


# ----------------------------------------------------------------------------- machine and load


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def cpu_flags() -> list[str]:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("flags"):
                    have = set(line.split(":", 1)[1].split())
                    return [f for f in ("avx2", "avx512f", "bmi2", "popcnt", "hypervisor") if f in have]
    except OSError:
        pass
    return []


def read_file(path: str, default: str = "?") -> str:
    try:
        with open(path) as fh:
            return fh.read().strip()
    except OSError:
        return default


def cache_sizes() -> str:
    """CPU 0's data/unified caches as the kernel reports them (in a VM: what the hypervisor says)."""
    base = "/sys/devices/system/cpu/cpu0/cache"
    out = []
    try:
        for idx in sorted(os.listdir(base)):
            if not idx.startswith("index"):
                continue
            kind = read_file(f"{base}/{idx}/type")
            if kind == "Instruction":
                continue
            out.append(f"L{read_file(f'{base}/{idx}/level')} {read_file(f'{base}/{idx}/size')}")
    except OSError:
        return "?"
    return ", ".join(out) or "?"


def meminfo_gib() -> float:
    for line in read_file("/proc/meminfo", "").splitlines():
        if line.startswith("MemTotal:"):
            return int(line.split()[1]) / 2**20
    return float("nan")


def loadavg() -> str:
    return " ".join(read_file("/proc/loadavg").split()[:3])


def busy_seconds() -> float:
    """CPU seconds spent busy by the whole machine (all CPUs) since boot, from /proc/stat."""
    parts = read_file("/proc/stat", "cpu 0").splitlines()[0].split()[1:]
    v = [int(p) for p in parts]
    # user nice system idle iowait irq softirq steal ...
    busy = v[0] + v[1] + v[2] + v[5] + v[6] + (v[7] if len(v) > 7 else 0)
    return busy / os.sysconf("SC_CLK_TCK")


def own_cpu_seconds() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


class LoadMeter:
    """Average number of CPUs kept busy by *other* processes between two readings."""

    def __init__(self):
        self.reset()

    def reset(self):
        self.t = time.perf_counter()
        self.busy = busy_seconds()
        self.own = own_cpu_seconds()
        self.la = loadavg()

    def read(self) -> dict:
        dt = time.perf_counter() - self.t
        other = (busy_seconds() - self.busy) - (own_cpu_seconds() - self.own)
        return {"seconds": dt, "loadavg_before": self.la, "loadavg_after": loadavg(), "other_seconds": max(other, 0.0),
                "other_cpus": max(other, 0.0) / dt if dt > 0 else float("nan")}


def other_cpus_now(window: float = 1.0) -> float:
    """CPUs kept busy by other processes over the next ``window`` seconds (we sleep meanwhile)."""
    meter = LoadMeter()
    time.sleep(window)
    r = meter.read()
    WAITER.other_seconds += r["other_seconds"]
    return r["other_cpus"]


class QuietWaiter:
    """Before each section, wait (within a total budget) until other processes leave the CPUs idle."""

    def __init__(self, budget: float, threshold: float = 0.25):
        self.left = budget
        self.threshold = threshold
        self.total = 0.0
        self.other_seconds = 0.0  # CPU seconds other processes used while we waited (or sampled)

    def wait(self, window: float = 0.5) -> dict:
        waited = 0.0
        if self.left <= 0:
            return {"waited": 0.0}
        t0 = time.perf_counter()
        busy = other_cpus_now(window)
        while busy > self.threshold and self.left - (time.perf_counter() - t0) > 0:
            log(f"  other processes keep {busy:.2f} CPUs busy; waiting "
                f"({self.left - (time.perf_counter() - t0):.0f} s of waiting left)")
            busy = other_cpus_now(2.0)
        waited = time.perf_counter() - t0
        self.left -= waited
        self.total += waited
        return {"waited": waited, "other_cpus_at_start": busy}


WAITER = QuietWaiter(0.0)


def links_blas(path: str) -> list[str]:
    """BLAS-looking names (libraries or symbols) in a shared object, by scanning its bytes."""
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError:
        return ["?"]
    hits = []
    for needle in (b"openblas", b"libblas", b"cblas_", b"dgemm", b"mkl_"):
        if needle in data.lower():
            hits.append(needle.decode())
    return hits


def git_state() -> str:
    try:
        head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain"], capture_output=True, text=True,
                               timeout=10).stdout.strip()
        return head + (f" + {len(dirty.splitlines())} uncommitted change(s)" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "?"


def machine_info() -> dict:
    import scipy.spatial._ckdtree as ckd

    try:
        rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        rustc = "?"
    try:
        from importlib.metadata import version

        tver = version("tmsnets")
    except Exception:  # noqa: BLE001
        tver = "?"
    return {
        "cpu": cpu_model(),
        "flags": cpu_flags(),
        "logical_cpus": os.cpu_count(),
        "affinity": sorted(os.sched_getaffinity(0)),
        "mem_gib": meminfo_gib(),
        "kernel": platform.release(),
        "thp": read_file("/sys/kernel/mm/transparent_hugepage/enabled"),
        "caches": cache_sizes(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "tmsnets": tver,
        "git": git_state(),
        "rustc": rustc,
        "env": {k: os.environ.get(k, "(unset)") for k in
                ("RAYON_NUM_THREADS", "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OPENBLAS_NUM_THREADS",
                 "OMP_NUM_THREADS")},
        "ckdtree_so": os.path.basename(ckd.__file__),
        "ckdtree_blas": links_blas(ckd.__file__),
        "core_blas": links_blas(tn._core.__file__),
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
    }


# ----------------------------------------------------------------------------- the peers


def kdtree_d2(points: np.ndarray, m: int, torus: bool, tuned: bool = False) -> int:
    """Minimum squared distance by cKDTree: build, then each point's nearest other point (k=2)."""
    kw = {"boxsize": float(2**m)} if torus else {}
    if tuned:
        tree = cKDTree(points, balanced_tree=False, compact_nodes=False, **kw)
        d, _ = tree.query(points, k=2, workers=-1)
    else:
        tree = cKDTree(points, **kw)
        d, _ = tree.query(points, k=2)
    return int(np.rint(d[:, 1] ** 2).astype(np.int64).min())


def exact_d2(points: np.ndarray, i: int, j: int, m: int, torus: bool) -> int:
    d = np.abs(points[i].astype(np.int64) - points[j].astype(np.int64))
    if torus:
        d = np.minimum(d, 2**m - d)
    return int((d * d).sum())


def net_points(name: str, m: int) -> np.ndarray:
    return np.ascontiguousarray(tn.construction(name, m).points(), dtype=np.uint32)


def random_points(m: int, seed: int = 12345) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 2**m, size=(2**m, 2), dtype=np.uint32)


# ----------------------------------------------------------------------------- sections


def section_min_distance(cfg) -> dict:
    m = cfg.m_md
    out = {"m": m, "rows": [], "checks": []}
    for name in ("new", "gk08"):
        pts = net_points(name, m)
        for torus in (True, False):
            label = f"{name}, {'torus' if torus else 'Euclidean'}"
            log(f"  [1] {label} m={m}")
            funcs = {
                "tmsnets": lambda p=pts, t=torus: tn.min_distance(p, m, torus=t),
                "sum": lambda p=pts: p.sum(),
                "copy": lambda p=pts: np.copy(p),
            }
            s_fast, res = compare(funcs, cfg.rep, keep=True)
            s_kd, res_kd = compare({"cKDTree": lambda p=pts, t=torus: kdtree_d2(p, m, t)}, cfg.rep_kd,
                                   budget=cfg.kd_budget, warmup=False, keep=True)
            s_kdt, res_kdt = compare({"cKDTree tuned": lambda p=pts, t=torus: kdtree_d2(p, m, t, tuned=True)},
                                     cfg.rep_kd, budget=cfg.kd_budget, warmup=False, keep=True)
            md = res["tmsnets"]
            pair_d2 = exact_d2(pts, md.pair[0], md.pair[1], m, torus)
            ok = md.d2 == res_kd["cKDTree"] == res_kdt["cKDTree tuned"] == pair_d2
            out["checks"].append({"case": label, "tmsnets": md.d2, "cKDTree": res_kd["cKDTree"],
                                  "cKDTree tuned": res_kdt["cKDTree tuned"], "pair": pair_d2,
                                  "count": md.count, "ok": ok})
            out["rows"].append({"case": label, "tmsnets": s_fast["tmsnets"], "sum": s_fast["sum"],
                                "copy": s_fast["copy"], "kd": s_kd["cKDTree"], "kd_tuned": s_kdt["cKDTree tuned"],
                                "nbytes": pts.nbytes})
    return out


def section_generation(cfg) -> dict:
    m = cfg.m_gen
    n = 2**m
    mats = tn.construction("new", m).matrices
    out = {"m": m, "rows": []}
    for dtype, integer in ((np.uint32, True), (np.float64, False)):
        log(f"  [2] generation m={m} {np.dtype(dtype).name}")

        def np_fill(dt=dtype):
            a = np.empty((n, 2), dt)
            a.fill(1)
            return a

        funcs = {
            "tmsnets.digital_net": lambda i=integer: tn.digital_net(mats, m, integer=i),
            "np.empty + fill(1)": np_fill,
            "np.ones": lambda dt=dtype: np.ones((n, 2), dt),
        }
        s, res = compare(funcs, cfg.rep_gen, keep=False)
        # Writing into memory that is already mapped: what is left when there are no page faults.
        pre = np.empty((n, 2), dtype)
        pre.fill(0)
        s_pre, _ = compare({"fill(1) into touched memory": lambda a=pre: a.fill(1)}, cfg.rep_gen)
        del pre
        s.update(s_pre)
        pts = tn.digital_net(mats, m, integer=integer)
        ref = tn.digital_net(tn.construction("new", m).matrices, m, integer=integer)
        ok = bool(pts.shape == (n, 2) and pts.dtype == dtype and np.array_equal(pts[:1024], ref[:1024]))
        del pts, ref
        out["rows"].append({"dtype": np.dtype(dtype).name, "samples": s, "nbytes": n * 2 * np.dtype(dtype).itemsize,
                            "ok": ok})
    return out


def section_growth(cfg) -> dict:
    out = {"ms": cfg.growth_ms, "md_new": {}, "md_rand": {}, "gen_u32": {}, "gen_f64": {}, "kd": {}, "checks": []}
    kd_total = 0.0
    kd_last = None
    for m in cfg.growth_ms:
        n = 2**m
        log(f"  [3] growth m={m}")
        pts = net_points("new", m)
        rnd = random_points(m)
        est = n * 300e-9  # a generous guess of one min-distance call, to pick the repeats
        rep = cfg.rep if est < 0.5 else (3 if est < 4 else 1)
        s, res = compare({"new": lambda p=pts: tn.min_distance(p, m), "rand": lambda p=rnd: tn.min_distance(p, m)},
                         rep, warmup=est < 0.5, keep=True)
        out["md_new"][m] = s["new"]
        out["md_rand"][m] = s["rand"]
        mats = tn.construction("new", m).matrices
        rep_g = cfg.rep if n <= 2**24 else cfg.rep_gen
        sg, _ = compare({"u32": lambda: tn.digital_net(mats, m), "f64": lambda: tn.digital_net(mats, m, integer=False)},
                        rep_g)
        out["gen_u32"][m] = sg["u32"]
        out["gen_f64"][m] = sg["f64"]
        # cKDTree while its running total stays under the budget (predicted n log n growth).
        # Predicted time of one round at this m, assuming n log n growth from the last m measured.
        pred = None if kd_last is None else kd_last[1] * 2 ** (m - kd_last[0]) * m / kd_last[0]
        # Both point sets if they fit in the budget, else the net alone, else stop.
        grow = 1.0 if kd_last is None else 2 ** (m - kd_last[0]) * m / kd_last[0]
        pred_both = None if kd_last is None else (kd_last[1] + kd_last[2]) * grow
        pred_net = None if kd_last is None else kd_last[1] * grow
        left = cfg.kd_growth_budget - kd_total
        if pred_both is None or pred_both < left:
            kinds = {"kd": pts, "kd_rand": rnd}
            rep_k = 3 if pred_both is None or 3 * pred_both < min(left, 6.0) else 1
        elif pred_net < left:
            kinds, rep_k = {"kd": pts}, 1
        else:
            kinds = {}
        if kinds:
            sk, rk = compare({k: (lambda p=p: kdtree_d2(p, m, True)) for k, p in kinds.items()}, rep_k, warmup=False,
                             keep=True)
            kd_total += sum(sum(x.wall) for x in sk.values())
            kd_last = (m, sk["kd"].median, sk["kd_rand"].median if "kd_rand" in sk else float("inf"))
            out["kd"][m] = sk["kd"]
            check = {"m": m, "new": (res["new"].d2, rk["kd"]), "ok": res["new"].d2 == rk["kd"]}
            if "kd_rand" in sk:
                out.setdefault("kd_rand", {})[m] = sk["kd_rand"]
                check["rand"] = (res["rand"].d2, rk["kd_rand"])
                check["ok"] = check["ok"] and res["rand"].d2 == rk["kd_rand"]
            out["checks"].append(check)
        del pts, rnd
    out["kd_total"] = kd_total
    return out


def section_t(cfg) -> dict:
    out = {"digital": [], "interval": {}}
    cases = [("sobol", 32, 3), ("new", 32, 2), ("sobol", 16, 3), ("sobol", 24, 3), ("hammersley", 32, 2)]
    for name, m, s in cases:
        log(f"  [4] digital_t_value {name} m={m} s={s}")
        net = tn.construction(name, m, s)
        mats = net.matrices
        lists = [list(c) for c in mats]
        t = tn.digital_t_value(mats, m)
        row = {"case": f"{name}(m={m}, s={s})", "t": t}
        for key, stmt in (("api", lambda: tn.digital_t_value(mats, m)), ("core", lambda: tn._core.digital_t(lists, m))):
            timer = timeit.Timer(stmt)
            number, _ = timer.autorange()
            number = max(1, int(number * cfg.timeit_scale))
            per = [x / number for x in timer.repeat(cfg.timeit_repeat, number)]
            row[key] = {"median": statistics.median(per), "min": min(per), "number": number, "repeat": cfg.timeit_repeat}
        out["digital"].append(row)
    for m in cfg.t_ms:
        log(f"  [4] t_value m={m}")
        pts = net_points("new", m)
        s, res = compare({"t": lambda p=pts: tn.t_value(p, m)}, cfg.rep, keep=True)
        out["interval"][m] = {"sample": s["t"], "t": res["t"]}
    return out


def worker_threads(args) -> None:
    """Run in a subprocess with RAYON_NUM_THREADS set: min distance and generation, JSON on stdout."""
    m_md, m_gen, rep = args.worker_sizes
    pts = net_points("new", m_md)
    mats = tn.construction("new", m_gen).matrices
    s_md, _ = compare({"md": lambda: tn.min_distance(pts, m_md)}, rep)
    s_gen, _ = compare({"gen": lambda: tn.digital_net(mats, m_gen)}, rep)
    print(json.dumps({"md": s_md["md"].to_json(), "gen": s_gen["gen"].to_json()}))


def section_threads(cfg) -> dict:
    out = {"m_md": cfg.m_md, "m_gen": cfg.m_gen, "rows": {}}
    kd = {}
    for k in (1, 2):
        log(f"  [5] RAYON_NUM_THREADS={k}")
        env = dict(os.environ, RAYON_NUM_THREADS=str(k))
        cmd = [sys.executable, os.path.abspath(__file__), "--worker-threads", str(cfg.m_md), str(cfg.m_gen),
               str(cfg.rep)]
        r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            raise RuntimeError(f"thread worker failed:\n{r.stderr}")
        data = json.loads(r.stdout.strip().splitlines()[-1])
        row = {}
        for key in ("md", "gen"):
            s = Sample()
            s.wall, s.cpu, s.minflt = data[key]["wall"], data[key]["cpu"], data[key]["minflt"]
            row[key] = s
        out["rows"][k] = row
    # The peer at 1 and 2 workers (the tree build is serial either way).
    pts = net_points("new", cfg.m_md)
    tree = cKDTree(pts, boxsize=float(2**cfg.m_md))
    for w in (1, 2):
        log(f"  [5] cKDTree.query workers={w}")
        s, _ = compare({"q": lambda w=w: tree.query(pts, k=2, workers=w)}, cfg.rep_kd, budget=cfg.kd_budget,
                       warmup=False)
        kd[w] = s["q"]
    out["kd_query"] = kd
    return out


# ----------------------------------------------------------------------------- report


def fmt_t(sec: float) -> str:
    if sec < 1e-3:
        return f"{sec * 1e6:.3g} µs"
    if sec < 1:
        return f"{sec * 1e3:.3g} ms"
    return f"{sec:.3g} s"


def fmt_x(x: float) -> str:
    return f"{x:.3g}×" if x < 100 else f"{x:.0f}×"


def verdict(ok: bool) -> str:
    return "**met**" if ok else "**MISSED**"


def report(cfg, info, res, loads, command, total_seconds) -> str:  # noqa: C901 (one long page)
    L = []
    w = L.append
    w("# Benchmarks")
    w("")
    if cfg.quick:
        w("> **Quick run (`--quick`)**: reduced sizes and repeats, a smoke test. The numbers below are *not* the")
        w("> headline sizes of the full run (m = 20 for min distance, m = 26 for generation).")
        w("")
    w("Measured in one run of")
    w("")
    w("```")
    w(command)
    w("```")
    w("")
    w(f"on {info['date']} ({total_seconds:.0f} s wall for the whole run). Every time is the **median** of the")
    w("repeats shown (n = …); compared kernels ran round-robin, so a change of load hits them alike. `cpu/wall` is")
    w("the process's CPU seconds per wall second during the call (≈ how many threads were kept busy).")
    w("")
    summary_at = len(L)
    w("## Machine")
    w("")
    w(f"- CPU: {info['cpu']} ({', '.join(info['flags'])}); {info['logical_cpus']} logical CPUs, affinity "
      f"{info['affinity']}; caches (per CPU 0) {info['caches']}; {info['mem_gib']:.1f} GiB RAM; Linux {info['kernel']}; transparent huge pages: "
      f"`{info['thp']}`")
    w(f"- Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}, tmsnets {info['tmsnets']} "
      f"(git {info['git']}), {info['rustc']}")
    env = ", ".join(f"{k}={v}" for k, v in info["env"].items())
    w(f"- Environment: {env}")
    w("- Load (/proc/loadavg before → after, and the CPUs kept busy by *other* processes, from /proc/stat minus "
      "this run's own CPU time; the 2 CPUs are shared with whatever else runs):")
    w("")
    w("  | part | seconds | loadavg before | loadavg after | other processes' CPUs while measuring | of which waited for quiet (s) |")
    w("  |---|---|---|---|---|---|")
    for name, ld in loads.items():
        wq = f"{ld['waited']:.0f}" if "waited" in ld else "–"
        w(f"  | {name} | {ld['seconds']:.0f} | {ld['loadavg_before']} | {ld['loadavg_after']} | "
          f"{ld['other_cpus']:.2f} | {wq} |")
    w("")
    w(f"- BLAS: `{info['ckdtree_so']}` contains no BLAS library or symbol "
      f"(scan for openblas/cblas_/dgemm/mkl_: {info['ckdtree_blas'] or 'none'}), nor does tmsnets' `_core` "
      f"({info['core_blas'] or 'none'}); numpy's `sum`/`copy`/`fill`/`ones` are not BLAS calls either. So "
      "`OPENBLAS_CORETYPE` / `OPENBLAS_L2_SIZE` (which only select and tune OpenBLAS kernels) cannot affect any "
      "number here; they are recorded above for completeness. OpenBLAS's worker threads only spin briefly "
      "while numpy/scipy are imported, before any timing.")
    w("")

    # 1 ------------------------------------------------------------------
    s1 = res["md"]
    m = s1["m"]
    w(f"## 1. Minimum distance of a 2^{m}-point (0,{m},2)-net")
    w("")
    w(f"`tmsnets.min_distance(points, {m}, torus=…)` on uint32 points (`construction(name, {m}).points()`) against")
    w(f"`cKDTree(points, boxsize=2**{m})` (torus; no `boxsize` for Euclidean) built and queried with "
      "`query(points, k=2)` (each point's nearest other point; default options, 1 thread), and against the same "
      "with the fastest options found (`balanced_tree=False, compact_nodes=False`, `query(..., workers=-1)`, "
      "2 threads). cKDTree times include the build. \"One pass\" is `points.sum()` (read once) and `np.copy(points)`"
      f" (read + write) of the {s1['rows'][0]['nbytes'] / 2**20:.0f} MiB of points, which were just written and may "
      f"still sit in the caches ({info['caches']}): an upper bound of the bandwidth, i.e. a lower bound of any pass.")
    w("")
    w("| case | tmsnets (n, range; cpu/wall) | cKDTree default | cKDTree tuned, 2 thr | vs default | vs tuned | points.sum() | np.copy | tmsnets / sum |")
    w("|---|---|---|---|---|---|---|---|---|")
    for r in s1["rows"]:
        t = r["tmsnets"].median
        w(f"| {r['case']} | {fmt_t(t)} (n={len(r['tmsnets'].wall)}, {r['tmsnets'].spread}; {r['tmsnets'].cpu_util:.2f}) | "
          f"{fmt_t(r['kd'].median)} (n={len(r['kd'].wall)}) | {fmt_t(r['kd_tuned'].median)} (n={len(r['kd_tuned'].wall)}) | "
          f"{fmt_x(r['kd'].median / t)} | {fmt_x(r['kd_tuned'].median / t)} | {fmt_t(r['sum'].median)} | "
          f"{fmt_t(r['copy'].median)} | {fmt_x(t / r['sum'].median)} slower |")
    w("")
    w("Same d2 (cKDTree's float distances squared and rounded, compared as integers; tmsnets' reported pair "
      "re-measured):")
    w("")
    w("| case | d2 tmsnets | d2 cKDTree | d2 cKDTree tuned | d2 of the pair | pairs at d2 | equal |")
    w("|---|---|---|---|---|---|---|")
    for c in s1["checks"]:
        w(f"| {c['case']} | {c['tmsnets']} | {c['cKDTree']} | {c['cKDTree tuned']} | {c['pair']} | {c['count']} | "
          f"{'yes' if c['ok'] else '**NO**'} |")
    worst = min(min(r["kd"].median, r["kd_tuned"].median) / r["tmsnets"].median for r in s1["rows"])
    worst_default = min(r["kd"].median / r["tmsnets"].median for r in s1["rows"])
    w("")
    w(f"Target ≥ 100× faster than `cKDTree(points, boxsize=2**m)` (the issue's peer, default options): "
      f"{verdict(worst_default >= 100)} (worst case over the four cases {fmt_x(worst_default)}). "
      f"Stricter, against the faster of the default and the tuned 2-thread cKDTree: {verdict(worst >= 100)} "
      f"(worst case {fmt_x(worst)}).")
    r0 = s1["rows"][0]
    summary = [
        (f"min distance 2^{m} `new` torus, cKDTree default (1 thr) / tmsnets", fmt_x(r0["kd"].median / r0["tmsnets"].median),
         "≥ 100×", r0["kd"].median / r0["tmsnets"].median >= 100),
        ("same, worst case over new/gk08 × torus/Euclidean against cKDTree default", fmt_x(worst_default), "≥ 100×",
         worst_default >= 100),
        ("same, worst case over new/gk08 × torus/Euclidean against the faster cKDTree", fmt_x(worst), "≥ 100×",
         worst >= 100),
        (f"min distance 2^{m} `new` torus, tmsnets / `points.sum()`", f"{r0['tmsnets'].median / r0['sum'].median:.0f}× slower",
         "(report)", None),
    ]
    w("")

    # 2 ------------------------------------------------------------------
    s2 = res["gen"]
    m = s2["m"]
    n = 2**m
    w(f"## 2. Generating 2^{m} points (s = 2)")
    w("")
    w(f"`tmsnets.digital_net(construction('new', {m}).matrices, {m})` (uint32; `integer=False` for float64) against "
      "numpy writing the same number of bytes. Both sides allocate a fresh array every repeat through numpy's "
      "allocator (tmsnets allocates the numpy array, then fills it in place with the GIL released), and the "
      "previous array is freed first, so both pay the same page faults (`faults` = minor page faults per call). "
      "\"fill into touched memory\" re-fills an array that is already mapped: the write bandwidth without faults.")
    w("")
    w("| dtype | kernel | time (n, range) | cpu/wall | faults | points/s | GB/s written | tmsnets rate / this rate |")
    w("|---|---|---|---|---|---|---|---|")
    for r in s2["rows"]:
        tt = r["samples"]["tmsnets.digital_net"].median
        for k, s in r["samples"].items():
            t = s.median
            w(f"| {r['dtype']} | {k} | {fmt_t(t)} (n={len(s.wall)}, {s.spread}) | {s.cpu_util:.2f} | {s.faults} | "
              f"{n / t / 1e6:.0f} M | {r['nbytes'] / t / 1e9:.2f} | {t / tt:.2f} |")
    ratios = [r["samples"]["np.empty + fill(1)"].median / r["samples"]["tmsnets.digital_net"].median for r in s2["rows"]]
    w("")
    summary += [(f"generate 2^{m} points {r['dtype']}, tmsnets rate / numpy `empty+fill` rate", f"{q:.2f}×", "≥ 0.9×",
                 q >= 0.9) for r, q in zip(s2["rows"], ratios)]
    w(f"Target ≥ 0.9× numpy's fill rate (fresh memory, same allocation pattern): {verdict(min(ratios) >= 0.9)} "
      f"(uint32 {ratios[0]:.2f}×, float64 {ratios[1]:.2f}×). Output checked: shape, dtype, first points.")
    w("")

    # 3 ------------------------------------------------------------------
    g = res["growth"]
    w("## 3. How the costs grow with m")
    w("")
    w("Time per point (ns), median of the repeats (n in brackets). Min distance is toroidal, `new` is the (0,m,2)-net "
      "of `construction('new', m)`, `random` is 2^m uniformly random points on the same grid (seeded). Generation "
      "includes the fresh allocation. cKDTree (default options, 1 thread, build + query) is run while its running "
      f"total stays under {cfg.kd_growth_budget:.0f} s (it used {g['kd_total']:.1f} s).")
    w("")
    w("| m | n | min dist new | min dist random | cpu/wall | generate uint32 | generate float64 | cKDTree new | cKDTree random | cKDTree / tmsnets (new) |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    for m in g["ms"]:
        n = 2**m
        a, b = g["md_new"][m], g["md_rand"][m]
        row = (f"| {m} | {n} | {a.median / n * 1e9:.1f} ({len(a.wall)}) | {b.median / n * 1e9:.1f} ({len(b.wall)}) | "
               f"{a.cpu_util:.2f} | {g['gen_u32'][m].median / n * 1e9:.2f} ({len(g['gen_u32'][m].wall)}) | "
               f"{g['gen_f64'][m].median / n * 1e9:.2f} |")
        if m in g["kd"]:
            k, kr = g["kd"][m], g.get("kd_rand", {}).get(m)
            row += (f" {k.median / n * 1e9:.0f} ({len(k.wall)}) | " + (f"{kr.median / n * 1e9:.0f}" if kr else "–") +
                    f" | {fmt_x(k.median / a.median)} |")
        else:
            row += " – | – | – |"
        w(row)
    w("")
    w("Growth exponent: least-squares slope of log(time) against log(n) (1 = linear in n; n log n over this range "
      "fits ≈ 1.1). \"large n\" uses m ≥ 16 only, where fixed per-call costs no longer matter.")
    w("")
    w("| kernel | exponent, all m | exponent, m ≥ 16 |")
    w("|---|---|---|")
    series = [("min distance, new", g["md_new"]), ("min distance, random", g["md_rand"]),
              ("generate uint32", g["gen_u32"]), ("generate float64", g["gen_f64"]), ("cKDTree, new", g["kd"]),
              ("cKDTree, random", g.get("kd_rand", {}))]
    for name, d in series:
        ms = sorted(d)
        big = [m for m in ms if m >= 16]
        e_all = fit_exponent(ms, [d[m].median for m in ms])
        e_big = fit_exponent(big, [d[m].median for m in big]) if len(big) >= 2 else float("nan")
        w(f"| {name} | {e_all:.2f} (m={ms[0]}..{ms[-1]}) | " + (f"{e_big:.2f}" if not math.isnan(e_big) else "–") + " |")
    bad = [c for c in g["checks"] if not c["ok"]]
    w("")
    w(f"d2 of tmsnets and cKDTree agree at every m where both ran: {'yes' if not bad else '**NO** ' + str(bad)}.")
    w("")

    # 4 ------------------------------------------------------------------
    t4 = res["t"]
    w("## 4. The quality parameter t")
    w("")
    w("`tmsnets.digital_t_value(matrices, m)` (the exact t of a digital net; `api` includes converting the "
      "matrices from Python, `core` calls the extension with ready lists), by `timeit` (autorange loop, "
      f"{cfg.timeit_repeat} repeats, median per call):")
    w("")
    w("| net | t | per call (api) | per call (core) | loops × repeats |")
    w("|---|---|---|---|---|")
    for r in t4["digital"]:
        w(f"| {r['case']} | {r['t']} | {fmt_t(r['api']['median'])} | {fmt_t(r['core']['median'])} | "
          f"{r['api']['number']} × {r['api']['repeat']} |")
    sob = t4["digital"][0]
    w("")
    summary.append(("`digital_t_value(sobol(32, 3).matrices, 32)` per call", fmt_t(sob["api"]["median"]), "≪ 1 ms",
                    sob["api"]["median"] < 0.5e-3))
    w(f"Target well under 1 ms for m = 32, s = 3: {verdict(sob['api']['median'] < 0.5e-3)} "
      f"({fmt_t(sob['api']['median'])}).")
    w("")
    w("`tmsnets.t_value(points, m)` (counts the points in every elementary interval; points of "
      "`construction('new', m)`, so t = 0 and all m + 1 shapes of volume 2^-m are counted):")
    w("")
    w("| m | t | time | ns per point | ns per point and shape |")
    w("|---|---|---|---|---|")
    ims = sorted(t4["interval"])
    for m in ims:
        s = t4["interval"][m]["sample"]
        n = 2**m
        w(f"| {m} | {t4['interval'][m]['t']} | {fmt_t(s.median)} (n={len(s.wall)}) | {s.median / n * 1e9:.1f} | "
          f"{s.median / n / (m + 1) * 1e9:.2f} |")
    e = fit_exponent(ims, [t4["interval"][m]["sample"].median for m in ims])
    big = [m for m in ims if m >= 14]
    e_big = fit_exponent(big, [t4["interval"][m]["sample"].median for m in big])
    w("")
    w(f"Growth exponent {e:.2f} over m = {ims[0]}..{ims[-1]} ({e_big:.2f} for m ≥ 14); the work is (m + 1)·2^m "
      "counter increments, i.e. n log n.")
    w("")

    # 5 ------------------------------------------------------------------
    t5 = res["threads"]
    w("## 5. One thread against two")
    w("")
    w(f"Each in a fresh subprocess with `RAYON_NUM_THREADS` set (rayon reads it once). Min distance: the 2^{t5['m_md']}"
      f" `new` net, torus; generation: 2^{t5['m_gen']} uint32 points. cKDTree's query with `workers=1/2` (the build is "
      "serial) for reference.")
    w("")
    w("| kernel | 1 thread | 2 threads | speed-up | cpu/wall at 1 | cpu/wall at 2 |")
    w("|---|---|---|---|---|---|")
    for key, name in (("md", "tmsnets.min_distance"), ("gen", "tmsnets.digital_net")):
        a, b = t5["rows"][1][key], t5["rows"][2][key]
        w(f"| {name} | {fmt_t(a.median)} (n={len(a.wall)}) | {fmt_t(b.median)} (n={len(b.wall)}) | "
          f"{a.median / b.median:.2f}× | {a.cpu_util:.2f} | {b.cpu_util:.2f} |")
    a, b = t5["kd_query"][1], t5["kd_query"][2]
    w(f"| cKDTree.query(k=2) | {fmt_t(a.median)} (n={len(a.wall)}) | {fmt_t(b.median)} (n={len(b.wall)}) | "
      f"{a.median / b.median:.2f}× | {a.cpu_util:.2f} | {b.cpu_util:.2f} |")
    w("")
    w("With other processes busy (see Load), a second thread can only help as far as a CPU is free.")
    w("")
    for key, name in (("md", "min distance"), ("gen", "generation")):
        a, b = t5["rows"][1][key], t5["rows"][2][key]
        summary.append((f"{name}: 1 thread / 2 threads", f"{a.median / b.median:.2f}×", "(report; ≤ 2×)", None))
    S = ["## Summary", "", "| measurement | measured | target | verdict |", "|---|---|---|---|"]
    S += [f"| {a} | {b} | {c} | {'–' if d is None else verdict(d)} |" for a, b, c, d in summary]
    S += ["", "Growth with m, the peers' settings and the load are in the sections below.", ""]
    L[summary_at:summary_at] = S
    return "\n".join(L) + "\n"


# ----------------------------------------------------------------------------- main


class Config:
    def __init__(self, quick: bool):
        self.quick = quick
        if quick:
            self.m_md, self.m_gen = 18, 24
            self.rep, self.rep_kd, self.rep_gen = 3, 1, 3
            self.kd_budget = 5.0
            self.growth_ms = list(range(10, 21, 2))
            self.kd_growth_budget = 4.0
            self.t_ms = list(range(10, 17, 2))
            self.timeit_repeat, self.timeit_scale = 3, 0.3
        else:
            self.m_md, self.m_gen = 20, 26
            self.rep, self.rep_kd, self.rep_gen = 5, 3, 5
            self.kd_budget = 20.0
            self.growth_ms = list(range(10, 27, 2))
            self.kd_growth_budget = 30.0
            self.t_ms = list(range(10, 21))
            self.timeit_repeat, self.timeit_scale = 7, 1.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes and few repeats (a smoke test, < 1 min)")
    ap.add_argument("--out", help="write the Markdown report here (default: stdout)")
    ap.add_argument("--json", help="also write the raw timings as JSON here")
    ap.add_argument("--wait-quiet", type=float, default=0.0, metavar="SECONDS",
                    help="before each section wait until other processes leave the CPUs idle, "
                         "at most SECONDS in all (default 0: do not wait)")
    ap.add_argument("--worker-threads", nargs=3, type=int, dest="worker_sizes", metavar=("M_MD", "M_GEN", "REP"),
                    help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker_sizes:
        worker_threads(args)
        return 0

    cfg = Config(args.quick)
    exe = sys.executable
    if exe.startswith(os.getcwd() + os.sep):
        exe = os.path.relpath(exe)
    script = os.path.relpath(os.path.abspath(__file__))
    command = " ".join(shlex.quote(a) for a in [exe, script] + list(sys.argv[1:] if argv is None else argv))
    command = f"cd {shlex.quote(os.getcwd())} && {command}"
    t_start = time.perf_counter()
    info = machine_info()
    log(f"tmsnets benchmarks ({'quick' if cfg.quick else 'full'}), loadavg {loadavg()}")
    res, loads = {}, {}
    meter = LoadMeter()
    whole = LoadMeter()
    global WAITER
    WAITER = waiter = QuietWaiter(args.wait_quiet)
    for key, title, fn in (("md", "1 min distance", section_min_distance), ("gen", "2 generation", section_generation),
                           ("growth", "3 growth", section_growth), ("t", "4 t", section_t),
                           ("threads", "5 threads", section_threads)):
        log(f"[{title}]")
        waiter.wait()
        meter.reset()
        waited0, other0 = waiter.total, waiter.other_seconds
        res[key] = fn(cfg)
        ld = loads[title] = meter.read()
        # Other processes' CPUs while we measured: leave out the time spent waiting for quiet.
        ld["waited"] = waiter.total - waited0
        busy_dt = ld["seconds"] - ld["waited"]
        ld["other_cpus"] = max(ld["other_seconds"] - (waiter.other_seconds - other0), 0.0) / busy_dt if busy_dt > 0 else 0.0
        log(f"  done in {loads[title]['seconds']:.1f} s, other CPUs busy {loads[title]['other_cpus']:.2f}")
    wr = whole.read()
    wr["waited"] = waiter.total
    busy_dt = wr["seconds"] - wr["waited"]
    wr["other_cpus"] = max(wr["other_seconds"] - waiter.other_seconds, 0.0) / busy_dt if busy_dt > 0 else 0.0
    loads = {"whole run": wr, **loads}
    total = time.perf_counter() - t_start
    text = report(cfg, info, res, loads, command, total)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text)
        log(f"wrote {args.out} ({total:.0f} s)")
    else:
        sys.stdout.write(text)
    if args.json:
        def enc(o):
            if isinstance(o, Sample):
                return o.to_json()
            if isinstance(o, tn.MinDistance):
                return o.d2
            return str(o)

        with open(args.json, "w") as fh:
            json.dump({"info": info, "loads": loads, "results": res}, fh, default=enc, indent=1)
    failed = [c for c in res["md"]["checks"] if not c["ok"]] + [c for c in res["growth"]["checks"] if not c["ok"]]
    failed += [r for r in res["gen"]["rows"] if not r["ok"]]
    if failed:
        log(f"MISMATCH: {failed}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
