"""Command line of the progressive (0,2)-sequences: `tmsnets analyze --sequence FILE` and the
`tmsnets sequence` group (best, export, order, build, bound, sat, space)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from tmsnets.io import points as pointsio
from tmsnets import catalog
from tmsnets.sequence import BITS, EXPORT_FORMATS, analyze_sequence, best, export, read_sequence, short

from .common import write_text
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


def _family(full: bool, early: bool) -> str:
    """The family the --full / --early flags choose (balanced without either)."""
    if full and early:
        raise click.UsageError("--full and --early are different families: give one")
    return "full" if full else "early" if early else "balanced"


@sequence_group.command("best")
@click.option("--m", type=int, required=True, help="the first 2^m points (1..16; up to 20 with an m20 set)")
@click.option("--set", "set_", type=int, default=0, show_default=True, help="which shipped set")
@click.option("--format", "fmt", type=click.Choice(POINT_FORMATS), default="txt", show_default=True,
              help="json is always {m, bits, set, points} with integer coordinates (and family with --full or --early)")
@click.option("--integer", is_flag=True, help="32-bit integer coordinates instead of floats (value · 2^-32)")
@click.option("--short", "short_", is_flag=True,
              help="the best sequence of exactly 2^m points found (m = 4..10) instead of a prefix of a long set")
@click.option("--full", "full", is_flag=True,
              help="a set of the full family: its whole 2^16 points keep r_16 >= 0.8 (a good fixed-size net), the prefixes less")
@click.option("--early", "early", is_flag=True,
              help="a set of the early family: its first 256 points keep every r_k >= 0.359 (low sample counts), the longer prefixes a little less")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="file (default stdout)")
def best_cmd(m, set_, fmt, integer, short_, full, early, output):
    """The first 2^m points of a shipped sequence (or, with --short, the best 2^m-point sequence found;
    with --full, of a set whose full 2^16 points stay a good net; with --early, of a set whose first 256
    points are the best 256-point sequence found)."""
    if short_ and set_:
        raise click.UsageError("--short has one sequence per m: no --set")
    family = _family(full, early)
    if short_ and family != "balanced":
        raise click.UsageError(f"--short and --{family} are different sequences: give one")
    pts = short(m) if short_ else best(m, set_, family=family)
    if fmt == "json":
        doc = {"m": m, "bits": BITS, "set": set_, "points": pts.tolist()}
        if family != "balanced":
            doc["family"] = family
        text = json.dumps(doc) + "\n"
        write_text(text, output)
        return
    pointsio.write_points(pts, BITS, fmt, output if output else sys.stdout, integer)


@sequence_group.command("export")
@click.option("--format", "fmt", type=click.Choice(EXPORT_FORMATS), default="c-header", show_default=True)
@click.option("--m", type=click.Choice(["16", "20"]), default="16", show_default=True, help="which sets: 2^m points")
@click.option("--name", default=None,
              help="the C array's name (default TMSNets02Samples; with --full TMSNets02FullSamples, with --early TMSNets02EarlySamples)")
@click.option("--full", "full", is_flag=True, help="the full family (r_16 >= 0.8 for the whole set; m = 16)")
@click.option("--early", "early", is_flag=True, help="the early family (r_k >= 0.359 for k <= 8; m = 16)")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="file (default stdout)")
def export_cmd(fmt, m, name, full, early, output):
    """Every shipped set in one file: a C header `uint32_t name[sets][points][2]` (pbrt-v4's PMJ02BN
    shape and encoding: value · 2^-32 is the coordinate), a (sets, points, 2) .npy, or JSON."""
    export(fmt, output if output else sys.stdout, m=int(m), name=name, family=_family(full, early))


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
    from tmsnets.sequence.order import order_net  # scipy.sparse: loaded only for this command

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


@sequence_group.command("bound")
@click.option("--m", type=int, required=True, help="sequences of 2^m points (2..10)")
@click.option("--r", "target", required=True, help="the r_k every prefix k = 1..m must reach (decimal, e.g. 0.5)")
@click.option("--cells", type=int, default=None,
              help="depth of the cells the relaxation measures (side 2^-cells; m..14, default m); deeper is tighter and slower")
@click.option("--depth", type=int, default=12, show_default=True, help="shard prefix length")
@click.option("--batch", type=int, default=8, show_default=True,
              help="shards per batch (and per checkpoint); after a batch with a leaf the rest is skipped")
@click.option("--threads", type=int, default=None, help="worker threads (default: all cores)")
@click.option("--checkpoint", type=click.Path(dir_okay=False), default=None, help="checkpoint file (written after every batch)")
@click.option("--resume", is_flag=True, help="continue from --checkpoint")
@click.option("--dask", default=None, metavar="ADDR", help="run shards on a Dask scheduler (tcp://host:port, or 'local')")
@click.option("--no-progress", is_flag=True, help="no progress bar on stderr")
@click.option("--json", "as_json", is_flag=True, help="print the result as one JSON object")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="also write the JSON here")
def bound_cmd(m, target, cells, depth, batch, threads, checkpoint, resume, dask, no_progress, as_json, output):
    """Prove that no (0,2)-sequence of 2^m points has r_k >= R for every prefix k = 1..m.

    Branch and bound over the flips of an Owen scramble of Sobol' (which every (0,2)-sequence is,
    in Sobol's labelling: `tmsnets sequence space`). The first 2^m points of any longer sequence are
    such a sequence, so a proof bounds every (0,2)-sequence of 2^m points or more. Without a proof,
    the first configuration the cells cannot refute is placed at its cell centres and measured."""
    from tmsnets.search import driver

    from .common import command_line, emit_result, set_threads

    set_threads(threads)
    if not 2 <= m <= 10:
        raise click.UsageError(f"--m must be in 2..10, got {m}")
    cells = m if cells is None else cells
    spec = driver.SearchSpec(kind="sequence-bound", m=m, target=str(target), cells=cells, floor=1, depth=depth, batch=batch)
    try:
        driver.core_search(spec)  # bad --r or --cells: a one-line error before any work
        result = driver.run(spec, checkpoint=checkpoint, resume=resume, dask=dask, progress=not no_progress)
    except driver.Interrupted as e:
        click.echo(f"tmsnets: {e}", err=True)
        sys.exit(130)
    except ValueError as e:
        raise click.UsageError(str(e)) from None
    result["command"] = command_line()
    if output:
        Path(output).write_text(json.dumps(result, indent=1) + "\n")
    st = result["stats"]
    if result["proved"]:
        summary = (f"proved: no (0,2)-sequence of 2^{m} points has r_k >= {target} for every k = 1..{m} "
                   f"(cells 2^-{cells}, {st['nodes']} nodes, {st['seconds']} s)")
    elif not result["complete"]:
        summary = f"incomplete: {st['shards_done']} of {st['shards']} shards done"
    else:
        leaf = result["leaf"]
        summary = (f"not proved at cells 2^-{cells}: a configuration passes the relaxation; at its cell centres "
                   f"its smallest r_k is {leaf['min_r']} ({st['nodes']} nodes, {st['seconds']} s)")
    emit_result(result, output, as_json, write=False, summary=summary)


@sequence_group.command("sat")
@click.option("--m", type=int, required=True, help="sequences of 2^m points (2..10)")
@click.option("--r", "target", required=True, help="the r_k every prefix k = 1..m must reach (decimal, e.g. 0.5)")
@click.option("--cells", type=int, default=None,
              help="depth of the cells (side 2^-cells; m..14, default m + 3); deeper is tighter and bigger")
@click.option("--construct", is_flag=True,
              help="look for a sequence (cells read by their nearest points) instead of a proof (their farthest)")
@click.option("--seconds", type=float, default=None, help="stop the solver after this long (the answer is then unknown)")
@click.option("--lazy", is_flag=True,
              help="add each pair's clauses only once a model violates it (same answer, far less memory at deep cells)")
@click.option("--checkpoint", type=click.Path(dir_okay=False), default=None,
              help="with --lazy: keep the pairs added so far here (JSON, after every round)")
@click.option("--resume", is_flag=True, help="with --lazy: start from the pairs in --checkpoint")
@click.option("--cnf", "cnf_path", type=click.Path(dir_okay=False), default=None,
              help="also write the clauses here (DIMACS), for any other solver")
@click.option("--proof", "proof_path", type=click.Path(dir_okay=False), default=None,
              help="write the solver's DRAT proof here when it finds none (check it with drat-trim against --cnf)")
@click.option("--no-progress", is_flag=True, help="no progress lines on stderr")
@click.option("--json", "as_json", is_flag=True, help="print the result as one JSON object")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="write the result here (JSON; with a sequence found, its points as integers)")
def sat_cmd(m, target, cells, construct, seconds, lazy, checkpoint, resume, cnf_path, proof_path, no_progress, as_json,
            output):
    """Decide by SAT whether a (0,2)-sequence of 2^m points can have r_k >= R for every k = 1..m.

    The variables are the flips of an Owen scramble of Sobol' (every (0,2)-sequence is one, in
    Sobol's labelling: `tmsnets sequence space`); the clauses forbid every pair of points that is
    too close for the smallest prefix holding both, reading each point's cell of side 2^-cells.
    Without --construct, cells are read by their farthest points, so "unsatisfiable" proves that no
    sequence of 2^m points or more reaches R. With --construct, by their nearest points, so a model
    is a real sequence that reaches R (re-measured exactly). With --lazy, pairs join the clauses
    only when a model violates them, round after round, until none does or no model is left; its
    --checkpoint keeps those pairs, and --resume starts from them (the solver's learning is lost).
    CaDiCaL is deterministic: the same input gives the same answer; a whole solve cannot be
    resumed, --seconds bounds it."""
    from tmsnets.search import sat

    from .common import command_line, emit_result

    if not 2 <= m <= 10:
        raise click.UsageError(f"--m must be in 2..10, got {m}")
    if seconds is not None and not seconds > 0:
        raise click.UsageError(f"--seconds must be positive, got {seconds}")
    if proof_path and construct:
        raise click.UsageError("--proof is for proofs: not with --construct")
    if proof_path and lazy:
        raise click.UsageError("--proof is written for the whole encoding: not with --lazy")
    if (checkpoint or resume) and not lazy:
        raise click.UsageError("--checkpoint and --resume keep the pairs of a --lazy solve: add --lazy")
    if resume and not checkpoint:
        raise click.UsageError("--resume needs --checkpoint FILE")
    cells = m + 3 if cells is None else cells
    try:
        res = sat.solve_sequence(m, str(target), cells, construct=construct, seconds=seconds,
                                 progress=not no_progress, cnf_path=cnf_path, proof_path=proof_path, lazy=lazy,
                                 checkpoint=checkpoint, resume=resume)
    except sat.Interrupted as e:
        click.echo(f"tmsnets: {e}", err=True)
        sys.exit(130)
    except ValueError as e:
        raise click.UsageError(str(e)) from None
    result = {**res.to_dict(), "command": command_line()}
    if output:
        Path(output).write_text(json.dumps(result) + "\n")
    what = "a sequence (nearest points of the cells)" if construct else "the farthest points of the cells"
    if res.proved:
        used = f" of {res.pairs[0]} of {res.pairs[1]} pairs" if lazy else ""
        summary = (f"proved: no (0,2)-sequence of 2^{m} points has r_k >= {target} for every k = 1..{m} "
                   f"(cells 2^-{cells}, {res.nclauses} clauses{used}, {res.seconds:.1f} s)")
    elif res.status == "unsat":
        summary = (f"no sequence found at cells 2^-{cells}: the nearest points of the cells never all reach "
                   f"{target} (not a proof; deeper cells may find one) ({res.seconds:.1f} s)")
    elif res.status == "unknown":
        summary = f"unknown: the solver stopped after {res.seconds:.1f} s"
    else:
        summary = (f"{'found' if res.reaches else 'not proved:'} {what} satisfies every pair; at the cell centres "
                   f"its smallest r_k is {min(res.r):.4f} ({res.seconds:.1f} s)")
    emit_result(result, output, as_json, write=False, summary=summary)


@sequence_group.command("space")
@click.option("--levels", type=int, default=10, show_default=True, help="check levels 2..LEVELS (at most 20)")
@click.option("--json", "as_json", is_flag=True, help="one JSON object")
def space_cmd(levels, as_json):
    """Check that every (0,2)-sequence of up to 2^LEVELS points is an Owen scramble of Sobol' in
    Sobol's labelling: at each level the only y-pairing that keeps the prefix a net is p -> p ^ w_L."""
    import time

    from tmsnets import _core

    if not 2 <= levels <= 20:
        raise click.UsageError(f"--levels must be in 2..20, got {levels}")
    rows = []
    for level in range(2, levels + 1):
        t0 = time.perf_counter()
        sols = _core.sequence_pairings(level, 4)
        w = sols[0][0] if len(sols) == 1 else None
        forced = len(sols) == 1 and all(q == p ^ w for p, q in enumerate(sols[0]))
        rows.append({"level": level, "solutions": len(sols), "w": w, "forced": forced,
                     "seconds": round(time.perf_counter() - t0, 3)})
        if not as_json:
            click.echo(f"level {level}: {len(sols)} pairing(s){f', p -> p ^ {w}' if forced else ''} "
                       f"({rows[-1]['seconds']} s)")
    if as_json:
        click.echo(json.dumps({"levels": rows, "all_forced": all(r["forced"] for r in rows)}))
    elif all(r["forced"] for r in rows):
        click.echo(f"every (0,2)-sequence of up to 2^{levels} points is an Owen scramble of Sobol' in Sobol's labelling")
    else:
        click.echo("some level has another pairing: the flip space does not hold every (0,2)-sequence")
        sys.exit(1)
