"""Kerf solver."""
