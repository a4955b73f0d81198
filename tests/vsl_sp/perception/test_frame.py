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


def test_value_plane_and_dark_mask_are_kept_per_frame_and_equal_their_definition() -> None:
    import cv2
    import pytest

    from vsl_sp.perception.borderline import DARK_FRACTION, dark_mask
    from vsl_sp.perception.frame import make_frame

    rng = np.random.default_rng(7)
    for _ in range(5):
        h, w = (int(c) for c in rng.integers(32, 90, size=2))
        frame = make_frame(rng.integers(0, 256, size=(h, w, 3), dtype=np.uint8))
        value = frame.value
        assert value.flags.c_contiguous and not value.flags.writeable
        assert np.array_equal(value, frame.hsv[:, :, 2])
        assert frame.value is value  # copied once
        for frac in (DARK_FRACTION, 0.3):
            thr = max(8.0, frac * frame.background_value)
            want = (frame.hsv[:, :, 2] <= thr).astype(np.uint8)
            got = dark_mask(frame, dark_fraction=frac)
            assert got.dtype == np.uint8 and np.array_equal(got, want)
            assert dark_mask(frame, dark_fraction=frac) is got
        with pytest.raises(ValueError):
            got[0, 0] = 1  # shared between callers: read-only
        assert cv2.countNonZero(dark_mask(frame, dark_fraction=0.3)) >= cv2.countNonZero(
            dark_mask(frame, dark_fraction=0.1)
        )
