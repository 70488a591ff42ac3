"""Kerf worker."""
