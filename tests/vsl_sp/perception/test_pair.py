"""perceive_pair on synthetic images: the one moved cube, and every failure mode."""

from __future__ import annotations

import pytest

from tests.vsl_sp.perception.synthetic import Square, draw_scene
from vsl_sp.errors import (
    NothingMovedError,
    PerceptionError,
    SeveralMovedError,
    StraddlingObjectError,
)
from vsl_sp.perception import perceive_pair
from vsl_sp.symbols import Zone

STILL = [Square("red", 100, 100), Square("blue", 520, 380), Square("yellow", 560, 110)]


@pytest.mark.parametrize(
    ("light", "noise"), [(1.0, 0.0), (0.6, 0.0), (1.0, 8.0), (0.55, 8.0), (1.25, 5.0)]
)
def test_push_is_seen_under_lighting_change_and_noise(light: float, noise: float) -> None:
    pre = draw_scene([*STILL, Square("green", 300, 380)])
    post = draw_scene(
        [*STILL, Square("green", 330, 120, angle_deg=12)], light=light, noise=noise, seed=3
    )
    obs = perceive_pair(pre, post)
    m = obs.moved
    assert m.color == "green"
    assert m.pre.zone is Zone.NEAR and m.post.zone is Zone.FAR
    assert abs(m.pre.pixel[0] - 300) < 2 and abs(m.pre.pixel[1] - 380) < 2
    assert abs(m.post.pixel[0] - 330) < 2 and abs(m.post.pixel[1] - 120) < 2
    assert len(obs.objects_pre) == len(obs.objects_post) == 4
    assert len(m.features) == 19


def test_pull_with_small_overlap_displacement() -> None:
    # moved 45 px down across the line: the regions before and after do not overlap much
    pre = draw_scene([*STILL, Square("purple", 300, 205)])
    post = draw_scene([*STILL, Square("purple", 300, 275)])
    m = perceive_pair(pre, post).moved
    assert (m.color, m.pre.zone, m.post.zone) == ("purple", Zone.FAR, Zone.NEAR)


def test_nudged_neighbour_does_not_count_as_moved() -> None:
    pre = draw_scene([*STILL, Square("green", 300, 380)])
    post = draw_scene([Square("red", 104, 101, angle_deg=4), *STILL[1:], Square("green", 300, 120)])
    assert perceive_pair(pre, post).moved.color == "green"


def test_nothing_moved() -> None:
    img = draw_scene(STILL)
    with pytest.raises(NothingMovedError):
        perceive_pair(img, img)
    with pytest.raises(NothingMovedError):  # a lighting change alone is not motion
        perceive_pair(img, draw_scene(STILL, light=0.6, noise=6.0))


def test_two_moved_names_both_colours() -> None:
    pre = draw_scene([*STILL, Square("green", 300, 380), Square("cyan", 200, 380)])
    post = draw_scene([*STILL, Square("green", 300, 120), Square("cyan", 200, 150)])
    with pytest.raises(SeveralMovedError) as info:
        perceive_pair(pre, post)
    assert sorted(info.value.details["moved"]) == ["cyan", "green"]
    assert "cyan" in str(info.value) and "green" in str(info.value)


def test_several_moved_is_distinct_from_nothing_moved() -> None:
    assert not issubclass(SeveralMovedError, NothingMovedError)
    assert SeveralMovedError.code != NothingMovedError.code


def test_straddling_moved_object_is_refused() -> None:
    pre = draw_scene([*STILL, Square("green", 300, 380)])
    post = draw_scene([*STILL, Square("green", 300, 242)])
    with pytest.raises(StraddlingObjectError, match="straddles"):
        perceive_pair(pre, post)
    obs = perceive_pair(pre, post, allow_straddling=True)
    assert obs.moved.post.straddling and obs.moved.post.zone is None


def test_vanished_object_is_a_perception_error() -> None:
    pre = draw_scene([*STILL, Square("green", 300, 380)])
    post = draw_scene(STILL)
    with pytest.raises(PerceptionError, match="left the view"):
        perceive_pair(pre, post)


def test_json_shape() -> None:
    pre = draw_scene([*STILL, Square("green", 300, 380)])
    post = draw_scene([*STILL, Square("green", 300, 120)])
    data = perceive_pair(pre, post).to_json()
    assert set(data) == {"moved", "objects_pre", "objects_post", "borderline", "occluded"}
    assert data["occluded"] == []
    assert data["moved"]["color"] == "green"
    assert data["moved"]["pre"]["zone"] == "near"
    assert data["moved"]["post"]["zone"] == "far"
    assert data["moved"]["post"]["table"] is None
    assert all(set(o) >= {"color", "zone", "pixel"} for o in data["objects_pre"])


def test_unchanged_objects_are_taken_over_from_the_pre_image() -> None:
    pre = draw_scene([*STILL, Square("green", 300, 380)])
    post = draw_scene([*STILL, Square("green", 300, 120)], light=0.7, noise=5.0, seed=2)
    obs = perceive_pair(pre, post)
    still_pre = {o.color: o for o in obs.objects_pre if o.color != "green"}
    still_post = {o.color: o for o in obs.objects_post if o.color != "green"}
    assert still_pre == still_post  # same objects, same places, same zones
    # a cube placed right next to a still one is still found, and the still one kept
    post2 = draw_scene([*STILL, Square("green", 100, 141)])
    obs2 = perceive_pair(pre, post2, allow_straddling=True)
    assert obs2.moved.color == "green"
    assert sorted(o.color for o in obs2.objects_post) == ["blue", "green", "red", "yellow"]


def test_new_shaded_fragment_joins_its_unchanged_cube() -> None:
    import cv2

    pre = draw_scene([*STILL, Square("green", 300, 380)])
    post = draw_scene([*STILL, Square("green", 300, 120)])
    # the still red cube (100, 100) shows a darker front face in the post image only
    cv2.rectangle(post, (80, 125), (120, 134), (130, 12, 12), -1)
    obs = perceive_pair(pre, post)
    assert obs.moved.color == "green"
    assert [o.color for o in obs.objects_post].count("red") == 1


def test_cube_put_right_next_to_a_still_cube_of_its_colour_is_seen_moving() -> None:
    pre = draw_scene([*STILL, Square("green", 150, 150), Square("green", 400, 380)])
    post = draw_scene([*STILL, Square("green", 150, 150), Square("green", 194, 150)])
    obs = perceive_pair(pre, post)
    assert obs.moved.color == "green"
    assert abs(obs.moved.post.pixel[0] - 194) < 2 and obs.moved.post.zone is Zone.FAR
    assert [o.color for o in obs.objects_post].count("green") == 2


@pytest.mark.parametrize(("du", "dv"), [(9, 0), (0, -10), (7, 7)])
def test_cube_slid_a_little_is_seen_moving(du: int, dv: int) -> None:
    """A cube slid by a quarter of its side still overlaps itself (IoU above
    :data:`~vsl_sp.perception.subtraction.STAYED_IOU`), but motion uncovered table
    where it was and covered table where it is: it moved (appearance seed 440)."""
    pre = draw_scene([*STILL, Square("green", 300, 380)])
    post = draw_scene([*STILL, Square("green", 300 + du, 380 + dv)], noise=4.0, seed=du)
    for recompute in (False, True):
        obs = perceive_pair(pre, post, cache=None, recompute=recompute)
        m = obs.moved
        assert (m.color, m.pre.zone, m.post.zone) == ("green", Zone.NEAR, Zone.NEAR)
        assert abs(m.post.pixel[0] - 300 - du) < 2 and abs(m.post.pixel[1] - 380 - dv) < 2
        assert [o.color for o in obs.objects_post].count("green") == 1
