"""What the commands share: the point formats, progress lines, the thread pool, nets from options."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import click

import tmsnets as tn
from tmsnets.io import formats

POINT_FORMATS = ("txt", "csv", "npy", "json")


def progress(msg: str) -> None:
    """One progress line on stderr."""
    click.echo(msg, err=True)


def set_threads(threads: int | None) -> None:
    """Size the core's thread pool; must run before any other core call of the command (the pool is
    fixed at its first use)."""
    if threads is None:
        return
    if threads < 1:
        raise click.UsageError("--threads must be at least 1")
    got = tn._core.set_num_threads(threads)
    if got != threads:
        raise click.UsageError(f"--threads {threads}: the thread pool was already started with {got} threads")


def command_line(name: str | None = None) -> str:
    """The command that is running, as 'tmsnets NAME ARGS' (recorded in result files)."""
    argv = sys.argv[1:]
    if name is not None and name in argv:
        argv = argv[argv.index(name):]
    return "tmsnets " + " ".join(argv)


def net_from_options(construction: str | None, m: int | None, s: int, matrices: str | None) -> tn.Net:
    """The net named by --construction/--m/--s, or read from a --matrices file."""
    if matrices:
        mm, mats = formats.read_matrices(matrices, m=m)
        return tn.Net(Path(matrices).name, mm, matrices=tuple(tuple(c) for c in mats))
    if construction is None:
        raise click.UsageError("give --construction NAME (or a points file / --matrices FILE)")
    if m is None:
        raise click.UsageError("--m is required")
    return tn.construction(construction, m, s)


def write_text(text: str, output: str | None) -> None:
    """A command's whole output: to --output when given, else to stdout as it is."""
    if output:
        Path(output).write_text(text)
    else:
        click.echo(text, nl=False)


def emit_result(result: dict, output: str | None, as_json: bool, summary: str, write: bool = True) -> None:
    """Write a result's JSON to --output (unless the caller wrote it), then print it whole (--json) or its
    one-line summary."""
    if output and write:
        Path(output).write_text(json.dumps(result) + "\n")
    click.echo(json.dumps(result) if as_json else summary)


def write_if_better(output: str | None, result: dict, existing_d2, force: bool) -> None:
    """Write a heuristic's result to --output unless the file already holds a net at least as good
    (``existing_d2(path)`` reads and re-verifies it); --force overwrites."""
    if not output:
        return
    path = Path(output)
    old = existing_d2(path) if path.exists() and not force else None
    if old is not None and old >= result["d2"]:
        click.echo(f"tmsnets: {path} already holds d2 = {old} >= {result['d2']}; not overwritten (--force)", err=True)
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result) + "\n")


def result_options(net: str, progress: str):
    """The options of the searches that write a best net: --threads, -o/--output, --force, --json,
    --no-progress (`net` ends the help of --output, e.g. "for this m"; `progress` names the display)."""
    options = [
        click.option("--threads", type=int, default=None, help="worker threads (default: all cores)"),
        click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
                     help=f"write the result JSON here (kept if the file already holds a better net {net})"),
        click.option("--force", is_flag=True, help="overwrite --output even if it holds a better net"),
        click.option("--json", "as_json", is_flag=True, help="print the result JSON on stdout"),
        click.option("--no-progress", is_flag=True, help=f"no progress {progress} on stderr"),
    ]

    def wrap(f):
        for option in reversed(options):
            f = option(f)
        return f
    return wrap


def budget(seconds: float | None, moves: int | None) -> float | None:
    """Check --seconds and --moves; the time budget (60 s when neither is given)."""
    if seconds is not None and seconds <= 0:
        raise click.UsageError("--seconds must be positive")
    if moves is not None and moves <= 0:
        raise click.UsageError("--moves must be positive")
    return 60.0 if seconds is None and moves is None else seconds
