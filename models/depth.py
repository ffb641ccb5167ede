"""Depth from disparity, exactly as the hardware divider computes it.

Format (the contract the RTL's depth stage meets):

- Input: ``disp16``, the block matcher's int16 disparity in 1/16 pixel; ``fb``, the product of the focal
  length in pixels and the baseline in the output's length unit, an unsigned integer of ``FB_BITS`` (24) bits.
- ``Z = 16 * fb / disp16`` rounded to nearest, halves up: ``Z = floor((32 * fb + disp16) / (2 * disp16))``,
  computed by one unsigned integer division (dividend ``32*fb + d``, divisor ``2*d``).
- Output: unsigned ``DEPTH_BITS`` (16) bits; a quotient that does not fit saturates to ``2**DEPTH_BITS - 1``.
- ``disp16 <= 0`` (zero disparity, or the invalid value -16) and ``disp16 == invalid`` (the block matcher's
  invalid value ``(minDisparity - 1) * 16``, positive for minDisparity > 1) give ``INVALID_DEPTH`` = 0. A valid
  depth that rounds to 0 (only when ``fb`` is tiny) also reads 0: 0 always means "no depth".
"""
from __future__ import annotations

import numpy as np

FB_BITS = 24
DEPTH_BITS = 16
INVALID_DEPTH = 0


def depth_from_disparity(disp16: np.ndarray, fb: int, depth_bits: int = DEPTH_BITS,
                         invalid: int = -16) -> np.ndarray:
    """Depth map (uint32 holding ``depth_bits``-bit values) from an int16 disparity map whose invalid value is
    ``invalid`` (``BMConfig.invalid``)."""
    if not 0 <= fb < (1 << FB_BITS):
        raise ValueError(f"fb must fit {FB_BITS} unsigned bits, got {fb}")
    d = np.asarray(disp16).astype(np.int64)
    valid = (d > 0) & (d != invalid)
    safe = np.where(valid, d, 1)
    z = (32 * fb + safe) // (2 * safe)
    z = np.minimum(z, (1 << depth_bits) - 1)
    return np.where(valid, z, INVALID_DEPTH).astype(np.uint32)


def depth_scalar(disp16: int, fb: int, depth_bits: int = DEPTH_BITS, invalid: int = -16) -> int:
    """The same for one pixel (plain Python integers)."""
    if disp16 <= 0 or disp16 == invalid:
        return INVALID_DEPTH
    return min((32 * fb + disp16) // (2 * disp16), (1 << depth_bits) - 1)
