"""The block-matcher model against cv2.StereoBM: zero mismatching pixels, borders included."""
from __future__ import annotations

import numpy as np
import pytest

from models.metrics import mismatches
from models.pairs import shared_pair_names
from models.stereobm import BMConfig, block_match, opencv_artefacts, opencv_block_match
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
    """Zero mismatching pixels, outside the pixels where the model defines a clean result and OpenCV leaves an
    artefact of its implementation (opencv_artefacts; their count is printed)."""
    model = block_match(left, right, cfg)
    ref = opencv_block_match(left, right, cfg)
    mask = opencv_artefacts(model.shape, cfg)
    ours = model
    if mask.any():
        print(f"{int(mask.sum())} pixels masked (OpenCV's artefacts: {cfg})")
        ours, ref = np.where(mask, 0, model), np.where(mask, 0, ref)
    n = mismatches(ours, ref)
    if n:
        y, x = np.argwhere(ours != ref)[0]
        pytest.fail(f"{n} mismatching pixels; first at (x={x}, y={y}): model {ours[y, x]}, OpenCV {ref[y, x]}")
    # The comparison means something only if the map has valid pixels of several values.
    return model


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


# minDisparity, the left-right check and the normalized prefilter. OpenCV's left-right check is compared with
# caps up to 31 and blocks up to 21 only: beyond them OpenCV's matcher writes its winning costs as 32-bit
# values into the 16-bit cost image that the check reads (stereobm.cpp's int path), so the check sees costs
# that are not the pixels'. The model keeps the documented semantics there.
FEATURES = [
    BMConfig(ndisp=16, block=5, min_disp=-8),
    BMConfig(ndisp=32, block=9, min_disp=-40, texture=0),
    BMConfig(ndisp=16, block=7, min_disp=5, uniqueness=0),
    BMConfig(ndisp=48, block=11, min_disp=20, cap=15),
    BMConfig(ndisp=16, block=5, lr_max_diff=0),
    BMConfig(ndisp=32, block=9, lr_max_diff=1, cap=31),
    BMConfig(ndisp=16, block=15, lr_max_diff=3, min_disp=-6, texture=0, uniqueness=0),
    BMConfig(ndisp=32, block=21, lr_max_diff=1, min_disp=10, cap=20),
    # minDisparity below -2 NDISP: the claims land up to -minD columns right of the first checked one
    BMConfig(ndisp=16, block=5, lr_max_diff=0, min_disp=-40, texture=0),
    BMConfig(ndisp=16, block=5, prefilter="normalized", prefilter_size=5),
    BMConfig(ndisp=32, block=9, prefilter="normalized", prefilter_size=9, cap=63, texture=100),
    BMConfig(ndisp=16, block=7, prefilter="normalized", prefilter_size=21, cap=1, uniqueness=0),
    BMConfig(ndisp=32, block=11, prefilter="normalized", prefilter_size=13, lr_max_diff=1, min_disp=-3),
]


def _fid(c: BMConfig) -> str:
    return (f"{c.prefilter}{c.prefilter_size if c.prefilter == 'normalized' else ''}-nd{c.ndisp}-bs{c.block}"
            f"-min{c.min_disp}-lr{c.lr_max_diff}-cap{c.cap}")


@pytest.mark.parametrize("cfg", FEATURES, ids=[_fid(c) for c in FEATURES])
@pytest.mark.parametrize("size", [(140, 60), (97, 41)], ids=["140x60", "97x41-odd"])
def test_min_disparity_lr_check_normalized_prefilter(cfg, size):
    seed = 2000 + cfg.ndisp + cfg.block + size[0] + cfg.min_disp
    print(f"seed={seed}")
    pair = random_dot_pair(*size, max_disp=15, seed=seed, dot_levels=64)
    left = np.roll(pair.left, cfg.min_disp, axis=1)      # true disparities inside the searched range
    out = _compare(left, pair.right, cfg)
    lo, hi = cfg.valid_columns(size[0])
    assert (out[:, :lo] == cfg.invalid).all() and (out[:, hi:] == cfg.invalid).all()
    assert (out != cfg.invalid).mean() > 0.05, "almost no valid pixels: the comparison would prove little"


def test_the_lr_check_removes_pixels():
    """Occlusions: the check must invalidate some pixels that are valid without it."""
    pair = random_dot_pair(160, 60, max_disp=15, seed=5, n_rects=6, dot_levels=64)
    off = block_match(pair.left, pair.right, BMConfig(ndisp=16, block=7, uniqueness=0))
    on = _compare(pair.left, pair.right, BMConfig(ndisp=16, block=7, uniqueness=0, lr_max_diff=0))
    removed = (off != -16) & (on == -16)
    assert removed.sum() > 10 and ((on != -16) <= (off != -16)).all()


def test_a_frame_without_valid_pixels_is_all_invalid():
    """OpenCV leaves such an output unwritten; the model defines it invalid."""
    pair = random_dot_pair(60, 30, max_disp=15, seed=3)
    cfg = BMConfig(ndisp=48, block=9, min_disp=10)
    assert (block_match(pair.left, pair.right, cfg) == cfg.invalid).all()
    assert opencv_artefacts((30, 60), cfg).all()


@pytest.mark.parametrize("name", shared_pair_names() or ["<none>"])
def test_shared_pairs_min_disparity_lr_normalized(name):
    require_shared()
    from models.pairs import shared_pair

    pair = shared_pair(name)
    nd = int(np.ceil(pair.meta.get("suggested_num_disparities", 64) / 16) * 16)
    for cfg in (BMConfig(ndisp=nd, block=9, lr_max_diff=1), BMConfig(ndisp=nd, block=9, min_disp=-16),
                BMConfig(ndisp=max(16, nd - 16), block=7, min_disp=8, lr_max_diff=0),
                BMConfig(ndisp=nd, block=9, prefilter="normalized", prefilter_size=9),
                BMConfig(ndisp=nd, block=15, prefilter="normalized", prefilter_size=21, lr_max_diff=2)):
        out = _compare(pair.left, pair.right, cfg)
        assert (out != cfg.invalid).mean() > 0.05, f"almost no valid pixels with {cfg}"


@pytest.mark.parametrize("sp", [(50, 16), (200, 32), (1000, 0)], ids=["50-16", "200-32", "1000-0"])
@pytest.mark.parametrize("cfg", [BMConfig(ndisp=32, block=9), BMConfig(ndisp=16, block=7, min_disp=-4, lr_max_diff=1)],
                         ids=["nd32-bs9", "nd16-bs7-min-4-lr1"])
def test_speckle_post_step_equals_opencv(cfg, sp):
    """The software post-step (filterSpeckles on the model's output) equals cv2.StereoBM with its speckle filter on."""
    from models.speckle import Speckle, filter_speckles, opencv_with_speckles

    pair = random_dot_pair(200, 90, max_disp=15, seed=11, n_rects=8, dot_levels=64)
    s = Speckle(*sp)
    ours = filter_speckles(block_match(pair.left, pair.right, cfg), cfg, s)
    ref = opencv_with_speckles(pair.left, pair.right, cfg, s)
    assert mismatches(ours, ref) == 0
    removed = (block_match(pair.left, pair.right, cfg) != cfg.invalid) & (ours == cfg.invalid)
    assert removed.any(), "the filter removed nothing: the comparison would prove little"


def test_speckle_settings_are_checked():
    from models.speckle import Speckle

    assert Speckle.parse("100, 32") == Speckle(100, 32)
    for bad in ("100", "a,b", "0,3", "5,-1", "1,2,3"):
        with pytest.raises(ValueError):
            Speckle.parse(bad)
