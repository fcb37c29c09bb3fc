"""Command line of the progressive (0,2)-sequences: `tmsnets analyze --sequence FILE` and the
`tmsnets sequence` group (best, export, order, build)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from tmsnets.io import points as pointsio
from tmsnets import catalog
from tmsnets.sequence import BITS, EXPORT_FORMATS, analyze_sequence, best, export, read_sequence, short
from tmsnets.sequence.order import order_net

from .sequence_build import build as build_command

POINT_FORMATS = ("txt", "csv", "npy", "json")


def _analysis_text(a) -> str:
    lines = [f"points: 2^{a.m} = {a.n} ({a.bits}-bit coordinates)",
             f"(0,2)-sequence: {'yes' if a.is_sequence else 'no'}"]
    if a.first_bad_block:
        k, b = a.first_bad_block
        lines.append(f"first block that is not a net: 2^{k} points from index {b * 2**k} (block {b})")
    lines.append("| k | n | t | d2 | r_k |")
    lines.append("|---|---|---|---|---|")
    for p in a.prefixes:
        lines.append(f"| {p.k} | {p.n} | {p.t} | {'—' if p.d2 is None else p.d2} | "
                     f"{'—' if p.r is None else f'{p.r:.4f}'} |")
    w = a.worst
    lines.append(f"worst prefix: n = {w.n}, d2·n = {w.d2n}, d_min·√n = {w.dmin_sqrt_n:.6f}, r = {w.r:.6f}, "
                 f"pair {w.pair[0]}, {w.pair[1]}")
    return "\n".join(lines)


def analyze_sequence_file(path: str, as_json: bool) -> None:
    """`tmsnets analyze --sequence FILE`: the analysis of a progressive sequence, as JSON or a table."""
    a = analyze_sequence(read_sequence(path))
    if as_json:
        click.echo(json.dumps({"source": str(path), "kind": "sequence", **a.to_dict()}))
    else:
        click.echo(_analysis_text(a))


@click.group("sequence")
def sequence_group():
    """Progressive (0,2)-sequences: every prefix of 2^k points a (0,k,2)-net with a large minimum distance."""


sequence_group.add_command(build_command)


@sequence_group.command("best")
@click.option("--m", type=int, required=True, help="the first 2^m points (1..16; up to 20 with an m20 set)")
@click.option("--set", "set_", type=int, default=0, show_default=True, help="which shipped set")
@click.option("--format", "fmt", type=click.Choice(POINT_FORMATS), default="txt", show_default=True,
              help="json is always {m, bits, set, points} with integer coordinates")
@click.option("--integer", is_flag=True, help="32-bit integer coordinates instead of floats (value · 2^-32)")
@click.option("--short", "short_", is_flag=True,
              help="the best sequence of exactly 2^m points found (m = 4..8) instead of a prefix of a long set")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="file (default stdout)")
def best_cmd(m, set_, fmt, integer, short_, output):
    """The first 2^m points of a shipped sequence (or, with --short, the best 2^m-point sequence found)."""
    if short_ and set_:
        raise click.UsageError("--short has one sequence per m: no --set")
    pts = short(m) if short_ else best(m, set_)
    if fmt == "json":
        text = json.dumps({"m": m, "bits": BITS, "set": set_, "points": pts.tolist()}) + "\n"
        if output:
            Path(output).write_text(text)
        else:
            click.echo(text, nl=False)
        return
    pointsio.write_points(pts, BITS, fmt, output if output else sys.stdout, integer)


@sequence_group.command("export")
@click.option("--format", "fmt", type=click.Choice(EXPORT_FORMATS), default="c-header", show_default=True)
@click.option("--m", type=click.Choice(["16", "20"]), default="16", show_default=True, help="which sets: 2^m points")
@click.option("--name", default="TMSNets02Samples", show_default=True, help="the C array's name")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="file (default stdout)")
def export_cmd(fmt, m, name, output):
    """Every shipped set in one file: a C header `uint32_t name[sets][points][2]` (pbrt-v4's PMJ02BN
    shape and encoding: value · 2^-32 is the coordinate), a (sets, points, 2) .npy, or JSON."""
    export(fmt, output if output else sys.stdout, m=int(m), name=name)


@sequence_group.command("order")
@click.option("--m", type=int, default=None, help="order the catalog's best (0,m,2)-net")
@click.option("--input", "input_", type=click.Path(exists=True, dir_okay=False), default=None,
              help="order the net in this point file instead (as for `analyze --sequence`)")
@click.option("--bits", type=int, default=None, help="the input's grid: integers below 2^bits (default m for --m, 32 for --input)")
@click.option("--format", "fmt", type=click.Choice(POINT_FORMATS), default="json", show_default=True)
@click.option("--json", "as_json", is_flag=True, help="print the prefixes' r_k as JSON")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="write the ordered sequence here")
def order_cmd(m, input_, bits, fmt, as_json, output):
    """The best progressive order of a (0,m,2)-net: every aligned block a net, the prefixes' smallest
    r_k as large as any order of this net allows; or why the net has no such order."""
    if (m is None) == (input_ is None):
        raise click.UsageError("give exactly one of --m and --input")
    if m is not None:
        entry = catalog.best(m)
        pts, bits, source = catalog.entry_points(entry), m if bits is None else bits, f"catalog m={m}"
    else:
        bits = BITS if bits is None else bits
        pts, source = read_sequence(input_, bits), str(input_)
    o = order_net(pts, bits)
    r = [round(v, 6) for v in o.r]
    if output:
        if fmt == "json":
            Path(output).write_text(json.dumps({"m": len(r), "bits": BITS, "source": source,
                                                "points": o.points.tolist()}) + "\n")
        else:
            pointsio.write_points(o.points, BITS, fmt, output, True)
    if as_json:
        click.echo(json.dumps({"source": source, "m": len(r), "r": r, "min_r": min(r), "optimal": o.optimal}))
    else:
        click.echo(f"{source}: ordered into a (0,2)-sequence ({'best order of this net' if o.optimal else 'greedy where a block had several splits'})")
        click.echo("| k | r_k |\n|---|---|")
        for k, v in enumerate(r, 1):
            click.echo(f"| {k} | {v:.4f} |")
