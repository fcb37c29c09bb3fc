"""The ``tmsnets_direct`` Mitsuba 3 integrator: direct illumination by emitter sampling, fed by a named point set.

One pixel sample = one camera ray through a point of the pixel square (box filter, equal weights) and
one emitter sample at its first hit, exactly the estimator of Mitsuba's ``direct`` integrator with
``emitter_samples=1, bsdf_samples=0`` and a box filter. The two 2-D sample dimensions come from the
point set named by the ``points`` property (see ``pointsets.py``). The whole image is one wavefront
(pixels × spp lanes) traced by Dr.Jit; per-pixel sums are block reductions over contiguous lanes.
"""
from __future__ import annotations

import mitsuba as mi
import drjit as dr

from . import pointsets
from .plugins import register_once

_CLASSES: dict[str, type] = {}


def direct_radiance(scene, ray, u_emitter, active=True):
    """Radiance along ``ray``: visible emitters plus one emitter sample (the estimator of Mitsuba's
    ``direct`` with emitter_samples=1, bsdf_samples=0: its MIS weight is then exactly 1)."""
    si = scene.ray_intersect(ray, ray_flags=mi.RayFlags.All, coherent=True, active=active)
    result = si.emitter(scene, active).eval(si, active)
    valid = mi.Bool(active) & si.is_valid()
    bsdf = si.bsdf(ray)
    sample_emitter = valid & mi.has_flag(bsdf.flags(), mi.BSDFFlags.Smooth)
    ds, emitter_val = scene.sample_emitter_direction(si, u_emitter(), True, sample_emitter)
    active_e = sample_emitter & (ds.pdf != 0.0)
    wo = si.to_local(ds.d)
    bsdf_val = bsdf.eval(mi.BSDFContext(), si, wo, active_e)
    result += dr.select(active_e, bsdf_val * emitter_val, 0.0)
    return result, valid


def _make_class():
    class TmsnetsDirect(mi.SamplingIntegrator):
        """Direct illumination by emitter sampling with a tmsnets point set (property ``points``)."""

        def __init__(self, props):
            super().__init__(props)
            self.points_name = props.get("points", "best")
            self.pointset = pointsets.get(self.points_name)  # ValueError for an unknown name
            self._warned_filter = False

        def aov_names(self):
            return []

        def to_string(self):
            return f"TmsnetsDirect[points = '{self.points_name}']"

        def render(self, scene, sensor=0, seed=0, spp=0, develop=True, evaluate=True):
            if isinstance(sensor, int):
                sensor = scene.sensors()[sensor]
            if mi.is_spectral or mi.is_polarized:
                raise ValueError("tmsnets_direct needs an RGB or monochromatic variant, e.g. llvm_ad_rgb")
            if sensor.shutter_open_time() > 0:
                raise ValueError("tmsnets_direct does not do motion blur (shutter_open_time must be 0)")
            film = sensor.film()
            if not film.rfilter().is_box_filter() and not self._warned_filter:
                mi.Log(mi.LogLevel.Warn, "tmsnets_direct uses a box pixel filter; the film's "
                       f"'{film.rfilter().class_().name()}' filter is ignored")
                self._warned_filter = True
            spp = self.pointset.sample_count(spp or sensor.sampler().sample_count())
            seed = int(seed[0] if dr.is_array_v(seed) else seed)
            n_channels = film.prepare([])
            size, offset = film.crop_size(), film.crop_offset()
            width, height = int(size[0]), int(size[1])
            if width * height * spp > 2**32:
                raise ValueError(f"{width}x{height} pixels at {spp} spp exceed 2^32 samples")

            with dr.suspend_grad():
                lanes = pointsets.Lanes(width * height, spp)
                stream = self.pointset.stream(lanes, seed)
                w = dr.opaque(mi.UInt32, width)
                py = lanes.pixel // w
                px = lanes.pixel - py * w
                pos = mi.Vector2f(mi.Float(px), mi.Float(py)) + mi.Vector2f(offset)
                sample_pos = pos + mi.Vector2f(stream.next_2d())
                scale = dr.rcp(mi.ScalarVector2f(size))
                adjusted = dr.fma(sample_pos, scale, -mi.ScalarVector2f(offset) * scale)
                aperture = stream.next_2d() if sensor.needs_aperture_sample() else mi.Point2f(0.5)
                ray, ray_weight = sensor.sample_ray_differential(
                    time=sensor.shutter_open(), sample1=0.0, sample2=adjusted, sample3=aperture)
                ray.scale_differential(dr.rsqrt(spp))
                L, valid = direct_radiance(scene, ray, stream.next_2d)
                rgb = ray_weight * L
                if mi.is_monochromatic:
                    rgb = mi.Color3f(rgb.x)
                channels = [rgb.x, rgb.y, rgb.z]
                if mi.has_flag(film.flags(), mi.FilmFlags.Alpha):
                    channels.append(dr.select(valid, mi.Float(1.0), mi.Float(0.0)))
                if len(channels) + 1 != n_channels:
                    raise ValueError(f"tmsnets_direct writes {len(channels) + 1} channels, the film wants {n_channels}")
                # Box filter: every lane of a pixel lands in that pixel; the lanes of a pixel are
                # contiguous, so a block sum is the pixel's sum (no atomics, deterministic).
                dr.eval(*channels)  # one kernel traces every ray; the reductions read its outputs
                sums = [dr.block_sum(v, spp) for v in channels] + [dr.full(mi.Float, spp, width * height)]
                pix = dr.arange(mi.UInt32, width * height) * n_channels
                flat = dr.zeros(mi.Float, width * height * n_channels)
                for c, v in enumerate(sums):
                    dr.scatter(flat, v, pix + c)
                block = mi.ImageBlock(mi.TensorXf(flat, (height, width, n_channels)), mi.ScalarPoint2i(offset))
                film.put_block(block)
                if not develop:
                    return mi.TensorXf()
                img = film.develop()
                if evaluate:
                    dr.eval(img)
                return img

    return TmsnetsDirect


def register() -> None:
    """Register ``tmsnets_direct`` in the current Mitsuba variant (once per variant)."""
    register_once("integrator", "tmsnets_direct", _make_class, _CLASSES)
