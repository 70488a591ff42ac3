"""Kerf web."""
