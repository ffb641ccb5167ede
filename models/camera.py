"""Camera parameters for depth and 3D points: focal length f (pixels), baseline B (the depth unit, e.g. mm),
principal point (cx, cy) in pixels.

- Depth: the core's Z (an integer in the unit of B) from ``fb = round(f * B)``, 24-bit unsigned.
- 3D point of pixel (x, y) with depth Z: ``X = (x - cx) * Z / f``, ``Y = (y - cy) * Z / f``, ``Z``.
- Defaults (calibration of the shared 2001/2003/2005 pairs is not published with them): f = 1000 px,
  B = 160 mm, principal point at the image centre. The embedded motorcycle pair carries the Middlebury 2014
  calibration scaled to its quarter size (f = 995 px, B = 193 mm, cx = 311, cy = 255; approximate, since
  scikit-image's copy is 741 x 500). A pair folder may override them with a ``camera.json``
  (``{"f": .., "baseline": .., "cx": .., "cy": ..}``), the command line overrides both.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .depth import FB_BITS

DEFAULT_F = 1000.0
DEFAULT_BASELINE = 160.0
MOTORCYCLE = {"f": 995.0, "baseline": 193.0, "cx": 311.2, "cy": 254.9}


@dataclass(frozen=True)
class Camera:
    f: float
    baseline: float
    cx: float
    cy: float

    def __post_init__(self) -> None:
        for name in ("f", "baseline", "cx", "cy"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"camera {name} must be a finite number, got {getattr(self, name)}")
        if self.f <= 0 or self.baseline <= 0:
            raise ValueError(f"focal length and baseline must be positive (f = {self.f:g}, baseline = "
                             f"{self.baseline:g})")

    def shifted(self, dx: float, dy: float) -> Camera:
        """The same camera for a window whose top-left pixel is (dx, dy) of this camera's image."""
        return Camera(self.f, self.baseline, self.cx - dx, self.cy - dy)

    @property
    def fb(self) -> int:
        fb = round(self.f * self.baseline)
        if not 0 <= fb < (1 << FB_BITS):
            raise ValueError(f"f x baseline = {fb} does not fit {FB_BITS} unsigned bits (choose a coarser unit)")
        return fb

    def points(self, depth: np.ndarray) -> np.ndarray:
        """(H, W, 3) float array of X, Y, Z for a depth map (Z = 0: no point)."""
        h, w = depth.shape
        ys, xs = np.indices((h, w), dtype=np.float64)
        z = depth.astype(np.float64)
        return np.stack([(xs - self.cx) * z / self.f, (ys - self.cy) * z / self.f, z], axis=-1)

    def as_dict(self) -> dict:
        return asdict(self) | {"fb": self.fb}


CAMERA_KEYS = ("f", "baseline", "cx", "cy")


def camera_fields(data: object, source: str) -> dict:
    """The camera keys of a JSON object, each a finite number; ValueError naming the source otherwise."""
    if not isinstance(data, dict):
        raise ValueError(f"{source}: expected a JSON object with {', '.join(CAMERA_KEYS)}, got {type(data).__name__}")
    fields = {}
    for key in CAMERA_KEYS:
        if key in data:
            v = data[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
                raise ValueError(f"{source}: {key!r} must be a number, got {v!r}")
            fields[key] = float(v)
    return fields


def read_camera_file(path: Path) -> dict:
    """The camera keys of a camera.json; ValueError naming the file when it is missing or malformed."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"camera file not found: {path}")
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: not a readable JSON file ({e})") from None
    return camera_fields(data, str(path))


def default_camera(width: int, height: int, meta: dict | None = None, folder: Path | None = None) -> Camera:
    """The documented defaults, a pair's own camera (meta 'camera' or camera.json)."""
    params = {"f": DEFAULT_F, "baseline": DEFAULT_BASELINE, "cx": (width - 1) / 2, "cy": (height - 1) / 2}
    if meta and meta.get("camera") is not None:
        params.update(camera_fields(meta["camera"], "pair.json 'camera'"))
    elif meta and meta.get("name") == "motorcycle":
        params.update(MOTORCYCLE)
    if folder is not None and (folder / "camera.json").is_file():
        params.update(read_camera_file(folder / "camera.json"))
    return Camera(params["f"], params["baseline"], params["cx"], params["cy"])


def write_ply(path: Path, points: np.ndarray, colors: np.ndarray, valid: np.ndarray) -> int:
    """Binary little-endian PLY of the valid points with 8-bit RGB colours; returns the point count."""
    pts = points[valid].astype("<f4")
    col = colors[valid].astype(np.uint8)
    n = len(pts)
    rec = np.empty(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1"), ("g", "u1"), ("b", "u1")])
    rec["x"], rec["y"], rec["z"] = pts[:, 0], pts[:, 1], pts[:, 2]
    rec["r"], rec["g"], rec["b"] = col[:, 0], col[:, 1], col[:, 2]
    header = ("ply\nformat binary_little_endian 1.0\ncomment stereo depth core point cloud\n"
              f"element vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n")
    with open(path, "wb") as fh:
        fh.write(header.encode("ascii"))
        fh.write(rec.tobytes())
    return n
