"""`tmsnets render`: render a scene with the tmsnets_direct Mitsuba integrator and a named point set."""
from __future__ import annotations

import json
import os
import re
import sys
import tempfile
import time
from pathlib import Path

import click


class RenderError(click.ClickException):
    exit_code = 2


def parse_size(text: str | None) -> tuple[int, int] | None:
    """'W' or 'WxH' -> (W, H), both ≥ 1."""
    if text is None:
        return None
    m = re.fullmatch(r"\s*(\d+)\s*(?:[xX×]\s*(\d+))?\s*", text)
    if not m:
        raise click.BadParameter(f"expected W or WxH, got '{text}'", param_hint="--size")
    w = int(m.group(1))
    h = int(m.group(2)) if m.group(2) is not None else w
    if w < 1 or h < 1:
        raise click.BadParameter(f"width and height must be at least 1, got {w}x{h}", param_hint="--size")
    return w, h


def load_mitsuba():
    """Import tmsnets.mitsuba with the llvm variant, or one clear error (Mitsuba or libLLVM missing).
    Dr.Jit prints its own multi-line complaint on stderr when libLLVM is missing; it is kept out of the
    way so the user sees one line."""
    fd = sys.stderr.fileno() if hasattr(sys.stderr, "fileno") else None
    saved = None
    with tempfile.TemporaryFile() as sink:
        try:
            if fd is not None:
                sys.stderr.flush()
                saved = os.dup(fd)
                os.dup2(sink.fileno(), fd)
        except (OSError, ValueError):
            saved = None
        try:
            import tmsnets.mitsuba as tm
        except ImportError as e:
            raise RenderError(str(e)) from None
        finally:
            if saved is not None:
                os.dup2(saved, fd)
                os.close(saved)
    import mitsuba as mi

    try:
        tm.ensure_variant()
    except RuntimeError as e:
        raise RenderError(str(e)) from None
    tm.register()
    mi.set_log_level(mi.LogLevel.Error)  # Mitsuba logs to stdout; keep --json output clean
    return tm, mi


def write_image(mi, img, path: Path) -> None:
    """Linear radiance to .exr/.npy, tone-mapped (clamped, sRGB) to .png."""
    import numpy as np

    ext = path.suffix.lower()
    if ext == ".npy":
        np.save(path, np.asarray(img, dtype=np.float32))
    elif ext == ".exr":
        mi.Bitmap(img).write(str(path))
    elif ext == ".png":
        mi.Bitmap(img).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, True).write(str(path))
    else:
        raise click.BadParameter(f"the output must end in .exr, .npy or .png, got '{path.name}'", param_hint="-o")


@click.command("render")
@click.option("--scene", required=True, help="cornell-box, edges, or a Mitsuba XML scene file")
@click.option("--spp", type=int, required=True, help="samples per pixel (a power of two for the nets)")
@click.option("--points", default="best", show_default=True,
              help="best, new, gk08, sobol-owen, random, jittered, sequence, sequence-early, sequence-full, pmj02bn, mitsuba:independent, "
                   "mitsuba:stratified, mitsuba:multijitter, mitsuba:ldsampler, mitsuba:orthogonal")
@click.option("--size", default=None, help="W or WxH (default: 256 for the built-in scenes, the file's film size)")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False), help="OUT.exr, OUT.npy or OUT.png")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def render_command(scene, spp, points, size, seed, output, as_json):
    """Render with direct illumination (emitter sampling, box filter), the sample dimensions from a point set."""
    wh = parse_size(size)
    out = Path(output)
    if out.suffix.lower() not in (".exr", ".npy", ".png"):
        raise click.BadParameter(f"the output must end in .exr, .npy or .png, got '{out.name}'", param_hint="-o")
    if spp < 1:
        raise click.BadParameter(f"must be at least 1, got {spp}", param_hint="--spp")
    if seed < 0 or seed >= 2**32:
        raise click.BadParameter(f"must be in 0..2^32-1, got {seed}", param_hint="--seed")
    tm, mi = load_mitsuba()
    pset = tm.pointsets.get(points)
    actual = pset.prepare(spp, seed)
    if actual != spp:
        click.echo(f"tmsnets: note: {points} renders {actual} spp for {spp} requested", err=True)
    import drjit as dr

    try:
        sc = tm.scenes.load(scene, wh, {"type": "tmsnets_direct", "points": points})
        t0 = time.perf_counter()
        img = mi.render(sc, spp=actual, seed=seed)
        dr.eval(img)
        dr.sync_thread()
        seconds = time.perf_counter() - t0
    except RuntimeError as e:  # Mitsuba's own errors: keep the informative last line
        lines = [ln.strip() for ln in str(e).splitlines() if ln.strip()]
        raise RenderError(f"Mitsuba: {lines[-1] if lines else type(e).__name__}") from None
    out.parent.mkdir(parents=True, exist_ok=True)
    write_image(mi, img, out)
    h, w = img.shape[0], img.shape[1]
    info = {"scene": scene, "spp": actual, "points": points, "size": [w, h], "seed": seed,
            "seconds": round(seconds, 4), "output": str(out)}
    if as_json:
        click.echo(json.dumps(info))
    else:
        click.echo(f"{scene}: {w}x{h}, {actual} spp, points {points}, seed {seed}: {seconds:.2f} s -> {out}")
