"""Scenes: their spec and the compare-and-set of their ground-truth state."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from sqlalchemy import update
from sqlalchemy.orm import Session

from services.db.models import (
    SceneRow,
    utcnow,
)
from services.store._rows import _get, _insert, _page


# -------------------------------------------------------------------------- scenes
def add_scene(
    db: Session, scene_id: str, seed: int, spec: dict[str, Any], state: dict[str, Any]
) -> SceneRow:
    """Store a new scene's spec and initial ground-truth state."""
    return _insert(db, SceneRow(id=scene_id, seed=seed, spec=spec, state=state))


def get_scene(db: Session, scene_id: str) -> SceneRow:
    """The scene ``scene_id``."""
    return _get(db, SceneRow, scene_id, "scene")


def set_scene_state_if(
    db: Session, scene_id: str, expected_version: int, state: dict[str, Any]
) -> bool:
    """Store ``state`` as the next version if the scene is still at ``expected_version``.

    A compare-and-set in one ``UPDATE`` (the database decides, across
    workers and replicas); ``False`` if another change was stored first, and
    then nothing is written. ``state["version"]`` is set to the new version.
    """
    state = {**state, "version": expected_version + 1}
    result = db.execute(
        update(SceneRow)
        .where(SceneRow.id == scene_id, SceneRow.version == expected_version)
        .values(state=state, version=expected_version + 1, updated_at=utcnow())
        .execution_options(synchronize_session=False)
    )
    return bool(getattr(result, "rowcount", 0) == 1)


def list_scenes(db: Session, offset: int, limit: int) -> tuple[Sequence[SceneRow], int]:
    """One page of scenes, newest first, and the number of scenes."""
    return _page(db, SceneRow, offset, limit)
