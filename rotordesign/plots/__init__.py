"""plots: figures of results (no solver imports); x in rpm."""

from __future__ import annotations


def case_colours(n: int) -> list:
    """A distinct colour per curve of an overlay: matplotlib's ten-colour cycle for up to ten,
    else ``n`` colours spread over viridis (the cycle repeated after ten, so a study's 60 µm
    and 220 µm cases were drawn alike)."""
    if n <= 10:
        return [f"C{k}" for k in range(n)]
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(k / (n - 1)) for k in range(n)]
