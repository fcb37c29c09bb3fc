"""Build progressive (0,2)-sequences with the core's annealer: slices, progress, checkpoints, Ctrl-C, resume.

The search is `tmsnets::search::sequence` (Rust): per set one seeded chain of nested digit flips
(Owen scrambles with chosen bits) of Sobol's (0,2)-sequence at 32 bits, which keep every aligned
block a net, with one energy over every prefix level (pairs of the first 2^k points closer than a
common target on r_k). The result of a set depends only on (m, seed, set index, parameters, moves),
not on the thread count, the slicing or an interruption (the checkpoint holds the whole state).
"""
from __future__ import annotations

import hashlib
import json
import math
import time
from fractions import Fraction
from pathlib import Path

import numpy as np

from .. import _core
from ..bounds import least_s_for_r
from ..search import budget
from ..search.driver import StopOnSigint, call_in_thread, write_atomic
from .analysis import BITS, as_sequence

CHECKPOINT_VERSION = 3  # 2: the core's state holds the floor; 3: and the held levels
PARAM_NAMES = ("t_hi", "t_lo", "cycle", "focus", "deep", "coarse", "from_level", "grow", "aim", "floor", "hold", "keep")
R_SCALE = math.sqrt(3) / 2 / 2.0**64


def r_values(s_values) -> list[float]:
    """r_k = d2_k · 2^k · √3/2 on the unit torus, from the exact s_k = d2_k · 2^k on the 2^32 grid."""
    return [int(s) * R_SCALE for s in s_values]


def floor_s(r) -> int:
    """The smallest s = d2 · 2^M (d2 on the 2^32 grid) whose r = s · 2^-64 · √3/2 is at least the decimal r,
    exactly: the least s with 3 s^2 ≥ (2 r 2^64)^2."""
    if not 0 < Fraction(str(r)) < 1:
        raise ValueError(f"the floor on the full set's r must be in (0, 1), got {r}")
    return least_s_for_r(r, BITS)


def check(points: np.ndarray) -> list[int]:
    """Raise ValueError unless `points` (uint32 (2^M, 2)) is a (0,2)-sequence (counted); return s_k."""
    pts = np.ascontiguousarray(points, dtype=np.uint32)
    _core.check_sequence(pts)
    return [int(s) for s in _core.sequence_prefix_quality(pts)]


def save_checkpoint(path: Path, spec: dict, opt) -> None:
    words = np.asarray(opt.save(), dtype=np.uint64)
    head = json.dumps({"version": CHECKPOINT_VERSION, "spec": spec}).encode()
    write_atomic(path, len(head).to_bytes(8, "little") + head + words.tobytes())


def load_checkpoint(path: Path, spec: dict):
    data = Path(path).read_bytes()
    try:
        n = int.from_bytes(data[:8], "little")
        head = json.loads(data[8:8 + n])
        words = np.frombuffer(data[8 + n:], dtype=np.uint64)
    except (ValueError, UnicodeDecodeError) as e:
        raise ValueError(f"{path} is not a sequence build checkpoint") from e
    if head.get("version") != CHECKPOINT_VERSION:
        raise ValueError(f"{path}: unsupported checkpoint version {head.get('version')}")
    if head["spec"] != spec:
        diff = {k: (head["spec"].get(k), spec.get(k)) for k in sorted(set(head["spec"]) | set(spec))
                if head["spec"].get(k) != spec.get(k)}
        raise ValueError(f"{path} was written by a different run (checkpoint vs now: {diff})")
    return _core.SequenceOptimizer.restore(words.tolist())


class Interrupted(KeyboardInterrupt):
    """Ctrl-C: the checkpoint (if any) was written."""


def build(m: int, sets: int = 1, seed: int = 0, moves: int | None = None, seconds: float | None = None,
          checkpoint: str | Path | None = None, resume: bool = False, progress: bool = True,
          checkpoint_every: float = 60.0, start: np.ndarray | None = None, start_scramble: int = 0,
          **params) -> list[dict]:
    """Run the optimiser for `moves` moves per set (reproducible) or `seconds` of wall time; return per set
    {points, s, r, moves, ...} of the best state found, each re-checked by counting. `start`: a (0,2)-sequence
    of 2^m points (uint32 (2^m, 2)) every set starts from, instead of Sobol' scrambled per set; a shorter one
    (any (0,2)-sequence of 2^k points) is first extended by continuing its Owen scramble of Sobol' (`_core.extend_sequence`:
    it is first put in Sobol's labelling, which keeps every prefix's points and changes the order inside the other blocks). `start_scramble`:
    each set Owen-scrambles that many leading digits of the start with its own seed (the sets then differ at
    coarse scales rather than only by their moves)."""
    budget.check(m, (1, 20), sets, "sets", seconds, moves)
    unknown = set(params) - set(PARAM_NAMES)
    if unknown:
        raise ValueError(f"unknown parameters {sorted(unknown)}")
    params = {k: v for k, v in params.items() if v is not None}
    spec = {"m": m, "sets": sets, "seed": seed, "params": params}
    if start is None and start_scramble:
        raise ValueError("a start scramble needs a start sequence")
    if start is not None:
        start = as_sequence(start, BITS)  # integers below 2^32, (2^k, 2), k ≥ 1
        n = len(start)
        if n > 1 << m:
            raise ValueError(f"the start holds {n} points, more than 2^{m}")
        spec["start"] = hashlib.sha256(start.tobytes()).hexdigest()
        if not 0 <= start_scramble <= 32:
            raise ValueError(f"the start's scrambled leading digits must be in 0..32, got {start_scramble}")
        spec["start_scramble"] = start_scramble
        if n < 1 << m:  # a shorter start: continue its scramble of Sobol' (the same for every set)
            start = _core.extend_sequence(start, m, seed)
    ckpt = Path(checkpoint) if checkpoint else None
    if resume:
        if ckpt is None or not ckpt.exists():
            raise ValueError("--resume needs an existing --checkpoint FILE")
        opt = load_checkpoint(ckpt, spec)
    else:
        opt = _core.SequenceOptimizer(m, sets=sets, seed=seed, start=start, start_scramble=start_scramble, **params)
        if ckpt is not None:  # from the start: even a kill -9 leaves something to resume
            save_checkpoint(ckpt, spec, opt)
    from tqdm import tqdm

    per_set = lambda: min(st[0] for st in opt.status())  # noqa: E731
    start_moves = per_set()
    bar = tqdm(total=moves if moves is not None else None, initial=start_moves, unit="mv", unit_scale=True,
               disable=not progress, desc=f"sequence m={m}", dynamic_ncols=True)
    t0 = last_ckpt = time.monotonic()
    slice_moves = 20_000
    # Ctrl-C (or kill) sets the guard's token: the core stops between moves, and the loop ends, saves and
    # raises Interrupted here, never in the middle of a slice or a checkpoint. A second Ctrl-C aborts at
    # once (the last periodic checkpoint stays).
    with StopOnSigint() as guard:
        while not guard.requested:
            done = per_set()
            elapsed = time.monotonic() - t0
            if moves is not None and done >= moves:
                break
            if moves is None and elapsed >= seconds:
                break
            target = done + slice_moves if moves is None else min(moves, done + slice_moves)
            r0 = time.monotonic()
            call_in_thread(opt.run_to, target, guard.token)
            dt = time.monotonic() - r0
            # Slices of about a second: the clock, the bar and the checkpoint are looked at between them.
            if dt > 0:
                slice_moves = int(min(max(slice_moves * 1.0 / dt, 1_000), 100_000_000))
            now = per_set()
            bar.update(now - bar.n)
            st = opt.status()
            rs = [r_values(s[5]) for s in st]
            worst = min(min(r) for r in rs)
            k_worst = min(range(m), key=lambda k: min(r[k] for r in rs)) + 1
            bar.set_postfix_str(f"levels 1..{m}  min r_k {worst:.3f} (k={k_worst})  "
                                f"{(now - start_moves) * sets / max(time.monotonic() - t0, 1e-9) / 1e3:.0f} kmv/s")
            if ckpt is not None and time.monotonic() - last_ckpt >= checkpoint_every:
                save_checkpoint(ckpt, spec, opt)
                last_ckpt = time.monotonic()
    bar.close()
    if ckpt is not None:
        save_checkpoint(ckpt, spec, opt)
    if guard.requested:
        where = f"; resume with --resume --checkpoint {ckpt}" if ckpt is not None else " (no checkpoint was given)"
        raise Interrupted(f"interrupted after {per_set()} moves per set{where}")
    out = []
    for k, st in enumerate(opt.status()):
        pts = opt.best_points(k)
        s = check(pts)  # recounted and re-measured, independently of the annealer's books
        if s != [int(v) for v in st[5]]:
            raise RuntimeError(f"internal error: set {k}: the annealer's s_k differ from the recomputed ones")
        out.append({"set": k, "points": pts, "s": s, "r": r_values(s), "moves": st[0], "accepted": st[1]})
    return out
