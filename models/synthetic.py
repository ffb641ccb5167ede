"""Seeded random-dot stereo pairs with known, piecewise-constant disparity."""
from __future__ import annotations

import numpy as np

from .images import StereoPair


def random_dot_pair(
    width: int,
    height: int,
    max_disp: int,
    seed: int,
    n_rects: int = 3,
    dot_levels: int = 256,
) -> StereoPair:
    """A pair whose left view is the right view shifted by a known integer disparity per pixel.

    Background disparity and ``n_rects`` rectangles (nearer = larger disparity) are drawn from ``seed``;
    ``left(x, y) = right(x - d(x, y), y)`` wherever ``x - d >= 0`` (elsewhere random dots). The ground
    truth is exact by construction (occlusion edges aside, where block matching is ambiguous anyway).
    """
    if max_disp < 1 or max_disp >= width:
        raise ValueError(f"max_disp must be in 1..width-1, got {max_disp} for width {width}")
    rng = np.random.default_rng(seed)
    step = 256 // dot_levels
    right = (rng.integers(0, dot_levels, size=(height, width)) * step).astype(np.uint8)
    disp = np.full((height, width), int(rng.integers(0, max(1, max_disp // 3) + 1)), dtype=np.int64)
    for _ in range(n_rects):
        w = int(rng.integers(max(2, width // 8), max(3, width // 2)))
        h = int(rng.integers(max(2, height // 8), max(3, height // 2)))
        x0 = int(rng.integers(0, max(1, width - w)))
        y0 = int(rng.integers(0, max(1, height - h)))
        disp[y0 : y0 + h, x0 : x0 + w] = int(rng.integers(disp.min(), max_disp + 1))
    xs = np.arange(width)[None, :] - disp
    filler = (rng.integers(0, dot_levels, size=(height, width)) * step).astype(np.uint8)
    rows = np.arange(height)[:, None]
    left = np.where(xs >= 0, right[rows, np.clip(xs, 0, None)], filler).astype(np.uint8)
    meta = {"name": f"random_dot_{width}x{height}_d{max_disp}_s{seed}", "seed": seed}
    return StereoPair(meta["name"], left, right, disp.astype(np.float64), None, meta)
