"""`make point`: disparity, depth and 3D point of one pixel of a finished `make sim` run.

    python -m cli.point --out out/sim --x 400 --y 250 [--focal F --baseline B --cx CX --cy CY | --camera FILE]

The camera defaults to the one the run used (report.json); depth is the core's own output (depth.npy).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from models.camera import Camera
from models.depth import depth_scalar

from . import record
from .camera_args import add_camera_args, camera_with_args
from .run_folder import RunError, load_run


def fail(msg: str) -> int:
    print(f"make point: error: {msg}", file=sys.stderr)
    return 2


def camera_of(a: argparse.Namespace, report: dict) -> Camera:
    """The run's camera (report.json) with the command line's camera options applied; f x B checked."""
    cam = camera_with_args(a, report["camera"])
    _ = cam.fb
    return cam


def query_answer(report: dict, x: int, y: int, disparity: int, depth: int) -> str | None:
    """When the run's query point (QUERY=) is this pixel: the core's own answer from its frame record, and
    whether it agrees with the output stream's disparity and depth there."""
    ob = report.get("obstacles") or {}
    fr = ob.get("frame")
    if fr is None or list(ob.get("query") or []) != [x, y]:
        return None
    agrees = fr["query_disparity"] == disparity and fr["query_depth"] == depth and \
        fr["query_valid"] == (depth > 0)
    return (f"query    : the core's frame record for this point: disparity {fr['query_disparity']}, depth "
            f"{fr['query_depth']}{'' if fr['query_valid'] else ' (invalid)'}: "
            f"{'agrees with' if agrees else 'DIFFERS from'} the output stream")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="make point", description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/sim", help="the folder of a make sim run")
    p.add_argument("--x", type=int, required=True)
    p.add_argument("--y", type=int, required=True)
    add_camera_args(p, defaults="the run's, from its report.json")
    a = p.parse_args(argv)
    out = Path(a.out)
    try:
        report, disp, depth = load_run(out, f"make sim OUT={a.out}")
    except RunError as e:
        return fail(str(e))
    h, w = disp.shape
    if not (0 <= a.x < w and 0 <= a.y < h):
        return fail(f"({a.x}, {a.y}) is outside the {w} x {h} frame (X 0..{w - 1}, Y 0..{h - 1})")
    try:
        cam = camera_of(a, report)
    except ValueError as e:
        return fail(f"camera: {e}")
    d16 = int(disp[a.y, a.x])
    z_run = int(depth[a.y, a.x])
    invalid = int(report.get("invalid", -16))      # (minDisparity - 1) * 16
    z = depth_scalar(d16, cam.fb, invalid=invalid) if cam.fb != report["camera"]["fb"] else z_run
    print(f"pixel ({a.x}, {a.y}) of {report['pair']} ({w} x {h})")
    answer = query_answer(report, a.x, a.y, d16, z_run)
    if answer:
        print(answer)
        if "DIFFERS" in answer:
            return 1
    if (out / record.RECORD_FILE).exists():
        t_in, t_out = record.read_record(out / record.RECORD_FILE).clocks(0, a.x, a.y)
        print(f"clocks   : input beat accepted at clock {t_in}, output beat left at clock {t_out} "
              f"({report.get('period_ns', 10):g} ns clocks; make wave OUT={a.out} X={a.x} Y={a.y} shows it)")
    if d16 <= invalid:
        print("disparity: invalid (no match: border, texture or uniqueness check); no depth, no point")
        return 0
    print(f"disparity: {d16} / 16 = {d16 / 16:.4f} px")
    if z == 0:
        print("depth    : none (zero disparity or a depth below half a unit)")
        return 0
    sat = "  (saturated: farther than the 16-bit range)" if z == 0xFFFF else ""
    print(f"depth    : Z = {z} (unit of the baseline; f = {cam.f:g} px, B = {cam.baseline:g}){sat}")
    x, y = (a.x - cam.cx) * z / cam.f, (a.y - cam.cy) * z / cam.f
    print(f"3D point : X = {x:.1f}, Y = {y:.1f}, Z = {z}   (principal point {cam.cx:g}, {cam.cy:g})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
