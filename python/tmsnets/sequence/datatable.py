"""Re-verify the shipped sequence sets and write their r_k table (data/sets.json, data/README.md's table).

    python -m tmsnets.sequence.datatable [--run RUN.json ...] [--reorder]

Every set is recounted (the (0,2)-sequence property) and its prefix d2 recomputed exactly; `--run` adds
the moves and seconds of the `sequence build --json` output that made the files. `--reorder` then puts
every set in its best prefix order (`order_net`, as `tmsnets sequence order` does: which half of every
prefix block comes first, every aligned block still a net) where that is strictly better, in place, and
keeps the annealed chain as `annealed_s`.
"""
from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import numpy as np

from .build import check, r_values
from .order import order_net
from .sets import FAMILIES, available_sets

DATA = Path(__file__).resolve().parent / "data"
BEGIN, END = "<!-- r_k table: written by python -m tmsnets.sequence.datatable -->", "<!-- end of table -->"
SHORT_BEGIN, SHORT_END = "<!-- short table: written by python -m tmsnets.sequence.datatable -->", "<!-- end of short table -->"


def entry(points) -> dict:
    """s and r of a set, recounted and remeasured."""
    s = check(points)
    return {"s": [str(v) for v in s], "r": [round(v, 4) for v in r_values(s)]}


def measure(paths) -> dict:
    return {p.name: entry(np.load(p)) for p in paths}


def table(sets: dict) -> str:
    """One table per size: r_k of every set, the minimum over the sets per k, the minimum over k per set."""
    out = []
    # one table per family and size: "m16", "m20", "full-m16" (the name before "-set")
    groups = {n.rsplit("-set", 1)[0] for n in sets}
    order = {prefix: i for i, prefix in enumerate(FAMILIES.values())}  # balanced, early, full
    for size in sorted(groups, key=lambda t: (order[t.rsplit("m", 1)[0]], int(t.rsplit("m", 1)[1]))):
        names = sorted(n for n in sets if n.rsplit("-set", 1)[0] == size)
        m = len(sets[names[0]]["r"])
        lines = ["| k | " + " | ".join(n.removesuffix(".npy") for n in names) + " | min over sets |",
                 "|" + "---|" * (len(names) + 2)]
        for k in range(m):
            vals = [sets[n]["r"][k] for n in names]
            lines.append(f"| {k + 1} | " + " | ".join(f"{v:.3f}" for v in vals) + f" | {min(vals):.3f} |")
        lines.append("| min over k | " + " | ".join(f"{min(sets[n]['r']):.3f}" for n in names) + " | |")
        if all("moves" in sets[n] for n in names):
            lines.append("| moves | " + " | ".join(str(sets[n]["moves"]) for n in names) + " | |")
            # seconds: None where the timing was lost (the moves, which make the run reproducible, were kept)
            lines.append("| seconds | " + " | ".join("–" if sets[n]["seconds"] is None else str(sets[n]["seconds"])
                                                    for n in names) + " | |")
        out.append("\n".join(lines))
    return "\n\n".join(out)


def short_table(shorts: dict) -> str:
    """One row per short sequence: r_k for k = 1..M and the smallest."""
    ms = sorted(shorts, key=lambda n: int(n[len("short-m"):-len(".npy")]))
    width = max((len(shorts[n]["r"]) for n in ms), default=0)
    lines = ["| file | " + " | ".join(f"r_{k}" for k in range(1, width + 1)) + " | smallest |",
             "|" + "---|" * (width + 2)]
    for n in ms:
        r = shorts[n]["r"]
        lines.append(f"| {n} | " + " | ".join(f"{v:.3f}" for v in r) + " | " * (width - len(r)) + f" | {min(r):.3f} |")
    return "\n".join(lines)


def _replace(text: str, begin: str, end: str, body: str) -> str:
    block = f"{begin}\n{body}\n{end}"
    if begin not in text:
        return text + "\n" + block + "\n"
    return re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda _: block, text, flags=re.S)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="append", default=[], help="a sequence build --json output")
    ap.add_argument("--reorder", action="store_true", help="put every set in its best prefix order, in place")
    a = ap.parse_args(argv)
    paths = [p for family in FAMILIES for _, _, p in available_sets(DATA, family)]  # the loader's own listing
    sets = measure(paths)
    old = json.loads((DATA / "sets.json").read_text()) if (DATA / "sets.json").exists() else {}
    # a file that --reorder rewrote still matches its run through the annealed chain kept in sets.json
    old_entries = {n: v for n, v in old.items() if n in sets and v["s"] == sets[n]["s"]}
    for run in a.run:
        r = json.loads(Path(run).read_text())
        for res in r["results"]:
            name = Path(res["file"]).name
            if name in sets:
                if res["s"] not in (sets[name]["s"], old_entries.get(name, {}).get("annealed_s")):
                    raise SystemExit(f"{name}: the file differs from the run {run}")
                sets[name].update(moves=res["moves"], seed=r["seed"], seconds=r["seconds"], set=res["set"])
    for n, v in sets.items():  # keep the run data of files not rebuilt now
        for key in ("moves", "seed", "seconds", "set", "annealed_s"):
            if key not in v and key in old.get(n, {}) and old[n]["s"] == v["s"]:
                v[key] = old[n][key]
    if a.reorder:
        for p in paths:
            v = sets[p.name]
            o = order_net(np.load(p))
            if sorted(o.s) > sorted(int(x) for x in v["s"]):
                np.save(p, o.points)
                v.setdefault("annealed_s", v["s"])
                v.update(entry(np.load(p)))  # recounted and remeasured as written
    (DATA / "sets.json").write_text(json.dumps(sets, indent=1) + "\n")
    shorts = measure(sorted(DATA.glob("short-m*.npy")))  # the best short sequences: their own table
    (DATA / "short.json").write_text(json.dumps(shorts, indent=1) + "\n")
    readme = DATA / "README.md"
    text = readme.read_text() if readme.exists() else ""
    text = _replace(text, BEGIN, END, table(sets))
    text = _replace(text, SHORT_BEGIN, SHORT_END, short_table(shorts))
    readme.write_text(text)
    print(table(sets))
    print(short_table(shorts))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
