"""The vectorised model against a deliberately naive per-pixel loop written from the specification."""
from __future__ import annotations

import numpy as np
import pytest

from models.stereobm import BMConfig, block_match
from models.synthetic import random_dot_pair


def naive_prefilter(img, cfg):
    h, w = img.shape
    p = [[int(v) for v in row] for row in img]
    if cfg.prefilter == "none":
        return p
    cap = cfg.cap
    out = [[cap] * w for _ in range(h)]
    for y in range(h):
        if h % 2 == 1 and y == h - 1:
            continue
        ym = 1 if y == 0 else y - 1
        yp = h - 2 if y == h - 1 else y + 1
        for x in range(1, w - 1):
            g = (p[ym][x + 1] - p[ym][x - 1]) + 2 * (p[y][x + 1] - p[y][x - 1]) + (p[yp][x + 1] - p[yp][x - 1])
            out[y][x] = min(max(g, -cap), cap) + cap
    return out


def naive_block_match(left, right, cfg):
    h, w = left.shape
    r = cfg.block // 2
    lp, rp = naive_prefilter(left, cfg), naive_prefilter(right, cfg)
    out = np.full((h, w), -16, np.int16)
    for y in range(r, h - r):
        for x in range(cfg.ndisp - 1 + r, w - r):
            sad = []
            for d in range(cfg.ndisp):
                s = 0
                for i in range(-r, r + 1):
                    for j in range(-r, r + 1):
                        s += abs(lp[y + i][x + j] - rp[y + i][x + j - d])
                sad.append(s)
            best = 0
            for d in range(cfg.ndisp):
                if sad[d] <= sad[best]:
                    best = d
            c = sad[best]
            if cfg.prefilter == "xsobel":
                tex = sum(abs(lp[y + i][x + j] - cfg.cap) for i in range(-r, r + 1) for j in range(-r, r + 1))
                if tex < cfg.texture:
                    continue
            if cfg.uniqueness > 0:
                thr = c + c * cfg.uniqueness // 100
                if any(sad[d] <= thr and abs(d - best) >= 2 for d in range(cfg.ndisp)):
                    continue
            v = 16 * best
            if cfg.subpixel and 0 < best < cfg.ndisp - 1:
                p, n = sad[best - 1], sad[best + 1]
                den = p + n - 2 * c + abs(p - n)
                q = 0 if den == 0 else (abs(p - n) * 256 // den) * (1 if p >= n else -1)
                v = (best * 256 + q + 15) >> 4
            out[y, x] = v
    return out


CASES = [
    BMConfig(ndisp=8, block=5, prefilter="none", texture=0, uniqueness=0),
    BMConfig(ndisp=8, block=5, prefilter="none", uniqueness=15),
    BMConfig(ndisp=6, block=3, prefilter="none", uniqueness=0, subpixel=False),
    BMConfig(ndisp=8, block=5, prefilter="xsobel", cap=20, texture=50, uniqueness=10),
    BMConfig(ndisp=5, block=7, prefilter="xsobel", cap=63, texture=0, uniqueness=0, subpixel=False),
]


@pytest.mark.parametrize("cfg", CASES, ids=[f"{c.prefilter}-nd{c.ndisp}-bs{c.block}-uq{c.uniqueness}-sp{int(c.subpixel)}" for c in CASES])
@pytest.mark.parametrize("size", [(30, 17), (24, 12)])
def test_against_naive_loops(cfg, size):
    seed = 7 + size[0] + cfg.ndisp
    print(f"seed={seed}")
    pair = random_dot_pair(*size, max_disp=cfg.ndisp - 1, seed=seed, dot_levels=16)
    ours = block_match(pair.left, pair.right, cfg)
    ref = naive_block_match(pair.left, pair.right, cfg)
    diff = np.argwhere(ours != ref)
    assert not len(diff), f"{len(diff)} mismatches; first (y, x)={tuple(diff[0])}: {ours[tuple(diff[0])]} vs {ref[tuple(diff[0])]}"
    assert (ours >= 0).any()


def test_plain_sad_finds_a_known_shift():
    """Plain SAD on a pure horizontal shift of random dots: every valid pixel reads the shift exactly."""
    rng = np.random.default_rng(3)
    right = rng.integers(0, 256, (20, 40)).astype(np.uint8)
    left = np.roll(right, 4, axis=1)
    out = block_match(left, right, BMConfig(ndisp=8, block=5, prefilter="none", uniqueness=0, subpixel=False))
    valid = out[2:-2, 9:-2]
    assert (valid == 64).all()
