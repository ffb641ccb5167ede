"""Command-line camera parameters shared by `make sim` and `make point`."""
from __future__ import annotations

import argparse
from pathlib import Path

from models.camera import Camera, default_camera, read_camera_file
from models.images import StereoPair


def add_camera_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("camera (defaults: models/camera.py)")
    g.add_argument("--camera", default=None, help="JSON file with f, baseline, cx, cy")
    g.add_argument("--focal", type=float, default=None, help="focal length in pixels")
    g.add_argument("--baseline", type=float, default=None, help="baseline, in the unit depth is wanted in")
    g.add_argument("--cx", type=float, default=None)
    g.add_argument("--cy", type=float, default=None)


def camera_from_args(a: argparse.Namespace, pair: StereoPair, origin: tuple[int, int] = (0, 0)) -> Camera:
    """The pair's camera (models/camera.py defaults, its pair.json or camera.json), then --camera FILE, then
    the single options. origin: the top-left pixel of a crop, whose principal point moves by it."""
    cam = default_camera(pair.width, pair.height, pair.meta, pair.folder)
    params = {"f": cam.f, "baseline": cam.baseline, "cx": cam.cx, "cy": cam.cy}
    if a.camera:
        params.update(read_camera_file(Path(a.camera)))
    for key, val in (("f", a.focal), ("baseline", a.baseline), ("cx", a.cx), ("cy", a.cy)):
        if val is not None:
            params[key] = val
    cam = Camera(float(params["f"]), float(params["baseline"]), float(params["cx"]), float(params["cy"]))
    return cam.shifted(*origin)
