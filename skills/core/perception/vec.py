"""Small vector helpers shared by the perception stages: ``np.cross`` without its per-call overhead.

``np.cross`` spends ~50 us per call on axis handling; the stages call it thousands of times per
frame on single 3-vectors, so these write the products out (same arithmetic, same results).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["cross", "cross3", "plane_basis", "unit3"]

FloatArray = NDArray[np.float64]


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product over the last axis of (..., 3) arrays (broadcast)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    out: FloatArray = np.empty(np.broadcast_shapes(a.shape, b.shape))
    np.subtract(a[..., 1] * b[..., 2], a[..., 2] * b[..., 1], out=out[..., 0])
    np.subtract(a[..., 2] * b[..., 0], a[..., 0] * b[..., 2], out=out[..., 1])
    np.subtract(a[..., 0] * b[..., 1], a[..., 1] * b[..., 0], out=out[..., 2])
    return out


def cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product of two 3-vectors (3,)."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def unit3(vector: FloatArray) -> FloatArray:
    """``vector`` (3,) scaled to unit length; ValueError when it is zero."""
    norm = float(np.linalg.norm(vector))
    if norm < 1e-12:
        raise ValueError("zero-length direction")
    out: FloatArray = np.asarray(vector, dtype=np.float64) / norm
    return out


def plane_basis(normal: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors (3,) spanning the plane orthogonal to the unit ``normal``, right-handed with it."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = unit3(cross3(helper, normal))
    e2 = cross3(normal, e1)
    return e1, e2
