"""The committed results of long searches, shipped inside the package; the one place that finds them.

Every file is the JSON a search command wrote (`-o FILE`): the net(s), d2, whether the search was
complete, and the command, seed and time behind it. An installed package (`pip install .`) holds the
same files, so `tmsnets paper` and the catalog read them wherever tmsnets is installed.
"""
from __future__ import annotations

import json
from pathlib import Path

DIR = Path(__file__).resolve().parent


def path(name: str) -> Path:
    """The path of a committed result file by name (it may not exist)."""
    return DIR / name


def load(name: str) -> dict | None:
    """A committed result by file name, or None when it is not there."""
    p = path(name)
    return json.loads(p.read_text()) if p.is_file() else None


def glob(pattern: str) -> list[Path]:
    """Committed result files matching a glob pattern, sorted by name."""
    return sorted(DIR.glob(pattern))


def require(name: str, what: str, hint: str) -> dict:
    """A committed result that must be there: otherwise a ValueError saying `what` is missing and how
    to make it (`hint`)."""
    r = load(name)
    if r is None:
        raise ValueError(f"no {what} is shipped ({hint})")
    return r


def search_per_m(argv, description: str, module: str, search, pattern: str, options: dict, summary,
                 ms: range) -> int:
    """The command line of a small per-m search (``python -m MODULE --m M ... [--seed S]``): for each m,
    run ``search(m, **options, seed=...)`` and write its record, with the time and the command that
    reproduces it, as the committed result ``pattern.format(m=m)``; print ``summary(record)``."""
    import argparse
    import time

    from ..search.driver import write_atomic

    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--m", type=int, nargs="+", default=list(ms))
    for opt, default in options.items():
        ap.add_argument(f"--{opt}", type=int, default=default)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    for m in args.m:
        t0 = time.time()
        values = {opt: getattr(args, opt) for opt in options}
        r = search(m, **values, seed=args.seed)
        r["seconds"] = round(time.time() - t0, 1)
        flags = " ".join(f"--{opt} {v}" for opt, v in values.items())
        r["command"] = f"python -m {module} --m {m} {flags} --seed {args.seed}"
        write_atomic(path(pattern.format(m=m)), json.dumps(r, indent=1) + "\n")
        print(f"m = {m}: {summary(r)}, {r['seconds']} s", flush=True)
    return 0
