"""What every benchmark shares: progress on stderr, the Markdown section on stdout and, with --out,
appended to a file (BENCHMARKS.md is a log of dated sections, so a run adds one and never overwrites)."""
from __future__ import annotations

import sys


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def emit(text: str, out=None) -> None:
    print(text)
    if out:
        with open(out, "a") as f:
            f.write(text)
