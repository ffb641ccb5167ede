"""minDisparity in the RTL (rtl/sbm_mind_shift.v, the offset in rtl/sbm_depth.v, the borders in
rtl/sbm_input_ctrl.v and rtl/sbm_output.v) against the model, pixel for pixel, on both simulators and both
cost architectures: back-to-back frames whose minDisparity differs (0, the build's largest, values between),
with the other settings changing too, under random stalls on both sides; frames whose minDisparity leaves no
valid column; a real pair with its disparity range moved. The model is checked against OpenCV with
minDisparity in tests/test_model_opencv.py. A minDisparity above MIN_DISP_MAX is a configuration fault
(tests/test_rtl_framing.py, and the protocol fuzzer draws it).

A negative minDisparity (MIN_DISP_MIN < 0: the left view delayed in sbm_mind_shift, the border datapath of
sbm_cost_inc, the row's padding steps) is checked the same way: frames whose minDisparity moves between
negative, zero and positive, with and without the left-right check and its threshold changing, for each
prefilter; and a real pair whose disparities are moved below zero, against OpenCV."""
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
    """A random-dot frame whose true disparities lie in [min_disp, min_disp + ndisp) with min_disp <= 0: a
    pair with disparities 0 .. ndisp - 1 whose left view is moved -min_disp columns left."""
    assert min_disp <= 0
    k = -min_disp
    cfg = dataclasses.replace(CFG, ndisp=ndisp, block=block, min_disp=min_disp, lr_max_diff=lr, **settings)
    base = random_dot_pair(w + k, h, max_disp=min(ndisp - 1, w - 1), seed=seed, dot_levels=64)
    pair = dataclasses.replace(base, left=base.left[:, k:].copy(), right=base.right[:, :w].copy(),
                               gt=base.gt[:, k:] - k)
    return frame(pair, cfg)


def negative_frames(seed: int, lr: bool, **kw):
    """Nine frames: minDisparity -4, -20 (past NDISP: valid columns end at W + minD), 0, -16 twice (maxD = -1:
    the check's columns start at 0, whose windows clamp at the left border; the second frame merges into the
    first), -14, 5 and -31 (the build's smallest) twice (merged); with the check (lr) its threshold changes
    between them, merged frames included (and it is off in three)."""
    t = (lambda v: v) if lr else (lambda v: -1)
    mixed = [(48, 12, -4, t(1)), (48, 12, -20, t(0)), (48, 11, 0, t(2)), (48, 10, -16, t(2)),
             (48, 11, -16, t(0)), (48, 10, -14, -1), (44, 10, 5, t(3)), (40, 10, -31, t(1)), (40, 11, -31, -1)]
    out = []
    for i, (w, h, m, d) in enumerate(mixed):
        if m <= 0:
            out.append(negative_frame(w, h, m, seed + i, lr=d, **kw))
        else:
            cfg = dataclasses.replace(CFG, min_disp=m, lr_max_diff=d, **kw)
            out.append(frame(random_dot_pair(w, h, max_disp=m + 8, seed=seed + i, dot_levels=64), cfg))
    return out


# (block, prefilter, the left-right check built in and on): the build has minDisparity -31 .. 16
NEGATIVE_CASES = {
    "xsobel-block5-lr": (5, "xsobel", True),
    "xsobel-block5": (5, "xsobel", False),
    "xsobel-block9-lr": (9, "xsobel", True),
    "none-block9-lr": (9, "none", True),
    "normalized7-block5-lr": (5, "normalized", True),
}


# make test runs block 5 under Verilator (xsobel with and without the check, the normalized prefilter) and
# xsobel with the check under Icarus; the rest is the full tier (each case is a build of its own)
NEGATIVE_DEFAULT = {"icarus": {"xsobel-block5-lr"},
                    "verilator": {"xsobel-block5-lr", "xsobel-block5", "normalized7-block5-lr"}}


@pytest.mark.parametrize("sim,block,prefilter,lr", [
    pytest.param(sim, *case, id=f"{name}-{sim}",
                 marks=[getattr(pytest.mark, sim)] + ([] if name in NEGATIVE_DEFAULT[sim] else [pytest.mark.full]))
    for name, case in NEGATIVE_CASES.items() for sim in ("icarus", "verilator")])
def test_negative_min_disparity_between_frames_under_stalls(sim, block, prefilter, lr, tmp_path):
    kw = dict(block=block, prefilter=prefilter, prefilter_size=7)
    frames = negative_frames(seed=330 + block, lr=lr, **kw)
    assert all((f.expected != f.invalid).any() for f in frames)
    params = core_params(dataclasses.replace(CFG, min_disp=-31, **kw), incremental=True)
    if lr:
        params["LR_CHECK"] = 1
    run_frames(sim, params, frames, tmp_path, source_pause="random", sink_pause="random", seed=340 + block)


@pytest.mark.full
@pytest.mark.verilator
def test_negative_min_disparity_on_a_real_pair(tmp_path):
    """A crop of motorcycle (200 x 40) whose left view is taken 40 columns further right: its disparities,
    16 .. 63 px in the crop of the test above, become -24 .. 23 px, searched from minDisparity -24 over 48
    disparities, with the left-right check (disp12MaxDiff 1). The model equals OpenCV on every pixel."""
    from models.stereobm import opencv_block_match

    base = motorcycle()
    left, right = base.crop(200, 40, x=340, y=200), base.crop(200, 40, x=300, y=200)
    pair = dataclasses.replace(right, left=left.left, gt=None, mask=None, left_rgb=None)
    cfg = BMConfig(ndisp=48, block=9, min_disp=-24, lr_max_diff=1)
    f = frame(pair, cfg)
    assert (f.expected == opencv_block_match(pair.left, pair.right, cfg)).all()
    assert (f.expected != f.invalid).mean() > 0.2
    params = {**core_params(cfg, max_width=256, incremental=True), "LR_CHECK": 1}
    run_frames("verilator", params, [f], tmp_path, source_pause="random", sink_pause="random", seed=350)
