"""Command-line camera parameters shared by `make sim` and `make point`."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from models.camera import Camera, default_camera
from models.images import StereoPair


def add_camera_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("camera (defaults: models/camera.py)")
    g.add_argument("--camera", default=None, help="JSON file with f, baseline, cx, cy")
    g.add_argument("--focal", type=float, default=None, help="focal length in pixels")
    g.add_argument("--baseline", type=float, default=None, help="baseline, in the unit depth is wanted in")
    g.add_argument("--cx", type=float, default=None)
    g.add_argument("--cy", type=float, default=None)


def camera_from_args(a: argparse.Namespace, pair: StereoPair) -> Camera:
    cam = default_camera(pair.width, pair.height, pair.meta, pair.folder)
    params = {"f": cam.f, "baseline": cam.baseline, "cx": cam.cx, "cy": cam.cy}
    if a.camera:
        path = Path(a.camera)
        if not path.is_file():
            raise OSError(f"camera file not found: {path}")
        params.update(json.loads(path.read_text()))
    for key, val in (("f", a.focal), ("baseline", a.baseline), ("cx", a.cx), ("cy", a.cy)):
        if val is not None:
            params[key] = val
    if params["f"] <= 0 or params["baseline"] <= 0:
        raise ValueError("focal length and baseline must be positive")
    return Camera(float(params["f"]), float(params["baseline"]), float(params["cx"]), float(params["cy"]))
