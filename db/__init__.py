"""Kerf db."""
