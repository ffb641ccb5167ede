"""Directed framing-fault tests of stereo_bm_core: every fault has a defined outcome (README, "Framing
faults"), never a hang, never an output frame of the wrong size, and clean frames after it are bit-exact.

Core parameters come from SBM_PARAMS (JSON: NDISP, BLOCK, MAX_WIDTH, PREFILTER), set by tb/runner.py from the build's parameters."""
from __future__ import annotations

import json
import os
from dataclasses import replace

import cocotb
import numpy as np
from cocotb.triggers import ClockCycles, ReadOnly, RisingEdge

from models.depth import depth_from_disparity
from models.stereobm import BMConfig, block_match
from models.synthetic import random_dot_pair

from .. import fcov
from ..axis_video import AxisVideoSink, Beat
from ..bench import StereoCoreTB, pack_pair
from ..job import DEFAULT_FB, FrameSpec, pack
from ..ports import prefilter_of

PARAMS = json.loads(os.environ.get("SBM_PARAMS", '{"NDISP": 16, "BLOCK": 5, "MAX_WIDTH": 64, "PREFILTER": 1}'))
PREFILTER = prefilter_of(PARAMS)    # (name, size) of the build's prefilter
CFG = BMConfig(ndisp=PARAMS["NDISP"], block=PARAMS["BLOCK"], prefilter=PREFILTER[0], prefilter_size=PREFILTER[1])
W = CFG.ndisp - 1 + 2 * CFG.radius + 21
H = CFG.block + 7
ERR_CFG, ERR_SHORT, ERR_LONG, ERR_SOF, ERR_ORPHAN = 1, 2, 4, 8, 16


def make_frame(seed: int, w: int = W, h: int = H, min_disp: int = 0):
    cfg = replace(CFG, min_disp=min_disp)
    pair = random_dot_pair(w, h, max_disp=cfg.max_disp, seed=seed, dot_levels=64)
    disp = block_match(pair.left, pair.right, cfg)
    return pair.left, pair.right, pack(disp, depth_from_disparity(disp, DEFAULT_FB, invalid=cfg.invalid))


def beats(left: np.ndarray, right: np.ndarray) -> list[list[Beat]]:
    """Beats of a frame, one list per line."""
    v = pack_pair(left, right)
    h, w = v.shape
    return [[Beat(int(v[y, x]), user=(x == 0 and y == 0), last=(x == w - 1)) for x in range(w)] for y in range(h)]


def flat(lines: list[list[Beat]]) -> list[Beat]:
    return [b for line in lines for b in line]


def hold_sink(tb: StereoCoreTB, on: bool) -> dict:
    """The sink's tready held low while the returned dict's "on" is True (set before tb.reset())."""
    hold = {"on": on}

    def gate():
        while True:
            yield hold["on"]

    tb._sink_pause = gate()
    return hold


async def run_case(dut, segments, expected, size_only=(), expect_err=0, gap_cycles=0, inputs=None):
    """segments: list of (width, height, beats) or (width, height, beats, min_disp[, lr_max_diff]) sent back to
    back with cfg set to (width, height), minDisparity (default 0) and disp12MaxDiff (default -1, off); inputs:
    the frames' FrameSpecs, for the functional coverage's samples."""
    tb = StereoCoreTB(dut, expected, seed=1)
    tb.checker.size_only = set(size_only)
    tb.checker.inputs = inputs
    tb.set_config(segments[0][0], segments[0][1], CFG.cap, CFG.texture, CFG.uniqueness)
    await tb.reset()
    for w, h, bs, *more in segments:
        tb.set_config(w, h, CFG.cap, CFG.texture, CFG.uniqueness, min_disp=more[0] if more else 0,
                      lr_max_diff=more[1] if len(more) > 1 else -1)
        await tb.source.send(bs)
        if gap_cycles:
            await ClockCycles(dut.clk, gap_cycles)
    pixels = sum(e.size for e in expected)
    done = await tb.wait_output(pixels, 20 * pixels + 5000)
    await ClockCycles(dut.clk, 4 * W + 200)   # any extra (wrong) output would arrive by now
    tb.sink.flush()
    assert done, f"timeout: {tb.sink.beats} of {pixels} output pixels"
    assert not tb.checker.errors, "\n".join(tb.checker.errors)
    assert tb.checker.missing() == 0
    assert tb.sink.beats == pixels, f"{tb.sink.beats} output beats, expected {pixels}"
    fcov.export()
    assert int(dut.busy.value) == 0, "core still busy after the stream ended"
    err = int(dut.status_err.value)
    assert err == expect_err, f"status_err = {err:#07b}, expected {expect_err:#07b}"
    return tb


@cocotb.test()
async def clean_frames_with_idle_gap(dut):
    """Reference: clean frames, with a gap long enough that the core flushes on its own."""
    a, b = make_frame(1), make_frame(2)
    await run_case(dut, [(W, H, flat(beats(*a[:2]))), (W, H, flat(beats(*b[:2])))], [a[2], b[2]],
                   gap_cycles=300)


@cocotb.test()
async def short_line(dut):
    a, b, c = make_frame(3), make_frame(4), make_frame(5)
    lines = beats(*b[:2])
    lines[3] = lines[3][:-6]
    lines[3][-1].last = True
    await run_case(dut, [(W, H, flat(beats(*a[:2]))), (W, H, flat(lines)), (W, H, flat(beats(*c[:2])))],
                   [a[2], b[2], c[2]], size_only={1}, expect_err=ERR_SHORT)


@cocotb.test()
async def long_line(dut):
    a, b = make_frame(6), make_frame(7)
    lines = beats(*a[:2])
    lines[2][-1].last = False
    lines[2] += [Beat(0x1234), Beat(0x55AA), Beat(7, last=True)]
    await run_case(dut, [(W, H, flat(lines)), (W, H, flat(beats(*b[:2])))], [a[2], b[2]],
                   size_only={0}, expect_err=ERR_LONG)


@cocotb.test()
async def long_last_line_then_next_frame(dut):
    """Extra pixels after the last line: dropped up to tlast; the frame itself stays bit-exact."""
    a, b = make_frame(8), make_frame(9)
    lines = beats(*a[:2])
    lines[-1][-1].last = False
    lines[-1] += [Beat(1), Beat(2, last=True)]
    await run_case(dut, [(W, H, flat(lines)), (W, H, flat(beats(*b[:2])))], [a[2], b[2]], expect_err=ERR_LONG)


@cocotb.test()
async def long_last_line_rest_after_the_flush(dut):
    """The rest of a long last line that comes after the frame has flushed (a gap longer than FLUSH_WAIT):
    dropped up to its tlast like any long line's, flagged long only, not orphan."""
    a, b = make_frame(20), make_frame(21)
    lines = beats(*a[:2])
    lines[-1][-1].last = False
    rest = [Beat(1), Beat(2), Beat(3, last=True)]
    await run_case(dut, [(W, H, flat(lines)), (W, H, rest), (W, H, flat(beats(*b[:2])))], [a[2], b[2]],
                   expect_err=ERR_LONG, gap_cycles=300)


@cocotb.test()
async def busy_until_the_output_port_is_empty(dut):
    """busy stays high while the output port holds a frame's last beats under backpressure and falls only
    after they have left, so a reset on busy low loses nothing."""
    a = make_frame(22)
    tb = StereoCoreTB(dut, [a[2]], seed=1)
    hold = hold_sink(tb, False)
    tb.set_config(W, H, CFG.cap, CFG.texture, CFG.uniqueness)
    await tb.reset()
    await tb.source.send(flat(beats(*a[:2])))
    total = a[2].size
    for _ in range(20 * total + 5000):
        await RisingEdge(dut.clk)
        if tb.sink.beats >= total - 2:
            break
    hold["on"] = True
    await ClockCycles(dut.clk, 8 * W + 200)         # the input side drains and flushes meanwhile
    await ReadOnly()
    held = total - tb.sink.beats
    assert held > 0, "the sink took every beat: the hold came too late"
    assert int(dut.m_axis_tvalid.value) == 1, "no beat waits at the port"
    assert int(dut.busy.value) == 1, f"busy low with {held} beat(s) still in the output port"
    await RisingEdge(dut.clk)
    hold["on"] = False
    assert await tb.wait_output(total, 1000), f"{tb.sink.beats} of {total} output beats"
    await ClockCycles(dut.clk, 4)
    await ReadOnly()
    assert int(dut.busy.value) == 0, "busy high after the last beat left"
    assert not tb.checker.errors, "\n".join(tb.checker.errors)


@cocotb.test()
async def busy_low_after_a_dropped_frame(dut):
    """A frame dropped for its configuration leaves the core idle for busy: waiting for the next start of
    frame, it holds nothing that a reset would lose."""
    tb = StereoCoreTB(dut, [], seed=1)
    wide_w = PARAMS["MAX_WIDTH"] + 5
    wide = np.random.default_rng(23).integers(0, 256, (2, 6, wide_w), dtype=np.uint8)
    tb.set_config(wide_w, 6, CFG.cap, CFG.texture, CFG.uniqueness)
    await tb.reset()
    await tb.source.send(flat(beats(*wide)))
    await ClockCycles(dut.clk, 4 * W + 200)
    await ReadOnly()
    assert int(dut.status_err.value) == ERR_CFG
    assert int(dut.busy.value) == 0, "busy high after a dropped frame, with nothing in flight"
    assert tb.sink.beats == 0


@cocotb.test()
async def descriptor_fifo_full(dut):
    """A reader that stalls while small frames keep coming: the output side's descriptor FIFO fills, the input
    side waits for it (no descriptor is lost), and every frame comes out exact once the reader reads."""
    w, h = CFG.block + 1, CFG.block + 1          # no valid pixel: the result FIFO stays empty, the descriptors queue
    rng = np.random.default_rng(25)
    frames = [tuple(rng.integers(0, 256, (h, w), dtype=np.uint8) for _ in range(2)) for _ in range(5)]
    specs = [FrameSpec(lf, rf, block_match(lf, rf, CFG), CFG.cap, CFG.texture, CFG.uniqueness, DEFAULT_FB)
             for lf, rf in frames]
    tb = StereoCoreTB(dut, [s.expected_beats() for s in specs], seed=1)
    hold = hold_sink(tb, True)
    tb.set_config(w, h, CFG.cap, CFG.texture, CFG.uniqueness)
    await tb.reset()
    sending = cocotb.start_soon(tb.source.send([b for lf, rf in frames for b in flat(beats(lf, rf))]))
    await ClockCycles(dut.clk, 40 * w * h + 400)
    assert tb.sink.beats == 0
    assert not sending.done(), "all five frames were taken in with the reader stalled: no descriptor FIFO filled"
    hold["on"] = False
    await sending
    assert await tb.wait_output(5 * w * h, 20000), f"{tb.sink.beats} of {5 * w * h} output beats"
    await ClockCycles(dut.clk, 4 * W + 200)
    tb.sink.flush()
    assert not tb.checker.errors, "\n".join(tb.checker.errors)
    assert tb.checker.missing() == 0 and int(dut.status_err.value) == 0


@cocotb.test()
async def tallest_frame(dut):
    """The tallest frame the size inputs allow (2^DIM_W - 1 rows) at the smallest width: the row counters'
    top bits, the last rows and the flush at that height."""
    h = (1 << PARAMS.get("DIM_W", 12)) - 1
    w = CFG.block + 1
    rng = np.random.default_rng(24)
    left, right = (rng.integers(0, 256, (h, w), dtype=np.uint8) for _ in range(2))
    disp = block_match(left, right, CFG)
    spec = FrameSpec(left, right, disp, CFG.cap, CFG.texture, CFG.uniqueness, DEFAULT_FB)
    await run_case(dut, [(w, h, flat(beats(left, right)))], [spec.expected_beats()], inputs=[spec])


@cocotb.test()
async def start_of_frame_inside_a_frame(dut):
    a, b = make_frame(10), make_frame(11, w=W - 3)
    cut = flat(beats(*a[:2]))[: 4 * W + 7]
    await run_case(dut, [(W, H, cut), (W - 3, H, flat(beats(*b[:2])))], [a[2], b[2]],
                   size_only={0}, expect_err=ERR_SOF)


@cocotb.test()
async def pixels_before_start_of_frame(dut):
    a = make_frame(12)
    orphans = [Beat(i * 3) for i in range(9)] + [Beat(5, last=True)]
    await run_case(dut, [(W, H, orphans + flat(beats(*a[:2])))], [a[2]], expect_err=ERR_ORPHAN)


@cocotb.test()
async def configuration_out_of_range(dut):
    """A frame wider than MAX_WIDTH, and one lower than BLOCK+1 rows: dropped, no output, flagged."""
    rng = np.random.default_rng(13)
    wide_w = PARAMS["MAX_WIDTH"] + 5
    wide = rng.integers(0, 256, (2, 6, wide_w), dtype=np.uint8)
    low = rng.integers(0, 256, (2, CFG.block, W), dtype=np.uint8)
    a = make_frame(15)
    await run_case(dut, [(wide_w, 6, flat(beats(*wide))), (W, CFG.block, flat(beats(*low))),
                         (W, H, flat(beats(*a[:2])))], [a[2]], expect_err=ERR_CFG)


@cocotb.test()
async def min_disparity_out_of_range(dut):
    """A minDisparity above MIN_DISP_MAX, or below MIN_DISP_MIN (-1 in a build without negative ones), is a
    configuration fault (the frame dropped); the largest one allowed computes, and the frame after it with
    minDisparity 0 too."""
    top, low = PARAMS.get("MIN_DISP_MAX", 0), PARAMS.get("MIN_DISP_MIN", 0)
    w = W + top
    rng = np.random.default_rng(19)
    bad, bad_low = rng.integers(0, 256, (2, 2, H, w), dtype=np.uint8)
    a, b = make_frame(20, w, min_disp=top), make_frame(21, w)
    await run_case(dut, [(w, H, flat(beats(*bad)), top + 1), (w, H, flat(beats(*bad_low)), low - 1),
                         (w, H, flat(beats(*a[:2])), top), (w, H, flat(beats(*b[:2])), 0)], [a[2], b[2]],
                   expect_err=ERR_CFG)


@cocotb.test()
async def left_right_check_in_a_build_without_it(dut):
    """A frame asking for the left-right check (cfg_lr_on) of a build without it (LR_CHECK = 0) is a
    configuration fault, the frame dropped; the frame after it, with the check off, computes. (A build with
    the check computes both, the first one checked.)"""
    rng = np.random.default_rng(23)
    asks = rng.integers(0, 256, (2, H, W), dtype=np.uint8)
    b = make_frame(22)
    if PARAMS.get("LR_CHECK", 0):
        disp = block_match(asks[0], asks[1], replace(CFG, lr_max_diff=1))
        checked = pack(disp, depth_from_disparity(disp, DEFAULT_FB, invalid=CFG.invalid))
        await run_case(dut, [(W, H, flat(beats(*asks)), 0, 1), (W, H, flat(beats(*b[:2])))], [checked, b[2]])
    else:
        await run_case(dut, [(W, H, flat(beats(*asks)), 0, 1), (W, H, flat(beats(*b[:2])))], [b[2]],
                       expect_err=ERR_CFG)


@cocotb.test()
async def err_clear_resets_the_flags(dut):
    a = make_frame(16)
    tb = await run_case(dut, [(W, H, [Beat(1, last=True)] + flat(beats(*a[:2])))], [a[2]], expect_err=ERR_ORPHAN)
    dut.err_clear.value = 1
    await ClockCycles(dut.clk, 1)
    dut.err_clear.value = 0
    await ClockCycles(dut.clk, 1)
    assert int(dut.status_err.value) == 0
    del tb


@cocotb.test()
async def reset_inside_a_frame(dut):
    """A one-clock reset in the middle of a frame: that frame is dropped (no output of it), the core takes
    no beat while it is in reset (rst is registered: from the clock after rst rises to the clock after it
    falls), and beats offered from the clock rst falls are all taken after it: a pixel before the frame
    (which the idle core would take at once) is flagged as an orphan, and the frame comes out bit-exact."""
    a, b = make_frame(17), make_frame(18)
    tb = StereoCoreTB(dut, [b[2]], seed=1)
    tb.set_config(W, H, CFG.cap, CFG.texture, CFG.uniqueness)
    dut.rst.value = 1
    await ClockCycles(dut.clk, 4)
    dut.rst.value = 0
    await ClockCycles(dut.clk, 2)
    # no sink yet and m_tready low: whatever of frame a reaches the output side stays in the core
    await tb.source.send(flat(beats(*a[:2]))[: 2 * W + 5])
    await ClockCycles(dut.clk, 3)
    dut.rst.value = 1
    await RisingEdge(dut.clk)                    # rst sampled high here; the core is in reset after the next
    await RisingEdge(dut.clk)
    dut.rst.value = 0
    tb.sink = AxisVideoSink(dut, "m_axis", dut.clk, callback=tb.checker.on_frame, signed=False)
    sending = cocotb.start_soon(tb.source.send([Beat(0x0101, last=True)] + flat(beats(*b[:2]))))
    await ReadOnly()
    assert int(dut.s_axis_tvalid.value) == 1
    assert int(dut.s_axis_tready.value) == 0, "s_axis_tready high while the core is in reset"
    await sending
    done = await tb.wait_output(b[2].size, 20 * b[2].size + 5000)
    await ClockCycles(dut.clk, 4 * W + 200)
    tb.sink.flush()
    assert done, f"timeout: {tb.sink.beats} of {b[2].size} output pixels"
    assert not tb.checker.errors, "\n".join(tb.checker.errors)
    assert tb.sink.beats == b[2].size, f"{tb.sink.beats} output beats, expected {b[2].size} (frame a leaked?)"
    err = int(dut.status_err.value)
    assert err == ERR_ORPHAN, f"status_err = {err:#07b}, expected {ERR_ORPHAN:#07b} (the pixel before the frame)"


@cocotb.test()
async def record_reader_that_does_not_read(dut):
    """The obstacle record reader holds m_rec_tready low through four frames: every frame's pixels still leave,
    exact, without waiting for it; the first frame's records stay held, the next three frames' are dropped
    (rec_drop pulses three times) and busy stays high while records wait. Released, the reader gets frame 0's
    records, then a fifth frame's records carry frame number 4."""
    from models.obstacles import ObstacleConfig

    from .. import records
    from ..job import unpack

    frames = [make_frame(30 + i) for i in range(5)]
    tb = StereoCoreTB(dut, [f[2] for f in frames], seed=1)
    held = {"on": True}

    def gate():
        while True:
            yield held["on"]

    tb.records.pause = gate()
    near = 20000                     # DEFAULT_FB over 8 px: the disparities above 8 px are too close
    tb.set_obstacles(near=near, min_pixels=3, query=(W - 5, 3))
    tb.set_config(W, H, CFG.cap, CFG.texture, CFG.uniqueness)
    await tb.reset()
    drops = {"n": 0}

    async def count_drops():
        rise = RisingEdge(dut.rec_drop)
        while True:
            await rise
            drops["n"] += 1

    cocotb.start_soon(count_drops())
    for f in frames[:4]:
        await tb.source.send(pack_pair(f[0], f[1]))
    pixels = 4 * W * H
    assert await tb.wait_output(pixels, 20 * pixels + 5000), f"the pixels waited: {tb.sink.beats} of {pixels}"
    await ClockCycles(dut.clk, 50)
    assert drops["n"] == 3, f"rec_drop pulsed {drops['n']} times, expected 3 (frames 1, 2, 3)"
    assert tb.records.packets == [] and int(dut.busy.value) == 1, "records must wait, and busy say so"
    held["on"] = False
    await ClockCycles(dut.clk, 40)
    await tb.source.send(pack_pair(frames[4][0], frames[4][1]))
    assert await tb.wait_output(pixels + W * H, 20 * W * H + 5000)
    await tb.wait_records(2)
    await ClockCycles(dut.clk, 20)
    tb.sink.flush()
    assert not tb.checker.errors, "\n".join(tb.checker.errors)
    cfg = ObstacleConfig(PARAMS.get("NBANDS", 8), near, 3, None, (W - 5, 3))
    got = [records.decode_packet(p)[1].frame for p in tb.records.packets]
    assert got == [0, 4], f"record packets of frames {got}, expected [0, 4]"
    for k, packet in zip((0, 4), tb.records.packets, strict=True):
        disp, depth = unpack(frames[k][2])
        errs = records.check_frame(k, disp.reshape(H, W), depth.reshape(H, W), cfg, tb.checker.flags[k], packet)
        assert not errs, errs
    assert sum(tb.checker.flags[0].ravel()) > 0, "the threshold flags no pixel: the test would check nothing"
    assert int(dut.busy.value) == 0
    fcov.export()


@cocotb.test()
async def records_follow_the_last_pixel(dut):
    """With readers that never stall, a frame's first record is offered within 6 clocks of its last pixel
    leaving the core, and its NBANDS + 1 records come one a clock (the README's bound)."""
    f = make_frame(40)
    tb = StereoCoreTB(dut, [f[2]], seed=1)
    tb.set_config(W, H, CFG.cap, CFG.texture, CFG.uniqueness)
    await tb.reset()
    await tb.source.send(pack_pair(f[0], f[1]))
    assert await tb.wait_output(W * H, 20 * W * H + 5000)
    await tb.wait_records(1)
    tb.sink.flush()
    last_pixel_ns = tb.sink_time_ns(tb.checker.cycles[0][-1])
    nbands = PARAMS.get("NBANDS", 8)
    clocks = [round((t - last_pixel_ns) / tb.period_ns) for t in tb.records.times_ns]
    assert len(clocks) == nbands + 1, clocks
    assert 0 < clocks[0] <= 6, f"the first record came {clocks[0]} clocks after the last pixel"
    assert clocks == list(range(clocks[0], clocks[0] + nbands + 1)), clocks
    tb.log.info("records at clocks %s after the frame's last pixel", clocks)
    fcov.export()
