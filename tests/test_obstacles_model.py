"""The obstacle records' model (models/obstacles.py) on hand-built depth maps, and against plain loops over
its definitions on random ones (seed printed)."""
from __future__ import annotations

import numpy as np
import pytest

from models.obstacles import NONE, ObstacleConfig, band_edges, records, too_close


def test_bands_split_the_width_evenly():
    assert band_edges(16, 4).tolist() == [0, 4, 8, 12, 16]
    assert band_edges(10, 4).tolist() == [0, 2, 5, 7, 10]
    assert band_edges(3, 4).tolist() == [0, 0, 1, 2, 3]          # an empty band


def test_hand_built_frame():
    depth = np.zeros((4, 8), np.uint32)
    depth[1, 1] = 500            # band 0's nearest
    depth[3, 0] = 500            # a tie, later in raster order
    depth[2, 5] = 300            # band 2, the frame's nearest
    depth[0, 6] = 2000
    depth[1, 7] = 900
    disp = np.where(depth > 0, 160, -16).astype(np.int16)
    bands, fr = records(disp, depth, ObstacleConfig(nbands=4, near=1000, min_pixels=2, query=(5, 2)), frame=7)
    assert [(r.min_depth, r.x, r.y) for r in bands] == [(500, 1, 1), (0, NONE, NONE), (300, 5, 2), (900, 7, 1)]
    assert [r.near_count for r in bands] == [2, 0, 1, 1]
    assert [r.blocked for r in bands] == [True, False, False, False]
    assert (fr.frame, fr.counted, fr.nearest_band) == (7, 5, 2)
    assert (fr.query_disparity, fr.query_depth, fr.query_valid) == (160, 300, True)


def test_region_of_interest_and_query_outside():
    depth = np.full((6, 6), 800, np.uint32)
    depth[5, :] = 100            # the floor row, outside the region
    disp = np.full((6, 6), 32, np.int16)
    cfg = ObstacleConfig(nbands=2, near=500, roi=(0, 0, 6, 5), query=(9, 0))
    bands, fr = records(disp, depth, cfg)
    assert [r.min_depth for r in bands] == [800, 800] and not any(r.blocked for r in bands)
    assert fr.counted == 30 and not fr.query_valid and fr.query_depth == 0
    assert not too_close(depth, cfg).any()
    assert too_close(depth, ObstacleConfig(near=500)).sum() == 6


def test_no_pixel_counts():
    bands, fr = records(np.full((3, 5), -16, np.int16), np.zeros((3, 5), np.uint32), ObstacleConfig(nbands=3))
    assert fr.nearest_band == NONE and fr.counted == 0 and all(r.x == NONE for r in bands)


def loops(disp, depth, cfg):
    h, w = depth.shape
    x0, y0, x1, y1 = cfg.roi or (0, 0, w, h)
    out = []
    for b in range(cfg.nbands):
        lo, hi = b * w // cfg.nbands, (b + 1) * w // cfg.nbands
        best, pos, n = None, (NONE, NONE), 0
        for y in range(h):
            for x in range(lo, hi):
                z = int(depth[y, x])
                if z > 0 and x0 <= x < x1 and y0 <= y < y1:
                    if best is None or z < best:
                        best, pos = z, (x, y)
                    n += z < cfg.near
        out.append((best or 0, *pos, n, n >= max(cfg.min_pixels, 1)))
    return out


@pytest.mark.parametrize("seed", range(6))
def test_random_frames_against_loops(seed):
    print(f"seed={seed}")
    rng = np.random.default_rng(seed)
    h, w = int(rng.integers(1, 30)), int(rng.integers(1, 50))
    depth = rng.integers(0, 40, (h, w)).astype(np.uint32) * (rng.random((h, w)) < 0.6)
    disp = rng.integers(-16, 400, (h, w)).astype(np.int16)
    cfg = ObstacleConfig(nbands=int(rng.integers(1, 9)), near=int(rng.integers(0, 40)),
                         min_pixels=int(rng.integers(0, 5)),
                         roi=(int(rng.integers(0, w)), int(rng.integers(0, h)), w, h) if seed % 2 else None)
    bands, _ = records(disp, depth, cfg)
    assert [(r.min_depth, r.x, r.y, r.near_count, r.blocked) for r in bands] == loops(disp, depth, cfg)


def test_settings_are_checked():
    for bad in (dict(nbands=0), dict(near=-1), dict(roi=(5, 0, 2, 4))):
        with pytest.raises(ValueError):
            ObstacleConfig(**bad)
