"""Which planners a request may name: installed engines, operator-declared ones, ``vsl``.

A request's ``planner`` field is only ever looked up in this registry; it is
never turned into a command, a module name or a path.
"""

from __future__ import annotations

from collections.abc import Mapping

from services.settings import Settings
from vsl_sp.errors import UnknownPlannerError
from vsl_sp.planning import (
    DEFAULT_PLANNER,
    ExternalPlanner,
    available_planners,
    scheduling_policy,
)

#: The internal VSL planner: replay a task's demonstration on the new scene (no PDDL search).
VSL_PLANNER = "vsl"


class PlannerRegistry:
    """The planners of one service instance.

    Parameters
    ----------
    settings
        ``external_planners`` become :class:`vsl_sp.planning.ExternalPlanner`
        entries (their time limit capped at ``max_planner_timeout_s``);
        ``default_planner`` is used when a request names none.
    """

    def __init__(self, settings: Settings) -> None:
        self.default = settings.default_planner or DEFAULT_PLANNER
        self.max_timeout_s = settings.max_planner_timeout_s
        self.external: Mapping[str, ExternalPlanner] = {
            name: p.capped(settings.max_planner_timeout_s)
            for name, p in settings.external_planners.items()
        }
        self._names = [*available_planners(self.external), VSL_PLANNER]
        # The heavy-planner scheduling policy (VSL_SP_HEAVY_PLANNER*): a bad value
        # stops the start-up here rather than failing every plan later.
        self.scheduling = scheduling_policy()

    def names(self) -> list[str]:
        """Every planner name a request may use (default first)."""
        return list(self._names)

    def resolve(self, name: str | None) -> str:
        """The planner called ``name`` (the default if ``None``).

        Raises
        ------
        UnknownPlannerError
            If no installed engine or configured planner has that name.
        """
        key = self.default if name is None else name
        if key not in self._names:
            raise UnknownPlannerError(
                f"unknown planner {key[:80]!r}; available: {', '.join(self._names)}",
                details={"available": self._names},
            )
        return key
