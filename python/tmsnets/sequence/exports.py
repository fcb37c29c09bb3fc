"""The shipped sets as one file: a C header with pbrt-v4's shape and encoding (uint32_t
name[sets][points][2], value · 2^-32 is the coordinate), a (sets, points, 2) .npy, or JSON."""
from __future__ import annotations

import io
import json
import re
from pathlib import Path

import numpy as np

from .analysis import BITS
from .sets import _family_prefix, _label, available_sets, load_set

EXPORT_FORMATS = ("c-header", "npy", "json")
_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def shipped_stack(m: int = 16, data_dir: Path | None = None, family: str = "balanced") -> np.ndarray:
    """Every shipped set of 2^m points of `family` (set 0, 1, ... without gaps), stacked: uint32 (sets, 2^m, 2)."""
    have = {k: p for mm, k, p in available_sets(data_dir, family) if mm == m}
    if 0 not in have:
        raise ValueError(f"no shipped {_label(family)} sets of 2^{m} points (`tmsnets sequence build` makes them)")
    sets = []
    while len(sets) in have:
        sets.append(load_set(have[len(sets)]))
    return np.stack(sets)


_WHAT = {"balanced": "with a large minimum distance in every prefix",
         "early": "whose first 256 points keep every r_k >= 0.359, the longer prefixes a little less",
         "full": "whose full set keeps a large minimum distance (r >= 0.8), the prefixes less"}


DEFAULT_NAMES = {"balanced": "TMSNets02Samples", "early": "TMSNets02EarlySamples",
                 "full": "TMSNets02FullSamples"}  # so every header can be included beside the others


def c_header(stack: np.ndarray, name: str | None = None, family: str = "balanced") -> str:
    """The sets as a C header defining `static const uint32_t name[sets][points][2]`."""
    _family_prefix(family)  # refuses an unknown family
    name = DEFAULT_NAMES[family] if name is None else name
    if not _IDENT.match(name):
        raise ValueError(f"'{name}' is not a C identifier")
    s, n, _ = stack.shape
    upper = name.upper()
    out = io.StringIO()
    out.write(f"/* {s} progressive (0,2)-sequences of {n} points {_WHAT[family]}\n"
              f" * (tmsnets). Shape and encoding as pbrt-v4's PMJ02bnSamples: value * 2^-32 is the coordinate\n"
              f" * in [0,1); every aligned block of 2^k points of a set is a (0,k,2)-net in base 2. */\n")
    out.write(f"#pragma once\n#include <stdint.h>\n\n#define {upper}_SETS {s}\n#define {upper}_POINTS {n}\n\n")
    out.write(f"static const uint32_t {name}[{s}][{n}][2] = {{\n")
    for k in range(s):
        out.write("  {\n")
        pairs = [f"{{0x{x:08x}, 0x{y:08x}}}" for x, y in stack[k].tolist()]
        for i in range(0, n, 4):
            out.write("    " + ", ".join(pairs[i:i + 4]) + ",\n")
        out.write("  },\n")
    out.write("};\n")
    return out.getvalue()


def parse_c_header(text: str) -> np.ndarray:
    """The array of a header written by `c_header` (for round trips)."""
    head = re.search(r"\[(\d+)\]\[(\d+)\]\[2\]\s*=\s*\{", text)
    if not head:
        raise ValueError("no uint32_t name[sets][points][2] = { ... } in the header")
    s, n = int(head.group(1)), int(head.group(2))
    vals = np.array([int(v, 16) for v in re.findall(r"0x([0-9a-fA-F]{1,8})", text[head.end():])], dtype=np.uint64)
    if vals.size != s * n * 2:
        raise ValueError(f"the header declares {s}x{n}x2 values and holds {vals.size}")
    return vals.astype(np.uint32).reshape(s, n, 2)


def export(fmt: str, out=None, *, m: int = 16, name: str | None = None, data_dir: Path | None = None,
           family: str = "balanced"):
    """Write every shipped set of 2^m points of `family` as `fmt` (c-header, npy, json) to `out` (a
    path or a stream); with out=None return the text (bytes for npy). The C array is `name`, by default
    TMSNets02Samples (balanced), TMSNets02EarlySamples (early) or TMSNets02FullSamples (full)."""
    if fmt not in EXPORT_FORMATS:
        raise ValueError(f"unknown export format '{fmt}' ({', '.join(EXPORT_FORMATS)})")
    stack = shipped_stack(m, data_dir, family)
    if fmt == "npy":
        buf = io.BytesIO()
        np.save(buf, stack)
        data: str | bytes = buf.getvalue()
    elif fmt == "json":
        data = json.dumps({"m": m, "bits": BITS, "family": family, "sets": stack.tolist()}) + "\n"
    else:
        data = c_header(stack, name, family)
    if out is None:
        return data
    if hasattr(out, "write"):
        if isinstance(data, bytes) and not isinstance(out, (io.BytesIO, io.BufferedIOBase)):
            out = out.buffer
        out.write(data)
    elif isinstance(data, bytes):
        Path(out).write_bytes(data)
    else:
        Path(out).write_text(data)
    return None
