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


# ---- minDisparity, the left-right check and the normalized prefilter, as loops over the specification
# (../shared/docs/stereobm-semantics.md) and OpenCV's window reads: a window column c of the left view is
# clamped to the frame, the right view's is clamp(c - maxD, 0, W - ndisp) + maxD - D.

def naive_normalized(img, size, cap):
    h, w = img.shape
    p = [[int(v) for v in row] for row in img]

    def at(y, x):
        return p[min(max(y, 0), h - 1)][min(max(x, 0), w - 1)]

    sg0 = size * size // 8
    ss = (1024 + sg0) // (2 * sg0)
    sg = sg0 * ss
    k = size // 2
    out = [[0] * w for _ in range(h)]
    for y in range(h):
        for x in range(w):
            box = sum(at(y + i, x + j) for i in range(-k, k + 1) for j in range(-k, k + 1))
            st = 4 * at(y, x) + at(y, x - 1) + at(y, x + 1) + at(y - 1, x) + at(y + 1, x)
            val = (st * sg - box * ss) >> 10
            out[y][x] = min(max(val, -cap), cap) + cap
    return out


def naive_full(left, right, cfg):
    """Every pixel OpenCV computes: {(y, x): (disparity, winning cost)}, for x in [max(maxD, 0), W + min(minD, 0))."""
    h, w = left.shape
    r, nd, mind = cfg.block // 2, cfg.ndisp, cfg.min_disp
    maxd = mind + nd - 1
    pf = (lambda im: naive_normalized(im, cfg.prefilter_size, cfg.cap)) if cfg.prefilter == "normalized" else \
        (lambda im: naive_prefilter(im, cfg))
    lp, rp = pf(left), pf(right)
    inv = (mind - 1) * 16
    res = {}
    for y in range(r, h - r):
        for x in range(max(maxd, 0), w + min(mind, 0)):
            sad = []
            for D in range(mind, maxd + 1):
                s = 0
                for i in range(-r, r + 1):
                    for j in range(-r, r + 1):
                        c = x + j
                        lc = min(max(c, 0), w - 1)
                        rc = min(max(c - maxd, 0), w - nd) + maxd - D
                        s += abs(lp[y + i][lc] - rp[y + i][rc])
                sad.append(s)
            best = 0
            for k in range(nd):
                if sad[k] <= sad[best]:
                    best = k
            c = sad[best]
            ok = True
            if cfg.prefilter != "none":
                tex = sum(abs(lp[y + i][min(max(x + j, 0), w - 1)] - cfg.cap)
                          for i in range(-r, r + 1) for j in range(-r, r + 1))
                ok = tex >= cfg.texture
            if ok and cfg.uniqueness > 0:
                thr = c + c * cfg.uniqueness // 100
                ok = not any(sad[k] <= thr and abs(k - best) >= 2 for k in range(nd))
            v = 16 * (mind + best)
            if 0 < best < nd - 1:
                p, n = sad[best - 1], sad[best + 1]
                den = p + n - 2 * c + abs(p - n)
                q = 0 if den == 0 else (abs(p - n) * 256 // den) * (1 if p >= n else -1)
                v = ((mind + best) * 256 + q + 15) >> 4
            res[(y, x)] = (v if ok else inv, c)
    return res


def naive_lr(res, h, w, cfg):
    inv = (cfg.min_disp - 1) * 16
    out = dict(res)
    lo, hi = max(cfg.min_disp + cfg.ndisp, 0), w + min(cfg.min_disp, 0)
    for y in range(h):
        claim, cost = {}, {}
        for x in range(lo, hi):
            if (y, x) not in res or res[(y, x)][0] == inv:
                continue
            d, c = res[(y, x)]
            x2 = x - ((d + 8) >> 4)
            if cost.get(x2, 1 << 40) > c:
                cost[x2], claim[x2] = c, d
        for x in range(lo, hi):
            if (y, x) not in res or res[(y, x)][0] == inv:
                continue
            d = res[(y, x)][0]
            ts = (x - (d >> 4), x - ((d + 15) >> 4))
            if all(0 <= t < w and t in claim and abs(claim[t] - d) > 16 * cfg.lr_max_diff for t in ts):
                out[(y, x)] = (inv, res[(y, x)][1])
    return out


def naive_block_match_full(left, right, cfg):
    h, w = left.shape
    r = cfg.block // 2
    res = naive_full(left, right, cfg)
    if cfg.lr_max_diff >= 0:
        res = naive_lr(res, h, w, cfg)
    inv = (cfg.min_disp - 1) * 16
    out = np.full((h, w), inv, np.int16)
    lo, hi = max(0, cfg.min_disp + cfg.ndisp - 1) + r, min(w - r, w + min(cfg.min_disp, 0))
    for (y, x), (v, _) in res.items():
        if lo <= x < hi:
            out[y, x] = v
    return out


FEATURE_CASES = [
    BMConfig(ndisp=6, block=5, min_disp=-3, uniqueness=0),
    BMConfig(ndisp=5, block=3, min_disp=4, cap=20, texture=30),
    BMConfig(ndisp=6, block=5, min_disp=-9, texture=0, uniqueness=10),
    BMConfig(ndisp=6, block=5, lr_max_diff=0, uniqueness=0),
    BMConfig(ndisp=7, block=3, lr_max_diff=1, min_disp=-2, texture=0),
    BMConfig(ndisp=3, block=3, lr_max_diff=0, min_disp=-12, texture=0, uniqueness=0),
    BMConfig(ndisp=6, block=5, prefilter="normalized", prefilter_size=5, uniqueness=0),
    BMConfig(ndisp=5, block=5, prefilter="normalized", prefilter_size=7, cap=9, lr_max_diff=0, min_disp=2),
]


@pytest.mark.parametrize("cfg", FEATURE_CASES, ids=[f"{c.prefilter}-nd{c.ndisp}-min{c.min_disp}-lr{c.lr_max_diff}"
                                                    for c in FEATURE_CASES])
def test_min_disparity_lr_normalized_against_naive_loops(cfg):
    seed = 31 + cfg.ndisp + cfg.min_disp
    print(f"seed={seed}")
    pair = random_dot_pair(26, 11, max_disp=5, seed=seed, dot_levels=16)
    left = np.roll(pair.left, cfg.min_disp, axis=1)
    ours = block_match(left, pair.right, cfg)
    ref = naive_block_match_full(left, pair.right, cfg)
    diff = np.argwhere(ours != ref)
    assert not len(diff), f"{len(diff)} mismatches; first (y, x)={tuple(diff[0])}: {ours[tuple(diff[0])]} vs {ref[tuple(diff[0])]}"
    assert (ours != cfg.invalid).any()
