"""tmsnets: (t,m,s)-nets in base 2 with maximized toroidal minimum distance (the public API).

Points are integers on the 2^m grid (dtype uint32) unless floats are asked for; squared distances
are exact integers (``d2``). The library lives in layers: ``api`` (nets, t, distance), ``bounds``,
``verify``, ``randomize``, ``engine``, ``io``, ``catalog`` and ``results``, ``search``, ``paper``;
the command line (``tmsnets.cli``) sits on top and nothing in the library imports it.
"""
from __future__ import annotations

from .api import *  # noqa: F401,F403
from .api import __all__ as _api_all
from . import bounds, randomize, verify  # noqa: F401
from . import catalog  # noqa: F401
from .sequence import analyze_sequence  # noqa: F401
from .discrepancy import discrepancy  # noqa: F401

__all__ = list(_api_all) + ["bounds", "randomize", "verify", "catalog", "TMSNetEngine", "analyze_sequence", "discrepancy"]


def __getattr__(name):
    # The scipy.stats.qmc engine is loaded on first use: scipy.stats costs ~0.7 s to import, and the
    # command line and most of the library never need it.
    if name == "TMSNetEngine":
        from .engine import TMSNetEngine
        return TMSNetEngine
    raise AttributeError(f"module 'tmsnets' has no attribute {name!r}")
