"""The demonstrated order as action preconditions (paper, Fig. 24).

The rule learner (:mod:`vsl_sp.learning.rules`) keeps, for a colour, the
conditions that held every time the tutor brought that colour to its zone:
``<B_green -> near> IF <B_orange is near>`` ("pull green IF orange is
near"). :func:`precondition_task` writes each such rule into the domain
instead of into trajectory constraints:

* every object of a colour named by a rule gets a static colour atom,
  ``(color-green b_green)``;
* an action that brings its object to the rule's zone (``pull`` for near)
  gets a variant per conditioned colour, ``pull-green``, with one extra
  parameter per condition::

      (:action pull-green
       :parameters (?b - cube ?c1 - cube)
       :precondition (and (far ?b) (color-green ?b) (color-orange ?c1) (not (far ?c1)))
       :effect (and (not (far ?b))))

* the plain action is barred from those colours: ``(not (color-green ?b))``.

A condition is satisfied by *some* object of its colour (one per colour in
the paper's experiments). A condition on a colour absent from the scene is
dropped, with a note, exactly as order steps on absent colours are. The goal
is the task's goal; no trajectory constraints are written. Plan steps of a
variant are executed as their plain action on the first argument
(:func:`primitive_steps`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace

from vsl_sp.errors import InvalidInputError
from vsl_sp.planning.problem import PlanningTask, Provenance, build_task
from vsl_sp.symbols import (
    FAR,
    VARIABLE,
    ActionModel,
    Atom,
    PlanStep,
    Rule,
    SymbolicState,
    TaskModel,
    Zone,
    object_symbol,
)

__all__ = ["COLOR_PREDICATE_PREFIX", "precondition_task", "primitive_steps", "pulls_problem"]

COLOR_PREDICATE_PREFIX = "color-"
"""Static colour predicates are ``color-<colour>``: ``(color-green b_green)``."""


def _stem(color: str) -> str:
    return object_symbol(color)[2:]


def _color_atom(color: str, term: str) -> Atom:
    return Atom(COLOR_PREDICATE_PREFIX + _stem(color), (term,))


def _reaches(model: ActionModel, zone: Zone) -> bool:
    """Whether ``model`` brings its (single) object to ``zone``."""
    far_b = Atom(FAR, (VARIABLE,))
    if model.parameters != (VARIABLE,):
        return False
    return far_b in model.add if zone is Zone.FAR else far_b in model.delete


def precondition_task(
    models: Mapping[str, ActionModel] | Iterable[ActionModel],
    state: SymbolicState,
    task: TaskModel,
    *,
    name: str | None = None,
    provenance: Provenance | None = None,
) -> PlanningTask:
    """Ground ``task`` on ``state`` with its rules' conditions as preconditions.

    Parameters
    ----------
    models
        The learned action models (Table 3).
    state
        The new scene.
    task
        A task learned with ``goal_learning="rules"``; without conditioned rules
        the result is the task without order.
    name
        Problem name (default: the task's name).
    provenance
        Where the task came from (PDDL comments), as for ``build_task``.

    Raises
    ------
    InvalidInputError
        As :func:`~vsl_sp.planning.problem.build_task`.
    """
    base = build_task(models, state, task, use_order=False, name=name, provenance=provenance)
    notes = list(base.notes)
    stems_in_scene = {_stem(c) for c in state.colors.values()}
    conditioned: list[Rule] = []
    for rule in task.rules:
        if rule.color is None or not rule.conditions:
            continue
        if _stem(rule.color) not in stems_in_scene:
            continue
        kept = tuple(c for c in rule.conditions if _stem(c.color) in stems_in_scene)
        for c in rule.conditions:
            if c not in kept:
                notes.append(
                    f"rule {rule}: condition {c} dropped: no {c.color} object in the scene"
                )
        if kept:
            conditioned.append(replace(rule, conditions=kept))
    if not conditioned:
        return replace(base, notes=tuple(notes))
    used_colors = {_stem(r.color or "") for r in conditioned} | {
        _stem(c.color) for r in conditioned for c in r.conditions
    }
    color_atoms = frozenset(
        _color_atom(color, obj)
        for obj, color in state.colors.items()
        if obj in state.objects and _stem(color) in used_colors
    )
    out: list[ActionModel] = []
    for model in base.models:
        mine = [r for r in conditioned if _reaches(model, r.zone)]
        if not mine:
            out.append(model)
            continue
        barred = frozenset(_color_atom(r.color or "", VARIABLE) for r in mine)
        out.append(replace(model, pre_neg=model.pre_neg | barred))
        out += [_variant(model, r) for r in mine]
    for r in conditioned:
        if not any(_reaches(m, r.zone) for m in base.models):
            raise InvalidInputError(f"rule {r}: no action brings an object {r.zone}")
    init = SymbolicState(state.objects, state.atoms | color_atoms, state.colors)
    return replace(
        base,
        models=tuple(sorted(out, key=lambda m: m.name)),
        init=init,
        notes=tuple(notes),
    )


def _variant(model: ActionModel, rule: Rule) -> ActionModel:
    color = rule.color or ""
    params = [f"?c{i + 1}" for i in range(len(rule.conditions))]
    pre_pos = set(model.pre_pos) | {_color_atom(color, VARIABLE)}
    pre_neg = set(model.pre_neg)
    for p, cond in zip(params, rule.conditions, strict=True):
        pre_pos.add(_color_atom(cond.color, p))
        (pre_pos if cond.zone is Zone.FAR else pre_neg).add(Atom(FAR, (p,)))
    return ActionModel(
        name=f"{model.name}-{_stem(color)}",
        parameters=(VARIABLE, *params),
        pre_pos=frozenset(pre_pos),
        pre_neg=frozenset(pre_neg),
        add=model.add,
        delete=model.delete,
    )


def primitive_steps(task: PlanningTask, steps: Sequence[PlanStep]) -> list[PlanStep]:
    """The plan with every variant step (``pull-green b_green b_orange``) as its
    plain action on its first argument (``pull b_green``); other steps unchanged."""
    plain = {m.name: m for m in task.models if m.parameters == (VARIABLE,)}
    out = []
    for step in steps:
        if step.name in plain:
            out.append(step)
            continue
        model = task.model(step.name)
        bases = [
            b for b in plain.values()
            if step.name.startswith(b.name + "-") and b.add == model.add
            and b.delete == model.delete
        ]
        out.append(PlanStep(bases[0].name, step.objects[:1]) if bases else step)
    return out


def pulls_problem(
    steps: Sequence[PlanStep],
    state: SymbolicState,
    order: Sequence[str] | None = None,
    *,
    action: str = "pull",
) -> str | None:
    """What is wrong with ``steps`` as "pull exactly the far objects", or ``None``.

    ``steps`` (primitive steps, see :func:`primitive_steps`) must be ``action``
    on every object that is far in ``state``, each once, and nothing else;
    with ``order`` (colours, most important first) the far objects must come
    in that order (colours not in ``order`` anywhere after the ordered ones).

    >>> s = SymbolicState.from_zones({"b_a": Zone.FAR, "b_b": Zone.FAR, "b_c": Zone.NEAR},
    ...                              {"b_a": "a", "b_b": "b", "b_c": "c"})
    >>> pulls_problem([PlanStep("pull", ("b_b",)), PlanStep("pull", ("b_a",))], s) is None
    True
    >>> pulls_problem([PlanStep("pull", ("b_b",)), PlanStep("pull", ("b_a",))], s, ["a", "b"])
    'pulls b_b, b_a but the order a, b wants b_a, b_b'
    >>> pulls_problem([PlanStep("pull", ("b_a",))], s)
    'pulls b_a but the far objects are b_a, b_b'
    """
    far = sorted(o for o in state.objects if state.zone(o) is Zone.FAR)
    other = [str(s) for s in steps if s.name != action or len(s.objects) != 1]
    if other:
        return f"does not only {action}: {', '.join(other)}"
    pulled = [s.objects[0] for s in steps]
    shown = ", ".join(pulled) or "nothing"
    if sorted(pulled) != far:
        return f"{action}s {shown} but the far objects are {', '.join(far) or 'none'}"
    if order is not None:
        rank = {c: i for i, c in enumerate(order)}
        want = sorted(far, key=lambda o: rank.get(state.colors.get(o, ""), len(rank)))
        ranks = [rank.get(state.colors.get(o, ""), len(rank)) for o in pulled]
        if ranks != sorted(ranks):
            return f"{action}s {shown} but the order {', '.join(order)} wants {', '.join(want)}"
    return None
