"""The primitives every repository uses: id checks, lookups, inserts, pages."""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any, TypeVar

from sqlalchemy import func, select, text
from sqlalchemy.orm import Session

from services.db.models import (
    ALL_TABLES,
    Base,
)
from vsl_sp.errors import NotFoundError

RowT = TypeVar("RowT", bound=Base)


#: Every generated id (:func:`services.db.models.new_id`): 32 lowercase hex digits.
_ID_RE = re.compile(r"[0-9a-f]{32}")


def is_id(key: str) -> bool:
    """Whether ``key`` has the form of a generated id (anything else is never stored)."""
    return _ID_RE.fullmatch(key) is not None


def _not_found(what: str, key: str) -> NotFoundError:
    return NotFoundError(f"no {what} with id {key[:64]!r}", details={"resource": what})


def _get(db: Session, cls: type[RowT], key: str, what: str) -> RowT:
    if not is_id(key):  # never query with it (PostgreSQL refuses NUL characters: a 500)
        raise _not_found(what, key)
    row = db.get(cls, key)
    if row is None:
        raise _not_found(what, key)
    return row


def _insert(db: Session, row: RowT) -> RowT:
    """Add ``row`` and flush it (its defaults, e.g. its id, are then set)."""
    db.add(row)
    db.flush()
    return row


# ---------------------------------------------------------------------------- lists
#: Largest page of a list endpoint.
MAX_PAGE = 100


def _page(
    db: Session, cls: type[RowT], offset: int, limit: int, *where: Any
) -> tuple[Sequence[RowT], int]:
    """Rows of ``cls`` newest first, ``limit`` from ``offset``, and how many there are."""
    created = cls.created_at  # type: ignore[attr-defined]
    query = select(cls).where(*where).order_by(created.desc(), cls.id)  # type: ignore[attr-defined]
    total = int(db.scalar(select(func.count()).select_from(cls).where(*where)) or 0)
    return db.scalars(query.offset(offset).limit(min(limit, MAX_PAGE))).all(), total


# --------------------------------------------------------------------------- admin
def row_counts(db: Session) -> dict[str, int]:
    """Number of rows in every table (tests assert a failed request stored nothing)."""
    out: dict[str, int] = {}
    for table in ALL_TABLES:
        out[table] = int(db.scalar(select(func.count()).select_from(text(table))) or 0)
    return out
