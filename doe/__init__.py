"""Kerf doe."""
