"""Scene specs and cube placement: pure geometry, no MuJoCo."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from sim import palette
from sim.scene import (
    MIN_CLEARANCE_M,
    REACHABLE_AREA,
    ZONE_MARGIN_M,
    ObjectSpec,
    SceneSpec,
    footprint_gap,
    nominal_borderline,
    place_objects,
)
from vsl_sp.errors import OverlapError, SceneError, UnknownColorError, UnreachablePositionError
from vsl_sp.symbols import Zone

COLORS = palette.color_names()


def _five_per_side(seed: int, offset: float = 0.0, tilt: float = 0.0) -> SceneSpec:
    objs = [ObjectSpec(c, Zone.NEAR) for c in COLORS[:5]]
    objs += [ObjectSpec(c, Zone.FAR) for c in COLORS[3:8]]
    return SceneSpec(tuple(objs), seed=seed, borderline_offset=offset, borderline_tilt_deg=tilt)


def _assert_valid(spec: SceneSpec) -> None:
    cubes = place_objects(spec)
    line = spec.borderline
    assert len(cubes) == len(spec.objects)
    for c, o in zip(cubes, spec.objects, strict=True):
        assert REACHABLE_AREA.contains(c.x, c.y)
        d = float(line.signed_distance((c.x, c.y)))
        if o.zone is Zone.FAR:
            assert d >= ZONE_MARGIN_M
        elif o.zone is Zone.NEAR:
            assert d <= -ZONE_MARGIN_M
    for a, b in itertools.combinations(cubes, 2):
        assert footprint_gap((a.x, a.y), a.yaw, (b.x, b.y), b.yaw) >= MIN_CLEARANCE_M - 1e-9


@pytest.mark.parametrize("seed", range(25))
def test_five_cubes_fit_on_each_side(seed: int) -> None:
    _assert_valid(_five_per_side(seed))


@pytest.mark.parametrize(
    ("offset", "tilt"),
    [(-0.03, 0.0), (0.03, 0.0), (0.0, -10.0), (0.0, 10.0), (0.03, 10.0), (-0.03, -10.0)],
)
def test_five_cubes_fit_at_line_extremes(offset: float, tilt: float) -> None:
    for seed in range(8):
        _assert_valid(_five_per_side(seed, offset, tilt))


def test_placement_is_reproducible_from_the_seed() -> None:
    assert place_objects(_five_per_side(3)) == place_objects(_five_per_side(3))
    assert place_objects(_five_per_side(3)) != place_objects(_five_per_side(4))


def test_repeated_colours_are_numbered() -> None:
    spec = SceneSpec((ObjectSpec("red"), ObjectSpec("blue"), ObjectSpec("red")), seed=1)
    assert [c.name for c in place_objects(spec)] == ["cube_red", "cube_blue", "cube_red_2"]


def test_unknown_colour_is_refused_with_the_palette_listed() -> None:
    with pytest.raises(UnknownColorError, match="palette has red"):
        place_objects(SceneSpec((ObjectSpec("chartreuse", Zone.FAR),)))
    with pytest.raises(UnknownColorError):
        palette.rgb("teal")


@pytest.mark.parametrize(("x", "y"), [(-0.05, -0.1), (0.35, -0.1), (0.1, 0.05), (0.1, -0.4)])
def test_unreachable_position_is_refused_with_the_valid_area(x: float, y: float) -> None:
    with pytest.raises(UnreachablePositionError, match=r"x in \[-0\.02, 0\.32\] m, y in"):
        place_objects(SceneSpec((ObjectSpec("red", x=x, y=y),)))


def test_overlapping_explicit_cubes_are_refused() -> None:
    spec = SceneSpec((ObjectSpec("red", x=0.05, y=-0.1), ObjectSpec("blue", x=0.12, y=-0.1)))
    with pytest.raises(OverlapError, match=r"2\.0 cm from cube_red"):
        place_objects(spec)
    ok = SceneSpec((ObjectSpec("red", x=0.05, y=-0.1), ObjectSpec("blue", x=0.13, y=-0.1)))
    assert len(place_objects(ok)) == 2


def test_explicit_position_must_match_its_zone() -> None:
    with pytest.raises(SceneError, match="not in the far zone"):
        place_objects(SceneSpec((ObjectSpec("red", Zone.FAR, x=0.05, y=-0.1),)))
    cubes = place_objects(SceneSpec((ObjectSpec("red", Zone.NEAR, x=0.05, y=-0.1),)))
    assert (cubes[0].x, cubes[0].y) == (0.05, -0.1)


def test_explicit_position_may_straddle_without_a_zone() -> None:
    spec = SceneSpec((ObjectSpec("red", x=0.15, y=-0.1),))
    assert place_objects(spec)[0].x == 0.15


def test_half_given_position_and_bad_line_are_refused() -> None:
    with pytest.raises(SceneError, match="both x and y"):
        place_objects(SceneSpec((ObjectSpec("red", x=0.1),)))
    with pytest.raises(SceneError, match="borderline_offset"):
        place_objects(SceneSpec((), borderline_offset=0.1))
    with pytest.raises(SceneError, match="borderline_tilt_deg"):
        place_objects(SceneSpec((), borderline_tilt_deg=30.0))
    with pytest.raises(SceneError, match="light_scale"):
        place_objects(SceneSpec((), light_scale=0.0))


def test_too_many_cubes_for_a_zone_is_a_clear_error() -> None:
    spec = SceneSpec(tuple(ObjectSpec(COLORS[i % 8], Zone.FAR) for i in range(16)))
    with pytest.raises(SceneError, match="could not place"):
        place_objects(spec)


def test_unzoned_cubes_get_a_seeded_random_zone() -> None:
    spec = SceneSpec(tuple(ObjectSpec(c) for c in COLORS[:6]), seed=11)
    cubes = place_objects(spec)
    zones = {spec.borderline.zone_of((c.x, c.y)) for c in cubes}
    assert zones <= {Zone.NEAR, Zone.FAR}
    assert cubes == place_objects(spec)


def test_borderline_geometry() -> None:
    line = nominal_borderline(0.02, 0.0)
    assert line.point[0] == pytest.approx(0.17)
    assert float(line.signed_distance((0.27, 0.0))) == pytest.approx(0.10)
    assert line.zone_of((0.27, 0.0)) is Zone.FAR
    assert line.zone_of((0.07, 0.0)) is Zone.NEAR
    assert line.zone_of((0.18, 0.0), margin=0.02) is None
    tilted = nominal_borderline(0.0, 10.0)
    n = np.array(tilted.normal)
    assert np.dot(n, tilted.direction) == pytest.approx(0.0)
    assert n[0] > 0.98  # far side stays away from the robot
    assert tilted.yaw == pytest.approx(math.radians(10.0))
    d = tilted.signed_distance(np.array([[0.3, -0.18], [0.0, -0.18]]))
    assert d.shape == (2,) and d[0] > 0 > d[1]


def test_footprint_gap() -> None:
    assert footprint_gap((0, 0), 0.0, (0.08, 0), 0.0) == pytest.approx(0.03)
    assert footprint_gap((0, 0), 0.0, (0.08, 0.08), 0.0) == pytest.approx(0.03 * math.sqrt(2))
    assert footprint_gap((0, 0), 0.0, (0.04, 0), 0.0) == 0.0
    rotated = footprint_gap((0, 0), math.pi / 4, (0.08, 0), 0.0)
    assert rotated == pytest.approx(0.08 - 0.025 - 0.025 * math.sqrt(2))
    assert rotated == pytest.approx(footprint_gap((0.08, 0), 0.0, (0, 0), math.pi / 4))


def test_palette_hues_are_well_separated() -> None:
    assert {"red", "green", "blue", "orange", "yellow", "purple", "cyan"} <= set(COLORS)
    hues = [palette.hue_deg(c) for c in COLORS]
    for a, b in itertools.combinations(hues, 2):
        diff = abs(a - b) % 360.0
        assert min(diff, 360.0 - diff) >= 25.0


def test_yaw_jitter_is_opt_in_and_keeps_clearance() -> None:
    base = _five_per_side(5)
    jittered = SceneSpec(base.objects, seed=5, yaw_jitter_deg=30.0)
    assert all(c.yaw == 0.0 for c in place_objects(base))
    cubes = place_objects(jittered)
    assert any(abs(c.yaw) > 0.05 for c in cubes)
    assert all(abs(c.yaw) <= math.radians(30.0) for c in cubes)
    _assert_valid(jittered)
    with pytest.raises(SceneError, match="yaw_jitter_deg"):
        place_objects(SceneSpec((), yaw_jitter_deg=60.0))
