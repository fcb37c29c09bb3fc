"""Path tracing with Mitsuba's own ``path`` integrator: does a tmsnets sampler lower the image error?

The paper closes on "the realistic simulation of light transport". Here every sampler — ours
(``tmsnets`` with its strategies), the pbrt-v4 baselines implemented through the same plugin (ZSobol,
PaddedSobol = padded Sobol'+Owen, padded pmj02bn) and Mitsuba's own (independent, stratified,
multijitter, ldsampler; ``orthogonal`` is left out: it renders only prime-square counts, 64 → 121) —
feeds Mitsuba's unmodified ``path`` (max_depth 5) on four scenes with global illumination:
``cornell-box`` (Mitsuba's), ``veach-mis`` (glossy plates, after Veach), ``dof`` (thin lens) and
``edges`` (texture and hard-shadow edges).

Error of an image against the reference (the mean of many independent renders with Mitsuba's
``independent`` sampler): MSE over pixels and channels, and relMSE = (err² / (ref² + 0.01)), both with
the 0.1 % largest per-pixel errors trimmed (fireflies), as rendering papers report them. The
reference's own noise is estimated from the spread of its renders and reported beside the smallest
error measured. Per (scene, spp): the mean over seeds, ratios to the best baseline, and Welch's t on
the per-seed errors (seeds are independent between samplers). Slopes of log MSE against log spp,
crops and error maps, and render seconds per sampler.

Checkpointed in ``out_dir/pathtrace_cache/`` (a rerun continues; Ctrl-C keeps every finished render).
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..search.driver import write_atomic
from .render import _Renderer as _DirectRenderer

SCENES = ("cornell-box", "veach-mis", "dof", "edges")
MAX_DEPTH = 5
# name -> sampler dict (sample_count is added per render). Groups: ours, pbrt-v4's, Mitsuba's.
def _ours(strategy: str, points: str, randomize: str, group: int | None = None) -> dict:
    d = {"type": "tmsnets", "strategy": strategy, "points": points, "randomize": randomize}
    if group is not None:
        d["group"] = group
    return d


OURS = {
    "tmsnets": {"type": "tmsnets"},  # the defaults: padded, best, toroidal
    **{f"cascade3-{r}": _ours("cascade", "cascade3", r, 3) for r in ("owen", "digital", "toroidal")},
    **{f"best3-{r}": _ours("cascade", "best3", r, 3) for r in ("owen", "toroidal")},
    **{f"cascade-best-{r}": _ours("cascade", "best", r, 0) for r in ("owen", "digital", "toroidal")},
    "cascade-sobol-owen": _ours("cascade", "sobol", "owen", 0),
    **{f"padded-best-{r}": _ours("padded", "best", r) for r in ("owen", "digital")},  # toroidal: the default
    "padded-gk08-toroidal": _ours("padded", "gk08", "toroidal"),
    "padded-new-toroidal": _ours("padded", "new", "toroidal"),
    "padded-sobol-toroidal": _ours("padded", "sobol", "toroidal"),
    "padded-lp-toroidal": _ours("padded", "lp", "toroidal"),
    "padded-hammersley-toroidal": _ours("padded", "hammersley", "toroidal"),
    "padded-pascal-toroidal": _ours("padded", "pascal", "toroidal"),
    "padded-cascade3-toroidal": _ours("padded", "cascade3", "toroidal"),
    "padded-shiftvar-toroidal": _ours("padded", "shiftvar", "toroidal"),
}
PBRT = {
    "pbrt:zsobol": {"type": "tmsnets", "strategy": "zsobol", "points": "sobol", "randomize": "owen"},
    "pbrt:padded-sobol": {"type": "tmsnets", "strategy": "padded", "points": "sobol", "randomize": "owen"},
    "pbrt:pmj02bn": {"type": "tmsnets", "strategy": "padded", "points": "pmj02bn", "randomize": "toroidal"},
}
MITSUBA = {f"mitsuba:{s}": {"type": s} for s in ("independent", "stratified", "multijitter", "ldsampler")}
SAMPLERS = {**OURS, **PBRT, **MITSUBA}
# The quick default's: our strongest variants of the exploratory runs and every baseline.
QUICK = ["tmsnets", "cascade3-owen", "cascade3-digital", "cascade-best-toroidal", "padded-lp-toroidal",
         "padded-best-digital", *PBRT, *MITSUBA]
BASELINES = (*PBRT, *(s for s in MITSUBA if s != "mitsuba:independent"))
TRIM = 0.001  # the largest 0.1 % of per-pixel errors are left out


def settings(quick: bool = True, full: bool = False, tiny: bool = False) -> dict:
    if tiny:  # for the tests: every step runs, nothing is measured
        return dict(size=8, spps=[4, 16], seeds=[1, 2], ref_spp=256, ref_renders=4,
                    samplers=["tmsnets", "pbrt:zsobol", "pbrt:padded-sobol", "mitsuba:independent", "mitsuba:ldsampler"],
                    scenes=list(SCENES))
    if full:
        return dict(size=64, spps=[4, 16, 64, 256, 1024], seeds=list(range(1, 17)), ref_spp=4096, ref_renders=256,
                    samplers=list(SAMPLERS), scenes=list(SCENES))
    if quick:  # about 8 minutes on 2 cores
        return dict(size=24, spps=[4, 16, 64, 256], seeds=list(range(1, 9)), ref_spp=4096, ref_renders=64,
                    samplers=list(QUICK), scenes=list(SCENES))
    raise ValueError("choose quick or full")


class Renderer(_DirectRenderer):
    """Loaded scenes per (scene, sampler, spp); images as float64 arrays; seconds per render (Mitsuba
    set up as for the direct-light experiment's renderer)."""

    def sample_count(self, sampler: str, spp: int) -> int:
        spec = SAMPLERS[sampler]
        if spec["type"] == "tmsnets":
            return spp
        return self.tm.pointsets.get(f"mitsuba:{spec['type']}").sample_count(spp)

    def render(self, scene: str, sampler: str, spp: int, seed: int) -> tuple[np.ndarray, float]:
        key = (scene, sampler, spp)
        if key not in self._scenes:
            # One loaded scene at a time (jobs come grouped by scene, sampler and spp): hundreds of
            # loaded scenes in one process made every render several times slower.
            self._scenes.clear()
            d = self.tm.scenes.builtin(scene, self.size, self.size, {"type": "path", "max_depth": MAX_DEPTH})
            spec = dict(SAMPLERS[sampler], sample_count=spp)
            if spec["type"] == "tmsnets":
                spec["film_width"] = self.size
            d["sensor"]["sampler"] = spec
            self._scenes[key] = self.mi.load_dict(d)
        t0 = time.perf_counter()
        img = self.mi.render(self._scenes[key], spp=spp, seed=seed)
        self.dr.eval(img)
        self.dr.sync_thread()
        return np.asarray(img, dtype=np.float64), time.perf_counter() - t0


def errors(img: np.ndarray, ref: np.ndarray) -> tuple[float, float]:
    """(MSE, relMSE) over pixels and channels, the TRIM largest per-pixel errors left out."""
    se = ((img - ref) ** 2).mean(axis=-1).ravel()
    rel = (((img - ref) ** 2) / (ref**2 + 0.01)).mean(axis=-1).ravel()
    keep = max(1, int(round(len(se) * (1 - TRIM))))
    return float(np.sort(se)[:keep].mean()), float(np.sort(rel)[:keep].mean())


def reference(r: Renderer, scene: str, cfg: dict, cache: Path) -> tuple[np.ndarray, float]:
    """The mean of ref_renders independent renders of ref_spp, and its own MSE (variance of the mean)."""
    f = cache / f"ref-{scene}-{cfg['size']}-{cfg['ref_spp']}x{cfg['ref_renders']}.npz"
    if f.exists():
        z = np.load(f)
        return z["mean"], float(z["mse"])
    s1 = s2 = None
    n = cfg["ref_renders"]
    for k in range(n):
        img, _ = r.render(scene, "mitsuba:independent", cfg["ref_spp"], 100_000 + k)
        s1 = img if s1 is None else s1 + img
        s2 = img**2 if s2 is None else s2 + img**2
    mean = s1 / n
    var = np.maximum(s2 / n - mean**2, 0) * n / (n - 1)
    mse = float((var / n).mean())
    np.savez(f, mean=mean, mse=mse)
    return mean, mse


def run(out_dir, quick: bool = True, full: bool = False, tiny: bool = False, progress=None, **overrides) -> dict:
    """Render every (scene, sampler, spp, seed); write a table, figures and JSON into out_dir."""
    from tqdm import tqdm

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cache = out / "pathtrace_cache"
    cache.mkdir(exist_ok=True)
    cfg = {**settings(quick, full, tiny), **overrides}
    r = Renderer(cfg["size"])
    ckpt = cache / f"errors-{cfg['size']}-{cfg['ref_spp']}x{cfg['ref_renders']}.json"
    done = json.loads(ckpt.read_text()) if ckpt.exists() else {}
    refs = {}
    for scene in tqdm(cfg["scenes"], desc="references", file=sys.stderr, disable=progress is False, leave=False):
        refs[scene] = reference(r, scene, cfg, cache)
    jobs = [(sc, s, n, seed) for sc in cfg["scenes"] for s in cfg["samplers"] for n in cfg["spps"]
            for seed in cfg["seeds"]]
    bar = tqdm(jobs, desc="path tracing", file=sys.stderr, disable=progress is False, leave=False)
    last = time.perf_counter()
    try:
        for scene, sampler, spp, seed in bar:
            actual = r.sample_count(sampler, spp)
            key = f"{scene}|{sampler}|{actual}|{seed}"
            crop = cache / f"img-{scene}-{sampler.replace(':', '_')}-{cfg['size']}-{actual}.npy"
            want_img = seed == cfg["seeds"][0] and spp == cfg["spps"][1]
            if key in done and (not want_img or crop.exists()):
                continue
            if key not in done or want_img:
                img, secs = r.render(scene, sampler, actual, seed)
                mse, rel = errors(img, refs[scene][0])
                done[key] = {"mse": mse, "relmse": rel, "seconds": secs}
                if want_img:
                    np.save(crop, img.astype(np.float32))
            if time.perf_counter() - last > 5:
                write_atomic(ckpt, json.dumps(done))
                last = time.perf_counter()
    finally:
        write_atomic(ckpt, json.dumps(done))
    results = collect(done, cfg, refs, r)
    files = [plot_errors(results, out), plot_crops(results, cfg, refs, cache, out), plot_pixel_samples(out)]
    (out / "pathtrace_table.md").write_text(markdown(results))
    (out / "pathtrace_results.json").write_text(json.dumps(results, indent=1))
    results["files"] = [str(f) for f in files] + [str(out / "pathtrace_table.md"), str(out / "pathtrace_results.json")]
    return results


def collect(done: dict, cfg: dict, refs: dict, r: Renderer) -> dict:
    from scipy import stats

    res: dict = {"settings": cfg, "scenes": {}}
    for scene in cfg["scenes"]:
        per = {}
        for s in cfg["samplers"]:
            rows = []
            for n in cfg["spps"]:
                a = r.sample_count(s, n)
                v = [done[f"{scene}|{s}|{a}|{seed}"] for seed in cfg["seeds"]]
                mse = np.array([x["mse"] for x in v])
                rel = np.array([x["relmse"] for x in v])
                rows.append({"spp": a, "mse": float(mse.mean()), "mse_se": float(mse.std(ddof=1) / math.sqrt(len(mse))),
                             "relmse": float(rel.mean()), "by_seed": mse.tolist(),
                             "seconds": float(np.median([x["seconds"] for x in v]))})
            x = np.log2([row["spp"] for row in rows])
            slope = float(np.polyfit(x, np.log2([row["mse"] for row in rows]), 1)[0]) if len(rows) > 1 else float("nan")
            per[s] = {"rows": rows, "slope": slope}
        ref, ref_mse = refs[scene]
        smallest = min(row["mse"] for v in per.values() for row in v["rows"])
        comparisons = []
        for i, n in enumerate(cfg["spps"]):
            base = min((b for b in BASELINES if b in per), key=lambda b: per[b]["rows"][i]["mse"])
            ours = min((s for s in OURS if s in per), key=lambda s: per[s]["rows"][i]["mse"])  # noqa: B023
            a, b = np.array(per[ours]["rows"][i]["by_seed"]), np.array(per[base]["rows"][i]["by_seed"])
            p = float(stats.ttest_ind(a, b, equal_var=False).pvalue) if len(a) > 1 else float("nan")
            d = np.array(per["tmsnets"]["rows"][i]["by_seed"])
            pd = float(stats.ttest_ind(d, b, equal_var=False).pvalue) if len(a) > 1 else float("nan")
            comparisons.append({"spp": n, "best_baseline": base, "best_ours": ours,
                                "ratio": float(a.mean() / b.mean()), "p": p,
                                "default_ratio": float(d.mean() / b.mean()), "default_p": pd})
        res["scenes"][scene] = {"samplers": per, "reference_mse": ref_mse, "smallest_mse": smallest,
                                "reference_noise_ratio": ref_mse / smallest, "comparisons": comparisons}
    # One overall figure per sampler: geometric-mean MSE ratio to the best baseline over scenes and spp.
    for key, field in (("geomean_ratio_to_best_baseline", "mse"), ("geomean_relmse_ratio_to_best_baseline", "relmse")):
        gm = {}
        for s in cfg["samplers"]:
            logs = []
            for scene, sr in res["scenes"].items():
                for i, c in enumerate(sr["comparisons"]):
                    logs.append(math.log(sr["samplers"][s]["rows"][i][field]
                                         / sr["samplers"][c["best_baseline"]]["rows"][i][field]))
            gm[s] = float(math.exp(np.mean(logs)))
        res[key] = gm
    res["objective_study"] = objective_study(res, cfg)
    return res


DMIN_NETS = ("best", "gk08", "new", "sobol", "lp", "hammersley", "pascal", "cascade3", "shiftvar")  # padded, toroidal shift
PADDED_TOROIDAL = {"best": "tmsnets"}  # the default is padded-best-toroidal


def _net_of(name: str) -> str:
    return {v: k for k, v in PADDED_TOROIDAL.items()}.get(name) or name.split("-")[1]


def objective_study(res: dict, cfg: dict) -> list[dict]:
    """Which exact objective of a net predicts the image error? The same strategy (padded, toroidal
    shift: every pixel sees the net with its d_min and its shift variance) fed by nets that differ in
    them: Spearman's rank correlation with the MSE per (scene, spp) of the net's d2 (toroidal d_min²)
    and of its shift-variance figure of merit (tmsnets.shift_variance: smaller is better). A good
    objective has a negative correlation for d2 and a positive one for the figure of merit."""
    import tmsnets as tn
    from scipy import stats

    from .. import shift_variance
    from ..mitsuba import sampler as tms

    names = [PADDED_TOROIDAL.get(n, f"padded-{n}-toroidal") for n in DMIN_NETS]
    names = [x for x in names if x in cfg["samplers"]]
    if len(names) < 3:
        return []
    rows = []
    for i, n in enumerate(cfg["spps"]):
        m = n.bit_length() - 1
        d2, fom = {}, {}
        for name in names:
            t = tms.net_table(_net_of(name), m).astype(np.int64) >> (32 - m)
            d2[name] = tn.min_distance2(t, m)
            fom[name] = shift_variance.cross_term(t, m)  # ranks as the figure of merit does
        for scene, sr in res["scenes"].items():
            mse = [sr["samplers"][name]["rows"][i]["mse"] for name in names]

            def rho(obj):
                vals = [obj[x] for x in names]
                return float(stats.spearmanr(vals, mse).statistic) if len(set(vals)) > 1 else float("nan")

            rows.append({"scene": scene, "spp": n, "nets": [_net_of(x) for x in names],
                         "d2": [d2[x] for x in names], "mse": mse, "rho_d2": rho(d2), "rho_shift_variance": rho(fom)})
    return rows


def markdown(res: dict) -> str:
    cfg = res["settings"]
    lines = [f"Mitsuba `path` (max_depth {MAX_DEPTH}), {cfg['size']}×{cfg['size']} pixels, {len(cfg['seeds'])} seeds; "
             "MSE ×10⁴ (trimmed 0.1 %), mean over seeds. Reference: "
             f"{cfg['ref_renders']}×{cfg['ref_spp']} spp of `independent`.", ""]
    for scene, sr in res["scenes"].items():
        spps = cfg["spps"]
        lines += [f"### {scene} (reference noise / smallest error = {sr['reference_noise_ratio']:.3f})", "",
                  "| sampler | " + " | ".join(f"{n} spp" for n in spps) + " | slope | s/render |",
                  "|---|" + "---|" * (len(spps) + 2)]
        for s, v in sr["samplers"].items():
            cells = [f"{row['mse'] * 1e4:.3g}" + ("" if row["spp"] == n else f" ({row['spp']})")
                     for row, n in zip(v["rows"], spps)]
            secs = v["rows"][min(2, len(spps) - 1)]["seconds"]
            lines.append(f"| {s} | " + " | ".join(cells) + f" | {v['slope']:.2f} | {secs:.3f} |")
        lines += ["", "| spp | best baseline | best of ours | ratio (Welch p) | tmsnets default ratio (p) |",
                  "|---|---|---|---|---|"]
        for c in sr["comparisons"]:
            lines.append(f"| {c['spp']} | {c['best_baseline']} | {c['best_ours']} | {c['ratio']:.2f} ({c['p']:.2g}) | "
                         f"{c['default_ratio']:.2f} ({c['default_p']:.2g}) |")
        lines.append("")
    if res.get("objective_study"):
        st = res["objective_study"]
        lines += ["Which objective predicts the error? Nets padded with a toroidal shift (which keeps d_min and the "
                  f"shift variance): Spearman's rank correlation with the MSE over {', '.join(st[0]['nets'])} of "
                  "d2 (a good objective: negative) / of the shift-variance figure of merit (a good one: positive).", "",
                  "| scene | " + " | ".join(f"{n} spp" for n in cfg["spps"]) + " |", "|---|" + "---|" * len(cfg["spps"])]
        for scene in res["scenes"]:
            lines.append(f"| {scene} | " + " | ".join(f"{r['rho_d2']:+.2f} / {r['rho_shift_variance']:+.2f}"
                                                      for r in st if r["scene"] == scene) + " |")
        lines.append("")
    lines += ["Geometric-mean ratio to the best baseline (by MSE) of each (scene, spp), over all scenes and spp:", "",
              "| sampler | MSE ratio | relMSE ratio |", "|---|---|---|"]
    rel = res["geomean_relmse_ratio_to_best_baseline"]
    for s, g in sorted(res["geomean_ratio_to_best_baseline"].items(), key=lambda kv: kv[1]):
        lines.append(f"| {s} | {g:.2f} | {rel[s]:.2f} |")
    return "\n".join(lines) + "\n"


def plot_errors(res: dict, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenes = list(res["scenes"])
    fig, axes = plt.subplots(1, len(scenes), figsize=(4.2 * len(scenes), 3.8), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        for s, v in res["scenes"][scene]["samplers"].items():
            style = "-" if s in OURS else "--" if s in PBRT else ":"
            ax.loglog([r["spp"] for r in v["rows"]], [r["mse"] for r in v["rows"]], style, marker=".", label=s)
        ax.set_title(scene)
        ax.set_xlabel("spp")
        ax.set_ylabel("MSE")
    axes[0][-1].legend(fontsize=6)
    fig.tight_layout()
    f = out / "pathtrace_mse.png"
    fig.savefig(f, dpi=110)
    plt.close(fig)
    return f


def plot_crops(res: dict, cfg: dict, refs: dict, cache: Path, out: Path) -> Path:
    """Per scene: the reference, then for a few samplers the image at the second spp and its error map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    show = [s for s in ("tmsnets", "pbrt:zsobol", "pbrt:padded-sobol", "mitsuba:ldsampler", "mitsuba:independent")
            if s in cfg["samplers"]]
    n = cfg["spps"][1]
    scenes = list(res["scenes"])
    fig, axes = plt.subplots(len(scenes), 1 + 2 * len(show), figsize=(1.6 * (1 + 2 * len(show)), 1.7 * len(scenes)),
                             squeeze=False)
    for i, scene in enumerate(scenes):
        ref = refs[scene][0]
        vmax = None  # one colour scale per scene: the first sampler's 99th percentile of squared error
        axes[i][0].imshow(np.clip(ref, 0, 1) ** (1 / 2.2))
        axes[i][0].set_title("reference", fontsize=6)
        for k, s in enumerate(show):
            f = cache / f"img-{scene}-{s.replace(':', '_')}-{cfg['size']}-{n}.npy"
            if not f.exists():
                continue
            img = np.load(f)
            axes[i][1 + 2 * k].imshow(np.clip(img, 0, 1) ** (1 / 2.2))
            axes[i][1 + 2 * k].set_title(f"{s} {n} spp", fontsize=5)
            err = ((img - ref) ** 2).mean(-1)
            vmax = vmax or float(np.quantile(err, 0.99)) or None
            axes[i][2 + 2 * k].imshow(err, cmap="magma", vmin=0, vmax=vmax)
            axes[i][2 + 2 * k].set_title("squared error (one scale per row)", fontsize=5)
    for ax in axes.ravel():
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    f = out / "pathtrace_crops.png"
    fig.savefig(f, dpi=120)
    plt.close(fig)
    return f


def text(res: dict) -> str:
    """The experiment's result in words, computed from its numbers."""
    parts = []
    for scene, sr in res["scenes"].items():
        cs = ", ".join(f"{c['spp']} spp {c['default_ratio']:.2f}" + ("*" if c["default_p"] < 0.05 else "")
                       for c in sr["comparisons"])
        parts.append(f"{scene}: {cs} (vs {', '.join(sorted({c['best_baseline'] for c in sr['comparisons']}))})")
    g = res["geomean_ratio_to_best_baseline"]
    best = min(g, key=g.get)
    return ("MSE of the tmsnets sampler's default over the best baseline sampler of each (scene, spp), "
            "* where Welch's p < 0.05 — " + "; ".join(parts) + f". Over all scenes and spp the lowest geometric-mean "
            f"ratio is {best}'s, {g[best]:.2f}; the default's is {g['tmsnets']:.2f}.")


def pixel_samples(spec: dict, spp: int, dims: int, seed: int = 0) -> np.ndarray:
    """The first `dims` (even) dimensions of one pixel's spp samples from a sampler dict, as (spp, dims)
    floats, drawn by next_2d calls as ``path`` draws its pixel and light samples."""
    import drjit as dr
    import mitsuba as mi

    import tmsnets.mitsuba as tm

    tm.ensure_variant()
    tm.register()
    s = mi.load_dict(dict(spec, sample_count=spp))
    s.seed(seed, spp)
    cols = []
    for _ in range(dims // 2):
        p = s.next_2d()
        cols += [np.asarray(p.x, dtype=np.float64), np.asarray(p.y, dtype=np.float64)]
    dr.eval()
    return np.stack(cols, axis=1)


def plot_pixel_samples(out: Path, spp: int = 64) -> Path:
    """One pixel's samples, pair by pair, for the cascade (default), the padded best net and pbrt's
    PaddedSobol: which dimension pairs are nets and which are shuffled apart."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [("tmsnets default: padded best net, toroidal shift", {"type": "tmsnets"}),
            ("cascade of cascade3, groups of 3", dict(OURS["cascade3-owen"])),
            ("cascade of the max-d_min net, one group", dict(OURS["cascade-best-toroidal"])),
            ("pbrt-v4 PaddedSobol (padded Sobol'+Owen)", dict(PBRT["pbrt:padded-sobol"]))]
    pairs = [(0, 1), (1, 2), (0, 2), (2, 3), (0, 3)]
    fig, axes = plt.subplots(len(rows), len(pairs), figsize=(2.1 * len(pairs), 2.25 * len(rows)))
    m = spp.bit_length() - 1
    for i, (title, spec) in enumerate(rows):
        p = pixel_samples(spec, spp, 4)
        for k, (a, b) in enumerate(pairs):
            ax = axes[i][k]
            ax.scatter(p[:, a], p[:, b], s=5, c="k")
            ax.set_xlim(0, 1)
            ax.set_ylim(0, 1)
            ax.set_xticks(np.linspace(0, 1, 2**(m // 2) + 1), [])
            ax.set_yticks(np.linspace(0, 1, 2**(m - m // 2) + 1), [])
            ax.grid(True, lw=0.3)
            ax.set_aspect("equal")
            ax.set_title(f"dims ({a},{b})", fontsize=7)
        axes[i][0].set_ylabel(title, fontsize=6)
    fig.suptitle(f"One pixel's {spp} samples, drawn by two next_2d calls: (0,1) and (2,3) are requests, "
                 "the others cross them", fontsize=9)
    fig.tight_layout()
    f = out / "pathtrace_pixel_samples.png"
    fig.savefig(f, dpi=110)
    plt.close(fig)
    return f
