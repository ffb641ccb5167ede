"""Block matcher: the integer arithmetic of OpenCV's ``StereoBM`` (and the paper's plain SAD).

With ``prefilter="xsobel"`` and ``subpixel=True`` the output equals ``cv2.StereoBM.compute`` bit for bit
(speckle filter off, minDisparity 0); ``../shared/docs/stereobm-semantics.md`` is the specification.
With ``prefilter="none"`` the cost is the plain SAD of the raw 8-bit intensities (the paper's method) and the
texture threshold is not applied (there is no prefilter centre to measure texture against).

Output: int16 disparity in 1/16 pixel (4 fractional bits); invalid pixels are ``INVALID_DISPARITY`` (-16).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

INVALID_DISPARITY = -16
PREFILTERS = ("xsobel", "none")


@dataclass(frozen=True)
class BMConfig:
    """Block-matcher configuration (run-time and compile-time knobs of the RTL alike)."""

    ndisp: int = 64
    block: int = 9
    prefilter: str = "xsobel"
    cap: int = 31
    texture: int = 10
    uniqueness: int = 15
    subpixel: bool = True

    def __post_init__(self) -> None:
        if self.ndisp < 1:
            raise ValueError(f"ndisp must be >= 1, got {self.ndisp}")
        if self.block < 3 or self.block % 2 == 0:
            raise ValueError(f"block must be odd and >= 3, got {self.block}")
        if self.prefilter not in PREFILTERS:
            raise ValueError(f"prefilter must be one of {PREFILTERS}, got {self.prefilter!r}")
        if not 1 <= self.cap <= 63:
            raise ValueError(f"cap must be in 1..63, got {self.cap}")
        if self.texture < 0 or self.uniqueness < 0:
            raise ValueError("texture and uniqueness must be >= 0")

    @property
    def radius(self) -> int:
        return self.block // 2

    @property
    def first_valid_column(self) -> int:
        """Columns below this are invalid (no full disparity range to the left)."""
        return self.ndisp - 1 + self.radius

    def as_dict(self) -> dict:
        return asdict(self)


def prefilter_xsobel(img: np.ndarray, cap: int) -> np.ndarray:
    """OpenCV's XSOBEL prefilter: clamp(horizontal Sobel, -cap, cap) + cap, values in [0, 2*cap].

    Rows reflect-101 at the top and bottom; columns 0 and W-1 are the constant ``cap``; when the height is
    odd the last row is the constant ``cap`` (OpenCV produces rows in pairs).
    """
    p = img.astype(np.int32)
    h, w = p.shape
    up = np.vstack([p[1:2], p[:-1]])
    down = np.vstack([p[1:], p[-2:-1]])

    def dx(a: np.ndarray) -> np.ndarray:
        return a[:, 2:] - a[:, :-2]

    g = dx(up) + 2 * dx(p) + dx(down)
    out = np.full((h, w), cap, dtype=np.int32)
    out[:, 1:-1] = np.clip(g, -cap, cap) + cap
    if h % 2 == 1:
        out[h - 1, :] = cap
    return out


def prefilter(img: np.ndarray, cfg: BMConfig) -> np.ndarray:
    """The prefiltered image the cost is computed on (int32)."""
    if cfg.prefilter == "xsobel":
        return prefilter_xsobel(img, cfg.cap)
    return img.astype(np.int32)


def box_sum(a: np.ndarray, block: int) -> np.ndarray:
    """Sum over the block x block window of a 2-D uint8/int32 array, for every window fully inside.

    Element [i, j] of the result (shape (H - block + 1, W - block + 1)) is the window centred on
    (i + r, j + r). Exact integer arithmetic (OpenCV's box filter with a 32-bit integer result).
    """
    import cv2

    r = block // 2
    s = cv2.boxFilter(a, cv2.CV_32S, (block, block), normalize=False, borderType=cv2.BORDER_CONSTANT)
    return s[r : a.shape[0] - r, r : a.shape[1] - r]


def sad_volume(lp: np.ndarray, rp: np.ndarray, cfg: BMConfig) -> np.ndarray:
    """SAD(D) for every D and every valid centre: shape (ndisp, H - 2r, W - x0 - r) over rows [r, H-r),
    columns [x0, W-r) with x0 = ndisp - 1 + r."""
    import cv2

    h, w = lp.shape
    r, x0 = cfg.radius, cfg.first_valid_column
    c0 = x0 - r  # window columns needed: [x0 - r, W); the right image at those columns minus D
    left = np.ascontiguousarray(lp[:, c0:], dtype=np.uint8)
    right = rp.astype(np.uint8)
    out = np.empty((cfg.ndisp, h - 2 * r, w - x0 - r), dtype=np.int32)
    for d in range(cfg.ndisp):
        ad = cv2.absdiff(left, np.ascontiguousarray(right[:, c0 - d : w - d]))
        out[d] = box_sum(ad, cfg.block)
    return out


def decide(sad: np.ndarray, texture_sum: np.ndarray | None, cfg: BMConfig) -> np.ndarray:
    """Winner-take-all with OpenCV's tie rule, texture and uniqueness checks and sub-pixel refinement.

    ``sad`` has shape (ndisp, rows, cols); the loops run over disparities on whole 2-D planes.
    """
    nd = cfg.ndisp
    minsad = sad[0].copy()
    best = np.zeros(minsad.shape, dtype=np.int32)
    for d in range(1, nd):
        take = sad[d] <= minsad  # ties go to the largest disparity
        np.copyto(minsad, sad[d], where=take)
        best[take] = d
    invalid = np.zeros(best.shape, dtype=bool)
    if texture_sum is not None:
        invalid |= texture_sum < cfg.texture
    minsad64 = minsad.astype(np.int64)
    if cfg.uniqueness > 0:
        thr = minsad64 + (minsad64 * cfg.uniqueness) // 100
        for d in range(nd):
            invalid |= (sad[d] <= thr) & (np.abs(best - d) >= 2)
    disp = best.astype(np.int64) * 16
    if cfg.subpixel and nd >= 3:
        inside = (best > 0) & (best < nd - 1)
        rows, cols = np.indices(best.shape)
        p = sad[np.clip(best - 1, 0, nd - 1), rows, cols].astype(np.int64)
        n = sad[np.clip(best + 1, 0, nd - 1), rows, cols].astype(np.int64)
        den = p + n - 2 * minsad64 + np.abs(p - n)
        num = (p - n) * 256
        q = np.sign(num) * (np.abs(num) // np.where(den == 0, 1, den))  # C division: toward zero
        q[den == 0] = 0
        disp = np.where(inside, (best * 256 + q + 15) >> 4, disp)
    disp[invalid] = INVALID_DISPARITY
    return disp.astype(np.int16)


def block_match(left: np.ndarray, right: np.ndarray, cfg: BMConfig) -> np.ndarray:
    """Disparity map (int16, 1/16 px, invalid = -16) of two 8-bit gray images of the same size."""
    check_images(left, right, cfg)
    h, w = left.shape
    r, x0 = cfg.radius, cfg.first_valid_column
    out = np.full((h, w), INVALID_DISPARITY, dtype=np.int16)
    if w - r <= x0 or h - r <= r:
        return out
    lp, rp = prefilter(left, cfg), prefilter(right, cfg)
    sad = sad_volume(lp, rp, cfg)
    tex = None
    if cfg.prefilter == "xsobel":
        tex = box_sum(np.abs(lp[:, x0 - r :] - cfg.cap).astype(np.int32), cfg.block)
    out[r : h - r, x0 : w - r] = decide(sad, tex, cfg)
    return out


def check_images(left: np.ndarray, right: np.ndarray, cfg: BMConfig) -> None:
    """Raise ValueError for inputs the block matcher is not defined on."""
    for name, img in (("left", left), ("right", right)):
        if img.ndim != 2 or img.dtype != np.uint8:
            raise ValueError(f"{name} image must be 2-D uint8 gray, got {img.dtype} with shape {img.shape}")
    if left.shape != right.shape:
        raise ValueError(f"left and right images differ in size: {left.shape} vs {right.shape}")
    h, w = left.shape
    if cfg.block >= min(h, w):
        raise ValueError(f"block {cfg.block} must be smaller than both image sides ({w} x {h})")


def opencv_block_match(left: np.ndarray, right: np.ndarray, cfg: BMConfig) -> np.ndarray:
    """``cv2.StereoBM`` with the configuration mapped (xsobel, sub-pixel on only)."""
    import cv2

    if cfg.prefilter != "xsobel" or not cfg.subpixel:
        raise ValueError("OpenCV's StereoBM has only the xsobel prefilter with sub-pixel output")
    if cfg.ndisp % 16:
        raise ValueError(f"OpenCV needs ndisp a multiple of 16, got {cfg.ndisp}")
    bm = cv2.StereoBM_create(numDisparities=cfg.ndisp, blockSize=cfg.block)
    bm.setPreFilterType(cv2.STEREO_BM_PREFILTER_XSOBEL)
    bm.setPreFilterCap(cfg.cap)
    bm.setTextureThreshold(cfg.texture)
    bm.setUniquenessRatio(cfg.uniqueness)
    bm.setMinDisparity(0)
    bm.setSpeckleWindowSize(0)
    bm.setDisp12MaxDiff(-1)
    return bm.compute(left, right)


def explain_pixel(left: np.ndarray, right: np.ndarray, cfg: BMConfig, x: int, y: int) -> dict:
    """Why pixel (x, y) gets its disparity: the SAD of every disparity, the winner (ties to the largest
    disparity), the runner-up (the lowest SAD at least two disparities from the winner, the one the
    uniqueness test compares), the texture sum and the decision; the same arithmetic as ``decide`` for one
    valid centre. ``sad`` is None for a border pixel."""
    h, w = left.shape
    r, x0 = cfg.radius, cfg.first_valid_column
    disp = int(block_match(left, right, cfg)[y, x])
    if not (r <= y < h - r and x0 <= x < w - r):
        return {"x": x, "y": y, "disparity": disp, "sad": None, "reason": "border: outside the valid region "
                f"(columns {x0}..{w - r - 1}, rows {r}..{h - r - 1})"}
    lp, rp = prefilter(left, cfg).astype(np.int32), prefilter(right, cfg).astype(np.int32)
    win = lp[y - r : y + r + 1, x - r : x + r + 1]
    sad = [int(np.abs(win - rp[y - r : y + r + 1, x - r - d : x + r + 1 - d]).sum()) for d in range(cfg.ndisp)]
    best = max(d for d in range(cfg.ndisp) if sad[d] == min(sad))
    far = [d for d in range(cfg.ndisp) if abs(d - best) >= 2]
    second = min(far, key=lambda d: (sad[d], -d)) if far else None
    texture = int(np.abs(win - cfg.cap).sum()) if cfg.prefilter == "xsobel" else None
    threshold = sad[best] + sad[best] * cfg.uniqueness // 100 if cfg.uniqueness > 0 else None
    reasons = []
    if texture is not None and texture < cfg.texture:
        reasons.append(f"texture {texture} < {cfg.texture}")
    if threshold is not None and second is not None and sad[second] <= threshold:
        reasons.append(f"uniqueness: SAD({second}) = {sad[second]} <= {threshold}")
    return {"x": x, "y": y, "disparity": disp, "sad": sad, "best": best, "second": second, "texture": texture,
            "uniqueness_threshold": threshold, "reason": "; ".join(reasons) or "valid"}
