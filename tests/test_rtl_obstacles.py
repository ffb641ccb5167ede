"""The obstacle stage (rtl/sbm_obstacles.v) against models/obstacles.py on both simulators: every too-close
flag and every band and frame record, with stalls on the pixel and the record streams, back-to-back frames
whose thresholds, regions and query points differ, bands without a counted pixel, and the NBANDS sweep.
Faulty frames and resets are scored by the protocol fuzzer (tests/test_rtl_fuzz.py), which checks the
records of every whole frame too."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from models.depth import depth_from_disparity
from models.images import StereoPair
from models.stereobm import BMConfig
from models.synthetic import random_dot_pair

from .rtl_helpers import core_params, frame, run_frames

CFG = BMConfig(ndisp=16, block=5)
FB = 2000            # f x B: the random-dot disparities (1 .. 15 px) give depths of about 130 .. 2000


def depth_quantile(f, q: float) -> int:
    """A too-close threshold at quantile q of the frame's valid model depths (an input, not an output)."""
    z = depth_from_disparity(f.expected, f.fb)
    valid = z[z > 0]
    return int(np.quantile(valid, q)) if valid.size else 1


def obstacle_frames(seed: int, sizes: list[tuple[int, int]]):
    frames = []
    for i, (w, h) in enumerate(sizes):
        pair = random_dot_pair(w, h, max_disp=CFG.ndisp - 1, seed=seed + i, dot_levels=64)
        frames.append(frame(pair, CFG, fb=FB))
    f0, f1, f2, f3 = frames
    w1, h1 = f1.left.shape[1], f1.left.shape[0]
    return [
        # the whole frame, a third of the valid pixels too close, blocked from 4, the query inside
        dataclasses.replace(f0, near=depth_quantile(f0, 0.33), min_pixels=4, query=(f0.left.shape[1] - 4, 5)),
        # a region that leaves the left bands without a counted pixel, the query outside the frame
        dataclasses.replace(f1, near=depth_quantile(f1, 0.6), min_pixels=0, roi=(w1 // 2, 2, w1 - 3, h1 - 1),
                            query=(w1 + 3, 1)),
        # nothing too close (near 0), the query on an invalid border pixel, min_pixels above any count
        dataclasses.replace(f2, near=0, min_pixels=1 << 23, query=(0, 0)),
        # a region inside the invalid left border: no pixel counts, no band has a nearest pixel
        dataclasses.replace(f3, near=60000, roi=(0, 0, 3, f3.left.shape[0]), query=(20, 4)),
    ]


# both stall kinds on both simulators; Icarus' heavy sink repeats Verilator's at many times its cost (full tier)
STALL_CASES = [pytest.param(sim, pauses, marks=[getattr(pytest.mark, sim)]
                            + ([pytest.mark.full] if (sim, name) == ("icarus", "sink-heavy") else []),
                            id=f"{name}-{sim}")
               for name, pauses in (("random", ("random", "random")), ("sink-heavy", ("none", "heavy")))
               for sim in ("icarus", "verilator")]


@pytest.mark.parametrize("sim,pauses", STALL_CASES)
def test_records_and_flags_back_to_back_with_stalls(sim, pauses, tmp_path):
    """Four frames back to back, each with its own obstacle settings, stalls on the input and on both
    output streams (the record stream has the pixel sink's kind of stall, with its own seed)."""
    frames = obstacle_frames(seed=40, sizes=[(48, 14), (41, 12), (48, 10), (44, 9)])
    run_frames(sim, core_params(CFG), frames, tmp_path, source_pause=pauses[0], sink_pause=pauses[1], seed=7)


@pytest.mark.parametrize("sim,nbands,size", [
    pytest.param("icarus", 16, (12, 8), marks=pytest.mark.icarus, id="16-bands-wider-than-the-frame-icarus"),
    pytest.param("icarus", 1, (30, 9), marks=pytest.mark.icarus, id="1-band-icarus"),
    pytest.param("icarus", 2, (23, 9), marks=pytest.mark.icarus, id="2-bands-icarus"),
    pytest.param("verilator", 4, (37, 11), marks=pytest.mark.verilator, id="4-bands-verilator"),
])
def test_band_count_sweep(sim, nbands, size, tmp_path):
    """NBANDS 16 on a frame 12 wide (four bands without a column, the valid columns in three), 1, 2 and 4."""
    # Icarus: a small matcher (NDISP 8, BLOCK 3) so that a 12-pixel frame has valid columns; Verilator: the
    # other core tests' matcher, so that make coverage adds no toggle points of a matcher no other test builds
    cfg = BMConfig(ndisp=8, block=3) if sim == "icarus" else CFG
    pair = random_dot_pair(*size, max_disp=cfg.ndisp - 1, seed=nbands, dot_levels=64)
    f = frame(pair, cfg, fb=FB)
    f = dataclasses.replace(f, near=depth_quantile(f, 0.5), min_pixels=2, query=(size[0] - 2, size[1] // 2))
    params = {**core_params(cfg, max_width=48 if sim == "icarus" else 128), "NBANDS": nbands}
    run_frames(sim, params, [f, dataclasses.replace(f, near=depth_quantile(f, 0.9), query=(1, 1))], tmp_path,
               source_pause="random", sink_pause="random", seed=nbands)


@pytest.mark.icarus
def test_nearest_band_tie_goes_to_the_lowest_band(tmp_path):
    """A fronto-parallel plane (the right view the left shifted by 6 px) on a core without sub-pixel
    refinement: every band's nearest depth is the same, so the nearest band is the first band with a counted
    pixel, by the lowest-index rule."""
    rng = np.random.default_rng(77)
    w, h, shift = 64, 10, 6
    left = rng.integers(0, 256, (h, w + shift), dtype=np.uint8)
    right = np.ascontiguousarray(left[:, shift:])
    left = np.ascontiguousarray(left[:, :w])
    cfg = dataclasses.replace(CFG, subpixel=False)
    f = frame(StereoPair("plane", left, right), cfg, fb=FB)
    z = depth_from_disparity(f.expected, f.fb)
    minima = {int(z[:, b * w // 8:(b + 1) * w // 8][z[:, b * w // 8:(b + 1) * w // 8] > 0].min())
              for b in range(8) if (z[:, b * w // 8:(b + 1) * w // 8] > 0).any()}
    assert len(minima) == 1, f"the plane's band minima differ: {minima}"
    run_frames("icarus", core_params(cfg, subpixel=False), [dataclasses.replace(f, near=depth_quantile(f, 0.5))],
               tmp_path, source_pause="random", sink_pause="random", seed=78)
