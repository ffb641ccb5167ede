"""cocotb tests of sbm_prefilter_norm alone against the model's normalized prefilter
(models.stereobm.prefilter_normalized), pixel for pixel, with random stalls (en low).

Frames of random sizes and caps follow one another as the input controller steps them: each row's steps
carry the row flags (first, last); after a frame come the flush rows the datapath needs (PR of them, pixels
0), or, for a merged frame, the next frame's first rows. The module's output at a step is the prefiltered
pixel PR rows and PR columns back; the bench keeps what every step completes and compares whole frames.
HDL parameters (MAX_WIDTH, XW, SIZE) come in SBM_PARAMS (tb/runner.py); the seed in SBM_SEED."""
from __future__ import annotations

import json
import os
import random

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import ReadOnly, RisingEdge, Timer

from models.stereobm import prefilter_normalized

from ..ports import prefilter_latency

P = json.loads(os.environ.get("SBM_PARAMS", '{"MAX_WIDTH": 64, "XW": 6, "SIZE": 9}'))
SIZE, MAX_WIDTH = P["SIZE"], P["MAX_WIDTH"]
PR = SIZE // 2
LAT = prefilter_latency(SIZE)                   # sbm_pipeline.vh's sbm_lat_pf(2, SIZE)


def steps_of(frames: list[tuple[np.ndarray, np.ndarray, int]], merged: list[bool]) -> list[tuple]:
    """The step sequence: (xi, pixel word, first, last, cap, (frame, y, x) or None) per step. A frame's rows
    are followed by PR + 1 flush rows (pixels 0), or, when merged[i], directly by the next frame (the same
    width). The step that completes a frame's pixel j comes PR rows and PR columns after the pixel's own;
    it carries that frame's cap."""
    rows: list[list] = []
    starts = []
    for i, (left, right, _) in enumerate(frames):
        h, w = left.shape
        starts.append(len(rows))
        n_rows = h if i + 1 < len(frames) and merged[i] else h + PR + 1
        for y in range(n_rows):
            for x in range(w):
                pix = (int(right[y, x]) << 8) | int(left[y, x]) if y < h else 0
                rows.append([x, pix, y == 0, y == h - 1, 1, None])
    for i, (left, _, cap) in enumerate(frames):
        h, w = left.shape
        for j in range(h * w):
            s = starts[i] + j + PR * w + PR
            rows[s][4], rows[s][5] = cap, (i, j // w, j % w)
    return [tuple(r) for r in rows]


async def run_frames(dut, frames, merged, stall: float, seed: int) -> None:
    rng = random.Random(seed)
    dut._log.info("seed=%d stall=%.2f frames=%s", seed, stall, [f.shape for f, _, _ in frames])
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    edge = RisingEdge(dut.clk)
    steps = steps_of(frames, merged)
    got = [np.full(f.shape, -1, dtype=np.int32) for f, _, _ in frames]
    gotr = [np.full(f.shape, -1, dtype=np.int32) for f, _, _ in frames]
    dut.en.value = 0
    done: list = []               # what each enabled step completes, in order
    n_en = 0
    i = 0
    while i < len(steps) + LAT + 2:
        en = rng.random() >= stall
        dut.en.value = int(en)
        if en:
            x, pix, first, last, cap, what = steps[i] if i < len(steps) else (0, 0, False, False, 1, None)
            dut.st_xi.value, dut.st_pix.value = x, pix
            dut.st_first.value, dut.st_last.value, dut.st_cap.value = int(first), int(last), cap
            done.append(what)
            i += 1
        await edge
        await ReadOnly()              # the registers as this edge left them
        if en:
            n_en += 1
            k = n_en - LAT            # the step whose result q holds after this enabled clock
            if 0 <= k < len(done) and done[k] is not None:
                f, y, xx = done[k]
                q = int(dut.q.value)
                got[f][y, xx], gotr[f][y, xx] = q & 0xFF, q >> 8
        await Timer(1, "ns")          # out of the read-only phase, for the next step's inputs
    for f, (left, right, cap) in enumerate(frames):
        for name, img, g in (("left", left, got[f]), ("right", right, gotr[f])):
            want = prefilter_normalized(img, SIZE, cap)
            bad = np.argwhere(g != want)
            assert len(bad) == 0, (f"frame {f} ({img.shape[1]} x {img.shape[0]}, cap {cap}) {name}: {len(bad)} "
                                   f"mismatches, first at (x={bad[0][1]}, y={bad[0][0]}): expected "
                                   f"{want[tuple(bad[0])]}, got {g[tuple(bad[0])]}")


def random_frames(rng: random.Random, n: int, w: int | None = None, h: int | None = None):
    """n frames of random pixels and caps; w, h fix the width or the height (else random, SIZE and up)."""
    out = []
    for _ in range(n):
        fw = w or rng.randrange(SIZE, MAX_WIDTH + 1)
        fh = h or rng.randrange(SIZE, 2 * SIZE + 4)
        data = np.random.default_rng(rng.randrange(1 << 30)).integers(0, 256, (2, fh, fw), dtype=np.uint8)
        out.append((data[0], data[1], rng.choice([1, 7, 31, 63])))
    return out


@cocotb.test()
async def frames_with_flushes(dut):
    """Frames of random sizes (the smallest, SIZE x SIZE, among them), each followed by its flush rows."""
    seed = int(os.environ.get("SBM_SEED", "1"))
    rng = random.Random(seed)
    frames = random_frames(rng, 1, SIZE, SIZE) + random_frames(rng, 3)
    await run_frames(dut, frames, [False] * len(frames), 0.3, seed)


@cocotb.test()
async def merged_frames(dut):
    """Frames of one width back to back: the next frame's first rows are the frame before's flush."""
    seed = int(os.environ.get("SBM_SEED", "1")) + 1
    rng = random.Random(seed)
    w = rng.randrange(SIZE, MAX_WIDTH + 1)
    frames = random_frames(rng, 3, w)
    await run_frames(dut, frames, [True, True, False], 0.2, seed)
