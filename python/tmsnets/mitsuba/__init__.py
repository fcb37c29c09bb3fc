"""Mitsuba 3 rendering with tmsnets nets: ``import tmsnets.mitsuba`` registers the ``tmsnets`` sampler
(for every integrator: ``path``, ``direct``, ``volpath``, ``prb``, ...) and the ``tmsnets_direct`` integrator.

If no Mitsuba variant is set yet, this selects ``llvm_ad_rgb`` (the CPU through the system's libLLVM).
Then a scene dict or XML may use ``{"type": "tmsnets", "sample_count": 64}`` as its sampler, or
``{"type": "tmsnets_direct", "points": "best"}`` as its integrator. After switching
variants, call ``tmsnets.mitsuba.register()`` again.
"""
from __future__ import annotations

DEFAULT_VARIANT = "llvm_ad_rgb"
INSTALL_HINT = "pip install 'tmsnets[render]'"
LLVM_HINT = ("Mitsuba's llvm_ad_rgb variant needs the system's libLLVM (>= 16 for the path integrator), which was "
             "not found: install it (e.g. apt-get install libllvm19, or brew install llvm) or point "
             "DRJIT_LIBLLVM_PATH at libLLVM.so")

try:
    import drjit as dr
    import mitsuba as mi
except ImportError as e:  # pragma: no cover - depends on the installation
    raise ImportError(f"tmsnets.mitsuba needs Mitsuba 3: {INSTALL_HINT}") from e


def ensure_variant(variant: str = DEFAULT_VARIANT) -> str:
    """Select ``variant`` unless one is set already; a clear error if its Dr.Jit backend is missing."""
    if mi.variant() is None:
        if variant.startswith("llvm_") and not dr.has_backend(dr.JitBackend.LLVM):
            raise RuntimeError(LLVM_HINT)
        if variant.startswith("cuda_") and not dr.has_backend(dr.JitBackend.CUDA):
            raise RuntimeError(f"the Mitsuba variant {variant} needs a CUDA GPU and driver")
        mi.set_variant(variant)
    return mi.variant()


def _init() -> None:
    try:
        ensure_variant()
    except RuntimeError:
        return  # no JIT backend: importing still works, rendering reports LLVM_HINT
    if mi.variant().startswith(("llvm_", "cuda_")):
        register()


def register() -> None:
    """Register the ``tmsnets`` sampler and the ``tmsnets_direct`` integrator in the current variant."""
    _register_integrator()
    sampler.register()


from .integrator import register as _register_integrator  # noqa: E402
from . import sampler  # noqa: E402
from . import pointsets, scenes  # noqa: E402,F401
from .pointsets import POINT_SETS, available  # noqa: E402,F401

__all__ = ["register", "ensure_variant", "pointsets", "sampler", "scenes", "POINT_SETS", "available"]

_init()
