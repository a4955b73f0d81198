"""Executions: at most one queued or running execution per scene (a unique partial index).

Two racing ``POST /plans/{id}/executions`` on one scene both passed the
service's look for an active execution and were both queued; with the index
the second insert fails, and the service answers it 409 ``conflict``.
Executions that are already active twice on one scene (stored before this
revision) keep the oldest; the others are failed, saying why, so the index
can be built.

Revision ID: 0008
Revises: 0007
Create Date: 2026-12-17 13:20:00
"""

from __future__ import annotations

from datetime import UTC, datetime

import sqlalchemy as sa
from alembic import op

revision = "0008"
down_revision = "0007"
branch_labels = None
depends_on = None

INDEX = "uq_executions_active_scene"
WHERE = "status IN ('queued', 'running')"
REASON = (
    "failed by the migration to one active execution per scene (revision 0008): "
    "another execution of the scene was queued or running"
)


def upgrade() -> None:
    bind = op.get_bind()
    meta = sa.MetaData()
    executions = sa.Table("executions", meta, autoload_with=bind)
    events = sa.Table("execution_events", meta, autoload_with=bind)
    active = (
        sa.select(executions.c.id, executions.c.scene_id)
        .where(executions.c.status.in_(("queued", "running")))
        .order_by(executions.c.scene_id, executions.c.created_at, executions.c.id)
    )
    seen: set[str] = set()
    for execution_id, scene_id in bind.execute(active).all():
        if scene_id in seen:  # its stream ends with a failed event, as every failed job's
            now = datetime.now(UTC)
            bind.execute(
                sa.update(executions)
                .where(executions.c.id == execution_id)
                .values(status="failed", success=False, error=REASON, finished_at=now)
            )
            last = bind.scalar(
                sa.select(sa.func.max(events.c.seq)).where(events.c.execution_id == execution_id)
            )
            bind.execute(
                sa.insert(events).values(
                    execution_id=execution_id,
                    seq=int(last or 0) + 1,
                    type="failed",
                    created_at=now,
                    data={"reason": REASON},
                )
            )
        seen.add(scene_id)
    op.create_index(
        INDEX,
        "executions",
        ["scene_id"],
        unique=True,
        sqlite_where=sa.text(WHERE),
        postgresql_where=sa.text(WHERE),
    )


def downgrade() -> None:
    op.drop_index(INDEX, table_name="executions")
