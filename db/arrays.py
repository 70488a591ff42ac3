"""Large arrays in the database: ``np.savez_compressed`` archives in ``LargeBinary`` columns.

An ``.npz`` keeps names, dtypes and shapes, compresses with zlib, and opens with plain numpy
(``np.load(io.BytesIO(blob))``) anywhere the bytes are exported to.
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from typing import Any

import numpy as np


def pack_arrays(arrays: Mapping[str, Any] | None) -> bytes | None:
    """Named 1-D arrays (float64) → compressed ``.npz`` bytes; ``None`` for nothing to store."""
    if not arrays:
        return None
    buffer = io.BytesIO()
    np.savez_compressed(
        buffer, **{str(k): np.asarray(v, dtype=np.float64) for k, v in arrays.items()}
    )
    return buffer.getvalue()


def unpack_arrays(blob: bytes | None) -> dict[str, np.ndarray]:
    """``pack_arrays`` inverse: ``{name: float64 array}`` (empty for ``None``)."""
    if not blob:
        return {}
    with np.load(io.BytesIO(blob), allow_pickle=False) as archive:
        return {name: archive[name] for name in archive.files}


def pack_blobs(blobs: Mapping[str, bytes] | None) -> bytes | None:
    """Named byte strings (PNG snapshots) → one compressed ``.npz`` of uint8 arrays."""
    if not blobs:
        return None
    buffer = io.BytesIO()
    np.savez_compressed(
        buffer, **{str(k): np.frombuffer(bytes(v), dtype=np.uint8) for k, v in blobs.items()}
    )
    return buffer.getvalue()


def unpack_blobs(blob: bytes | None) -> dict[str, bytes]:
    if not blob:
        return {}
    with np.load(io.BytesIO(blob), allow_pickle=False) as archive:
        return {name: archive[name].tobytes() for name in archive.files}
