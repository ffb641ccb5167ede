"""Where stereo pairs come from: the shared Middlebury folder, and scikit-image's embedded motorcycle."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .images import StereoPair, load_pair, to_gray

PROJECT_ROOT = Path(__file__).resolve().parent.parent
SHARED_STEREO = PROJECT_ROOT.parent / "shared" / "stereo"


def shared_pair_names() -> list[str]:
    """Names of the pairs in ``../shared/stereo/`` (empty when the folder is absent)."""
    if not SHARED_STEREO.is_dir():
        return []
    return sorted(p.name for p in SHARED_STEREO.iterdir() if (p / "left.png").is_file())


def shared_pair(name: str) -> StereoPair:
    return load_pair(SHARED_STEREO / name)


def motorcycle() -> StereoPair:
    """Middlebury 2014 Motorcycle (741 x 500) as shipped by scikit-image: a real pair on any machine."""
    from skimage import data

    left, right, disp = data.stereo_motorcycle()
    gt = disp.astype(np.float64)
    gt[~np.isfinite(gt)] = np.nan
    from .camera import MOTORCYCLE

    meta = {"name": "motorcycle", "source": "scikit-image data.stereo_motorcycle()", "suggested_num_disparities": 60,
            "camera": dict(MOTORCYCLE)}
    return StereoPair("motorcycle", to_gray(left, "rgb"), to_gray(right, "rgb"), gt, None, meta, left)


def resolve_pair(spec: str | None) -> StereoPair:
    """``None``/``motorcycle`` = the embedded pair; a shared pair name; a folder in any layout of
    models/datasets.py; or ``<KITTI folder>#<frame id>``."""
    if spec in (None, "", "motorcycle") and not (spec and Path(spec).is_dir()):
        return motorcycle()
    from .datasets import FRAME_SEP, load_any

    path = Path(spec)
    if path.is_dir() or (FRAME_SEP in spec and Path(spec.rpartition(FRAME_SEP)[0]).is_dir()):
        return load_any(spec)
    if (SHARED_STEREO / spec).is_dir():
        return shared_pair(spec)
    from .images import PairError

    raise PairError(f"stereo pair {spec!r} not found: not a folder, and not a pair in {SHARED_STEREO}")
