"""What every benchmark shares: progress on stderr, the Markdown section on stdout and, with --out,
appended to a file (a run appends its dated section and never overwrites; in BENCHMARKS.md the older section of
the same benchmark then moves to docs/results/benchmark-history.md)."""
from __future__ import annotations

import sys


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def emit(text: str, out=None) -> None:
    print(text)
    if out:
        with open(out, "a") as f:
            f.write(text)
