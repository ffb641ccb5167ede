"""A make sim output folder: the files a run owns, its failure report, and reading one complete run back.

A run removes every file it owns before it starts; it writes report.json last, with status "complete" and
the digests of the result files, so a reader (make point) can tell one complete run from a failed one or
from files of different runs side by side. A failed run leaves report.json with status "failed", the stage
and the reason, and nothing of another run beside it.
"""
from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np

# every file a run writes into its output folder; removed before a run so that nothing of an earlier run
# is read as this run's
OUTPUTS = ("disparity.png", "model_disparity.png", "difference.png", "disparity.npy", "model_disparity.npy",
           "depth.png", "depth.npy", "model_depth.npy", "points.ply", "left_gray.png", "right_gray.png",
           "report.json", "result.npz", "job.npz", "results.xml", "sim.log", "dump.fst", "dump.vcd",
           "gt_disparity.npy", "clocks.npz", "expected.hex", "waves.gtkw", "debug.txt", "disparity_speckle.npy",
           "disparity_speckle.png", "obstacles.png")


DEBUG_FOLDER = "debug"


def clear_outputs(out: Path, keep: tuple[str, ...] = ()) -> None:
    """Remove every file a run writes, so nothing of an earlier run is read as this run's."""
    for name in OUTPUTS:
        if name not in keep:
            (out / name).unlink(missing_ok=True)
    debug = out / DEBUG_FOLDER          # make debug's re-run of the run that was here
    if (debug / "report.json").exists():
        shutil.rmtree(debug, ignore_errors=True)


def write_failure(out: Path, stage: str, reason: str, keep: tuple[str, ...] = ()) -> None:
    """A failed run's report.json, with only this run's log and dump beside it (keep): what failed and
    why (make point refuses the folder)."""
    try:
        if not out.is_dir():
            return
        clear_outputs(out, keep)
        report = {"status": "failed", "passed": False, "stage": stage, "reason": reason}
        (out / "report.json").write_text(json.dumps(report, indent=1) + "\n")
    except OSError:
        pass


def digest(path: Path) -> str:
    return hashlib.sha1(path.read_bytes()).hexdigest()


# the result files make point reads; report.json records their digests, so a file of another run is refused
RUN_FILES = ("disparity.npy", "depth.npy")
# recorded too, and checked when the report lists them (the run's clocks: make point prints them when present)
OPTIONAL_RUN_FILES = ("clocks.npz", "disparity_speckle.npy")


class RunError(Exception):
    """A folder that does not hold one complete make sim run."""


def load_run(out: Path, rerun: str) -> tuple[dict, np.ndarray, np.ndarray]:
    """report.json, disparity and depth of one complete run; RunError when the folder holds anything else."""
    try:
        report = json.loads((out / "report.json").read_text())
    except FileNotFoundError:
        raise RunError(f"no make sim run in {out} (no report.json); run '{rerun}' first") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise RunError(f"{out / 'report.json'} is not a readable report ({e}); run '{rerun}' again") from None
    if not isinstance(report, dict) or report.get("status") != "complete":
        why = report.get("reason", "the run did not finish") if isinstance(report, dict) else "not a report"
        raise RunError(f"the run in {out} did not complete: {why}")
    digests = report.get("files", {})
    for name in RUN_FILES + tuple(n for n in OPTIONAL_RUN_FILES if n in digests):
        path = out / name
        if not path.exists() or digests.get(name) != digest(path):
            raise RunError(f"{path} is missing or is not the file of the run in {out}'s report.json; "
                           f"run '{rerun}' again")
    disp, depth = np.load(out / "disparity.npy"), np.load(out / "depth.npy")
    return report, disp, depth
