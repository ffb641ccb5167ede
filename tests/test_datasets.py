"""Datasets in their native layouts (models/datasets.py): tiny Middlebury and KITTI folders written here,
read with the right scale, unknown values, orientation and camera."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from models.datasets import load_any, pairs_in, read_pfm
from models.images import PairError
from models.pairs import resolve_pair

from .test_make_sim import write_pair_folder

W, H = 24, 10


def views(seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.integers(0, 256, (H, W), dtype=np.uint8), rng.integers(0, 256, (H, W), dtype=np.uint8)


def write_pfm(path, top_first: np.ndarray) -> None:
    """PFM as the Middlebury tools write it: little-endian (negative scale), bottom row first."""
    h, w = top_first.shape
    path.write_bytes(f"Pf\n{w} {h}\n-1.0\n".encode() + np.flipud(top_first).astype("<f4").tobytes())


def middlebury_scene(folder, gt_name="disp0.pfm"):
    folder.mkdir(parents=True)
    left, right = views()
    cv2.imwrite(str(folder / "im0.png"), cv2.cvtColor(left, cv2.COLOR_GRAY2BGR))
    cv2.imwrite(str(folder / "im1.png"), right)
    gt = np.arange(H * W, dtype=np.float32).reshape(H, W) / 8
    gt[0, 0] = np.inf
    write_pfm(folder / gt_name, gt)
    (folder / "calib.txt").write_text("cam0=[3997.684 0 1176.728; 0 3997.684 1011.728; 0 0 1]\n"
                                      "cam1=[3997.684 0 1307.839; 0 3997.684 1011.728; 0 0 1]\n"
                                      "doffs=131.111\nbaseline=193.001\nwidth=24\nheight=10\nndisp=280\n")
    return left, gt


@pytest.mark.parametrize("gt_name", ["disp0.pfm", "disp0GT.pfm"])
def test_middlebury_scene(tmp_path, gt_name):
    left, gt = middlebury_scene(tmp_path / "Motorcycle-perfect", gt_name)
    pair = resolve_pair(str(tmp_path / "Motorcycle-perfect"))
    assert np.array_equal(pair.left, left) and pair.width == W and pair.height == H
    assert np.isnan(pair.gt[0, 0]) and pair.gt[H - 1, W - 1] == gt[H - 1, W - 1] == (H * W - 1) / 8
    assert pair.gt[1, 0] == W / 8     # top row first: row 1 starts at W
    cam = pair.meta["camera"]
    assert (cam["f"], cam["baseline"], cam["cx"], cam["cy"]) == (3997.684, 193.001, 1176.728, 1011.728)
    assert pair.meta["doffs"] == 131.111 and pair.meta["suggested_num_disparities"] == 280


def test_pfm_malformed(tmp_path):
    (tmp_path / "d.pfm").write_bytes(b"Pf\n4 3\n-1.0\n" + b"\0" * 10)
    with pytest.raises(PairError, match="bytes of pixels"):
        read_pfm(tmp_path / "d.pfm")
    (tmp_path / "e.pfm").write_bytes(b"P6\n4 3\n255\n")
    with pytest.raises(PairError, match="not a PFM file"):
        read_pfm(tmp_path / "e.pfm")


def kitti_folder(root, year: int, frames=("000000_10", "000001_10")):
    lv, rv, gtdir = (("colored_0", "colored_1", "disp_noc") if year == 2012 else ("image_2", "image_3", "disp_noc_0"))
    for d in (lv, rv, gtdir):
        (root / d).mkdir(parents=True)
    raws = {}
    for i, fid in enumerate(frames):
        left, right = views(i + 3)
        cv2.imwrite(str(root / lv / f"{fid}.png"), cv2.cvtColor(left, cv2.COLOR_GRAY2BGR))
        cv2.imwrite(str(root / rv / f"{fid}.png"), cv2.cvtColor(right, cv2.COLOR_GRAY2BGR))
        raw = np.full((H, W), 256 * 7 + 128, np.uint16)
        raw[2, 3] = 0
        cv2.imwrite(str(root / gtdir / f"{fid}.png"), raw)
        raws[fid] = left
    # a frame with one view only is not a pair
    cv2.imwrite(str(root / lv / "000009_10.png"), views()[0])
    p_left = "721.5377 0 609.5593 44.85728 0 721.5377 172.854 0.2163791 0 0 1 0.002745884"
    p_right = "721.5377 0 609.5593 -339.5242 0 721.5377 172.854 2.199936 0 0 1 0.002729905"
    if year == 2012:
        (root / "calib").mkdir()
        text = "P0: 721.5377 0 609.5593 0 0 721.5377 172.854 0 0 0 1 0\nP1: 721.5377 0 609.5593 -387.5744 0 " \
               "721.5377 172.854 0 0 0 1 0\n"
        for fid in frames:
            (root / "calib" / f"{fid.split('_')[0]}.txt").write_text(text)
    else:
        (root / "calib_cam_to_cam").mkdir()
        for fid in frames:
            (root / "calib_cam_to_cam" / f"{fid.split('_')[0]}.txt").write_text(
                f"P_rect_02: {p_left}\nP_rect_03: {p_right}\n")
    return raws


@pytest.mark.parametrize("year", [2012, 2015])
def test_kitti_training_folder(tmp_path, year):
    root = tmp_path / f"kitti{year}"
    lefts = kitti_folder(root, year)
    refs = pairs_in(root)
    assert [r.name for r in refs] == [f"kitti{year}#000000_10", f"kitti{year}#000001_10"]
    pair = load_any(refs[1].spec)
    assert np.array_equal(pair.left, cv2.cvtColor(cv2.cvtColor(lefts["000001_10"], cv2.COLOR_GRAY2BGR),
                                                  cv2.COLOR_BGR2GRAY))
    assert np.isnan(pair.gt[2, 3]) and pair.gt[0, 0] == 7.5          # (256 * 7 + 128) / 256
    cam = pair.meta["camera"]
    expected_b = 387.5744 / 721.5377 if year == 2012 else (44.85728 + 339.5242) / 721.5377
    assert cam["f"] == 721.5377 and cam["baseline"] == pytest.approx(expected_b) and cam["cx"] == 609.5593
    with pytest.raises(PairError, match="name one as"):
        load_any(root)
    with pytest.raises(PairError, match="no KITTI frame"):
        load_any(f"{root}#000009_10")


def test_a_folder_of_datasets_lists_every_pair(tmp_path):
    write_pair_folder(tmp_path / "sets" / "ours")
    middlebury_scene(tmp_path / "sets" / "mb")
    kitti_folder(tmp_path / "sets" / "kitti", 2015, frames=("000004_10",))
    (tmp_path / "sets" / "empty").mkdir()
    names = [r.name for r in pairs_in(tmp_path / "sets")]
    assert names == ["kitti#000004_10", "mb", "ours"]
    for ref in pairs_in(tmp_path / "sets"):
        assert load_any(ref.spec).width > 0
