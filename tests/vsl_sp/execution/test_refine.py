"""The geometric refinement on given cube positions (pure: no simulator, no camera)."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import vsl_sp.execution.refine._geometry as geometry_module
import vsl_sp.execution.refine._refiner as refiner_module
import vsl_sp.execution.refine._types as types_module
from vsl_sp.errors import InvalidInputError
from vsl_sp.execution.geometry import PrimitiveGeometry
from vsl_sp.execution.refine import (
    CorridorGeometry,
    Landing,
    Refiner,
    RefinerSettings,
    StepKey,
    Workspace,
    eligible,
    motion_goals,
)
from vsl_sp.table_line import TableLine

# the simulated hand's footprint as sim.arm.corridor_geometry reads it from the MJCF
# (tests/sim/test_corridor_geometry.py checks these against the model)
HAND = CorridorGeometry(
    cube_half=0.025,
    hand_half_width=0.05,
    hand_ahead=0.0494,
    hand_behind=0.0,
    hand_axis=(1.0, 0.0),
    side_contact=0.013,
    margin=0.0035,
)
SPACE = Workspace((-0.02, -0.36), (0.32, 0.0), (-0.115, -0.425), (0.365, 0.065))
LINE = TableLine((0.15, -0.18), (1.0, 0.0))
REF = Refiner(PrimitiveGeometry(), HAND, SPACE)


def test_doctests() -> None:
    for mod in (geometry_module, refiner_module, types_module):
        assert doctest.testmod(mod).failed == 0


def test_a_cube_alone_is_pulled_straight_to_the_zone_depth() -> None:
    r = REF.refine("pull", "b_red", {"b_red": (0.25, -0.18)}, LINE)
    assert r is not None and r.clear and r.clearance_m == float("inf")
    assert r.angle_deg == 0.0
    assert r.destination == pytest.approx((0.15 - PrimitiveGeometry().zone_depth, -0.18))
    assert r.approach == pytest.approx((-1.0, 0.0))


def test_a_cube_in_the_straight_corridor_makes_the_move_diagonal_and_clear() -> None:
    pos = {"b_red": (0.25, -0.18), "b_green": (0.08, -0.15)}
    straight = REF.options("pull", "b_red", pos, LINE)
    assert not [o for o in straight if o.clear and o.angle_deg == 0.0]
    r = REF.refine("pull", "b_red", pos, LINE)
    assert r is not None and r.clear and abs(r.angle_deg) >= 5.0
    assert r.clearance_m >= HAND.margin and r.nearest == "b_green"
    # the destination is in the near zone, clear of the straddle band
    assert 0.15 - r.destination[0] >= PrimitiveGeometry().zone_depth - 1e-9


def test_a_cube_beside_one_diagonal_makes_the_other_one_chosen() -> None:
    pos = {"b_red": (0.25, -0.18), "b_green": (0.08, -0.15), "b_blue": (0.08, -0.07)}
    r = REF.refine("pull", "b_red", pos, LINE)
    assert r is not None and r.clear
    assert r.approach[1] < 0.0  # away from b_blue's side
    mirrored = {"b_red": (0.25, -0.18), "b_green": (0.08, -0.21), "b_blue": (0.08, -0.29)}
    m = REF.refine("pull", "b_red", mirrored, LINE)
    assert m is not None and m.clear and m.approach[1] > 0.0


def test_oblique_contact_keeps_the_standoff_along_the_hands_face() -> None:
    g = motion_goals("push", (0.05, -0.18), (0.22, -0.14), PrimitiveGeometry(), HAND)
    face = g.reach_goal[0] + PrimitiveGeometry().push_face_offset  # back of the hand (x)
    assert 0.05 - 0.025 - face == pytest.approx(PrimitiveGeometry().standoff)
    with pytest.raises(InvalidInputError):
        motion_goals("wave", (0.05, -0.18), (0.2, -0.18), PrimitiveGeometry(), HAND)


def test_a_cube_right_behind_the_pushed_one_is_slid_out_of_the_way_first() -> None:
    pos = {"b_red": (0.06, -0.18), "b_green": (-0.02, -0.18)}
    assert not any(o.clear for o in REF.options("push", "b_red", pos, LINE))
    way = REF.clear_way("push", "b_red", pos, LINE)
    assert way is not None
    slides, push = way
    assert 1 <= len(slides) <= 2 and push.clear
    for s in slides:  # along the line: the zone is unchanged
        assert s.action == "slide"
        assert s.destination[0] == pytest.approx(pos[s.symbol][0], abs=1e-9)


def test_the_schedule_takes_the_clear_step_first_when_the_order_allows_it() -> None:
    # green (far) sits in red's push corridor; pulling green first clears it
    pos = {"b_red": (0.05, -0.14), "b_green": (0.23, -0.11)}
    free = REF.schedule([StepKey("push", "b_red"), StepKey("pull", "b_green")], pos, LINE)
    assert free.blocked is None
    assert [m.motion.symbol for m in free.moves] == ["b_green", "b_red"]
    ordered = [StepKey("push", "b_red", 0), StepKey("pull", "b_green", 1)]
    kept = REF.schedule(ordered, pos, LINE)
    assert kept.moves and kept.moves[0].motion.symbol == "b_red"  # demonstrated order kept


def test_eligible_never_overtakes_a_lower_rank_or_the_same_cube() -> None:
    keys = [StepKey("pull", "a", 1), StepKey("push", "b", 0), StepKey("pull", "c")]
    assert eligible(keys) == [0, 1, 2]
    assert eligible([StepKey("pull", "a", 0), StepKey("push", "b", 1)]) == [0]
    assert eligible([StepKey("pull", "a"), StepKey("push", "a")]) == [0]


def _wall(near: bool) -> dict[str, tuple[float, float]]:
    x = 0.07 if near else 0.23
    pos = {f"b_w{i}": (x, -0.34 + 0.08 * i) for i in range(5)}
    pos["b_red"] = (0.25, -0.18) if near else (0.05, -0.18)
    return pos


@pytest.mark.parametrize(("near", "action"), [(True, "pull"), (False, "push")])
def test_a_wall_across_the_reach_is_refused_naming_the_cubes(near: bool, action: str) -> None:
    sched = REF.schedule([StepKey(action, "b_red")], _wall(near), LINE)
    assert sched.blocked is not None and not sched.moves
    assert sched.blocked.cubes[0] == "b_red"
    assert set(sched.blocked.cubes[1:]) <= {f"b_w{i}" for i in range(5)}
    assert len(sched.blocked.cubes) >= 2 and "b_red" in sched.blocked.reason


def test_destinations_and_palms_stay_in_the_workspace() -> None:
    pos = {"b_red": (0.30, -0.34)}
    for r in REF.options("pull", "b_red", pos, LINE):
        assert SPACE.cubes_inside(np.asarray(r.destination))
        assert SPACE.palms_inside(r.goals.reach_goal[:2]) and SPACE.palms_inside(
            r.goals.move_goal[:2]
        )
    with pytest.raises(InvalidInputError):
        REF.options("pull", "b_missing", pos, LINE)


def test_a_landing_map_commands_the_move_that_lands_the_cube_where_chosen() -> None:
    """A pull that carries the cube 60 % of the sideways travel and drifts it 12 mm to -y:
    the straight pull is commanded toward +y so the cube still lands straight across."""
    drift = Landing("pull", ((1.0, 0.0), (0.0, 0.6)), (0.0, -0.012))
    ref = Refiner(PrimitiveGeometry(), HAND, SPACE, RefinerSettings(landing=(drift,)))
    r = ref.refine("pull", "b_red", {"b_red": (0.25, -0.18)}, LINE)
    assert r is not None and r.angle_deg == 0.0
    assert r.destination == pytest.approx((0.15 - PrimitiveGeometry().zone_depth, -0.18))
    assert r.approach[1] > 0.05  # commanded obliquely against the drift
    commanded = r.goals.move_goal[:2] - r.goals.reach_goal[:2]
    sideways = 0.012 / 0.6  # lands at 0.6 * 20 mm - 12 mm = 0 sideways
    travel = 0.25 - r.destination[0]
    assert commanded[1] / abs(commanded[0]) == pytest.approx(sideways / travel, rel=1e-6)
    with pytest.raises(InvalidInputError):
        Landing("pull", ((1.0, 0.0), (0.0, 0.0)), (0.0, 0.0))


def test_a_blocker_is_slid_out_of_a_diagonal_corridor_chosen_with_the_slide() -> None:
    """Pull a, push b, pull c (demonstrated order): b sits in every corridor of a's pull; a
    slide of b along the line out of one diagonal corridor (searched with that corridor,
    not slide by slide) opens it, and b's push and c's pull stay clear afterwards."""
    pos = {"b_a": (0.242, -0.25), "b_b": (0.076, -0.227), "b_c": (0.246, -0.105)}
    keys = [StepKey("pull", "b_a", 0), StepKey("push", "b_b", 1), StepKey("pull", "b_c", 2)]
    assert not any(o.clear for o in REF.options("pull", "b_a", pos, LINE))
    sched = REF.schedule(keys, pos, LINE)
    assert sched.blocked is None
    assert [m.motion.symbol for m in sched.moves] == ["b_a", "b_b", "b_c"]
    first = sched.moves[0]
    assert [s.symbol for s in first.clearing] == ["b_b"]
    slide = first.clearing[0]
    assert slide.clear and slide.destination[0] == pytest.approx(pos["b_b"][0], abs=1e-9)
    assert first.motion.angle_deg != 0.0
    assert all(m.motion.clear for m in sched.moves)


def test_a_shallower_destination_is_taken_only_when_no_full_depth_one_is_clear() -> None:
    """Near cubes 8 cm apart just short of the line's zone depth leave no full-depth
    destination for a pull between them; a shallower one, still clear of the straddle band,
    is clear."""
    zone_depth = PrimitiveGeometry().zone_depth
    pos = {"b_red": (0.25, -0.18), **{f"b_n{i}": (0.04, -0.26 + 0.08 * i) for i in range(3)}}
    r = REF.refine("pull", "b_red", pos, LINE)
    assert r is not None and r.clear
    depth = 0.15 - r.destination[0]
    shallowest = zone_depth + min(RefinerSettings().extra_depths)
    assert shallowest - 1e-9 <= depth < zone_depth
    assert shallowest > 0.025 + 0.02  # centre a cube's half edge beyond the 2 cm band
    alone = REF.refine("pull", "b_red", {"b_red": (0.25, -0.18)}, LINE)
    assert alone is not None and 0.15 - alone.destination[0] == pytest.approx(zone_depth)
