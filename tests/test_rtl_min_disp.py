"""minDisparity in the RTL (rtl/sbm_mind_shift.v, the offset in rtl/sbm_depth.v, the borders in
rtl/sbm_input_ctrl.v and rtl/sbm_output.v) against the model, pixel for pixel, on both simulators and both
cost architectures: back-to-back frames whose minDisparity differs (0, the build's largest, values between),
with the other settings changing too, under random stalls on both sides; frames whose minDisparity leaves no
valid column; a real pair with its disparity range moved. The model is checked against OpenCV with
minDisparity in tests/test_model_opencv.py. A minDisparity above MIN_DISP_MAX is a configuration fault
(tests/test_rtl_framing.py, and the protocol fuzzer draws it)."""
from __future__ import annotations

import dataclasses

import pytest

from models.pairs import motorcycle
from models.stereobm import BMConfig
from models.synthetic import random_dot_pair

from .rtl_helpers import TEST_MIN_DISP_MAX, core_params, frame, run_frames

CFG = BMConfig(ndisp=16, block=5)


def shifted_frame(w: int, h: int, min_disp: int, seed: int, cap: int = 31, texture: int = 10,
                  uniqueness: int = 15, fb: int = 160_000):
    """A random-dot frame whose true disparities lie in minDisparity's range [min_disp, min_disp + 16)."""
    cfg = dataclasses.replace(CFG, min_disp=min_disp, cap=cap, texture=texture, uniqueness=uniqueness)
    pair = random_dot_pair(w, h, max_disp=min(cfg.max_disp, w - 1), seed=seed, dot_levels=64)
    return frame(pair, cfg, fb=fb)


def mixed_frames(seed: int):
    """Five frames: minDisparity 0, the largest, 5 (twice, so that two frames with the same minDisparity
    merge), 3; the widths leave some valid columns each; the other settings change too."""
    top = TEST_MIN_DISP_MAX
    return [
        shifted_frame(48, 12, 0, seed),
        shifted_frame(64, 11, top, seed + 1, cap=17, uniqueness=0),
        shifted_frame(64, 9, 5, seed + 2, texture=0, uniqueness=40, fb=77_777),
        shifted_frame(64, 9, 5, seed + 3, cap=63),
        shifted_frame(40, 10, 3, seed + 4, fb=1000),
    ]


@pytest.mark.parametrize("sim,cost", [
    pytest.param("verilator", "incremental", marks=pytest.mark.verilator, id="verilator-incremental"),
    pytest.param("verilator", "trees", marks=pytest.mark.verilator, id="verilator-trees"),
    pytest.param("icarus", "incremental", marks=pytest.mark.icarus, id="icarus-incremental"),
    pytest.param("icarus", "trees", marks=pytest.mark.icarus, id="icarus-trees"),
])
def test_min_disparity_changes_between_frames_under_stalls(sim, cost, tmp_path):
    run_frames(sim, core_params(CFG, incremental=cost == "incremental"), mixed_frames(seed=300), tmp_path,
               source_pause="random", sink_pause="random", seed=301)


@pytest.mark.parametrize("sim", [pytest.param("icarus", marks=pytest.mark.icarus),
                                 pytest.param("verilator", marks=pytest.mark.verilator)])
def test_min_disparity_without_a_valid_column(sim, tmp_path):
    """minDisparity pushes the first valid column to the row's end (one column left), then past it (none): the
    frames are all invalid value (minD - 1) * 16 but for that column, and the next frame is whole."""
    w = CFG.ndisp - 1 + 2 * CFG.radius + 8
    frames = [shifted_frame(w, 9, 7, seed=310), shifted_frame(w, 9, 8, seed=311), shifted_frame(w, 9, 0, seed=312)]
    assert (frames[1].expected == frames[1].invalid).all()
    assert (frames[0].expected != frames[0].invalid).any()
    run_frames(sim, core_params(CFG), frames, tmp_path, source_pause="none", sink_pause="random", seed=313)


@pytest.mark.verilator
def test_min_disparity_on_a_real_pair(tmp_path):
    """A crop of motorcycle (scikit-image's, 741 x 500), searched over 48 disparities from minDisparity 16
    (16 .. 63 px): most of its surfaces lie beyond 48 px, so this range finds 42 % of the pixels valid against
    17 % from 0. The model equals OpenCV here (outside OpenCV's spill into row H - r, columns 0 .. 15)."""
    from models.stereobm import opencv_artefacts, opencv_block_match

    pair = motorcycle().crop(200, 40, x=300, y=200)
    cfg = BMConfig(ndisp=48, block=9, min_disp=16)
    f = frame(pair, cfg)
    keep = ~opencv_artefacts(f.expected.shape, cfg)
    assert (f.expected[keep] == opencv_block_match(pair.left, pair.right, cfg)[keep]).all()
    run_frames("verilator", core_params(cfg, max_width=256, incremental=True), [f], tmp_path,
               source_pause="random", sink_pause="random", seed=320)


def negative_frame(w: int, h: int, min_disp: int, seed: int, ndisp: int = 16, block: int = 5, lr: int = -1,
                   **settings):
    """A random-dot frame whose true disparities lie in [min_disp, min_disp + ndisp) with min_disp < 0: a
    pair with disparities 0 .. ndisp - 1 whose left view is moved -min_disp columns left."""
    k = -min_disp
    cfg = dataclasses.replace(CFG, ndisp=ndisp, block=block, min_disp=min_disp, lr_max_diff=lr, **settings)
    base = random_dot_pair(w + k, h, max_disp=min(ndisp - 1, w - 1), seed=seed, dot_levels=64)
    pair = dataclasses.replace(base, left=base.left[:, k:].copy(), right=base.right[:, :w].copy(),
                               gt=base.gt[:, k:] - k)
    return frame(pair, cfg)
