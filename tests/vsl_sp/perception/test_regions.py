"""Region helpers: a cube's top face."""

from __future__ import annotations

import numpy as np
import pytest

from vsl_sp.perception.regions import TOP_FACE_FRACTION, top_face


def _top_face_by_definition(region: np.ndarray, value: np.ndarray) -> np.ndarray:
    """Pixels of the region at least TOP_FACE_FRACTION of its 90th-percentile value,
    the percentile being the first value whose cumulative count reaches 90 %."""
    hist = np.bincount(value[region], minlength=256)
    cum = np.cumsum(hist)
    p90 = int(np.searchsorted(cum, 0.9 * cum[-1]))
    return region & (value >= TOP_FACE_FRACTION * p90)


@pytest.mark.parametrize("seed", range(4))
def test_top_face_keeps_the_pixels_near_the_90th_percentile_value(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(300):
        shape = (int(rng.integers(1, 40)), int(rng.integers(1, 40)))
        region = rng.random(shape) < rng.random()
        # many ties (a flat top face) or spread values (a shaded side face beside it)
        if rng.random() < 0.5:
            value = rng.integers(0, 256, shape).astype(np.uint8)
        else:
            value = rng.choice(np.array([90, 150, 200, 201], np.uint8), shape)
        assert np.array_equal(top_face(region, value), _top_face_by_definition(region, value))


def test_top_face_of_a_lit_top_and_shaded_sides() -> None:
    value = np.full((10, 10), 100, np.uint8)
    value[2:8, 2:8] = 220  # the lit top face
    region = np.ones((10, 10), bool)
    top = top_face(region, value)
    assert top.sum() == 36 and top[2:8, 2:8].all()
