"""Commands on single nets: points, analyze, export, constructions, best, catalog."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import click

import tmsnets as tn
from tmsnets import bounds, catalog, randomize
from tmsnets.discrepancy import discrepancies
from tmsnets.io import export as matrix_export, points as pointsio

from .common import POINT_FORMATS, net_from_options, progress, write_text
from .sequence import analyze_sequence_file


@click.command()
@click.option("--construction", "-c", required=True, help="hammersley, lp, sobol, new, gk08 or a printed matrix (fig7, ...)")
@click.option("--m", type=int, required=True, help="2^m points")
@click.option("--s", type=int, default=2, show_default=True, help="dimension (sobol: 1..21201)")
@click.option("--format", "fmt", type=click.Choice(POINT_FORMATS), default="txt", show_default=True)
@click.option("--integer", is_flag=True, help="integer coordinates on the 2^m grid instead of floats")
@click.option("--shift-seed", type=int, default=None, help="Cranley-Patterson rotation by a seeded random grid shift")
@click.option("--owen-seed", type=int, default=None, help="Owen scrambling with this seed")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="file (default stdout)")
def points(construction, m, s, fmt, integer, shift_seed, owen_seed, output):
    """Write the points of a construction."""
    net = tn.construction(construction, m, s)
    pts = net.points()
    if owen_seed is not None:
        pts = randomize.owen_scramble(pts, m, owen_seed)
    if shift_seed is not None:
        pts = randomize.cranley_patterson(pts, m, shift_seed)
    if output is None:
        pointsio.write_points(pts, m, fmt, sys.stdout, integer)
    else:
        pointsio.write_points(pts, m, fmt, output, integer)


@click.command()
@click.argument("points_file", required=False, type=click.Path())
@click.option("--m", type=int, default=None, help="2^m points / grid")
@click.option("--construction", "-c", default=None)
@click.option("--s", type=int, default=2, show_default=True)
@click.option("--matrices", type=click.Path(), default=None, help="generator matrices file (json, dnet, latnetbuilder)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--sequence", "sequence_file", type=click.Path(), default=None,
              help="analyse FILE as a progressive sequence (2^M points, 32-bit integers or floats that are "
                   "multiples of 2^-32): every prefix's t, d2, r_k, every aligned block, the worst prefix")
@click.option("--discrepancy", "with_disc", is_flag=True,
              help="also the L2 discrepancies L2-star, CD, WD, MD (scipy's definitions)")
def analyze(points_file, m, construction, s, matrices, as_json, sequence_file, with_disc):
    """t, toroidal and Euclidean minimum distance of a point set or a net (or of a progressive sequence)."""
    if sequence_file is not None:
        if points_file or construction or matrices:
            raise click.UsageError("give --sequence FILE alone, not with a points file, --construction or --matrices")
        return analyze_sequence_file(sequence_file, as_json)
    if points_file is not None:
        if construction or matrices:
            raise click.UsageError("give a points file or --construction or --matrices, not several")
        if m is None:
            raise click.UsageError("--m is required with a points file")
        pts = pointsio.read_points(points_file, m)
        info = {"source": str(points_file), "kind": "points"}
        t = tn.t_value(pts, m)
    else:
        net = net_from_options(construction, m, s, matrices)
        m = net.m
        pts = net.points()
        info = {"source": net.name, "kind": net.kind}
        t = net.t()
        if net.matrices is not None:
            info["matrices"] = [list(c) for c in net.matrices]
            info["invertible"] = [bool(tn._core.is_invertible(list(c), m)) for c in net.matrices]
    n, s = pts.shape
    result = {"m": m, "n": n, "s": s, "t": t, **info}
    if s in (2, 3):
        tor = tn.min_distance(pts, m, torus=True)
        euc = tn.min_distance(pts, m, torus=False)
        result.update(
            d2_torus=tor.d2, d2_euclid=euc.d2, dmin_torus=tor.dmin, dmin_euclid=euc.dmin,
            pairs_torus=tor.count, pair_torus=list(tor.pair), pairs_euclid=euc.count, pair_euclid=list(euc.pair),
        )
        if s == 2:
            result["packing_bound_d2"] = bounds.hexagonal_d2_floor(m)
    if with_disc:
        result["discrepancy"] = discrepancies(pts, m)
    if as_json:
        click.echo(json.dumps(result))
    else:
        for k, v in result.items():
            if k != "matrices":
                click.echo(f"{k}: {v}")


@click.command()
@click.option("--construction", "-c", default=None)
@click.option("--m", type=int, default=None)
@click.option("--s", type=int, default=2, show_default=True)
@click.option("--matrices", type=click.Path(), default=None, help="read matrices from a file instead")
@click.option("--format", "fmt", type=click.Choice(["json", "rows", "c-header", "dnet", "latnetbuilder", "utk"]), default="json", show_default=True)
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None)
def export(construction, m, s, matrices, fmt, output):
    """Generator matrices as JSON, 0/1 rows, a C header (32-bit columns) or another tool's format."""
    net = net_from_options(construction, m, s, matrices)
    if net.matrices is None:
        raise click.UsageError(f"'{net.name}' is a permutation net: it has no generator matrices (use `points`)")
    text = matrix_export.render(net.m, [list(c) for c in net.matrices], fmt, name=net.name)
    write_text(text, output)


@click.command("constructions")
def list_constructions():
    """List the construction names."""
    for name in tn.CONSTRUCTIONS:
        click.echo(name)
    for name, m, _, d2 in tn.printed_matrices():
        click.echo(f"{name}  (m = {m}, printed d2 = {d2})")


@click.command()
@click.option("--m", type=int, required=True)
@click.option("--s", type=int, default=2, show_default=True)
@click.option("--format", "fmt", type=click.Choice(POINT_FORMATS + ("matrices",)), default="txt", show_default=True,
              help="points, or (matrix nets) the generator matrices as JSON")
@click.option("--integer", is_flag=True, help="integer coordinates on the 2^m grid")
@click.option("--json", "as_json", is_flag=True, help="one JSON object: m, d2, t, matrices or y, provenance")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None)
def best(m, s, fmt, integer, as_json, output):
    """The best known net of a size, from the catalog shipped with tmsnets."""
    e = catalog.best(m, s)
    if as_json:
        out = {k: v for k, v in e.items() if not k.endswith("_zlib")}
        if e["kind"] == "permutation":
            out["y"] = catalog.entry_y(e)
            if "z_zlib" in e:
                out["z"] = catalog.decode_y(e["z_zlib"])
        out["packing_fraction"] = bounds.packing_fraction(e["d2"], m, s)
        text = json.dumps(out) + "\n"
        write_text(text, output)
        return
    if fmt == "matrices":
        if e["kind"] != "matrix":
            raise click.UsageError(f"the best m={m} net is a permutation net: it has no generator matrices")
        text = matrix_export.render(m, e["matrices"], "json", name=f"best-m{m}")
        write_text(text, output)
        return
    pts = catalog.entry_points(e)
    pointsio.write_points(pts, m, fmt, output if output else sys.stdout, integer)


@click.command("catalog")
@click.option("--json", "as_json", is_flag=True)
@click.option("--s", type=int, default=None, help="only this dimension")
@click.option("--rebuild", type=click.Path(file_okay=False, exists=True), default=None, metavar="RESULTS_DIR",
              help="rebuild the shipped catalog from the constructions and the result files in RESULTS_DIR")
def catalog_cmd(as_json, s, rebuild):
    """The catalog: best known d2 per m, with the fraction of the hexagonal packing bound."""
    if rebuild:
        path = catalog.write(catalog.build(Path(rebuild)))
        progress(f"catalog: wrote {path}")
    rows = []
    for e in catalog.load():
        if s is not None and e["s"] != s:
            continue
        rows.append({"m": e["m"], "s": e["s"], "kind": e["kind"], "d2": e["d2"], "t": e["t"],
                     "packing_fraction": round(bounds.packing_fraction(e["d2"], e["m"], e["s"]), 4),
                     "method": e["method"].split(" (")[0] if len(e["method"]) > 60 else e["method"]})
    if as_json:
        click.echo(json.dumps(rows))
        return
    click.echo("| m | s | kind | d2 | fraction of packing bound | how it was found |")
    click.echo("|---|---|---|---|---|---|")
    for r in rows:
        click.echo(f"| {r['m']} | {r['s']} | {r['kind']} | {r['d2']} | {r['packing_fraction']:.3f} | {r['method']} |")
