"""Quality metrics of a disparity map (int16, 1/16 px) against ground truth in pixels. A pixel is valid when its
value exceeds the map's invalid value ``invalid`` (``(minDisparity - 1) * 16``, -16 by default: every valid value
is at least ``16 * minDisparity``).

- Evaluated pixels: ground truth known (finite, non-zero in the file) and, where the pair has one, inside the
  non-occluded mask.
- Bad-pixel rate at threshold t: share of evaluated pixels that are invalid or off by more than t pixels
  (the Middlebury convention: a hole counts as bad).
- Density: share of all pixels with a valid disparity. MAE: mean |d - gt| over evaluated pixels that are valid.
"""
from __future__ import annotations

import numpy as np

THRESHOLDS = (0.5, 1.0, 2.0, 4.0)


def evaluated(gt: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    ev = np.isfinite(gt)
    if mask is not None:
        ev &= mask
    return ev


def valid(disp16: np.ndarray, invalid: int = -16) -> np.ndarray:
    """The pixels with a disparity (above the invalid value)."""
    return disp16 > invalid


def bad_pixel_rate(disp16: np.ndarray, gt: np.ndarray, threshold: float, mask: np.ndarray | None = None,
                   invalid: int = -16) -> float | None:
    ev = evaluated(gt, mask)
    n = int(ev.sum())
    if n == 0:
        return None
    d = disp16.astype(np.float64) / 16.0
    bad = ~valid(disp16, invalid) | ~(np.abs(d - np.nan_to_num(gt)) <= threshold)
    return float((bad & ev).sum()) / n


def bad_among_valid(disp16: np.ndarray, gt: np.ndarray, threshold: float, mask: np.ndarray | None = None,
                    invalid: int = -16) -> float | None:
    """Share of the evaluated pixels with a valid disparity that are off by more than the threshold (holes
    not counted: what a filter that invalidates wrong matches improves)."""
    sel = evaluated(gt, mask) & valid(disp16, invalid)
    n = int(sel.sum())
    if n == 0:
        return None
    d = disp16.astype(np.float64) / 16.0
    return float((~(np.abs(d - np.nan_to_num(gt)) <= threshold) & sel).sum()) / n


def density(disp16: np.ndarray, invalid: int = -16) -> float:
    return float(valid(disp16, invalid).sum()) / disp16.size


def mean_abs_error(disp16: np.ndarray, gt: np.ndarray, mask: np.ndarray | None = None,
                   invalid: int = -16) -> float | None:
    sel = evaluated(gt, mask) & valid(disp16, invalid)
    if not sel.any():
        return None
    return float(np.abs(disp16[sel] / 16.0 - gt[sel]).mean())


def mismatches(a: np.ndarray, b: np.ndarray) -> int:
    """Exact count of pixels whose values differ (maps of the same shape)."""
    if a.shape != b.shape:
        raise ValueError(f"maps differ in shape: {a.shape} vs {b.shape}")
    return int(np.count_nonzero(a != b))


def score(disp16: np.ndarray, gt: np.ndarray | None, mask: np.ndarray | None = None, invalid: int = -16) -> dict:
    """All metrics as a dict (bad rates None without ground truth)."""
    out: dict = {"density": density(disp16, invalid)}
    for t in THRESHOLDS:
        out[f"bad_{t:g}px"] = None if gt is None else bad_pixel_rate(disp16, gt, t, mask, invalid)
    out["mae_px"] = None if gt is None else mean_abs_error(disp16, gt, mask, invalid)
    return out
