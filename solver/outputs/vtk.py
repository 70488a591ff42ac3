"""VTK files of the particles for ParaView, written by hand (no VTK library).

`polydata_xml` writes VTK XML PolyData (.vtp, ASCII): each particle a vertex, one point-data
array per field. `polydata_legacy` writes the legacy ASCII format (.vtk, DATASET POLYDATA).
Coordinates are metres, z = 0 (plane strain).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def _numbers(values: np.ndarray) -> str:
    values = np.asarray(values, dtype=np.float64)
    values = np.where(np.isfinite(values), values, 0.0)  # ParaView reads no NaN in ASCII
    return " ".join(f"{v:.9g}" for v in values.ravel())


def _points(x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    x = np.asarray(x_m, dtype=np.float64)
    return np.column_stack([x, np.asarray(y_m, dtype=np.float64), np.zeros_like(x)])


def polydata_xml(x_m: np.ndarray, y_m: np.ndarray, fields: Mapping[str, np.ndarray]) -> str:
    """VTK XML PolyData text (`.vtp`): points, one vertex cell per point, point data."""
    n = len(x_m)
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">',
        "  <PolyData>",
        f'    <Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="0">',
        "      <Points>",
        '        <DataArray type="Float64" NumberOfComponents="3" format="ascii">',
        "          " + _numbers(_points(x_m, y_m)),
        "        </DataArray>",
        "      </Points>",
        "      <Verts>",
        '        <DataArray type="Int64" Name="connectivity" format="ascii">',
        "          " + " ".join(str(i) for i in range(n)),
        "        </DataArray>",
        '        <DataArray type="Int64" Name="offsets" format="ascii">',
        "          " + " ".join(str(i + 1) for i in range(n)),
        "        </DataArray>",
        "      </Verts>",
        "      <PointData>",
    ]
    for name, values in fields.items():
        lines += [
            f'        <DataArray type="Float64" Name="{name}" format="ascii">',
            "          " + _numbers(values),
            "        </DataArray>",
        ]
    lines += ["      </PointData>", "    </Piece>", "  </PolyData>", "</VTKFile>", ""]
    return "\n".join(lines)


def polydata_legacy(
    x_m: np.ndarray,
    y_m: np.ndarray,
    fields: Mapping[str, np.ndarray],
    title: str = "kerf particles",
) -> str:
    """Legacy ASCII VTK text (`.vtk`): POINTS, VERTICES, POINT_DATA scalars."""
    n = len(x_m)
    lines = [
        "# vtk DataFile Version 3.0",
        title[:255],
        "ASCII",
        "DATASET POLYDATA",
        f"POINTS {n} double",
    ]
    lines += [
        f"{a:.9g} {b:.9g} 0"
        for a, b in zip(np.asarray(x_m, float), np.asarray(y_m, float), strict=True)
    ]
    lines.append(f"VERTICES {n} {2 * n}")
    lines += [f"1 {i}" for i in range(n)]
    lines.append(f"POINT_DATA {n}")
    for name, values in fields.items():
        lines += [f"SCALARS {name} double 1", "LOOKUP_TABLE default", _numbers(values)]
    return "\n".join(lines) + "\n"
