"""VSL behind the task endpoints: images -> operations -> demonstration -> models.

Submission is all or nothing: every operation is decoded and perceived, the
demonstration is built and everything is learned *before* anything is
written, and any failure names the operation (``operations[i]``, 0-based
index into the request's list) and the reason, keeping the error's class (and
so its ``code``).

The domain is one library of actions learned from every operation of every
task: each submission relearns it from all stored demonstrations plus the new
one, so a demonstration that contradicts an earlier task is refused. The
read -> learn -> write runs under :func:`services.store.lock_domain`, so this
holds for concurrent submissions too (threads, workers, replicas). The result
is stored with the demonstrations version it came from; reads
(:func:`stored_domain`, plans, executions) serve it and never relearn.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sqlalchemy.orm import Session

from services import store
from services.images import decode_upload
from services.store import StoredDomain
from vsl_sp.errors import NotFoundError, VslError
from vsl_sp.learning import (
    DEFAULT_GOAL_LEARNING,
    RuleLearning,
    build_demonstration,
    label_demonstration,
    learn_action_models,
    learn_rules,
    learn_task,
    literal_support,
    step_from_pair,
)
from vsl_sp.perception import CameraModel, PairObservation, builtin_camera, perceive_pair
from vsl_sp.planning import PlanningTask, Provenance, operations_per_action, write_pddl
from vsl_sp.symbols import (
    ActionModel,
    Demonstration,
    GoalLearning,
    Operation,
    SymbolicState,
    TaskModel,
)

SOURCES = ("tutor", "robot")
"""Who performs a stored demonstration: the tutor, or the robot trying its own skills."""


@dataclass(frozen=True)
class OperationInput:
    """One operation as submitted: the tutor's label and the two PNGs.

    The PNGs are base64 text (JSON requests) or raw bytes (multipart uploads).
    """

    action: str | None
    pre_png: str | bytes
    post_png: str | bytes


@dataclass(frozen=True)
class PerceivedDemonstration:
    """What perception made of a submitted demonstration.

    Attributes
    ----------
    demonstration
        The demonstration over object symbols, actions as given (``None`` = to identify).
    pairs
        Perception's pre/post observation of each operation.
    """

    demonstration: Demonstration
    pairs: tuple[PairObservation, ...]


@dataclass(frozen=True)
class Learned:
    """What learning made of all demonstrations after a submission.

    Attributes
    ----------
    domain
        The shared action models (name -> model), from every task.
    labelled
        The new demonstration with unlabelled actions identified.
    task
        The task's goal and order from its demonstrations (new one included);
        ``None`` for the exploration task, which has no goal.
    rule_learning
        The rule learner's record for the task (``goal_learning="rules"``).
    support
        Per action and literal, the supporting operations of each source.
    """

    domain: dict[str, ActionModel]
    labelled: Demonstration
    task: TaskModel | None
    rule_learning: RuleLearning | None = None
    support: dict[str, Any] = field(default_factory=dict)


def at_operation(exc: VslError, index: int) -> VslError:
    """The same kind of error, its message prefixed with ``operations[index]``."""
    details = {**exc.details, "operation": index}
    try:
        return type(exc)(f"operations[{index}]: {exc.message}", details=details)
    except TypeError:  # a subclass with another constructor: keep it, annotate details
        exc.details.update(details)
        return exc


def perceive_demonstration(
    operations: Sequence[OperationInput], camera: CameraModel | None
) -> PerceivedDemonstration:
    """Decode and perceive every operation, then build the demonstration.

    Raises
    ------
    VslError
        Any perception or consistency failure, naming ``operations[i]``: not
        base64 / not an image / too small / size mismatch (``invalid_input``,
        ``unusable_image``), ``no_borderline``, ``nothing_moved``,
        ``several_moved``, ``straddling_object``, or a learning error when the
        operations do not tell one consistent story.
    """
    pairs: list[PairObservation] = []
    steps = []
    for i, op in enumerate(operations):
        try:
            pre = decode_upload(op.pre_png, name="pre_png")
            post = decode_upload(op.post_png, name="post_png")
            pair = perceive_pair(pre, post, camera)
            steps.append(step_from_pair(pair, op.action))
        except VslError as exc:
            raise at_operation(exc, i) from exc
        pairs.append(pair)
    try:
        demo = build_demonstration(steps)
    except VslError as exc:
        step = exc.details.get("step")
        if isinstance(step, int):
            raise at_operation(exc, step - 1) from exc
        raise
    return PerceivedDemonstration(demo, tuple(pairs))


def learn_domain(
    demonstrations: Sequence[Demonstration], labels: Sequence[str] | None = None
) -> dict[str, ActionModel]:
    """The shared action library from every demonstration of every task (Table 3)."""
    if not demonstrations:
        return {}
    return learn_action_models(demonstrations, labels=labels)


def learn_all(
    task_name: str,
    stored: Sequence[tuple[str, Demonstration]],
    task_demos: Sequence[Demonstration],
    new: Demonstration,
    *,
    goal_learning: GoalLearning | str = DEFAULT_GOAL_LEARNING,
    sources: Sequence[str] | None = None,
    learn_goal: bool = True,
) -> Learned:
    """Relearn the domain with ``new`` and the task's goal and order.

    Parameters
    ----------
    stored
        ``(label, demonstration)`` of every stored demonstration of every task.
    task_demos
        The stored demonstrations of this task, in order.
    new
        The submitted demonstration.
    goal_learning
        The task's goal learning (``"rules"``: eq. 10; ``"final_state"``).
    sources
        The source of every demonstration, ``new``'s last (default: all ``tutor``).
    learn_goal
        False for the exploration task: the robot's trials have a domain, no goal.
    """
    labels = [label for label, _ in stored] + ["this demonstration"]
    everything = [d for _, d in stored] + [new]
    domain = learn_domain(everything, labels)
    labelled = label_demonstration(new, domain)
    support = literal_support(domain, everything, sources or ["tutor"] * len(everything),
                              SOURCES)
    if not learn_goal:
        return Learned(domain=domain, labelled=labelled, task=None, support=support)
    demos = [*task_demos, new]
    task = learn_task(task_name, demos, domain, goal_learning=goal_learning)
    rules = learn_rules(demos) if task.goal_learning is GoalLearning.RULES else None
    return Learned(domain=domain, labelled=labelled, task=task, rule_learning=rules,
                   support=support)


def domain_pddl(
    domain: Mapping[str, ActionModel], operations: Sequence[tuple[str, int]] = ()
) -> str:
    """The PDDL domain file of the shared action library (no problem attached).

    ``operations``: ``(action, n)``, printed above each action
    (``;; learned from 3 operations: far -> near``).
    """
    placeholder = PlanningTask(
        name="action-library",
        models=tuple(domain[n] for n in sorted(domain)),
        init=SymbolicState(frozenset({"b_object"}), frozenset()),
        goal=(),
        provenance=Provenance(operations=tuple(operations)),
    )
    return write_pddl(placeholder).domain


def stored_domain(db: Session) -> StoredDomain:
    """The shared domain as learned by the latest accepted submission (never relearned)."""
    return store.get_domain(db)


def stored_domain_pddl(db: Session) -> str:
    """The stored shared domain as a PDDL file.

    Raises
    ------
    NotFoundError
        Nothing has been learned yet.
    """
    domain = store.get_domain(db)
    if not domain.models:
        raise NotFoundError("no action has been learned yet: submit a demonstration first")
    return domain_pddl(domain.models, domain.operations)


@dataclass(frozen=True)
class SubmittedOperation:
    """One operation of an accepted demonstration.

    Attributes
    ----------
    index
        Its position in the demonstration (0-based).
    given, labelled
        The operation with the action as given (``None`` = to identify) and as identified.
    pair
        Perception's pre/post observation.
    """

    index: int
    given: Operation
    labelled: Operation
    pair: PairObservation


@dataclass(frozen=True)
class Submitted:
    """A stored demonstration and what was learned with it.

    Attributes
    ----------
    task_id, demonstration_id, index
        Where it was stored (``index``: its position among the task's demonstrations).
    operations
        What perception and learning made of each operation.
    task
        The task's learned goal and order.
    domain
        The shared action models (name -> model), as stored.
    """

    task_id: str
    demonstration_id: str
    index: int
    operations: tuple[SubmittedOperation, ...]
    task: TaskModel | None
    domain: dict[str, ActionModel]


def submit_demonstration_ops(
    db: Session,
    task_id: str,
    camera: str,
    ops: Sequence[OperationInput],
    *,
    artifacts_dir: Path | None = None,
    source: str = "tutor",
    learn_goal: bool = True,
) -> Submitted:
    """Perceive, learn, then store one demonstration of ``task_id`` (all or nothing).

    Everything that can fail (unknown task, perception, consistency, learning)
    happens before the first write; the writes join the caller's transaction.
    Perception runs first, unlocked; then :func:`services.store.lock_domain`
    holds the domain until the caller's transaction ends, so concurrent
    submissions learn one after the other, each from everything committed
    before it (a contradiction of a concurrently accepted one is refused).
    This is the only place learning runs: the domain and the task's model are
    stored with the demonstrations version they came from, and every read
    serves them as stored. ``source`` says who performed the operations
    (``tutor``, or ``robot`` for its own trials, stored under the exploration
    task with ``learn_goal=False``: the domain is learned from them, no goal).
    With ``artifacts_dir``, the operations' images are
    kept there for the dashboard (:func:`services.gallery.save_operation_images`).
    """
    task = store.get_task_row(db, task_id)
    perceived = perceive_demonstration(ops, builtin_camera(camera))
    # Read -> learn -> write of the shared domain is serialized across requests,
    # workers and replicas: two contradicting submissions cannot both pass.
    store.lock_domain(db)
    everything = store.demonstrations(db)
    stored = [(f"demonstration {d.id}", d.demonstration) for d in everything]
    mine = [d.demonstration for d in everything if d.task_id == task.id]
    learned = learn_all(
        task.name, stored, mine, perceived.demonstration,
        goal_learning=task.goal_learning,
        sources=[d.source for d in everything] + [source],
        learn_goal=learn_goal,
    )
    operations = tuple(
        SubmittedOperation(i, given, labelled, pair)
        for i, (given, labelled, pair) in enumerate(
            zip(
                perceived.demonstration.operations,
                learned.labelled.operations,
                perceived.pairs,
                strict=True,
            )
        )
    )
    row = store.add_demonstration(
        db,
        task,
        camera,
        perceived.demonstration,
        [o.labelled.action for o in operations],
        [o.pair.to_json() for o in operations],
        source=source,
    )
    version = len(everything) + 1
    n_ops = sum(len(d.operations) for _, d in stored) + len(perceived.demonstration.operations)
    op_counts = operations_per_action([*(d for _, d in stored), learned.labelled],
                                      learned.domain.values())
    store.set_domain(db, learned.domain, n_ops, version, learned.support, op_counts)
    if learned.task is not None:
        rules = learned.rule_learning.as_dict() if learned.rule_learning is not None else None
        store.set_task_model(db, task, learned.task, version, rules)
    if artifacts_dir is not None:
        from services.gallery import save_operation_images

        save_operation_images(artifacts_dir, row.id, [(o.pre_png, o.post_png) for o in ops])
    return Submitted(task.id, row.id, row.index, operations, learned.task, learned.domain)
