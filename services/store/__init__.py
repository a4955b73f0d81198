"""Repositories: the only code that talks to the ORM (routers stay thin).

Every function takes the request's session and neither commits nor rolls
back: the request dependency owns the transaction (see :mod:`services.deps`).
Lookups of unknown ids raise :class:`vsl_sp.errors.NotFoundError`.

One private module per kind of record: ``_rows`` (ids, lookups, pages),
``_scenes``, ``_tasks`` (tasks, demonstrations, the learned domain,
exploration trials) and ``_records`` (skills, plans, executions).
"""

from services.store._records import (
    add_plan,
    get_execution,
    get_plan,
    get_skill,
    list_executions,
    list_plans,
    list_skills,
    upsert_skill,
)
from services.store._rows import (
    MAX_PAGE,
    is_id,
    row_counts,
)
from services.store._scenes import (
    add_scene,
    get_scene,
    list_scenes,
    set_scene_state_if,
)
from services.store._tasks import (
    DOMAIN_LOCK_KEY,
    DOMAIN_LOCK_TIMEOUT_S,
    StoredDemonstration,
    StoredDomain,
    add_demonstration,
    add_trial,
    create_task,
    demonstration_of,
    demonstrations,
    demonstrations_version,
    exploration_task,
    get_demonstration,
    get_domain,
    get_task,
    get_task_row,
    list_tasks,
    lock_domain,
    set_domain,
    set_task_model,
    task_learned,
    task_model,
    trial_count,
)

__all__ = [
    "DOMAIN_LOCK_KEY",
    "DOMAIN_LOCK_TIMEOUT_S",
    "MAX_PAGE",
    "StoredDemonstration",
    "StoredDomain",
    "add_demonstration",
    "add_plan",
    "add_scene",
    "add_trial",
    "create_task",
    "demonstration_of",
    "demonstrations",
    "demonstrations_version",
    "exploration_task",
    "get_demonstration",
    "get_domain",
    "get_execution",
    "get_plan",
    "get_scene",
    "get_skill",
    "get_task",
    "get_task_row",
    "is_id",
    "list_executions",
    "list_plans",
    "list_scenes",
    "list_skills",
    "list_tasks",
    "lock_domain",
    "row_counts",
    "set_domain",
    "set_scene_state_if",
    "set_task_model",
    "task_learned",
    "task_model",
    "trial_count",
    "upsert_skill",
]
