"""cocotb tests of sbm_lr_check alone against the model's left-right check (models.stereobm.lr_check, itself
checked against OpenCV and brute force), centre for centre, with random stalls (en low).

Frames of random widths, minDisparities (negative, zero, positive) and thresholds (off among them) follow one
another as the datapath steps them: every row has its width in steps; the centres in OpenCV's check columns
[max(maxD + 1, 0), W + min(minD, 0)) with a valid disparity take part (in_ok); the others carry random words,
valid-looking ones included, that must pass through unchanged and claim nothing. Between frames comes a row
of steps without claims (the core's flush row), except where a frame merges into the one before (the same
width and minDisparity, another threshold), as merged frames do in the core. The first frame's first row
claims every index in turn. Disparities are given relative to minDisparity, as the core's
decision gives them. HDL parameters (NDISP, IW) come in SBM_PARAMS (tb/runner.py); the seed in SBM_SEED."""
from __future__ import annotations

import json
import os
import random
from dataclasses import dataclass

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import ReadOnly, RisingEdge, Timer

from models.stereobm import BMConfig, lr_check

from ..ports import lr_check_latency

P = json.loads(os.environ.get("SBM_PARAMS", '{"NDISP": 16, "IW": 4}'))
NDISP = P["NDISP"]
LAT = lr_check_latency(NDISP)               # sbm_pipeline.vh's sbm_lat_lr
INV = -16                                    # the relative invalid disparity


@dataclass
class Step:
    ok: int
    disp: int       # relative, int16
    cost: int       # int16
    on: int
    lim: int
    want: int       # the expected output (relative, int16)


def frame_rows(rng: np.random.Generator, w: int, h: int, ndisp: int, ties: bool,
               ramp: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Relative disparities (1/16 px, -16 = invalid) and int16 costs of h rows: a piecewise-constant scene
    (surfaces up to 12 px apart) with sub-pixel noise and random outliers, about 15 % invalid; costs from a few values (ties) or the whole
    int16 range (OpenCV's wrapped SADs). With ramp, row 0 is a saw of every rounded disparity in turn (each
    claim index taken) and has no invalid pixel."""
    top = 16 * (ndisp - 1)
    d = np.empty((h, w), np.int64)
    for y in range(h):
        # surfaces up to 12 px apart around one depth, so that occlusions (two centres claiming one slot)
        # fall inside the row, where the tie rule and the threshold decide
        edges = np.sort(rng.integers(0, w, rng.integers(1, 6)))
        level = np.clip(int(rng.integers(0, top + 1)) + rng.integers(-192, 193, len(edges) + 1), 0, top)
        row = level[np.searchsorted(edges, np.arange(w))] + rng.integers(-20, 21, w)
        outl = rng.random(w) < 0.2
        row[outl] = rng.integers(0, top + 1, int(outl.sum()))
        d[y] = np.clip(row, 0, top)
    d[rng.random((h, w)) < 0.15] = INV
    if ramp:
        d[0] = 16 * (np.arange(w) % ndisp) + rng.integers(-8, 8, w).clip(0, None) * (np.arange(w) % ndisp > 0)
    cost = rng.integers(0, 4, (h, w)) if ties else rng.integers(-32768, 32768, (h, w))
    return d, cost.astype(np.int64)


def frame_steps(rng: np.random.Generator, w: int, h: int, min_disp: int, lim: int, ties: bool,
                ramp: bool = False, gap: bool = True) -> list[Step]:
    """A frame's steps with their expected outputs, then (gap) a row of steps without claims; without the gap
    the next frame follows at once, as a merged frame does in the core (the same width and minDisparity)."""
    cfg = BMConfig(ndisp=NDISP, min_disp=min_disp, lr_max_diff=lim)
    lo, hi = max(cfg.max_disp + 1, 0), w + min(min_disp, 0)
    d, cost = frame_rows(rng, w, h, NDISP, ties, ramp)
    want = d.copy()
    if lim >= 0 and hi > lo:
        absd = np.where(d[:, lo:hi] == INV, cfg.invalid, d[:, lo:hi] + 16 * min_disp)
        checked = lr_check(absd, cost[:, lo:hi], lo, cfg).astype(np.int64)
        want[:, lo:hi] = np.where(checked == cfg.invalid, INV, checked - 16 * min_disp)
    out = []
    for y in range(h):
        for x in range(w):
            inside = lo <= x < hi
            if inside:
                dv = int(d[y, x])
            else:       # outside the check's columns: any word, a valid-looking one too, passes unchanged
                dv = int(rng.choice([INV, int(rng.integers(0, 16 * NDISP)), int(rng.integers(-32768, 32768))]))
            out.append(Step(int(inside and dv != INV), dv, int(cost[y, x]), int(lim >= 0), max(lim, 0) & 0xFF,
                            int(want[y, x]) if inside else dv))
    for _ in range(NDISP + int(rng.integers(0, 8)) if gap else 0):
        out.append(Step(0, INV, 0, 1, 0, INV))
    return out


def random_frames(seed: int, n: int) -> tuple[list[Step], list[str]]:
    rng = np.random.default_rng(seed)
    steps: list[Step] = []
    desc = []
    # every run has the tightest threshold (the only one that can fire at NDISP 2), the check off, and others
    lims = [int(v) for v in rng.permutation(([0, 0, -1, 1, 2, 5, 255] + [0] * n)[:n])]
    for i in (3, 6):    # a merged frame's threshold differs from the frame before's
        if i < n and lims[i] == lims[i - 1]:
            lims[i] = -1 if lims[i - 1] != -1 else 1
    shapes = []
    for i in range(n):
        w = int(rng.integers(NDISP + 3, 2 * NDISP + 48))
        h = int(rng.integers(2, 5))
        # a positive minDisparity below W - NDISP - 1, so that the frame has columns to check
        min_disp = int(rng.choice([0, int(rng.integers(-NDISP - 6, 0)), int(rng.integers(1, max(2, w - NDISP - 2)))]))
        if i == 0:      # a ramp row over 2 NDISP + 2 checked columns: every claim index is taken
            w, min_disp = 3 * NDISP + 2, 0
        elif i in (3, 6):   # merged into the frame before: its width and minDisparity, another threshold
            w, min_disp = shapes[-1][0], shapes[-1][2]
        shapes.append((w, h, min_disp))
    for i, (w, h, min_disp) in enumerate(shapes):
        lim, ties = lims[i], bool(i % 2)
        merged_next = i + 1 in (3, 6) and i + 1 < n
        desc.append(f"{w}x{h} minD {min_disp} lim {lim}{' ties' if ties else ''}{' ramp' if i == 0 else ''}"
                    f"{' (the next merged)' if merged_next else ''}")
        steps += frame_steps(rng, w, h, min_disp, lim, ties, ramp=i == 0, gap=not merged_next)
    return steps, desc


def s16(v: int) -> int:
    return v - 65536 if v >= 32768 else v


async def run(dut, steps: list[Step], stall: float, seed: int) -> None:
    rng = random.Random(seed)
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    edge = RisingEdge(dut.clk)
    dut.en.value = 0
    # warm-up: 2 NDISP + LAT steps without claims clear the slots and the delay line (no reset, like the datapath)
    steps = [Step(0, INV, 0, 0, 0, INV)] * (2 * NDISP + LAT) + steps
    n_en = i = 0
    errors: list[str] = []
    invalidated = 0
    while i < len(steps) + LAT:
        en = rng.random() >= stall
        dut.en.value = int(en)
        if en:
            s = steps[i] if i < len(steps) else Step(0, INV, 0, 0, 0, INV)
            dut.in_ok.value, dut.in_disp.value, dut.in_cost.value = s.ok, s.disp & 0xFFFF, s.cost & 0xFFFF
            dut.in_on.value, dut.in_lim.value = s.on, s.lim
            i += 1
        await edge
        await ReadOnly()
        if en:
            n_en += 1
            k = n_en - LAT                 # the step whose centre disp holds after this enabled clock
            if 0 <= k < len(steps):
                v = dut.disp.value
                got, want = (s16(int(v)) if v.is_resolvable else str(v)), steps[k].want
                invalidated += steps[k].ok and want == INV
                if got != want and len(errors) < 8:
                    errors.append(f"step {k}: in (ok {steps[k].ok}, disp {steps[k].disp}, cost {steps[k].cost}, "
                                  f"on {steps[k].on}, lim {steps[k].lim}): expected {want}, got {got}")
        await Timer(1, "ns")
    assert not errors, f"{len(errors)}+ mismatches (seed {seed}):\n" + "\n".join(errors)
    assert invalidated > 0, "no centre was invalidated: the frames do not exercise the check"
    dut._log.info("%d steps checked, %d centres invalidated by the check", len(steps), invalidated)


@cocotb.test()
async def frames_with_stalls(dut):
    """Frames of every kind back to back, 30 % of the clocks stalled."""
    seed = int(os.environ.get("SBM_SEED", "1"))
    steps, desc = random_frames(seed, 10)
    dut._log.info("seed=%d NDISP=%d LAT=%d frames: %s (rerun: SBM_SEED=%d)", seed, NDISP, LAT, desc, seed)
    await run(dut, steps, 0.3, seed)
