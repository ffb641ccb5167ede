"""Block matcher: the integer arithmetic of OpenCV's ``StereoBM`` (and the paper's plain SAD).

With ``prefilter="xsobel"`` or ``"normalized"`` and ``subpixel=True`` the output equals
``cv2.StereoBM.compute`` bit for bit (speckle filter off), for any minDisparity and with the left-right check
(``disp12MaxDiff``); ``../shared/docs/stereobm-semantics.md`` is the specification. Where OpenCV's output is
an artefact of its implementation, the model defines the clean result instead (``block_match``).
With ``prefilter="none"`` the cost is the plain SAD of the raw 8-bit intensities (the paper's method) and the
texture threshold is not applied (there is no prefilter centre to measure texture against).

Output: int16 disparity in 1/16 pixel (4 fractional bits); invalid pixels are ``INVALID_DISPARITY`` (-16).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

INVALID_DISPARITY = -16          # the invalid value with minDisparity 0; in general BMConfig.invalid


def invalid_disparity(min_disp: int) -> int:
    """OpenCV's invalid output value for a minDisparity: (minDisparity - 1) * 16."""
    return (min_disp - 1) * 16
PREFILTERS = ("xsobel", "normalized", "none")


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
    min_disp: int = 0            # minDisparity: disparities min_disp .. min_disp + ndisp - 1
    lr_max_diff: int = -1        # disp12MaxDiff, the left-right check's tolerance in pixels; -1 = off
    prefilter_size: int = 9      # preFilterSize of the normalized prefilter, odd 5..255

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
        if self.lr_max_diff < -1:
            raise ValueError(f"lr_max_diff (disp12MaxDiff) must be >= -1 (-1 = off), got {self.lr_max_diff}")
        if not (5 <= self.prefilter_size <= 255 and self.prefilter_size % 2 == 1):
            raise ValueError(f"prefilter_size must be odd and in 5..255, got {self.prefilter_size}")

    @property
    def radius(self) -> int:
        return self.block // 2

    @property
    def max_disp(self) -> int:
        return self.min_disp + self.ndisp - 1

    @property
    def invalid(self) -> int:
        """The invalid output value, (minDisparity - 1) * 16."""
        return invalid_disparity(self.min_disp)

    @property
    def first_valid_column(self) -> int:
        """Columns below this are invalid (no full disparity range to the left)."""
        return max(0, self.max_disp) + self.radius

    def valid_columns(self, width: int) -> tuple[int, int]:
        """The valid columns [lo, hi) of a frame this wide: OpenCV's ``[max(0, maxD) + r, W - r)``, and with
        a negative minDisparity no column at or past ``W + minD`` (OpenCV computes none there)."""
        return self.first_valid_column, min(width - self.radius, width + min(self.min_disp, 0))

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


def prefilter_normalized(img: np.ndarray, size: int, cap: int) -> np.ndarray:
    """OpenCV's NORMALIZED_RESPONSE prefilter: the centre-weighted 3 x 3 cross against the size x size box
    mean, in OpenCV's fixed point, clamped to [-cap, cap] and offset by cap; borders replicated.

    ``sg0 = size^2 // 8``, ``ss = (1024 + sg0) // (2 sg0)``, ``sg = sg0 ss``;
    ``val = ((4 P + P(x-1) + P(x+1) + P(y-1) + P(y+1)) sg - box ss) >> 10`` (a floor).
    OpenCV reads past the image for heights below size // 2 rows; here the rows are replicated there too.
    """
    import cv2

    p = img.astype(np.int32)
    sg0 = size * size // 8
    ss = (1024 + sg0) // (2 * sg0)
    sg = sg0 * ss
    box = cv2.boxFilter(img.astype(np.uint8), cv2.CV_32S, (size, size), normalize=False,
                        borderType=cv2.BORDER_REPLICATE).astype(np.int64)
    e = np.pad(p, 1, mode="edge")
    cross = 4 * p + e[1:-1, :-2] + e[1:-1, 2:] + e[:-2, 1:-1] + e[2:, 1:-1]
    val = (cross.astype(np.int64) * sg - box * ss) >> 10
    return (np.clip(val, -cap, cap) + cap).astype(np.int32)


def prefilter(img: np.ndarray, cfg: BMConfig) -> np.ndarray:
    """The prefiltered image the cost is computed on (int32)."""
    if cfg.prefilter == "xsobel":
        return prefilter_xsobel(img, cfg.cap)
    if cfg.prefilter == "normalized":
        return prefilter_normalized(img, cfg.prefilter_size, cfg.cap)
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


def window_columns(cfg: BMConfig, width: int, x_lo: int, x_hi: int, d: int) -> tuple[np.ndarray, np.ndarray]:
    """The left and right image columns that the windows of centres [x_lo, x_hi) read for disparity index d
    (disparity min_disp + d), as OpenCV's matcher reads them: window column c of the left image clamped to
    the frame, and of the right image ``clamp(c - maxD, 0, W - ndisp) + maxD - D``, which is ``c - D`` except
    where it would leave the frame (past ``W + minD`` with a negative minDisparity the right view's window
    stops moving)."""
    r, nd, maxd = cfg.radius, cfg.ndisp, cfg.max_disp
    c = np.arange(x_lo - r, x_hi + r)
    lcol = np.clip(c, 0, width - 1)
    rcol = np.clip(c - maxd, 0, width - nd) + (nd - 1 - d)
    return lcol, rcol


def sad_volume(lp: np.ndarray, rp: np.ndarray, cfg: BMConfig, x_lo: int | None = None,
               x_hi: int | None = None) -> np.ndarray:
    """SAD for every disparity index d (disparity min_disp + d) and centre: shape (ndisp, H - 2r, x_hi - x_lo)
    over rows [r, H-r) and columns [x_lo, x_hi) (default: the valid columns)."""
    import cv2

    h, w = lp.shape
    if x_lo is None or x_hi is None:
        x_lo, x_hi = cfg.valid_columns(w)
    out = np.empty((cfg.ndisp, h - 2 * cfg.radius, x_hi - x_lo), dtype=np.int32)
    left8, right8 = lp.astype(np.uint8), rp.astype(np.uint8)
    for d in range(cfg.ndisp):
        lcol, rcol = window_columns(cfg, w, x_lo, x_hi, d)
        ad = cv2.absdiff(np.ascontiguousarray(left8[:, lcol]), np.ascontiguousarray(right8[:, rcol]))
        out[d] = box_sum(ad, cfg.block)
    return out


def texture_sums(lp: np.ndarray, cfg: BMConfig, x_lo: int, x_hi: int) -> np.ndarray | None:
    """OpenCV's texture sum of every centre (None without a prefilter: no centre to measure against)."""
    if cfg.prefilter == "none":
        return None
    lcol, _ = window_columns(cfg, lp.shape[1], x_lo, x_hi, 0)
    return box_sum(np.abs(lp[:, lcol] - cfg.cap).astype(np.int32), cfg.block)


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
    disp = disp + 16 * cfg.min_disp
    disp[invalid] = cfg.invalid
    return disp.astype(np.int16)


def lr_check(disp: np.ndarray, cost: np.ndarray, x0: int, cfg: BMConfig) -> np.ndarray:
    """OpenCV's left-right check (``validateDisparity``) on rows of disparities ``disp`` whose first column is
    image column x0, with their winning costs; returns the checked copy.

    Pass 1: every valid pixel x claims ``x2 = x - ((d + 8) >> 4)``; the lowest cost keeps a claim (the first x
    on a tie). Pass 2: a pixel becomes invalid when both ``x - (d >> 4)`` and ``x - ((d + 15) >> 4)`` hold a
    claim that differs from d by more than 16 disp12MaxDiff. OpenCV keeps the costs as 16-bit integers.
    """
    rows, n = disp.shape
    inv = cfg.invalid
    xs = np.arange(x0, x0 + n)
    # a claim or a read lands at most -minD columns right of its centre: every slot is in [0, width)
    width = x0 + n + max(0, -cfg.min_disp) + 1
    d = disp.astype(np.int64)
    c = cost.astype(np.int16).astype(np.int64)
    ok = d != inv
    yy, ii = np.nonzero(ok)
    x = xs[ii]
    x2 = x - ((d[yy, ii] + 8) >> 4)
    key = yy * width + x2
    order = np.lexsort((x, c[yy, ii], key))            # per claimed slot: lowest cost, then first x
    first = np.ones(len(order), bool)
    first[1:] = key[order][1:] != key[order][:-1]
    claim = np.full(rows * width, inv, np.int64)
    win = order[first]
    claim[key[win]] = d[yy[win], ii[win]]
    out = disp.copy()
    lim = 16 * cfg.lr_max_diff
    dv = d[yy, ii]
    bad = np.ones(len(yy), bool)
    for xt in (x - (dv >> 4), x - ((dv + 15) >> 4)):
        inside = (xt >= 0) & (xt < width)
        held = claim[yy * width + np.clip(xt, 0, width - 1)]
        bad &= inside & (held > inv) & (np.abs(held - dv) > lim)
    out[yy[bad], ii[bad]] = inv
    return out


def check_columns(cfg: BMConfig, width: int) -> tuple[int, int]:
    """The columns [lo, hi) whose pixels the left-right check reads: all that OpenCV computes, border ones
    included, ``[max(maxD + 1, 0), W + min(minD, 0))``."""
    return max(cfg.max_disp + 1, 0), width + min(cfg.min_disp, 0)


def decided(lp: np.ndarray, rp: np.ndarray, cfg: BMConfig, x_lo: int, x_hi: int) -> tuple[np.ndarray, np.ndarray]:
    """The disparities (before the left-right check) and the winning SADs of the centres in rows [r, H - r),
    columns [x_lo, x_hi) of two prefiltered images."""
    sad = sad_volume(lp, rp, cfg, x_lo, x_hi)
    return decide(sad, texture_sums(lp, cfg, x_lo, x_hi), cfg), sad.min(axis=0)


def decided_centres(left: np.ndarray, right: np.ndarray, cfg: BMConfig) -> tuple[np.ndarray, np.ndarray, int]:
    """What the left-right check reads: the disparities and winning SADs of the centres of
    ``check_columns`` in rows [r, H - r), and the first column (empty arrays when there are none)."""
    check_images(left, right, cfg)
    h, w = left.shape
    r = cfg.radius
    lo, hi = check_columns(cfg, w)
    if hi <= lo or h - r <= r:
        return np.empty((0, 0), np.int16), np.empty((0, 0), np.int32), lo
    return (*decided(prefilter(left, cfg), prefilter(right, cfg), cfg, lo, hi), lo)


def block_match(left: np.ndarray, right: np.ndarray, cfg: BMConfig) -> np.ndarray:
    """Disparity map (int16, 1/16 px, invalid = ``cfg.invalid``) of two 8-bit gray images of the same size.

    Clean behaviour where OpenCV's is an artefact: a frame with no valid pixel is all invalid (OpenCV leaves
    its output unwritten then), and row H - r is invalid like every border row (with a positive minDisparity,
    OpenCV's last valid row spills minD values into its first columns, differently with several threads).
    """
    check_images(left, right, cfg)
    h, w = left.shape
    r = cfg.radius
    out = np.full((h, w), cfg.invalid, dtype=np.int16)
    x_lo, x_hi = cfg.valid_columns(w)
    if x_hi <= x_lo or h - r <= r:
        return out
    lp, rp = prefilter(left, cfg), prefilter(right, cfg)
    c_lo, c_hi = check_columns(cfg, w) if cfg.lr_max_diff >= 0 else (x_lo, x_hi)
    disp, cost = decided(lp, rp, cfg, c_lo, c_hi)
    if cfg.lr_max_diff >= 0:
        disp = lr_check(disp, cost, c_lo, cfg)
    out[r : h - r, x_lo:x_hi] = disp[:, x_lo - c_lo : x_hi - c_lo]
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


def opencv_block_match(left: np.ndarray, right: np.ndarray, cfg: BMConfig, speckle_window: int = 0,
                       speckle_range: int = 0) -> np.ndarray:
    """``cv2.StereoBM`` with the configuration mapped (a prefilter and sub-pixel output only), the speckle
    filter off unless a window is given (models/speckle.py). With a positive
    minDisparity OpenCV runs on one thread: with several, a stripe's last row spills minD values into the
    next stripe's first row, in an order that varies between runs (the spill after the last valid row, which
    one thread leaves too, is in ``opencv_artefacts``)."""
    import cv2

    if cfg.prefilter == "none" or not cfg.subpixel:
        raise ValueError("OpenCV's StereoBM has only the xsobel and normalized prefilters, with sub-pixel output")
    if cfg.ndisp % 16:
        raise ValueError(f"OpenCV needs ndisp a multiple of 16, got {cfg.ndisp}")
    bm = cv2.StereoBM_create(numDisparities=cfg.ndisp, blockSize=cfg.block)
    bm.setPreFilterType(cv2.STEREO_BM_PREFILTER_XSOBEL if cfg.prefilter == "xsobel"
                        else cv2.STEREO_BM_PREFILTER_NORMALIZED_RESPONSE)
    bm.setPreFilterSize(cfg.prefilter_size)
    bm.setPreFilterCap(cfg.cap)
    bm.setTextureThreshold(cfg.texture)
    bm.setUniquenessRatio(cfg.uniqueness)
    bm.setMinDisparity(cfg.min_disp)
    bm.setSpeckleWindowSize(speckle_window)
    bm.setSpeckleRange(speckle_range)
    bm.setDisp12MaxDiff(cfg.lr_max_diff)
    if cfg.min_disp <= 0:
        return bm.compute(left, right)
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        return bm.compute(left, right)
    finally:
        cv2.setNumThreads(threads)


def opencv_artefacts(shape: tuple[int, int], cfg: BMConfig) -> np.ndarray:
    """The pixels where ``block_match`` defines a clean result and OpenCV does not (see block_match): all of
    a frame without valid pixels, and with a positive minDisparity the first minD columns of row H - r."""
    h, w = shape
    mask = np.zeros(shape, bool)
    lo, hi = cfg.valid_columns(w)
    if hi <= lo or h - cfg.radius <= cfg.radius:
        mask[:] = True
    elif cfg.min_disp > 0:
        mask[h - cfg.radius, : cfg.min_disp] = True
    return mask


def explain_pixel(left: np.ndarray, right: np.ndarray, cfg: BMConfig, x: int, y: int) -> dict:
    """Why pixel (x, y) gets its disparity: the SAD of every disparity (``sad[i]`` is disparity
    min_disp + i), the winner (ties to the largest disparity), the runner-up (the lowest SAD at least two
    disparities from the winner, the one the uniqueness test compares), the texture sum and the decision;
    the same arithmetic as ``decide`` for one valid centre. ``sad`` is None for a border pixel."""
    h, w = left.shape
    r = cfg.radius
    lo, hi = cfg.valid_columns(w)
    disp = int(block_match(left, right, cfg)[y, x])
    if not (r <= y < h - r and lo <= x < hi):
        return {"x": x, "y": y, "disparity": disp, "sad": None, "reason": "border: outside the valid region "
                f"(columns {lo}..{hi - 1}, rows {r}..{h - r - 1})"}
    lp, rp = prefilter(left, cfg).astype(np.int32), prefilter(right, cfg).astype(np.int32)
    rows = slice(y - r, y + r + 1)
    sad = []
    for d in range(cfg.ndisp):
        lcol, rcol = window_columns(cfg, w, x, x + 1, d)
        sad.append(int(np.abs(lp[rows][:, lcol] - rp[rows][:, rcol]).sum()))
    best = max(d for d in range(cfg.ndisp) if sad[d] == min(sad))
    far = [d for d in range(cfg.ndisp) if abs(d - best) >= 2]
    second = min(far, key=lambda d: (sad[d], -d)) if far else None
    lcol, _ = window_columns(cfg, w, x, x + 1, 0)
    texture = int(np.abs(lp[rows][:, lcol] - cfg.cap).sum()) if cfg.prefilter != "none" else None
    threshold = sad[best] + sad[best] * cfg.uniqueness // 100 if cfg.uniqueness > 0 else None
    reasons = []
    if texture is not None and texture < cfg.texture:
        reasons.append(f"texture {texture} < {cfg.texture}")
    if threshold is not None and second is not None and sad[second] <= threshold:
        reasons.append(f"uniqueness: SAD({cfg.min_disp + second}) = {sad[second]} <= {threshold}")
    if not reasons and disp == cfg.invalid and cfg.lr_max_diff >= 0:
        reasons.append(f"left-right check: the claims at its match differ by more than {cfg.lr_max_diff} px")
    m = cfg.min_disp
    return {"x": x, "y": y, "disparity": disp, "sad": sad, "min_disp": m, "best": m + best,
            "second": None if second is None else m + second, "texture": texture,
            "uniqueness_threshold": threshold, "reason": "; ".join(reasons) or "valid"}
