"""The block-matcher model against cv2.StereoBM: zero mismatching pixels, borders included."""
from __future__ import annotations

import numpy as np
import pytest

from models.metrics import mismatches
from models.pairs import shared_pair_names
from models.stereobm import BMConfig, block_match, opencv_block_match
from models.synthetic import random_dot_pair

from .conftest import require_shared

SWEEP = [
    BMConfig(ndisp=16, block=5, cap=31, texture=10, uniqueness=15),
    BMConfig(ndisp=32, block=7, cap=15, texture=0, uniqueness=0),
    BMConfig(ndisp=64, block=9, cap=31, texture=10, uniqueness=15),
    BMConfig(ndisp=48, block=15, cap=63, texture=200, uniqueness=40),
    BMConfig(ndisp=128, block=21, cap=1, texture=5, uniqueness=5),
    BMConfig(ndisp=80, block=11, cap=45, texture=0, uniqueness=100),
]


def _ids(cfgs):
    return [f"nd{c.ndisp}-bs{c.block}-cap{c.cap}-tex{c.texture}-uq{c.uniqueness}" for c in cfgs]


def _compare(left, right, cfg):
    ours = block_match(left, right, cfg)
    ref = opencv_block_match(left, right, cfg)
    n = mismatches(ours, ref)
    if n:
        y, x = np.argwhere(ours != ref)[0]
        pytest.fail(f"{n} mismatching pixels; first at (x={x}, y={y}): model {ours[y, x]}, OpenCV {ref[y, x]}")
    # The comparison means something only if the map has valid pixels of several values.
    return ours


@pytest.mark.parametrize("cfg", SWEEP, ids=_ids(SWEEP))
@pytest.mark.parametrize("size", [(160, 120), (203, 97)], ids=["160x120", "203x97-odd"])
def test_synthetic(cfg, size):
    seed = 1000 + cfg.ndisp + cfg.block + size[0]
    print(f"seed={seed}")
    pair = random_dot_pair(*size, max_disp=min(cfg.ndisp - 1, size[0] // 4), seed=seed)
    if cfg.block >= min(size):
        pytest.skip("block larger than the frame")
    _compare(pair.left, pair.right, cfg)


def test_flat_and_constant_images():
    """Texture-less input: every pixel must be invalid in both."""
    flat = np.full((64, 96), 77, np.uint8)
    cfg = BMConfig(ndisp=16, block=9)
    out = _compare(flat, flat, cfg)
    assert (out == -16).all()


@pytest.mark.parametrize("name", shared_pair_names() or ["<none>"])
def test_shared_pairs(name):
    require_shared()
    from models.pairs import shared_pair

    pair = shared_pair(name)
    nd = int(np.ceil(pair.meta.get("suggested_num_disparities", 64) / 16) * 16)
    cfgs = [BMConfig(ndisp=nd, block=9), BMConfig(ndisp=64, block=15, cap=20, texture=30, uniqueness=0),
            BMConfig(ndisp=16, block=5, texture=0, uniqueness=25)]
    for cfg in cfgs:
        out = _compare(pair.left, pair.right, cfg)
        assert (out >= 0).mean() > 0.05, "almost no valid pixels: the comparison would prove little"
    # An odd height (the XSOBEL last-row quirk).
    h = pair.height - (1 - pair.height % 2)
    _compare(pair.left[:h], pair.right[:h], BMConfig(ndisp=32, block=7))
