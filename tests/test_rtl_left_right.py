"""OpenCV's left-right check in the core (LR_CHECK = 1: rtl/sbm_lr_check.v after the decision, the border
centres the check reads from rtl/sbm_cost_inc.v's borders and the row's steps past its width in
rtl/sbm_input_ctrl.v) against the model, pixel for pixel, on both simulators: back-to-back frames whose
disp12MaxDiff changes (0, 1, 3, 255, off) with minDisparity and the other settings changing too, frames that
merge and frames that do not, under random stalls on both sides; and a crop of a real pair against OpenCV
itself. The model's check is tested against OpenCV in tests/test_model_opencv.py, the check alone in
tests/test_rtl_lr_check.py. A build without the check refuses a frame that asks for it
(tests/test_rtl_framing.py)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from models.pairs import motorcycle
from models.stereobm import BMConfig, block_match, decided_centres
from models.synthetic import random_dot_pair

from .conftest import require_shared
from .rtl_helpers import TEST_MIN_DISP_MAX, core_params, frame, icarus_subset_cases, run_frames, unit_seed


def lr_params(cfg: BMConfig, max_width: int = 128) -> dict:
    """A build with the left-right check (the incremental cost: the check needs its borders)."""
    return {**core_params(cfg, max_width=max_width, incremental=True), "LR_CHECK": 1}


def lr_frame(w: int, h: int, cfg: BMConfig, seed: int, **settings):
    """A random-dot frame with occluding rectangles whose disparities lie in the frame's range."""
    c = dataclasses.replace(cfg, **settings)
    pair = random_dot_pair(w, h, max_disp=min(c.max_disp, w - 1), seed=seed, n_rects=4, dot_levels=64)
    return frame(pair, c)


def frame_cfg(f, cfg: BMConfig) -> BMConfig:
    """The model's configuration of a frame (its settings on the build's)."""
    return dataclasses.replace(cfg, min_disp=f.min_disp, cap=f.cap, texture=f.texture, uniqueness=f.uniqueness,
                               lr_max_diff=f.lr_max_diff)


def check_inputs(frames, cfg: BMConfig) -> np.ndarray:
    """The centres the check takes in, in stream order, as the model decides them: every centre of its
    columns (border ones included) with a valid disparity, relative to minDisparity, and its cost as int16."""
    rows = []
    for f in frames:
        c = frame_cfg(f, cfg)
        disp, cost, _ = decided_centres(f.left, f.right, c)
        ok = disp != c.invalid
        rel = disp.astype(np.int64) - 16 * c.min_disp
        rows.append(np.stack([rel[ok], cost[ok].astype(np.int16).astype(np.int64) & 0xFFFF], axis=1))
    return np.concatenate(rows) if rows else np.empty((0, 2), np.int64)


def checked_pixels(f, cfg: BMConfig) -> int:
    """Pixels the check invalidates in a frame (the model with and without it)."""
    off = block_match(f.left, f.right, dataclasses.replace(frame_cfg(f, cfg), lr_max_diff=-1))
    return int((off != f.expected).sum())


# (block, ndisp, minDisparity of the frames, prefilter and its size): the cost's lead over the left view is
# BLOCK/2 - 1 columns (0 for block 3); a row's steps past its width BLOCK/2, or the normalized prefilter's
# look-ahead when larger (size 7 at block 5); the largest minDisparity of the tests' builds is TEST_MIN_DISP_MAX
CASES = {
    "block5": (5, 16, [0, 0, 4, 4, 0], "xsobel", 9),
    "block3": (3, 16, [2, 2, 0, 0, 7], "xsobel", 9),
    "block9": (9, 16, [TEST_MIN_DISP_MAX, TEST_MIN_DISP_MAX, 1, 1, 0], "xsobel", 9),
    "block7-nd24": (7, 24, [0, 0, 3, 3, 9], "xsobel", 9),
    "normalized9-block9": (9, 16, [0, 0, 5, 5, 2], "normalized", 9),
    "normalized7-block5": (5, 16, [3, 3, 0, 0, 1], "normalized", 7),
    "none-block5": (5, 16, [0, 0, 2, 2, 6], "none", 9),
}


def mixed_lr_frames(block: int, ndisp: int, minds: list[int], seed: int, prefilter: str = "xsobel",
                    size: int = 9):
    """Five frames: disp12MaxDiff 1, 0, 3, off, 255; pairs of equal size and minDisparity merge."""
    cfg = BMConfig(ndisp=ndisp, block=block, prefilter=prefilter, prefilter_size=size)
    sizes = [(80, 14), (80, 14), (96, 12), (96, 12), (72, 13)]
    lrs = [1, 0, 3, -1, 255]
    extra = [{}, {"uniqueness": 0}, {"texture": 0}, {"cap": 17}, {"uniqueness": 30}]
    return [lr_frame(w, h, cfg, seed + i, min_disp=m, lr_max_diff=lr, **x)
            for i, ((w, h), m, lr, x) in enumerate(zip(sizes, minds, lrs, extra, strict=True))], cfg


# every case under Verilator in make test; under Icarus block 5 (xsobel), the others in the full tier (the
# normalized prefilter with the check under Icarus: tests/test_rtl_min_disp.py's negative cases in the full tier)
ICARUS_DEFAULT = {"block5"}


@pytest.mark.parametrize("sim,case", icarus_subset_cases({c: (c,) for c in CASES}, ICARUS_DEFAULT))
def test_left_right_check_between_frames_under_stalls(sim, case, tmp_path):
    block, ndisp, minds, prefilter, size = CASES[case]
    seed = unit_seed() + 400 + 10 * list(CASES).index(case)
    frames, cfg = mixed_lr_frames(block, ndisp, minds, seed, prefilter, size)
    # the check invalidates pixels in the frames that have it on (else the test would not see it work)
    assert sum(checked_pixels(f, cfg) for f in frames[:3]) > 0
    probe = tmp_path / "check_inputs.npy"
    run_frames(sim, lr_params(cfg), frames, tmp_path, source_pause="random", sink_pause="random", seed=seed,
               env={"SBM_LR_PROBE": str(probe)})
    # the border centres, which no output pixel shows but whose claims the check reads, centre for centre
    want, got = check_inputs(frames, cfg), np.load(probe)
    assert len(got) == len(want), f"{len(got)} centres taken in by the check, the model's {len(want)}"
    bad = np.nonzero((got != want).any(axis=1))[0]
    assert not len(bad), f"{len(bad)} centres differ, the first at {bad[0]}: RTL {got[bad[0]]}, model {want[bad[0]]}"


@pytest.mark.verilator
def test_left_right_check_on_a_real_pair(tmp_path):
    """A crop of motorcycle with disp12MaxDiff 1: the model equals OpenCV's StereoBM there, and the RTL the
    model, on every pixel (the occluded edges of the motorcycle are what the check removes)."""
    from models.stereobm import opencv_artefacts, opencv_block_match

    pair = motorcycle().crop(160, 48, x=300, y=200)
    cfg = BMConfig(ndisp=48, block=9, min_disp=16, lr_max_diff=1)
    f = frame(pair, cfg)
    keep = ~opencv_artefacts(f.expected.shape, cfg)   # OpenCV's spill into row H - r (minDisparity > 0)
    assert np.array_equal(f.expected[keep], opencv_block_match(pair.left, pair.right, cfg)[keep])
    assert checked_pixels(f, cfg) > 0
    run_frames("verilator", lr_params(cfg, max_width=256), [f], tmp_path,
               source_pause="random", sink_pause="random", seed=unit_seed() + 450)


@pytest.mark.slow
@pytest.mark.verilator
@pytest.mark.full
@pytest.mark.parametrize("name,ndisp,block", [("venus", 32, 9), ("cones", 64, 9)])
def test_left_right_check_on_a_full_size_shared_pair(name, ndisp, block, tmp_path):
    """A full-size real pair with disp12MaxDiff 1 through the stream harness (no Python per clock), bit-exact
    with the model, which is bit-exact with OpenCV (full tier: venus, and cones with configuration A's NDISP
    and block; make test's real pair with the check is test_left_right_check_on_a_real_pair's crop)."""
    from models.pairs import shared_pair
    from models.stereobm import opencv_block_match

    require_shared()
    pair = shared_pair(name)
    cfg = BMConfig(ndisp=ndisp, block=block, lr_max_diff=1)
    f = frame(pair, cfg)
    assert np.array_equal(f.expected, opencv_block_match(pair.left, pair.right, cfg))
    assert checked_pixels(f, cfg) > 0
    stats = run_frames("verilator", lr_params(cfg, max_width=512), [f], tmp_path, mode="stream")
    assert stats["pixels"] == pair.width * pair.height
