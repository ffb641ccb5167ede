"""Bad input to `make sim` and `make point`, walked as a table: each gets exit code 2, a message that names
the setting or the file, no traceback, and an output folder with no result of an earlier run in it.

Every case is refused before anything is built, so the table needs no simulator; the last tests cover a
simulation that dies without a result (simulate replaced by one that writes nothing), a crop's camera, and
the line width chosen for a wide frame.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from cli import point, record
from cli import sim as run_sim
from cli.run_folder import OUTPUTS
from tb import runner

from .test_make_sim import write_pair_folder

W, H = 72, 20          # write_pair_folder's frame
STALE = ("disparity.npy", "depth.npy", "points.ply", "result.npz", "job.npz", "disparity.png", "sim.log")


def plant_stale_run(out: Path) -> None:
    """The files of an earlier, complete run, which a failed run must not leave behind."""
    out.mkdir(parents=True, exist_ok=True)
    for name in STALE:
        (out / name).write_bytes(b"earlier run")
    (out / "report.json").write_text(json.dumps({"status": "complete", "passed": True}))


def pair_json(text: str):
    return lambda f: (f / "pair.json").write_text(text)


def camera_json(text: str):
    return lambda f: (f / "camera.json").write_text(text)


def resize(name: str, w: int, h: int):
    return lambda f: cv2.imwrite(str(f / name), np.zeros((h, w), np.uint8))


def unreadable(name: str):
    return lambda f: (f / name).write_bytes(b"not an image")


def remove_folder(f: Path) -> None:
    for p in f.iterdir():
        p.unlink()
    f.rmdir()


# id: (change to the pair folder or None, extra arguments, under make?, text the message must hold)
SIM_CASES = {
    "missing_folder": (remove_folder, [], False, "not found"),
    "views_of_different_sizes": (resize("right.png", 70, 20), [], False, "same size"),
    "unreadable_image": (unreadable("left.png"), [], False, "cannot read image"),
    "ground_truth_size": (resize("gt_left.png", 60, 20), [], False, "the ground truth is 60 x 20 but the views "
                          "are 72 x 20 (W x H)"),
    "mask_size": (resize("mask_nonocc.png", 72, 10), [], False, "the mask is 72 x 10"),
    "unreadable_mask": (unreadable("mask_nonocc.png"), [], False, "cannot read the mask"),
    "pair_json_invalid": (pair_json("{name: dots"), [], False, "pair.json: not a readable JSON file"),
    "pair_json_list": (pair_json("[1, 2]"), [], False, "pair.json: expected a JSON object, got list"),
    "pair_json_string_number": (pair_json('{"gt_scale": "4"}'), [], False, "'gt_scale' must be a number"),
    "gt_scale_zero": (pair_json('{"gt_scale": 0}'), [], False, "'gt_scale' must be a positive number"),
    "camera_json_invalid": (camera_json("{f: 1"), [], False, "camera.json: not a readable JSON file"),
    "camera_json_list": (camera_json("[500, 60]"), [], False, "expected a JSON object"),
    "camera_json_string": (camera_json('{"f": "500"}'), [], False, "'f' must be a number"),
    "camera_file_missing": (None, ["--camera", "/nonexistent/camera.json"], False, "camera file not found"),
    "focal_zero": (None, ["--focal", "0"], False, "focal length and baseline must be positive"),
    "fb_too_large": (None, ["--focal", "100000", "--baseline", "1000"], False, "does not fit 24 unsigned bits"),
    "ndisp_one": (None, ["--ndisp", "1"], True, "NDISP=1 is out of range: 2.."),
    "ndisp_not_a_number": (None, ["--ndisp", "abc"], True, "NDISP=abc is not a whole number"),
    "ndisp_not_a_number_direct": (None, ["--ndisp", "abc"], False, "--ndisp abc is not a whole number"),
    "ndisp_fills_the_width": (None, ["--ndisp", "69", "--block", "5"], True, "NDISP=69 with BLOCK=5 leaves no "
                              "valid column in a frame 72 pixels wide"),
    "ndisp_1000_on_a_crop": (None, ["--ndisp", "1000", "--crop", "64x16"], True, "leaves no valid column in a "
                             "frame 64 pixels wide"),
    "block_even": (None, ["--block", "8"], True, "BLOCK=8: the block must be odd, 3..21"),
    "block_too_large": (None, ["--block", "23"], True, "BLOCK=23: the block must be odd, 3..21"),
    "block_taller_than_frame": (None, ["--block", "21", "--ndisp", "16"], True, "BLOCK=21 needs a frame at least "
                                "21 rows high"),
    "cap_zero": (None, ["--cap", "0"], True, "CAP=0 is out of range: 1..63"),
    "speckle_one_number": (None, ["--speckle", "100"], True, "SPECKLE=100: expected window,range"),
    "speckle_window_zero": (None, ["--speckle", "0,16"], False, "--speckle 0,16: the speckle window must be >= 1"),
    "cap_too_large": (None, ["--cap", "64"], True, "CAP=64 is out of range: 1..63"),
    "texture_too_large": (None, ["--texture", "65536"], True, "TEXTURE=65536 is out of range: 0..65535"),
    "uniqueness_too_large": (None, ["--uniqueness", "256"], True, "UNIQUENESS=256 is out of range: 0..255"),
    "uniqueness_negative": (None, ["--uniqueness=-1"], True, "UNIQUENESS=-1 is out of range"),
    "min_disp_too_small": (None, ["--min-disp=-256"], True, "MIN_DISP=-256 is out of range: -255..255"),
    "min_disp_negative_with_trees": (None, ["--min-disp=-4", "--cost", "trees"], True,
                                     "a negative minDisparity is built on the incremental cost only"),
    "min_disp_negative_fills_the_width": (None, ["--min-disp=-70", "--ndisp", "16", "--block", "5"], True,
                                          "MIN_DISP=-70 with NDISP=16 and BLOCK=5 leaves no valid column"),
    "lr_too_large": (None, ["--lr", "256"], True, "LR=256 is out of range: -1..255"),
    "lr_below_off": (None, ["--lr=-2"], True, "LR=-2 is out of range: -1..255"),
    "lr_with_trees": (None, ["--lr", "1", "--cost", "trees"], True, "the left-right check is built on the "
                      "incremental cost only"),
    "prefilter_size_without_normalized": (None, ["--prefilter-size", "7"], True,
                                          "PREFILTER_SIZE=7: the size belongs to the normalized prefilter"),
    "prefilter_size_even": (None, ["--prefilter", "normalized", "--prefilter-size", "8"], True,
                            "PREFILTER_SIZE=8: the normalized prefilter's size must be odd, 5..21"),
    "prefilter_size_too_large": (None, ["--prefilter", "normalized", "--prefilter-size", "23"], True,
                                 "PREFILTER_SIZE=23: the normalized prefilter's size must be odd, 5..21"),
    "prefilter_size_taller_than_the_frame": (None, ["--prefilter", "normalized", "--prefilter-size", "21",
                                                    "--ndisp", "16", "--block", "5"], True,
                                             "PREFILTER_SIZE=21 needs a frame at least 21 x 21; the frame is 72 x 20"),
    "prefilter_unknown": (None, ["--prefilter", "sobel"], True, "PREFILTER=sobel is not one of: xsobel, normalized, none"),
    "min_disp_too_large": (None, ["--min-disp", "256"], True, "MIN_DISP=256 is out of range: -255..255"),
    "min_disp_past_the_output": (None, ["--min-disp", "255", "--ndisp", "1800"], True,
                                 "MIN_DISP=255 with NDISP=1800: the largest disparity"),
    "min_disp_fills_the_width": (None, ["--min-disp", "60", "--ndisp", "16", "--block", "5"], True,
                                 "MIN_DISP=60 with NDISP=16 and BLOCK=5 leaves no valid column"),
    "max_width_zero": (None, ["--max-width", "0"], True, "MAX_WIDTH=0 is out of range: the frame is 72 pixels"),
    "max_width_narrower_than_frame": (None, ["--max-width", "64"], True, "MAX_WIDTH=64 is out of range"),
    "crop_negative": (None, ["--crop=-64x32"], True, "CROP=-64x32: expected WxH"),
    "crop_not_a_size": (None, ["--crop", "wide"], True, "CROP=wide: expected WxH"),
    "crop_too_large": (None, ["--crop", "999x5"], True, "CROP=999x5: a 999 x 5 window does not fit the 72 x 20"),
    "frames_zero": (None, ["--frames", "0"], True, "FRAMES=0: at least one frame"),
    "stream_too_long": (None, ["--mode", "stream", "--frames", "2000"], True, "stream mode holds at most"),
    "simulator_unknown": (None, ["--sim", "xcelium"], True, "SIM=xcelium is not one of: icarus, verilator"),
    "near_negative": (None, ["--near=-1"], True, "NEAR=-1 is out of range: 0..65535"),
    "near_too_large": (None, ["--near", "65536"], False, "--near 65536 is out of range: 0..65535"),
    "min_pixels_too_large": (None, ["--min-pixels", "16777216"], True, "MIN_PIXELS=16777216 is out of range"),
    "bands_not_a_power_of_two": (None, ["--bands", "3"], True, "BANDS=3: the core's NBANDS must be a power of two"),
    "bands_too_many": (None, ["--bands", "32"], True, "BANDS=32: the core's NBANDS must be a power of two, 1..16"),
    "query_not_a_point": (None, ["--query", "10"], True, "QUERY=10: give the point as x,y"),
    "query_outside": (None, ["--query", "72,3"], True, "QUERY=72,3: the point lies outside the 72 x 20 frame"),
    "roi_empty": (None, ["--roi", "10,2,10,8"], True, "ROI=10,2,10,8: the region is empty"),
    "roi_three_numbers": (None, ["--roi", "1,2,3"], False, "--roi 1,2,3: give the region as x0,y0,x1,y1"),
    "option_unknown": (None, ["--speed", "3"], False, "unrecognized arguments: --speed 3"),
}


def assert_refused(rc: int, err: str, out: Path, expected: str) -> None:
    assert rc == 2, err
    assert "Traceback" not in err
    assert expected in err, err
    left = sorted(n for n in OUTPUTS if (out / n).exists())
    assert left == ["report.json"], left
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "failed" and report["passed"] is False
    assert expected in report["reason"]


@pytest.mark.parametrize("case", SIM_CASES)
def test_make_sim_refuses_bad_input(case, tmp_path, capsys, monkeypatch):
    change, extra, under_make, expected = SIM_CASES[case]
    folder, out = tmp_path / "pair", tmp_path / "out"
    write_pair_folder(folder)
    if change:
        change(folder)
    plant_stale_run(out)
    if under_make:
        monkeypatch.setenv("SBM_CLI", "make")
    else:
        monkeypatch.delenv("SBM_CLI", raising=False)
    rc = run_sim.main(["--pair", str(folder), "--out", str(out), "--ndisp", "16", *extra])
    assert_refused(rc, capsys.readouterr().err, out, expected)


def test_an_output_folder_that_is_a_file(tmp_path, capsys):
    write_pair_folder(tmp_path / "pair")
    target = tmp_path / "taken"
    target.write_text("a file")
    rc = run_sim.main(["--pair", str(tmp_path / "pair"), "--out", str(target), "--ndisp", "16"])
    err = capsys.readouterr().err
    assert rc == 2 and "is a file, not a folder" in err and "Traceback" not in err
    assert target.read_text() == "a file"
    rc = run_sim.main(["--pair", str(tmp_path / "pair"), "--out", str(target / "sub"), "--ndisp", "16"])
    err = capsys.readouterr().err
    assert rc == 2 and "cannot write there" in err and "Traceback" not in err


def test_a_simulation_that_dies_leaves_a_failure_report(tmp_path, capsys, monkeypatch):
    """The earlier run's result.npz must not be scored as this run's (found: 'mismatches vs model: 0')."""
    write_pair_folder(tmp_path / "pair")
    out = tmp_path / "out"
    plant_stale_run(out)

    def dies(job, prep, on_phase=None):
        (job.out / "sim.log").write_text("this run's log\n")
        return runner.RunResult(False, 0.0, 0.0, tmp_path, None)

    monkeypatch.setattr(run_sim, "simulate", dies)
    monkeypatch.setattr(runner, "check_simulator", lambda sim: None)
    rc = run_sim.main(["--pair", str(tmp_path / "pair"), "--out", str(out), "--ndisp", "16"])
    err = capsys.readouterr().err
    assert rc == 2 and "produced no result" in err
    assert sorted(n for n in OUTPUTS if (out / n).exists()) == ["report.json", "sim.log"]
    assert (out / "sim.log").read_text() == "this run's log\n"
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "failed" and report["stage"] == "simulate"
    assert point.main(["--out", str(out), "--x", "40", "--y", "10"]) == 2
    assert "did not complete" in capsys.readouterr().err


def complete_run(out: Path, camera: dict | None = None) -> None:
    """A complete run's folder as write_outputs leaves it (report last, with the result files' digests)."""
    out.mkdir(parents=True, exist_ok=True)
    disp = np.full((H, W), 160, np.int16)
    np.save(out / "disparity.npy", disp)
    np.save(out / "depth.npy", np.full((H, W), 1000, np.uint16))
    t_in = np.arange(H * W, dtype=np.int64).reshape(H, W) * 10 + 60
    record.write_record(out / "clocks.npz", [(t_in, t_in + 3000)], 10.0)
    files = {n: hashlib.sha1((out / n).read_bytes()).hexdigest() for n in ("disparity.npy", "depth.npy", "clocks.npz")}
    cam = camera or {"f": 500.0, "baseline": 20.0, "cx": 35.5, "cy": 9.5, "fb": 10000}
    (out / "report.json").write_text(json.dumps({"status": "complete", "pair": "dots", "camera": cam,
                                                 "files": files}))


def other_run_file(out: Path) -> None:
    np.save(out / "depth.npy", np.full((H, W), 999, np.uint16))


# id: (change to a complete run's folder, extra arguments, text the message must hold)
POINT_CASES = {
    "no_run": (lambda out: [p.unlink() for p in out.iterdir()], [], "no make sim run"),
    "report_unreadable": (lambda out: (out / "report.json").write_text("{"), [], "is not a readable report"),
    "report_of_a_failed_run": (lambda out: (out / "report.json").write_text(json.dumps(
        {"status": "failed", "reason": "NDISP=1 is out of range"})), [], "did not complete: NDISP=1 is out of range"),
    "a_file_of_another_run": (other_run_file, [], "depth.npy is missing or is not the file of the run"),
    "a_result_file_missing": (lambda out: (out / "disparity.npy").unlink(), [], "disparity.npy is missing"),
    "clocks_of_another_run": (lambda out: record.write_record(out / "clocks.npz", [(np.zeros((H, W), np.int64),) * 2],
                                                              10.0), [], "clocks.npz is missing or is not the file"),
    "camera_file_missing": (None, ["--camera", "/nonexistent.json"], "camera: camera file not found"),
    "camera_file_malformed": (lambda out: (out / "cam.json").write_text("[1]"), ["--camera", "{out}/cam.json"],
                              "expected a JSON object"),
    "focal_zero": (None, ["--focal", "0"], "focal length and baseline must be positive"),
    "pixel_outside": (None, ["--x", "72"], "outside the 72 x 20 frame"),
}


@pytest.mark.parametrize("case", POINT_CASES)
def test_make_point_refuses_bad_input(case, tmp_path, capsys):
    change, extra, expected = POINT_CASES[case]
    out = tmp_path / "out"
    complete_run(out)
    if change:
        change(out)
    extra = [a.replace("{out}", str(out)) for a in extra]
    args = ["--out", str(out), "--x", "40", "--y", "10"]
    rc = point.main(args + extra)
    err = capsys.readouterr().err
    assert rc == 2 and expected in err and "Traceback" not in err, err


def test_make_point_on_a_complete_run(tmp_path, capsys):
    out = tmp_path / "out"
    complete_run(out)
    assert point.main(["--out", str(out), "--x", "40", "--y", "10"]) == 0
    text = capsys.readouterr().out
    assert "disparity: 160 / 16" in text and "Z = 1000" in text
    assert f"input beat accepted at clock {10 * W + 46}, output beat left at clock {10 * W + 346}" in text


def test_a_crop_keeps_the_pairs_camera_and_moves_its_principal_point(tmp_path, monkeypatch):
    folder = tmp_path / "pair"
    write_pair_folder(folder)
    (folder / "camera.json").write_text(json.dumps({"f": 700, "baseline": 50, "cx": 30, "cy": 8}))
    monkeypatch.setattr(runner, "check_simulator", lambda sim: None)
    job = run_sim.validate(run_sim.parse_args(["--pair", str(folder), "--ndisp", "16", "--crop", "40x12",
                                               "--out", str(tmp_path / "o")]))
    # the centred 40 x 12 window of 72 x 20 starts at (16, 4)
    assert (job.cam.f, job.cam.baseline, job.cam.cx, job.cam.cy) == (700, 50, 30 - 16, 8 - 4)
    assert job.pair.width == 40 and job.pair.height == 12


def test_a_wide_frame_gets_a_line_width_that_is_said(tmp_path, monkeypatch):
    write_pair_folder(tmp_path / "pair", width=1100, height=12)
    monkeypatch.setattr(runner, "check_simulator", lambda sim: None)
    monkeypatch.setenv("SBM_CLI", "make")
    args = ["--pair", str(tmp_path / "pair"), "--ndisp", "16", "--block", "5", "--out", str(tmp_path / "o")]
    job = run_sim.validate(run_sim.parse_args(args))
    assert job.max_width == 1280 and "MAX_WIDTH=1280" in job.width_note
    job = run_sim.validate(run_sim.parse_args(args + ["--max-width", "1100"]))
    assert job.max_width == 1100 and job.width_note is None
