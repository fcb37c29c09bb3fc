"""`tmsnets sequence build`: progressive (0,2)-sequences with every prefix's minimum distance maximised."""
from __future__ import annotations

import json
import time
from pathlib import Path

import click
import numpy as np

from tmsnets.sequence import build as run
from tmsnets.sequence import read_sequence
from tmsnets.sequence.build import Interrupted, floor_s

from .common import set_threads


def _out_path(pattern: str, k: int, sets: int) -> Path:
    if "{set}" in pattern:
        return Path(pattern.format(set=k))
    p = Path(pattern)
    return p if sets == 1 else p.with_name(f"{p.stem}-set{k}{p.suffix}")


def _keep_floors(specs, m: int) -> list[int] | None:
    """--keep K:R, ...: the least s_k of each level k = 1..max K (the largest R among the specs covering k)."""
    floors: list[int] = []
    for spec in specs:
        k, sep, r = spec.partition(":")
        try:
            k = int(k)
            f = floor_s(r)
        except (ValueError, ArithmeticError):
            raise click.UsageError(f"--keep takes K:R, a level K and a decimal R in (0, 1), got {spec!r}") from None
        if not sep or not 1 <= k <= m:
            raise click.UsageError(f"--keep takes K:R with K in 1..{m}, got {spec!r}")
        floors += [0] * (k - len(floors))
        floors[:k] = [max(a, f) for a in floors[:k]]
    return floors or None


@click.command("build")
@click.option("--m", type=int, required=True, help="2^m points (1..20)")
@click.option("--sets", type=int, default=1, show_default=True, help="independent sets (one chain each)")
@click.option("--moves", type=int, default=None, help="moves per set (reproducible)")
@click.option("--seconds", type=float, default=None, help="wall-time budget instead of --moves")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--threads", type=int, default=None, help="worker threads (the result does not depend on it)")
@click.option("--checkpoint", type=click.Path(dir_okay=False), default=None, help="state file, written every minute and on Ctrl-C")
@click.option("--resume", is_flag=True, help="continue from --checkpoint")
@click.option("--cycle", type=int, default=None, help="moves per temperature cycle")
@click.option("--t-hi", type=float, default=None, help="temperature at a cycle's start (units of one pair's full weight)")
@click.option("--t-lo", type=float, default=None, help="temperature at a cycle's end")
@click.option("--coarse", type=int, default=3, show_default=True, help="depths below m - coarse are proposed ever more rarely")
@click.option("--grow", type=int, default=8, show_default=True, help="level k joins the energy after grow * (2^k - 4) moves (0: all at once)")
@click.option("--start", type=click.Path(exists=True, dir_okay=False), default=None,
              help="start every set from this (0,2)-sequence (npy/json/txt/csv, 32-bit integers) instead of scrambled Sobol'; "
                   "one of 2^k < 2^m points is extended by continuing its Owen scramble of Sobol' (every prefix keeps its points)")
@click.option("--start-scramble", type=click.IntRange(0, 32), default=0, show_default=True,
              help="with --start: each set Owen-scrambles this many leading digits of it with its own seed (sets that differ at coarse scales)")
@click.option("--floor", type=str, default=None,
              help="keep the full set's r_m at least this (a decimal in (0,1), e.g. 0.8: the full set stays a good "
                   "fixed-size net) while the prefixes are improved; best with --start at such a net; turns --grow off")
@click.option("--hold", type=int, default=None,
              help="keep the first HOLD levels' r_k at least the start's (with --start: a good short sequence "
                   "stays the prefix while the levels above it are annealed)")
@click.option("--keep", multiple=True, metavar="K:R",
              help="keep every level k <= K at r_k >= R (repeatable, e.g. --keep 8:0.35 --keep 12:0.15: a staircase "
                   "of floors below the start's values, which leaves the prefix room to move where --hold does not)")
@click.option("-o", "--output", required=True, help="FILE.npy (uint32 (2^m, 2)); with several sets '{set}' in FILE, or -set<k> is appended")
@click.option("--json", "as_json", is_flag=True, help="print the result (per set: r_k, moves, files) as JSON")
def build(m, sets, moves, seconds, seed, threads, checkpoint, resume, cycle, t_hi, t_lo, coarse, grow, start, start_scramble, floor, hold, keep, output, as_json):
    """Anneal progressive (0,2)-sequences: every power-of-two prefix a (0,k,2)-net with large minimum distance."""
    if moves is not None and seconds is not None:
        raise click.UsageError("give --moves or --seconds, not both")
    if seed < 0:
        raise click.UsageError("--seed must be non-negative")
    if coarse < 0 or grow < 0 or (cycle is not None and cycle < 1):
        raise click.UsageError("--coarse and --grow must be non-negative, --cycle positive")
    try:
        floor_value = None if floor is None else floor_s(floor)
    except (ValueError, ArithmeticError):
        raise click.UsageError(f"--floor must be a decimal in (0, 1), got {floor!r}") from None
    if hold is not None and not 0 <= hold <= m:
        raise click.UsageError(f"--hold must be in 0..{m}, got {hold}")
    if hold and start is None:
        raise click.UsageError("--hold keeps levels of a given sequence: it needs --start")
    keep_values = _keep_floors(keep, m)
    set_threads(threads)
    if start is not None:
        start = read_sequence(start)
        if 1 <= m <= 20 and len(start) > 1 << m:
            raise click.UsageError(f"--start holds {len(start)} points, more than 2^{m}")
        if hold and 1 << hold > len(start):  # the levels above a shorter start are its random extension's
            raise click.UsageError(f"--hold {hold} needs a start of at least 2^{hold} points, got {len(start)}")
    t0 = time.monotonic()
    try:
        res = run(m, sets=sets, seed=seed, moves=moves, seconds=seconds, checkpoint=checkpoint, resume=resume,
                  cycle=cycle, t_hi=t_hi, t_lo=t_lo, coarse=coarse, grow=grow, start=start, start_scramble=start_scramble, floor=floor_value, hold=hold,
                  keep=keep_values)
    except Interrupted as e:  # the checkpoint is written; say how to go on, then exit 130
        click.echo(f"tmsnets: {e}", err=True)
        raise
    secs = time.monotonic() - t0
    summary = []
    for r in res:
        path = _out_path(output, r["set"], sets)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.save(path, np.ascontiguousarray(r["points"], dtype=np.uint32))
        summary.append({"set": r["set"], "file": str(path), "moves": r["moves"], "min_r": min(r["r"]),
                        "r": [round(v, 6) for v in r["r"]], "s": [str(v) for v in r["s"]]})
        if floor_value is not None:  # a start below the floor may never climb to it: say so, never hide it
            summary[-1]["floor_met"] = r["s"][-1] >= floor_value
            if not summary[-1]["floor_met"]:
                click.echo(f"tmsnets: warning: set {r['set']} did not reach the floor (r_{m} = {r['r'][-1]:.4f} < {floor})", err=True)
        if keep_values:
            missed = [k + 1 for k, f in enumerate(keep_values) if r["s"][k] < f]
            summary[-1]["keep_met"] = not missed
            if missed:
                click.echo(f"tmsnets: warning: set {r['set']} misses the --keep floor at level(s) {missed}", err=True)
    if as_json:
        click.echo(json.dumps({"m": m, "sets": sets, "seed": seed, "seconds": round(secs, 1), "results": summary}, indent=1))
    else:
        for s in summary:
            click.echo(f"set {s['set']}: min r_k {s['min_r']:.4f}  ({s['moves']} moves)  -> {s['file']}")
            click.echo("  r_k: " + " ".join(f"{v:.3f}" for v in s["r"]))
