"""The artificial potential field that picks where an interfering obstacle goes (paper B, Sec. III, Eq. 1-3, Figs. 2-4).

For the obstacle to move, every point ``p`` of the table gets

- **attraction** to the obstacle's own position ``o`` (Eq. 1): ``F_at(p) = k_at * d``, ``d = |p - o|``,
  so the obstacle stays as near as it can to where it was (a short, cheap move);
- **repulsion** from every *other* object ``j``, the target included (Eq. 2), decreasing with the
  distance ``d_j = |p - o_j|`` to its position and scaled by its height ``O_h``::

      F_re(p) = sum_j  k_re * O_h_j * exp(-(d_j - u)^2 / (2 sigma^2))

- **total** (Eq. 3): ``F = F_re + F_at``. The new position is the minimum of ``F`` over the cells
  the obstacle may go to (:mod:`.placement`), ties broken by the distance to the obstacle.

**Eq. 2 is lost** in the paper's text (only "where k_re is a gain, d is the distance to this object,
and O_h is its height", and Fig. 3's parameters ``k_re = 1, u = 0, sigma = 10``, survive). The
choice here is the Gaussian of the distance above, because:

- ``u`` and ``sigma`` are the names of a Gaussian's mean and standard deviation, and with ``u = 0``
  the bump is centred on the object: the largest repulsion is on the object, decreasing with
  distance, as the text says ("its value will increase when the distance to the object becomes
  shortening");
- it is finite on the object (``k_re * O_h``), so the maps of Figs. 3-4 are plottable bumps, where
  Khatib's ``(1/d - 1/d0)^2`` repulsion (whose parameters would be a gain and a cut-off distance,
  not ``u`` and ``sigma``) is infinite there;
- scaled by ``O_h`` it does what the paper wants of height: a tall object pushes the obstacle
  farther away (the slope of a bottle's repulsion, 21 cm high, is steeper than the attraction's
  0.18 out to ~2.6 sigma from it; an apple's, 6 cm, out to ~1.9 sigma), so the obstacle is not put
  where it would block the target again, nor in a tall object's way.

**Units.** The paper's parameters are in centimetres (``sigma = 10`` on a 100 cm square); the code
is in metres. ``F_at`` and ``F_re`` are both a dimensionless gain times a length (``d``, ``O_h``), so
measuring every length in metres divides the whole field by 100 and moves no minimum: ``k_at = 0.18``
and ``k_re = 1`` keep their values, ``u = 0 cm -> 0 m``, ``sigma = 10 cm -> 0.10 m``, and ``F`` is in
metres (the paper's value / 100).

Pure functions: a grid (cell centres, world frame, m) and objects in, arrays (ny, nx) out; the
objects are :class:`~clutterbt.skills.clear_then_grasp.types.TableObject` (only ``id``,
``position``, ``footprint`` and ``height`` are read).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from clutterbt.backends.workspace import TableGeometry
from clutterbt.skills.clear_then_grasp.types import FloatArray, TableObject

__all__ = ["PAPER_PARAMS", "ApfParams", "PlacementGrid", "PotentialField", "attraction_map", "potential_field", "repulsion_map"]


@dataclass(frozen=True)
class ApfParams:
    """The field's parameters, in metres (the module docstring maps the paper's centimetres).

    Attributes:
        k_at: attraction gain (Eq. 1), per unit of distance: 0.18 (Fig. 2).
        k_re: repulsion gain (Eq. 2): 1 (Fig. 3).
        u_m: the repulsion's peak distance from an object, m: 0 (Fig. 3's u = 0).
        sigma_m: the repulsion's width, m: 0.10 (Fig. 3's sigma = 10 cm).
    """

    k_at: float = 0.18
    k_re: float = 1.0
    u_m: float = 0.0
    sigma_m: float = 0.10

    def __post_init__(self) -> None:
        if self.k_at < 0.0 or self.k_re < 0.0:
            raise ValueError(f"the gains must be >= 0, got k_at={self.k_at}, k_re={self.k_re}")
        if self.sigma_m <= 0.0:
            raise ValueError(f"sigma_m must be > 0, got {self.sigma_m}")


PAPER_PARAMS = ApfParams()
"""The paper's values: k_at = 0.18, k_re = 1, u = 0, sigma = 10 cm."""


@dataclass(frozen=True)
class PlacementGrid:
    """Cell centres of a regular grid on the table, world frame (x away from the robot, y to its left), m.

    Maps over it are (ny, nx) arrays: row ``i`` is ``y[i]``, column ``j`` is ``x[j]``.

    Attributes:
        x: (nx,) increasing cell-centre x, m.
        y: (ny,) increasing cell-centre y, m.
        cell_m: the spacing, m.
    """

    x: FloatArray
    y: FloatArray
    cell_m: float

    @classmethod
    def square(cls, centre: tuple[float, float], side_m: float = 1.0, cell_m: float = 0.01) -> PlacementGrid:
        """A ``side_m`` square centred on ``centre`` (the paper's maps: 100 cm x 100 cm), cells of ``cell_m``."""
        return cls.rectangle((centre[0] - side_m / 2.0, centre[0] + side_m / 2.0), (centre[1] - side_m / 2.0, centre[1] + side_m / 2.0), cell_m)

    @classmethod
    def over_table(cls, table: TableGeometry, cell_m: float = 0.01, margin_m: float = 0.0) -> PlacementGrid:
        """The table top, ``margin_m`` inside its edges, in cells of ``cell_m``."""
        (cx, cy), (sx, sy) = table.center_xy, table.size_xy
        hx, hy = sx / 2.0 - margin_m, sy / 2.0 - margin_m
        if hx <= 0.0 or hy <= 0.0:
            raise ValueError(f"margin_m {margin_m} leaves nothing of a {sx} x {sy} m table top")
        return cls.rectangle((cx - hx, cx + hx), (cy - hy, cy + hy), cell_m)

    @classmethod
    def rectangle(cls, x_range: tuple[float, float], y_range: tuple[float, float], cell_m: float = 0.01) -> PlacementGrid:
        """Cells of ``cell_m`` covering ``[x0, x1] x [y0, y1]`` (m): centres half a cell inside, as many as fit."""
        if cell_m <= 0.0:
            raise ValueError(f"cell_m must be > 0, got {cell_m}")
        axes = []
        for lo, hi in (x_range, y_range):
            if hi - lo < cell_m:
                raise ValueError(f"the range [{lo}, {hi}] is narrower than one cell of {cell_m} m")
            n = int(np.floor((hi - lo) / cell_m + 1e-9))
            start = lo + ((hi - lo) - n * cell_m) / 2.0 + cell_m / 2.0
            axes.append(start + cell_m * np.arange(n))
        return cls(np.asarray(axes[0], dtype=np.float64), np.asarray(axes[1], dtype=np.float64), float(cell_m))

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx)."""
        return (len(self.y), len(self.x))

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(x0, x1, y0, y1)``: the cells' outer edges, m."""
        h = self.cell_m / 2.0
        return (float(self.x[0] - h), float(self.x[-1] + h), float(self.y[0] - h), float(self.y[-1] + h))

    def xy(self) -> FloatArray:
        """(ny, nx, 2) cell centres (x, y), m."""
        xx, yy = np.meshgrid(self.x, self.y)
        out: FloatArray = np.stack([xx, yy], axis=-1)
        return out

    def distance_to(self, point: FloatArray) -> FloatArray:
        """(ny, nx) distance from each cell centre to ``point`` (2,), m."""
        dx = self.x[None, :] - float(point[0])
        dy = self.y[:, None] - float(point[1])
        out: FloatArray = np.hypot(dx, dy)
        return out

    def cell_of(self, point: FloatArray) -> tuple[int, int]:
        """(row, column) of the cell nearest ``point`` (2,) (clamped to the grid)."""
        col = int(np.clip(np.rint((float(point[0]) - self.x[0]) / self.cell_m), 0, len(self.x) - 1))
        row = int(np.clip(np.rint((float(point[1]) - self.y[0]) / self.cell_m), 0, len(self.y) - 1))
        return row, col


def attraction_map(grid: PlacementGrid, position: FloatArray, k_at: float = PAPER_PARAMS.k_at) -> FloatArray:
    """Eq. 1: ``k_at * |p - position|`` at every cell (ny, nx), m (``position`` (2,), world, m)."""
    out: FloatArray = k_at * grid.distance_to(position)
    return out


def repulsion_map(grid: PlacementGrid, objects: Sequence[TableObject], params: ApfParams = PAPER_PARAMS) -> FloatArray:
    """Eq. 2 (the Gaussian of the module docstring), summed over ``objects``, at every cell (ny, nx), m.

    Each object repels by ``k_re * height * exp(-(d - u)^2 / (2 sigma^2))``, ``d`` the distance to
    its ``position``; its height is clipped at 0.
    """
    total = np.zeros(grid.shape)
    for obj in objects:
        d = grid.distance_to(obj.position)
        total += params.k_re * max(float(obj.height), 0.0) * np.exp(-((d - params.u_m) ** 2) / (2.0 * params.sigma_m**2))
    return total


@dataclass(frozen=True)
class PotentialField:
    """The field of one obstacle to move (Figs. 2-4).

    Attributes:
        grid: where it is evaluated.
        obstacle: the moving obstacle's ``TableObject.id``.
        origin: its position (2,), world, m (the attraction's centre).
        attraction: (ny, nx) Eq. 1, m.
        repulsion: (ny, nx) Eq. 2 summed over every other object, m.
        total: (ny, nx) Eq. 3, ``attraction + repulsion``, m.
        repellers: the ids of the objects that repel (every object but the obstacle).
    """

    grid: PlacementGrid
    obstacle: int
    origin: FloatArray
    attraction: FloatArray
    repulsion: FloatArray
    total: FloatArray
    repellers: tuple[int, ...]


def potential_field(grid: PlacementGrid, obstacle: TableObject, objects: Sequence[TableObject], params: ApfParams = PAPER_PARAMS) -> PotentialField:
    """The attraction, repulsion and total maps for moving ``obstacle`` (Eq. 1-3).

    Args:
        grid: the cells.
        obstacle: the object to move; it attracts (Eq. 1) and does not repel itself.
        objects: every object on the table (the target among them); ``obstacle`` itself, if there, is skipped by id.
        params: the field's parameters.
    """
    others = [o for o in objects if o.id != obstacle.id]
    attraction = attraction_map(grid, obstacle.position, params.k_at)
    repulsion = repulsion_map(grid, others, params)
    return PotentialField(
        grid=grid,
        obstacle=obstacle.id,
        origin=np.asarray(obstacle.position, dtype=np.float64),
        attraction=attraction,
        repulsion=repulsion,
        total=attraction + repulsion,
        repellers=tuple(o.id for o in others),
    )
