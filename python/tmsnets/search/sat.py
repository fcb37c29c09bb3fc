"""Progressive (0,2)-sequences by satisfiability: the clauses of `search/sequence_sat.rs` (one
variable per flip of an Owen scramble of Sobol', which every (0,2)-sequence is in Sobol's
labelling) solved by CaDiCaL through PySAT.

- A proof (cells read by their farthest points): "unsatisfiable" means no (0,2)-sequence of 2^m
  points, and so none longer, has r_k >= r for every k = 1..m.
- A construction (`construct`, cells read by their nearest points): a model is a real sequence;
  its points are placed at their cell centres and every r_k is recomputed exactly here.

CaDiCaL is deterministic, so the same input gives the same answer on any machine. A whole solve
has no checkpoint to resume from (its learned clauses are not saved); `seconds` bounds it instead,
and Ctrl-C stops it cleanly. A lazy solve checkpoints the pairs it has added, and resumes from them.
"""
from __future__ import annotations

import json
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tmsnets import _core
from tmsnets.bounds import least_s_for_r

from .driver import write_atomic

SOLVER = "cadical195"
SLICE_CONFLICTS = 500  # conflicts per solve call: seconds at most on the 10-million-clause encodings


class Interrupted(Exception):
    """Ctrl-C during a solve: the solver was stopped and nothing is known."""


@dataclass
class SatResult:
    m: int
    target: str
    cells: int
    construct: bool
    status: str  # "sat", "unsat" or "unknown" (the time ran out)
    seconds: float
    nvars: int
    nclauses: int
    points: np.ndarray | None = None  # the model at its cell centres (uint32, Sobol's labelling)
    r: list[float] = field(default_factory=list)  # r_k, k = 1..m, of those points
    reaches: bool | None = None  # every r_k >= target, decided exactly
    solve_seconds: float = 0.0  # of `seconds`, the time in the solver (the rest builds and loads the clauses)
    lazy: bool = False  # pairs added as the models violated them (solve_sequence)
    pairs: tuple[int, int] = (0, 0)  # pairs whose clauses were in, of all pairs
    rounds: int = 0  # lazy: how many times violated pairs were added

    @property
    def proved(self) -> bool:
        """A proof that no sequence reaches the target (only the farthest reading proves)."""
        return self.status == "unsat" and not self.construct

    def to_dict(self) -> dict:
        d = {"m": self.m, "target": self.target, "cells": self.cells, "construct": self.construct,
             "status": self.status, "proved": self.proved, "seconds": round(self.seconds, 3),
             "solve_seconds": round(self.solve_seconds, 3),
             "nvars": self.nvars, "nclauses": self.nclauses, "solver": SOLVER, "lazy": self.lazy,
             "pairs": list(self.pairs), "rounds": self.rounds}
        if self.points is not None:
            d.update({"r": [round(v, 6) for v in self.r], "min_r": round(min(self.r), 6),
                      "reaches": self.reaches, "points": self.points.tolist()})
        return d


def reaches(d2: int, n: int, target: str) -> bool:
    """Whether r = d2 · n · √3/2 (d2 on the 2^32 grid) is at least the decimal target, exactly:
    3 (d2 n)^2 >= (2 t 2^64)^2."""
    return d2 * n >= least_s_for_r(target, 32)


def _load(solver, clauses: np.ndarray) -> int:
    ends = np.flatnonzero(clauses == 0)
    start = 0
    for e in ends:
        solver.add_clause(clauses[start:e].tolist())
        start = e + 1
    return len(ends)


def write_dimacs(path, nvars: int, clauses: np.ndarray) -> None:
    """The clauses in DIMACS form (for any other solver, or a proof checker)."""
    ends = np.flatnonzero(clauses == 0)
    with open(path, "w") as f:
        f.write(f"p cnf {nvars} {len(ends)}\n")
        start = 0
        for e in ends:
            f.write(" ".join(map(str, clauses[start:e + 1].tolist())) + "\n")
            start = e + 1


def _conflicts(solver):
    solver.conf_budget(SLICE_CONFLICTS)
    return solver.solve_limited()


def _slice(pool, solver):
    """One slice of SLICE_CONFLICTS conflicts, run on the pool's one thread so that Ctrl-C waits for it."""
    # Called from the main thread, PySAT swaps in its own SIGINT handler for the call, which longjmps
    # out of CaDiCaL (from whichever thread gets the signal) and leaves the solver broken: later calls
    # or its deletion hang or crash. Called from another thread it leaves signals alone, so Python's
    # handler raises KeyboardInterrupt here in the main thread, and the slice (milliseconds) ends whole.
    future = pool.submit(_conflicts, solver)
    try:
        return future.result()
    except KeyboardInterrupt:
        future.result()
        raise


def _solve(pool, solver, deadline, progress, t0):
    """One solve, in slices: True, False, or None when the deadline passed."""
    # PySAT's CaDiCaL holds the GIL for a whole solve and has no interrupt(), so the solve runs in
    # slices of a fixed number of conflicts (CaDiCaL keeps what it learned between them): the clock
    # and Ctrl-C are looked at between slices, and the answer does not depend on the machine's speed.
    last = time.perf_counter()
    try:
        while True:
            if deadline is not None and time.perf_counter() >= deadline:
                return None
            answer = _slice(pool, solver)
            if answer is not None:
                return answer
            now = time.perf_counter()
            if progress and now - last >= 10:
                print(f"sat: solving, {now - t0:.0f} s", file=sys.stderr, flush=True)
                last = now
    except KeyboardInterrupt:
        raise Interrupted("stopped: the solver was interrupted, nothing is known (a solve cannot be resumed)") from None


def _read_checkpoint(path, question: dict) -> tuple[list[list[int]], int]:
    """The pairs a lazy solve of the same question had added (ValueError for any other file)."""
    try:
        saved = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        raise ValueError(f"cannot resume from {path}: {e}") from None
    if not isinstance(saved, dict) or {k: saved.get(k) for k in question} != question:
        raise ValueError(f"{path} is the checkpoint of another question (m, r, cells, construct), not this one")
    pairs = saved.get("pairs")
    n = 1 << question["m"]
    if not isinstance(pairs, list) or not all(isinstance(p, list) and len(p) == 2 and
                                              all(type(v) is int for v in p) and 0 <= p[0] < p[1] < n for p in pairs):
        raise ValueError(f"{path}: its pairs are not pairs i < j < {n}")
    rounds = saved.get("rounds", 0)
    return pairs, rounds if type(rounds) is int else 0


def _rounds(pool, solver, cnf, lazy, deadline, progress, t0, load_new, rounds, checkpoint, question, added):
    """Solve; with lazy, add the violated pairs and solve again until none is. (answer, rounds)."""
    while True:
        answer = _solve(pool, solver, deadline, progress, t0)
        if answer is not True or not lazy:
            return answer, rounds
        bad = cnf.violated_pairs(solver.get_model()[: cnf.nflips])
        if not bad:
            return answer, rounds
        cnf.add_pairs(bad)
        nclauses = load_new()
        rounds += 1
        if checkpoint:
            added.extend([i, j] for i, j in bad)
            write_atomic(checkpoint, json.dumps({**question, "rounds": rounds, "pairs": added}) + "\n")
        if progress:
            print(f"sat: round {rounds}: {len(bad)} pair{'s' if len(bad) != 1 else ''} violated, now {cnf.pairs[0]} "
                  f"of {cnf.pairs[1]} pairs, {nclauses} clauses, {time.perf_counter() - t0:.0f} s",
                  file=sys.stderr, flush=True)


def solve_sequence(m: int, target: str, cells: int, construct: bool = False,
                   seconds: float | None = None, progress: bool = False,
                   cnf_path=None, proof_path=None, lazy: bool = False, checkpoint=None,
                   resume: bool = False) -> SatResult:
    """Build the clauses and solve them (see the module docstring). Bad m, target or cells raise
    ValueError before any work; Ctrl-C raises Interrupted. `cnf_path` also writes the clauses
    (DIMACS); `proof_path` writes CaDiCaL's DRAT proof of unsatisfiability, if it finds one.

    `lazy` starts from no pair at all and adds, round by round, the clauses of the pairs the
    solver's model violates (read exactly, as every clause would read it), solving again with what
    was learned: unsatisfiable clauses are a subset of the whole encoding's, so still a proof, and
    a model that violates no pair is a model of the whole encoding. It needs a fraction of the
    memory when most pairs never come close. `cnf_path` then gets the clauses used, at the end.

    With lazy, `checkpoint` (a JSON file) gets the pairs added so far after every round, and
    `resume` starts from them: a stopped or timed-out solve resumes without finding those pairs
    again (what the solver learned is not kept: CaDiCaL cannot save it)."""
    from pysat.solvers import Solver

    from tmsnets.sequence import analyze_sequence

    if proof_path and lazy:
        raise ValueError("a DRAT proof is written for the whole encoding only, not with lazy")
    if (checkpoint or resume) and not lazy:
        raise ValueError("a checkpoint keeps the pairs of a lazy solve: use it with lazy")
    if resume and not checkpoint:
        raise ValueError("resume needs the checkpoint to resume from")
    question = {"m": m, "target": str(target), "cells": cells, "construct": construct}
    added: list[list[int]] = []
    rounds = 0
    if resume:
        added, rounds = _read_checkpoint(checkpoint, question)
    t0 = time.perf_counter()
    cnf = _core.SequenceCnf(m, str(target), cells, construct, lazy)
    if added:
        cnf.add_pairs([tuple(p) for p in added])
    if cnf_path and not lazy:
        write_dimacs(cnf_path, cnf.nvars, cnf.clauses())
    solver = Solver(name=SOLVER, with_proof=bool(proof_path))
    try:
        nclauses, offset = 0, 0

        def load_new():
            nonlocal nclauses, offset
            new = cnf.clauses_from(offset)  # the solver keeps its own copy: at cells 10 gigabytes
            offset += len(new)
            nclauses += _load(solver, new)
            return nclauses

        load_new()
        if progress:
            print(f"sat: {cnf.nvars} variables, {nclauses} clauses, {cnf.pairs[0]} of {cnf.pairs[1]} pairs "
                  f"({time.perf_counter() - t0:.1f} s to build)", file=sys.stderr, flush=True)
        solve_start = time.perf_counter()
        deadline = None if seconds is None else solve_start + seconds
        try:
            with ThreadPoolExecutor(max_workers=1, thread_name_prefix="cadical") as pool:
                answer, rounds = _rounds(pool, solver, cnf, lazy, deadline, progress, t0, load_new, rounds, checkpoint,
                                         question, added)
        except (Interrupted, KeyboardInterrupt):
            if checkpoint:
                try:  # what the file holds (a round's pairs may have been added but not yet written)
                    kept = len(_read_checkpoint(checkpoint, question)[0])
                except ValueError:
                    kept = 0
                raise Interrupted(f"stopped: nothing is known yet; {kept} pairs are kept in {checkpoint} "
                                  "(resume with --resume)") from None
            raise Interrupted("stopped: the solver was interrupted, nothing is known (a solve cannot be resumed)") from None
        solve_seconds = time.perf_counter() - solve_start
        if cnf_path and lazy:
            write_dimacs(cnf_path, cnf.nvars, cnf.clauses())
        status = {True: "sat", False: "unsat", None: "unknown"}[answer]
        if proof_path and status == "unsat":
            with open(proof_path, "w") as f:
                f.writelines(line + "\n" for line in solver.get_proof())
        result = SatResult(m, str(target), cells, construct, status, 0.0, cnf.nvars, nclauses,
                           solve_seconds=solve_seconds, lazy=lazy, pairs=cnf.pairs, rounds=rounds)
        if status == "sat":
            model = solver.get_model()
            pts = cnf.realize(model[: cnf.nflips])
            a = analyze_sequence(pts)
            if not a.is_sequence:  # cannot happen: every flip assignment is an Owen scramble
                raise RuntimeError("the model is not a (0,2)-sequence")
            result.points = pts
            prefixes = [p for p in a.prefixes if p.k >= 1]
            result.r = [p.r for p in prefixes]
            result.reaches = all(reaches(p.d2, p.n, target) for p in prefixes)
            if construct and not result.reaches:  # the nearest reading guarantees the target
                raise RuntimeError("a model of the nearest reading misses the target: the encoding is wrong")
    finally:
        solver.delete()
    result.seconds = time.perf_counter() - t0
    return result
