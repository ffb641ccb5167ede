"""cocotb test of stereo_bm_core in stream mode (toplevel tb/hdl/stream_harness.v): the whole job is
loaded into a simulation-only memory, streamed through the core by HDL (idle cycles and backpressure from
seeded LFSRs), and the output beats come back in one file. No Python runs on each clock, so this is the
fast path for full-size frames; the scoring (tb/checker.py) and the result file are the same as in
tb/benches/core.py, which drives every beat from Python through the cocotb-bus source and sink.

Limits: every frame of a job has the same size and run-time configuration (the harness has one set of
cfg_* inputs); pause kinds none, random (30 %) and heavy (70 %)."""
from __future__ import annotations

import os
import time
from pathlib import Path

import cocotb
import numpy as np
from cocotb.triggers import ClockCycles, First, RisingEdge, Timer

from .. import records
from ..axis_video import ReceivedFrame
from ..bench import pack_pair
from ..checker import FrameChecker
from ..job import FrameSpec, read_job
from ..outcome import RunCounts, beat_record, finish
from ..ports import lr_ports, nbands_default, port_value
from ..runner import STREAM_CLK_HALF_NS, STREAM_MAX_BEATS

HOLD = {"none": 0, "random": 77, "heavy": 179}    # LFSR low byte below this = hold (x / 256 of clocks)
IN_FILE, OUT_FILE, IN_AT_FILE, REC_FILE = "sbm_in.hex", "sbm_out.hex", "sbm_in_at.hex", "sbm_rec.hex"


def input_words(frames: list[FrameSpec]) -> np.ndarray:
    """{tlast, tuser, right, left} per beat, all frames back to back."""
    words = []
    for f in frames:
        h, w = f.left.shape
        beat = pack_pair(f.left, f.right)
        beat[:, w - 1] |= 1 << 17
        beat[0, 0] |= 1 << 16
        words.append(beat.ravel())
    return np.concatenate(words)


def read_words(path: Path) -> list[int]:
    """The words of a $writememh file."""
    lines = [ln.split("//")[0].strip() for ln in path.read_text().splitlines()]
    return [int(v, 16) for v in lines if v and not v.startswith("@")]


def read_output(path: Path) -> np.ndarray:
    """The $writememh file as rows of (cycle, tlast, tuser, data, tnear)."""
    vals = read_words(path)
    out = np.zeros((len(vals), 5), dtype=np.int64)
    for i, v in enumerate(vals):
        out[i] = ((v >> 34) & 0xFFFF_FFFF, (v >> 33) & 1, (v >> 32) & 1, v & 0xFFFF_FFFF, v >> 66)
    return out


def read_records(path: Path) -> list[list[int]]:
    """The record beats ({tlast, tdata[127:0]} words) split into packets on tlast; a last packet without
    tlast is kept (the check reports it)."""
    packets, cur = [], []
    for v in read_words(path):
        cur.append(v & ((1 << 128) - 1))
        if v >> 128:
            packets.append(cur)
            cur = []
    return packets + ([cur] if cur else [])


def read_cycles(path: Path) -> np.ndarray:
    """A $writememh file of 32-bit cycle counts (eight hex digits a word; the line-by-line parse when the
    file also holds comments or addresses)."""
    text = path.read_text()
    if "/" not in text and "@" not in text:
        words = text.split()
        joined = "".join(words)
        if len(joined) == 8 * len(words):
            return np.frombuffer(bytes.fromhex(joined), dtype=">u4").astype(np.int64)
    vals = [ln.split("//")[0].strip() for ln in text.splitlines()]
    return np.array([int(v, 16) for v in vals if v and not v.startswith("@")], dtype=np.int64)


def split_frames(rows: np.ndarray) -> tuple[list[ReceivedFrame], int]:
    """Output beats split on tuser into frames (as the beat-level sink does); beats before the first
    start of frame are orphans."""
    starts = np.flatnonzero(rows[:, 2])
    orphans = int(starts[0]) if len(starts) else len(rows)
    frames = []
    for a, b in zip(starts, [*starts[1:], len(rows)], strict=True):
        seg = rows[a:b]
        frames.append(ReceivedFrame(seg[:, 3].tolist(), seg[:, 0].tolist(), np.flatnonzero(seg[:, 1]).tolist(),
                                    nears=seg[:, 4].tolist()))
    return frames, orphans


def check_job(frames: list[FrameSpec], source_pause: str, sink_pause: str, period_ns: float) -> None:
    f0 = frames[0]
    for i, f in enumerate(frames):
        same = (f.left.shape, f.cap, f.texture, f.uniqueness, f.fb, f.min_disp, f.lr_max_diff, f.near,
                f.min_pixels, f.roi, f.query) == (f0.left.shape, f0.cap, f0.texture, f0.uniqueness, f0.fb,
                                                  f0.min_disp, f0.lr_max_diff, f0.near, f0.min_pixels, f0.roi,
                                                  f0.query)
        if not same:
            raise ValueError(f"stream mode: frame {i} differs from frame 0 in size or configuration; "
                             "use the beat-level test (tb.benches.core) for mixed jobs")
    for kind in (source_pause, sink_pause):
        if kind not in HOLD:
            raise ValueError(f"stream mode supports pause kinds {sorted(HOLD)}, not {kind!r}")
    if period_ns != 2 * STREAM_CLK_HALF_NS:
        raise ValueError(f"stream mode runs the harness's own clock of {2 * STREAM_CLK_HALF_NS} ns, "
                         f"not {period_ns} ns")
    if f0.left.size * len(frames) > STREAM_MAX_BEATS:
        raise ValueError(f"stream mode holds at most {STREAM_MAX_BEATS} beats per job")


@cocotb.test()
async def stream_job(dut):
    frames, settings = read_job(Path(os.environ["SBM_JOB"]))
    check_job(frames, settings.source_pause, settings.sink_pause, settings.period_ns)
    log = dut._log
    log.info("stream mode: seed=%d source_pause=%s sink_pause=%s", settings.seed, settings.source_pause,
             settings.sink_pause)
    words = input_words(frames)
    np.savetxt(IN_FILE, words, fmt="%05x")
    f0 = frames[0]
    h, w = f0.left.shape
    x0, y0, x1, y1 = records.port_values(f0.roi)
    for name, value in (("cfg_near", f0.near), ("cfg_min_pixels", f0.min_pixels), ("cfg_roi_x0", x0),
                        ("cfg_roi_y0", y0), ("cfg_roi_x1", x1), ("cfg_roi_y1", y1), ("cfg_query_x", f0.query[0]),
                        ("cfg_query_y", f0.query[1]),
                        ("cfg_width", w), ("cfg_height", h), ("cfg_cap", f0.cap), ("cfg_texture", f0.texture),
                        ("cfg_uniqueness", f0.uniqueness), ("cfg_fb", f0.fb), ("cfg_min_disp", port_value("min_disp", f0.min_disp)),
                        *zip(("cfg_lr_on", "cfg_lr_max"), lr_ports(f0.lr_max_diff), strict=True),
                        ("n_in", len(words)),
                        ("n_out", len(words)), ("seed", settings.seed & 0xFFFF_FFFF),
                        ("src_hold", HOLD[settings.source_pause]), ("snk_hold", HOLD[settings.sink_pause]),
                        ("load", 0), ("start", 0), ("dump", 0), ("rst", 1)):
        getattr(dut, name).value = value
    await ClockCycles(dut.clk, 4)
    dut.rst.value = 0
    dut.load.value = 1
    await RisingEdge(dut.clk)
    dut.load.value = 0
    dut.start.value = 1
    t0 = time.time()

    slow = (1 + 3 * HOLD[settings.source_pause] / 256) * (1 + 3 * HOLD[settings.sink_pause] / 256)
    limit = int(len(words) * slow * 2 + 20000 + 50 * w)
    step = max(4096, min(limit, 200_000))
    waited, last_report = 0, t0
    done = RisingEdge(dut.done)
    while not dut.done.value and waited < limit:
        await First(done, Timer(step * settings.period_ns, "ns"))   # one callback, not one per clock
        waited += step
        if settings.progress and time.time() - last_report > 5:
            last_report = time.time()
            got = int(dut.got.value)
            rate = got / (last_report - t0)
            log.info("progress: %d / %d output pixels (%.0f px/s), about %.0f s left", got, len(words), rate,
                     (len(words) - got) / rate if rate else float("nan"))
    timed_out = not dut.done.value
    if timed_out:
        dut.dump.value = 1
        await RisingEdge(dut.clk)
        await RisingEdge(dut.clk)
    wall = time.time() - t0
    await Timer(1, "ns")

    rows = read_output(Path(OUT_FILE)) if int(dut.got.value) else np.zeros((0, 5), dtype=np.int64)
    packets = read_records(Path(REC_FILE)) if int(dut.recs.value) else []
    in_at = read_cycles(Path(IN_AT_FILE)) if int(dut.sent.value) else np.zeros(0, dtype=np.int64)
    for scratch in (IN_FILE, OUT_FILE, IN_AT_FILE, REC_FILE):        # the memory images; the result file holds what they held
        Path(scratch).unlink(missing_ok=True)
    received, orphans = split_frames(rows)
    t0_ns = int(dut.t0_ns.value)

    def time_ns(cycle):
        """Cycle c of the harness is the clock edge at t0_ns + (c + 1) x the period."""
        return t0_ns + (cycle + 1) * settings.period_ns

    checker = FrameChecker([f.expected_beats() for f in frames], settings.period_ns, log,
                           corrupt=settings.extra.get("corrupt_output"), time_ns=time_ns, inputs=frames)
    for rf in received:
        checker.on_frame(rf)
    obstacle_errors = records.check_job(frames, int(settings.extra.get("nbands", nbands_default())),
                                        checker.flags, packets)
    for e in obstacle_errors[:10]:
        log.error(e)
    checker.errors += obstacle_errors
    span = int(rows[-1, 0]) + 1 if len(rows) else 0     # clocks from the first input beat to the last output
    in_cycles = int(dut.in_cycles.value)
    status = int(dut.status_err.value)
    counts = RunCounts(pixels=len(words), output_beats=len(rows), cycles=span, input_cycles=in_cycles,
                       input_beats=len(words), status_err=status, wall_s=wall, timed_out=timed_out,
                       orphans=orphans)
    finish(log, counts, frames, checker,
           f"timeout: {len(rows)} of {len(words)} output pixels after {waited} cycles "
           f"(sent {int(dut.sent.value)}, status_err={status:#x})", mode="stream",
           obstacles=[records.as_dict(p) for p in packets],
           record=beat_record(frames, time_ns(in_at).astype(np.int64),
                              [time_ns(c).astype(np.int64) for c in checker.cycles]))
