"""The statistics every report shares: the success rule (a label above
:data:`DECISION_BOUNDARY`), the Wilson interval of a success rate and the exact McNemar test of two
paired success vectors (the Rust reports use the same rule and interval)."""

from __future__ import annotations

import numpy as np

#: Decision boundary between failed and successful grasps (on labels and predictions).
DECISION_BOUNDARY = 0.5


def wilson_interval(hits: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson score interval of a proportion ``hits / n`` (scipy's
    ``binomtest(...).proportion_ci(method="wilson")``; ``(0, 1)`` without grasps).

    >>> [round(v, 3) for v in wilson_interval(509, 600)]
    [0.817, 0.875]
    """
    from scipy.stats import binomtest

    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(hits, n).proportion_ci(confidence_level=0.95, method="wilson")
    return (float(ci.low), float(ci.high))


def mcnemar(first: np.ndarray, second: np.ndarray) -> dict[str, float]:
    """Exact two-sided McNemar test of two paired success vectors (labels): ``only_first`` and
    ``only_second`` count the grasps exactly one of them holds, ``p_value`` is the binomial test
    of those discordant grasps against ½ (1 when there are none)."""
    from scipy.stats import binomtest

    a = np.asarray(first) > DECISION_BOUNDARY
    b = np.asarray(second) > DECISION_BOUNDARY
    only_first, only_second = int(np.sum(a & ~b)), int(np.sum(~a & b))
    n = only_first + only_second
    p = 1.0 if n == 0 else float(binomtest(only_first, n, 0.5).pvalue)
    return {"only_first": only_first, "only_second": only_second, "p_value": p}


def succeeded(labels: np.ndarray) -> np.ndarray:
    """The success rule: a grasp succeeded when its Eq. 1 label (or predicted quality) exceeds
    :data:`DECISION_BOUNDARY`.

    >>> succeeded(np.array([0.2, 0.5, 0.9])).tolist()
    [False, False, True]
    """
    return np.asarray(labels) > DECISION_BOUNDARY
