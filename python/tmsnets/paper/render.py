"""Does a larger minimum distance give a lower error in a rendered image? (the paper's closing question)

Every point set of ``tmsnets.mitsuba.pointsets`` (ours, Sobol'+Owen, random, jittered and Mitsuba's own
samplers) drives the same integrator, ``tmsnets_direct`` (direct light by emitter sampling, box pixel
filter), in two scenes built from Mitsuba's own shapes: ``cornell-box`` (an area light: soft shadows,
the emitter sample dominates) and ``edges`` (a point light over a rotated checkerboard and thin rods:
the error is pixel antialiasing of sharp edges). For spp = 4 … 1024 and several seeds, the error of an
image is its MSE (over pixels and RGB) against a reference: the mean of ``ref_renders`` independent
Sobol'+Owen renders of ``ref_spp`` each, whose own MSE is estimated from the spread of those renders
(variance of the mean per pixel) and reported beside the smallest measured error.

For one seed, our table sets (best, new, gk08, …) share the per-pixel shifts and index bijections
(common random numbers), so their differences are the nets' own. Mitsuba's samplers round some sample
counts (stratified 8 → 9, orthogonal 16 → 25, …): their curves use the spp they really rendered, and
the ratio table interpolates their log MSE linearly in log spp to the nominal spp (marked *).

Results are checkpointed in ``out_dir/render_cache/`` (a rerun continues); ``run`` returns a dict.
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..search.driver import write_atomic

SCENES = ("cornell-box", "edges")
NETS_FOR_DMIN = ("best", "new", "gk08", "sequence", "sequence-early", "sequence-full", "sobol-owen", "pmj02bn",
                 "jittered", "random")
SEQUENCES = ("sequence", "sequence-early", "sequence-full")  # our progressive families, each against pmj02bn
LOW_SPP = 16


def _settings(quick: bool) -> dict:
    if quick:
        return dict(size=12, spps=[4, 8, 16], seeds=[1, 2], ref_spp=256, ref_renders=2, crop=12, low_spp=4)
    return dict(size=64, spps=[2**k for k in range(2, 11)], seeds=[1, 2, 3, 4], ref_spp=8192, ref_renders=4,
                crop=32, low_spp=LOW_SPP)


class _Renderer:
    """One loaded scene per (scene, point set); images as float64 numpy arrays."""

    def __init__(self, size: int):
        import drjit as dr
        import mitsuba as mi

        import tmsnets.mitsuba as tm

        tm.ensure_variant()
        tm.register()
        mi.set_log_level(mi.LogLevel.Error)
        self.mi, self.dr, self.tm, self.size = mi, dr, tm, size
        self._scenes: dict = {}

    def render(self, scene: str, points: str, spp: int, seed: int) -> np.ndarray:
        key = (scene, points)
        if key not in self._scenes:
            d = self.tm.scenes.builtin(scene, self.size, self.size, {"type": "tmsnets_direct", "points": points})
            self._scenes[key] = self.mi.load_dict(d)
        img = self.mi.render(self._scenes[key], spp=spp, seed=seed)
        return np.asarray(img, dtype=np.float64)


def _reference(r: _Renderer, scene: str, cfg: dict, cache: Path) -> tuple[np.ndarray, float]:
    """Mean of independent Sobol'+Owen renders, and its own MSE (the per-pixel variance of the mean)."""
    f = cache / f"ref-{scene}-{cfg['size']}-{cfg['ref_spp']}x{cfg['ref_renders']}.npz"
    if f.exists():
        z = np.load(f)
        return z["mean"], float(z["mse"])
    imgs = np.stack([r.render(scene, "sobol-owen", cfg["ref_spp"], 10_000 + k) for k in range(cfg["ref_renders"])])
    mean = imgs.mean(axis=0)
    mse = float((imgs.var(axis=0, ddof=1) / len(imgs)).mean())
    np.savez(f, mean=mean, mse=mse)
    return mean, mse


def _fit_slope(spp: list[int], mse: list[float]) -> float:
    x, y = np.log2(np.asarray(spp, float)), np.log2(np.asarray(mse, float))
    return float(np.polyfit(x, y, 1)[0]) if len(x) >= 2 else float("nan")


def _at(spp_actual: list[int], mse: list[float], nominal: int) -> tuple[float, bool]:
    """MSE at the nominal spp: measured, or interpolated in log-log between the set's own points."""
    if nominal in spp_actual:
        return mse[spp_actual.index(nominal)], False
    x, y = np.log(np.asarray(spp_actual, float)), np.log(np.asarray(mse, float))
    return float(np.exp(np.interp(math.log(nominal), x, y))), True


def _torus_dmin(p: np.ndarray) -> float:
    from scipy.spatial import cKDTree

    d, _ = cKDTree(p % 1.0, boxsize=1.0).query(p % 1.0, k=2)
    return float(d[:, 1].min())


def _dmin(points: str, m: int, draws: int = 16) -> float | None:
    """Toroidal d_min of a set's 2^m points in one pixel: exact for the fixed tables (a toroidal shift
    keeps it); for the randomised sets (sobol-owen, jittered, random) the mean over ``draws`` draws;
    None for Mitsuba's samplers."""
    import tmsnets as tn
    import tmsnets.mitsuba as tm

    ps = tm.pointsets.get(points)
    n = 2**m
    rng = np.random.default_rng(m)
    if ps.kind == "table":
        return _torus_dmin(ps.base_points(m).astype(np.float64) * 2.0**-32)
    if ps.kind == "owen":
        base = tn.construction("sobol", m).points()
        return float(np.mean([math.sqrt(tn.min_distance2(tn.randomize.owen_scramble(base, m, k), m)) / n
                              for k in range(draws)]))
    if ps.kind == "random":
        return float(np.mean([_torus_dmin(rng.random((n, 2))) for _ in range(draws)]))
    if ps.kind == "jittered":
        a, b = tm.pointsets._grid(n)
        cells = np.stack(np.meshgrid(np.arange(a), np.arange(b), indexing="ij"), -1).reshape(-1, 2)
        return float(np.mean([_torus_dmin((cells + rng.random((n, 2))) / [a, b]) for _ in range(draws)]))
    return None


def run(out_dir, quick: bool = False, progress=None, **overrides) -> dict:
    """Render every (scene, point set, spp, seed), write figures, a markdown table and JSON into out_dir."""
    from tqdm import tqdm

    import tmsnets.mitsuba as tm

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cache = out / "render_cache"
    cache.mkdir(exist_ok=True)
    cfg = {**_settings(quick), **overrides}
    sets = [p for p in tm.available()]
    r = _Renderer(cfg["size"])
    ckpt = cache / f"mse-{cfg['size']}-{cfg['ref_spp']}x{cfg['ref_renders']}.json"
    done = json.loads(ckpt.read_text()) if ckpt.exists() else {}
    timing_file = cache / "seconds.json"
    spent = json.loads(timing_file.read_text()) if timing_file.exists() else {"wall": 0.0, "cpu": 0.0}
    t_start, c_start = time.perf_counter(), time.process_time()

    def save():
        write_atomic(ckpt, json.dumps(done))
        write_atomic(timing_file, json.dumps({"wall": spent["wall"] + time.perf_counter() - t_start,
                                               "cpu": spent["cpu"] + time.process_time() - c_start}))

    refs = {}
    for scene in SCENES:
        refs[scene] = _reference(r, scene, cfg, cache)
    save()

    jobs = [(s, p, n, seed) for s in SCENES for p in sets for n in cfg["spps"] for seed in cfg["seeds"]]
    bar = tqdm(jobs, desc="render experiment", file=sys.stderr, disable=progress is False, leave=False)
    last_save = time.perf_counter()
    try:  # Ctrl-C keeps every finished render: a rerun continues from the checkpoint
        for scene, points, spp, seed in bar:
            actual = tm.pointsets.get(points).sample_count(spp)
            key = f"{scene}|{points}|{actual}|{seed}"
            need_crop = spp == cfg["low_spp"] and seed == cfg["seeds"][0]
            crop_file = cache / f"crop-{scene}-{points.replace(':', '_')}-{cfg['size']}-{actual}.npy"
            if key in done and (not need_crop or crop_file.exists()):
                continue
            img = r.render(scene, points, actual, seed)
            done[key] = float(np.mean((img - refs[scene][0]) ** 2))
            if need_crop:
                np.save(crop_file, img)
            if time.perf_counter() - last_save > 5:
                save()
                last_save = time.perf_counter()
    finally:
        save()
    spent = json.loads(timing_file.read_text())

    # Collect: per scene and set, the actual spp and the mean (and s.e.) of the per-seed MSE.
    results: dict = {"settings": cfg, "sets": sets, "scenes": {}}
    for scene in SCENES:
        ref, ref_mse = refs[scene]
        per = {}
        for points in sets:
            actual = sorted({tm.pointsets.get(points).sample_count(n) for n in cfg["spps"]})
            mses, ses, by_seed = [], [], []
            for a in actual:
                v = np.array([done[f"{scene}|{points}|{a}|{s}"] for s in cfg["seeds"]])
                by_seed.append(v.tolist())
                mses.append(float(v.mean()))
                ses.append(float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan"))
            per[points] = {"spp": actual, "mse": mses, "se": ses, "by_seed": by_seed,
                           "slope": _fit_slope(actual, mses)}
        results["scenes"][scene] = {"reference_mse": ref_mse, "reference_spp": cfg["ref_spp"] * cfg["ref_renders"],
                                    "min_mse": min(min(v["mse"]) for v in per.values()), "sets": per}
    results["dmin"] = {str(n): {p: _dmin(p, int(math.log2(n))) for p in sets if p in NETS_FOR_DMIN}
                       for n in cfg["spps"]}
    results["conclusion"] = _conclude(results, cfg)
    # Wall and CPU seconds of all the rendering behind these results (summed over resumed runs).
    results["seconds"] = round(spent["wall"], 1)
    results["cpu_seconds"] = round(spent["cpu"], 1)

    files = [_plot_mse(results, out), _plot_crops(results, cfg, refs, cache, out)]
    md = _markdown(results, cfg)
    (out / "render_table.md").write_text(md)
    (out / "render_results.json").write_text(json.dumps(results, indent=1))
    results["files"] = [str(f) for f in files] + [str(out / "render_table.md"), str(out / "render_results.json")]
    return results


def _mitsuba_best(per: dict) -> str:
    """Mitsuba's own sampler (other than independent) with the lowest geometric-mean MSE over the spp."""
    cands = [p for p in per if p.startswith("mitsuba:") and p != "mitsuba:independent"]
    return min(cands, key=lambda p: float(np.mean(np.log(per[p]["mse"]))))


def _ratios(per: dict, base: str, spps: list[int]) -> dict:
    out = {}
    for p, v in per.items():
        row = []
        for n in spps:
            a, ia = _at(v["spp"], v["mse"], n)
            b, ib = _at(per[base]["spp"], per[base]["mse"], n)
            row.append((a / b, ia or ib))
        out[p] = row
    return out


def _conclude(results: dict, cfg: dict) -> dict:
    """Per scene: every pair of (0,m,2)-nets with different d_min at the same spp, compared by the
    per-seed log MSE ratio (paired: one seed gives our table sets the same shifts and bijections),
    95 % Student t interval over the seeds: 'lower' (the larger d_min has significantly lower MSE),
    'higher', or 'tie'. Plus geometric-mean ratios of best against the peers."""
    from itertools import combinations

    from scipy import stats

    nets = [p for p in ("best", "new", "gk08", "sequence", "sobol-owen") if p in results["sets"]]
    concl = {}
    k = len(cfg["seeds"])
    tcrit = float(stats.t.ppf(0.975, k - 1)) if k > 1 else float("inf")
    for scene, sr in results["scenes"].items():
        per = sr["sets"]
        pairs = []
        for n in cfg["spps"]:
            dm = results["dmin"][str(n)]
            for a, b in combinations(nets, 2):
                if dm.get(a) is None or dm.get(b) is None or abs(dm[a] - dm[b]) < 1e-12:
                    continue
                hi, lo = (a, b) if dm[a] > dm[b] else (b, a)
                i = per[hi]["spp"].index(n)
                r = np.log(np.asarray(per[hi]["by_seed"][i]) / np.asarray(per[lo]["by_seed"][i]))
                mean = float(r.mean())
                se = float(r.std(ddof=1) / math.sqrt(k)) if k > 1 else float("inf")
                verdict = "lower" if mean + tcrit * se < 0 else "higher" if mean - tcrit * se > 0 else "tie"
                pairs.append({"spp": n, "larger_dmin": hi, "smaller_dmin": lo, "dmin": [dm[hi], dm[lo]],
                              "mse_ratio": math.exp(mean), "verdict": verdict})
        mb = _mitsuba_best(per)

        def gm(a, b):
            return float(np.exp(np.mean([math.log(_at(per[a]["spp"], per[a]["mse"], n)[0] /
                                                  _at(per[b]["spp"], per[b]["mse"], n)[0]) for n in cfg["spps"]])))

        concl[scene] = {
            "pairs": pairs, "mitsuba_best": mb, "sequences": _sequences_vs_pmj02bn(results, per, cfg, tcrit),
            "lower": sum(p["verdict"] == "lower" for p in pairs),
            "higher": sum(p["verdict"] == "higher" for p in pairs),
            "tie": sum(p["verdict"] == "tie" for p in pairs),
            "pair_ratio_geomean": float(np.exp(np.mean([math.log(p["mse_ratio"]) for p in pairs]))) if pairs else None,
            "best_vs_sobol_owen_by_spp": {n: _at(per["best"]["spp"], per["best"]["mse"], n)[0] /
                                          _at(per["sobol-owen"]["spp"], per["sobol-owen"]["mse"], n)[0]
                                          for n in cfg["spps"]},
            **{f"best_vs_{q}": gm("best", p) for q, p in (("independent", "mitsuba:independent"),
                                                         ("mitsuba_best", mb), ("sobol_owen", "sobol-owen"),
                                                         ("new", "new"), ("gk08", "gk08"))},
        }
    return concl


def _sequences_vs_pmj02bn(results: dict, per: dict, cfg: dict, tcrit: float) -> dict:
    """Per progressive family of ours and spp: the MSE ratio against pmj02bn (geometric mean over the
    seeds, paired: one seed gives both tables the same shifts and bijections) and its 95 % verdict."""
    out = {}
    if "pmj02bn" not in per:
        return out
    k = len(cfg["seeds"])
    for fam in (f for f in SEQUENCES if f in per):
        row = {}
        for n in cfg["spps"]:
            i, j = per[fam]["spp"].index(n), per["pmj02bn"]["spp"].index(n)
            r = np.log(np.asarray(per[fam]["by_seed"][i]) / np.asarray(per["pmj02bn"]["by_seed"][j]))
            mean = float(r.mean())
            se = float(r.std(ddof=1) / math.sqrt(k)) if k > 1 else float("inf")
            row[str(n)] = {"mse_ratio": math.exp(mean),
                           "verdict": "lower" if mean + tcrit * se < 0 else "higher" if mean - tcrit * se > 0 else "tie"}
        out[fam] = row
    return out


def _label(p: str) -> str:
    return p.replace("mitsuba:", "mi:")


def _plot_mse(results: dict, out: Path) -> Path:
    """Top: MSE against spp, log–log, fitted slopes. Bottom: the same relative to `best` (its curve
    interpolated to the spp Mitsuba's samplers really rendered), where the small differences show."""
    from .figures import plt

    scenes = list(results["scenes"])
    fig, axes = plt.subplots(2, len(scenes), figsize=(6.2 * len(scenes), 8.4), dpi=110, squeeze=False,
                             gridspec_kw={"height_ratios": [3, 2]})
    for j, scene in enumerate(scenes):
        ax, rx = axes[0, j], axes[1, j]
        sr = results["scenes"][scene]
        best = sr["sets"]["best"]
        for p, v in sr["sets"].items():
            style = dict(marker="o", ms=3, lw=1.2)
            if p.startswith("mitsuba:"):
                style.update(ls="--", marker="s", ms=2.5, lw=0.9)
            if p == "best":
                style.update(color="k", lw=2.0, marker="x", ms=5)
            line, = ax.loglog(v["spp"], v["mse"], label=f"{_label(p)} ({v['slope']:+.2f})", base=2, **style)
            rel = [m / _at(best["spp"], best["mse"], n)[0] for n, m in zip(v["spp"], v["mse"])]
            keep = [(n, x) for n, x in zip(v["spp"], rel) if best["spp"][0] <= n <= best["spp"][-1]]
            if keep:
                rx.semilogx([n for n, _ in keep], [x for _, x in keep], base=2, color=line.get_color(),
                            **{k: w for k, w in style.items() if k != "color"})
        ax.axhline(sr["reference_mse"], color="0.6", lw=0.8, ls=":", label="reference's own MSE")
        ax.set_title(f"{scene}: MSE against spp (slope)")
        ax.set_ylabel("MSE against the reference")
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax.legend(fontsize=7, ncol=2)
        rx.set_yscale("log", base=2)
        rx.set_ylim(0.25, 8)
        rx.axhline(1.0, color="k", lw=0.8)
        rx.set_title(f"{scene}: MSE relative to best (off-scale: above 8)", fontsize=9)
        rx.set_xlabel("samples per pixel")
        rx.set_ylabel("MSE / MSE(best)")
        rx.grid(True, which="both", lw=0.3, alpha=0.5)
    fig.tight_layout()
    f = out / "render_mse.png"
    fig.savefig(f)
    plt.close(fig)
    return f


CROP_CENTRE = {"cornell-box": (0.72, 0.5), "edges": (0.5, 0.5)}  # (y, x): the floor's penumbrae; the middle


def _plot_crops(results: dict, cfg: dict, refs: dict, cache: Path, out: Path) -> Path:
    """At the low spp: per scene a row of crops (reference, then every set) and a row of error maps."""
    from .figures import plt

    import tmsnets.mitsuba as tm

    sets, c, n = results["sets"], cfg["crop"], cfg["low_spp"]
    scenes = list(results["scenes"])
    fig, axes = plt.subplots(2 * len(scenes), len(sets) + 1, figsize=(1.45 * (len(sets) + 1), 1.6 * 2 * len(scenes)),
                             dpi=110, squeeze=False)

    def tone(a):
        return np.clip(a, 0, 1) ** (1 / 2.2)

    for j, scene in enumerate(scenes):
        ref = refs[scene][0]
        h, w = ref.shape[:2]
        cy, cx = CROP_CENTRE.get(scene, (0.5, 0.5))
        y0 = min(max(int(cy * h) - c // 2, 0), max(h - c, 0))
        x0 = min(max(int(cx * w) - c // 2, 0), max(w - c, 0))
        sl = (slice(y0, y0 + c), slice(x0, x0 + c))
        imgs = {}
        for p in sets:
            a = tm.pointsets.get(p).sample_count(n)
            imgs[p] = np.load(cache / f"crop-{scene}-{p.replace(':', '_')}-{cfg['size']}-{a}.npy")[sl]
        vmax = max(float(np.abs(im - ref[sl]).mean(axis=2).max()) for im in imgs.values()) or 1.0
        top, bottom = axes[2 * j], axes[2 * j + 1]
        top[0].imshow(tone(ref[sl]), interpolation="nearest")
        top[0].set_title("reference", fontsize=7)
        top[0].set_ylabel(scene, fontsize=8)
        bottom[0].axis("off")
        bottom[0].text(0.5, 0.5, f"|error|\n(0 … {vmax:.2g})", ha="center", va="center", fontsize=7,
                       transform=bottom[0].transAxes)
        for i, p in enumerate(sets, start=1):
            err = np.abs(imgs[p] - ref[sl]).mean(axis=2)
            top[i].imshow(tone(imgs[p]), interpolation="nearest")
            top[i].set_title(f"{_label(p)}\n{tm.pointsets.get(p).sample_count(n)} spp", fontsize=6.5)
            bottom[i].imshow(err, cmap="magma", vmin=0, vmax=vmax, interpolation="nearest")
            bottom[i].set_title(f"MSE {float(np.mean((imgs[p] - ref[sl]) ** 2)):.2e}", fontsize=6.5)
    for ax in axes.flat:
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    f = out / "render_crops.png"
    fig.savefig(f)
    plt.close(fig)
    return f


def _markdown(results: dict, cfg: dict) -> str:
    spps = cfg["spps"]
    L = ["# Rendered-image error against spp (tmsnets_direct, Mitsuba 3)", "",
         f"{cfg['size']}×{cfg['size']} pixels, seeds {cfg['seeds']}, spp {spps[0]}…{spps[-1]}; "
         f"MSE over pixels and RGB against a reference of {cfg['ref_renders']} × {cfg['ref_spp']} spp "
         "(Sobol'+Owen). * = interpolated in log–log to the nominal spp (Mitsuba rounded the count).", ""]
    for scene, sr in results["scenes"].items():
        per = sr["sets"]
        mb = results["conclusion"][scene]["mitsuba_best"]
        L += [f"## {scene}", "",
              f"Reference: {sr['reference_spp']} spp, its own MSE {sr['reference_mse']:.3g}; smallest measured "
              f"MSE {sr['min_mse']:.3g} ({sr['min_mse'] / sr['reference_mse']:.0f}× the reference's).", ""]
        for base, title in (("mitsuba:independent", "MSE ratio against mitsuba:independent"),
                            (mb, f"MSE ratio against Mitsuba's best own sampler here ({mb})")):
            rat = _ratios(per, base, spps)
            L += [f"**{title}** (below 1: lower error)", "",
                  "| set | slope | " + " | ".join(str(n) for n in spps) + " |",
                  "|---|---|" + "---|" * len(spps)]
            for p, row in rat.items():
                cells = [f"{x:.3f}{'*' if interp else ''}" for x, interp in row]
                L.append(f"| {p} | {per[p]['slope']:+.2f} | " + " | ".join(cells) + " |")
            L.append("")
        L += ["MSE (mean over seeds ± standard error):", "",
              "| set | " + " | ".join(str(n) for n in spps) + " |", "|---|" + "---|" * len(spps)]
        for p, v in per.items():
            cells = []
            for n in spps:
                val, interp = _at(v["spp"], v["mse"], n)
                if interp:
                    cells.append(f"{val:.3g}*")
                else:
                    k = v["spp"].index(n)
                    cells.append(f"{v['mse'][k]:.3g} ± {v['se'][k]:.1g}")
            L.append(f"| {p} | " + " | ".join(cells) + " |")
        L.append("")
    seq = {scene: c["sequences"] for scene, c in results["conclusion"].items() if c.get("sequences")}
    if seq:
        L += ["## Progressive (0,2)-sequences against pmj02bn", "",
              "MSE ratio against pmj02bn at the same spp (geometric mean over the seeds; paired, since one seed "
              "gives every table set the same shifts and bijections); ↓ / ↑: significantly lower / higher "
              "(95 % paired t over the seeds).", "",
              "| scene | sequence | " + " | ".join(str(n) for n in spps) + " |", "|---|---|" + "---|" * len(spps)]
        mark = {"lower": "↓", "higher": "↑", "tie": ""}
        for scene, fams in seq.items():
            for fam, row in fams.items():
                L.append(f"| {scene} | {fam} | " + " | ".join(
                    f"{row[str(n)]['mse_ratio']:.3f}{mark[row[str(n)]['verdict']]}" for n in spps) + " |")
        L.append("")
    L += ["## d_min of a pixel's points (toroidal, unit torus; the mean over 16 draws for the randomised "
          "sobol-owen, jittered, random)", "",
          "| spp | " + " | ".join(p for p in next(iter(results["dmin"].values()))) + " |",
          "|---|" + "---|" * len(next(iter(results["dmin"].values())))]
    for n, row in results["dmin"].items():
        L.append(f"| {n} | " + " | ".join("-" if v is None else f"{v:.4f}" for v in row.values()) + " |")
    L += ["", "## Conclusion (computed)", ""]
    L += conclusion_text(results)
    return "\n".join(L) + "\n"


def conclusion_text(results: dict) -> list[str]:
    out = []
    for scene, c in results["conclusion"].items():
        sig = [p for p in c["pairs"] if p["verdict"] != "tie"]
        detail = "; ".join(f"{p['larger_dmin']} vs {p['smaller_dmin']} at {p['spp']} spp: ×{p['mse_ratio']:.2f}"
                           for p in sig) or "none"
        so = c["best_vs_sobol_owen_by_spp"]
        n_pairs = len(c["pairs"])
        ratio = c["pair_ratio_geomean"]
        top = str(max(int(n) for n in results["dmin"]))
        dm = results["dmin"][top]
        out.append(
            f"- **{scene}**: of {n_pairs} comparisons of two (0,m,2)-nets with different d_min at the same spp, "
            f"the larger d_min gave a significantly lower MSE in {c['lower']}, a significantly higher one in "
            f"{c['higher']}, and no significant difference in {c['tie']} (95 % paired t over the seeds); the "
            f"geometric-mean MSE ratio larger/smaller d_min is {ratio:.3f}. Significant ones: {detail}. "
            f"`best` against Sobol'+Owen (d_min {dm['best']:.4f} against {dm['sobol-owen']:.4f} at {top} spp): "
            f"{', '.join(f'{n}: {v:.2f}' for n, v in so.items())} (geometric mean {c['best_vs_sobol_owen']:.3f}); "
            f"against new {c['best_vs_new']:.3f}, gk08 {c['best_vs_gk08']:.3f}, mitsuba:independent "
            f"{c['best_vs_independent']:.3f}, Mitsuba's best own sampler here ({c['mitsuba_best']}) "
            f"{c['best_vs_mitsuba_best']:.3f}.")
    return out
