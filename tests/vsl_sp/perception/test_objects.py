"""Hue classes of one region (``vsl_sp.perception.objects``), on hue histograms."""

from __future__ import annotations

import numpy as np
import pytest

from vsl_sp.perception.colors import DEFAULT_PALETTE
from vsl_sp.perception.objects import hue_class_groups

LUT = DEFAULT_PALETTE.hue_lut()


def _code(deg: float) -> int:
    return round(deg * 256.0 / 360.0) % 256


def _class(name: str) -> int:
    return DEFAULT_PALETTE.names.index(name) + 1


def _hist(counts: dict[float, int]) -> np.ndarray:
    h = np.zeros(256, np.int64)
    for deg, n in counts.items():
        h[_code(deg)] += n
    return h


def test_a_clipped_face_joins_the_cube_whose_side_it_tops() -> None:
    """A lit orange top face with its red channel clipped reads 49 degrees (yellow)
    above a 32-degree side face; none of its pixels is unclipped, so its hue is no
    evidence of a second cube: one group (appearance seed 558)."""
    hist = _hist({32.0: 412, 49.0: 276})
    reliable = _hist({32.0: 353})
    classes = [_class("orange"), _class("yellow")]
    assert hue_class_groups(hist, LUT, classes, reliable_hist=reliable) == [classes]
    # with unclipped yellow pixels it is a yellow cube touching the orange one
    reliable_both = _hist({32.0: 353, 49.0: 200})
    assert hue_class_groups(hist, LUT, classes, reliable_hist=reliable_both) == [
        [_class("orange")],
        [_class("yellow")],
    ]


@pytest.mark.parametrize("far", [30.0, 150.0])
def test_a_clipped_face_far_in_hue_from_every_placed_class_stays_apart(far: float) -> None:
    """Clipping shifts a hue by under :data:`CLIP_SHIFT_DEG`: a clipped region of a hue
    farther from every unclipped one is another cube."""
    hist = _hist({32.0: 400, 32.0 + far: 300})
    reliable = _hist({32.0: 350})
    a, b = _class("orange"), DEFAULT_PALETTE.class_of_hue(32.0 + far)
    groups = hue_class_groups(hist, LUT, sorted([a, b]), reliable_hist=reliable)
    assert sorted(groups) == sorted([[a], [b]])


def test_a_clipped_face_is_measured_against_the_other_cubes_unclipped_pixels() -> None:
    """Appearance seed 1338: an orange cube (its top clipped too, 139 of 1,102 pixels
    unclipped, at 32 degrees) ends in front of a yellow one, leaving the yellow's
    clipped top (57.7 degrees, 8 unclipped pixels). Measured from the orange cube's
    unclipped hue, 25 degrees off, that is no clipped orange face: two groups."""
    hist = _hist({32.3: 139, 39.0: 963, 57.7: 726, 53.4: 8})
    reliable = _hist({32.3: 139, 53.4: 8})
    classes = [_class("orange"), _class("yellow")]
    assert hue_class_groups(hist, LUT, classes, reliable_hist=reliable) == [
        [_class("orange")],
        [_class("yellow")],
    ]


def test_blob_features_are_bit_for_bit_the_numpy_definition() -> None:
    from vsl_sp.perception.frame import make_frame
    from vsl_sp.perception.objects import HUE_BINS, blob_features

    rng = np.random.default_rng(12)
    for _ in range(40):
        h, w = (int(c) for c in rng.integers(32, 700, size=2))
        frame = make_frame(rng.integers(0, 256, size=(h, w, 3), dtype=np.uint8))
        hist = rng.integers(0, 50, size=256) * (rng.random(256) < rng.random())
        sat, val = float(rng.uniform(0, 255)), float(rng.uniform(0, 255))
        area = float(rng.integers(1, 10**6))
        bins = np.asarray(hist, dtype=np.float64).reshape(HUE_BINS, -1).sum(axis=1)
        bins /= max(1.0, float(bins.sum()))
        want = (
            *(float(x) for x in bins),
            sat / 255.0,
            val / max(1.0, frame.background_value),
            float(np.sqrt(area) / np.hypot(w, h)),
        )
        assert blob_features(hist, sat, val, area, frame) == want
