"""The scenes of the render experiments (built from Mitsuba's own shapes and textures) and scene loading.

``cornell-box`` is Mitsuba's own (``mi.cornell_box()``, after the Cornell Program of Computer Graphics'
box); ``dof`` is it seen through a thin lens; ``veach-mis`` rebuilds Veach's MIS plates from rectangles
and spheres; ``edges`` is ours.

``cornell-box``: Mitsuba's Cornell box, lit by its area light: soft shadows, so the emitter sample
carries most of the variance. ``edges``: a rotated high-contrast checkerboard with thin rods over it,
lit by a point (delta) light: the emitter sample does nothing and all the error is pixel
antialiasing of sharp edges (texture edges, silhouettes, hard shadows).
Every scene gets a box pixel filter and the given integrator.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import mitsuba as mi

SCENES = ("cornell-box", "edges", "veach-mis", "dof")


def _film(width: int, height: int) -> dict:
    return {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"},
            "pixel_format": "rgb", "component_format": "float32"}


def cornell_box(width: int, height: int, integrator: dict) -> dict:
    d = mi.cornell_box()
    d["sensor"]["film"] = _film(width, height)
    d["integrator"] = integrator
    return d


def edges(width: int, height: int, integrator: dict) -> dict:
    T = mi.ScalarTransform4f
    white = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.8, 0.8]}}
    d = {
        "type": "scene",
        "integrator": integrator,
        "sensor": {
            "type": "perspective", "fov": 38.0,
            "to_world": T().look_at(origin=[0.3, -3.0, 2.6], target=[0, 0.2, 0], up=[0, 0, 1]),
            "film": _film(width, height),
            "sampler": {"type": "independent", "sample_count": 16},
        },
        # A point light (delta, like a sun; Mitsuba's directional and constant emitters hit an
        # instruction-selection bug of LLVM 15 in the llvm variants).
        "sun": {"type": "point", "position": [-1.6, -1.2, 4.5],
                "intensity": {"type": "rgb", "value": [70.0, 66.0, 60.0]}},
        "floor": {
            "type": "rectangle", "to_world": T().scale([2.5, 2.5, 1.0]),
            "bsdf": {"type": "diffuse", "reflectance": {
                "type": "checkerboard",
                "color0": {"type": "rgb", "value": [0.03, 0.03, 0.03]},
                "color1": {"type": "rgb", "value": [0.9, 0.85, 0.8]},
                "to_uv": T().rotate([0, 0, 1], 17.0).scale([7.0, 7.0, 1.0])}},
        },
    }
    # Thin rods (long thin boxes: Mitsuba's analytic cylinder hits the same LLVM 15 bug) at
    # different angles and heights: silhouettes and hard shadows thinner than a pixel.
    for i in range(7):
        t = 0.006 + 0.003 * i
        d[f"rod{i}"] = {"type": "cube", "bsdf": white,
                        "to_world": T().translate([-1.5 + 0.5 * i, 0.3 - 0.15 * i, 0.15 + 0.06 * i])
                        .rotate([0, 0, 1], -35.0 + 11.0 * i).scale([t, 1.4, t])}
    return d


def _bisector_tilt(p, light, eye) -> float:
    """The rotation about x (degrees) that turns a rectangle's +z normal at p = (y, z) into the
    bisector of the directions to `light` and `eye` (both (y, z))."""
    def unit(v):
        n = math.hypot(*v)
        return v[0] / n, v[1] / n
    a, b = unit((light[0] - p[0], light[1] - p[1])), unit((eye[0] - p[0], eye[1] - p[1]))
    ny, nz = a[0] + b[0], a[1] + b[1]
    return -math.degrees(math.atan2(ny, nz))


def veach_mis(width: int, height: int, integrator: dict) -> dict:
    """Veach's multiple-importance-sampling scene rebuilt from rectangles and spheres (after Veach 1997,
    Fig. 9.2, and its Mitsuba version ``veach_mis.xml``): four plates of decreasing roughness tilted
    towards the camera, lit by four spherical lights of increasing size and decreasing radiance, over a
    diffuse floor and back wall lit by a dim area light. Glossy reflections of small bright lights:
    the BSDF sample and the emitter sample both matter."""
    T = mi.ScalarTransform4f
    grey = lambda v: {"type": "diffuse", "reflectance": {"type": "rgb", "value": [v, v, v]}}  # noqa: E731
    d = {
        "type": "scene",
        "integrator": integrator,
        "sensor": {"type": "perspective", "fov": 34.0,
                   "to_world": T().look_at(origin=[0, 2.0, 15.0], target=[0, -1.2, 1.5], up=[0, 1, 0]),
                   "film": _film(width, height), "sampler": {"type": "independent", "sample_count": 16}},
        "floor": {"type": "rectangle", "bsdf": grey(0.4),
                  "to_world": T().translate([0, -4.1, 0]).rotate([1, 0, 0], -90.0).scale([12.0, 12.0, 1.0])},
        "wall": {"type": "rectangle", "bsdf": grey(0.4),
                 "to_world": T().translate([0, 0, -4.0]).scale([12.0, 8.0, 1.0])},
        "fill": {"type": "rectangle", "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [0.8] * 3}},
                 "to_world": T().translate([0, 8.0, 4.0]).rotate([1, 0, 0], 90.0).scale([6.0, 3.0, 1.0])},
    }
    # The plates: from rough (back) to smooth (front), each tilted so that its normal bisects the
    # directions to the row of lights and to the camera (the lights' glossy images land on it).
    eye, lights_at = (2.0, 15.0), (0.6, -1.0)
    for i, (alpha, y, z) in enumerate(((0.3, -3.3, 0.2), (0.1, -2.9, 1.9), (0.03, -2.5, 3.6), (0.008, -2.1, 5.3))):
        tilt = _bisector_tilt((y, z), lights_at, eye)
        d[f"plate{i}"] = {"type": "rectangle",
                          "bsdf": {"type": "roughconductor", "material": "Al", "distribution": "ggx", "alpha": alpha},
                          "to_world": T().translate([0, y, z]).rotate([1, 0, 0], tilt).scale([4.2, 0.8, 1.0])}
    for i, (x, r, L) in enumerate(((-3.75, 0.03, 900.0), (-1.25, 0.1, 90.0), (1.25, 0.3, 10.0), (3.75, 0.9, 1.2))):
        d[f"light{i}"] = {"type": "sphere", "center": [x, lights_at[0], lights_at[1]], "radius": r,
                          "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [L, L * 0.9, L * 0.8]}}}
    return d


def dof(width: int, height: int, integrator: dict) -> dict:
    """Depth of field: Mitsuba's Cornell box seen through a thin lens focused on the tall block, with a
    small sphere in front out of focus (the lens dimensions carry much of the variance)."""
    d = cornell_box(width, height, integrator)
    s = d["sensor"]
    s["type"] = "thinlens"
    s["aperture_radius"] = 0.12
    s["focus_distance"] = 4.2
    d["ball"] = {"type": "sphere", "center": [0.45, -0.55, 1.6], "radius": 0.22,
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.2, 0.3, 0.8]}}}
    return d


def builtin(name: str, width: int, height: int, integrator: dict) -> dict:
    if name == "cornell-box":
        return cornell_box(width, height, integrator)
    if name == "edges":
        return edges(width, height, integrator)
    if name == "veach-mis":
        return veach_mis(width, height, integrator)
    if name == "dof":
        return dof(width, height, integrator)
    raise ValueError(f"unknown scene '{name}' (built in: {', '.join(SCENES)}; or an XML file)")


def _xml_plugin(tag: str, props: dict) -> ET.Element:
    el = ET.Element(tag, type=props["type"])
    for k, v in props.items():
        if k != "type":
            kind = ("boolean" if isinstance(v, bool) else "integer" if isinstance(v, int)
                    else "float" if isinstance(v, float) else "string")
            ET.SubElement(el, kind, name=k, value=str(v).lower() if isinstance(v, bool) else str(v))
    return el


def _xml_with(path: Path, width: int | None, height: int | None, integrator: dict,
              sampler: dict | None = None) -> str:
    """The scene file with our integrator (and sampler), a box filter and (optionally) the film size."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise ValueError(f"{path}: not a valid XML scene ({e})") from None
    if root.tag != "scene":
        raise ValueError(f"{path}: the root element is <{root.tag}>, not <scene>")
    for old in root.findall("integrator"):
        root.remove(old)
    root.insert(0, _xml_plugin("integrator", integrator))
    sensors = root.findall("sensor")
    if not sensors:
        raise ValueError(f"{path}: the scene has no <sensor>")
    for sensor in sensors:
        if sampler is not None:
            for old in sensor.findall("sampler"):
                sensor.remove(old)
            sensor.append(_xml_plugin("sampler", sampler))
        film = sensor.find("film")
        if film is None:
            film = ET.SubElement(sensor, "film", type="hdrfilm")
        for f in film.findall("rfilter"):
            film.remove(f)
        ET.SubElement(film, "rfilter", type="box")
        for name, value in (("width", width), ("height", height)):
            if value is None:
                continue
            for old in film.findall(f"integer[@name='{name}']"):
                film.remove(old)
            ET.SubElement(film, "integer", name=name, value=str(value))
    return ET.tostring(root, encoding="unicode")


def load(scene: str, size: tuple[int, int] | None, integrator: dict, sampler: dict | None = None) -> mi.Scene:
    """A built-in scene by name (default size 256×256) or an XML file (its own film size by default),
    with `integrator` and (if given) `sampler` in place of the scene's own."""
    if scene in SCENES:
        w, h = size or (256, 256)
        d = builtin(scene, w, h, integrator)
        if sampler is not None:
            d["sensor"]["sampler"] = dict(sampler)
        return mi.load_dict(d)
    path = Path(scene)
    if path.suffix.lower() != ".xml" and not path.exists():
        raise ValueError(f"unknown scene '{scene}' (built in: {', '.join(SCENES)}; or an XML file)")
    if not path.is_file():
        raise ValueError(f"scene file '{scene}' not found")
    w, h = size or (None, None)
    text = _xml_with(path, w, h, integrator, sampler)
    # Relative paths inside the file (meshes, textures) resolve against its folder.
    resolver = mi.file_resolver() if hasattr(mi, "file_resolver") else mi.Thread.thread().file_resolver()
    folder = str(path.resolve().parent)
    if not any(str(p) == folder for p in resolver):
        resolver.prepend(folder)
    try:
        return mi.load_string(text)
    except RuntimeError as e:
        msg = [ln for ln in str(e).splitlines() if ln.strip()]
        raise ValueError(f"{path}: Mitsuba cannot load it: {msg[-1] if msg else e}") from None
