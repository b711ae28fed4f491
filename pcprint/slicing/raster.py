"""Polygons -> a pixel mask, sampled at pixel centres (even-odd rule).

Own code rather than matplotlib.path or PIL.ImageDraw, and why: a slice is a handful of
polygons with thousands of vertices over a grid of about a million pixels. ``Path.contains_points``
tests every pixel against every edge (minutes per layer); PIL draws polygons with integer
vertex coordinates (half a pixel of error on every edge, which is exactly the tolerance the
slicer comparison allows). A scanline fill is exact at the pixel centres and vectorised:
each edge's crossings with the rows of pixel centres are counted into the pixel where the
crossing lies, and a running parity along each row (an exclusive-or accumulated over one
byte per pixel: the parity of the running sum, without its int32 sums) gives inside (odd).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    """A raster of ``nx`` by ``ny`` square pixels of ``pixel_mm``; pixel (i, j) (row i,
    column j) has its centre at (x0 + (j + 0.5) p, y0 + (i + 0.5) p). Row 0 is the lowest y."""

    x0: float
    y0: float
    pixel_mm: float
    nx: int
    ny: int

    @classmethod
    def around(cls, half_width_mm: float, pixel_mm: float) -> "Grid":
        """A square grid centred on the origin (the part's axis) covering +-half_width_mm;
        an even number of pixels, so the axis lies on a pixel corner."""
        n = 2 * int(np.ceil(half_width_mm / pixel_mm))
        return cls(-0.5 * n * pixel_mm, -0.5 * n * pixel_mm, pixel_mm, n, n)

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """(x of each column, y of each row) of the pixel centres, mm."""
        p = self.pixel_mm
        return self.x0 + (np.arange(self.nx) + 0.5) * p, self.y0 + (np.arange(self.ny) + 0.5) * p


def rasterise(polygons, grid: Grid) -> np.ndarray:
    """Boolean mask (ny, nx): True where the pixel centre is inside ``polygons`` (a list of
    (n, 2) arrays, closed implicitly) by the even-odd rule, which for a CrossSection's
    non-overlapping contours (outer counter-clockwise, holes clockwise) is its interior."""
    p = grid.pixel_mm
    # crossings per pixel mod 256 (only their parity is read; uint8 wraps, keeping it)
    counts = np.zeros((grid.ny, grid.nx + 1), dtype=np.uint8)
    for poly in polygons:
        pts = np.asarray(poly, dtype=np.float64)
        if len(pts) < 3:
            continue
        # edge ends in pixel units, relative to the first pixel centre
        u = (pts[:, 0] - grid.x0) / p - 0.5
        v = (pts[:, 1] - grid.y0) / p - 0.5
        u0, v0 = u, v
        u1, v1 = np.roll(u, -1), np.roll(v, -1)
        lo, hi = np.minimum(v0, v1), np.maximum(v0, v1)
        # rows r (centre at v = r) crossed by the edge: lo <= r < hi (half-open: a vertex
        # exactly on a row is counted once)
        r_start = np.ceil(lo).astype(np.int64)
        r_stop = np.ceil(hi).astype(np.int64)
        r_start = np.clip(r_start, 0, grid.ny)
        r_stop = np.clip(r_stop, 0, grid.ny)
        n = r_stop - r_start
        keep = n > 0
        if not keep.any():
            continue
        n, r_start = n[keep], r_start[keep]
        u0, v0, u1, v1 = u0[keep], v0[keep], u1[keep], v1[keep]
        edge = np.repeat(np.arange(len(n)), n)
        rows = r_start[edge] + (np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n))
        t = (rows - v0[edge]) / (v1[edge] - v0[edge])
        x = u0[edge] + t * (u1[edge] - u0[edge])
        # the crossing toggles every pixel centre to its right: first such column
        col = np.clip(np.floor(x).astype(np.int64) + 1, 0, grid.nx)
        np.add.at(counts, (rows, col), 1)
    np.bitwise_and(counts, 1, out=counts)
    return np.bitwise_xor.accumulate(counts[:, :-1], axis=1).view(bool)
