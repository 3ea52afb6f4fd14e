"""Joint-path thinning: fewer waypoints for the same motion (pure numpy).

Ruckig's community edition times a multi-waypoint path rest-to-rest at every via (see
:mod:`.timing`), so a Cartesian path solved every centimetre stops every centimetre. Most of those
waypoints are nearly collinear in joint space: :func:`thin_path` keeps only the ones that matter
(Ramer-Douglas-Peucker with a joint-space tolerance). The thinned path deviates from the original by
at most ``tol_rad`` per joint between kept waypoints; callers re-check it in the planning scene.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["thin_path"]


def thin_path(path: NDArray[np.float64], tol_rad: float = 0.01) -> NDArray[np.float64]:
    """The waypoints of ``path`` (N, J) rad that keep every dropped one within ``tol_rad`` (max over joints) of the chords.

    The first and last rows are always kept; a path of fewer than 3 rows is returned as is (a copy).
    """
    rows = np.asarray(path, dtype=np.float64)
    if rows.ndim != 2:
        raise ValueError(f"thin_path: path must be (N, J), got shape {rows.shape}")
    if len(rows) < 3:
        return rows.copy()
    keep = np.zeros(len(rows), dtype=bool)
    keep[0] = keep[-1] = True
    stack = [(0, len(rows) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        t = np.linspace(0.0, 1.0, j - i + 1)[1:-1, None]
        chord = rows[i] + t * (rows[j] - rows[i])
        deviation = np.max(np.abs(rows[i + 1 : j] - chord), axis=1)
        k = int(np.argmax(deviation))
        if deviation[k] > tol_rad:
            m = i + 1 + k
            keep[m] = True
            stack.extend([(i, m), (m, j)])
    out: NDArray[np.float64] = rows[keep]
    return out
