"""Camera parameters, 3D points and the PLY writer."""
from __future__ import annotations

import numpy as np
import pytest

from models.camera import Camera, default_camera, write_ply


def read_ply(path):
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    n = int(next(line.split()[2] for line in header if line.startswith("element vertex")))
    rec = np.frombuffer(data[end:], dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1"), ("g", "u1"), ("b", "u1")])
    return header, n, rec


def test_points_follow_the_pinhole_model():
    cam = Camera(f=500.0, baseline=100.0, cx=2.0, cy=1.0)
    depth = np.array([[0, 1000, 0], [2000, 0, 500]], dtype=np.uint16)
    p = cam.points(depth)
    assert p[0, 1].tolist() == pytest.approx([(1 - 2) * 1000 / 500, (0 - 1) * 1000 / 500, 1000])
    assert p[1, 0].tolist() == pytest.approx([(0 - 2) * 2000 / 500, 0.0, 2000])
    assert cam.fb == 50000


def test_fb_must_fit_24_bits():
    with pytest.raises(ValueError):
        _ = Camera(f=5000.0, baseline=5000.0, cx=0, cy=0).fb


def test_defaults_and_pair_override(tmp_path):
    cam = default_camera(101, 51)
    assert (cam.f, cam.baseline, cam.cx, cam.cy) == (1000.0, 160.0, 50.0, 25.0)
    (tmp_path / "camera.json").write_text('{"f": 700, "baseline": 50}')
    cam = default_camera(101, 51, {}, tmp_path)
    assert (cam.f, cam.baseline) == (700.0, 50.0)
    assert default_camera(741, 500, {"name": "motorcycle"}).baseline == 193.0


def test_ply_round_trip(tmp_path):
    cam = Camera(f=400.0, baseline=10.0, cx=1.5, cy=1.0)
    depth = np.array([[0, 10, 20, 0], [30, 0, 40, 50]], dtype=np.uint16)
    colors = np.arange(2 * 4 * 3, dtype=np.uint8).reshape(2, 4, 3)
    n = write_ply(tmp_path / "p.ply", cam.points(depth), colors, depth > 0)
    header, count, rec = read_ply(tmp_path / "p.ply")
    assert header[0] == "ply" and "format binary_little_endian 1.0" in header
    assert n == count == 5 == len(rec)
    assert rec["z"].tolist() == [10, 20, 30, 40, 50]
    assert rec["r"].tolist() == colors[depth > 0][:, 0].tolist()
    assert rec["x"][0] == pytest.approx((1 - 1.5) * 10 / 400)
