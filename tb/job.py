"""The job file that carries stimulus and expected output from pytest / `make sim` into the simulator
process (environment variable SBM_JOB), and the result file that comes back (SBM_RESULT)."""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class FrameSpec:
    left: np.ndarray
    right: np.ndarray
    expected: np.ndarray            # model disparity, int16
    cap: int = 31
    texture: int = 10
    uniqueness: int = 15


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
        meta.append({"cap": f.cap, "texture": f.texture, "uniqueness": f.uniqueness})
    arrays["meta"] = np.array(json.dumps({"frames": meta, "settings": asdict(settings)}))
    np.savez(path, **arrays)


def read_job(path: Path) -> tuple[list[FrameSpec], JobSettings]:
    z = np.load(path)
    meta = json.loads(str(z["meta"]))
    frames = [
        FrameSpec(z[f"left_{i}"], z[f"right_{i}"], z[f"expected_{i}"], **m) for i, m in enumerate(meta["frames"])
    ]
    return frames, JobSettings(**meta["settings"])


def write_result(path: Path, received: list[np.ndarray], stats: dict) -> None:
    arrays = {f"disparity_{i}": r for i, r in enumerate(received)}
    arrays["stats"] = np.array(json.dumps(stats))
    np.savez(path, **arrays)


def read_result(path: Path) -> tuple[list[np.ndarray], dict]:
    z = np.load(path)
    stats = json.loads(str(z["stats"]))
    n = sum(1 for k in z.files if k.startswith("disparity_"))
    return [z[f"disparity_{i}"] for i in range(n)], stats
