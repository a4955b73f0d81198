"""Cases of the seeded appearance-randomized test set (``appearance.py``) that once
went wrong: each rendered from its seed and judged here."""

from __future__ import annotations

import pytest

from tests.vsl_sp.perception.appearance import make_case
from vsl_sp.perception import perceive_pair
from vsl_sp.perception.borderline import borderline_candidates, detect_borderline_frame
from vsl_sp.perception.frame import make_frame
from vsl_sp.perception.linecache import BorderlineCache
from vsl_sp.perception.linescore import CONFIDENCE_MIN

pytestmark = pytest.mark.sim


@pytest.mark.parametrize("seed", [470, 510])
def test_a_wide_line_in_perspective_is_one_candidate(seed: int) -> None:
    """A 2-3 cm stripe seen obliquely is a trapezoid; fits to its two halves lean
    apart by several degrees. They are one band, not an ambiguous borderline."""
    case = make_case(seed, camera="eye")
    assert case is not None and "wide_line" in case.conditions
    frame = make_frame(case.pre)
    strong = [
        line
        for line, _ in borderline_candidates(frame, camera=case.camera_model)
        if line.confidence >= CONFIDENCE_MIN
    ]
    assert len(strong) == 1
    assert detect_borderline_frame(frame, camera=case.camera_model) == strong[0]
    obs = perceive_pair(case.pre, case.post, case.camera_model, cache=BorderlineCache())
    assert (obs.moved.color, obs.moved.pre.zone, obs.moved.post.zone) == (
        case.color,
        case.before,
        case.after,
    )


@pytest.mark.parametrize(("seed", "camera"), [(12, "overhead"), (593, "overhead"), (228, "eye")])
def test_a_clipped_bright_face_does_not_rename_the_cube(seed: int, camera: str) -> None:
    """A lit orange face brighter than the sensor's range has its red channel
    clipped and reads yellow-orange (38-41 degrees, on the orange/yellow boundary):
    the cube is named by its unclipped pixels."""
    case = make_case(seed, camera=camera)
    assert case is not None and case.color == "orange"
    obs = perceive_pair(case.pre, case.post, case.camera_model, cache=BorderlineCache())
    assert obs.moved.color == "orange"
    assert (obs.moved.pre.zone, obs.moved.post.zone) == (case.before, case.after)


def _right(seed: int, camera: str) -> tuple[object, ...]:
    case = make_case(seed, camera=camera)
    assert case is not None
    obs = perceive_pair(case.pre, case.post, case.camera_model, cache=BorderlineCache())
    return (
        (obs.moved.color, obs.moved.pre.zone, obs.moved.post.zone),
        (case.color, case.before, case.after),
        tuple(v.color for v in obs.occluded),
    )


@pytest.mark.parametrize("seed", [107, 158, 197])
def test_a_cube_partly_hidden_by_the_moved_one_is_still_seen(seed: int) -> None:
    """The moved cube ends in front of another, hiding 50-70 % of it: what is left of
    the other is split from the moved cube's region by hue and found where it was;
    it stayed, and is not reported ``occluded``."""
    seen, truth, occluded = _right(seed, "eye")
    assert seen == truth
    assert occluded == ()


@pytest.mark.parametrize(("seed", "camera"), [(414, "overhead"), (414, "eye"), (106, "eye")])
def test_touching_cubes_of_neighbouring_hues_are_two_cubes(seed: int, camera: str) -> None:
    """Orange and yellow cubes, each up to 8 degrees off its palette hue towards the
    other (11 degrees apart), or a small cube touching three others: split by hue,
    so one cube moved."""
    seen, truth, _ = _right(seed, camera)
    assert seen == truth
