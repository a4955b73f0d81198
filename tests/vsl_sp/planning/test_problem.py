"""build_task: goal grounding and the order encoding (sometime-before + sometime-after)."""

from __future__ import annotations

import pytest

from vsl_sp.errors import InvalidInputError
from vsl_sp.planning import SometimeAfter, SometimeBefore, build_task
from vsl_sp.planning.problem import far_literal, pddl_name
from vsl_sp.symbols import (
    VARIABLE,
    OrderStep,
    SymbolicState,
    TaskGoal,
    TaskModel,
    Zone,
)

N, F = Zone.NEAR, Zone.FAR


def _order(*colors: str, zone: Zone = N) -> tuple[OrderStep, ...]:
    return tuple(OrderStep(c, zone) for c in colors)


def test_generalized_goal_applies_to_every_object_and_is_lifted(models, scene):
    s = scene({"orange": F, "green": N, "yellow": F})
    t = build_task(models, s, TaskModel("keep all near", TaskGoal(all_objects=N)))
    assert t.name == "keep-all-near"
    assert set(t.goal) == {far_literal(o, False) for o in ("b_orange", "b_green", "b_yellow")}
    assert t.goal_forall == far_literal(VARIABLE, False)
    assert t.constraints == ()


def test_goal_by_color_grounds_on_every_object_of_that_colour(models):
    s = SymbolicState.from_zones(
        {"b_orange": F, "b_orange_2": F, "b_green": F},
        {"b_orange": "orange", "b_orange_2": "orange", "b_green": "green"},
    )
    t = build_task(models, s, TaskModel("t", TaskGoal(by_color=(("orange", N), ("red", F)))))
    assert set(t.goal) == {far_literal("b_orange", False), far_literal("b_orange_2", False)}
    assert t.goal_forall is None
    assert any("red" in n for n in t.notes)


def test_order_gives_both_constraints_side_by_side(models, scene):
    s = scene({"orange": F, "green": F, "yellow": F})
    task = TaskModel("p", TaskGoal(all_objects=N), _order("orange", "green", "yellow"))
    t = build_task(models, s, task)
    o, g, y = (far_literal(x, False) for x in ("b_orange", "b_green", "b_yellow"))
    assert t.constraints == (
        SometimeBefore(g, o),
        SometimeAfter(o, g),
        SometimeBefore(y, g),
        SometimeAfter(g, y),
    )


def test_order_can_be_switched_off(models, scene):
    s = scene({"orange": F, "green": F})
    task = TaskModel("p", TaskGoal(all_objects=N), _order("orange", "green"))
    assert build_task(models, s, task, use_order=False).constraints == ()


def test_objects_already_in_place_are_left_out_and_the_chain_links_past_them(models, scene):
    # green is already near: a sometime-before on (not (far b_green)) would be
    # violated in s0, so the chain is orange -> yellow directly.
    s = scene({"orange": F, "green": N, "yellow": F})
    task = TaskModel("p", TaskGoal(all_objects=N), _order("orange", "green", "yellow"))
    t = build_task(models, s, task)
    o, y = far_literal("b_orange", False), far_literal("b_yellow", False)
    assert t.constraints == (SometimeBefore(y, o), SometimeAfter(o, y))
    assert any("b_green" in n and "already" in n for n in t.notes)


def test_absent_order_colours_are_skipped_with_a_note(models, scene):
    s = scene({"orange": F, "yellow": F})
    task = TaskModel("p", TaskGoal(all_objects=N), _order("orange", "green", "yellow"))
    t = build_task(models, s, task)
    o, y = far_literal("b_orange", False), far_literal("b_yellow", False)
    assert t.constraints == (SometimeBefore(y, o), SometimeAfter(o, y))
    assert any("green" in n and "skipped" in n for n in t.notes)


def test_repeated_colours_map_to_successive_objects(models):
    s = SymbolicState.from_zones(
        {"b_orange": F, "b_orange_2": F}, {"b_orange": "orange", "b_orange_2": "orange"}
    )
    t = build_task(models, s, TaskModel("p", TaskGoal(all_objects=N), _order("orange", "orange")))
    a, b = far_literal("b_orange", False), far_literal("b_orange_2", False)
    assert t.constraints == (SometimeBefore(b, a), SometimeAfter(a, b))


def test_unusable_inputs_raise(models, scene):
    with pytest.raises(InvalidInputError):
        build_task({}, scene({"orange": F}), TaskModel("t", TaskGoal(all_objects=N)))
    with pytest.raises(InvalidInputError):
        build_task(models, scene({}), TaskModel("t", TaskGoal(all_objects=N)))


def test_pddl_names():
    assert pddl_name("Pull in order!") == "pull-in-order"
    assert pddl_name("3 cubes") == "t-3-cubes"


# ------------------------------------------------- a cube moved more than once
def _move_twice_demo():
    from vsl_sp.planning.scenarios import (
        MOVE_TWICE_INITIAL,
        MOVE_TWICE_OPERATIONS,
        symbolic_demonstration,
    )

    return symbolic_demonstration(MOVE_TWICE_OPERATIONS, MOVE_TWICE_INITIAL)


def test_each_move_of_a_cube_moved_twice_is_its_own_step():
    from vsl_sp.planning.scenarios import build_scenario

    task = build_scenario("move-twice")
    assert not task.notes  # no step skipped: the second green move is step 3, not "only 1"
    text = " ".join(str(c) for c in task.constraints)
    assert "(sometime-before (far b_green) (not (far b_orange)))" in text  # 1 before 2
    assert "(sometime (far b_green))" in text  # the intermediate move happens
    # Nothing contradicts the goal: no (sometime-after (not (far b_orange)) (far b_green)).
    assert "(sometime-after (not (far b_orange)) (far b_green))" not in text


def test_the_tutors_own_actions_validate_and_the_task_plans_on_its_initial_scene():
    from vsl_sp.planning import plan, validate_plan
    from vsl_sp.planning.scenarios import build_scenario
    from vsl_sp.symbols import PlanStep

    task = build_scenario("move-twice")
    demo = _move_twice_demo()
    assert task.init == demo.initial_state
    tutor = tuple(PlanStep(op.action or "", (op.obj,)) for op in demo.operations)
    assert validate_plan(task, tutor).valid
    result = plan(task)
    assert result.valid and result.steps == tutor
    # Another order of the same moves, and skipping the intermediate move, are rejected.
    pushed_first = (tutor[1], tutor[2], tutor[0])
    assert not validate_plan(task, pushed_first).valid
    assert not validate_plan(task, (tutor[0],)).valid
