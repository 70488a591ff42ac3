"""Kerf api."""
