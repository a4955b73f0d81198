"""Hue naming: palette names under lighting changes, stable names for unknown hues."""

from __future__ import annotations

import numpy as np
import pytest

from vsl_sp.perception.colors import (
    DEFAULT_PALETTE,
    MAX_HALF_WINDOW_DEG,
    PALETTE_RGB,
    Palette,
    circular_median_hue,
    histogram_median_hue,
    rgb_hue_deg,
    unknown_color_name,
)


@pytest.mark.parametrize("name", list(PALETTE_RGB))
@pytest.mark.parametrize("light", [0.4, 0.7, 1.0])
def test_palette_colours_named_under_brightness_change(name: str, light: float) -> None:
    rgb = tuple(c * light for c in PALETTE_RGB[name])
    assert DEFAULT_PALETTE.name_for_hue(rgb_hue_deg(rgb)) == name


def test_windows_do_not_overlap() -> None:
    p = DEFAULT_PALETTE
    lut = p.hue_lut()
    # every class is reachable and each hue code maps to at most one class
    assert set(np.unique(lut)) == set(range(len(p.names) + 1))


def test_windows_meet_halfway_between_neighbours() -> None:
    p = DEFAULT_PALETTE
    order = sorted(range(len(p.names)), key=lambda i: p.hues_deg[i])
    for a, b in zip(order, order[1:] + order[:1], strict=True):
        gap = (p.hues_deg[b] - p.hues_deg[a]) % 360.0
        above, below = p.windows_deg[a][1], p.windows_deg[b][0]
        assert above == pytest.approx(below)
        assert above == pytest.approx(min(gap / 2.0, MAX_HALF_WINDOW_DEG))
        if gap <= 2.0 * MAX_HALF_WINDOW_DEG:  # no hole: the hue halfway between is named
            mid = p.hues_deg[a] + gap / 2.0
            assert p.name_for_hue(mid - 0.8) == p.names[a]
            assert p.name_for_hue(mid + 0.8) == p.names[b]
    # only the yellow-green gap (72 degrees) is wider than twice the cap
    unknown = [code * 360.0 / 256.0 for code in range(256) if p.hue_lut()[code] == 0]
    assert unknown and all(84.0 < h < 94.0 for h in unknown)


@pytest.mark.parametrize(
    ("rgb", "name"),
    [
        ((0, 80, 200), "blue"),  # hue 216: 16 degrees from the palette blue
        ((128, 0, 128), "purple"),  # CSS purple, hue 300
        ((0, 0, 255), "blue"),
        ((255, 0, 0), "red"),
        ((255, 165, 0), "orange"),  # CSS orange, hue 39
        ((0, 128, 0), "green"),  # CSS green, hue 120
        ((0, 255, 255), "cyan"),  # hue 180
        ((255, 20, 147), "magenta"),  # CSS deep pink, hue 328
    ],
)
def test_plain_rgb_colours_named_by_nearest_palette_hue(
    rgb: tuple[int, int, int], name: str
) -> None:
    assert DEFAULT_PALETTE.name_for_hue(rgb_hue_deg(rgb)) == name


def test_unknown_hue_gets_stable_non_palette_name() -> None:
    # 88 degrees (yellow-green) is more than the cap from yellow (53) and green (125)
    name = DEFAULT_PALETTE.name_for_hue(88.0)
    assert name == "hue_080"
    assert name not in PALETTE_RGB
    assert DEFAULT_PALETTE.name_for_hue(86.5) == name  # same bin
    assert DEFAULT_PALETTE.name_for_hue(91.0) == "hue_090"
    assert unknown_color_name(365.0) == "hue_000"


def test_palette_matches_the_simulated_world() -> None:
    palette = pytest.importorskip("sim.palette")
    for name in palette.color_names():
        assert name in PALETTE_RGB, name
        assert abs(rgb_hue_deg(PALETTE_RGB[name]) - palette.hue_deg(name)) < 1.5


def test_custom_palette() -> None:
    p = Palette.from_rgb({"red": (255, 0, 0), "blue": (0, 0, 255)})
    assert p.windows_deg == ((MAX_HALF_WINDOW_DEG,) * 2,) * 2  # gaps 120 and 240: capped
    assert p.name_for_hue(5.0) == "red"
    assert p.name_for_hue(360.0 - MAX_HALF_WINDOW_DEG + 1.0) == "red"
    assert p.name_for_hue(120.0) == "hue_120"
    close = Palette.from_rgb({"red": (255, 0, 0), "orange": (255, 128, 0)})  # 30 degrees apart
    assert close.windows_deg[0] == pytest.approx((MAX_HALF_WINDOW_DEG, 15.0), abs=0.2)
    assert close.name_for_hue(13.0) == "red"
    assert close.name_for_hue(17.0) == "orange"
    assert Palette.from_rgb({"red": (255, 0, 0)}).name_for_hue(180.0) == "hue_180"


def test_median_hue_does_not_wrap_at_red() -> None:
    codes = np.array([250, 252, 254, 1, 3, 5, 6], dtype=np.uint8)
    med = circular_median_hue(codes)
    assert med < 10.0 or med > 350.0
    hist = np.bincount(codes, minlength=256)
    hmed = histogram_median_hue(hist)
    assert hmed < 10.0 or hmed > 350.0


def _median_hue_by_definition(hist: np.ndarray) -> float:
    """The histogram's median hue spelled out: smooth over 5 codes (circularly), cut the
    circle opposite the peak, roll the histogram to start there, take the first code
    whose running count reaches half."""
    h = hist.astype(np.float64)
    smooth = [sum(h[(k + d) % 256] for d in range(-2, 3)) for k in range(256)]
    start = (int(np.argmax(smooth)) + 128) % 256
    running = 0.0
    for i in range(256):
        running += h[(start + i) % 256]
        if running >= h.sum() / 2.0:
            return float(((start + i) * 360.0 / 256.0) % 360.0)
    raise AssertionError("unreachable")


@pytest.mark.parametrize("seed", range(6))
def test_histogram_median_hue_is_the_median_of_the_circle_cut_opposite_the_peak(
    seed: int,
) -> None:
    # peaks anywhere, wide or narrow, some straddling code 0 (the cut then lies inside
    # the histogram and the median wraps round), with stray counts elsewhere
    rng = np.random.default_rng(seed)
    for _ in range(200):
        centre, width = int(rng.integers(256)), int(rng.integers(1, 100))
        codes = (centre + rng.integers(-width, width + 1, size=int(rng.integers(1, 400)))) % 256
        hist = np.bincount(codes, minlength=256)
        hist[rng.integers(256, size=3)] += rng.integers(0, 40, size=3)
        assert histogram_median_hue(hist) == _median_hue_by_definition(hist)
    assert histogram_median_hue(np.zeros(256, dtype=np.int64)) == 0.0
