"""What every analysis receives: the model, where to write, and how to report progress."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from rotordesign.model.config import RotorModel


@dataclass(frozen=True)
class AnalysisContext:
    model: RotorModel
    out_dir: Path
    progress: Callable[[str], None] = print  # one line per stage
    figures: bool = True
    nodes: tuple[str, ...] = ()  # output locations: support or mass names (empty = all supports)
