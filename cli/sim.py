"""`make sim`: run the RTL on a stereo pair, score it against the model, OpenCV and ground truth.

    python -m cli.sim [--pair FOLDER|NAME] [--sim icarus|verilator] [--ndisp N] [--block B] ...

Writes into --out: disparity.png (RTL, viridis with a colour bar), model_disparity.png, difference.png,
disparity.npy (RTL raw int16), model_disparity.npy, depth.png, depth.npy, model_depth.npy, gt_disparity.npy
(when the pair has ground truth), points.ply, left_gray.png / right_gray.png (the exact stimulus), report.json
(written last; "status" complete or failed) and sim.log (the simulator's and compiler's output); prints one
line per phase, the simulation's progress and a summary.

The run is a sequence of named steps (validate, prepare, simulate, score, write_outputs) that other commands
can call one job at a time.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from models.camera import Camera, write_ply
from models.images import PairError, StereoPair
from models.metrics import mismatches
from models.metrics import score as score_gt
from models.pairs import resolve_pair
from models.speckle import Speckle, filter_speckles, opencv_with_speckles
from models.stereobm import BMConfig, block_match, opencv_artefacts, opencv_block_match
from tb import ports, runner
from tb.job import FrameSpec, JobSettings, read_flags, read_result, write_job
from tb.job import read_record as read_times

from . import record
from .camera_args import add_camera_args, camera_from_args
from .images_out import depth_colour, difference_image, disparity_colour, write_png
from .obstacles_out import ObstacleArgs, auto_near, parse_point, parse_roi
from .obstacles_out import picture as obstacle_picture
from .run_folder import OPTIONAL_RUN_FILES, RUN_FILES, clear_outputs, digest, write_failure
from .tool_output import ToolOutput

# The make variable of each option: messages name a setting as the user typed it (NDISP= under make,
# --ndisp when the module is run directly; the Makefile sets SBM_CLI=make).
MAKE_VARIABLES = {"pair": "PAIR", "sim": "SIM", "ndisp": "NDISP", "block": "BLOCK", "prefilter": "PREFILTER", "prefilter_size": "PREFILTER_SIZE",
                  "cap": "CAP", "texture": "TEXTURE", "uniqueness": "UNIQUENESS", "max_width": "MAX_WIDTH",
                  "frames": "FRAMES", "crop": "CROP", "waves": "WAVES", "cost": "COST", "mode": "MODE",
                  "out": "OUT", "verbose": "VERBOSE", "camera": "CAMERA", "focal": "FOCAL", "baseline": "BASELINE",
                  "cx": "CX", "cy": "CY", "wave_from": "WAVE_FROM", "wave_to": "WAVE_TO", "wave_scope": "WAVE_SCOPE",
                  "speckle": "SPECKLE", "near": "NEAR", "min_pixels": "MIN_PIXELS", "bands": "BANDS",
                  "query": "QUERY", "roi": "ROI", "min_disp": "MIN_DISP", "lr": "LR"}


def via_make() -> bool:
    return os.environ.get("SBM_CLI") == "make"


def setting(dest: str) -> str:
    """How the user named a setting, ready for its value: 'NDISP=' under make, '--ndisp ' otherwise."""
    if via_make() and dest in MAKE_VARIABLES:
        return f"{MAKE_VARIABLES[dest]}="
    return "--" + dest.replace("_", "-") + " "


class UsageError(Exception):
    """A command line argparse cannot read (an unknown option, a value of the wrong kind)."""


class SimArgumentParser(argparse.ArgumentParser):
    """argparse that raises UsageError, its option names replaced by the make variables when make runs it."""

    def error(self, message: str):
        m = re.match(r"argument --([a-z-]+): invalid (\w+) value: '(.*)'$", message)
        if m:
            kind = {"int": "a whole number", "float": "a number"}.get(m.group(2), f"a valid {m.group(2)}")
            message = f"{setting(m.group(1).replace('-', '_'))}{m.group(3)} is not {kind}"
        elif m := re.match(r"argument --([a-z-]+): invalid choice: '(.*)' \(choose from (.*)\)$", message):
            message = (f"{setting(m.group(1).replace('-', '_'))}{m.group(2)} is not one of: "
                       f"{m.group(3).replace(chr(39), '')}")
        elif via_make():
            message = re.sub(r"argument --([a-z-]+)", lambda m: setting(m.group(1).replace("-", "_"))[:-1], message)
        raise UsageError(message)


def out_folder_of(argv: list[str] | None) -> Path:
    """The output folder named on a command line that does not parse as a whole (for its failure report)."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--out", default="out/sim")
    try:
        return Path(p.parse_known_args(argv)[0].out)
    except SystemExit:
        return Path("out/sim")


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = SimArgumentParser(prog="make sim", description=__doc__.splitlines()[0])
    p.add_argument("--pair", default=None, help="pair folder (left.png, right.png, [gt_left.png, pair.json]) "
                   "or a name in ../shared/stereo; default: scikit-image's Middlebury motorcycle")
    p.add_argument("--sim", default="verilator", choices=runner.SIMULATORS)
    p.add_argument("--ndisp", type=int, default=None, help="number of disparities (default: the pair's "
                   "suggested range rounded up to 16, else 64)")
    p.add_argument("--block", type=int, default=9)
    p.add_argument("--prefilter", default="xsobel", choices=("xsobel", "normalized", "none"))
    p.add_argument("--prefilter-size", type=int, default=None, help="preFilterSize of the normalized prefilter: "
                   f"odd, {PREFILTER_SIZE_RANGE[0]}..{PREFILTER_SIZE_RANGE[1]} in the RTL (default 9)")
    p.add_argument("--cap", type=int, default=31)
    p.add_argument("--texture", type=int, default=10)
    p.add_argument("--uniqueness", type=int, default=15)
    p.add_argument("--min-disp", type=int, default=0, help="minDisparity: disparities MIN_DISP .. MIN_DISP+NDISP-1 "
                   "(-255..255; the core is built with MIN_DISP_MAX = 16, or 31, 63, 127, 255 for a larger one, "
                   "and for a negative one with MIN_DISP_MIN = -16, or -31 .. -255, on the incremental cost)")
    p.add_argument("--lr", type=int, default=-1, help="disp12MaxDiff, OpenCV's left-right check: -1 = off (the "
                   "default), 0..255 builds the core with it (LR_CHECK=1, on the incremental cost)")
    p.add_argument("--max-width", type=int, default=None, help="compiled line width (default: 1024, or the "
                   "frame width rounded up to 256 when wider, which the run says in a line and in report.json)")
    p.add_argument("--frames", type=int, default=1, help="stream the pair this many times back to back")
    p.add_argument("--crop", default=None, help="WxH: simulate the centred W x H window of the pair only "
                   "(Icarus runs about 100 pixels per second at the default sizes)")
    p.add_argument("--waves", type=int, default=0, choices=(0, 1), help="1 = write a waveform (FST; VCD where the lz4 headers for Verilator's FST writer are missing)")
    p.add_argument("--cost", default="incremental", choices=("incremental", "trees"),
                   help="cost architecture: incremental = column sums in block RAM (INCREMENTAL=1, the default), "
                        "trees = adder trees over every window (INCREMENTAL=0); both are bit-exact")
    p.add_argument("--mode", default="beat", choices=runner.MODES, help="beat: every beat driven and "
                   "checked from Python (cocotb-bus source and sink); stream: the HDL stream harness feeds the "
                   "frame from memory (no Python per clock, several times faster), same scoring")
    p.add_argument("--speckle", default=None, help="window,range: OpenCV's speckle filter (filterSpeckles, "
                   "StereoBM's speckleWindowSize and speckleRange in 1/16 px) as a software step after the RTL and "
                   "the model; the report gives the quality with and without it")
    p.add_argument("--near", type=int, default=None, help="obstacles: the too-close depth, in the depth unit "
                   "(default: the model's nearest tenth of valid depths)")
    p.add_argument("--min-pixels", type=int, default=100, help="obstacles: too-close pixels that make a band blocked")
    p.add_argument("--bands", type=int, default=8, help="obstacles: column bands (the core's NBANDS, a power of "
                   "two 1..16; a build parameter)")
    p.add_argument("--query", default=None, help="x,y: the pixel whose disparity and depth the core reports in "
                   "each frame record (default: the frame's centre)")
    p.add_argument("--roi", default=None, help="x0,y0,x1,y1: the region of interest whose pixels the obstacles "
                   "count (x1, y1 exclusive; default: the frame)")
    p.add_argument("--out", default="out/sim")
    p.add_argument("--verbose", type=int, default=0, choices=(0, 1), help="1 = show the compiler's and "
                   "simulator's output as it comes (else it goes to sim.log in --out)")
    p.add_argument("--wave-from", default=None, help="start the waveform at this clock, or at the clock pixel "
                   "X,Y[,FRAME]'s input beat was accepted in the earlier run in --out (its clocks.npz); implies "
                   "--waves 1")
    p.add_argument("--wave-to", default=None, help="end the waveform at this clock, or at the clock pixel "
                   "X,Y[,FRAME]'s output beat left in the earlier run in --out")
    p.add_argument("--wave-scope", default="core", choices=runner.WAVE_SCOPES, help="core: the waveform holds "
                   "the wrappers, the probe, the core's own signals and its control and decision modules (the "
                   "save file's signals); all: every signal (Verilator; several times the size)")
    p.add_argument("--lanes", default=None, help="up to four disparities whose SAD lanes the waveform shows "
                   "(lane_sad0..3 of tb/hdl/sbm_probe.v; make debug picks them)")
    p.add_argument("--corrupt-output", default=None, help=argparse.SUPPRESS)   # test-only: F,X,Y (tb/checker.py)
    p.add_argument("--fault", default=None, help=argparse.SUPPRESS)   # test-only: F,X,Y (tb/hdl/sbm_probe.v)
    add_camera_args(p)
    return p.parse_args(argv)


class UserError(Exception):
    """A setting or input that cannot run, with the message that names it."""


def fail(msg: str) -> int:
    print(f"make sim: error: {msg}", file=sys.stderr)
    return 2


@dataclass
class SimJob:
    """One validated run: the pair (cropped), its configuration and camera, and how to simulate it."""
    pair: StereoPair
    cfg: BMConfig
    cam: Camera
    sim: str
    mode: str
    cost: str
    frames: int
    max_width: int
    waves: bool
    out: Path
    verbose: bool = False
    width_note: str | None = None   # the line that says the line width was chosen for the frame
    corrupt_output: list[int] | None = None   # test-only (tb/checker.py)
    fault: list[int] | None = None            # test-only (tb/hdl/sbm_probe.v)
    wave_window: tuple[int, int] | None = None   # clocks
    lanes: list[int] = field(default_factory=list)
    argv: list[str] = field(default_factory=list)
    wave_scope: str = "core"
    speckle: Speckle | None = None     # the software post-step (models/speckle.py)
    obstacles: ObstacleArgs = field(default_factory=lambda: ObstacleArgs(None, 100, 8, None, None))

    @property
    def probe(self) -> bool:
        """The build holds the probe (tb/hdl/sbm_probe.v): waveform annotations, the planted fault."""
        return self.waves or self.fault is not None

    @property
    def params(self) -> dict:
        return {"MAX_WIDTH": self.max_width, "NDISP": self.cfg.ndisp, "BLOCK": self.cfg.block,
                **ports.prefilter_params(self.cfg.prefilter, self.cfg.prefilter_size),
                "INCREMENTAL": int(self.cost == "incremental"), "NBANDS": self.obstacles.nbands,
                "MIN_DISP_MAX": min_disp_max_for(self.cfg.min_disp),
                **({"MIN_DISP_MIN": -min_disp_max_for(-self.cfg.min_disp)} if self.cfg.min_disp < 0 else {}),
                **({"LR_CHECK": 1} if self.cfg.lr_max_diff >= 0 else {})}


@dataclass
class Prepared:
    expected: np.ndarray
    expected_depth: np.ndarray
    job: Path
    result: Path
    model_s: float
    spec: FrameSpec | None = None      # the first frame (its obstacle settings)


@dataclass
class Scored:
    report: dict
    rtl: np.ndarray | None = None
    rtl_depth: np.ndarray | None = None
    extra: dict = field(default_factory=dict)


# the RTL's limits that a setting is checked against (rtl/stereo_bm_core.v's parameter checks)
BLOCK_RANGE = (3, 21)
PREFILTER_SIZE_RANGE = (5, 21)   # stereo_bm_core's PREFILTER_SIZE
MIN_NDISP = 2
DEFAULT_MAX_WIDTH = 1024
MAX_NDISP_PLUS_MIN_DISP = 2048
MIN_DISP_LIMIT = 255           # stereo_bm_core: MIN_DISP_MAX 0 .. 255, MIN_DISP_MIN -255 .. 0
DEFAULT_MIN_DISP_MAX = 16      # as the tests build the core (tests/rtl_helpers.py), so make sim shares builds


def min_disp_max_for(min_disp: int) -> int:
    """The MIN_DISP_MAX a run builds: 16, or the next 2**k - 1 (its shift buffer's depth is a power of two);
    for a negative minDisparity m, -min_disp_max_for(-m) is the MIN_DISP_MIN."""
    if min_disp <= DEFAULT_MIN_DISP_MAX:
        return DEFAULT_MIN_DISP_MAX
    return (1 << min_disp.bit_length()) - 1


def check_out_folder(out: Path) -> None:
    """The output folder exists as a writable folder, or can be made."""
    if out.exists() and not out.is_dir():
        raise UserError(f"{setting('out')}{out} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".write-test-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise UserError(f"{setting('out')}{out}: cannot write there ({e.strerror or e})") from None


def parse_crop(text: str, pair: StereoPair) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not m:
        raise UserError(f"{setting('crop')}{text}: expected WxH with two positive whole numbers, e.g. 160x64")
    cw, ch = int(m.group(1)), int(m.group(2))
    if not (0 < cw <= pair.width and 0 < ch <= pair.height):
        raise UserError(f"{setting('crop')}{text}: a {cw} x {ch} window does not fit the {pair.width} x "
                        f"{pair.height} pair {pair.name} (W x H)")
    return cw, ch


def check_range(dest: str, value: int, lo: int, hi: int, why: str) -> None:
    if not lo <= value <= hi:
        raise UserError(f"{setting(dest)}{value} is out of range: {lo}..{hi} ({why})")


def default_ndisp(pair: StereoPair) -> int:
    """The pair's suggested range rounded up to 16, else 64."""
    sug = int(pair.meta.get("suggested_num_disparities", 64))
    return max(16, -(-sug // 16) * 16)


def check_prefilter_size(a: argparse.Namespace) -> int:
    """The normalized prefilter's size from the command line (9 when not given); refused with another prefilter,
    or outside the RTL's range."""
    size = getattr(a, "prefilter_size", None)
    if size is None:
        return 9
    if a.prefilter != "normalized":
        raise UserError(f"{setting('prefilter_size')}{size}: the size belongs to the normalized prefilter "
                        f"({setting('prefilter')}normalized); {setting('prefilter')}{a.prefilter} has none")
    lo, hi = PREFILTER_SIZE_RANGE
    if size % 2 == 0 or not lo <= size <= hi:
        raise UserError(f"{setting('prefilter_size')}{size}: the normalized prefilter's size must be odd, {lo}..{hi} "
                        f"(the core's PREFILTER_SIZE; OpenCV allows up to 255, the model too)")
    return size


def check_geometry(cfg: BMConfig, w: int, h: int, ndisp_given: bool) -> None:
    """Refuse a frame in which no pixel can be valid (OpenCV's and the RTL's borders), or that the core refuses."""
    r = cfg.radius
    if cfg.prefilter == "normalized" and min(w, h) < cfg.prefilter_size:
        raise UserError(f"{setting('prefilter_size')}{cfg.prefilter_size} needs a frame at least "
                        f"{cfg.prefilter_size} x {cfg.prefilter_size}; the frame is {w} x {h} (the core refuses a "
                        f"smaller one: its prefilter's window spans at most one row's end)")
    if h < cfg.block:
        raise UserError(f"{setting('block')}{cfg.block} needs a frame at least {cfg.block} rows high; the frame is "
                        f"{w} x {h}, so no pixel would be valid")
    if cfg.min_disp > 0 and cfg.ndisp + 2 * r <= w < cfg.min_disp + cfg.ndisp + 2 * r:
        raise UserError(f"{setting('min_disp')}{cfg.min_disp} with {setting('ndisp')}{cfg.ndisp} and "
                        f"{setting('block')}{cfg.block} leaves no valid column in a frame {w} pixels wide: valid "
                        f"columns are [MIN_DISP+NDISP-1+BLOCK/2, W-BLOCK/2), so the width must be at least "
                        f"MIN_DISP+NDISP+BLOCK-1 = {cfg.min_disp + cfg.ndisp + 2 * r}")
    if cfg.min_disp < 0 and w >= cfg.ndisp + 2 * r and cfg.valid_columns(w)[1] <= cfg.valid_columns(w)[0]:
        raise UserError(f"{setting('min_disp')}{cfg.min_disp} with {setting('ndisp')}{cfg.ndisp} and "
                        f"{setting('block')}{cfg.block} leaves no valid column in a frame {w} pixels wide: valid "
                        f"columns are [max(0, MIN_DISP+NDISP-1)+BLOCK/2, min(W-BLOCK/2, W+MIN_DISP)), so the width "
                        f"must be more than {cfg.valid_columns(0)[0] - min(cfg.min_disp, -r)}")
    if w < cfg.ndisp + 2 * r:
        how = "" if ndisp_given else f" (the default for this pair; set {setting('ndisp').strip()})"
        raise UserError(f"{setting('ndisp')}{cfg.ndisp}{how} with {setting('block')}{cfg.block} leaves no valid "
                        f"column in a frame {w} pixels wide: valid columns are [NDISP-1+BLOCK/2, W-BLOCK/2), so "
                        f"the width must be at least NDISP+BLOCK-1 = {cfg.ndisp + 2 * r}")


def choose_max_width(a: argparse.Namespace, cfg: BMConfig, w: int) -> tuple[int, str | None]:
    """The compiled line width and, when it was chosen for the frame, the line that says so."""
    limit = (1 << ports.dim_bits()) - 1
    if a.max_width is None:
        if w <= DEFAULT_MAX_WIDTH:
            return DEFAULT_MAX_WIDTH, None
        mw = -(-w // 256) * 256
        return mw, (f"note: the frame is {w} pixels wide: the core is built with MAX_WIDTH={mw} (the default "
                    f"is {DEFAULT_MAX_WIDTH}; {setting('max_width').strip()} sets it)")
    mw = a.max_width
    lo = max(w, cfg.ndisp + cfg.block)
    if not lo <= mw <= limit:
        raise UserError(f"{setting('max_width')}{mw} is out of range: the frame is {w} pixels wide and NDISP+BLOCK "
                        f"is {cfg.ndisp + cfg.block}, so it must be {lo}..{limit}")
    return mw, None


def parse_corrupt(text: str | None, option: str = "--corrupt-output") -> list[int] | None:
    if not text:
        return None
    try:
        f, x, y = (int(v) for v in text.split(","))
    except ValueError:
        raise UserError(f"{option} takes FRAME,X,Y, got {text!r}") from None
    return [f, x, y]


def wave_clock(dest: str, text: str, out: Path, side: int) -> int:
    """A --wave-from / --wave-to value: a clock number, or pixel X,Y[,FRAME] of the earlier run in out (its
    input beat's clock for side 0, its output beat's for side 1)."""
    t = text.strip()
    if re.fullmatch(r"\d+", t):
        return int(t)
    m = re.fullmatch(r"(\d+)\s*,\s*(\d+)(?:\s*,\s*(\d+))?", t)
    if not m:
        raise UserError(f"{setting(dest)}{text}: expected a clock number or a pixel X,Y[,FRAME]")
    x, y, frame = int(m.group(1)), int(m.group(2)), int(m.group(3) or 0)
    if not (out / record.RECORD_FILE).exists():
        raise UserError(f"{setting(dest)}{text}: a pixel needs the clocks of an earlier run in {out} "
                        f"({record.RECORD_FILE}, written by every run); run without the window first, or give "
                        "a clock number")
    try:
        clock = record.read_record(out / record.RECORD_FILE).clocks(frame, x, y)[side]
    except ValueError as e:
        raise UserError(f"{setting(dest)}{text}: {e}") from None
    if clock < 0:
        raise UserError(f"{setting(dest)}{text}: that beat never came in the earlier run")
    return clock


def parse_lanes(text: str | None, ndisp: int) -> list[int]:
    if not text:
        return []
    try:
        lanes = [int(v) for v in text.split(",")]
    except ValueError:
        raise UserError(f"--lanes {text}: expected up to four disparities, e.g. 14,15,13") from None
    if len(lanes) > 4 or not all(0 <= d < ndisp for d in lanes):
        raise UserError(f"--lanes {text}: up to four disparities, each 0..{ndisp - 1}")
    return lanes


def wave_window(a: argparse.Namespace) -> tuple[int, int] | None:
    if a.wave_from is None and a.wave_to is None:
        return None
    out = Path(a.out)
    lo = wave_clock("wave_from", a.wave_from, out, 0) if a.wave_from is not None else 0
    hi = wave_clock("wave_to", a.wave_to, out, 1) if a.wave_to is not None else (1 << 62)
    if hi < lo:
        raise UserError(f"{setting('wave_to')}{a.wave_to} (clock {hi}) is before {setting('wave_from')}"
                        f"{a.wave_from} (clock {lo})")
    return lo, hi


def validate(a: argparse.Namespace) -> SimJob:
    """Every setting checked against the pair, the crop, the RTL's parameters and its ports, before anything
    is built; UserError names the setting as the user typed it."""
    check_out_folder(Path(a.out))
    try:
        pair = resolve_pair(a.pair)
    except PairError as e:
        raise UserError(str(e)) from e
    origin = (0, 0)
    try:
        cam = camera_from_args(a, pair)
    except (ValueError, OSError) as e:
        raise UserError(f"camera: {e}") from e
    if a.crop is not None:
        cw, ch = parse_crop(a.crop, pair)
        origin = ((pair.width - cw) // 2, (pair.height - ch) // 2)
        pair = pair.crop(cw, ch, *origin)
        cam = cam.shifted(*origin)
    h, w = pair.left.shape
    ndisp = default_ndisp(pair) if a.ndisp is None else a.ndisp
    check_range("ndisp", ndisp, MIN_NDISP, 4095, "the core's NDISP parameter: disparities 0..NDISP-1")
    if a.block % 2 == 0 or not BLOCK_RANGE[0] <= a.block <= BLOCK_RANGE[1]:
        raise UserError(f"{setting('block')}{a.block}: the block must be odd, {BLOCK_RANGE[0]}..{BLOCK_RANGE[1]}")
    check_range("cap", a.cap, 1, 63, "OpenCV's preFilterCap; the cfg_cap port")
    check_range("texture", a.texture, 0, ports.port_max("texture"), "the cfg_texture port's width")
    check_range("uniqueness", a.uniqueness, 0, ports.port_max("uniqueness"), "percent; the cfg_uniqueness port's width")
    lr = check_lr(a, ndisp)
    min_disp = getattr(a, "min_disp", 0)
    check_range("min_disp", min_disp, -MIN_DISP_LIMIT, MIN_DISP_LIMIT,
                "stereo_bm_core's MIN_DISP_MIN .. MIN_DISP_MAX range: minDisparity in pixels")
    if min_disp < 0 and a.cost != "incremental":
        raise UserError(f"{setting('min_disp')}{min_disp} with {setting('cost')}{a.cost}: a negative minDisparity "
                        "is built on the incremental cost only (its border columns come from the column sums)")
    if min_disp < 0 and ndisp <= a.block // 2:
        raise UserError(f"{setting('min_disp')}{min_disp}: a negative minDisparity needs NDISP > BLOCK/2 "
                        f"(here {ndisp} and {a.block})")
    if ndisp + min_disp > MAX_NDISP_PLUS_MIN_DISP:
        raise UserError(f"{setting('min_disp')}{min_disp} with {setting('ndisp')}{ndisp}: the largest disparity "
                        f"MIN_DISP+NDISP-1 must stay below {MAX_NDISP_PLUS_MIN_DISP} (the int16 output in 1/16 px)")
    prefilter_size = check_prefilter_size(a)
    cfg = BMConfig(ndisp=ndisp, block=a.block, prefilter=a.prefilter, cap=a.cap, texture=a.texture,
                   uniqueness=a.uniqueness, min_disp=min_disp, prefilter_size=prefilter_size, lr_max_diff=lr)
    check_geometry(cfg, w, h, a.ndisp is not None)
    try:
        _ = cam.fb
    except ValueError as e:
        raise UserError(f"camera: {e}") from e
    max_width, width_note = choose_max_width(a, cfg, w)
    if a.frames < 1:
        raise UserError(f"{setting('frames')}{a.frames}: at least one frame")
    if a.mode == "stream" and w * h * a.frames > runner.STREAM_MAX_BEATS:
        raise UserError(f"stream mode holds at most {runner.STREAM_MAX_BEATS} pixels per run; "
                        f"{w} x {h} x {a.frames} frames is more (fewer frames in {setting('frames').strip()}, or "
                        f"{setting('mode')}beat)")
    try:
        runner.check_simulator(a.sim)
    except runner.SimulatorMissing as e:
        raise UserError(str(e)) from e
    window = wave_window(a)
    lanes = parse_lanes(a.lanes, ndisp)
    speckle = None
    if getattr(a, "speckle", None):
        try:
            speckle = Speckle.parse(a.speckle)
        except ValueError as e:
            raise UserError(f"{setting('speckle')}{a.speckle}: {e}") from e
    obstacles = validate_obstacles(a, w, h)
    return SimJob(pair, cfg, cam, a.sim, a.mode, a.cost, a.frames, max_width, bool(a.waves) or window is not None,
                  Path(a.out).resolve(), bool(getattr(a, "verbose", 0)), width_note, parse_corrupt(a.corrupt_output),
                  parse_corrupt(a.fault, "--fault"), window, lanes, list(getattr(a, "argv", [])), a.wave_scope,
                  speckle, obstacles)


def check_lr(a: argparse.Namespace, ndisp: int) -> int:
    """LR (disp12MaxDiff) against the core's ports and the builds the left-right check exists in."""
    lr = getattr(a, "lr", -1)
    if lr == -1:
        return lr
    check_range("lr", lr, -1, 255, "disp12MaxDiff: -1 = the left-right check off, 0..255 the cfg_lr_max port "
                "(a limit of NDISP or more never invalidates a pixel)")
    if a.cost != "incremental":
        raise UserError(f"{setting('lr')}{lr} with {setting('cost')}{a.cost}: the left-right check is built on "
                        "the incremental cost only (its border centres come from the column sums)")
    if ndisp <= a.block // 2:
        raise UserError(f"{setting('lr')}{lr}: the left-right check needs NDISP > BLOCK/2 "
                        f"(here {ndisp} and {a.block})")
    return lr


def validate_obstacles(a: argparse.Namespace, w: int, h: int) -> ObstacleArgs:
    """NEAR, MIN_PIXELS, BANDS, QUERY and ROI against the core's ports and the frame."""
    near = getattr(a, "near", None)
    if near is not None:
        check_range("near", near, 0, (1 << 16) - 1, "the cfg_near port: a depth in the depth unit")
    min_pixels = getattr(a, "min_pixels", 100)
    check_range("min_pixels", min_pixels, 0, (1 << 24) - 1, "the cfg_min_pixels port's width")
    bands = getattr(a, "bands", 8)
    if bands < 1 or bands > 16 or bands & (bands - 1):
        raise UserError(f"{setting('bands')}{bands}: the core's NBANDS must be a power of two, 1..16")
    parsed = {}
    for dest, parse in (("query", parse_point), ("roi", parse_roi)):
        text = getattr(a, dest, None)
        if text:
            try:
                parsed[dest] = parse(text)
            except ValueError as e:
                raise UserError(f"{setting(dest)}{text}: {e}") from e
    query, roi = parsed.get("query"), parsed.get("roi")
    if query is not None and not (query[0] < w and query[1] < h):
        raise UserError(f"{setting('query')}{a.query}: the point lies outside the {w} x {h} frame")
    if roi is not None and (roi[2] > (1 << ports.dim_bits()) - 1 or roi[3] > (1 << ports.dim_bits()) - 1):
        raise UserError(f"{setting('roi')}{a.roi}: the region's ends must be at most {(1 << ports.dim_bits()) - 1} "
                        f"(the cfg_roi_* ports)")
    return ObstacleArgs(near, min_pixels, bands, query, roi)


def prepare(job: SimJob) -> Prepared:
    """Clear the output folder of an earlier run's files, run the model, write the job file."""
    job.out.mkdir(parents=True, exist_ok=True)
    clear_outputs(job.out)
    t0 = time.time()
    expected = block_match(job.pair.left, job.pair.right, job.cfg)
    o = job.obstacles
    h, w = job.pair.left.shape
    spec = FrameSpec(job.pair.left, job.pair.right, expected, job.cfg.cap, job.cfg.texture, job.cfg.uniqueness,
                     job.cam.fb, min_disp=job.cfg.min_disp, lr_max_diff=job.cfg.lr_max_diff)
    near = o.near if o.near is not None else auto_near(spec.expected_depth())
    spec = dataclasses.replace(spec, near=near, min_pixels=o.min_pixels, roi=o.roi,
                               query=o.query if o.query is not None else (w // 2, h // 2))
    frames = [spec] * job.frames
    jobfile, result = job.out / "job.npz", job.out / "result.npz"
    extra = {"corrupt_output": job.corrupt_output} if job.corrupt_output else {}
    extra["nbands"] = o.nbands
    write_job(jobfile, frames, JobSettings(progress=True, name=job.pair.name, extra=extra))
    if job.probe:   # the probe's expected beats, for its exp_* and mismatch signals
        np.savetxt(job.out / EXPECTED_HEX, np.concatenate([f.expected_beats().ravel() for f in frames]), fmt="%08x")
    return Prepared(expected, frames[0].expected_depth(), jobfile, result, time.time() - t0, spec)


EXPECTED_HEX = "expected.hex"
PERIOD_NS = 10.0        # the testbenches' clock (tb/job.py JobSettings.period_ns, the stream harness's)


def simulate(job: SimJob, prep: Prepared, on_phase=None) -> runner.RunResult:
    """Build (cached per parameter set) and run the job through the RTL."""
    h, w = job.pair.left.shape
    plusargs = []
    if job.probe:
        plusargs.append(f"+SBM_EXPECTED={job.out / EXPECTED_HEX}")
    if job.fault:
        plusargs += [f"+SBM_FAULT_{k}={v}" for k, v in zip(("FRAME", "X", "Y"), job.fault, strict=True)]
    plusargs += [f"+SBM_LANE{k}={d}" for k, d in enumerate(job.lanes)]
    window = None
    if job.wave_window:
        window = tuple(int(c * PERIOD_NS * 1000) for c in job.wave_window)   # clocks -> ps
    return runner.run_job(job.sim, job.params, {"SBM_JOB": str(prep.job), "SBM_RESULT": str(prep.result)},
                          job.mode, beats=w * h * job.frames, waves=job.waves, test_dir=job.out, on_phase=on_phase,
                          probe=job.probe, wave_window=window, plusargs=plusargs, wave_scope=job.wave_scope)


def first_mismatch(received: list[np.ndarray], received_depth: list[np.ndarray], expected: np.ndarray,
                   expected_depth: np.ndarray, clocks: record.Record | None, frames: int = 1) -> dict | None:
    """The first output pixel (frame order, then raster order) whose disparity or depth differs from the
    model's, with the clocks its input beat was accepted and its output beat left; a frame of the wrong
    size is reported at its first pixel, a missing frame (a run that timed out) at its first pixel with
    "missing"."""
    for k, (d, z) in enumerate(zip(received, received_depth, strict=True)):
        if d.shape != expected.shape:
            bad = [(0, 0)]
        else:
            bad = np.argwhere((d != expected) | (z != expected_depth))
        if len(bad):
            y, x = (int(v) for v in bad[0])
            item = {"frame": k, "x": x, "y": y, "expected_disparity": int(expected[y, x]),
                    "expected_depth": int(expected_depth[y, x])}
            if d.shape == expected.shape:
                item.update(received_disparity=int(d[y, x]), received_depth=int(z[y, x]))
            if clocks is not None and k < len(clocks.in_clock):
                item["in_clock"], item["out_clock"] = clocks.clocks(k, x, y)
            return item
    if len(received) < frames:
        k = len(received)
        item = {"frame": k, "x": 0, "y": 0, "missing": True}
        if clocks is not None and k < len(clocks.in_clock):
            item["in_clock"], item["out_clock"] = clocks.clocks(k, 0, 0)
        return item
    return None


def score(job: SimJob, prep: Prepared, run: runner.RunResult, total_s: float) -> Scored:
    """The RTL's output against the model, OpenCV and the ground truth."""
    cfg, pair = job.cfg, job.pair
    h, w = pair.left.shape
    received, received_depth, stats = read_result(prep.result)
    times = read_times(prep.result)
    clocks = None
    if times:
        record.write_record(job.out / record.RECORD_FILE, times, PERIOD_NS)
        clocks = record.read_record(job.out / record.RECORD_FILE)
    ok_shape = bool(received) and received[0].shape == prep.expected.shape
    rtl = received[0] if ok_shape else None
    report: dict = {
        "pair": pair.name, "sim": job.sim, "mode": job.mode, "width": w, "height": h, "ndisp": cfg.ndisp,
        "block": cfg.block, "cost": job.cost,
        "prefilter": cfg.prefilter,
        "prefilter_size": cfg.prefilter_size if cfg.prefilter == "normalized" else None, "cap": cfg.cap, "texture": cfg.texture, "uniqueness": cfg.uniqueness,
        "min_disp": cfg.min_disp, "invalid": cfg.invalid, "frames": job.frames, "max_width": job.max_width, "max_width_chosen_for_frame": job.width_note is not None,
        "pixels": stats["pixels"], "cycles": stats["cycles"], "pixels_per_clock": stats["pixels_per_clock"],
        "input_pixels_per_clock": stats["input_pixels_per_clock"],
        "mismatches_vs_model": int(sum(stats["mismatches"])) if rtl is not None else None,
        "mismatches_vs_opencv": None, "status_err": stats["status_err"],
        "mismatches_depth_vs_model": int(sum(stats["mismatches_depth"])) if rtl is not None else None,
        "camera": job.cam.as_dict(),
        "build_s": round(run.build_s, 2), "sim_s": round(run.sim_s, 2), "total_s": round(total_s, 2),
        "model_s": round(prep.model_s, 2),
        "sim_pixels_per_s": round(stats["sim_pixels_per_s"]),
        "passed": run.passed, "errors": stats["errors"][:5],
        "waves": str(run.waves) if run.waves else None,
        "wave_window_clocks": list(job.wave_window) if job.wave_window and run.waves else None,
        "period_ns": PERIOD_NS, "argv": job.argv, "fault": job.fault,
        "first_mismatch": first_mismatch(received, received_depth, prep.expected, prep.expected_depth, clocks,
                                         job.frames),
    }
    if rtl is None:
        return Scored(report)
    if cfg.prefilter != "none" and cfg.ndisp % 16 == 0:
        # with minDisparity > 0, OpenCV's spill into row H - r (its own artefact, README) is left out, and counted
        cv = opencv_block_match(pair.left, pair.right, cfg)
        keep = ~opencv_artefacts(rtl.shape, cfg)
        report["mismatches_vs_opencv"] = mismatches(rtl[keep], cv[keep])
        report["opencv_artefact_pixels"] = int((~keep).sum())
    s = score_gt(rtl, pair.gt, pair.mask, cfg.invalid)
    report.update({"bad_1px": s["bad_1px"], "density": s["density"], "mae_px": s["mae_px"],
                   "bad_0.5px": s["bad_0.5px"], "bad_2px": s["bad_2px"], "bad_4px": s["bad_4px"]})
    extra = {}
    if job.speckle is not None:
        report["speckle"], extra["speckle"] = speckle_report(job, prep, rtl)
    report["obstacles"] = obstacle_report(job, prep, stats)
    flags = read_flags(prep.result)
    if flags:
        extra["near_flags"] = flags[0]
    return Scored(report, rtl, received_depth[0], extra)


def obstacle_report(job: SimJob, prep: Prepared, stats: dict) -> dict:
    """The obstacle settings, the RTL's records of the first frame, and whether every record and flag of
    every frame equals the model's (the testbench scores them; its errors name the first difference)."""
    s = prep.spec
    packets = stats.get("obstacles") or []
    first = packets[0] if packets else {"bands": [], "frame": None}
    errors = [e for e in stats["errors"] if e.startswith("obstacles")]
    rep = {"near": s.near, "near_auto": job.obstacles.near is None, "min_pixels": s.min_pixels,
           "nbands": job.obstacles.nbands, "roi": list(s.roi) if s.roi else None, "query": list(s.query),
           "bands": first["bands"], "frame": first["frame"], "frames_with_records": len(packets),
           "exact_vs_model": not errors and len(packets) == job.frames, "errors": errors[:3]}
    if job.pair.gt is not None:
        rep["vs_ground_truth"] = bands_vs_ground_truth(first["bands"], job.pair.gt, s.fb)
    return rep


def bands_vs_ground_truth(bands: list[dict], gt: np.ndarray, fb: int) -> list[dict]:
    """Each band's nearest pixel: the RTL's depth there against the ground truth's (f.B / its disparity),
    and the relative difference; None where the ground truth does not know the pixel."""
    out = []
    for b in bands:
        if b["x"] < 0:
            continue
        g = float(gt[b["y"], b["x"]])
        gz = fb / g if g > 0 else None
        out.append({"band": b["band"], "x": b["x"], "y": b["y"], "rtl_depth": b["min_depth"],
                    "gt_depth": round(gz, 1) if gz else None,
                    "difference": round((b["min_depth"] - gz) / gz, 4) if gz else None})
    return out


def speckle_report(job: SimJob, prep: Prepared, rtl: np.ndarray) -> tuple[dict, np.ndarray]:
    """The software speckle step on the RTL's output: its quality, and its agreement with the same step on
    the model's output and with cv2.StereoBM's own speckle filter."""
    cfg, pair, sp = job.cfg, job.pair, job.speckle
    filtered = filter_speckles(rtl, cfg, sp)
    rep = {"window": sp.window, "range": sp.range,
           "removed": int(((rtl != cfg.invalid) & (filtered == cfg.invalid)).sum()),
           "mismatches_vs_model": mismatches(filtered, filter_speckles(prep.expected, cfg, sp)),
           "mismatches_vs_opencv": None}
    if cfg.prefilter != "none" and cfg.ndisp % 16 == 0:
        rep["mismatches_vs_opencv"] = mismatches(filtered, opencv_with_speckles(pair.left, pair.right, cfg, sp))
    g = score_gt(filtered, pair.gt, pair.mask)
    rep.update({"bad_1px": g["bad_1px"], "density": g["density"], "bad_2px": g["bad_2px"]})
    return rep, filtered


def write_outputs(job: SimJob, prep: Prepared, sc: Scored) -> None:
    """The maps, the point cloud, the stimulus and report.json."""
    out, pair = job.out, job.pair
    if "speckle" in sc.extra:
        np.save(out / "disparity_speckle.npy", sc.extra["speckle"])
        write_png(out / "disparity_speckle.png", disparity_colour(sc.extra["speckle"], job.cfg))
    obs = sc.report.get("obstacles")
    if "near_flags" in sc.extra and obs is not None:
        left = pair.left_rgb if pair.left_rgb is not None else pair.left
        write_png(out / "obstacles.png", obstacle_picture(left, sc.extra["near_flags"], obs["bands"], obs["frame"],
                                                          obs["nbands"], prep.spec.roi, prep.spec.query,
                                                          "the baseline's unit"))
    if sc.rtl is not None:
        np.save(out / "disparity.npy", sc.rtl.astype(np.int16))
        write_png(out / "disparity.png", disparity_colour(sc.rtl, job.cfg))
        write_png(out / "difference.png", difference_image(sc.rtl, prep.expected, pair.left))
        np.save(out / "depth.npy", sc.rtl_depth)
        write_png(out / "depth.png", depth_colour(sc.rtl_depth, "baseline units"))
        colors = pair.left_rgb if pair.left_rgb is not None else np.stack([pair.left] * 3, axis=-1)
        sc.report["points"] = write_ply(out / "points.ply", job.cam.points(sc.rtl_depth), colors, sc.rtl_depth > 0)
    np.save(out / "model_disparity.npy", prep.expected)
    np.save(out / "model_depth.npy", prep.expected_depth)
    write_png(out / "model_disparity.png", disparity_colour(prep.expected, job.cfg))
    if pair.gt is not None:
        np.save(out / "gt_disparity.npy", pair.gt.astype(np.float32))
    write_png(out / "left_gray.png", pair.left)
    write_png(out / "right_gray.png", pair.right)
    sc.report["status"] = "complete"
    sc.report["files"] = {name: digest(out / name) for name in RUN_FILES + OPTIONAL_RUN_FILES if (out / name).exists()}
    (out / "report.json").write_text(json.dumps(sc.report, indent=1) + "\n")   # last: the run is complete
    prep.job.unlink(missing_ok=True)


def print_summary(job: SimJob, sc: Scored, log: Path) -> None:
    r = job.out
    rep = sc.report

    def pct(v):
        return "n/a" if v is None else f"{100 * v:.2f} %"

    print(f"\n== {job.pair.name} on {job.sim} ({job.mode} mode): {'PASS' if rep['passed'] else 'FAIL'} ==")
    spill = rep.get("opencv_artefact_pixels") or 0
    spill_note = f" (without OpenCV's spill into row H-r: {spill} px, README)" if spill else ""
    print(f"mismatches vs model  : {rep['mismatches_vs_model']}   vs OpenCV: {rep['mismatches_vs_opencv']}{spill_note}"
          f"   depth vs model: {rep['mismatches_depth_vs_model']}")
    print(f"bad pixels > 1 px    : {pct(rep.get('bad_1px'))}   density: {pct(rep.get('density'))}")
    if rep.get("speckle"):
        sp = rep["speckle"]
        print(f"speckle {sp['window']},{sp['range']} (software): bad > 1 px {pct(sp.get('bad_1px'))}, density "
              f"{pct(sp.get('density'))}, {sp['removed']} pixels removed; vs model: {sp['mismatches_vs_model']}, "
              f"vs OpenCV StereoBM with speckles: {sp['mismatches_vs_opencv']}")
    ob = rep.get("obstacles")
    if ob and ob.get("frame"):
        fr = ob["frame"]
        near_band = next((b for b in ob["bands"] if b["band"] == fr["nearest_band"]), None)
        nearest = (f"band {fr['nearest_band']} at {near_band['min_depth']} (x={near_band['x']}, y={near_band['y']})"
                   if near_band else "none")
        blocked = [b["band"] for b in ob["bands"] if b["blocked"]]
        print(f"obstacles            : nearest {nearest}; blocked bands {blocked or 'none'} (near < {ob['near']}"
              f"{' auto' if ob['near_auto'] else ''}, {ob['min_pixels']} px); query {tuple(ob['query'])}: depth "
              f"{fr['query_depth']}{'' if fr['query_valid'] else ' (invalid)'}; records vs model: "
              f"{'exact' if ob['exact_vs_model'] else 'DIFFER'}")
        g = next((v for v in ob.get("vs_ground_truth", []) if v["band"] == fr["nearest_band"]), None)
        if g is not None and g["gt_depth"] is not None:
            print(f"nearest vs ground truth: RTL {g['rtl_depth']}, ground truth {g['gt_depth']:g} at "
                  f"({g['x']}, {g['y']}): {100 * g['difference']:+.1f} %")
    print(f"pixels per clock     : {rep['pixels_per_clock']:.4f} ({rep['pixels']} px in {rep['cycles']} cycles)")
    print(f"build {rep['build_s']} s, simulation {rep['sim_s']} s ({rep['sim_pixels_per_s']} px/s)")
    if rep["waves"]:
        print(f"waveform             : {rep['waves']}")
    if rep.get("points") is not None:
        print(f"point cloud          : {r / 'points.ply'} ({rep['points']} points; f={job.cam.f:g} px, "
              f"B={job.cam.baseline:g}, depth unit = the baseline's)")
    print(f"results in           : {r}   (a pixel: make point OUT={r} X=.. Y=..)")
    print(f"log                  : {log}")
    fm = rep.get("first_mismatch")
    if fm and "in_clock" in fm:
        never = "never"
        label = "first missing pixel" if fm.get("missing") else "first mismatch"
        print(f"{label:21s}: frame {fm['frame']} pixel "
              f"({fm['x']}, {fm['y']}): input accepted at clock {fm['in_clock'] if fm['in_clock'] >= 0 else never}, "
              f"output left at clock {fm['out_clock'] if fm['out_clock'] >= 0 else never} "
              f"({rep['period_ns']:g} ns clocks)")
    if not rep["passed"] and not job.wave_window:
        print(f"debug it             : make debug OUT={r}   (re-runs it with a waveform of that pixel's window)")
    for e in rep["errors"]:
        print(f"  {e}")


def build_estimate(job: SimJob) -> str:
    """What the build phase will take, for its line."""
    h, w = job.pair.left.shape
    if runner.is_built(job.sim, job.params, job.mode, job.waves, beats=w * h * job.frames, probe=job.probe,
                       wave_scope=job.wave_scope):
        return "cached"
    return "about a minute" if job.sim == "verilator" else "a few seconds"


def icarus_note(job: SimJob) -> str | None:
    """Icarus pays for every operator on every clock: an estimate when the run will be long."""
    if job.sim != "icarus":
        return None
    h, w = job.pair.left.shape
    # measured rates (docs/performance.md)
    rate = 20_000 / job.cfg.ndisp if job.cost == "incremental" else 50_000 / (job.cfg.ndisp * job.cfg.block)
    est = w * h * job.frames / rate / 60
    if est <= 2:
        return None
    return (f"note: Icarus simulates this configuration at roughly {rate:.0f} pixels per second: expect "
            f"about {est:.0f} minutes (CROP=160x64 or SIM=verilator are faster)")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        a = parse_args(argv)
    except UsageError as e:
        write_failure(out_folder_of(argv), "settings", str(e))
        return fail(str(e))
    a.argv = argv
    try:
        job = validate(a)
    except UserError as e:
        write_failure(Path(a.out), "settings", str(e))
        return fail(str(e))
    cfg = job.cfg
    h, w = job.pair.left.shape
    print(f"pair {job.pair.name}: {w} x {h}; {job.sim}; ndisp {cfg.ndisp}, block {cfg.block}, {cfg.prefilter}"
          + (f" {cfg.prefilter_size}" if cfg.prefilter == "normalized" else "") + ", "
          f"cap {cfg.cap}, texture {cfg.texture}, uniqueness {cfg.uniqueness}"
          + (f", minDisparity {cfg.min_disp}" if cfg.min_disp else "")
          + (f", left-right check disp12MaxDiff {cfg.lr_max_diff}" if cfg.lr_max_diff >= 0 else "")
          + f"; {job.frames} frame(s)")
    for note in (job.width_note, icarus_note(job)):
        if note:
            print(note)
    print("model     : OpenCV-exact reference disparity and depth ...", flush=True)
    prep = prepare(job)
    print(f"model     : done in {prep.model_s:.1f} s")
    log = job.out / "sim.log"
    t0 = time.time()
    with ToolOutput(log, verbose=job.verbose) as tool:
        def on_phase(phase: str) -> None:
            if phase == "build":
                tool.say(f"build     : {job.sim} model of stereo_bm_core {job.params} ({build_estimate(job)}) ...")
            elif phase == "simulate":
                tool.say(f"simulate  : {w * h * job.frames} pixels in {job.mode} mode ...")

        run = simulate(job, prep, on_phase=on_phase)
    total_s = time.time() - t0
    if not prep.result.exists():
        print(tool.tail(), file=sys.stderr)
        reason = (f"the simulation produced no result (the log's last lines above; all of it in {log}); "
                  f"build dir {run.build_dir}")
        write_failure(job.out, "simulate", reason.replace("the log's last lines above; all of it", "the log"),
                      keep=("sim.log", "dump.fst", "dump.vcd"))
        return fail(reason)
    print("score     : against the model, OpenCV and the ground truth ...", flush=True)
    sc = score(job, prep, run, total_s)
    write_outputs(job, prep, sc)
    print_summary(job, sc, log)
    if not sc.report["passed"] and not sc.report["errors"]:
        print(tool.tail(), file=sys.stderr)
    return 0 if sc.report["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
