"""`tmsnets render`: render a scene with Mitsuba 3: its own integrators (``path``, ``direct``, ...) fed by
the ``tmsnets`` sampler or one of Mitsuba's, or our ``tmsnets_direct`` integrator fed by a named point set."""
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


INTEGRATORS = ("tmsnets_direct", "path", "direct", "volpath", "prb", "aov")
MITSUBA_SAMPLERS = ("independent", "stratified", "multijitter", "ldsampler", "orthogonal")


def llvm_version() -> str | None:
    import drjit as dr

    try:
        return ".".join(str(v) for v in dr.detail.llvm_version())
    except Exception:  # noqa: BLE001 - no LLVM backend, or an older Dr.Jit
        return None


@click.command("render")
@click.option("--scene", required=True, help="a built-in scene (cornell-box, edges, veach-mis, dof) or a Mitsuba XML scene file")
@click.option("--spp", type=int, required=True, help="samples per pixel (the nets round up to a power of two)")
@click.option("--integrator", default="tmsnets_direct", show_default=True, type=click.Choice(INTEGRATORS),
              help="Mitsuba's own integrators take their samples from --sampler; tmsnets_direct from --points")
@click.option("--max-depth", type=int, default=6, show_default=True, help="path length for path/volpath/prb")
@click.option("--sampler", "sampler_type", default="tmsnets", show_default=True,
              type=click.Choice(("tmsnets", *MITSUBA_SAMPLERS)), help="the sampler of Mitsuba's integrators")
@click.option("--strategy", default=None, help="tmsnets sampler: padded, cascade or zsobol (default padded)")
@click.option("--randomize", default=None, help="tmsnets sampler: toroidal, owen or digital (default toroidal)")
@click.option("--group", type=int, default=None, help="tmsnets sampler, cascade: dimensions per group (default 3; 0: one cascade)")
@click.option("--points", default=None,
              help="tmsnets sampler: best, cascade3, new, gk08, sobol, lp, hammersley, pascal, pmj02bn, sequence, "
                   "best3, ... (default best; zsobol takes none); "
                   "tmsnets_direct: best, new, gk08, sobol-owen, random, jittered, sequence, sequence-early, "
                   "sequence-full, pmj02bn, mitsuba:independent, mitsuba:stratified, mitsuba:multijitter, "
                   "mitsuba:ldsampler, mitsuba:orthogonal (default best)")
@click.option("--size", default=None, help="W or WxH (default: 256 for the built-in scenes, the file's film size)")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False), help="OUT.exr, OUT.npy or OUT.png")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def render_command(scene, spp, integrator, max_depth, sampler_type, strategy, randomize, group, points, size, seed,
                   output, as_json):
    """Render a scene; --integrator path renders global illumination with the tmsnets sampler."""
    wh = parse_size(size)
    out = Path(output)
    if out.suffix.lower() not in (".exr", ".npy", ".png"):
        raise click.BadParameter(f"the output must end in .exr, .npy or .png, got '{out.name}'", param_hint="-o")
    if spp < 1:
        raise click.BadParameter(f"must be at least 1, got {spp}", param_hint="--spp")
    if seed < 0 or seed >= 2**32:
        raise click.BadParameter(f"must be in 0..2^32-1, got {seed}", param_hint="--seed")
    if max_depth < 1:
        raise click.BadParameter(f"must be at least 1, got {max_depth}", param_hint="--max-depth")
    tm, mi = load_mitsuba()
    import drjit as dr

    direct = integrator == "tmsnets_direct"
    if direct:
        if strategy is not None or randomize is not None or group is not None or sampler_type != "tmsnets":
            raise RenderError("--sampler, --strategy, --randomize and --group feed Mitsuba's integrators; "
                              "tmsnets_direct takes --points")
        points = points or "best"
        pset = tm.pointsets.get(points)
        actual = pset.prepare(spp, seed)
        integ = {"type": "tmsnets_direct", "points": points}
        sampler = None
        label = f"points {points}"
    else:
        integ = {"type": integrator}
        if integrator in ("path", "volpath", "prb"):
            integ["max_depth"] = max_depth
        if sampler_type == "tmsnets":
            opts = {k: v for k, v in (("strategy", strategy), ("randomize", randomize), ("points", points)) if v}
            if group is not None:
                if (strategy or "cascade") != "cascade":
                    raise RenderError("--group is the cascade strategy's")
                if not 0 <= group <= tm.sampler.DIMENSIONS:
                    raise RenderError(f"--group must be in 0..{tm.sampler.DIMENSIONS} (0: one cascade), got {group}")
                opts["group"] = group
            try:
                sampler = tm.sampler.describe(opts)
            except ValueError as e:
                raise RenderError(f"tmsnets sampler: {e}") from None
            actual = 1 << max(spp - 1, 1).bit_length()
            label = f"sampler tmsnets ({sampler['strategy']}, {sampler['points']}, {sampler['randomize']})"
        else:
            if strategy is not None or randomize is not None or points is not None or group is not None:
                raise RenderError(f"--strategy, --randomize, --group and --points are the tmsnets sampler's, "
                                  f"not {sampler_type}'s")
            sampler = {"type": sampler_type}
            actual = tm.pointsets.get(f"mitsuba:{sampler_type}").sample_count(spp)
            label = f"sampler {sampler_type}"
        sampler["sample_count"] = actual
    if actual != spp:
        click.echo(f"tmsnets: note: {label} renders {actual} spp for {spp} requested", err=True)
    try:
        sc = tm.scenes.load(scene, wh, integ, sampler=sampler)
        film = sc.sensors()[0].film()
        w, h = (int(v) for v in film.crop_size())
        if w * h * actual > 2**32:
            raise RenderError(f"{w}x{h} pixels at {actual} spp are {w * h * actual} samples: at most 2^32 in one render")
        if sampler is not None and sampler.get("strategy") == "zsobol":
            sampler["film_width"] = w  # ZSobol's Morton curve runs over the pixel grid
            sc = tm.scenes.load(scene, wh, integ, sampler=sampler)
        t0 = time.perf_counter()
        img = mi.render(sc, spp=actual, seed=seed)
        dr.eval(img)
        dr.sync_thread()
        seconds = time.perf_counter() - t0
    except RuntimeError as e:  # Mitsuba's own errors: keep the informative last line
        lines = [ln.strip() for ln in str(e).splitlines() if ln.strip() and "(see above)" not in ln]
        raise RenderError(f"Mitsuba: {lines[-1] if lines else type(e).__name__}") from None
    out.parent.mkdir(parents=True, exist_ok=True)
    write_image(mi, img, out)
    h, w = img.shape[0], img.shape[1]
    info = {"scene": scene, "spp": actual, "integrator": integrator, "size": [w, h], "seed": seed,
            "seconds": round(seconds, 4), "output": str(out), "llvm": llvm_version()}
    if direct:
        info["points"] = points
    else:
        info["sampler"] = {k: v for k, v in sampler.items() if k != "film_width"}
    if as_json:
        click.echo(json.dumps(info))
    else:
        click.echo(f"{scene}: {w}x{h}, {actual} spp, {integrator}, {label}, seed {seed}: {seconds:.2f} s -> {out}")
