"""Obstacles per column band, the "too close" mask and the point query: the reference for the per-frame
records that a hardware stage beside the depth stage is to emit (the obstacles issue); computed from a
frame's depth map (models/depth.py: 0 = no depth).

Definitions (integers throughout, so that hardware can match them bit for bit):

- The frame's width is split into ``nbands`` equal bands: band b holds the columns
  ``[b * W // nbands, (b + 1) * W // nbands)`` (a band may be empty when W < nbands).
- A pixel counts when its depth is valid (> 0) and it lies inside the region of interest
  ``[x0, x1) x [y0, y1)`` (the whole frame by default).
- Per band: the smallest counted depth and the (x, y) of the first pixel in raster order that has it (the
  tie rule: the earliest row, then the earliest column), or none; the number of counted pixels nearer than
  ``near`` (depth < near); ``blocked`` when that number is at least ``max(min_pixels, 1)`` (a single wrong
  match need not be an obstacle).
- Per pixel: ``too_close`` = counted and depth < near.
- Per frame: the frame number, the pixels counted, the nearest band (the lowest band index among those
  whose minimum is the frame's smallest; none when no pixel counts), and the query point's disparity,
  depth and validity (the point outside the frame: invalid, disparity and depth 0).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NONE = -1      # no band, no pixel


@dataclass(frozen=True)
class ObstacleConfig:
    nbands: int = 8
    near: int = 1000                 # in the depth unit
    min_pixels: int = 1
    roi: tuple[int, int, int, int] | None = None    # x0, y0, x1, y1 (exclusive ends); None = the frame
    query: tuple[int, int] = (0, 0)

    def __post_init__(self) -> None:
        if self.nbands < 1:
            raise ValueError(f"nbands must be >= 1, got {self.nbands}")
        if self.near < 0 or self.min_pixels < 0:
            raise ValueError("near and min_pixels must be >= 0")
        if self.roi is not None and (self.roi[0] > self.roi[2] or self.roi[1] > self.roi[3]):
            raise ValueError(f"the region of interest must have x0 <= x1 and y0 <= y1, got {self.roi}")


@dataclass(frozen=True)
class BandRecord:
    band: int
    min_depth: int           # 0 when no pixel of the band counts
    x: int                   # the pixel with min_depth, NONE when none
    y: int
    near_count: int
    blocked: bool


@dataclass(frozen=True)
class FrameRecord:
    frame: int
    counted: int
    nearest_band: int        # NONE when no pixel counts
    query_disparity: int
    query_depth: int
    query_valid: bool


def band_edges(width: int, nbands: int) -> np.ndarray:
    """The first column of each band, and the width at the end (nbands + 1 values)."""
    return np.array([b * width // nbands for b in range(nbands + 1)], dtype=np.int64)


def counted_mask(depth: np.ndarray, cfg: ObstacleConfig) -> np.ndarray:
    h, w = depth.shape
    mask = depth > 0
    if cfg.roi is not None:
        x0, y0, x1, y1 = cfg.roi
        inside = np.zeros((h, w), bool)
        inside[max(0, y0):max(0, min(h, y1)), max(0, x0):max(0, min(w, x1))] = True
        mask &= inside
    return mask


def too_close(depth: np.ndarray, cfg: ObstacleConfig) -> np.ndarray:
    """The per-pixel flag: a counted pixel nearer than ``near``."""
    return counted_mask(depth, cfg) & (depth < cfg.near)


def records(disparity: np.ndarray, depth: np.ndarray, cfg: ObstacleConfig,
            frame: int = 0) -> tuple[list[BandRecord], FrameRecord]:
    """The band records and the frame record of one frame."""
    h, w = depth.shape
    d = depth.astype(np.int64)
    counted = counted_mask(depth, cfg)
    close = counted & (d < cfg.near)
    edges = band_edges(w, cfg.nbands)
    bands = []
    for b in range(cfg.nbands):
        c0, c1 = int(edges[b]), int(edges[b + 1])
        sel = counted[:, c0:c1]
        n_close = int(close[:, c0:c1].sum())
        if not sel.any():
            bands.append(BandRecord(b, 0, NONE, NONE, n_close, n_close >= max(cfg.min_pixels, 1)))
            continue
        vals = np.where(sel, d[:, c0:c1], np.iinfo(np.int64).max)
        m = int(vals.min())
        ys, xs = np.nonzero(vals == m)
        k = np.lexsort((xs, ys))[0]            # raster order: the earliest row, then column
        bands.append(BandRecord(b, m, c0 + int(xs[k]), int(ys[k]), n_close, n_close >= max(cfg.min_pixels, 1)))
    with_pixels = [r for r in bands if r.x != NONE]
    nearest = min(with_pixels, key=lambda r: (r.min_depth, r.band)).band if with_pixels else NONE
    qx, qy = cfg.query
    inside = 0 <= qx < w and 0 <= qy < h
    qd = int(disparity[qy, qx]) if inside else 0
    qz = int(depth[qy, qx]) if inside else 0
    fr = FrameRecord(frame, int(counted.sum()), nearest, qd, qz, inside and qz > 0)
    return bands, fr
