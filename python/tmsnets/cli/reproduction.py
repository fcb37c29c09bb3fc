"""Commands that compute the paper's tables and figures: table1, table3d, records, paper."""
from __future__ import annotations

import json
from pathlib import Path

import click

from tmsnets.paper import tables

from .common import progress


def _table(name: str, doc: str, max_allowed: int, compute, markdown) -> click.Command:
    """A table command over m = --min-m..--max-m: JSON rows (--json) or Markdown."""

    @click.command(name, help=doc)
    @click.option("--min-m", type=int, default=2, show_default=True)
    @click.option("--max-m", type=int, default=16, show_default=True)
    @click.option("--json", "as_json", is_flag=True)
    def command(min_m, max_m, as_json):
        if not 1 <= min_m <= max_m <= max_allowed:
            raise click.UsageError(f"need 1 <= --min-m <= --max-m <= {max_allowed}")
        rows = compute(min_m, max_m)
        click.echo(json.dumps(rows, indent=1) if as_json else markdown(rows), nl=False)

    return command


table1 = _table("table1", "The paper's Table 1, computed, beside the printed values.", 24,
                lambda lo, hi: tables.table1(lo, hi, progress=lambda m: progress(f"table1: m = {m} done")),
                tables.table1_markdown)
table3d = _table("table3d", "(0,m,3)-nets: Sobol', Part II and the best known, with t, d2 and the FCC packing bound.",
                 20, tables.table3d, tables.table3d_markdown)


@click.command()
@click.option("--max-m", type=int, default=20, show_default=True)
@click.option("--json", "as_json", is_flag=True)
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="also write the Markdown here")
def records(max_m, as_json, output):
    """Best known nets against every construction, m = 2..MAX_M, s = 2 and 3: d2, fraction of the packing
    bound, and the command and time that found each record (catalog entries re-verified)."""
    if not 2 <= max_m <= 20:
        raise click.UsageError("--max-m must be in 2..20")
    rec = tables.records(max_m)
    md = tables.records_markdown(rec)
    if output:
        Path(output).write_text("# Best known nets and the constructions they beat\n\nComputed by `tmsnets records "
                                f"--max-m {max_m} -o {output}`; every d2 is recomputed from the nets.\n\n" + md)
    click.echo(json.dumps(rec, indent=1) if as_json else md, nl=False)


@click.command()
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="paper-out", show_default=True)
@click.option("--max-m", type=int, default=20, show_default=True, help="Table 1 and Fig. 4 up to this m")
@click.option("--no-experiment", is_flag=True, help="skip the integration experiment")
@click.option("--no-render", is_flag=True, help="skip the rendered-image experiment (Mitsuba 3)")
@click.option("--quick", is_flag=True, help="the rendered-image experiments at a tiny size (for tests)")
@click.option("--no-pathtrace", is_flag=True, help="skip the path-traced experiment (Mitsuba's path)")
@click.option("--full", is_flag=True, help="the path-traced experiment at 64x64, spp up to 1024 (hours)")
def paper(out_dir, max_m, no_experiment, no_render, quick, no_pathtrace, full):
    """Reproduce the paper's tables and figures (and the experiment behind its claim) into a folder."""
    if not 4 <= max_m <= 24:
        raise click.UsageError("--max-m must be in 4..24")
    from tmsnets.paper import reproduce  # matplotlib: loaded only for this command

    reproduce.reproduce(Path(out_dir), max_m=max_m, progress=progress, experiment=not no_experiment,
                        render=not no_render, quick=quick, pathtrace=not no_pathtrace, full=full)
