"""The testbench of stereo_bm_core: a TB class that owns clock, reset, source, sink and scoreboard."""
from __future__ import annotations

import logging
import time

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import ClockCycles, RisingEdge, Timer

from . import pause, records
from .axis_video import AxisVideoSink, AxisVideoSource
from .checker import FrameChecker
from .ports import lr_ports, port_value


def drive_lr(dut, lr_max_diff: int) -> None:
    """The left-right check's ports from OpenCV's disp12MaxDiff (tb.ports.lr_ports)."""
    dut.cfg_lr_on.value, dut.cfg_lr_max.value = lr_ports(lr_max_diff)


def pack_pair(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Beat values {right, left} of a frame."""
    return (right.astype(np.int64) << 8) | left.astype(np.int64)


class StereoCoreTB:
    def __init__(self, dut, expected: list[np.ndarray], source_pause: str = "none", sink_pause: str = "none",
                 seed: int = 1, period_ns: float = 10.0):
        self.dut = dut
        self.log = logging.getLogger("cocotb.tb")
        self.log.setLevel(logging.INFO)
        self.period_ns = period_ns
        self.log.info("seed=%d source_pause=%s sink_pause=%s", seed, source_pause, sink_pause)
        dut.rst.value = 1
        dut.err_clear.value = 0
        dut.m_axis_tready.value = 0
        cocotb.start_soon(Clock(dut.clk, period_ns, unit="ns").start())
        self.checker = FrameChecker(expected, period_ns, self.log)
        self.source = AxisVideoSource(dut, "s_axis", dut.clk, pause.make(source_pause, seed))
        self._sink_pause = pause.make(sink_pause, seed + 1)
        self.sink: AxisVideoSink | None = None
        # the obstacle records, read with the pixel sink's kind of backpressure (its own seed)
        self.records = records.RecordSink(dut, dut.clk, pause.make(sink_pause, seed + 2))
        self.set_obstacles()
        self.expected_pixels = sum(e.size for e in expected)

    async def reset(self) -> None:
        self.dut.rst.value = 1
        await ClockCycles(self.dut.clk, 4)
        self.dut.rst.value = 0
        await ClockCycles(self.dut.clk, 2)
        if self.sink is None:   # the sink samples only once the outputs are out of reset (no X)
            self.sink = AxisVideoSink(self.dut, "m_axis", self.dut.clk, self._sink_pause,
                                      callback=self.checker.on_frame, signed=False)
            cocotb.start_soon(self.records.run())

    def set_config(self, width: int, height: int, cap: int, texture: int, uniqueness: int,
                   fb: int = 160_000, min_disp: int = 0, lr_max_diff: int = -1) -> None:
        d = self.dut
        d.cfg_fb.value = fb
        d.cfg_min_disp.value = port_value("min_disp", min_disp)
        drive_lr(d, lr_max_diff)
        d.cfg_width.value = width
        d.cfg_height.value = height
        d.cfg_cap.value = cap
        d.cfg_texture.value = texture
        d.cfg_uniqueness.value = uniqueness

    def set_obstacles(self, near: int = 1000, min_pixels: int = 1, roi=None, query=(0, 0)) -> None:
        """The obstacle settings (models/obstacles.py; tb.job.FrameSpec carries them per frame)."""
        records.drive_settings(self.dut, near, min_pixels, roi, query)

    def check_obstacles(self, frames: list, nbands: int) -> None:
        """Score every frame's too-close flags and record packet; the errors join the pixel checker's."""
        errs = records.check_job(frames, nbands, self.checker.flags, self.records.packets)
        for e in errs[:10]:
            self.log.error(e)
        self.checker.errors += errs

    async def wait_output(self, pixels: int, timeout_cycles: int, progress: bool = False) -> bool:
        """Wait until ``pixels`` output beats arrived; False on timeout (never hangs)."""
        step = 4096
        waited = 0
        t0 = time.time()
        last_report = t0
        while self.sink.beats < pixels:
            if waited >= timeout_cycles:
                return False
            await Timer(step * self.period_ns, "ns")    # one callback, not one per clock edge
            waited += step
            if progress and time.time() - last_report > 5:
                last_report = time.time()
                rate = self.sink.beats / (last_report - t0)
                left = (pixels - self.sink.beats) / rate if rate else float("nan")
                self.log.info("progress: %d / %d output pixels (%.0f px/s), about %.0f s left",
                              self.sink.beats, pixels, rate, left)
        return True

    async def wait_records(self, packets: int, timeout_cycles: int = 20000) -> None:
        """Wait until ``packets`` record packets arrived, or the timeout (the check then reports them missing)."""
        waited = 0
        while len(self.records.packets) < packets and waited < timeout_cycles:
            await ClockCycles(self.dut.clk, 64)
            waited += 64

    def sink_time_ns(self, cycle):
        """The simulation time (ns) of a sink cycle count (an int or an array of them)."""
        snk = self.sink
        if snk is None or snk.first_cycle is None:
            return cycle * self.period_ns
        return snk.first_ns + (cycle - snk.first_cycle) * self.period_ns

    def source_times_ns(self) -> np.ndarray:
        """The simulation time (ns) of every accepted input beat, in order."""
        src = self.source
        if src.first_cycle is None:
            return np.zeros(0, dtype=np.int64)
        c = np.array(src.accepted, dtype=np.int64)
        return np.rint(src.first_ns + (c - src.first_cycle) * self.period_ns).astype(np.int64)

    async def settle(self, cycles: int = 64) -> None:
        await ClockCycles(self.dut.clk, cycles)
        await RisingEdge(self.dut.clk)
