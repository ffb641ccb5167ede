"""Functional coverage of stereo_bm_core (cocotb-coverage): cover points and crosses sampled by the
monitors (tb/axis_video.py: input gaps, output stalls), the scoreboards (tb/checker.py, tb/benches/fuzz.py:
frame sizes, settings and output classes) and the fuzzer's framing model (faults, resets).

Sampling is on when SBM_FCOV_DIR names a folder (make coverage sets it); each simulator process then writes
its coverage database there as YAML (``export``), and cli/coverage.py merges them. Every bin below must be
hit over make coverage's runs, except those in UNREACHABLE, each with its argument.
"""
from __future__ import annotations

import bisect
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FCOV_ENV = "SBM_FCOV_DIR"
ENABLED = bool(os.environ.get(FCOV_ENV))
PARAMS = json.loads(os.environ.get("SBM_PARAMS", "{}")) or {"BLOCK": 5}   # the build's (tb/runner.py)

# ---- bins (labels); each function below maps a sample to them
WIDTH_BINS = ["smallest (BLOCK+1)", "odd", "even, not a power of two", "power of two", "compiled maximum"]
HEIGHT_BINS = ["smallest (BLOCK+1)", "odd", "even, not a power of two", "power of two", "largest (2^DIM_W-1)"]
NDISP_BINS = [16, 32, 64]           # the core builds of make test (tests/test_rtl_core.py's sweep, A, B)
BLOCK_BINS = [5, 9, 15]
CAP_BINS = ["1", "2..62", "63"]
ON_BINS = ["0 (off)", "on"]
FB_BINS = ["small (< 2^10)", "medium", "large (>= 2^20)", "saturating (2^24-1)"]
MIN_DISP_BINS = ["0", "inside the range", "the build's largest (MIN_DISP_MAX)", "negative (MIN_DISP_MIN < 0)"]
LR_BINS = ["off", "0", "1..254", "255 (the port's largest)"]         # disp12MaxDiff (LR_CHECK = 1 builds)
OUTPUT_BINS = ["valid", "invalid: border", "invalid: texture", "invalid: uniqueness", "argmin tie",
               "disparity 0 (low end, no refinement)", "refined next to the low end (best = 1)",
               "refined next to the high end (best = NDISP-2)", "disparity NDISP-1 (high end, no refinement)",
               "depth saturated (65535)", "depth zero (disparity 0)"]
POSITION_BINS = ["first column", "last column", "first row", "last row", "line buffers filling (row < BLOCK)",
                 "middle", "frame boundary", "during a flush"]
STALL_BINS = ["1 clock", "2..8 clocks", "9..FIFO_DEPTH clocks", "longer than the FIFO"]
B2B_BINS = ["back to back (the start's own wait)", "below the flush wait", "above the flush wait"]
# a start-of-frame beat waits two clocks before sbm_input_ctrl accepts it (README, "cfg_* are registered twice"):
# the smallest gap from a frame's last beat to the next frame's first is 1 + START_WAIT clocks
START_WAIT = 2
FAULT_CLASSES = ["cfg", "short", "long", "sof", "orphan"]
FAULT_POSITIONS = ["outside a frame", "first row", "middle row", "last row"]
# a cfg fault and an orphan pixel exist only outside a frame; short, long and sof only inside one
FAULT_BINS = [("cfg", "outside a frame"), ("orphan", "outside a frame")] + [
    (c, p) for c in ("short", "long", "sof") for p in FAULT_POSITIONS[1:]]
INPUT_STATES = ["IDLE", "RUN", "PADL", "PADF", "END", "FLUSH", "DROP"]   # sbm_input_ctrl's S_* in order
OBSTACLE_BINS = ["a band without a counted pixel", "every band with a counted pixel", "a blocked band",
                 "too-close pixels, not blocked", "no pixel counted", "a region narrower than the frame",
                 "query valid", "query inside, invalid", "query outside the frame",
                 "records dropped (a frame number skipped)"]

# Bins that no run can hit, with the reason (cli/coverage.py accepts these, and only these, unhit).
UNREACHABLE: dict[str, str] = {}


def _is_pow2(v: int) -> bool:
    return v > 0 and v & (v - 1) == 0


def size_class(v: int, smallest: int, largest: int) -> str:
    if v == smallest:
        return "smallest (BLOCK+1)"
    if v == largest:
        return "compiled maximum"
    if _is_pow2(v):
        return "power of two"
    return "odd" if v % 2 else "even, not a power of two"


def height_class(v: int, smallest: int, dim_w: int) -> str:
    c = size_class(v, smallest, (1 << dim_w) - 1)
    return "largest (2^DIM_W-1)" if c == "compiled maximum" else c


def cap_class(cap: int) -> str:
    return "1" if cap == 1 else "63" if cap == 63 else "2..62"


def min_disp_class(min_disp: int, min_disp_max: int) -> str:
    if min_disp == 0:
        return MIN_DISP_BINS[0]
    if min_disp < 0:
        return MIN_DISP_BINS[3]
    return MIN_DISP_BINS[2] if min_disp == min_disp_max else MIN_DISP_BINS[1]


def lr_class(lr_max_diff: int) -> str:
    if lr_max_diff < 0:
        return LR_BINS[0]
    return LR_BINS[1] if lr_max_diff == 0 else LR_BINS[3] if lr_max_diff >= 255 else LR_BINS[2]


def fb_class(fb: int) -> str:
    if fb == (1 << 24) - 1:
        return "saturating (2^24-1)"
    if fb < 1 << 10:
        return "small (< 2^10)"
    return "large (>= 2^20)" if fb >= 1 << 20 else "medium"


def stall_class(n: int, fifo_depth: int) -> str:
    if n == 1:
        return "1 clock"
    if n <= 8:
        return "2..8 clocks"
    return "9..FIFO_DEPTH clocks" if n <= fifo_depth else "longer than the FIFO"


def positions(x: int, y: int, w: int, h: int, block: int) -> set[str]:
    """The position classes of raster position (x, y) in a w x h frame."""
    out = set()
    if x == 0:
        out.add("first column")
    if x == w - 1:
        out.add("last column")
    if y == 0:
        out.add("first row")
    if y == h - 1:
        out.add("last row")
    if y < block:
        out.add("line buffers filling (row < BLOCK)")
    if not out:
        out.add("middle")
    return out


# ---- samples

@dataclass
class FrameSample:
    """One scored output frame."""

    width: int
    height: int
    ndisp: int
    block: int
    max_width: int
    dim_w: int
    cap: int
    texture: int
    uniqueness: int
    fb: int
    classes: set[str] = field(default_factory=set)
    min_disp: int = 0
    min_disp_max: int = 0
    lr_max_diff: int = -1


def _cp():
    from cocotb_coverage.coverage import CoverCross, CoverPoint, coverage_section

    def member(v, b):
        return b in v

    return coverage_section(
        CoverPoint("sbm.frame.width", xf=lambda s: size_class(s.width, s.block + 1, s.max_width), bins=WIDTH_BINS),
        CoverPoint("sbm.frame.height", xf=lambda s: height_class(s.height, s.block + 1, s.dim_w), bins=HEIGHT_BINS),
        CoverPoint("sbm.build.ndisp", xf=lambda s: s.ndisp, bins=NDISP_BINS),
        CoverPoint("sbm.build.block", xf=lambda s: s.block, bins=BLOCK_BINS),
        CoverPoint("sbm.setting.cap", xf=lambda s: cap_class(s.cap), bins=CAP_BINS),
        CoverPoint("sbm.setting.texture", xf=lambda s: ON_BINS[s.texture > 0], bins=ON_BINS),
        CoverPoint("sbm.setting.uniqueness", xf=lambda s: ON_BINS[s.uniqueness > 0], bins=ON_BINS),
        CoverPoint("sbm.setting.fb", xf=lambda s: fb_class(s.fb), bins=FB_BINS),
        CoverPoint("sbm.setting.min_disp", xf=lambda s: min_disp_class(s.min_disp, s.min_disp_max),
                   bins=MIN_DISP_BINS),
        CoverPoint("sbm.setting.lr", xf=lambda s: lr_class(s.lr_max_diff), bins=LR_BINS),
        CoverPoint("sbm.output.class", xf=lambda s: s.classes, bins=OUTPUT_BINS, rel=member, inj=False),
        CoverCross("sbm.cross.cap_x_fb", items=["sbm.setting.cap", "sbm.setting.fb"]),
        CoverCross("sbm.cross.texture_x_uniqueness", items=["sbm.setting.texture", "sbm.setting.uniqueness"]),
    )


_frame_section = None


def sample_frame(s: FrameSample) -> None:
    global _frame_section
    if _frame_section is None:
        _frame_section = _cp()(lambda s: None)
    _frame_section(s)


def _single(name: str, bins: list, multi: bool = False):
    from cocotb_coverage.coverage import CoverPoint
    if multi:
        return CoverPoint(name, xf=lambda v: v, bins=bins, rel=lambda v, b: b in v, inj=False)(lambda v: None)
    return CoverPoint(name, xf=lambda v: v, bins=bins)(lambda v: None)


_points: dict[str, object] = {}


def _point(name: str, bins: list, multi: bool = False):
    if name not in _points:
        _points[name] = _single(name, bins, multi)
    return _points[name]


def sample_input_gap(where: set[str]) -> None:
    _point("sbm.input.gap_position", POSITION_BINS, multi=True)(where)


def frame_gap_class(gap: int, flush_wait: int) -> str:
    """gap: clocks between a frame's last accepted beat and the next frame's first."""
    return B2B_BINS[0] if gap <= 1 + START_WAIT else B2B_BINS[1] if gap <= flush_wait else B2B_BINS[2]


def sample_back_to_back(gap: int, flush_wait: int) -> None:
    _point("sbm.input.frame_gap", B2B_BINS)(frame_gap_class(gap, flush_wait))


def sample_output_stall(where: set[str], length: int, fifo_depth: int) -> None:
    _point("sbm.output.stall_position", POSITION_BINS, multi=True)(where)
    _point("sbm.output.stall_length", STALL_BINS)(stall_class(length, fifo_depth))


def sample_fault(fault: str, position: str) -> None:
    _point("sbm.framing.fault_x_position", FAULT_BINS)((fault, position))


def sample_reset_state(state: int) -> None:
    if 0 <= state < len(INPUT_STATES):
        _point("sbm.reset.input_state", INPUT_STATES)(INPUT_STATES[state])


def obstacle_classes(bands: list, frame, width: int, height: int, roi, query) -> set[str]:
    """The classes of one frame's obstacle records (models/obstacles.py's, as the scoreboard expects them)."""
    out = set()
    out.add("every band with a counted pixel" if all(b.x >= 0 for b in bands) else "a band without a counted pixel")
    if any(b.blocked for b in bands):
        out.add("a blocked band")
    if any(b.near_count and not b.blocked for b in bands):
        out.add("too-close pixels, not blocked")
    if frame.counted == 0:
        out.add("no pixel counted")
    if roi is not None and (roi[0] > 0 or roi[2] < width):
        out.add("a region narrower than the frame")
    inside = 0 <= query[0] < width and 0 <= query[1] < height
    out.add("query valid" if frame.query_valid else "query inside, invalid" if inside else "query outside the frame")
    return out


def sample_obstacles(classes: set[str]) -> None:
    _point("sbm.obstacles.frame_class", OBSTACLE_BINS, multi=True)(classes)


def sample_model_frame(left: np.ndarray, right: np.ndarray, cap: int, texture: int, uniqueness: int, fb: int,
                       expected: np.ndarray, min_disp: int = 0, lr_max_diff: int = -1) -> None:
    """A frame the scoreboard scored (expected: its model output beats, H x W): its size, the build, its
    settings and its output classes."""
    from models.stereobm import BMConfig

    from .job import unpack
    from .ports import prefilter_of

    disp, depth = unpack(expected)

    p = PARAMS
    prefilter, size = prefilter_of(p)
    cfg = BMConfig(ndisp=p["NDISP"], block=p["BLOCK"], prefilter=prefilter, prefilter_size=size,
                   cap=cap, texture=texture, uniqueness=uniqueness, subpixel=bool(p.get("SUBPIXEL", 1)),
                   min_disp=min_disp, lr_max_diff=lr_max_diff)
    h, w = left.shape
    sample_frame(FrameSample(w, h, cfg.ndisp, cfg.block, p.get("MAX_WIDTH", 640), p.get("DIM_W", 12), cap,
                             texture, uniqueness, fb, output_classes(left, right, cfg, disp, depth), min_disp,
                             p.get("MIN_DISP_MAX", 0), lr_max_diff))


# ---- output classes from the model's intermediate results

def output_classes(left: np.ndarray, right: np.ndarray, cfg, disp: np.ndarray, depth: np.ndarray) -> set[str]:
    """Which of OUTPUT_BINS a frame's model output holds (cfg: models.stereobm.BMConfig)."""
    from models.stereobm import decide, prefilter, sad_volume, texture_sums

    out: set[str] = set()
    h, w = left.shape
    r, nd = cfg.radius, cfg.ndisp
    x_lo, x_hi = cfg.valid_columns(w)                       # OpenCV's valid columns (minDisparity's borders)
    low = 16 * cfg.min_disp                                 # the range's low end (disparity minDisparity)
    valid = disp != cfg.invalid
    if valid.any():
        out.add("valid")
    inside = np.zeros((h, w), bool)
    if x_hi > x_lo and h - r > r:
        inside[r:h - r, x_lo:x_hi] = True
    if (~inside).any():
        out.add("invalid: border")
    if (depth[valid] == 65535).any():
        out.add("depth saturated (65535)")
    if (valid & (disp == 0)).any():
        out.add("depth zero (disparity 0)")
    if (valid & (disp == low)).any():
        out.add("disparity 0 (low end, no refinement)")
    if (valid & (disp == low + (nd - 1) * 16)).any():
        out.add("disparity NDISP-1 (high end, no refinement)")
    if not inside.any():
        return out
    lp, rp = prefilter(left, cfg), prefilter(right, cfg)
    sad = sad_volume(lp, rp, cfg, x_lo, x_hi)
    minsad = sad.min(axis=0)
    best = nd - 1 - np.argmin(sad[::-1], axis=0)           # ties to the largest disparity
    v_in = valid[r:h - r, x_lo:x_hi]
    if ((sad == minsad).sum(axis=0) > 1).any():
        out.add("argmin tie")
    if (v_in & (best == 1)).any() and nd >= 3:
        out.add("refined next to the low end (best = 1)")
    if (v_in & (best == nd - 2)).any() and nd >= 3:
        out.add("refined next to the high end (best = NDISP-2)")
    tex = texture_sums(lp, cfg, x_lo, x_hi)
    tex_bad = np.zeros(minsad.shape, bool) if tex is None or cfg.texture <= 0 else tex < cfg.texture
    if tex_bad.any():
        out.add("invalid: texture")
    if cfg.uniqueness > 0:
        # the model's decision without a texture sum: invalid by the uniqueness test alone (the left-right
        # check's invalid pixels, which v_in also holds, do not count)
        uniq_bad = decide(sad, None, cfg) == cfg.invalid
        if (uniq_bad & ~tex_bad).any():
            out.add("invalid: uniqueness")   # invalid inside the valid region, not for texture
    return out


# ---- the stall recorder the sink wraps its pause generator in

class StallRecorder:
    """Passes a pause generator through and records its runs of stalls as (first call, length)."""

    def __init__(self, gen):
        self.gen = gen
        self.calls = 0
        self.run_start = -1
        self.runs: list[tuple[int, int]] = []

    def __iter__(self):
        return self

    def __next__(self) -> bool:
        v = next(self.gen)
        n = self.calls
        self.calls = n + 1
        if v:
            if self.run_start < 0:
                self.run_start = n
        elif self.run_start >= 0:
            self.runs.append((self.run_start, n - self.run_start))
            self.run_start = -1
        return v


def sample_frame_stalls(cycles: list[int], width: int, height: int, block: int, fifo_depth: int,
                        runs: list[tuple[int, int]]) -> None:
    """Output stalls of one received frame: each run of tready low before one of its beats."""
    if not cycles or width <= 0:
        return
    first, last = cycles[0], cycles[-1]
    lag = block // 2 + 1
    for start, n in runs:
        end = start + n + 1                   # the sink's cycle count of the first clock after the stall
        if end < first or start + 1 > last:
            continue
        i = bisect.bisect_left(cycles, end)
        if i >= len(cycles):
            continue
        x, y = i % width, i // width
        where = positions(x, y, width, height, block)
        if y >= height - lag:
            where.add("during a flush")       # the rows the flush (or the next frame's first row) completes
        if i == 0:
            where.add("frame boundary")
        sample_output_stall(where, n, fifo_depth)


def frame_size(dut) -> tuple[int, int] | None:
    """(cfg_width, cfg_height) of a core's toplevel, None for a toplevel without them."""
    try:
        return int(dut.cfg_width.value), int(dut.cfg_height.value)
    except (AttributeError, ValueError):
        return None


def sample_sent(users: list[bool], lasts: list[bool], cycles: list[int], prev_cycle: int | None, width: int,
                height: int, block: int, flush_wait: int) -> None:
    """Input gaps of one send: each clock pair of accepted beats more than one clock apart, by the position
    of the beat after the gap (raster position from tuser and tlast, frame size from cfg_*)."""
    x = y = 0
    prev = prev_cycle
    for i, c in enumerate(cycles):
        if users[i]:
            x = y = 0
            if prev is not None:
                gap = c - prev
                sample_back_to_back(gap, flush_wait)
                where = {"frame boundary"} | ({"during a flush"} if gap > flush_wait else set())
                if gap > 2:
                    sample_input_gap(where)
        elif prev is not None and c - prev > 1:
            sample_input_gap(positions(x, y, width, height, block))
        prev = c
        if lasts[i]:
            x, y = 0, y + 1
        else:
            x += 1


# ---- export

_export_path: Path | None = None


def export() -> None:
    """Write this process's coverage database (all of it so far) to SBM_FCOV_DIR."""
    global _export_path
    if not ENABLED:
        return
    from cocotb_coverage.coverage import coverage_db

    if _export_path is None:
        d = Path(os.environ[FCOV_ENV])
        d.mkdir(parents=True, exist_ok=True)
        _export_path = d / f"fcov-{os.getpid()}-{time.time_ns()}.yml"
    coverage_db.export_to_yaml(str(_export_path))
