"""Speckle filtering, OpenCV's post-pass over a whole disparity frame (StereoBM's speckleWindowSize and
speckleRange): connected regions of similar disparity smaller than the window become invalid.

It needs the whole frame before any pixel can be released, so it is a software step after the core (the
RTL streams one pixel per clock and holds only a few rows), applied to the RTL's output and the model's
alike with OpenCV's own ``cv2.filterSpeckles``. The range is in the output's unit (1/16 px), as StereoBM
passes it (StereoSGBM multiplies its range by 16; StereoBM does not).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .stereobm import BMConfig, opencv_block_match


@dataclass(frozen=True)
class Speckle:
    """speckleWindowSize (pixels; the largest region removed is one smaller) and speckleRange (1/16 px)."""

    window: int
    range: int

    def __post_init__(self) -> None:
        if self.window < 1:
            raise ValueError(f"the speckle window must be >= 1 pixel, got {self.window}")
        if self.range < 0:
            raise ValueError(f"the speckle range must be >= 0, got {self.range}")

    @classmethod
    def parse(cls, text: str) -> Speckle:
        """'window,range', e.g. '100,32'."""
        parts = text.replace(" ", "").split(",")
        if len(parts) != 2 or not all(p.lstrip("-").isdigit() for p in parts):
            raise ValueError(f"expected window,range (two whole numbers, e.g. 100,32), got {text!r}")
        return cls(int(parts[0]), int(parts[1]))


def filter_speckles(disp: np.ndarray, cfg: BMConfig, sp: Speckle) -> np.ndarray:
    """A copy of an int16 disparity map (1/16 px) with its speckles set to the invalid value."""
    import cv2

    out = np.ascontiguousarray(disp, dtype=np.int16).copy()
    cv2.filterSpeckles(out, cfg.invalid, sp.window, sp.range)
    return out


def opencv_with_speckles(left: np.ndarray, right: np.ndarray, cfg: BMConfig, sp: Speckle) -> np.ndarray:
    """cv2.StereoBM with its speckle filter on."""
    return opencv_block_match(left, right, cfg, sp.window, sp.range)
