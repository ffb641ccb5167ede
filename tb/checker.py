"""Scoreboard: compares every received output frame with the model's, pixel for pixel.

It never ends the test by itself (unlike cocotb-bus' Scoreboard.result): it records, and the test asserts
at the end, so that one run reports every frame's mismatch count and the first mismatch in detail.
"""
from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import fcov
from .axis_video import ReceivedFrame


@dataclass
class FrameReport:
    index: int
    shape: tuple[int, int]
    framing_ok: bool
    mismatches: int
    first: str | None = None


@dataclass
class FrameChecker:
    """Callback for AxisVideoSink: frame k is compared with ``expected[k]`` (int arrays of H x W)."""

    expected: list[np.ndarray]
    period_ns: float
    log: logging.Logger
    name: str = "output"
    size_only: set[int] = field(default_factory=set)   # frames checked for size and framing only
    received: list[np.ndarray] = field(default_factory=list)
    cycles: list[np.ndarray] = field(default_factory=list)   # the sink's cycle counter at each received beat
    reports: list[FrameReport] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    # test-only: [frame, x, y] of one output pixel whose disparity is changed as it arrives (JobSettings.extra
    # "corrupt_output"), to show that a wrong pixel is caught and reported where it is
    corrupt: list[int] | None = None
    # the simulation time (ns) of a sink cycle count; None: cycle x period
    time_ns: Callable[[int], float] | None = None
    # the frames' inputs (tb.job.FrameSpec: left, right, settings), for the functional coverage's samples
    inputs: list | None = None
    # the too-close flags (tnear) of each received frame, H x W, None where the sink has no tnear or the
    # framing is wrong
    flags: list = field(default_factory=list)

    def on_frame(self, frame: ReceivedFrame) -> None:
        k = len(self.reports)
        if k >= len(self.expected):
            self.errors.append(f"{self.name}: unexpected extra frame #{k} of {len(frame.data)} beats")
            self.reports.append(FrameReport(k, (0, 0), False, len(frame.data)))
            return
        exp = self.expected[k]
        h, w = exp.shape
        self.cycles.append(np.array(frame.cycles, dtype=np.int64))
        if self.corrupt and self.corrupt[0] == k and self.corrupt[2] * w + self.corrupt[1] < len(frame.data):
            i = self.corrupt[2] * w + self.corrupt[1]
            frame.data[i] = int(frame.data[i]) ^ 0x10      # one pixel's disparity off by 1 px
        framing_ok = len(frame.data) == h * w and frame.lasts == list(range(w - 1, h * w, w)) and \
            (frame.eofs is None or frame.eofs == [h * w - 1])
        if not framing_ok:
            self.errors.append(
                f"{self.name} frame {k}: framing wrong: {len(frame.data)} beats (expected {h * w} = {w} x {h}), "
                f"{len(frame.lasts)} tlast (expected {h}); first tlast at beat {frame.lasts[:1]}; teof at beats "
                f"{frame.eofs} (expected [{h * w - 1}])"
            )
            self.reports.append(FrameReport(k, (h, w), False, h * w))
            self.received.append(np.array(frame.data))
            self.flags.append(None)
            return
        got = np.array(frame.data, dtype=np.int64).reshape(h, w)
        self.received.append(got)
        self.flags.append(np.array(frame.nears, dtype=np.int64).reshape(h, w) if frame.nears is not None else None)
        if fcov.ENABLED and self.inputs is not None and k < len(self.inputs):
            f = self.inputs[k]
            fcov.sample_model_frame(f.left, f.right, f.cap, f.texture, f.uniqueness, f.fb, exp, f.min_disp,
                                    f.lr_max_diff)
        if k in self.size_only:
            self.reports.append(FrameReport(k, (h, w), True, 0))
            return
        bad = np.argwhere(got != exp)
        first = None
        if len(bad):
            y, x = (int(v) for v in bad[0])
            beat = y * w + x
            c = frame.cycles[beat]
            t_ns = self.time_ns(c) if self.time_ns else c * self.period_ns
            first = (f"{self.name} frame {k}: first mismatch at (x={x}, y={y}): expected {self.describe(exp[y, x])}, "
                     f"received {self.describe(got[y, x])}, output beat at {t_ns:.0f} ns (clock {round(t_ns / self.period_ns)})")
            self.errors.append(f"{first}; {len(bad)} mismatching pixels in this frame")
            self.log.error(self.errors[-1])
        self.reports.append(FrameReport(k, (h, w), True, len(bad), first))

    @staticmethod
    def describe(beat) -> str:
        """An output beat {depth, disparity} in words."""
        b = int(beat)
        d = (b & 0xFFFF) - ((b & 0x8000) << 1)
        return f"disparity {d} ({d / 16:g} px), depth {(b >> 16) & 0xFFFF}"

    def missing(self) -> int:
        return len(self.expected) - len(self.reports)

    def summary(self) -> str:
        total = sum(r.mismatches for r in self.reports)
        return f"{self.name}: {len(self.reports)}/{len(self.expected)} frames, {total} mismatching pixels"
