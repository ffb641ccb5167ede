"""The run's record of time: when each pixel's input beat was accepted and its output beat left.

`make sim` writes it into its folder as clocks.npz: for every frame k of the job, in_clock_k and out_clock_k
(H x W, int64; -1 = the beat never came), with clock n the rising edge of the core's clock at or before
n x period_ns of simulation time (the dump's time axis). `make debug`, `make point` and `make wave` read it
to turn a pixel into a time window of the waveform and back.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

RECORD_FILE = "clocks.npz"
MARGIN_CLOCKS = 32          # around a pixel's window in a debugging dump


@dataclass
class Record:
    period_ns: float
    in_clock: list[np.ndarray]       # per frame, H x W
    out_clock: list[np.ndarray]

    def clocks(self, frame: int, x: int, y: int) -> tuple[int, int]:
        """(input accepted, output left) clock of pixel (x, y) of a frame; -1 when that beat never came."""
        if not 0 <= frame < len(self.in_clock):
            raise ValueError(f"frame {frame} is not in the run (frames 0..{len(self.in_clock) - 1})")
        h, w = self.in_clock[frame].shape
        if not (0 <= x < w and 0 <= y < h):
            raise ValueError(f"({x}, {y}) is outside the {w} x {h} frame (X 0..{w - 1}, Y 0..{h - 1})")
        return int(self.in_clock[frame][y, x]), int(self.out_clock[frame][y, x])

    def last_clock(self) -> int:
        return max(int(max(a.max(initial=-1), b.max(initial=-1))) for a, b in zip(self.in_clock, self.out_clock,
                                                                                strict=True))


def write_record(path: Path, times_ns: list[tuple[np.ndarray, np.ndarray]], period_ns: float) -> None:
    """clocks.npz from the testbench's times (ns) of each pixel's input and output beat."""
    arrays: dict[str, np.ndarray] = {"period_ns": np.array(period_ns)}
    for k, (t_in, t_out) in enumerate(times_ns):
        for name, t in (("in", t_in), ("out", t_out)):
            arrays[f"{name}_clock_{k}"] = np.where(t >= 0, np.floor(t / period_ns), -1).astype(np.int64)
    np.savez_compressed(path, **arrays)


def read_record(path: Path) -> Record:
    z = np.load(path)
    n = sum(1 for k in z.files if k.startswith("in_clock_"))
    return Record(float(z["period_ns"]), [z[f"in_clock_{k}"] for k in range(n)],
                  [z[f"out_clock_{k}"] for k in range(n)])


def pixel_window(rec: Record, frame: int, x: int, y: int, ndisp: int, block: int,
                 margin: int = MARGIN_CLOCKS) -> tuple[int, int]:
    """The clocks from the first input beat that pixel (x, y)'s result depends on entering the core (row
    y - block/2 - 1 for the prefilter's row above the window, column x - block/2 - ndisp, both clipped) to
    its output beat leaving it, with a margin; to the end of the run when its output never came."""
    r = block // 2
    x0, y0 = max(0, x - r - ndisp), max(0, y - r - 1)
    first, _ = rec.clocks(frame, x0, y0)
    _, out = rec.clocks(frame, x, y)
    if first < 0:
        first = int(min((a[a >= 0].min() for a in rec.in_clock if (a >= 0).any()), default=0))
    last = out if out >= 0 else rec.last_clock()
    return max(0, first - margin), last + margin
