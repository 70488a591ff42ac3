"""INSERT ... ON CONFLICT DO UPDATE on SQLite and PostgreSQL (both dialects support it)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from sqlalchemy.orm import Session


def upsert(
    session: Session, model: type, values: dict[str, Any], conflict_columns: Sequence[str]
) -> None:
    """Insert ``values`` or, when a row with the same ``conflict_columns`` exists, update it."""
    dialect = session.get_bind().dialect.name
    if dialect == "postgresql":
        from sqlalchemy.dialects.postgresql import insert
    elif dialect == "sqlite":
        from sqlalchemy.dialects.sqlite import insert
    else:  # pragma: no cover - Kerf supports the two back ends above
        raise NotImplementedError(f"upsert on {dialect}")
    statement = insert(model).values(**values)
    updates = {k: statement.excluded[k] for k in values if k not in conflict_columns}
    session.execute(
        statement.on_conflict_do_update(index_elements=list(conflict_columns), set_=updates)
    )
