"""The one world borderline type: validation, orientation, distances, zones."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsl_sp.errors import InvalidInputError
from vsl_sp.symbols import Zone
from vsl_sp.table_line import TableLine, signed_distance


def test_the_normal_is_made_unit_and_the_fields_plain_floats() -> None:
    line = TableLine(np.array([0.15, -0.18]), (3.0, 4.0))  # type: ignore[arg-type]
    assert line.point == (0.15, -0.18) and type(line.point[0]) is float
    assert line.normal == pytest.approx((0.6, 0.8))
    assert math.hypot(*line.normal) == pytest.approx(1.0)
    assert hash(line) == hash(TableLine((0.15, -0.18), (0.6, 0.8)))


@pytest.mark.parametrize(
    ("point", "normal"),
    [
        ((0.0, 0.0), (0.0, 0.0)),
        ((math.nan, 0.0), (1.0, 0.0)),
        ((0.0, 0.0), (math.inf, 0.0)),
        ((0.0,), (1.0, 0.0)),
        ((0.0, 0.0), (1.0, 0.0, 0.0)),
    ],
)
def test_bad_lines_are_refused(point: tuple[float, ...], normal: tuple[float, ...]) -> None:
    with pytest.raises(InvalidInputError):
        TableLine(point, normal)  # type: ignore[arg-type]


def test_through_tilts_about_z_and_keeps_the_far_side_away_from_the_robot() -> None:
    line = TableLine.through((0.15, -0.18), 10.0)
    assert line.yaw == pytest.approx(math.radians(10.0))
    assert line.normal[0] > 0.98
    assert np.dot(line.normal, line.direction) == pytest.approx(0.0)
    assert TableLine.through((0.0, 0.0)).direction == pytest.approx((0.0, 1.0))  # robot's left


def test_signed_distance_and_zones() -> None:
    line = TableLine((0.15, 0.0), (1.0, 0.0))
    d = line.signed_distance(np.array([[0.25, 1.0, 0.5], [0.05, -1.0, 0.5]]))  # z ignored
    np.testing.assert_allclose(d, [0.10, -0.10])
    assert float(signed_distance((0.25, 0.0), line.point, line.normal)) == pytest.approx(0.10)
    assert line.zone_of((0.25, 0.0)) is Zone.FAR
    assert line.zone_of((0.05, 0.0, 0.02)) is Zone.NEAR
    assert line.zone_of((0.16, 0.0), margin=0.02) is None
    assert line.zone_of((0.16, 0.0)) is Zone.FAR
