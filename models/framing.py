"""Framing reference model of stereo_bm_core's input side: from the input beats, the configuration at each
start of frame, resets and ``err_clear`` pulses, the output frames the core must produce (their size, the
pixels they are computed on) and the sticky ``status_err`` bits.

It is the README's "Framing faults" table as a state machine over accepted beats, independent of timing:

- ``cfg``: a start of frame whose width is outside ``BLOCK+1 .. MAX_WIDTH``, whose height is below
  ``BLOCK+1``, whose cap is 0 or whose minDisparity exceeds ``MIN_DISP_MAX``: that beat and every beat up to the next start of frame are dropped, no frame;
- ``short``: ``tlast`` before the configured width: the rest of the line is zero pixels;
- ``long``: no ``tlast`` at the configured width: the beats after it are dropped up to and including the next
  ``tlast`` (on a frame's last line too, also after the frame has ended);
- ``sof``: a start of frame inside a frame: the frame is completed with zero pixels, then the beat starts the
  next frame;
- ``orphan``: a beat outside any frame (and not the rest of a long line): dropped.

Every started frame yields exactly width x height output pixels, computed on the pixels it took (zeros where
padded). A reset drops the frame in progress and clears the flags; the frames it cuts are the caller's to
reconcile (their output may be lost). The output frames' contents come from the image model
(``expected_beats``): the model here only says which pixels each frame is computed on.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

ERR_CFG, ERR_SHORT, ERR_LONG, ERR_SOF, ERR_ORPHAN = 1, 2, 4, 8, 16
ERR_NAMES = {ERR_CFG: "cfg", ERR_SHORT: "short", ERR_LONG: "long", ERR_SOF: "sof", ERR_ORPHAN: "orphan"}


def err_text(err: int) -> str:
    """The set flags by name, e.g. 'long|orphan' (or 'none')."""
    names = [n for bit, n in ERR_NAMES.items() if err & bit]
    return "|".join(names) or "none"


@dataclass(frozen=True)
class FrameSettings:
    """The run-time configuration a start of frame samples (the core's cfg_* inputs)."""

    width: int
    height: int
    cap: int = 31
    texture: int = 10
    uniqueness: int = 15
    fb: int = 160_000
    min_disp: int = 0
    lr_max_diff: int = -1        # disp12MaxDiff (cfg_lr_on, cfg_lr_max); -1 = the left-right check off


@dataclass(frozen=True)
class CoreLimits:
    """The build-time parameters the framing rules depend on."""

    block: int
    max_width: int
    min_disp_max: int = 0
    prefilter_size: int = 0      # the normalized prefilter's size when it is built, else 0
    lr_check: bool = False       # the left-right check is built in (LR_CHECK = 1)
    min_disp_min: int = 0        # the smallest minDisparity (MIN_DISP_MIN, -255 .. 0)

    @property
    def min_dim(self) -> int:
        """The smallest frame width and height: BLOCK + 1, and at least the normalized prefilter's size."""
        return max(self.block + 1, self.prefilter_size)

    def accepts(self, s: FrameSettings) -> bool:
        """Whether a start of frame with these settings starts a frame (else the cfg fault)."""
        lo = self.min_dim
        return (lo <= s.width <= self.max_width and s.height >= lo and s.cap != 0
                and self.min_disp_min <= s.min_disp <= self.min_disp_max and (s.lr_max_diff < 0 or self.lr_check))


@dataclass(frozen=True)
class InBeat:
    """One input beat: the two pixels and the side-band."""

    left: int
    right: int
    user: bool = False
    last: bool = False

    @property
    def data(self) -> int:
        return (self.right << 8) | self.left


@dataclass
class OutFrame:
    """An output frame the core must produce: settings, the pixels it is computed on, its faults."""

    settings: FrameSettings
    left: np.ndarray
    right: np.ndarray
    faults: int = 0          # the flags raised while this frame was being taken in
    complete: bool = False   # all of its positions are filled (False: cut by a reset)

    @property
    def clean(self) -> bool:
        return self.faults == 0

    @property
    def pixels(self) -> int:
        return self.settings.width * self.settings.height


@dataclass
class FramingModel:
    """Feed it the accepted beats in order (``feed``), with ``reset()`` and ``err_clear()`` where they occur."""

    limits: CoreLimits
    err: int = 0
    frames: list[OutFrame] = field(default_factory=list)
    dropping: bool = False        # after a cfg fault: beats dropped up to the next start of frame
    discard: bool = False         # the rest of a long line is being dropped
    # called with (flag, where) for every fault: where is "outside a frame", "first row", "middle row" or
    # "last row" (for the functional coverage of tb/fcov.py)
    on_fault: Callable[[int, str], None] | None = None
    _cur: OutFrame | None = None
    _x: int = 0
    _y: int = 0

    @property
    def in_frame(self) -> bool:
        return self._cur is not None

    def reset(self) -> None:
        """The core's reset: the frame in progress is cut (it stays in ``frames``, incomplete)."""
        self.err = 0
        self._cur = None
        self.dropping = self.discard = False

    def err_clear(self) -> None:
        self.err = 0

    def feed(self, beat: InBeat, settings: FrameSettings) -> None:
        """One accepted beat; ``settings`` are the cfg_* inputs while it was offered."""
        if beat.user:
            if self._cur is not None:
                self._flag(ERR_SOF)
                self._pad_to(self._cur.settings.width * self._cur.settings.height)
            self.discard = False
            self.dropping = False
            if not self.limits.accepts(settings):
                self._flag(ERR_CFG)
                self.dropping = True
                return
            w, h = settings.width, settings.height
            self._cur = OutFrame(settings, np.zeros((h, w), np.uint8), np.zeros((h, w), np.uint8))
            self.frames.append(self._cur)
            self._x = self._y = 0
            self._take(beat)
            return
        if self.dropping:
            return
        if self.discard:
            if beat.last:
                self.discard = False
            return
        if self._cur is None:
            self._flag(ERR_ORPHAN)
            return
        self._take(beat)

    def _flag(self, bit: int) -> None:
        if self.on_fault is not None:
            cur = self._cur
            where = "outside a frame" if cur is None else "first row" if self._y == 0 else \
                "last row" if self._y == cur.settings.height - 1 else "middle row"
            self.on_fault(bit, where)
        self.err |= bit
        if self._cur is not None and bit != ERR_ORPHAN:
            self._cur.faults |= bit

    def _take(self, beat: InBeat) -> None:
        cur = self._cur
        w = cur.settings.width
        cur.left[self._y, self._x] = beat.left
        cur.right[self._y, self._x] = beat.right
        last_col = self._x == w - 1
        if last_col and not beat.last:
            self._flag(ERR_LONG)
            self.discard = True
        elif not last_col and beat.last:
            self._flag(ERR_SHORT)
            line_end = (self._y + 1) * w
            self._advance()
            self._pad_to(line_end)        # zeros to the end of this line
            return
        self._advance()

    def _advance(self) -> None:
        cur = self._cur
        self._x += 1
        if self._x == cur.settings.width:
            self._x = 0
            self._y += 1
        if self._y == cur.settings.height:
            cur.complete = True
            self._cur = None

    def _pad_to(self, position: int) -> None:
        """Zero pixels up to raster position ``position`` (exclusive) of the current frame."""
        while self._cur is not None and self._y * self._cur.settings.width + self._x < position:
            self._advance()           # the arrays hold zeros already
