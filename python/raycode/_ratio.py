"""The speed ratio of two timed series with its uncertainty: the one place that turns paired
timings into "wins", "loses" or "within noise" (the report and the study driver both use it).

The samples are paired by round: sample i of both series ran in the same interleaved round
(A B A B ...), so slow phases of a shared machine hit both alike and cancel in the pair's ratio.
The interval is a percentile bootstrap of the median pair ratio (Efron & Tibshirani, "An
Introduction to the Bootstrap", 1993, ch. 13), with a fixed seed so that a report is
reproducible from its results.json.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

#: Resamples of the bootstrap, and the share of the interval.
BOOTSTRAP_RESAMPLES = 2000
CONFIDENCE = 0.95
#: The fewest pairs a verdict is given for (fewer: "within noise" by rule, with the interval).
MIN_PAIRS = 5
_SEED = 20261218


@dataclass(frozen=True)
class Ratio:
    """Speed of a over b: ratio > 1 means a is faster. lo and hi bound the interval."""

    ratio: float
    lo: float
    hi: float
    verdict: str  # "wins", "loses" or "within noise" (a against b)
    pairs: int

    def as_dict(self) -> dict:
        return {"ratio": self.ratio, "lo": self.lo, "hi": self.hi, "verdict": self.verdict,
                "pairs": self.pairs}


def paired_ratio(seconds_a: Sequence[float], seconds_b: Sequence[float]) -> Ratio:
    """Speed of a over b from paired run times (seconds of one trace per round)."""
    a = np.asarray(seconds_a, dtype=float)
    b = np.asarray(seconds_b, dtype=float)
    if a.shape != b.shape or a.ndim != 1 or a.size == 0:
        raise ValueError(f"paired_ratio: the series must be paired and non-empty "
                         f"(got {a.size} and {b.size} samples)")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and np.all(a > 0) and np.all(b > 0)):
        raise ValueError("paired_ratio: every time must be finite and positive")
    pair = b / a
    ratio = float(np.median(pair))
    rng = np.random.default_rng(_SEED)
    idx = rng.integers(0, pair.size, size=(BOOTSTRAP_RESAMPLES, pair.size))
    medians = np.median(pair[idx], axis=1)
    tail = (1.0 - CONFIDENCE) / 2.0
    lo, hi = (float(x) for x in np.quantile(medians, [tail, 1.0 - tail]))
    if pair.size < MIN_PAIRS:
        verdict = "within noise"
    elif lo > 1.0:
        verdict = "wins"
    elif hi < 1.0:
        verdict = "loses"
    else:
        verdict = "within noise"
    return Ratio(ratio, lo, hi, verdict, int(pair.size))
