"""cocotb test of stereo_bm_core driven by a job file (see tb/job.py): streams every frame of the job
back to back, scores every output pixel against the model, and writes the received maps and statistics."""
from __future__ import annotations

import os
import time
from pathlib import Path

import cocotb
import numpy as np

from ..bench import StereoCoreTB, pack_pair
from ..job import read_job, unpack, write_result


def component_mismatches(received: list[np.ndarray], frames: list, depth: bool) -> list[int]:
    """Per frame: pixels whose disparity (or depth) differs from the model; a frame that is missing or of
    the wrong size counts as all wrong."""
    counts = []
    for i, f in enumerate(frames):
        r = received[i] if i < len(received) else None
        if r is None or r.shape != f.expected.shape:
            counts.append(int(f.expected.size))
            continue
        got = unpack(r)[1 if depth else 0]
        counts.append(int(np.count_nonzero(got != (f.expected_depth() if depth else f.expected))))
    return counts


@cocotb.test()
async def stream_job(dut):
    frames, settings = read_job(Path(os.environ["SBM_JOB"]))
    tb = StereoCoreTB(dut, [f.expected_beats() for f in frames], settings.source_pause, settings.sink_pause,
                      settings.seed, settings.period_ns)
    f0 = frames[0]
    tb.set_config(f0.left.shape[1], f0.left.shape[0], f0.cap, f0.texture, f0.uniqueness, f0.fb)
    await tb.reset()
    t0 = time.time()

    async def feed():
        for f in frames:
            h, w = f.left.shape
            tb.set_config(w, h, f.cap, f.texture, f.uniqueness, f.fb)
            await tb.source.send(pack_pair(f.left, f.right))

    cocotb.start_soon(feed())
    slow = 1.0
    for kind in (settings.source_pause, settings.sink_pause):
        slow *= {"none": 1, "random": 2, "heavy": 5, "bursts": 2}.get(kind, 5)
    timeout = int(tb.expected_pixels * slow * 2 + 20000 + 50 * max(f.left.shape[1] for f in frames))
    done = await tb.wait_output(tb.expected_pixels, timeout, settings.progress)
    await tb.settle()
    tb.sink.flush()
    wall = time.time() - t0

    src, snk = tb.source, tb.sink
    cycles_in = (src.last_cycle - src.first_cycle + 1) if src.first_cycle is not None else 0
    first_in = src.first_cycle or 0
    span = (snk.last_cycle - first_in + 1) if snk.last_cycle else 0
    stats = {
        "frames": len(frames),
        "pixels": tb.expected_pixels,
        "output_beats": snk.beats,
        "cycles": span,
        "input_cycles": cycles_in,
        "pixels_per_clock": tb.expected_pixels / span if span else 0.0,
        "input_pixels_per_clock": src.beats_sent / cycles_in if cycles_in else 0.0,
        "status_err": int(dut.status_err.value),
        "sim_wall_s": wall,
        "sim_pixels_per_s": tb.expected_pixels / wall if wall else 0.0,
        "mismatches": component_mismatches(tb.checker.received, frames, depth=False),
        "mismatches_depth": component_mismatches(tb.checker.received, frames, depth=True),
        "errors": tb.checker.errors,
        "timed_out": not done,
    }
    if os.environ.get("SBM_RESULT"):
        write_result(Path(os.environ["SBM_RESULT"]), tb.checker.received, stats)
    tb.log.info("%s; %.3f px/clk; %.0f simulated px/s", tb.checker.summary(), stats["pixels_per_clock"],
                stats["sim_pixels_per_s"])
    assert done, (f"timeout: {snk.beats} of {tb.expected_pixels} output pixels after {timeout} cycles "
                  f"(status_err={stats['status_err']:#x})")
    assert not tb.checker.errors, "\n".join(tb.checker.errors)
    assert tb.checker.missing() == 0, f"{tb.checker.missing()} frames missing"
    assert snk.orphans == 0, f"{snk.orphans} output beats before the first start of frame"
    assert stats["status_err"] == 0, f"status_err = {stats['status_err']:#07b} on a clean stream"
