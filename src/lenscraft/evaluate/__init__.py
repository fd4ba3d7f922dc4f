"""Evaluation: metrics on feature arrays, the independent trajectory-text judge, geometric
adherence, the E.T.- and CCD-style baselines, and the report (docs/evaluation.md).

Heavy parts (torch) are imported only by the modules that need them; ``metrics`` is NumPy
and SciPy only.
"""

from lenscraft.evaluate.metrics import (
    PRDC,
    alignment_score,
    alignment_scores,
    distribution_metrics,
    frechet_distance,
    prdc,
    recall_at_k,
)

__all__ = [
    "PRDC",
    "alignment_score",
    "alignment_scores",
    "distribution_metrics",
    "frechet_distance",
    "prdc",
    "recall_at_k",
]
