"""Registering our Mitsuba plugins: once per variant, and only in the vectorised (Dr.Jit) variants."""
from __future__ import annotations

from typing import Callable

import mitsuba as mi


def register_once(kind: str, name: str, make_class: Callable[[], type], classes: dict[str, type]) -> None:
    """Register plugin `name` of `kind` ("sampler" or "integrator") in the current variant, building its
    class with `make_class` (Mitsuba's base classes exist only once a variant is set); `classes` holds
    the class per variant, so a second call in the same variant does nothing."""
    variant = mi.variant()
    if variant is None:
        raise ValueError("no Mitsuba variant is set")
    if not variant.startswith(("llvm_", "cuda_")):
        raise ValueError(f"{name} is vectorised with Dr.Jit: it needs an llvm_* or cuda_* variant, not '{variant}'")
    if variant in classes:
        return
    cls = make_class()
    getattr(mi, f"register_{kind}")(name, lambda props: cls(props))
    classes[variant] = cls
