"""Does a cluster stand as tall as its detected class does? The known heights of the table classes as a check on the detector.

The SSD's class scores are weak where the overhead camera sees little of an object's shape: an
upright bottle from straight above is a cap on a ring and scores 0.1-0.35 as a bottle, and as an
apple or a cup up to 0.8 (docs/detection.md, "Results"). The clusters' heights, though, are
measured to a few millimetres (the highest point above the fitted table plane), and the four
classes stand at clearly different heights: banana 3.05 cm, apple 6.15 cm, cup 9.5 cm, bottle
21 cm (``backends/objects/table.yaml``, each mesh in its resting pose, which is how the table
world stands its objects). So a detection is only taken as a cluster's label when the cluster's
height fits the class's standing height; a box the detector likes elsewhere is looked for on the
other clusters (:func:`~.association.associate`).

**The tolerance** (:class:`SizeCheck`): ``max(abs_tol_m, rel_tol * height)``, by default 1 cm or
10 %, whichever is larger: the measured heights of the 16 benchmark scenes' objects were within 3 mm
of the truth, and the bands do not overlap (banana 2.05-4.05 cm, apple 5.15-7.15, cup 8.5-10.5,
bottle 18.9-23.1). The table world's obstacle boxes (taller than a bottle, 24 cm and more) fit none.
**What it costs**: an object that does not stand as its class stands (a bottle knocked over, 6.5 cm
tall on its side) is not recognised; a real cell whose objects vary in size widens the bands
(``rel_tol``) or gives its own ``heights``. A class without a height is not checked.

Pure functions and a frozen dataclass; :func:`table_class_heights` reads the shipped object table.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from clutterbt.backends.table_objects import load_table_objects

__all__ = ["SizeCheck", "fits_height", "table_class_heights"]


def table_class_heights() -> dict[str, float]:
    """Each table class's standing height, m: the z extent of its mesh in its resting pose (``objects/table.yaml``)."""
    return {name: float(model.size_m[2]) for name, model in load_table_objects().items()}


def fits_height(measured_m: float, class_m: float, *, rel_tol: float, abs_tol_m: float) -> bool:
    """Whether a cluster ``measured_m`` tall (m) stands as tall as a class of height ``class_m`` (m), within ``max(abs_tol_m, rel_tol * class_m)``."""
    return abs(measured_m - class_m) <= max(abs_tol_m, rel_tol * class_m)


@dataclass(frozen=True)
class SizeCheck:
    """The check of a detection's class against its cluster's height (module docstring).

    Attributes:
        heights: standing height per class, m; a class not in it is not checked.
        rel_tol: tolerance as a fraction of the class's height: 0.1.
        abs_tol_m: least tolerance, m: 0.01.
    """

    heights: Mapping[str, float] = field(default_factory=dict)
    rel_tol: float = 0.1
    abs_tol_m: float = 0.01

    def __post_init__(self) -> None:
        if self.rel_tol < 0 or self.abs_tol_m < 0:
            raise ValueError(f"the size check's tolerances must be >= 0, got rel_tol={self.rel_tol}, abs_tol_m={self.abs_tol_m}")

    def fits(self, label: str, height_m: float) -> bool:
        """Whether an object ``height_m`` tall (m, above the table) may be a ``label``."""
        expected = self.heights.get(label)
        return expected is None or fits_height(height_m, expected, rel_tol=self.rel_tol, abs_tol_m=self.abs_tol_m)

    def band(self, label: str) -> tuple[float, float] | None:
        """The heights (m) a ``label`` may have, lowest and highest; None when it is not checked."""
        expected = self.heights.get(label)
        if expected is None:
            return None
        tol = max(self.abs_tol_m, self.rel_tol * expected)
        return expected - tol, expected + tol

    @classmethod
    def for_table(cls, rel_tol: float = 0.1, abs_tol_m: float = 0.01) -> SizeCheck:
        """The check with the shipped table classes' heights (:func:`table_class_heights`)."""
        return cls(table_class_heights(), rel_tol, abs_tol_m)
