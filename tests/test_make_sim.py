"""`make sim` (cli.sim) and `make point` (cli.point) as a user runs them: outputs, report, errors."""
from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from cli import point
from cli import sim as run_sim
from models.synthetic import random_dot_pair
from tb import runner

from .rtl_helpers import need_sim
from .test_camera import read_ply


def write_pair_folder(folder, width=72, height=20, seed=5):
    pair = random_dot_pair(width, height, max_disp=12, seed=seed, dot_levels=64)
    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / "left.png"), cv2.cvtColor(pair.left, cv2.COLOR_GRAY2BGR))
    cv2.imwrite(str(folder / "right.png"), pair.right)
    cv2.imwrite(str(folder / "gt_left.png"), (pair.gt * 4).astype(np.uint8))
    (folder / "pair.json").write_text(json.dumps({"name": "dots", "gt_scale": 4}))
    return pair


@pytest.mark.verilator
def test_make_sim_on_a_user_folder(tmp_path, capfd):
    need_sim("verilator")
    folder = tmp_path / "dots"
    pair = write_pair_folder(folder)
    out = tmp_path / "out"
    rc = run_sim.main(["--pair", str(folder), "--ndisp", "16", "--block", "5", "--out", str(out), "--frames", "2",
                       "--focal", "500", "--baseline", "60"])
    assert rc == 0
    shown = capfd.readouterr().out
    # one line per phase on the terminal; the tools' output in the log only
    for phase in ("model     :", "build     :", "simulate  :", "score     :", "PASS", "log                  :"):
        assert phase in shown, phase
    log = (out / "sim.log").read_text()
    assert "cocotb" in log and "cocotb" not in shown
    for name in ("sim.log", "disparity.png", "model_disparity.png", "difference.png", "disparity.npy", "left_gray.png",
                 "right_gray.png", "report.json", "depth.png", "depth.npy", "points.ply"):
        assert (out / name).is_file(), name
    rep = json.loads((out / "report.json").read_text())
    for key in ("pair", "sim", "width", "height", "ndisp", "block", "prefilter", "cap", "texture", "uniqueness",
                "pixels", "cycles", "pixels_per_clock", "mismatches_vs_model", "mismatches_vs_opencv", "bad_1px",
                "density", "build_s", "sim_s", "mismatches_depth_vs_model"):
        assert key in rep, key
    assert rep["mismatches_vs_model"] == 0 and rep["mismatches_vs_opencv"] == 0
    assert rep["mismatches_depth_vs_model"] == 0
    assert rep["pixels"] == 2 * 72 * 20 and 0 < rep["pixels_per_clock"] <= 1
    assert rep["bad_1px"] is not None and 0 <= rep["bad_1px"] <= 1
    assert rep["camera"]["fb"] == 30000
    assert np.array_equal(cv2.imread(str(out / "left_gray.png"), cv2.IMREAD_UNCHANGED), pair.left)
    disp = np.load(out / "disparity.npy")
    assert disp.dtype == np.int16 and disp.shape == (20, 72)
    _, n, rec = read_ply(out / "points.ply")
    assert n == int((np.load(out / "depth.npy") > 0).sum()) > 0

    # make point on a valid pixel and on a border pixel
    ys, xs = np.argwhere(disp > 0)[0]
    capfd.readouterr()
    assert point.main(["--out", str(out), "--x", str(xs), "--y", str(ys)]) == 0
    text = capfd.readouterr().out
    z = int(np.load(out / "depth.npy")[ys, xs])
    assert f"Z = {z}" in text and "3D point" in text
    assert point.main(["--out", str(out), "--x", "0", "--y", "0"]) == 0
    assert "invalid" in capfd.readouterr().out
    assert point.main(["--out", str(out), "--x", "500", "--y", "0"]) == 2


@pytest.mark.verilator
def test_make_sim_speckle_post_step(tmp_path, capfd):
    """SPECKLE=window,range: OpenCV's filterSpeckles after the RTL, scored with and without, equal to the same
    step on the model and to cv2.StereoBM with its speckle filter on."""
    need_sim("verilator")
    folder = tmp_path / "dots"
    write_pair_folder(folder, width=96, height=40, seed=9)
    out = tmp_path / "out"
    assert run_sim.main(["--pair", str(folder), "--ndisp", "16", "--block", "5", "--out", str(out),
                         "--speckle", "60,16"]) == 0
    assert "speckle 60,16 (software)" in capfd.readouterr().out
    rep = json.loads((out / "report.json").read_text())
    sp = rep["speckle"]
    assert sp["mismatches_vs_model"] == 0 and sp["mismatches_vs_opencv"] == 0
    assert sp["removed"] > 0 and sp["density"] < rep["density"]
    filtered, raw = np.load(out / "disparity_speckle.npy"), np.load(out / "disparity.npy")
    assert ((filtered == raw) | (filtered == -16)).all() and (out / "disparity_speckle.png").is_file()


@pytest.mark.verilator
def test_make_sim_min_disparity(tmp_path, capfd):
    """MIN_DISP=4: the core searches 4 .. 19 px; exact against the model and OpenCV (OpenCV's spill into row
    H - r left out and counted), invalid pixels at (4 - 1) * 16 with no depth, make point reads them so."""
    need_sim("verilator")
    folder = tmp_path / "dots"
    write_pair_folder(folder)
    out = tmp_path / "out"
    assert run_sim.main(["--pair", str(folder), "--ndisp", "16", "--block", "5", "--min-disp", "4",
                         "--out", str(out)]) == 0
    shown = capfd.readouterr().out
    assert "minDisparity 4" in shown and "spill into row H-r: 4 px" in shown
    rep = json.loads((out / "report.json").read_text())
    assert rep["min_disp"] == 4 and rep["invalid"] == 48 and rep["opencv_artefact_pixels"] == 4
    assert rep["mismatches_vs_model"] == 0 and rep["mismatches_vs_opencv"] == 0
    disp, depth = np.load(out / "disparity.npy"), np.load(out / "depth.npy")
    invalid = disp == 48
    assert invalid[:, : 4 + 15 + 2].all() and (disp[~invalid] >= 64).all() and (~invalid).any()
    assert (depth[invalid] == 0).all() and (depth[~invalid] > 0).all()
    assert 0 < rep["density"] == pytest.approx((~invalid).mean())
    capfd.readouterr()
    assert point.main(["--out", str(out), "--x", "10", "--y", "10"]) == 0
    assert "invalid" in capfd.readouterr().out


@pytest.mark.verilator
def test_make_sim_negative_min_disparity(tmp_path, capfd):
    """MIN_DISP=-6 with LR=1 on a pair whose disparities run 0 .. 12 px: the core (built with MIN_DISP_MIN
    = -16) searches -6 .. 9 px with the left-right check, exact against the model and OpenCV; invalid pixels at
    (-6 - 1) * 16 with no depth, and no depth for the valid pixels of zero or negative disparity either."""
    need_sim("verilator")
    folder = tmp_path / "dots"
    write_pair_folder(folder)
    out = tmp_path / "out"
    assert run_sim.main(["--pair", str(folder), "--ndisp", "16", "--block", "5", "--min-disp=-6", "--lr", "1",
                         "--out", str(out)]) == 0
    assert "minDisparity -6" in capfd.readouterr().out
    rep = json.loads((out / "report.json").read_text())
    assert rep["min_disp"] == -6 and rep["invalid"] == -112 and rep["opencv_artefact_pixels"] == 0
    assert rep["mismatches_vs_model"] == 0 and rep["mismatches_vs_opencv"] == 0
    disp, depth = np.load(out / "disparity.npy"), np.load(out / "depth.npy")
    invalid = disp == -112
    assert invalid[:, : 2 + 9].all() and invalid[:, -6:].all() and (~invalid).any()
    assert (depth[disp <= 0] == 0).all() and (depth[disp > 0] > 0).all() and (disp[~invalid] < 0).any()


@pytest.mark.parametrize("sim,mode", [
    pytest.param("verilator", "stream", marks=[pytest.mark.verilator, pytest.mark.full]),
    pytest.param("icarus", "beat", marks=[pytest.mark.icarus, pytest.mark.full]),
    pytest.param("verilator", "beat", marks=[pytest.mark.verilator, pytest.mark.full]),
])
def test_make_sim_waves(tmp_path, sim, mode):
    """WAVES=1 writes a waveform with the core's ports in it (FST, or VCD where Verilator's FST writer
    lacks the lz4 headers) and report.json names it; in both modes (stream mode's clock is the harness's)
    and on both simulators. A waveform run is a probe build of its own (a minute under Verilator), and
    make debug's test (tests/test_debug.py) dumps Icarus's beat mode in make test: full tier."""
    need_sim(sim)
    folder = tmp_path / "dots"
    write_pair_folder(folder, width=40, height=12)
    out = tmp_path / "out"
    rc = run_sim.main(["--pair", str(folder), "--ndisp", "16", "--block", "5", "--out", str(out), "--waves", "1",
                       "--mode", mode, "--sim", sim])
    assert rc == 0
    rep = json.loads((out / "report.json").read_text())
    wave = Path(rep["waves"])
    assert wave.parent == out and wave.name in ("dump.fst", "dump.vcd"), wave   # in the run's own folder
    if sim == "icarus" or runner.verilator_fst_supported():
        assert wave.suffix == ".fst"
    check_dump(wave)


def check_dump(path: Path) -> None:
    """The dump reads back (pywellen) with the core's output valid toggling over more than 1 us."""
    import pywellen

    w = pywellen.Waveform(str(path))
    valid = [v for v in w.all_vars() if v.full_name.endswith("m_axis_tvalid")]
    assert valid, "m_axis_tvalid is not in the dump"
    changes = list(valid[-1].tv)
    assert len(changes) >= 3, changes
    unit = {"fs": 1e-15, "ps": 1e-12, "ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[str(w.timescale.unit).split(".")[-1].lower()]
    assert changes[-1][0] * w.timescale.factor * unit > 1e-6, "time did not move on under tracing"


@pytest.mark.verilator
def test_make_sim_obstacles(tmp_path, capfd):
    """NEAR=, MIN_PIXELS=, BANDS=, QUERY=, ROI=: obstacles.png, and report.json's band and frame records equal
    models/obstacles.py's on the model's own output (the testbench scored every flag and record too)."""
    from models.obstacles import ObstacleConfig, records

    need_sim("verilator")
    folder = tmp_path / "dots"
    write_pair_folder(folder, width=80, height=24, seed=3)
    out = tmp_path / "out"
    assert run_sim.main(["--pair", str(folder), "--ndisp", "16", "--block", "5", "--out", str(out), "--focal", "100",
                         "--baseline", "20", "--near", "300", "--min-pixels", "5", "--bands", "4", "--query", "60,12",
                         "--roi", "20,2,78,22"]) == 0
    shown = capfd.readouterr().out
    assert "obstacles            : nearest band" in shown and "records vs model: exact" in shown
    rep = json.loads((out / "report.json").read_text())
    ob = rep["obstacles"]
    assert ob["exact_vs_model"] and ob["nbands"] == 4 and ob["query"] == [60, 12] and ob["roi"] == [20, 2, 78, 22]
    cfg = ObstacleConfig(4, 300, 5, (20, 2, 78, 22), (60, 12))
    bands, fr = records(np.load(out / "model_disparity.npy"), np.load(out / "model_depth.npy"), cfg)
    assert ob["bands"] == [b.__dict__ for b in bands] and ob["frame"] == fr.__dict__
    assert sum(b.near_count for b in bands) > 0 and fr.nearest_band >= 0     # the settings flag something
    img = cv2.imread(str(out / "obstacles.png"))
    assert img is not None and img.shape[1] == 80 and img.shape[0] > 24
    assert len(ob["vs_ground_truth"]) == sum(b.x >= 0 for b in bands)
    # make point at the query point shows the core's own answer beside the stream's, and checks them
    capfd.readouterr()
    assert point.main(["--out", str(out), "--x", "60", "--y", "12"]) == 0
    assert "query    : the core's frame record for this point" in capfd.readouterr().out
    rep["obstacles"]["frame"]["query_depth"] += 1            # a record that disagrees with the stream
    (out / "report.json").write_text(json.dumps(rep))
    assert point.main(["--out", str(out), "--x", "60", "--y", "12"]) == 1
    assert "DIFFERS from the output stream" in capfd.readouterr().out


@pytest.mark.full
@pytest.mark.verilator
def test_nearest_obstacle_agrees_with_the_ground_truth(tmp_path, capfd, shared):
    """The README's demonstration: on cones (Middlebury 2003) with BLOCK 15, TEXTURE 200, UNIQUENESS 40, the
    nearest band's distance from the RTL is within 3 % of the ground truth's depth at the same pixel."""
    shared("cones")
    need_sim("verilator")
    out = tmp_path / "cones"
    assert run_sim.main(["--pair", "cones", "--block", "15", "--texture", "200", "--uniqueness", "40",
                         "--out", str(out)]) == 0       # beat mode, as make sim: a quick build, 8 s simulated
    rep = json.loads((out / "report.json").read_text())
    ob = rep["obstacles"]
    assert ob["exact_vs_model"] and rep["mismatches_vs_model"] == 0
    nearest = next(v for v in ob["vs_ground_truth"] if v["band"] == ob["frame"]["nearest_band"])
    print(f"nearest band {nearest['band']} at ({nearest['x']}, {nearest['y']}): RTL {nearest['rtl_depth']}, "
          f"ground truth {nearest['gt_depth']}")
    assert nearest["gt_depth"] is not None and abs(nearest["difference"]) < 0.03
