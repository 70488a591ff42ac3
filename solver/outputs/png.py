"""Dependency-free PNG snapshots of particle fields (zlib + struct only).

`render_particles` rasterises one value per particle as a square of side dx with the viridis
colormap (perceptually uniform; van der Walt & Smith 2015, table sampled at 32 points and
interpolated linearly), adds a colour bar with the value range printed in a 3×5 pixel font,
and `encode_png` writes the RGB raster as an 8-bit PNG (ISO/IEC 15948: signature, IHDR, IDAT
with filter type 0 per row, IEND; CRC-32 from zlib).
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

_VIRIDIS_HEX = (
    "440154470d6048186a482374472e7c4538824241863e4a893a548c365d8d32658e2e6d8e2b758e287d8e"
    "25848e228c8d1f948c1e9c8920a38625ab822eb37c3aba7648c16e58c7656ccd5a7fd34e93d741a8db34"
    "c0df25d5e21aeae51afde725"
)
VIRIDIS = np.array(
    [
        [int(_VIRIDIS_HEX[i + k : i + k + 2], 16) for k in (0, 2, 4)]
        for i in range(0, len(_VIRIDIS_HEX), 6)
    ],
    dtype=np.float64,
)
BACKGROUND = (255, 255, 255)
NAN_GREY = (160, 160, 160)

# 3×5 glyphs, rows top to bottom, 3 bits each (MSB = left column)
_FONT = {
    "0": (7, 5, 5, 5, 7),
    "1": (2, 6, 2, 2, 7),
    "2": (7, 1, 7, 4, 7),
    "3": (7, 1, 7, 1, 7),
    "4": (5, 5, 7, 1, 1),
    "5": (7, 4, 7, 1, 7),
    "6": (7, 4, 7, 5, 7),
    "7": (7, 1, 1, 1, 1),
    "8": (7, 5, 7, 5, 7),
    "9": (7, 5, 7, 1, 7),
    ".": (0, 0, 0, 0, 2),
    "-": (0, 0, 7, 0, 0),
    "+": (0, 2, 7, 2, 0),
    "e": (0, 7, 7, 4, 7),
    " ": (0, 0, 0, 0, 0),
}


def encode_png(rgb: np.ndarray) -> bytes:
    """An (H, W, 3) uint8 array as PNG bytes (colour type 2, bit depth 8)."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError("encode_png needs an (H, W, 3) array")
    height, width, _ = rgb.shape
    raw = np.zeros((height, 1 + 3 * width), dtype=np.uint8)
    raw[:, 1:] = rgb.reshape(height, 3 * width)  # column 0: filter type 0 (None)

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data))
            + tag
            + data
            + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
        )

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(raw.tobytes(), 6))
        + chunk(b"IEND", b"")
    )


def colormap(values: np.ndarray, vmin: float, vmax: float) -> np.ndarray:
    """Viridis colours (N, 3) uint8 for `values` scaled to [vmin, vmax]; NaN → grey."""
    values = np.asarray(values, dtype=np.float64)
    span = vmax - vmin if vmax > vmin else 1.0
    t = np.clip((values - vmin) / span, 0.0, 1.0)
    t = np.where(np.isfinite(t), t, 0.0)
    pos = t * (len(VIRIDIS) - 1)
    lo = np.minimum(pos.astype(np.int64), len(VIRIDIS) - 2)
    frac = (pos - lo)[:, None]
    rgb = VIRIDIS[lo] * (1.0 - frac) + VIRIDIS[lo + 1] * frac
    rgb = np.round(rgb).astype(np.uint8)
    rgb[~np.isfinite(values)] = NAN_GREY
    return rgb


def _text(img: np.ndarray, text: str, x0: int, y0: int, scale: int = 2) -> None:
    for k, char in enumerate(text):
        rows = _FONT.get(char, _FONT[" "])
        for r, bits in enumerate(rows):
            for c in range(3):
                if bits & (4 >> c):
                    y = y0 + r * scale
                    x = x0 + (k * 4 + c) * scale
                    img[y : y + scale, x : x + scale] = 0


def _label(value: float) -> str:
    return (
        "nan"
        if not np.isfinite(value)
        else f"{value:.3g}".replace("e+0", "e+").replace("e-0", "e-")
    )


def render_particles(
    x_m: np.ndarray,
    y_m: np.ndarray,
    values: np.ndarray,
    dx_m: float | None = None,
    max_width_px: int = 800,
    max_height_px: int = 500,
) -> bytes:
    """PNG bytes: each particle a square of side dx coloured by its value, plus a colour bar.

    The bar below the picture runs from the smallest to the largest finite value, printed at
    its ends. With no particle the picture is blank.
    """
    x = np.asarray(x_m, dtype=np.float64)
    y = np.asarray(y_m, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    keep = np.isfinite(x) & np.isfinite(y)
    x, y, v = x[keep], y[keep], v[keep]
    finite = v[np.isfinite(v)]
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if x.size:
        x_lo, x_hi, y_lo, y_hi = x.min(), x.max(), y.min(), y.max()
    else:
        x_lo, x_hi, y_lo, y_hi = 0.0, 1.0, 0.0, 1.0
    if dx_m is None or not np.isfinite(dx_m) or dx_m <= 0:
        area = max((x_hi - x_lo) * (y_hi - y_lo), 1e-30)
        dx_m = float(np.sqrt(area / max(x.size, 1)))
    pad = 10
    span_x = max(x_hi - x_lo + dx_m, dx_m)
    span_y = max(y_hi - y_lo + dx_m, dx_m)
    scale = min((max_width_px - 2 * pad) / span_x, (max_height_px - 2 * pad) / span_y)
    width = max(int(np.ceil(span_x * scale)) + 2 * pad, 160)
    plot_h = int(np.ceil(span_y * scale)) + 2 * pad
    bar_h = 30
    img = np.full((plot_h + bar_h, width, 3), BACKGROUND, dtype=np.uint8)

    side = max(1, int(np.ceil(dx_m * scale - 1e-6)))  # ceil: neighbouring squares leave no gap
    px = np.floor((x - x_lo + 0.5 * dx_m) * scale - side / 2).astype(np.int64) + pad
    py = np.floor((y_hi - y + 0.5 * dx_m) * scale - side / 2).astype(np.int64) + pad  # y up
    colours = colormap(v, vmin, vmax)
    order = np.argsort(v, kind="stable")  # largest values drawn last, on top
    px, py, colours = px[order], py[order], colours[order]
    for oy in range(side):
        for ox in range(side):
            cx = np.clip(px + ox, 0, width - 1)
            cy = np.clip(py + oy, 0, plot_h - 1)
            img[cy, cx] = colours

    bar_x0, bar_x1 = pad + 60, width - pad - 60
    if bar_x1 - bar_x0 >= 10:
        ramp = np.linspace(0.0, 1.0, bar_x1 - bar_x0)
        img[plot_h + 4 : plot_h + 14, bar_x0:bar_x1] = colormap(ramp, 0.0, 1.0)[None, :, :]
        _text(img, _label(vmin), pad, plot_h + 4)
        _text(img, _label(vmax), bar_x1 + 4, plot_h + 4)
    return encode_png(img)
