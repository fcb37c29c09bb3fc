"""`tmsnets improve-digital`: local search over digitally shifted digital (0,m,2)-nets (i, C2·i ⊕ σ).

The search is `tmsnets::search::digital` (Rust): seeded climbs over (C2, σ) keeping t = 0 (eq. 3),
climb 0 from the paper's construction and the others from random t = 0 nets, optionally annealed;
and, with ``--all-shifts``, the exhaustive search over every σ of the best C2 found. The climbs are
independent, so a seed gives the same result on any number of threads.
"""
from __future__ import annotations

import datetime
import json
import sys
import time
from pathlib import Path

import click
import numpy as np

import tmsnets as tn

from . import _core
from .improve import packing_bound


def shifted_points(c2: list[int], shift: int, m: int) -> np.ndarray:
    """The points (i, C2·i XOR shift) from the core's generator (the paper's x_j(i) loop is its reference)."""
    pts = tn.digital_net([tn.anti_identity(m), list(c2)], m)
    pts[:, 1] ^= np.uint32(shift)
    return pts


def verify(c2: list[int], shift: int, m: int) -> tuple[int, int]:
    """(t, d2) recomputed by the core kernels: t by counting elementary intervals."""
    pts = shifted_points(c2, shift, m)
    return tn.t_value(pts, m), tn.min_distance2(pts, m)


def improve_digital(m: int, steps: int = 20000, restarts: int = 2, seed: int = 0, temp: float = 0.0,
                    all_shifts: bool = False) -> dict:
    if not 2 <= m <= 24:
        raise ValueError(f"--m must be in 2..24, got {m}")
    if steps < 1 or restarts < 1:
        raise ValueError("--steps and --restarts must be at least 1")
    if temp < 0:
        raise ValueError("--temp must be >= 0")
    if all_shifts and m > 20:
        raise ValueError("--all-shifts needs m <= 20 (4^m work)")
    t0 = time.monotonic()
    climbs = _core.digital_climb(m, seed, restarts, steps, temp)
    c2, shift, d2, count, start, evals, acc = max(climbs, key=lambda c: (c[2], -c[3]))
    if all_shifts:
        s, d2s, counts = _core.digital_best_shift(c2, m)
        if (d2s, -counts) > (d2, -count):
            shift, d2, count = s, d2s, counts
    t, d2_check = verify(c2, shift, m)
    if t != 0 or d2_check != d2:
        raise RuntimeError(f"internal error: the climb reported d2={d2}, recomputed t={t}, d2={d2_check}")
    base = tn.construction("new", m).d2()
    return {
        "m": m, "s": 2, "kind": "matrix", "matrices": [tn.anti_identity(m), list(c2)], "shift": shift,
        "d2": d2, "t": 0, "count": count, "packing_fraction": round(d2 / packing_bound(m), 6),
        "baseline_new_d2": base,
        "method": f"local search over (C2, digital shift) keeping t = 0, {restarts} climbs x {steps} moves, "
                  f"temperature {temp}" + (", then every shift of the best C2" if all_shifts else "")
                  + ("" if d2 > base else "; no better than the paper's construction"),
        "seed": seed, "climbs": [{"start": c[4], "d2": c[2], "count": c[3], "evaluations": c[5], "accepted": c[6]}
                                 for c in climbs],
        "seconds": round(time.monotonic() - t0, 2), "date": datetime.date.today().isoformat(),
    }


@click.command("improve-digital")
@click.option("--m", type=int, required=True, help="2^m points (2..24)")
@click.option("--steps", type=int, default=20000, show_default=True, help="moves per climb")
@click.option("--restarts", type=int, default=2, show_default=True, help="independent climbs (run in parallel)")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--temp", type=float, default=0.0, show_default=True,
              help="annealing: start temperature as a fraction of the start's d2 (0 = hill climbing)")
@click.option("--all-shifts", is_flag=True, help="then try every digital shift of the best C2 (m <= 20)")
@click.option("--threads", type=int, default=None, help="worker threads (default: all cores)")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="write the result JSON here")
@click.option("--json", "as_json", is_flag=True, help="print the result JSON on stdout")
def improve_digital_command(m, steps, restarts, seed, temp, all_shifts, threads, output, as_json):
    """Local search over digitally shifted digital (0,m,2)-nets, the nets a renderer makes with XORs."""
    from .cli import set_threads

    set_threads(threads)
    try:
        result = improve_digital(m, steps, restarts, seed, temp, all_shifts)
    except ValueError as e:
        raise click.UsageError(str(e)) from e
    argv = sys.argv[1:]
    result["command"] = "tmsnets " + " ".join(argv[argv.index("improve-digital"):] if "improve-digital" in argv else argv)
    if output:
        Path(output).write_text(json.dumps(result) + "\n")
    if as_json:
        click.echo(json.dumps(result))
    else:
        click.echo(f"m = {m}: d2 = {result['d2']} ({result['packing_fraction']:.4f} of the packing bound; "
                   f"the paper's construction: {result['baseline_new_d2']}), shift {result['shift']}, "
                   f"C2 = {result['matrices'][1]}, {result['seconds']} s")
