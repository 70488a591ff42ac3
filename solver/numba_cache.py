"""Key Numba's on-disk cache by the solver's source (imported first by `solver/__init__.py`).

Numba invalidates a cached kernel only when its own file changes, but the kernels freeze
module constants of other files (the array layout in `fields.py`, `material_params.py`) at
compile time: a changed layout with a stale cache reads the wrong rows, which once corrupted
the heap. One cache folder per digest of the solver's source makes a stale hit impossible.
`NUMBA_CACHE_DIR` (or `~/.cache/kerf/numba`) is the base; the digest folder goes under it.
The kernels take the folder when they are decorated, so this must run before any of them
is imported.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba


def source_digest() -> str:
    here = Path(__file__).resolve().parent
    digest = hashlib.sha1()
    for path in sorted(here.rglob("*.py")):
        digest.update(str(path.relative_to(here)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def configure() -> str:
    cache_home = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(cache_home, "kerf", "numba")
    numba.config.CACHE_DIR = os.path.join(base, source_digest())
    return numba.config.CACHE_DIR


CACHE_DIR = configure()
