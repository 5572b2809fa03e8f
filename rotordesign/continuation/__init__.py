"""Pseudo-arclength continuation on a residual protocol R(x, λ), with folds and fold curves."""

from rotordesign.continuation.arclength import Branch, Fold, Problem, Settings, Status, trace
from rotordesign.continuation.folds import FoldProblem, refine_fold, trace_fold_curve

__all__ = [
    "Branch",
    "Fold",
    "FoldProblem",
    "Problem",
    "Settings",
    "Status",
    "refine_fold",
    "trace",
    "trace_fold_curve",
]
