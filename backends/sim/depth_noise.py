"""A Kinect V2-like depth noise model: what turns a rendered (true) depth image into a measured one.

Pure numpy and seeded: :meth:`DepthNoiseModel.apply` draws every random number from the
``numpy.random.Generator`` it is given, a fixed number per pixel, so the same generator state
and the same true depth give the same measured image, bit for bit.

The model, applied pixel by pixel to the true depth ``z`` (metres along the optical axis):

1. **Axial noise**, Gaussian along the optical axis, after Nguyen, Izadi and Lovell,
   "Modeling Kinect Sensor Noise for Improved 3D Reconstruction and Tracking" (3DIMPVT 2012),
   whose axial fit for a Kinect (v1) is ``sigma_z = 1.2 mm + 1.9 mm/m^2 (z - 0.4 m)^2`` for
   incidence angles of 10-60 degrees. It is applied here as Kinect V2-like: the same shape with
   a floor of 1.5 mm instead of 1.2 mm (an assumed, slightly conservative floor for the V2's
   time-of-flight sensor, not a fit)::

       sigma(z) = 1.5 mm + 1.9 mm/m^2 * (z - 0.4 m)^2

   1.8 mm at 0.8 m, 3.0 mm at 1.3 m, 5.9 mm at 2 m, 14.3 mm at 3 m. The paper's extra term
   for steep incidence (``theta^2 / (pi/2 - theta)^2``) is not modelled: steep surfaces are
   handled by the grazing-angle invalidation below.
2. **Lateral noise**: not modelled (Nguyen et al. measure ~0.8 px, roughly constant); its
   visible effect, ragged depth edges, is the flying-pixel invalidation below.
3. **Quantisation** to 1 mm (the sensor's uint16 millimetre output), after the noise.
4. **Invalid pixels** (NaN):

   - outside the operating range: true depth below 0.5 m or above 4.5 m (Kinect V2's range;
     decided on the true depth, so a wall at 4.55 m is never seen, and a measured value may
     stray a noise sigma beyond the limits), and wherever the true depth is not finite
     (nothing within the renderer's far plane);
   - **flying pixels** at depth discontinuities: a pixel whose 3 x 3 neighbourhood of true
     depths spans more than 0.02 times its nearest depth (20 mm at 1 m, 40 mm at 2 m: the pixel
     footprint, and with it the step across a tilted surface, grows with depth; a pixel next
     to one that sees nothing always qualifies) is NaN with probability 0.5 (the V2's driver
     drops most mixed pixels, not all);
   - **grazing angles**: the angle between the surface normal and the viewing ray above 80
     degrees, the normal estimated from the true depth with one-sided differences (per pixel
     and axis the smaller of the two steps, so an edge does not tilt the surfaces beside it);
   - **dropout**: any pixel is NaN with probability 0.1 %.

Random draws per call, all float32 and (H, W): one standard normal (the axial noise), then one
uniform ``q`` in [0, 1) that decides both rare events: a flying pixel when ``q < 0.5``, a dropout
when ``q >= 1 - 0.001`` (disjoint intervals, so each keeps its probability).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..camera_model import CameraIntrinsics

__all__ = ["DepthNoiseModel"]

_FAR = np.float32(1.0e4)
"""Stand-in depth (m) for pixels that see nothing and for outside the image: every step towards it is a discontinuity."""


@dataclass(frozen=True)
class DepthNoiseModel:
    """Kinect V2-like depth noise (the module docstring gives the model and its sources).

    Attributes:
        sigma_floor_m: axial noise standard deviation at ``sigma_z0_m``: 1.5 mm.
        sigma_quadratic_m: coefficient of ``(z - sigma_z0_m)^2``, m per m^2: 1.9 mm/m^2.
        sigma_z0_m: depth of the least noise: 0.4 m.
        quantum_m: depth quantisation step: 1 mm (0 disables it).
        min_range_m: nearest valid true depth: 0.5 m.
        max_range_m: farthest valid true depth: 4.5 m.
        flying_jump_per_m: a 3x3 span of true depth above this times the nearest depth of the
            window is a discontinuity: 0.02 (20 mm at 1 m).
        flying_probability: probability that a pixel at a discontinuity is NaN: 0.5.
        grazing_deg: incidence angle (normal to ray) above which a pixel is NaN: 80 degrees.
        dropout_probability: probability that any pixel is NaN: 0.001 (0.1 %).
    """

    sigma_floor_m: float = 0.0015
    sigma_quadratic_m: float = 0.0019
    sigma_z0_m: float = 0.4
    quantum_m: float = 0.001
    min_range_m: float = 0.5
    max_range_m: float = 4.5
    flying_jump_per_m: float = 0.02
    flying_probability: float = 0.5
    grazing_deg: float = 80.0
    dropout_probability: float = 0.001

    def __post_init__(self) -> None:
        for name in ("sigma_floor_m", "sigma_quadratic_m", "quantum_m", "min_range_m", "flying_jump_per_m"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not self.min_range_m < self.max_range_m:
            raise ValueError(f"need min_range_m < max_range_m, got {self.min_range_m} and {self.max_range_m}")
        if not 0.0 <= self.flying_probability + self.dropout_probability <= 1.0 or min(self.flying_probability, self.dropout_probability) < 0:
            raise ValueError(
                f"flying_probability and dropout_probability must be probabilities summing to at most 1, got {self.flying_probability} and {self.dropout_probability}"
            )
        if not 0.0 < self.grazing_deg <= 90.0:
            raise ValueError(f"grazing_deg must be in (0, 90], got {self.grazing_deg}")

    def sigma(self, depth_m: NDArray[np.floating] | float) -> NDArray[np.float32]:
        """Axial noise standard deviation (float32, m) at true depth ``depth_m`` (m), any shape."""
        z = np.asarray(depth_m, dtype=np.float32) - np.float32(self.sigma_z0_m)
        z *= z
        z *= np.float32(self.sigma_quadratic_m)
        z += np.float32(self.sigma_floor_m)
        return z

    def apply(
        self, depth_true: NDArray[np.floating], intrinsics: CameraIntrinsics, rng: np.random.Generator, *, band_rows: int = 64
    ) -> NDArray[np.float32]:
        """The measured depth image: float32 (H, W) metres along the optical axis, NaN where invalid.

        Args:
            depth_true: true depth along the optical axis (H, W), metres; non-finite where nothing was hit.
            intrinsics: the depth camera (its size must be (W, H)).
            rng: the camera's generator; advanced by one (H, W) float32 normal and one uniform draw.
            band_rows: rows processed at a time (performance only, the result does not depend on
                it: a 64 x 512 float32 band stays in the CPU cache, ~1.5x faster than whole images).
        """
        z = np.asarray(depth_true, dtype=np.float32)
        if z.shape != (intrinsics.height, intrinsics.width):
            raise ValueError(f"depth image is {z.shape}, the camera is {intrinsics.height}x{intrinsics.width}")
        if band_rows < 1:
            raise ValueError(f"band_rows must be >= 1, got {band_rows}")
        gaussian = rng.standard_normal(z.shape, dtype=np.float32)
        uniform = rng.random(z.shape, dtype=np.float32)
        measured = np.empty(z.shape, dtype=np.float32)
        for top in range(0, z.shape[0], band_rows):
            bottom = min(top + band_rows, z.shape[0])
            measured[top:bottom] = self._measure_band(z, top, bottom, gaussian[top:bottom], uniform[top:bottom], intrinsics)
        return measured

    def _measure_band(
        self,
        z_all: NDArray[np.float32],
        top: int,
        bottom: int,
        gaussian: NDArray[np.float32],
        uniform: NDArray[np.float32],
        intrinsics: CameraIntrinsics,
    ) -> NDArray[np.float32]:
        """Rows ``top:bottom`` of the measured image, from the whole true image ``z_all`` (for the neighbours)."""
        height = z_all.shape[0]
        first, last = max(top - 1, 0), min(bottom + 1, height)  # the band and its neighbour rows
        halo = z_all[first:last]
        finite_halo = np.isfinite(halo)
        halo = np.where(finite_halo, halo, _FAR)
        inner = slice(top - first, top - first + bottom - top)
        z = halo[inner]

        measured = self.sigma(z)
        measured *= gaussian
        measured += z
        if self.quantum_m > 0:
            measured *= np.float32(1.0 / self.quantum_m)
            np.round(measured, out=measured)
            measured *= np.float32(self.quantum_m)

        invalid = ~finite_halo[inner]
        invalid |= z < np.float32(self.min_range_m)
        invalid |= z > np.float32(self.max_range_m)
        invalid |= uniform >= np.float32(1.0 - self.dropout_probability)
        above = halo[inner.start - 1] if top > 0 else None
        below = halo[inner.stop] if bottom < height else None
        invalid |= _grazing(z, above, below, top, intrinsics, self.grazing_deg)
        nearest = _filter3(halo, np.minimum)[inner]
        span = _filter3(halo, np.maximum)[inner]
        span -= nearest
        nearest *= np.float32(self.flying_jump_per_m)
        invalid |= (span > nearest) & (uniform < np.float32(self.flying_probability))
        measured[invalid] = np.nan
        return measured


def _filter3(image: NDArray[np.float32], reduce: np.ufunc) -> NDArray[np.float32]:
    """The 3 x 3 running ``np.maximum`` or ``np.minimum`` of ``image`` (H, W); outside the image is ignored."""
    rows = image.copy()
    reduce(rows[1:], image[:-1], out=rows[1:])
    reduce(rows[:-1], image[1:], out=rows[:-1])
    out = rows.copy()
    reduce(out[:, 1:], rows[:, :-1], out=out[:, 1:])
    reduce(out[:, :-1], rows[:, 1:], out=out[:, :-1])
    return out


def _grazing(
    z: NDArray[np.float32],
    above: NDArray[np.float32] | None,
    below: NDArray[np.float32] | None,
    top: int,
    intrinsics: CameraIntrinsics,
    limit_deg: float,
) -> NDArray[np.bool_]:
    """Whether the surface at each pixel of rows ``top:top + len(z)`` is seen at more than ``limit_deg`` from its normal.

    ``z`` (h, W) are the rows' finite depths, ``above`` and ``below`` (W,) the neighbouring rows
    (None outside the image). With ``P = z (x, y, 1)``, ``x = (u - cx) / fx``, ``y = (v - cy) / fy``,
    and the depth slopes ``a = dz/du``, ``b = dz/dv`` (per axis the one-sided difference of
    smaller magnitude), the normal ``dP/du x dP/dv`` is ``z (-a / fy, -b / fx, a x / fy + b y / fx
    + z / (fx fy))``, and its dot product with the ray ``r = (x, y, 1)`` is ``z^2 / (fx fy)``: the
    test is ``(n . r)^2 < cos^2(limit) |n|^2 |r|^2``, without square roots.
    """
    fx, fy = np.float32(intrinsics.fx), np.float32(intrinsics.fy)
    x = ((np.arange(intrinsics.width, dtype=np.float32) - np.float32(intrinsics.cx)) / fx)[None, :]
    y = ((np.arange(top, top + z.shape[0], dtype=np.float32) - np.float32(intrinsics.cy)) / fy)[:, None]
    a = _smaller_step_u(z)
    a *= np.float32(1.0) / fy
    b = _smaller_step_v(z, above, below)
    b *= np.float32(1.0) / fx
    dot = z * (np.float32(1.0) / (fx * fy))
    norm = a * x  # n_z, then |n|^2 cos^2(limit) |r|^2
    norm += b * y
    norm += dot
    norm *= norm
    a *= a
    b *= b
    norm += a
    norm += b
    norm *= (x * x + y * y + np.float32(1.0)) * np.float32(math.cos(math.radians(limit_deg)) ** 2)
    dot *= dot
    return np.asarray(dot < norm)


def _smaller_step_u(z: NDArray[np.float32]) -> NDArray[np.float32]:
    """Per pixel, the difference to the left or right neighbour (right minus left), whichever is smaller in magnitude.

    Outside the image counts as :data:`_FAR` away, so a border pixel takes its inner step.
    """
    diff = np.empty((z.shape[0], z.shape[1] + 1), dtype=np.float32)
    np.subtract(z[:, 1:], z[:, :-1], out=diff[:, 1:-1])
    diff[:, 0] = diff[:, -1] = _FAR
    magnitude = np.abs(diff)
    return np.where(magnitude[:, :-1] <= magnitude[:, 1:], diff[:, :-1], diff[:, 1:])


def _smaller_step_v(z: NDArray[np.float32], above: NDArray[np.float32] | None, below: NDArray[np.float32] | None) -> NDArray[np.float32]:
    """Per pixel, the difference to the upper or lower neighbour (lower minus upper), whichever is smaller in magnitude.

    ``above`` and ``below`` are the rows beyond ``z``'s first and last; None (outside the image) counts as :data:`_FAR` away.
    """
    diff = np.empty((z.shape[0] + 1, z.shape[1]), dtype=np.float32)
    np.subtract(z[1:], z[:-1], out=diff[1:-1])
    if above is None:
        diff[0] = _FAR
    else:
        np.subtract(z[0], above, out=diff[0])
    if below is None:
        diff[-1] = _FAR
    else:
        np.subtract(below, z[-1], out=diff[-1])
    magnitude = np.abs(diff)
    return np.where(magnitude[:-1] <= magnitude[1:], diff[:-1], diff[1:])
