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


@pytest.mark.parametrize(
    ("seed", "camera"),
    [(476, "overhead"), (546, "eye"), (596, "overhead"), (596, "eye"), (498, "eye")],
)
def test_a_clipped_face_does_not_split_its_cube_in_two(seed: int, camera: str) -> None:
    """A lit face past the sensor's range has no unclipped pixel and a false hue (an
    orange top reads yellow, a magenta one purple): it is not a second cube touching
    the first, so one cube moved (once answered ``several_moved``), on the fast path
    and on the one that recomputes everything."""
    case = make_case(seed, camera=camera)
    assert case is not None
    for recompute in (False, True):
        obs = perceive_pair(
            case.pre, case.post, case.camera_model, cache=BorderlineCache(), recompute=recompute
        )
        assert (obs.moved.color, obs.moved.pre.zone, obs.moved.post.zone) == (
            case.color,
            case.before,
            case.after,
        )


def test_a_partly_hidden_cube_with_a_clipped_top_is_not_occluded() -> None:
    """Seed 558: the moved cube ends in front of an orange cube whose top face is
    clipped (reads yellow); 46 % of it stays in view. Its top and sides are one cube
    before, so what is left of it is found where it was: not ``occluded``."""
    case = make_case(558, camera="eye")
    assert (
        case is not None
        and case.visible_post["cube_orange"] > 0.4 * case.visible_pre["cube_orange"]
    )
    seen, truth, occluded = _right(558, "eye")
    assert seen == truth
    assert occluded == ()


@pytest.mark.parametrize("camera", ["overhead", "eye"])
def test_a_cube_slid_a_centimetre_is_seen_moving(camera: str) -> None:
    """Seed 440: the cyan cube moves about a centimetre and still overlaps itself
    (IoU about 0.6); it is moved, not ``nothing_moved``."""
    seen, truth, _ = _right(440, camera)
    assert seen == truth


def test_a_partly_hidden_cube_with_a_clipped_top_is_not_joined_to_the_one_in_front() -> None:
    """Seed 1338: the moved orange cube ends in front of a yellow one; what is left of
    the yellow is its clipped top. It is not taken for a clipped face of the orange
    cube: the yellow stayed (79 % in view), not ``occluded``."""
    seen, truth, occluded = _right(1338, "eye")
    assert seen == truth
    assert occluded == ()
