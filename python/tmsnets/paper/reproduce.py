"""`tmsnets paper`: reproduce the paper's tables and figures into a folder, computed from scratch.

Everything is computed on the spot except the m = 7 exhaustive matrix search (about 1.5 minutes on
2 cores), which is read from the committed result file when it is there, and said so.
"""
from __future__ import annotations

import csv
import json
import time
from pathlib import Path

from .. import bounds, catalog, results
from ..api import construction
from ..search.driver import SearchSpec, run
from . import experiment as exp, figures, report, sequences, tables, tradeoff


def _write_table(out: Path, stem: str, rows: list[dict], markdown: str) -> list[Path]:
    (out / f"{stem}.md").write_text(markdown)
    (out / f"{stem}.json").write_text(json.dumps(rows, indent=1))
    with open(out / f"{stem}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(dict.fromkeys(k for r in rows for k in r)))  # rows may differ
        w.writeheader()
        w.writerows(rows)
    return [out / f"{stem}.{ext}" for ext in ("md", "json", "csv")]


def _search(m, space="t0", inner=None, floor=None):
    if floor is None:
        floor = construction("new", m).d2() if space == "t0" else 1
    spec = SearchSpec(kind="matrix", m=m, space=space, inner=tuple(inner) if inner else None, floor=floor,
                      depth=min(m, 2) if space != "restricted" else 1)
    return run(spec, progress=False)


def search_figures(step) -> tuple[list[dict], list[str]]:
    """The nets of Figs. 6–12 with their matrices: searched now, or read from results/ for m = 7."""
    notes, figs = [], []
    for fig, m in zip("6789", (2, 3, 4, 5)):
        r = _search(m)
        figs.append({"fig": fig, "m": m, "d2": r["d2"], "matrices": r["matrices"],
                     "title": f"Fig. {fig}: all matrix-generated (0,{m},2)-nets with maximal d_min"})
    r6 = _search(6)
    figs.append({"fig": "10", "m": 6, "d2": r6["d2"], "matrices": r6["matrices"],
                 "title": "Fig. 10: all matrix-generated (0,6,2)-nets with maximal d_min (lost in the text; found here)"})
    step("searched m = 2..6")
    f7 = results.path("matrix-t0-m7.json")
    if f7.exists():
        r7 = json.loads(f7.read_text())
        notes.append(f"Fig. 11 (m = 7) is read from the committed complete search {f7.name} "
                     f"(`{r7.get('command', 'tmsnets search matrix --m 7')}`, {r7['stats']['seconds']:.0f} s).")
    else:
        step("m = 7 search (no committed result found; about 1.5 minutes) ...")
        r7 = _search(7)
    figs.append({"fig": "11", "m": 7, "d2": r7["d2"], "matrices": r7["matrices"],
                 "title": "Fig. 11: all matrix-generated (0,7,2)-nets with maximal d_min (complete search of all 2^42 t = 0 matrices)"})
    restricted = []
    for m, inner in ((7, "eq5-m5"), (8, "new"), (9, "fig12-m7")):
        rr = _search(m, "restricted", inner=construction(inner, m - 2).matrices[1], floor=1)
        printed = list(construction(f"fig12-m{m}", m).matrices[1])
        restricted.append({"m": m, "d2": rr["d2"], "printed_found": printed in rr["matrices"], "optima": rr["count"]})
        # Show the paper's printed matrix when the search finds it among the optima, else the first optimum.
        figs.append({"fig": f"12-m{m}", "m": m, "d2": rr["d2"],
                     "matrices": [printed] if printed in rr["matrices"] else rr["matrices"][:1],
                     "title": f"Fig. 12: restricted search, m = {m} (around C^({m - 2}) = {inner})"})
    step("restricted searches m = 7, 8, 9")
    return figs, notes, restricted


def render_text(res: dict) -> str:
    """The rendered-image experiment's conclusion in words, computed from its numbers."""
    parts = []
    for scene, c in res["conclusion"].items():
        parts.append(f"{scene}: of {len(c['pairs'])} comparisons of two (0,m,2)-nets with different d_min at the "
                     f"same spp, the larger d_min gave significantly lower MSE in {c['lower']}, higher in "
                     f"{c['higher']}, no difference in {c['tie']} (geometric-mean MSE ratio "
                     f"{c['pair_ratio_geomean']:.3f}); 'best' over Mitsuba's independent sampler "
                     f"{c['best_vs_independent']:.3f}, over its best own sampler ({c['mitsuba_best']}) "
                     f"{c['best_vs_mitsuba_best']:.3f}, over Owen-scrambled Sobol' {c['best_vs_sobol_owen']:.3f}.")
    return " ".join(parts)


def reproduce(out: Path, max_m: int = 20, progress=print, experiment: bool = True, render: bool = True,
              quick: bool = False, pathtrace: bool = True, full: bool = False) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    written, sections = [], []
    t0 = time.time()

    def step(msg):
        progress(f"[paper {time.time() - t0:6.1f}s] {msg}")

    step(f"Table 1 (m = 2..{max_m}) ...")
    rows = tables.table1(2, max_m)
    written += _write_table(out, "table1", rows, tables.table1_markdown(rows))
    mismatches = [(r["m"], c) for r in rows for c in tables.TABLE1_COLUMNS if r.get(c + "_match") is False]
    step(f"Table 1 done; differences from the printed values: {mismatches or 'none'}")
    sections.append({"title": "Table 1: minimum distance of (0,m,2)-nets", "tables": ["table1.md"], "images": [],
                     "command": f"tmsnets table1 --max-m {max_m}",
                     "text": "Computed d2 (as √d2/2^m) for each construction, with ✓ where the paper's printed value "
                             "agrees and ✗ (printed value) where it does not. Part II's column is its construction computed "
                             "here on the standard torus (checked in the tests against a direct implementation of its "
                             "definition); 'best known' is this project's catalog."})

    step("Table 2 (exhaustive search over invertible C2, m = 2..6) ...")
    t2 = tables.table2()
    written += _write_table(out, "table2", t2, tables.table2_markdown(t2))
    sections.append({"title": "Table 2: matrix nets without t = 0", "tables": ["table2.md"], "images": [],
                     "command": "tmsnets search matrix --m M --any-t --floor 1",
                     "text": "The maximum d2 over all invertible C2 (C1 = J) and the t of every optimum. "
                             "The maxima agree with the paper; the t sets differ where marked ✗ "
                             "(the search lists every optimum, each t computed exactly and re-checked)."})

    step("Fig. 1 (elementary intervals) ...")
    fig1 = figures.fig1_intervals(out / "fig1_intervals.png")
    written += [fig1, fig1.with_suffix(".svg")]
    step("Fig. 2 (3x3 tilings of (0,6,2)-nets) ...")
    written.append(figures.fig2_tilings(out / "fig2_tilings.png"))
    step("Fig. 4 (d_min against m) ...")
    written.append(figures.fig4_dmin(out / "fig4_dmin.png", max_m=max_m))
    step("Fig. 5 (Fourier spectra of (0,10,2)-nets) ...")
    spectra = figures.fig5_spectra(out / "fig5_spectra.png")
    written += list(spectra) if isinstance(spectra, (list, tuple)) else [spectra]
    sections.append({"title": "Figures 1, 2, 4, 5", "tables": [],
                     "images": [Path(p).name for p in written if Path(p).suffix == ".png"],
                     "command": "tmsnets paper --out DIR", "text": "Fig. 1: one point in every elementary interval. "
                     "Fig. 2: periodic tilings. Fig. 4: d_min against m with the hexagonal packing bound. "
                     "Fig. 5: power spectra (inverted: darker is more energy), radial average and anisotropy."})

    step("Figs. 6-12 (searched nets) ...")
    figs, notes, restricted = search_figures(step)
    fig_paths = figures.fig_search_nets(out, figs)
    written += list(fig_paths)
    (out / "searches.json").write_text(json.dumps({"figures": figs, "restricted": restricted, "notes": notes}, indent=1))
    written.append(out / "searches.json")
    rtext = "; ".join(f"m = {r['m']}: d2 = {r['d2']} ({'the printed matrix is among the ' + str(r['optima']) + ' optima' if r['printed_found'] else 'printed matrix not found'})"
                      for r in restricted)
    sections.append({"title": "Figures 6-12: the searched nets with their generator matrices", "tables": [],
                     "images": [Path(p).name for p in fig_paths], "command": "tmsnets search matrix --m M; tmsnets search restricted --m M",
                     "text": " ".join(notes) + f" Restricted search (Fig. 12): {rtext}."})

    step("Beyond the paper: the catalog of best known nets and (0,m,3)-nets ...")
    cat_rows = [{"m": e["m"], "s": e["s"], "kind": e["kind"], "d2": e["d2"], "t": e["t"],
                 "packing_fraction": round(bounds.packing_fraction(e["d2"], e["m"], e["s"]), 4),
                 "method": e["method"]} for e in catalog.load() if e["m"] <= max_m]
    cat_md = ["| m | s | kind | d2 | fraction of the packing bound | how it was found |", "|---|---|---|---|---|---|"]
    cat_md += [f"| {r['m']} | {r['s']} | {r['kind']} | {r['d2']} | {r['packing_fraction'] or ''} | {r['method']} |"
               for r in cat_rows]
    written += _write_table(out, "catalog", cat_rows, "\n".join(cat_md) + "\n")
    t3 = tables.table3d(2, min(max_m, 16))
    written += _write_table(out, "table3d", t3, tables.table3d_markdown(t3))
    rec = tables.records(max_m)
    written += _write_table(out, "records", rec["s2"] + rec["s3"], tables.records_markdown(rec))
    sections.append({"title": "Beyond the paper: best known nets, and (0,m,3)-nets",
                     "tables": ["records.md", "catalog.md", "table3d.md"],
                     "images": [], "command": "tmsnets records; tmsnets catalog; tmsnets table3d",
                     "text": "The catalog holds the best net of each size this project knows (verified by the tests). "
                             "The 3-D table compares Sobol' (its first three dimensions, t = 1), the (0,m,3)-net "
                             "(i/2^m, Sobol' dims 1-2), Part II's LP extension and the best found, against the FCC "
                             "packing bound."})

    if experiment:
        step("Experiment: RQMC integration error against d_min ...")
        summary = exp.run_experiment(out, m_values=range(4, min(16, max_m) + 1),
                                     progress=lambda msg: step(f"  {msg}"))
        written += [out / n for n in ("experiment.md", "experiment.csv", "experiment.json", "experiment_convergence.png")]
        sections.append({"title": "The claim: does a larger d_min give lower integration error?",
                         "tables": ["experiment.md"], "images": ["experiment_convergence.png"],
                         "command": "tmsnets paper --out DIR", "text": summary.get("conclusion", "")})

    step(f"Discrepancy against minimum distance (m = 4..{max_m}) ...")
    tr = tradeoff.write_tradeoff(out, min_m=4, max_m=max_m)
    written += [Path(p) for p in tr["files"]]
    sections.append({"title": "Discrepancy next to the minimum distance", "tables": ["tradeoff.md"],
                     "images": ["tradeoff.png"], "command": "tmsnets analyze --construction NAME --m M --discrepancy",
                     "text": tr["conclusion"]["text"]})

    max_k = min(16, max_m)
    step(f"Progressive (0,2)-sequences: r_k of every prefix, k = 1..{max_k} ...")
    sq = sequences.compare(out, max_k=max_k)
    written += [Path(p) for p in sq["paths"]]
    sections.append({"title": "Progressive (0,2)-sequences: every prefix a net, every prefix far apart",
                     "tables": ["sequence_rk.md"], "images": ["sequence_rk.png", "sequence_spectra.png"],
                     "command": "tmsnets analyze --sequence FILE --json; tmsnets sequence best --m M",
                     "text": "r_k = d_min^2 · n · √3/2 (the fraction of the hexagonal packing bound) of the first "
                             "n = 2^k points of the shipped sequences, against pmj02, pmj02bn, Sobol' (plain and "
                             "Owen-scrambled) and the catalog's fixed-size net read as a sequence (whose prefixes "
                             "are not nets), and the worst d_min·√n over every prefix; last, for sample counts "
                             "that never pass 2^M, the best short sequences found against the long sets' prefixes."})

    if render:
        from . import render as render_exp  # Mitsuba is an optional extra: imported only when it is run

        step("Rendered images: MSE against spp in Mitsuba 3 (tmsnets_direct) ...")
        rd = render_exp.run(out, quick=quick)
        written += [Path(p) for p in rd["files"]]
        sections.append({"title": "Light transport: image error in a real renderer (Mitsuba 3)",
                         "tables": ["render_table.md"], "images": ["render_mse.png", "render_crops.png"],
                         "command": "tmsnets render --scene cornell-box --spp N --points NAME -o OUT.exr",
                         "text": render_text(rd)})

    if render and pathtrace:
        from . import pathtrace as pt

        step("Path tracing: Mitsuba's own `path` with the tmsnets sampler and the baselines ...")
        res = pt.run(out, quick=not full, full=full, tiny=quick)
        written += [Path(p) for p in res["files"]]
        sections.append({"title": "Path tracing: Mitsuba's `path` fed by the tmsnets sampler",
                         "tables": ["pathtrace_table.md"], "images": ["pathtrace_mse.png", "pathtrace_crops.png"],
                         "command": "tmsnets render --scene cornell-box --integrator path --spp 64 -o OUT.png",
                         "text": pt.text(res)})

    report.write_index(out, sections)
    written += [out / "index.html", out / "README.md"]
    step(f"done: {len(written)} files in {out}")
    return written
