"""The executor's pure bookkeeping: expected effects, identity tracking, plan monitoring."""

from __future__ import annotations

from vsl_sp.execution.executor import (
    PerceivedObject,
    PerceivedScene,
    changes,
    expected_zones,
    first_view,
    match_view,
    remaining_plan_ok,
)
from vsl_sp.symbols import FAR, VARIABLE, ActionModel, Atom, PlanStep, TaskGoal, Zone
from vsl_sp.table_line import TableLine

LINE = TableLine((0.15, -0.14), (1.0, 0.0))
FAR_B = Atom(FAR, (VARIABLE,))
PUSH = ActionModel(
    "push", (VARIABLE,), frozenset(), frozenset({FAR_B}), frozenset({FAR_B}), frozenset()
)
PULL = ActionModel(
    "pull", (VARIABLE,), frozenset({FAR_B}), frozenset(), frozenset(), frozenset({FAR_B})
)
MODELS = {"push": PUSH, "pull": PULL}


def scene(*objs: tuple[str, float, float, Zone | None]) -> PerceivedScene:
    return PerceivedScene(tuple(PerceivedObject(c, (x, y), z) for c, x, y, z in objs), LINE)


def test_expected_zones_follow_the_action_model() -> None:
    assert expected_zones(PUSH.ground(("b_red",))) == {"b_red": Zone.FAR}
    assert expected_zones(PULL.ground(("b_red",))) == {"b_red": Zone.NEAR}


def test_first_view_numbers_repeated_colours_in_perception_order() -> None:
    view = first_view(
        scene(
            ("orange", 0.05, -0.1, Zone.NEAR),
            ("green", 0.25, 0.0, Zone.FAR),
            ("orange", 0.06, -0.25, Zone.NEAR),
        )
    )
    assert [o.symbol for o in view.objects] == ["b_orange", "b_green", "b_orange_2"]
    state = view.symbolic_state()
    assert state.zone("b_green") is Zone.FAR and state.zone("b_orange_2") is Zone.NEAR


def test_identity_survives_a_move_that_reorders_same_coloured_cubes() -> None:
    view = first_view(scene(("orange", 0.05, -0.10, Zone.NEAR), ("orange", 0.22, -0.12, Zone.FAR)))
    # b_orange is pushed to x = 0.215, right next to where b_orange_2 is.
    after = scene(("orange", 0.215, -0.10, Zone.FAR), ("orange", 0.22, -0.12, Zone.FAR))
    new = match_view(view, after, {"b_orange": (0.215, -0.10)})
    assert new.get("b_orange").xy == (0.215, -0.10)  # type: ignore[union-attr]
    assert new.get("b_orange_2").xy == (0.22, -0.12)  # type: ignore[union-attr]
    crossed, disturbed = changes(view, new, ("b_orange",), 0.015)
    assert crossed == ["b_orange"] and disturbed == []


def test_disturbed_and_lost_objects_are_reported() -> None:
    view = first_view(
        scene(
            ("red", 0.05, -0.1, Zone.NEAR),
            ("blue", 0.08, -0.2, Zone.NEAR),
            ("green", 0.25, 0.0, Zone.FAR),
        )
    )
    after = scene(("red", 0.22, -0.1, Zone.FAR), ("blue", 0.11, -0.2, Zone.NEAR))  # green gone
    new = match_view(view, after, {"b_red": (0.215, -0.1)})
    assert new.get("b_green").visible is False  # type: ignore[union-attr]
    crossed, disturbed = changes(view, new, ("b_red",), 0.015)
    assert crossed == ["b_red"]
    assert disturbed == ["b_blue", "b_green"]


def test_straddling_objects_are_planned_toward_their_goal() -> None:
    view = first_view(scene(("red", 0.15, -0.1, None), ("blue", 0.15, -0.2, None)))
    state = view.symbolic_state(TaskGoal(all_objects=Zone.NEAR))
    assert state.zone("b_red") is Zone.FAR  # must still be pulled
    state = view.symbolic_state(TaskGoal(by_color=(("blue", Zone.FAR),)))
    assert state.zone("b_blue") is Zone.NEAR and state.zone("b_red") is Zone.NEAR
    assert not view.goal_met(TaskGoal(all_objects=Zone.NEAR))


def test_remaining_plan_is_checked_against_state_and_goal() -> None:
    view = first_view(scene(("red", 0.25, -0.1, Zone.FAR), ("blue", 0.25, -0.2, Zone.FAR)))
    state = view.symbolic_state()
    goal = TaskGoal(all_objects=Zone.NEAR)
    full = [PlanStep("pull", ("b_red",)), PlanStep("pull", ("b_blue",))]
    assert remaining_plan_ok(full, state, MODELS, goal)
    assert not remaining_plan_ok(full[:1], state, MODELS, goal)  # blue would stay far
    assert not remaining_plan_ok([PlanStep("push", ("b_red",))], state, MODELS, None)
    assert not remaining_plan_ok([PlanStep("wave", ("b_red",))], state, MODELS, None)


def test_objects_close_to_the_line_do_not_count_as_in_a_zone() -> None:
    from vsl_sp.execution.executor import with_clear_margin

    seen = scene(
        ("red", 0.135, -0.1, Zone.NEAR),
        ("blue", 0.05, -0.2, Zone.NEAR),
        ("green", 0.18, 0.0, Zone.FAR),
    )
    out = with_clear_margin(seen, 0.025)
    assert [o.zone for o in out.objects] == [None, Zone.NEAR, Zone.FAR]
