"""The comparison for `tmsnets paper`: r_k of every prefix of 2^k points (k = 1..16) and the worst
d_min·√n over all prefixes, for the shipped sets against pmj02, pmj02bn, Sobol' (plain, Owen) and
the catalog's fixed-size net read as a sequence; a Markdown table, a figure of r_k, and radial power
spectra of a few prefixes; and the catalog's nets in the best progressive order they allow."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import catalog
from ..discrepancy import discrepancies
from ..sequence.analysis import BITS, analyze_sequence
from ..sequence.baselines import baseline
from ..sequence.order import NotOrderable, order_net
from ..sequence.sets import available_sets, available_shorts, load_set, short
from .figures import periodogram, plt, radial_stats

SPECTRUM_GRID = 10  # prefixes are drawn on a 2^10 × 2^10 grid for their periodograms


def catalog_as_sequence(m: int) -> np.ndarray:
    """The catalog's best (0,m,2)-net in its index order, on the 2^32 grid: its prefixes are not nets."""
    return np.ascontiguousarray(catalog.entry_points(catalog.best(m)).astype(np.uint32) << np.uint32(BITS - m))


def sequences(max_k: int = 16, seed: int = 0) -> dict[str, np.ndarray]:
    """Every sequence of the comparison, 2^max_k points each: shipped sets first."""
    out = {f"tmsnets set {k}": load_set(p)[: 2**max_k] for m, k, p in available_sets() if m == 16 and max_k <= m}
    for family in ("early", "full"):
        out.update({f"tmsnets {family} set {k}": load_set(p)[: 2**max_k]
                    for m, k, p in available_sets(family=family) if m == 16 and max_k <= m})
    for name in ("pmj02", "pmj02bn", "sobol", "sobol-owen"):
        out[name] = baseline(name, max_k, seed)
    out[f"catalog net m={max_k}"] = catalog_as_sequence(max_k)
    return out


def rows(seqs: dict[str, np.ndarray], progress=None) -> list[dict]:
    """Per sequence: r_k (k = 1..M), t_k, whether it is a (0,2)-sequence, and the worst prefix."""
    out = []
    for name, pts in seqs.items():
        a = analyze_sequence(pts)
        out.append({"name": name, "r": a.r[1:], "t": [p.t for p in a.prefixes[1:]], "d2": [p.d2 for p in a.prefixes[1:]],
                    "is_sequence": a.is_sequence, "first_bad_block": a.first_bad_block,
                    "worst_n": a.worst.n, "worst_d2n": a.worst.d2n, "worst_r": a.worst.r})
        if progress:
            progress(f"sequence comparison: {name} analysed")
    return out


def markdown(table: list[dict]) -> str:
    ks = range(1, len(table[0]["r"]) + 1)
    head = "| sequence | " + " | ".join(f"r_{k}" for k in ks) + " | worst r (n) | max t | (0,2)-seq. |"
    lines = [head, "|" + "---|" * (len(ks) + 4)]
    for r in table:
        cells = " | ".join(f"{v:.3f}" for v in r["r"])
        lines.append(f"| {r['name']} | {cells} | {r['worst_r']:.4f} ({r['worst_n']}) | {max(r['t'])} | "
                     f"{'yes' if r['is_sequence'] else 'no'} |")
    return ("r_k = d_min² · n · √3/2 of the first n = 2^k points on the unit torus (the fraction of the hexagonal "
            "packing bound); worst r: the smallest d_min² · n · √3/2 over every prefix n = 2..N, and its n; max t: "
            "the largest t among the power-of-two prefixes; (0,2)-seq.: every aligned block of 2^k points is a "
            "(0,k,2)-net.\n\n" + "\n".join(lines) + "\n")


DISCREPANCY_KS = (4, 8, 12, 16)
DISCREPANCY_METHODS = ("WD", "L2-star")


def discrepancy_rows(seqs: dict[str, np.ndarray], ks=DISCREPANCY_KS) -> dict[str, dict[str, list[float]]]:
    """Per sequence and method: the discrepancy (scipy.stats.qmc.discrepancy's definitions) of the first
    2^k points for each k; WD (wrap-around) is the torus's own, invariant under the toroidal shifts a
    renderer applies, as the toroidal d_min is."""
    out = {}
    for name, pts in seqs.items():
        per = [discrepancies(pts[: 2**k], BITS, DISCREPANCY_METHODS) for k in ks if 2**k <= len(pts)]
        out[name] = {mt: [d[mt] for d in per] for mt in DISCREPANCY_METHODS}
    return out


def discrepancy_markdown(drows: dict, ks=DISCREPANCY_KS) -> str:
    n = len(next(iter(drows.values()))[DISCREPANCY_METHODS[0]])
    ks = list(ks)[:n]
    head = "| sequence | " + " | ".join(f"{mt} k={k}" for mt in DISCREPANCY_METHODS for k in ks) + " |"
    lines = [head, "|" + "---|" * (1 + len(ks) * len(DISCREPANCY_METHODS))]
    for name, d in drows.items():
        lines.append(f"| {name} | " + " | ".join(f"{v:.3e}" for mt in DISCREPANCY_METHODS for v in d[mt]) + " |")
    return ("Discrepancies next to the distances, of the first 2^k points, as scipy.stats.qmc.discrepancy defines "
            "them (WD: the squared wrap-around L2 discrepancy, the torus's own; L2-star: the L2-star discrepancy "
            "itself), computed by `tmsnets.discrepancy`; smaller is better.\n\n" + "\n".join(lines) + "\n")


ERROR_KS = (4, 6, 8, 10, 12, 14, 16)


def integration_errors(seqs: dict[str, np.ndarray], ks=ERROR_KS, replicates: int = 64, seed: int = 2026,
                       instances: int = 16) -> dict[str, dict[str, list[float]]]:
    """Per sequence and integrand family of the paper's experiment (disk, half-plane, Gaussian, ramp):
    the RMSE of the first 2^k points as a quadrature rule, over `replicates` random toroidal shifts
    (Cranley–Patterson: each prefix keeps its toroidal d_min) and the family's instances. Every sequence
    gets the same shifts, so the comparison is paired."""
    from .experiment import _replicate_mses, _rng, make_integrands

    integrands = make_integrands(instances, seed)
    shifts = _rng(seed, 7).random((replicates, 2))
    out: dict = {}
    for name, pts in seqs.items():
        unit = pts.astype(np.float64) / 2.0**BITS
        per = {f.name: [] for f in integrands}
        for k in ks:
            if 2**k > len(unit):
                continue
            prefix = unit[: 2**k]
            mses, _ = _replicate_mses(lambda r: (prefix + shifts[r]) % 1.0, integrands, replicates, 2**k, 0)
            for f in integrands:
                per[f.name].append(float(math.sqrt(mses[f.name].mean())))
        out[name] = per
    return out


def errors_markdown(errs: dict, ks=ERROR_KS, ref: str = "pmj02bn") -> str:
    """The geometric mean over the integrand families of RMSE / RMSE(ref), per sequence and k."""
    fams = list(next(iter(errs.values())))
    n = len(errs[ref][fams[0]])
    ks = list(ks)[:n]
    lines = ["| sequence | " + " | ".join(f"k={k}" for k in ks) + " |", "|" + "---|" * (len(ks) + 1)]
    for name, per in errs.items():
        cells = []
        for i in range(n):
            logs = [math.log(per[f][i] / errs[ref][f][i]) for f in fams if per[f][i] > 0 and errs[ref][f][i] > 0]
            cells.append(f"{math.exp(sum(logs) / len(logs)):.2f}" if logs else "—")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return (f"Integration error of the prefixes: the RMSE of the first 2^k points as a quadrature rule for the "
            f"integrands of the paper's experiment ({', '.join(fams)}), over random toroidal shifts, divided by "
            f"{ref}'s RMSE and averaged geometrically over the families (below 1: smaller error than {ref}).\n\n"
            + "\n".join(lines) + "\n")


def _figure_rk(table: list[dict], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7.6, 4.4), dpi=150)
    for r in table:
        if r["name"].startswith(("tmsnets full set", "tmsnets early set")) and not r["name"].endswith(" 0"):
            continue  # one line of the full and the early family: their sets share their coarse structure
        ks = np.arange(1, len(r["r"]) + 1)
        shipped = r["name"].startswith("tmsnets")
        ax.semilogy(ks, np.maximum(r["r"], 1e-7), marker="o" if shipped else ".", lw=1.6 if shipped else 1.0,
                    ls="-" if shipped else "--",  # the colour cycle repeats after ten lines
                    ms=3, label=f"{r['name']} (worst {r['worst_r']:.3g})")
    ax.set_xlabel("k (prefix of n = 2^k points)")
    ax.set_ylabel(r"$r_k = d_{min}^2\, n\, \sqrt{3}/2$")
    ax.set_title("Minimum distance of every power-of-two prefix (fraction of the hexagonal packing bound)", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _figure_spectra(seqs: dict[str, np.ndarray], ks, path: Path) -> Path:
    g = SPECTRUM_GRID
    fig, axes = plt.subplots(1, len(ks), figsize=(4.0 * len(ks), 3.6), dpi=150, squeeze=False)
    for ax, k in zip(axes[0], ks):
        rmax = min(int(4 * 2 ** (k / 2)), 2 ** (g - 1) - 1)
        for name, pts in seqs.items():
            if name.startswith("catalog"):
                continue  # its prefixes are strips: their spectrum says nothing more than r_k
            P = periodogram(pts[: 2**k] >> np.uint32(BITS - g), g)
            r, mean, _ = radial_stats(P, rmax)
            ax.semilogy(r, np.maximum(mean, 1e-4), lw=0.9, label=name)
        ax.axvline(math.sqrt(2**k), color="0.5", ls="--", lw=0.8)
        ax.axhline(1.0, color="k", ls=":", lw=0.8)
        ax.set_title(f"prefix of 2^{k} points", fontsize=9)
        ax.set_xlabel("frequency |k|")
        ax.grid(True, alpha=0.3)
    axes[0][0].set_ylabel("radially averaged power")
    axes[0][-1].legend(fontsize=6, loc="lower right")
    fig.suptitle("Radial power spectra of prefixes (points on a 2^10 grid; dashed: √n; dotted: white noise)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def ordered_catalog(max_m: int = 11) -> str:
    """A Markdown table: for each m, the catalog's best net in the best order that makes it a
    (0,2)-sequence (sequence/order.py), or why it has none."""
    lines = ["| m | catalog r | orderable | best order's r_k, k = 1..m | smallest |", "|---|---|---|---|---|"]
    for m in range(2, max_m + 1):
        entry = catalog.best(m)
        pts = catalog.entry_points(entry)
        full = catalog.packing_fraction(entry["d2"], m)
        try:
            o = order_net(pts, m)
        except NotOrderable as e:
            lines.append(f"| {m} | {full:.3f} | no: {e} | — | — |")
            continue
        lines.append(f"| {m} | {full:.3f} | {'yes, forced' if o.optimal else 'yes, greedy'} | {' '.join(f'{v:.3f}' for v in o.r)} | {min(o.r):.3f} |")
    return ("The catalog's nets as sequences: every order of a net whose aligned blocks are all nets is a 2-colouring "
            "of the graph joining the two points of each elementary interval of volume 2^-(k-1); where it is connected (forced) "
            "the order is fixed up to which half comes first, and `tmsnets sequence order` tries every such choice. "
            "Even m: the record nets have no such order at all; odd m: the forced halves of a square-like net are "
            "rectangular, so r halves at each level below the full net.\n\n" + "\n".join(lines) + "\n")


def short_rows(max_m: int = 16, seed: int = 0) -> list[dict]:
    """For each shipped short sequence of 2^M points (M <= max_m): its smallest r_k over k = 1..M, against
    the first 2^M points of the best shipped set of each family and of pmj02bn and Sobol' (the same
    smallest r_k over k = 1..M). What a renderer that never passes 2^M samples gains by taking it."""
    def smallest(pts, m):
        return min(analyze_sequence(np.ascontiguousarray(pts[: 2**m])).r[1: m + 1])
    families = {f: [load_set(p) for mm, _, p in available_sets(family=f) if mm == 16] for f in ("balanced", "early")}
    out = []
    for m in (m for m in available_shorts() if m <= max_m):
        row = {"m": m, "short": smallest(short(m), m)}
        for f, ss in families.items():
            row[f] = max((smallest(p, m) for p in ss), default=None)
        for name in ("pmj02bn", "sobol"):
            row[name] = smallest(baseline(name, m, seed), m)
        out.append(row)
    return out


def short_markdown(rows_: list[dict]) -> str:
    cols = ("short", "balanced", "early", "pmj02bn", "sobol")
    lines = ["| 2^M points | best short sequence | best balanced set's prefix | best early set's prefix | pmj02bn | Sobol' |",
             "|---|---|---|---|---|---|"]
    for r in rows_:
        lines.append(f"| {2**r['m']} | " + " | ".join("—" if r[c] is None else f"{r[c]:.3f}" for c in cols) + " |")
    return ("For a sample count that never passes 2^M: the smallest r_k over k = 1..M of the best 2^M-point "
            "sequence found (`tmsnets sequence best --m M --short`) against the first 2^M points of the best "
            "shipped 2^16-point set of each family, pmj02bn and Sobol'.\n\n" + "\n".join(lines) + "\n")


def compare(out_dir, max_k: int = 16, seed: int = 0, spectrum_ks=(8, 10, 12), progress=None) -> dict:
    """Write sequence_rk.md, sequence_rk.png and sequence_spectra.png to `out_dir`; return the rows and paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    seqs = sequences(max_k, seed)
    table = rows(seqs, progress)
    md = out / "sequence_rk.md"
    drows = discrepancy_rows(seqs)
    errs = integration_errors(seqs)
    md.write_text("# Progressive (0,2)-sequences: r_k of every power-of-two prefix\n\n" + markdown(table)
                  + "\n" + discrepancy_markdown(drows) + "\n" + errors_markdown(errs) + "\n"
                  + ordered_catalog(min(11, max_k)) + "\n" + short_markdown(short_rows(max_k, seed)))
    paths = [md, _figure_rk(table, out / "sequence_rk.png"),
             _figure_spectra({n: p for n, p in seqs.items()
                              if not n.startswith("tmsnets") or n.endswith(" set 0")},
                             [k for k in spectrum_ks if k <= max_k], out / "sequence_spectra.png")]
    return {"rows": table, "discrepancy": drows, "errors": errs, "paths": paths}
