"""The RTL against the model, pixel for pixel, on both simulators: parameter sweep, stalls on both sides,
back-to-back frames of different sizes and run-time settings, both prefilters, real pairs."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from models.pairs import StereoPair, motorcycle
from models.stereobm import BMConfig, block_match
from models.synthetic import random_dot_pair

from .conftest import require_shared
from .rtl_helpers import (
    SIMS,
    SIMS_ICARUS_FULL,
    SIMS_VERILATOR_FULL,
    core_params,
    frame,
    icarus_subset_cases,
    run_frames,
)

# f x B values: typical, tiny (depths round to 0 and 1), the largest (saturates), odd ones
DEPTH_FB = [160_000, 3, 2**24 - 1, 77_777, 1000]


def synthetic_frames(cfg: BMConfig, sizes, seed: int, settings=None):
    """Random-dot frames of the given (w, h), with per-frame (cap, texture, uniqueness) changes."""
    settings = settings or [(cfg.cap, cfg.texture, cfg.uniqueness)] * len(sizes)
    frames = []
    for i, ((w, h), (cap, tex, uq)) in enumerate(zip(sizes, settings, strict=True)):
        c = BMConfig(cfg.ndisp, cfg.block, cfg.prefilter, cap, tex, uq, cfg.subpixel)
        pair = random_dot_pair(w, h, max_disp=min(cfg.ndisp - 1, w - 1), seed=seed + i, dot_levels=64)
        frames.append(frame(pair, c, fb=DEPTH_FB[(seed + i) % len(DEPTH_FB)]))
    return frames


def sweep_width(cfg: BMConfig) -> int:
    """A width that is not a power of two and leaves about 24 valid columns."""
    return cfg.ndisp - 1 + 2 * cfg.radius + 25


# (ndisp, block) per simulator. Every case of the 3 x 3 sweep runs under Verilator in the full tier, the
# affordable part under Icarus too (an event-driven simulator pays for every adder of the NDISP x BLOCK array
# on every clock). make test runs three corners and the centre, each on one simulator: the small ones under
# Icarus, the large ones under Verilator; the corner (64, 15) (block 15 at 64 disparities: make test has it
# with the incremental cost, test_incremental_sweep) and the two edge midpoints (32, 15) and (64, 9), which
# lie between corners that run, are in the full tier only (64 x 9 with the incremental cost is configuration
# A, in make test).
SWEEP = [(n, b) for n in (16, 32, 64) for b in (5, 9, 15)]
ICARUS_SWEEP = [(16, 5), (16, 9), (32, 5), (16, 15), (64, 5)]
SWEEP_DEFAULT = {"verilator": [(32, 9), (16, 15), (64, 5)], "icarus": [(16, 5), (16, 9), (32, 5)]}


def sim_cases(verilator: list[tuple], icarus: list[tuple], default: dict | None = None) -> list:
    """pytest params of (sim, *case): the Verilator list and the Icarus list, each marked with its simulator.
    default: the cases of each simulator that run in make test, the others in the full tier (--full); when
    it is not given, a Verilator case that the Icarus list has too repeats it on the other simulator and is
    in the full tier, so every case still runs in make test, on one simulator at least."""
    out = []
    for sim, cases in (("verilator", verilator), ("icarus", icarus)):
        for case in cases:
            if default is None:
                full = sim == "verilator" and case in icarus
            else:
                full = case not in default[sim]
            marks = [getattr(pytest.mark, sim)] + ([pytest.mark.full] if full else [])
            out.append(pytest.param(sim, *case, marks=marks, id=f"{sim}-" + "-".join(map(str, case))))
    return out


@pytest.mark.parametrize("sim,ndisp,block", sim_cases(SWEEP, ICARUS_SWEEP, SWEEP_DEFAULT))
def test_sweep(sim, ndisp, block, tmp_path):
    """The adder-tree cost over NDISP x BLOCK, two frames (even and odd height)."""
    cfg = BMConfig(ndisp=ndisp, block=block)
    w = sweep_width(cfg)
    h = block + 6
    frames = synthetic_frames(cfg, [(w, h), (w, h + 1)], seed=100 + ndisp + block)
    assert any((f.expected >= 0).sum() > 20 for f in frames)
    run_frames(sim, core_params(cfg), frames, tmp_path)


# the stall matrix: every pairing for the adder-tree cost, the three that differ most for the incremental one
FLOW = [("none", "none"), ("random", "none"), ("none", "random"), ("random", "random"), ("bursts", "heavy"),
        ("heavy", "bursts")]
INC_FLOW = [("none", "none"), ("random", "random"), ("bursts", "heavy")]
STALL_CASES = ([("trees", *f, 7 + i) for i, f in enumerate(FLOW)]
               + [("incremental", *f, 17 + i) for i, f in enumerate(INC_FLOW)])


# Under Icarus make test runs one pairing per cost architecture (the busiest on both sides); the others
# repeat Verilator's run of the same pairing and are in the full tier.
ICARUS_STALLS = {"trees-src-random-sink-random", "incremental-src-bursts-sink-heavy"}
STALL_PARAMS = icarus_subset_cases({f"{c}-src-{a}-sink-{b}": (c, a, b, seed) for c, a, b, seed in STALL_CASES},
                                   ICARUS_STALLS)


@pytest.mark.parametrize("sim,cost,source_pause,sink_pause,seed", STALL_PARAMS)
def test_stalls_and_back_to_back(sim, cost, source_pause, sink_pause, seed, tmp_path):
    """Idle cycles on the input and backpressure on the output, over four frames: two of one width (the
    flush overlaps the next frame), then narrower and odd-height ones (the last one wider than the one
    before), each with other run-time settings."""
    cfg = BMConfig(ndisp=16, block=5)
    sizes = [(53, 14), (53, 17), (41, 12), (60, 9)]
    settings = [(31, 10, 15), (9, 0, 0), (63, 80, 40), (1, 0, 5)]
    frames = synthetic_frames(cfg, sizes, seed=seed, settings=settings)
    stats = run_frames(sim, core_params(cfg, incremental=cost == "incremental"), frames, tmp_path, source_pause,
                       sink_pause, seed)
    if source_pause == sink_pause == "none":
        assert stats["input_pixels_per_clock"] > 0.9


# uniqueness ratios with the register's high bits set (the other tests stay below 64): the product minsad
# * uR is built from the ratio's bit pairs (sbm_decide), and a pair that drops out or is weighted wrongly
# shows only where bits 6 and 7 are set
HIGH_UNIQUENESS = [64, 100, 128, 200, 255]


@pytest.mark.parametrize("sim", SIMS)
def test_uniqueness_ratio_high_bits(sim, tmp_path):
    """Back-to-back frames whose uniqueness ratio uses the register's high bits, 64 .. 255."""
    cfg = BMConfig(ndisp=16, block=5)
    sizes = [(45, 11)] * len(HIGH_UNIQUENESS)
    settings = [(cfg.cap, cfg.texture, uq) for uq in HIGH_UNIQUENESS]
    frames = synthetic_frames(cfg, sizes, seed=41, settings=settings)
    # the test can fail: at each ratio the uniqueness check decides pixels, and some survive it
    for f, uq in zip(frames, HIGH_UNIQUENESS, strict=True):
        without = block_match(f.left, f.right, dataclasses.replace(cfg, uniqueness=0))
        assert (without >= 0).sum() > (f.expected >= 0).sum() > 0, f"uniqueness {uq} decides no pixel"
    run_frames(sim, core_params(cfg), frames, tmp_path)


@pytest.mark.parametrize("sim", SIMS)
def test_prefilter_none_plain_sad(sim, tmp_path):
    """The paper's plain SAD (PREFILTER = 0). BLOCK 5 as the framing tests' PREFILTER = 0 build (the bypassed
    prefilter does not depend on the block, whose sizes 3..21 the sweeps cover)."""
    cfg = BMConfig(ndisp=16, block=5, prefilter="none", uniqueness=10)
    frames = synthetic_frames(cfg, [(50, 15), (50, 16)], seed=21, settings=[(31, 0, 10), (31, 0, 0)])
    run_frames(sim, core_params(cfg), frames, tmp_path, "random", "random", seed=21)


@pytest.mark.parametrize("sim", SIMS_VERILATOR_FULL)
def test_integer_disparity_without_subpixel(sim, tmp_path):
    """SUBPIXEL = 0; under Verilator (a build of its own for one small frame) in the full tier."""
    cfg = BMConfig(ndisp=16, block=5, subpixel=False)
    frames = synthetic_frames(cfg, [(45, 12)], seed=31)
    assert (frames[0].expected[frames[0].expected >= 0] % 16 == 0).all()
    run_frames(sim, core_params(cfg, subpixel=False), frames, tmp_path)


@pytest.mark.parametrize("sim", SIMS_VERILATOR_FULL)
@pytest.mark.parametrize("incremental", [False, True], ids=["trees", "incremental"])
def test_frames_without_valid_pixels(sim, incremental, tmp_path):
    """Frames narrower than the disparity range (and the narrowest allowed, BLOCK + 1): every output is
    invalid, nothing hangs, and the exact frame after them is still exact. Under Verilator (two builds of
    their own) in the full tier."""
    cfg = BMConfig(ndisp=32, block=5)
    frames = synthetic_frames(cfg, [(20, 8), (34, 7), (6, 6), (20, 8), (80, 9)], seed=41)
    assert all((f.expected == -16).all() for f in frames[:-1]) and (frames[-1].expected >= 0).any()
    run_frames(sim, core_params(cfg, incremental=incremental), frames, tmp_path, "none", "random", seed=41)


@pytest.mark.parametrize("sim", SIMS_ICARUS_FULL)
def test_real_crop_motorcycle(sim, tmp_path):
    """A window of a real pair (scikit-image's Middlebury motorcycle, on every machine); under Icarus
    (100 s for the adder trees at NDISP 32, BLOCK 9) in the full tier."""
    cfg = BMConfig(ndisp=32, block=9)
    pair = motorcycle().crop(96, 24, x=300, y=200)
    f = frame(pair, cfg)
    assert (f.expected >= 0).sum() > 100
    run_frames(sim, core_params(cfg), [f], tmp_path, "random", "random", seed=51)


@pytest.mark.slow
@pytest.mark.verilator
@pytest.mark.parametrize("name,ndisp,block,mode,incremental", [
    pytest.param("teddy", 64, 9, "stream", False, marks=pytest.mark.full),
    pytest.param("tsukuba", 16, 5, "beat", False, marks=pytest.mark.full),
    ("venus", 32, 15, "stream", True), pytest.param("cones", 64, 15, "stream", True, marks=pytest.mark.full)])
def test_full_size_shared_pair(name, ndisp, block, mode, incremental, tmp_path):
    """Full-size real pairs under Verilator, bit-exact (and the model is bit-exact with OpenCV); through
    the beat-level testbench and the stream harness, with both cost architectures. make test runs tsukuba
    (beat, adder trees) and venus (stream, incremental); teddy (stream, adder trees) and cones (stream,
    incremental at NDISP 64), 130-200 s each, are in the full tier."""
    require_shared()
    from models.pairs import shared_pair
    from models.stereobm import opencv_block_match

    pair = shared_pair(name)
    cfg = BMConfig(ndisp=ndisp, block=block)
    f = frame(pair, cfg)
    assert np.array_equal(f.expected, opencv_block_match(pair.left, pair.right, cfg))
    stats = run_frames("verilator", core_params(cfg, max_width=512, incremental=incremental), [f], tmp_path,
                       mode=mode)
    assert stats["pixels"] == pair.width * pair.height


# ---- the incremental cost (INCREMENTAL = 1: column sums in block RAM, updated by the row that enters and
# the row that leaves). Its state lives across rows and frames, so besides the sweep it gets the cases
# where that state could go stale: a wider frame after a narrower one, merged frames of the smallest
# height, other run-time settings per frame, stalls on both sides.
INC_SWEEP = [(16, 3), (16, 5), (32, 9), (64, 9), (64, 15), (16, 21)]
INC_ICARUS_SWEEP = [(16, 3), (32, 9), (16, 15)]
# make test: the Icarus list and the Verilator cases it does not have, but (64, 9) and (64, 15): configuration A's
# (NDISP 64, BLOCK 9, incremental) and B's block 15 (NDISP 128), simulated in make test as synthesised
# (test_reference_configuration_verilator)
INC_SWEEP_DEFAULT = {"verilator": [(16, 5), (16, 21)], "icarus": INC_ICARUS_SWEEP}


@pytest.mark.parametrize("sim,ndisp,block", sim_cases(INC_SWEEP, INC_ICARUS_SWEEP, INC_SWEEP_DEFAULT))
def test_incremental_sweep(sim, ndisp, block, tmp_path):
    """The incremental cost over NDISP x BLOCK: four frames of other heights, widths and settings, stalls."""
    cfg = BMConfig(ndisp=ndisp, block=block)
    w = sweep_width(cfg)
    sizes = [(w, block + 6), (w, block + 1), (w - 7, block + 3), (w, block + 2)]
    settings = [(31, 10, 15), (63, 0, 0), (5, 30, 25), (31, 10, 15)]
    frames = synthetic_frames(cfg, sizes, seed=200 + ndisp + block, settings=settings)
    assert any((f.expected >= 0).sum() > 20 for f in frames)
    run_frames(sim, core_params(cfg, incremental=True), frames, tmp_path, "random", "random",
               seed=200 + ndisp + block)


@pytest.mark.parametrize("sim", SIMS)
@pytest.mark.parametrize("incremental", [False, True], ids=["trees", "incremental"])
@pytest.mark.parametrize("prefilter", ["xsobel", "none"])
def test_smallest_height_frames_back_to_back(sim, incremental, prefilter, tmp_path):
    """Frames of BLOCK + 1 rows (two valid rows) merged back to back, then wider ones: the first rows of a
    frame complete the last centres of the frame before. With prefilter none and no uniqueness or texture
    test every valid pixel counts, and the last column (constant under xsobel) holds real pixels, so the
    last valid column's centres, completed by a merged frame's first steps, are checked for real (this
    found the row drop at a merged start after a frame of BLOCK + 1 rows)."""
    cfg = BMConfig(ndisp=16, block=5, prefilter=prefilter, texture=0 if prefilter == "none" else 10,
                   uniqueness=0 if prefilter == "none" else 15)
    w = sweep_width(cfg)
    sizes = [(w, 6), (w, 6), (w + 9, 6), (w + 9, 7), (w + 9, 6), (w + 9, 6)]
    frames = synthetic_frames(cfg, sizes, seed=81)
    run_frames(sim, core_params(cfg, incremental=incremental), frames, tmp_path, "none", "random", seed=81)


@pytest.mark.parametrize("sim", SIMS)
@pytest.mark.parametrize("incremental", [False, True], ids=["trees", "incremental"])
def test_merged_noise_frames(sim, incremental, tmp_path):
    """Independent noise in both images (no true match), so every absolute difference of a window moves
    its winner or sub-pixel fraction: frames of BLOCK + 1 rows merged back to back with no stall, where a
    merged frame's first two rows complete the last centres of the frame before. The structured
    random-dot frames above have minima too strong to show a wrong row in one centre's sum (an incremental
    sum that kept the old frame's first row at the last centre passed them, and fails here)."""
    cfg = BMConfig(ndisp=16, block=5, prefilter="none", texture=0, uniqueness=0)
    seed = 85
    rng = np.random.default_rng(seed)
    w = sweep_width(cfg)
    frames = []
    for i, (fw, fh) in enumerate([(w, 6)] * 4 + [(w + 9, 6)] * 4):
        left, right = (rng.integers(0, 256, (fh, fw), dtype=np.uint8) for _ in range(2))
        frames.append(frame(StereoPair(f"noise{i}", left, right), cfg))
    stats = run_frames(sim, core_params(cfg, incremental=incremental), frames, tmp_path, "none", "none", seed)
    # the frames really merged: a frame that flushes on its own costs about a row more of input clocks
    assert stats["input_pixels_per_clock"] > 0.95, stats["input_pixels_per_clock"]


@pytest.mark.parametrize("sim", SIMS)
def test_incremental_prefilter_none(sim, tmp_path):
    """The incremental cost on the raw intensities; BLOCK 5 as test_prefilter_none_plain_sad says why."""
    cfg = BMConfig(ndisp=16, block=5, prefilter="none", uniqueness=10)
    frames = synthetic_frames(cfg, [(50, 15), (50, 16), (44, 9)], seed=91,
                              settings=[(31, 0, 10), (31, 0, 0), (31, 0, 30)])
    run_frames(sim, core_params(cfg, incremental=True), frames, tmp_path, "random", "random", seed=91)


# ---- the synthesis reference configurations' own parameters (synth/flow.py CONFIGS). Their memories are
# laid out differently from the small test cores' (block-RAM slices 18 bits wide for A's 640 columns, 9 bits
# for B's 1920: ten per lane group's column-sum word, the row history's 24 behind two address levels), so
# each is simulated as it is synthesised: a frame of the full width (for B, the RAMs' upper address bit), a
# narrower one and a narrow one after them, with other run-time settings per frame and stalls on both sides.
@pytest.mark.verilator
@pytest.mark.parametrize("name", ["A", "B"])
def test_reference_configuration_verilator(name, tmp_path):
    """The core built as `make synth CONFIG=<name>` builds it, bit-exact with the model."""
    from synth.flow import CONFIGS

    conf = CONFIGS[name]
    cfg = BMConfig(ndisp=conf["NDISP"], block=conf["BLOCK"])
    full = conf["MAX_WIDTH"]
    sizes = [(full, cfg.block + 2), (full * 4 // 7, cfg.block + 3), (cfg.ndisp + cfg.block + 40, cfg.block + 1)]
    seed = 131 + len(name) * ord(name)
    frames = synthetic_frames(cfg, sizes, seed=seed, settings=[(31, 10, 15), (63, 0, 0), (20, 5, 30)])
    assert all((f.expected >= 0).sum() > 200 for f in frames[:2])
    # and a last frame at the configuration's largest minDisparity
    top = dataclasses.replace(cfg, min_disp=conf["MIN_DISP_MAX"])
    w = top.max_disp + top.block + 40
    frames.append(frame(random_dot_pair(w, cfg.block + 1, max_disp=top.max_disp, seed=seed + 9, dot_levels=64), top))
    params = {**core_params(cfg, max_width=full, incremental=True), "MIN_DISP_MAX": conf["MIN_DISP_MAX"]}
    assert {k: params[k] for k in conf} == conf
    run_frames("verilator", params, frames, tmp_path, "random", "random", seed=seed)


STREAM_FLOW = [("none", "none"), ("random", "heavy"), ("heavy", "random")]


@pytest.mark.parametrize("sim", SIMS)
@pytest.mark.parametrize("source_pause,sink_pause", STREAM_FLOW, ids=[f"src-{a}-sink-{b}" for a, b in STREAM_FLOW])
def test_stream_mode(sim, source_pause, sink_pause, tmp_path):
    """The stream harness (HDL-driven stimulus, LFSR stalls) on three back-to-back frames of one size."""
    cfg = BMConfig(ndisp=16, block=5)
    seed = 61 + STREAM_FLOW.index((source_pause, sink_pause))
    pairs = [random_dot_pair(57, 13, max_disp=15, seed=seed + i, dot_levels=64) for i in range(3)]
    frames = [frame(p, cfg, fb=DEPTH_FB[seed % len(DEPTH_FB)]) for p in pairs]
    stats = run_frames(sim, core_params(cfg), frames, tmp_path, source_pause, sink_pause, seed, mode="stream")
    if source_pause == sink_pause == "none":
        assert stats["input_pixels_per_clock"] > 0.99


@pytest.mark.verilator
def test_stream_mode_reports_a_wrong_pixel(tmp_path):
    """The stream path can fail: one expected pixel altered, and the scoreboard names it."""
    cfg = BMConfig(ndisp=16, block=5)
    f = frame(random_dot_pair(57, 13, max_disp=15, seed=71, dot_levels=64), cfg)
    ys, xs = np.nonzero(f.expected >= 0)
    y, x = int(ys[0]), int(xs[0])
    f.expected = f.expected.copy()
    f.expected[y, x] += 16
    with pytest.raises(AssertionError, match=rf"first mismatch at \(x={x}, y={y}\)"):
        run_frames("verilator", core_params(cfg), [f], tmp_path, mode="stream")
