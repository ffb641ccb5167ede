"""The obstacle picture of a run (obstacles.png) and its settings from the command line.

The picture: the left view, the pixels the RTL flagged too close tinted magenta, the band boundaries, the region of
interest, and each band's nearest pixel marked with its distance (from the RTL's band records); the query
point as a cross.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from models.obstacles import NONE


@dataclass(frozen=True)
class ObstacleArgs:
    near: int | None            # None: chosen from the model's depths (auto)
    min_pixels: int
    nbands: int
    query: tuple[int, int] | None   # None: the frame's centre
    roi: tuple[int, int, int, int] | None


def parse_point(text: str) -> tuple[int, int]:
    """'x,y' -> (x, y), non-negative integers."""
    parts = text.split(",")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise ValueError("give the point as x,y (two non-negative integers, for example 320,240)")
    return int(parts[0]), int(parts[1])


def parse_roi(text: str) -> tuple[int, int, int, int]:
    """'x0,y0,x1,y1' -> the region [x0, x1) x [y0, y1)."""
    parts = text.split(",")
    if len(parts) != 4 or not all(p.strip().isdigit() for p in parts):
        raise ValueError("give the region as x0,y0,x1,y1 (four non-negative integers; x1, y1 exclusive)")
    x0, y0, x1, y1 = (int(p) for p in parts)
    if x0 >= x1 or y0 >= y1:
        raise ValueError(f"the region is empty: x0 < x1 and y0 < y1 needed, got {text}")
    return x0, y0, x1, y1


def auto_near(depth: np.ndarray) -> int:
    """A too-close threshold that flags the nearest tenth of the valid depths (at least 1)."""
    valid = depth[depth > 0]
    return max(1, int(np.quantile(valid, 0.1))) if valid.size else 1


def picture(left_rgb: np.ndarray, flags: np.ndarray, bands: list[dict], frame: dict, nbands: int,
            roi: tuple[int, int, int, int] | None, query: tuple[int, int], unit: str) -> np.ndarray:
    """BGR: the view, the too-close tint, band edges, each band's nearest point and the query cross."""
    import cv2

    h, w = flags.shape
    img = left_rgb[..., ::-1].astype(np.float64) * 0.75 if left_rgb.ndim == 3 else \
        np.stack([left_rgb] * 3, axis=-1).astype(np.float64) * 0.75
    tint = np.array([255.0, 60.0, 255.0])      # magenta: it reads on red and on gray scenes
    img[flags] = img[flags] * 0.35 + tint * 0.65
    img = np.ascontiguousarray(np.clip(img, 0, 255).astype(np.uint8))
    scale = max(0.35, min(w, h) / 900)
    thick = max(1, round(scale * 2))
    for b in range(1, nbands):
        x = b * w // nbands
        cv2.line(img, (x, 0), (x, h - 1), (255, 255, 0), 1)
    if roi is not None:
        x0, y0, x1, y1 = roi
        cv2.rectangle(img, (x0, y0), (min(x1, w) - 1, min(y1, h) - 1), (0, 255, 255), 1)
    nearest = frame.get("nearest_band", NONE) if frame else NONE
    for rec in bands:
        if rec["x"] == NONE:
            continue
        colour = (0, 0, 255) if rec["band"] == nearest else (0, 255, 0)
        cv2.circle(img, (rec["x"], rec["y"]), max(3, round(6 * scale)), colour, thick)
        label = f"{rec['min_depth']}" + (" !" if rec["blocked"] else "")
        org = (min(rec["x"] + 6, w - 60), max(rec["y"] - 6, 14))
        cv2.putText(img, label, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), thick + 2, cv2.LINE_AA)
        cv2.putText(img, label, org, cv2.FONT_HERSHEY_SIMPLEX, scale, colour, thick, cv2.LINE_AA)
    qx, qy = query
    if 0 <= qx < w and 0 <= qy < h:
        r = max(4, round(8 * scale))
        cv2.line(img, (qx - r, qy), (qx + r, qy), (255, 0, 255), thick)
        cv2.line(img, (qx, qy - r), (qx, qy + r), (255, 0, 255), thick)
    caption = f"magenta: nearer than the threshold; circles: each band's nearest point ({unit}; ! = blocked)"
    size = scale * 0.8
    while size > 0.2 and cv2.getTextSize(caption, cv2.FONT_HERSHEY_SIMPLEX, size, 1)[0][0] > w - 8:
        size *= 0.9                  # the caption fits the picture's width
    bar = np.full((max(16, round(40 * size)), w, 3), 255, np.uint8)
    cv2.putText(bar, caption, (4, bar.shape[0] - 5), cv2.FONT_HERSHEY_SIMPLEX, size, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([img, bar])
