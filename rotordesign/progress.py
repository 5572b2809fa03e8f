"""A dependency-free progress bar for long loops (speeds, cases, time steps)."""

from __future__ import annotations

import sys
import time
from collections.abc import Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")


def progress(items: Iterable[T], total: int | None = None, label: str = "") -> Iterator[T]:
    """Yield ``items`` while drawing ``label [####....] i/n  elapsed`` on stderr.

    Redraws in place on a terminal; elsewhere (CI, logs) prints about ten lines in all.
    """
    if total is None:
        total = len(items)  # type: ignore[arg-type]
    tty = sys.stderr.isatty()
    start, last_decile, open_line = time.perf_counter(), -1, False
    try:
        for i, item in enumerate(items, 1):
            yield item
            elapsed = time.perf_counter() - start
            frac = i / total if total else 1.0
            bar = "#" * int(24 * frac)
            line = f"{label} [{bar:<24}] {i}/{total}  {elapsed:6.1f} s"
            if tty:
                open_line = i != total
                sys.stderr.write("\r" + line + ("" if open_line else "\n"))
            elif int(10 * frac) != last_decile:
                last_decile = int(10 * frac)
                sys.stderr.write(line + "\n")
            sys.stderr.flush()
    finally:  # a loop that stops early (a sweep at its ε limit) ends the redrawn line too
        if open_line:
            sys.stderr.write("\n")
            sys.stderr.flush()
