"""Synchronous unbalance load: F_v = m e Ω² cos(Ωt + φ), F_w = m e Ω² sin(Ωt + φ) (SPEC §1).

The spin turns from v towards w, which fixes the sign convention of the gyroscopic matrix.
"""

from __future__ import annotations

import numpy as np


def unbalance_vectors(
    n_dof: int, placement: np.ndarray, me: float, phase: float
) -> tuple[np.ndarray, np.ndarray]:
    """Cosine and sine load vectors (per Ω²) of an unbalance ``me`` [kg m] at ``phase`` [rad].

    ``placement`` is (n_dof, 2): the columns map the local (v, w) force to global DOFs (a node's
    v and w selectors, or Hermite shape functions when the unbalance sits inside an element).
    cos(Ωt + φ) = cos φ cos Ωt − sin φ sin Ωt;  sin(Ωt + φ) = sin φ cos Ωt + cos φ sin Ωt.
    """
    bv, bw = placement[:, 0], placement[:, 1]
    f_cos = me * (np.cos(phase) * bv + np.sin(phase) * bw)
    f_sin = me * (-np.sin(phase) * bv + np.cos(phase) * bw)
    return f_cos, f_sin
