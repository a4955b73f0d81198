"""The analysis frame: its sample of every third pixel."""

from __future__ import annotations

import numpy as np

from vsl_sp.perception.frame import every_third_pixel


def test_every_third_pixel_is_the_strided_sample_for_every_size() -> None:
    rng = np.random.default_rng(0)
    for h in range(30, 40):
        for w in range(30, 40):  # every width and height modulo 3
            image = rng.integers(0, 256, (h, w, 3)).astype(np.uint8)
            got = every_third_pixel(image)
            assert got.flags.c_contiguous
            assert np.array_equal(got, image[::3, ::3])
