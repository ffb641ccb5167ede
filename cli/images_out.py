"""Pictures of a run: disparity (near = bright), difference maps, and gray stimulus images."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def disparity_image(disp16: np.ndarray, ndisp: int) -> np.ndarray:
    """8-bit gray: 0 = invalid, 1..255 = disparity 0..ndisp-1 (larger disparity = nearer = brighter)."""
    d = disp16.astype(np.float64) / 16.0
    img = 1 + np.clip(d / max(ndisp - 1, 1), 0, 1) * 254
    return np.where(disp16 < 0, 0, np.round(img)).astype(np.uint8)


def depth_image(depth: np.ndarray) -> np.ndarray:
    """8-bit gray: 0 = no depth, else brightness proportional to 1/Z (near = bright), the nearest
    1 % of the pixels saturated at 255."""
    valid = depth > 0
    out = np.zeros(depth.shape, np.uint8)
    if valid.any():
        inv = 1.0 / depth[valid].astype(np.float64)
        top = np.percentile(inv, 99)
        out[valid] = np.round(1 + 254 * np.clip(inv / top, 0, 1)).astype(np.uint8)
    return out


def difference_image(rtl: np.ndarray, model: np.ndarray, background: np.ndarray) -> np.ndarray:
    """BGR: the left view dimmed, mismatching pixels in red (RTL larger) or blue (RTL smaller)."""
    base = (background.astype(np.float64) * 0.4).astype(np.uint8)
    img = np.stack([base] * 3, axis=-1)
    img[rtl > model] = (0, 0, 255)
    img[rtl < model] = (255, 0, 0)
    return img


def write_png(path: Path, img: np.ndarray) -> None:
    import cv2

    if not cv2.imwrite(str(path), img):
        raise OSError(f"cannot write {path}")
