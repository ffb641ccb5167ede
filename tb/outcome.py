"""The end of a job run, shared by the beat-mode and stream-mode testbenches (tb/benches/core.py, stream.py):
the statistics written to the result file, and the checks that decide pass or fail."""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import fcov
from .checker import FrameChecker
from .job import FrameSpec, unpack, write_result


def component_mismatches(received: list[np.ndarray], frames: list[FrameSpec], depth: bool) -> list[int]:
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


@dataclass
class RunCounts:
    """What a testbench measured of one job run."""
    pixels: int              # input pixels of the job (= output beats expected)
    output_beats: int
    cycles: int              # clocks from the first input beat to the last output beat
    input_cycles: int        # clocks from the first to the last input beat
    input_beats: int
    status_err: int
    wall_s: float
    timed_out: bool
    orphans: int             # output beats before the first start of frame


def job_stats(counts: RunCounts, frames: list[FrameSpec], checker: FrameChecker, **extra) -> dict:
    c = counts
    return {
        "frames": len(frames), "pixels": c.pixels, "output_beats": c.output_beats, "cycles": c.cycles,
        "input_cycles": c.input_cycles,
        "pixels_per_clock": c.pixels / c.cycles if c.cycles else 0.0,
        "input_pixels_per_clock": c.input_beats / c.input_cycles if c.input_cycles else 0.0,
        "status_err": c.status_err, "sim_wall_s": c.wall_s,
        "sim_pixels_per_s": c.pixels / c.wall_s if c.wall_s else 0.0,
        "mismatches": component_mismatches(checker.received, frames, depth=False),
        "mismatches_depth": component_mismatches(checker.received, frames, depth=True),
        "errors": checker.errors, "timed_out": c.timed_out, **extra,
    }


def beat_record(frames: list[FrameSpec], in_ns: np.ndarray, out_ns: list[np.ndarray]) -> list[tuple]:
    """Per job frame, the H x W times (ns) of each pixel's accepted input beat and of its output beat, from
    the input beats' times (all frames back to back) and each received frame's; -1 where a beat never
    came (a short or missing frame)."""
    record, start = [], 0
    for k, f in enumerate(frames):
        h, w = f.expected.shape
        t_in = np.full(h * w, -1, dtype=np.int64)
        part = in_ns[start:start + h * w]
        t_in[:len(part)] = part
        start += h * w
        t_out = np.full(h * w, -1, dtype=np.int64)
        if k < len(out_ns):
            t_out[:min(h * w, len(out_ns[k]))] = out_ns[k][:h * w]
        record.append((t_in.reshape(h, w), t_out.reshape(h, w)))
    return record


def finish(log, counts: RunCounts, frames: list[FrameSpec], checker: FrameChecker, timeout_msg: str,
           record: list[tuple] | None = None, **extra) -> dict:
    """Write the result file (SBM_RESULT, with the beats' times when recorded), log the summary, then fail
    on a timeout, a mismatch, a missing frame, an orphan output beat or a fault flag on a clean stream."""
    stats = job_stats(counts, frames, checker, **extra)
    fcov.export()
    if os.environ.get("SBM_RESULT"):
        write_result(Path(os.environ["SBM_RESULT"]), checker.received, stats, record, checker.flags)
    log.info("%s; %.3f px/clk; %.0f simulated px/s", checker.summary(), stats["pixels_per_clock"],
             stats["sim_pixels_per_s"])
    assert not counts.timed_out, timeout_msg
    assert not checker.errors, "\n".join(checker.errors)
    assert checker.missing() == 0, f"{checker.missing()} frames missing"
    assert counts.orphans == 0, f"{counts.orphans} output beats before the first start of frame"
    assert counts.status_err == 0, f"status_err = {counts.status_err:#07b} on a clean stream"
    return stats
