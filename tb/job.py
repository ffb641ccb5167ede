"""The job file that carries stimulus and expected output from pytest / `make sim` into the simulator
process (environment variable SBM_JOB), and the result file that comes back (SBM_RESULT)."""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from models.depth import depth_from_disparity
from models.obstacles import ObstacleConfig
from models.stereobm import invalid_disparity

DEFAULT_FB = 160_000   # focal length 1000 px x baseline 160 mm: depth in mm


@dataclass
class FrameSpec:
    left: np.ndarray
    right: np.ndarray
    expected: np.ndarray            # model disparity, int16
    cap: int = 31
    texture: int = 10
    uniqueness: int = 15
    fb: int = DEFAULT_FB            # focal length x baseline, for the depth output
    min_disp: int = 0               # minDisparity (cfg_min_disp); the expected map was computed with it
    lr_max_diff: int = -1           # disp12MaxDiff (cfg_lr_on, cfg_lr_max; -1 = the check off), as above
    # the obstacle settings (models/obstacles.py): too-close depth, pixels that block a band, the region of
    # interest (x0, y0, x1, y1; None = the frame) and the query point
    near: int = 1000
    min_pixels: int = 1
    roi: tuple[int, int, int, int] | None = None
    query: tuple[int, int] = (0, 0)

    def obstacle_config(self, nbands: int) -> ObstacleConfig:
        return ObstacleConfig(nbands, self.near, self.min_pixels,
                              tuple(self.roi) if self.roi is not None else None, tuple(self.query))

    @property
    def invalid(self) -> int:
        """The disparity of an invalid pixel, (minDisparity - 1) * 16."""
        return invalid_disparity(self.min_disp)

    def expected_depth(self) -> np.ndarray:
        return depth_from_disparity(self.expected, self.fb, invalid=self.invalid)

    def expected_beats(self) -> np.ndarray:
        """The output beats the core must produce: {depth, disparity} as uint32."""
        return pack(self.expected, self.expected_depth())


def pack(disp: np.ndarray, depth: np.ndarray) -> np.ndarray:
    return (depth.astype(np.int64) << 16) | (disp.astype(np.int64) & 0xFFFF)


def unpack(beats: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(int16 disparity, uint16 depth) from output beats."""
    b = np.asarray(beats, dtype=np.int64)
    return (b & 0xFFFF).astype(np.uint16).view(np.int16), ((b >> 16) & 0xFFFF).astype(np.uint16)


@dataclass
class JobSettings:
    source_pause: str = "none"      # tb.pause.make kinds
    sink_pause: str = "none"
    seed: int = 1
    period_ns: float = 10.0
    progress: bool = False          # log a progress line every few seconds
    name: str = "job"
    extra: dict = field(default_factory=dict)


def write_job(path: Path, frames: list[FrameSpec], settings: JobSettings) -> None:
    arrays = {}
    meta = []
    for i, f in enumerate(frames):
        arrays[f"left_{i}"] = f.left
        arrays[f"right_{i}"] = f.right
        arrays[f"expected_{i}"] = f.expected
        meta.append({"cap": f.cap, "texture": f.texture, "uniqueness": f.uniqueness, "fb": f.fb,
                     "min_disp": f.min_disp, "lr_max_diff": f.lr_max_diff,
                     "near": f.near, "min_pixels": f.min_pixels, "roi": f.roi, "query": f.query})
    arrays["meta"] = np.array(json.dumps({"frames": meta, "settings": asdict(settings)}))
    np.savez(path, **arrays)


def read_job(path: Path) -> tuple[list[FrameSpec], JobSettings]:
    z = np.load(path)
    meta = json.loads(str(z["meta"]))
    frames = [
        FrameSpec(z[f"left_{i}"], z[f"right_{i}"], z[f"expected_{i}"],
                  **{**m, "roi": tuple(m["roi"]) if m.get("roi") is not None else None,
                     "query": tuple(m.get("query", (0, 0)))})
        for i, m in enumerate(meta["frames"])
    ]
    return frames, JobSettings(**meta["settings"])


def write_result(path: Path, received: list[np.ndarray], stats: dict,
                 record: list[tuple[np.ndarray, np.ndarray]] | None = None,
                 flags: list[np.ndarray | None] | None = None) -> None:
    """Received frames are packed output beats; stored as disparity_i (int16) and depth_i (uint16).
    record: per job frame, the simulation times (ns, int64, H x W, -1 = never) at which each pixel's input
    beat was accepted and its output beat left (in_ns_i, out_ns_i). flags: each frame's too-close flags
    (near_i, uint8)."""
    arrays = {}
    for i, r in enumerate(received):
        arrays[f"disparity_{i}"], arrays[f"depth_{i}"] = unpack(r)
    for i, f in enumerate(flags or []):
        if f is not None:
            arrays[f"near_{i}"] = f.astype(np.uint8)
    for i, (t_in, t_out) in enumerate(record or []):
        arrays[f"in_ns_{i}"], arrays[f"out_ns_{i}"] = t_in, t_out
    arrays["stats"] = np.array(json.dumps(stats))
    np.savez(path, **arrays)


def read_result(path: Path) -> tuple[list[np.ndarray], list[np.ndarray], dict]:
    """(disparity maps, depth maps, statistics)."""
    z = np.load(path)
    stats = json.loads(str(z["stats"]))
    n = sum(1 for k in z.files if k.startswith("disparity_"))
    return [z[f"disparity_{i}"] for i in range(n)], [z[f"depth_{i}"] for i in range(n)], stats


def read_flags(path: Path) -> list[np.ndarray]:
    """Per received frame, its too-close flags (H x W, bool); [] when not recorded."""
    z = np.load(path)
    n = sum(1 for k in z.files if k.startswith("near_"))
    return [z[f"near_{i}"].astype(bool) for i in range(n)]


def read_record(path: Path) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per job frame, (input accepted, output left) times in ns of each pixel; [] when not recorded."""
    z = np.load(path)
    n = sum(1 for k in z.files if k.startswith("in_ns_"))
    return [(z[f"in_ns_{i}"], z[f"out_ns_{i}"]) for i in range(n)]
