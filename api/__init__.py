"""Kerf api: the FastAPI app (`api.main.create_app`), auth, and the `kerf` command line."""

__version__ = "0.1.0"
