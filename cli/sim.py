"""`make sim`: run the RTL on a stereo pair, score it against the model, OpenCV and ground truth.

    python -m cli.sim [--pair FOLDER|NAME] [--sim icarus|verilator] [--ndisp N] [--block B] ...

Writes into --out: disparity.png (RTL, near = bright), model_disparity.png, difference.png,
disparity.npy (RTL raw int16), model_disparity.npy, left_gray.png / right_gray.png (the exact stimulus),
and report.json; prints a short summary.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from models.camera import write_ply
from models.images import PairError
from models.metrics import mismatches, score
from models.pairs import resolve_pair
from models.stereobm import BMConfig, block_match, opencv_block_match
from tb import runner
from tb.job import FrameSpec, JobSettings, read_result, write_job

from .camera_args import add_camera_args, camera_from_args
from .images_out import depth_image, difference_image, disparity_image, write_png


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="make sim", description=__doc__.splitlines()[0])
    p.add_argument("--pair", default=None, help="pair folder (left.png, right.png, [gt_left.png, pair.json]) "
                   "or a name in ../shared/stereo; default: scikit-image's Middlebury motorcycle")
    p.add_argument("--sim", default="verilator", choices=runner.SIMULATORS)
    p.add_argument("--ndisp", type=int, default=None, help="number of disparities (default: the pair's "
                   "suggested range rounded up to 16, else 64)")
    p.add_argument("--block", type=int, default=9)
    p.add_argument("--prefilter", default="xsobel", choices=("xsobel", "none"))
    p.add_argument("--cap", type=int, default=31)
    p.add_argument("--texture", type=int, default=10)
    p.add_argument("--uniqueness", type=int, default=15)
    p.add_argument("--max-width", type=int, default=None, help="compiled line width (default: 1024, or the "
                   "frame width rounded up to 256 when wider)")
    p.add_argument("--frames", type=int, default=1, help="stream the pair this many times back to back")
    p.add_argument("--crop", default=None, help="WxH: simulate the centred W x H window of the pair only "
                   "(Icarus runs about 100 pixels per second at the default sizes)")
    p.add_argument("--waves", type=int, default=0, choices=(0, 1), help="1 = write a waveform (FST; VCD where the lz4 headers for Verilator's FST writer are missing)")
    p.add_argument("--cost", default="incremental", choices=("incremental", "trees"),
                   help="cost architecture: incremental = column sums in block RAM (INCREMENTAL=1, the default), "
                        "trees = adder trees over every window (INCREMENTAL=0); both are bit-exact")
    p.add_argument("--mode", default="beat", choices=runner.MODES, help="beat: every beat driven and "
                   "checked from Python (cocotb-bus source and sink); stream: the HDL stream harness feeds the "
                   "frame from memory (no Python per clock, several times faster), same scoring")
    p.add_argument("--out", default="out/sim")
    add_camera_args(p)
    return p.parse_args(argv)


def fail(msg: str) -> int:
    print(f"make sim: error: {msg}", file=sys.stderr)
    return 2


def main(argv: list[str] | None = None) -> int:
    a = parse_args(argv)
    try:
        pair = resolve_pair(a.pair)
    except PairError as e:
        return fail(str(e))
    if a.crop:
        try:
            cw, ch = (int(v) for v in a.crop.lower().split("x"))
        except ValueError:
            return fail(f"--crop takes WxH, e.g. 160x64, got {a.crop!r}")
        if not (0 < cw <= pair.width and 0 < ch <= pair.height):
            return fail(f"--crop {cw}x{ch} does not fit the {pair.width} x {pair.height} pair")
        pair = pair.crop(cw, ch, (pair.width - cw) // 2, (pair.height - ch) // 2)
    h, w = pair.left.shape
    ndisp = a.ndisp
    if ndisp is None:
        sug = int(pair.meta.get("suggested_num_disparities", 64))
        ndisp = max(16, -(-sug // 16) * 16)
    try:
        cfg = BMConfig(ndisp=ndisp, block=a.block, prefilter=a.prefilter, cap=a.cap, texture=a.texture,
                       uniqueness=a.uniqueness)
    except ValueError as e:
        return fail(str(e))
    if cfg.block > 21:
        return fail(f"block {cfg.block}: the RTL supports odd blocks 3..21")
    if cfg.block >= min(w, h):
        return fail(f"block {cfg.block} must be smaller than both image sides ({w} x {h})")
    max_width = a.max_width or (1024 if w <= 1024 else -(-w // 256) * 256)
    if w > max_width:
        return fail(f"the frame is {w} pixels wide but the RTL is compiled for at most {max_width} "
                    f"(--max-width / MAX_WIDTH)")
    if a.frames < 1:
        return fail("--frames must be >= 1")
    if a.mode == "stream" and w * h * a.frames > runner.STREAM_MAX_BEATS:
        return fail(f"stream mode holds at most {runner.STREAM_MAX_BEATS} pixels per run; "
                    f"{w} x {h} x {a.frames} frames is more (fewer FRAMES, or MODE=beat)")
    try:
        cam = camera_from_args(a, pair)
        fb = cam.fb
    except (ValueError, OSError) as e:
        return fail(str(e))
    try:
        runner.check_simulator(a.sim)
    except runner.SimulatorMissing as e:
        return fail(str(e))

    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    print(f"pair {pair.name}: {w} x {h}; {a.sim}; ndisp {cfg.ndisp}, block {cfg.block}, {cfg.prefilter}, "
          f"cap {cfg.cap}, texture {cfg.texture}, uniqueness {cfg.uniqueness}; {a.frames} frame(s)")
    if a.sim == "icarus":
        # measured rates (docs/performance.md): Icarus pays for every operator on every clock
        rate = 20_000 / cfg.ndisp if a.cost == "incremental" else 50_000 / (cfg.ndisp * cfg.block)
        est = w * h * a.frames / rate / 60
        if est > 2:
            print(f"note: Icarus simulates this configuration at roughly {rate:.0f} pixels per second: expect "
                  f"about {est:.0f} minutes (CROP=160x64 or SIM=verilator are faster)")
    expected = block_match(pair.left, pair.right, cfg)
    frames = [FrameSpec(pair.left, pair.right, expected, cfg.cap, cfg.texture, cfg.uniqueness, fb)] * a.frames
    expected_depth = frames[0].expected_depth()
    job, result = out / "job.npz", out / "result.npz"
    write_job(job, frames, JobSettings(progress=True, name=pair.name))
    params = {"MAX_WIDTH": max_width, "NDISP": cfg.ndisp, "BLOCK": cfg.block,
              "PREFILTER": 1 if cfg.prefilter == "xsobel" else 0, "INCREMENTAL": int(a.cost == "incremental")}
    t0 = time.time()
    run = runner.run_job(a.sim, params, {"SBM_JOB": str(job), "SBM_RESULT": str(result)}, a.mode,
                         beats=w * h * a.frames, waves=bool(a.waves), test_dir=out)
    total_s = time.time() - t0
    if not result.exists():
        return fail(f"the simulation produced no result (see the log above); build dir {run.build_dir}")
    received, received_depth, stats = read_result(result)
    ok_shape = bool(received) and received[0].shape == expected.shape
    rtl = received[0] if ok_shape else None
    rtl_depth = received_depth[0] if ok_shape else None

    report: dict = {
        "pair": pair.name, "sim": a.sim, "mode": a.mode, "width": w, "height": h, "ndisp": cfg.ndisp, "block": cfg.block,
        "cost": a.cost,
        "prefilter": cfg.prefilter, "cap": cfg.cap, "texture": cfg.texture, "uniqueness": cfg.uniqueness,
        "frames": a.frames, "max_width": max_width,
        "pixels": stats["pixels"], "cycles": stats["cycles"], "pixels_per_clock": stats["pixels_per_clock"],
        "input_pixels_per_clock": stats["input_pixels_per_clock"],
        "mismatches_vs_model": int(sum(stats["mismatches"])) if rtl is not None else None,
        "mismatches_vs_opencv": None, "status_err": stats["status_err"],
        "mismatches_depth_vs_model": int(sum(stats["mismatches_depth"])) if rtl is not None else None,
        "camera": cam.as_dict(),
        "build_s": round(run.build_s, 2), "sim_s": round(run.sim_s, 2), "total_s": round(total_s, 2),
        "sim_pixels_per_s": round(stats["sim_pixels_per_s"]),
        "passed": run.passed, "errors": stats["errors"][:5],
        "waves": str(run.waves) if run.waves else None,
    }
    if rtl is not None:
        if cfg.prefilter == "xsobel" and cfg.ndisp % 16 == 0:
            report["mismatches_vs_opencv"] = mismatches(rtl, opencv_block_match(pair.left, pair.right, cfg))
        s = score(rtl, pair.gt, pair.mask)
        report.update({"bad_1px": s["bad_1px"], "density": s["density"], "mae_px": s["mae_px"],
                       "bad_0.5px": s["bad_0.5px"], "bad_2px": s["bad_2px"], "bad_4px": s["bad_4px"]})
        np.save(out / "disparity.npy", rtl.astype(np.int16))
        write_png(out / "disparity.png", disparity_image(rtl, cfg.ndisp))
        write_png(out / "difference.png", difference_image(rtl, expected, pair.left))
        np.save(out / "depth.npy", rtl_depth)
        write_png(out / "depth.png", depth_image(rtl_depth))
        colors = pair.left_rgb if pair.left_rgb is not None else np.stack([pair.left] * 3, axis=-1)
        report["points"] = write_ply(out / "points.ply", cam.points(rtl_depth), colors, rtl_depth > 0)
    np.save(out / "model_disparity.npy", expected)
    np.save(out / "model_depth.npy", expected_depth)
    write_png(out / "model_disparity.png", disparity_image(expected, cfg.ndisp))
    write_png(out / "left_gray.png", pair.left)
    write_png(out / "right_gray.png", pair.right)
    (out / "report.json").write_text(json.dumps(report, indent=1) + "\n")
    job.unlink(missing_ok=True)

    def pct(v):
        return "n/a" if v is None else f"{100 * v:.2f} %"

    print(f"\n== {pair.name} on {a.sim} ({a.mode} mode): {'PASS' if run.passed else 'FAIL'} ==")
    print(f"mismatches vs model  : {report['mismatches_vs_model']}   vs OpenCV: {report['mismatches_vs_opencv']}"
          f"   depth vs model: {report['mismatches_depth_vs_model']}")
    print(f"bad pixels > 1 px    : {pct(report.get('bad_1px'))}   density: {pct(report.get('density'))}")
    print(f"pixels per clock     : {report['pixels_per_clock']:.4f} ({report['pixels']} px in {report['cycles']} cycles)")
    print(f"build {report['build_s']} s, simulation {report['sim_s']} s ({report['sim_pixels_per_s']} px/s)")
    if report["waves"]:
        print(f"waveform             : {report['waves']}")
    if report.get("points") is not None:
        print(f"point cloud          : {out / 'points.ply'} ({report['points']} points; f={cam.f:g} px, "
              f"B={cam.baseline:g}, depth unit = the baseline's)")
    print(f"results in           : {out}   (a pixel: make point OUT={a.out} X=.. Y=..)")
    for e in report["errors"]:
        print(f"  {e}")
    return 0 if run.passed else 1


if __name__ == "__main__":
    sys.exit(main())
