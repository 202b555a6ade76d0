"""Persistence: SQLAlchemy 2.x models, sessions and the one repository module (crud)."""
