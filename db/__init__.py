"""Kerf's database: settings, SQLAlchemy models, sessions and Alembic migrations.

``db.upgrade(url)`` brings a database to the newest schema (``kerf serve``, ``kerf worker`` and
``kerf db upgrade`` call it at start).
"""

from __future__ import annotations

from db.migrate import alembic_config, current_revision, head_revision, upgrade

__all__ = ["alembic_config", "current_revision", "head_revision", "upgrade"]
