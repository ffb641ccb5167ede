"""Stereo pair input: reading views, the one colour-to-gray conversion, ground truth and masks.

Gray conversion (used everywhere: tests, model, RTL stimulus): OpenCV's ``cvtColor`` BGR->GRAY, the
ITU-R BT.601 luma in fixed point, ``Y = (1868*B + 9617*G + 4899*R + 8192) >> 14``. A one-channel image is
used as it is; an alpha channel is dropped; 16-bit images are rejected (the core takes 8-bit pixels).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

VIEW_NAMES = ("left.png", "right.png")


class PairError(ValueError):
    """A stereo pair that cannot be used: missing or unreadable file, sizes that differ."""


def to_gray(img: np.ndarray, order: str = "bgr") -> np.ndarray:
    """8-bit gray image from an 8-bit gray, BGR(A) or RGB(A) array."""
    import cv2

    if img.dtype != np.uint8:
        raise PairError(f"expected 8-bit pixels, got {img.dtype}")
    if img.ndim == 2:
        return img
    if img.ndim == 3 and img.shape[2] in (3, 4):
        code = cv2.COLOR_BGR2GRAY if order == "bgr" else cv2.COLOR_RGB2GRAY
        return cv2.cvtColor(np.ascontiguousarray(img[:, :, :3]), code)
    if img.ndim == 3 and img.shape[2] == 1:
        return img[:, :, 0]
    raise PairError(f"cannot convert an image of shape {img.shape} to gray")


def read_gray(path: str | Path) -> np.ndarray:
    """Read PNG / PGM / PPM (anything OpenCV reads) as 8-bit gray; clear errors for bad files."""
    import cv2

    path = Path(path)
    if not path.is_file():
        raise PairError(f"image not found: {path}")
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise PairError(f"cannot read image (not an image file, or corrupt): {path}")
    try:
        return to_gray(img)
    except PairError as e:
        raise PairError(f"{path}: {e}") from None


@dataclass
class StereoPair:
    """A rectified pair in gray, with optional ground truth (disparity in pixels, NaN = unknown)."""

    name: str
    left: np.ndarray
    right: np.ndarray
    gt: np.ndarray | None = None
    mask: np.ndarray | None = None  # True = evaluated (non-occluded), where the pair has a mask
    meta: dict = field(default_factory=dict)
    left_rgb: np.ndarray | None = None  # the left view in colour (RGB), for coloured point clouds
    folder: Path | None = None

    def __post_init__(self) -> None:
        if self.left.shape != self.right.shape:
            raise PairError(
                f"pair {self.name!r}: left is {self.left.shape[1]}x{self.left.shape[0]} but right is "
                f"{self.right.shape[1]}x{self.right.shape[0]} (W x H); the views must have the same size"
            )
        for what, arr in (("ground truth", self.gt), ("mask", self.mask)):
            if arr is not None and arr.shape != self.left.shape:
                where = f" ({self.folder})" if self.folder else ""
                raise PairError(f"pair {self.name!r}{where}: the {what} is {arr.shape[1]} x {arr.shape[0]} but the "
                                f"views are {self.width} x {self.height} (W x H)")

    @property
    def width(self) -> int:
        return self.left.shape[1]

    @property
    def height(self) -> int:
        return self.left.shape[0]

    def crop(self, width: int, height: int, x: int = 0, y: int = 0) -> StereoPair:
        """A window of the pair (same window in both views and the ground truth)."""
        s = np.s_[y : y + height, x : x + width]
        return StereoPair(
            f"{self.name}[{x}:{x + width},{y}:{y + height}]",
            np.ascontiguousarray(self.left[s]),
            np.ascontiguousarray(self.right[s]),
            None if self.gt is None else self.gt[s],
            None if self.mask is None else self.mask[s],
            dict(self.meta),
            None if self.left_rgb is None else self.left_rgb[s],
            self.folder,
        )


def is_number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and bool(np.isfinite(v))


# pair.json keys that must be numbers when present
META_NUMBERS = ("gt_scale", "gt_unknown_value", "suggested_num_disparities")


def read_pair_meta(path: Path) -> dict:
    """A pair folder's pair.json (empty when absent); PairError naming the file when it is malformed."""
    if not path.is_file():
        return {}
    try:
        meta = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise PairError(f"{path}: not a readable JSON file ({e})") from None
    if not isinstance(meta, dict):
        raise PairError(f"{path}: expected a JSON object, got {type(meta).__name__}")
    for key in META_NUMBERS:
        if key in meta and not is_number(meta[key]):
            raise PairError(f"{path}: {key!r} must be a number, got {meta[key]!r}")
    if "name" in meta and not isinstance(meta["name"], str):
        raise PairError(f"{path}: 'name' must be a string, got {meta['name']!r}")
    return meta


def load_pair(folder: str | Path) -> StereoPair:
    """Load a pair folder in the layout of ``../shared/stereo/``: left.png, right.png, and optionally
    gt_left.png (scaled by ``gt_scale`` from pair.json, 0 = unknown) and mask_nonocc.png."""
    import cv2

    folder = Path(folder)
    if not folder.is_dir():
        raise PairError(f"stereo pair folder not found: {folder}")
    meta = read_pair_meta(folder / "pair.json")
    left, right = (read_gray(folder / n) for n in VIEW_NAMES)
    left_rgb = None
    raw_left = cv2.imread(str(folder / VIEW_NAMES[0]), cv2.IMREAD_COLOR)
    if raw_left is not None and raw_left.dtype == np.uint8:
        left_rgb = raw_left[:, :, ::-1].copy()
    gt = mask = None
    gt_path = folder / "gt_left.png"
    if gt_path.is_file():
        if "gt_scale" not in meta:
            raise PairError(f"{gt_path} needs 'gt_scale' in {folder / 'pair.json'} to be read")
        if not is_number(meta["gt_scale"]) or meta["gt_scale"] <= 0:
            raise PairError(f"{folder / 'pair.json'}: 'gt_scale' must be a positive number (ground truth = "
                            f"value / gt_scale), got {meta['gt_scale']!r}")
        raw = cv2.imread(str(gt_path), cv2.IMREAD_UNCHANGED)
        if raw is None:
            raise PairError(f"cannot read ground truth: {gt_path}")
        if raw.ndim == 3:
            raw = raw[:, :, 0]
        gt = raw.astype(np.float64) / float(meta["gt_scale"])
        gt[raw == meta.get("gt_unknown_value", 0)] = np.nan
    mask_path = folder / "mask_nonocc.png"
    if mask_path.is_file():
        m = cv2.imread(str(mask_path), cv2.IMREAD_UNCHANGED)
        if m is None:
            raise PairError(f"cannot read the mask: {mask_path}")
        mask = (m if m.ndim == 2 else m[:, :, 0]) == 255
    return StereoPair(meta.get("name", folder.name), left, right, gt, mask, meta, left_rgb, folder)
