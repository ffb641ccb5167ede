"""The normalized-response prefilter in the RTL (PREFILTER = 2: rtl/sbm_prefilter_norm.v, and the datapath
position that sbm_input_ctrl keeps PREFILTER_SIZE / 2 rows and columns behind the input) against the model,
pixel for pixel, on both simulators and both cost architectures: back-to-back frames whose sizes, caps and
minDisparity differ (frames that merge and frames that flush), under random stalls on both sides; the smallest
frame the core takes (PREFILTER_SIZE rows and columns); the smallest and largest sizes; a real pair, where the
model also equals OpenCV. The model is checked against OpenCV's normalized prefilter in
tests/test_model_opencv.py; frames smaller than PREFILTER_SIZE are configuration faults (the protocol fuzzer's
normalized build draws them, tests/test_rtl_fuzz.py)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from models.pairs import motorcycle
from models.stereobm import BMConfig, opencv_block_match
from models.synthetic import random_dot_pair

from .rtl_helpers import SIMS_ICARUS_FULL, core_params, frame, run_frames

CFG = BMConfig(ndisp=16, block=5, prefilter="normalized", prefilter_size=9)


def dot_frame(cfg: BMConfig, w: int, h: int, seed: int, **settings):
    cfg = dataclasses.replace(cfg, **settings)
    pair = random_dot_pair(w, h, max_disp=min(cfg.max_disp, w - 1), seed=seed, dot_levels=64)
    return frame(pair, cfg)


def mixed_frames(cfg: BMConfig, seed: int):
    """Six frames: two of one width (they merge), another width (a flush between), one with every pixel
    below the texture threshold, one with minDisparity (a flush), then one at the smallest size the core
    takes; the cap, texture and uniqueness change from frame to frame."""
    size = max(cfg.block + 1, cfg.prefilter_size)
    return [
        dot_frame(cfg, 48, 21, seed, cap=31),
        dot_frame(cfg, 48, 19, seed + 1, cap=9, uniqueness=0),
        dot_frame(cfg, 40, 22, seed + 2, cap=63, texture=0, uniqueness=200),
        dot_frame(cfg, 40, 20, seed + 5, cap=40, texture=61440),    # every pixel below the texture threshold
        dot_frame(cfg, 48, 20, seed + 3, cap=17, min_disp=5),
        dot_frame(cfg, max(size, cfg.ndisp + 2 * cfg.radius + 2), size, seed + 4, cap=1),
    ]


@pytest.mark.parametrize("sim,cost", [
    pytest.param("verilator", "incremental", marks=pytest.mark.verilator, id="verilator-incremental"),
    pytest.param("verilator", "trees", marks=pytest.mark.verilator, id="verilator-trees"),
    pytest.param("icarus", "incremental", marks=pytest.mark.icarus, id="icarus-incremental"),
    pytest.param("icarus", "trees", marks=[pytest.mark.icarus, pytest.mark.full], id="icarus-trees"),
])
def test_normalized_prefilter_frames_under_stalls(sim, cost, tmp_path):
    run_frames(sim, core_params(CFG, incremental=cost == "incremental"), mixed_frames(CFG, seed=500), tmp_path,
               source_pause="random", sink_pause="random", seed=501)


@pytest.mark.parametrize("size,block", [(5, 9), (21, 3)], ids=["size5-block9", "size21-block3"])
@pytest.mark.parametrize("sim", SIMS_ICARUS_FULL)
def test_normalized_prefilter_sizes(sim, size, block, tmp_path):
    """The smallest size beside a large block, the largest beside the smallest block: the prefilter's reach
    then exceeds the window's, and the smallest frame is the prefilter's size (21 x 21). Icarus repeats the
    Verilator cases in the full tier."""
    cfg = dataclasses.replace(CFG, prefilter_size=size, block=block)
    frames = [dot_frame(cfg, 44, 23, 600, cap=31), dot_frame(cfg, 44, 21, 601, cap=40),
              dot_frame(cfg, max(size, 32), max(size, block + 1), 602, cap=17)]
    run_frames(sim, core_params(cfg, incremental=True), frames, tmp_path, source_pause="random", seed=603)


@pytest.mark.full
@pytest.mark.verilator
def test_normalized_prefilter_on_a_real_pair(tmp_path):
    """A motorcycle crop at NDISP 48: the RTL equals the model, which equals OpenCV there."""
    pair = motorcycle().crop(240, 64, x=300, y=200)
    cfg = dataclasses.replace(CFG, ndisp=48, block=9, prefilter_size=9)
    spec = frame(pair, cfg)
    assert np.array_equal(spec.expected, opencv_block_match(pair.left, pair.right, cfg))
    assert (spec.expected != cfg.invalid).mean() > 0.2, "the crop has too few valid pixels to test anything"
    run_frames("verilator", core_params(cfg, max_width=256, incremental=True), [spec], tmp_path,
               sink_pause="random", seed=700, mode="stream")
