"""``learned_domain.operations``: how many demonstrated operations each action was learned from.

Written by every accepted submission with the domain, and printed in the PDDL
files the service serves (``;; learned from 3 operations: far -> near``). A
domain stored before this revision has none (``NULL``) until the next accepted
submission relearns it; its actions are then commented without a count.

Revision ID: 0007
Revises: 0006
Create Date: 2026-12-17 13:10:00
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0007"
down_revision = "0006"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("learned_domain", schema=None) as batch_op:
        batch_op.add_column(sa.Column("operations", sa.JSON(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("learned_domain", schema=None) as batch_op:
        batch_op.drop_column("operations")
