"""Stereo datasets in their native layouts, read into StereoPair: ours, Middlebury 2014/2021, KITTI 2012/2015.

- **Ours** (``../shared/stereo``): ``left.png``, ``right.png`` [, ``gt_left.png`` + ``pair.json``]: models/images.py.
- **Middlebury 2014/2021 scene**: ``im0.png`` (left), ``im1.png``, ground truth ``disp0.pfm`` or ``disp0GT.pfm``
  (float disparity in pixels, ``inf`` = unknown, rows stored bottom to top), ``calib.txt`` with
  ``cam0=[f 0 cx; 0 f cy; 0 0 1]``, ``baseline`` (mm), ``ndisp``, ``doffs``. The focal length, principal point,
  baseline and disparity range come from it. ``doffs`` is the x-difference of the two principal points: the
  true depth is ``Z = baseline * f / (d + doffs)``, while the core computes ``f * B / d``, so its depth is the
  true one only where ``doffs`` is 0 (it is kept in the pair's meta and reported).
- **KITTI 2012/2015 training folder**: views in ``image_0``/``image_1`` or ``colored_0``/``colored_1`` (2012),
  ``image_2``/``image_3`` (2015), files ``<id>_10.png``; every frame id is a pair. Ground truth
  ``disp_noc*/<id>_10.png`` (else ``disp_occ*``), 16-bit, disparity = value / 256, 0 = unknown. Camera from
  ``calib/<id>.txt`` (2012: ``P0``/``P1``) or ``calib_cam_to_cam/<id>.txt`` (2015: ``P_rect_02``/``P_rect_03``):
  f = P[0][0], (cx, cy) = (P[0][2], P[1][2]), baseline = (P_left[0][3] - P_right[0][3]) / f in metres.

``pairs_in(folder)`` lists every pair a folder holds (itself, its KITTI frames, or its subfolders), as
``PairRef`` (a name and how to load it), so a regression can point at any dataset.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .images import PairError, StereoPair, load_pair, read_gray

MIDDLEBURY_VIEWS = ("im0.png", "im1.png")
MIDDLEBURY_GT = ("disp0.pfm", "disp0GT.pfm")
KITTI_VIEWS = (("image_2", "image_3"), ("colored_0", "colored_1"), ("image_0", "image_1"))
KITTI_SCALE = 256.0
FRAME_SEP = "#"      # <kitti folder>#<frame id>


def read_pfm(path: Path) -> np.ndarray:
    """A PFM image as float64, top row first; PairError naming the file when it is malformed."""
    data = Path(path).read_bytes()
    m = re.match(rb"(P[fF])\s+(\d+)\s+(\d+)\s+([-+0-9.eE]+)\s", data)
    if not m:
        raise PairError(f"{path}: not a PFM file (expected 'Pf' or 'PF', width, height and scale)")
    channels = 3 if m.group(1) == b"PF" else 1
    w, h, scale = int(m.group(2)), int(m.group(3)), float(m.group(4))
    need = w * h * channels * 4
    body = data[m.end():m.end() + need]
    if len(body) != need:
        raise PairError(f"{path}: {len(body)} bytes of pixels, {need} expected for {w} x {h}")
    arr = np.frombuffer(body, dtype="<f4" if scale < 0 else ">f4").reshape(h, w, channels)[:, :, 0]
    return np.flipud(arr).astype(np.float64)


def read_middlebury_calib(path: Path) -> dict:
    """calib.txt's keys: cam0 and cam1 as 3 x 3 lists, the rest as numbers."""
    out: dict = {}
    for line in Path(path).read_text().splitlines():
        if "=" not in line:
            continue
        key, _, val = (s.strip() for s in line.partition("="))
        try:
            if val.startswith("["):
                out[key] = [[float(v) for v in row.split()] for row in val.strip("[]").split(";")]
            else:
                out[key] = float(val)
        except ValueError:
            raise PairError(f"{path}: cannot read {key!r} = {val!r}") from None
    for key in ("cam0", "baseline"):
        if key not in out:
            raise PairError(f"{path}: no {key!r}")
    return out


def is_middlebury(folder: Path) -> bool:
    return all((folder / n).is_file() for n in MIDDLEBURY_VIEWS)


def load_middlebury(folder: Path) -> StereoPair:
    import cv2

    folder = Path(folder)
    left, right = (read_gray(folder / n) for n in MIDDLEBURY_VIEWS)
    meta: dict = {"name": folder.name, "layout": "middlebury"}
    calib_path = folder / "calib.txt"
    if calib_path.is_file():
        calib = read_middlebury_calib(calib_path)
        k = calib["cam0"]
        meta["camera"] = {"f": k[0][0], "baseline": calib["baseline"], "cx": k[0][2], "cy": k[1][2]}
        meta["doffs"] = calib.get("doffs", 0.0)
        if "ndisp" in calib:
            meta["suggested_num_disparities"] = int(calib["ndisp"])
    gt = None
    for name in MIDDLEBURY_GT:
        if (folder / name).is_file():
            gt = read_pfm(folder / name)
            gt[~np.isfinite(gt)] = np.nan
            break
    raw = cv2.imread(str(folder / MIDDLEBURY_VIEWS[0]), cv2.IMREAD_COLOR)
    left_rgb = raw[:, :, ::-1].copy() if raw is not None and raw.dtype == np.uint8 else None
    return StereoPair(folder.name, left, right, gt, None, meta, left_rgb, folder)


def kitti_views(folder: Path) -> tuple[str, str] | None:
    for pair in KITTI_VIEWS:
        if all((folder / d).is_dir() for d in pair):
            return pair
    return None


def kitti_frames(folder: Path) -> list[str]:
    """The frame ids of a KITTI training folder (``000000_10`` ...), those with both views."""
    views = kitti_views(folder)
    if views is None:
        return []
    ids = sorted(p.stem for p in (folder / views[0]).glob("*_10.png"))
    return [i for i in ids if (folder / views[1] / f"{i}.png").is_file()]


def read_kitti_calib(folder: Path, frame: str) -> dict | None:
    """f, baseline (m), cx, cy from a frame's projection matrices, None when no calibration is present."""
    seq = frame.split("_")[0]
    for sub, keys in (("calib", ("P0", "P1")), ("calib_cam_to_cam", ("P_rect_02", "P_rect_03"))):
        path = folder / sub / f"{seq}.txt"
        if not path.is_file():
            continue
        mats = {}
        for line in path.read_text().splitlines():
            key, _, val = line.partition(":")
            if key.strip() in keys:
                try:
                    mats[key.strip()] = np.array([float(v) for v in val.split()]).reshape(3, 4)
                except ValueError:
                    raise PairError(f"{path}: cannot read {key.strip()} as a 3 x 4 matrix") from None
        if all(k in mats for k in keys):
            pl, pr = mats[keys[0]], mats[keys[1]]
            f = pl[0, 0]
            return {"f": f, "baseline": (pl[0, 3] - pr[0, 3]) / f, "cx": pl[0, 2], "cy": pl[1, 2]}
        raise PairError(f"{path}: needs {' and '.join(keys)}")
    return None


def load_kitti(folder: Path, frame: str) -> StereoPair:
    import cv2

    folder = Path(folder)
    views = kitti_views(folder)
    if views is None:
        raise PairError(f"{folder}: not a KITTI training folder (no {' / '.join('+'.join(v) for v in KITTI_VIEWS)})")
    lp, rp = folder / views[0] / f"{frame}.png", folder / views[1] / f"{frame}.png"
    left, right = read_gray(lp), read_gray(rp)
    gt = None
    for pattern in ("disp_noc*", "disp_occ*"):
        for d in sorted(folder.glob(pattern)):
            gp = d / f"{frame}.png"
            if gp.is_file():
                raw = cv2.imread(str(gp), cv2.IMREAD_UNCHANGED)
                if raw is None or raw.dtype != np.uint16:
                    raise PairError(f"{gp}: KITTI ground truth must be a 16-bit PNG")
                gt = raw.astype(np.float64) / KITTI_SCALE
                gt[raw == 0] = np.nan
                break
        if gt is not None:
            break
    meta: dict = {"name": f"{folder.name}{FRAME_SEP}{frame}", "layout": "kitti"}
    cam = read_kitti_calib(folder, frame)
    if cam:
        meta["camera"] = cam
    raw = cv2.imread(str(lp), cv2.IMREAD_COLOR)
    left_rgb = raw[:, :, ::-1].copy() if raw is not None and raw.dtype == np.uint8 else None
    return StereoPair(meta["name"], left, right, gt, None, meta, left_rgb, folder)


def load_any(spec: str | Path) -> StereoPair:
    """A pair folder in any supported layout, or ``<KITTI folder>#<frame id>``."""
    text = str(spec)
    if FRAME_SEP in text:
        folder, _, frame = text.rpartition(FRAME_SEP)
        if not kitti_views(Path(folder)):
            raise PairError(f"{folder}: not a KITTI training folder")
        if frame not in kitti_frames(Path(folder)):
            raise PairError(f"{folder}: no KITTI frame {frame!r} with both views")
        return load_kitti(Path(folder), frame)
    folder = Path(text)
    if (folder / "left.png").is_file():
        return load_pair(folder)
    if is_middlebury(folder):
        return load_middlebury(folder)
    if kitti_views(folder):
        raise PairError(f"{folder} is a KITTI folder with {len(kitti_frames(folder))} frames: name one as "
                        f"{folder}{FRAME_SEP}<id>, e.g. {folder}{FRAME_SEP}000000_10")
    return load_pair(folder)


@dataclass(frozen=True)
class PairRef:
    """A pair a dataset folder holds: its name and the spec load_any reads."""
    name: str
    spec: str


def pairs_in(folder: str | Path) -> list[PairRef]:
    """Every pair in a folder: the folder itself (ours or Middlebury), each frame of a KITTI folder, or, for a
    folder of datasets, the pairs of each subfolder (one level down)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise PairError(f"dataset folder not found: {folder}")

    def direct(f: Path) -> list[PairRef]:
        if (f / "left.png").is_file() or is_middlebury(f):
            return [PairRef(f.name, str(f))]
        return [PairRef(f"{f.name}{FRAME_SEP}{i}", f"{f}{FRAME_SEP}{i}") for i in kitti_frames(f)]

    found = direct(folder)
    if not found:
        for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
            found += direct(sub)
    return found
