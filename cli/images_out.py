"""Pictures of a run: disparity and depth in the viridis colour map with a colour bar, difference maps."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from models.stereobm import BMConfig


def difference_image(rtl: np.ndarray, model: np.ndarray, background: np.ndarray) -> np.ndarray:
    """BGR: the left view dimmed, mismatching pixels in red (RTL larger) or blue (RTL smaller)."""
    base = (background.astype(np.float64) * 0.4).astype(np.uint8)
    img = np.stack([base] * 3, axis=-1)
    img[rtl > model] = (0, 0, 255)
    img[rtl < model] = (255, 0, 0)
    return img


def colour_map(values: np.ndarray, vmax: float, valid: np.ndarray, vmin: float = 0.0) -> np.ndarray:
    """BGR in the perceptually uniform viridis map, vmin..vmax; invalid pixels black."""
    import cv2

    span = max(vmax - vmin, 1e-9)
    scaled = np.round(np.clip((np.nan_to_num(values) - vmin) / span, 0, 1) * 255).astype(np.uint8)
    img = cv2.applyColorMap(scaled, cv2.COLORMAP_VIRIDIS)
    img[~valid] = 0
    return img


def with_colour_bar(img: np.ndarray, vmax: float, unit: str, ticks: int = 5, vmin: float = 0.0) -> np.ndarray:
    """The image with a viridis colour bar below it, labelled vmin..vmax in unit."""
    import cv2

    h, w = img.shape[:2]
    bar_h, label_h = max(8, h // 24), 16
    ramp = np.tile(np.linspace(0, 255, w).astype(np.uint8), (bar_h, 1))
    bar = cv2.applyColorMap(ramp, cv2.COLORMAP_VIRIDIS)
    labels = np.full((label_h, w, 3), 255, np.uint8)
    for i in range(ticks):
        x = int(round(i * (w - 1) / (ticks - 1)))
        text = f"{vmin + (vmax - vmin) * i / (ticks - 1):.3g}" + (f" {unit}" if i == ticks - 1 else "")
        size = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, 0.35, 1)[0][0]
        cv2.putText(labels, text, (min(max(0, x - size // 2), max(0, w - size)), label_h - 4),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([img, bar, labels])


def disparity_colour(disp16: np.ndarray, cfg: BMConfig) -> np.ndarray:
    """The core's disparity (1/16 px) in viridis, min(0, minDisparity)..minDisparity+NDISP-1 px, with its
    colour bar in pixels (invalid pixels, at the configuration's invalid value, black)."""
    top, low = cfg.max_disp, min(0, cfg.min_disp)
    return with_colour_bar(colour_map(disp16 / 16.0, top, disp16 > cfg.invalid, low), top, "px", vmin=low)


def depth_colour(depth: np.ndarray, unit: str) -> np.ndarray:
    """Depth in viridis (near = dark), 0..the 99th percentile, with its colour bar in the baseline's unit."""
    valid = depth > 0
    top = float(np.percentile(depth[valid], 99)) if valid.any() else 1.0
    return with_colour_bar(colour_map(depth.astype(np.float64), top, valid), top, unit)


def write_png(path: Path, img: np.ndarray) -> None:
    import cv2

    if not cv2.imwrite(str(path), img):
        raise OSError(f"cannot write {path}")
