"""Command-line camera parameters shared by `make sim` and `make point`."""
from __future__ import annotations

import argparse
from pathlib import Path

from models.camera import Camera, default_camera, read_camera_file
from models.images import StereoPair


def add_camera_args(p: argparse.ArgumentParser, defaults: str = "models/camera.py") -> None:
    g = p.add_argument_group(f"camera (defaults: {defaults})")
    g.add_argument("--camera", default=None, help="JSON file with f, baseline, cx, cy")
    g.add_argument("--focal", type=float, default=None, help="focal length in pixels")
    g.add_argument("--baseline", type=float, default=None, help="baseline, in the unit depth is wanted in")
    g.add_argument("--cx", type=float, default=None)
    g.add_argument("--cy", type=float, default=None)


def camera_with_args(a: argparse.Namespace, base: dict) -> Camera:
    """The camera base (f, baseline, cx, cy) with --camera FILE, then the single options, applied."""
    params = {k: base[k] for k in ("f", "baseline", "cx", "cy")}
    if a.camera:
        params.update(read_camera_file(Path(a.camera)))
    for key, val in (("f", a.focal), ("baseline", a.baseline), ("cx", a.cx), ("cy", a.cy)):
        if val is not None:
            params[key] = val
    return Camera(float(params["f"]), float(params["baseline"]), float(params["cx"]), float(params["cy"]))


def camera_from_args(a: argparse.Namespace, pair: StereoPair) -> Camera:
    """The pair's camera (models/camera.py defaults, its pair.json or camera.json), then --camera FILE, then
    the single options."""
    cam = default_camera(pair.width, pair.height, pair.meta, pair.folder)
    return camera_with_args(a, {"f": cam.f, "baseline": cam.baseline, "cx": cam.cx, "cy": cam.cy})
