"""The class-height check: the four table classes stand at heights a cluster's height tells apart."""

from __future__ import annotations

import itertools

import pytest
from clutterbt.skills.clear_then_grasp.obstacles.class_size import SizeCheck, fits_height, table_class_heights
from clutterbt.skills.clear_then_grasp.types import CLASSES


def test_every_detector_class_has_a_standing_height_from_the_object_table() -> None:
    heights = table_class_heights()
    assert set(heights) == set(CLASSES)
    assert heights["banana"] < heights["apple"] < heights["cup"] < heights["bottle"]
    assert heights["bottle"] == pytest.approx(0.21, abs=0.005)


def test_the_default_bands_of_the_four_classes_do_not_overlap() -> None:
    check = SizeCheck.for_table()
    bands = sorted(b for b in (check.band(c) for c in CLASSES) if b is not None)
    assert len(bands) == 4
    for (_, high), (low, _) in itertools.pairwise(bands):
        assert high < low


def test_the_tolerance_is_ten_percent_or_one_centimetre_whichever_is_larger() -> None:
    assert fits_height(0.219, 0.21, rel_tol=0.1, abs_tol_m=0.01)
    assert not fits_height(0.232, 0.21, rel_tol=0.1, abs_tol_m=0.01)
    assert fits_height(0.0395, 0.0305, rel_tol=0.1, abs_tol_m=0.01), "a banana gets the 1 cm floor"
    assert not fits_height(0.041, 0.0305, rel_tol=0.1, abs_tol_m=0.01)


def test_a_tall_box_is_no_class_and_a_class_without_a_height_is_not_checked() -> None:
    check = SizeCheck.for_table()
    assert not any(check.fits(c, 0.26) for c in CLASSES), "the table world's obstacle boxes stand 24 cm and more"
    assert check.fits("box", 0.26)
    assert check.band("box") is None


def test_negative_tolerances_are_refused() -> None:
    with pytest.raises(ValueError, match="tolerances must be >= 0"):
        SizeCheck({"apple": 0.06}, rel_tol=-0.1)
