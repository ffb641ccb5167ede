"""cocotb test of stereo_bm_core driven by a job file (see tb/job.py): streams every frame of the job
back to back, scores every output pixel against the model, and writes the received maps and statistics.
With SBM_LR_PROBE=<file> (a build with the left-right check) it also records every centre the check takes
in, its disparity and cost in stream order, into that .npy file (tests/test_rtl_left_right.py)."""
from __future__ import annotations

import os
import time
from pathlib import Path

import cocotb
import numpy as np
from cocotb.triggers import FallingEdge

from ..bench import StereoCoreTB, pack_pair
from ..job import read_job
from ..outcome import RunCounts, beat_record, finish
from ..ports import nbands_default
from ..records import as_dict


async def probe_check_inputs(dut, out: list[tuple[int, int]]) -> None:
    """The centres sbm_lr_check takes in (in_ok on an enabled clock), sampled between edges. (Icarus's
    unknown values before reset count as 0: an unknown in_ok later loses a centre, which the test sees.)"""
    lr = dut.g_lr.u_lr
    en, ok, disp, cost = lr.en, lr.in_ok, lr.in_disp, lr.in_cost
    while True:
        await FallingEdge(dut.clk)
        if str(en.value) == "1" and str(ok.value) == "1":
            out.append((int(disp.value), int(cost.value)))


@cocotb.test()
async def stream_job(dut):
    frames, settings = read_job(Path(os.environ["SBM_JOB"]))
    tb = StereoCoreTB(dut, [f.expected_beats() for f in frames], settings.source_pause, settings.sink_pause,
                      settings.seed, settings.period_ns)
    tb.checker.corrupt = settings.extra.get("corrupt_output")
    tb.checker.time_ns = tb.sink_time_ns
    tb.checker.inputs = frames
    f0 = frames[0]
    tb.set_config(f0.left.shape[1], f0.left.shape[0], f0.cap, f0.texture, f0.uniqueness, f0.fb, f0.min_disp, f0.lr_max_diff)
    tb.set_obstacles(f0.near, f0.min_pixels, f0.roi, f0.query)
    await tb.reset()
    t0 = time.time()

    async def feed():
        for f in frames:
            h, w = f.left.shape
            tb.set_config(w, h, f.cap, f.texture, f.uniqueness, f.fb, f.min_disp, f.lr_max_diff)
            tb.set_obstacles(f.near, f.min_pixels, f.roi, f.query)
            await tb.source.send(pack_pair(f.left, f.right))

    cocotb.start_soon(feed())
    lr_probe = os.environ.get("SBM_LR_PROBE")
    lr_seen: list[tuple[int, int]] = []
    if lr_probe:
        cocotb.start_soon(probe_check_inputs(dut, lr_seen))
    slow = 1.0
    for kind in (settings.source_pause, settings.sink_pause):
        slow *= {"none": 1, "random": 2, "heavy": 5, "bursts": 2}.get(kind, 5)
    timeout = int(tb.expected_pixels * slow * 2 + 20000 + 50 * max(f.left.shape[1] for f in frames))
    done = await tb.wait_output(tb.expected_pixels, timeout, settings.progress)
    await tb.wait_records(len(frames))
    await tb.settle()
    tb.sink.flush()
    wall = time.time() - t0
    nbands = int(settings.extra.get("nbands", nbands_default()))
    tb.check_obstacles(frames, nbands)

    src, snk = tb.source, tb.sink
    cycles_in = (src.last_cycle - src.first_cycle + 1) if src.first_cycle is not None else 0
    first_in = src.first_cycle or 0
    span = (snk.last_cycle - first_in + 1) if snk.last_cycle else 0
    status = int(dut.status_err.value)
    counts = RunCounts(pixels=tb.expected_pixels, output_beats=snk.beats, cycles=span, input_cycles=cycles_in,
                       input_beats=src.beats_sent, status_err=status, wall_s=wall, timed_out=not done,
                       orphans=snk.orphans)
    record = beat_record(frames, tb.source_times_ns(),
                          [np.rint(tb.sink_time_ns(c)).astype(np.int64) for c in tb.checker.cycles])
    if lr_probe:
        np.save(lr_probe, np.array(lr_seen, dtype=np.int64).reshape(-1, 2))
    finish(tb.log, counts, frames, tb.checker,
           f"timeout: {snk.beats} of {tb.expected_pixels} output pixels after {timeout} cycles "
           f"(status_err={status:#x})", record=record,
           obstacles=[as_dict(p) for p in tb.records.packets])
