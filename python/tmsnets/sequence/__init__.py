"""Progressive (0,2)-sequences: representation, analysis, construction, shipped sets."""
from __future__ import annotations

from .analysis import BITS, MAX_M, PrefixStats, SequenceAnalysis, WorstPrefix, analyze_sequence, as_sequence, read_sequence
from .baselines import BASELINES, baseline
from .sets import DATA_DIR, available_sets, best, load_set, short
from .exports import EXPORT_FORMATS, export
from .build import build, r_values

__all__ = [
    "BITS", "MAX_M", "PrefixStats", "SequenceAnalysis", "WorstPrefix", "analyze_sequence", "as_sequence",
    "read_sequence", "BASELINES", "baseline", "DATA_DIR", "available_sets", "best", "load_set", "short",
    "EXPORT_FORMATS", "export", "TMSSequenceEngine", "build", "r_values",
]


def __getattr__(name):
    # Loaded on first use, like tmsnets.TMSNetEngine: scipy.stats is slow to import.
    if name == "TMSSequenceEngine":
        from .engine import TMSSequenceEngine
        return TMSSequenceEngine
    raise AttributeError(f"module 'tmsnets.sequence' has no attribute {name!r}")
