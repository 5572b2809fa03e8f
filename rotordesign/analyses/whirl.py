"""Whirl of a mode shape: forward, backward or mixed, from the sense of the orbits along the shaft.

SPEC §1: the spin turns from v towards w. A node moving as v = Re(V e^{λt}), w = Re(W e^{λt})
traces an ellipse (a circle for an isotropic rotor, a straight line in the limit); it splits into
a forward circle F = (V + iW)/2 and a backward circle B = (V − iW)/2, and

    h = |F|² − |B|² = −Im(conj(V) W)

is the ellipse's signed area over π: > 0 when the node orbits forward (from v towards w), < 0
backward, 0 for a straight line. Forward: v = cos ωt, w = sin ωt, i.e. W = −iV, gives h = |V|².
The slopes (θz, θy) count too, weighted by ℓ² (ℓ a typical element length turns a slope into a
displacement across one element), so a pure tilt mode still has a sense.

The rule (the same for circular, elliptical and mixed modes): the sum of h over all nodes decides
forward or backward, *unless* the nodes that orbit the other way carry more than
:data:`MIXED_FRACTION` of Σ|h| — then the mode is "mixed" (part of the shaft whirls forward, part
backward, as near an anisotropic bearing). A mode whose orbits are all straight lines (no sense
at all: |Σ h| ≤ 1e-9 of the orbit sizes, e.g. the planar modes of an anisotropic rotor at rest)
is also "mixed". :func:`forward_fraction` is the share Σ h⁺ / Σ |h| ∈ [0, 1] behind the label.

ROSS labels a mode "Forward" only if every node's orbit is forward and "Mixed" otherwise; the
tolerance here keeps a mode whose nodes of tiny orbit (next to a stiff bearing) turn the other way
from being called mixed, so labels can differ from ROSS's for such modes.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

MIXED_FRACTION = 0.2


def node_whirl(shape: np.ndarray, ell: float) -> np.ndarray:
    """h = |F|² − |B|² = −Im(conj V · W) of each (v, w) and, weighted by ℓ², each (θz, θy)."""
    V, W = shape[0::2], shape[1::2]  # (v, θz, v, θz, ...) and (w, θy, ...)
    weight = np.tile([1.0, ell**2], len(V) // 2)
    return -np.imag(np.conj(V) * W) * weight


def forward_fraction(shape: np.ndarray, ell: float = 0.0) -> float:
    """Σ h⁺ / Σ |h|: 1 for a purely forward mode, 0 purely backward, 0.5 with no sense."""
    h = node_whirl(shape, ell)
    scale = np.abs(h).sum()
    return float(h[h > 0].sum() / scale) if scale > 0 else 0.5


def whirl_of(shape: np.ndarray, ell: float = 0.0) -> str:
    """ "forward", "backward" or "mixed" by the rule of the module docstring."""
    h = node_whirl(shape, ell)
    total, scale = h.sum(), np.abs(h).sum()
    if scale <= 1e-9 * orbit_size(shape, ell):
        return "mixed"  # straight-line orbits: no whirl sense
    disagree = np.abs(h[np.sign(h) != np.sign(total)]).sum()
    if disagree > MIXED_FRACTION * scale:
        return "mixed"
    return "forward" if total > 0 else "backward"


EXCITED = 1e-2  # forward circles' share of a backward mode's orbits from which unbalance drives it


def orbit_size(shape: np.ndarray, ell: float = 0.0) -> float:
    """Σ (|V|² + |W|²) over the nodes, the slopes weighted by ℓ² as in :func:`node_whirl`."""
    V, W = shape[0::2], shape[1::2]
    return float(np.sum((np.abs(V) ** 2 + np.abs(W) ** 2) * np.tile([1.0, ell**2], len(V) // 2)))


def forward_circle_share(shape: np.ndarray, ell: float = 0.0) -> float:
    """Σ|F|² / Σ(|F|² + |B|²) over the nodes (slopes weighted by ℓ²), F = (V + iW)/2 and
    B = (V − iW)/2 the forward and backward circles of each orbit: the part of the mode an
    unbalance (a forward-rotating force) can drive. 0 for a circular backward mode (an isotropic
    rotor's), between 0 and ½ for the elliptical backward modes of an anisotropic one. With
    |F|² − |B|² = h (:func:`node_whirl`) and |F|² + |B|² = (|V|² + |W|²)/2 it is
    ½ + Σh / :func:`orbit_size`."""
    size = orbit_size(shape, ell)
    return 0.5 + float(node_whirl(shape, ell).sum()) / size if size > 0 else 0.0


def unbalance_excited(shape: np.ndarray, ell: float = 0.0) -> bool:
    """Whether an unbalance drives this mode where its branch meets the 1× line: every forward
    or mixed mode, and a backward one whose orbits are elliptical enough (a forward-circle share
    ≥ :data:`EXCITED`): a rotor on anisotropic bearings has such a "split" critical below each
    forward one (ROSS lists them as mixed; on the ROSS anisotropic Timoshenko rotor a 115 µm
    unbalance peak at 7274 rpm was no critical speed here)."""
    return whirl_of(shape, ell) != "backward" or forward_circle_share(shape, ell) >= EXCITED


def normalise(shape: np.ndarray) -> np.ndarray:
    """Scale so the largest node orbit (|V|² + |W|²)^½ is 1, the largest component real > 0."""
    r = np.abs(shape[0::4]) ** 2 + np.abs(shape[1::4]) ** 2
    j = int(np.argmax(r))
    if r[j] == 0:  # rotation-only shape (cannot happen for a rotor with mass on every node)
        return shape / shape[np.argmax(np.abs(shape))]
    k = 4 * j + int(np.abs(shape[4 * j + 1]) > np.abs(shape[4 * j]))
    return shape * (np.exp(-1j * np.angle(shape[k])) / np.sqrt(r[j]))


def split_whirl(shapes: np.ndarray, ell: float) -> np.ndarray:
    """Turn a degenerate pair (columns spanning one eigenspace) into its pure-whirl combinations.

    At Ω = 0 an isotropic rotor has every eigenvalue twice and the solver returns any basis of the
    pair (often planar v and w modes); the extremes of the whirl form (:func:`node_whirl`) over
    the pair are its forward and backward circular modes.
    """
    V, W = shapes[0::2], shapes[1::2]
    weight = np.tile([1.0, ell**2], V.shape[0] // 2)[:, None]
    H = 0.5j * (V.conj().T @ (weight * W) - W.conj().T @ (weight * V))  # Hermitian
    gram = shapes.conj().T @ shapes
    _, c = la.eigh(H, gram)
    return shapes @ c
