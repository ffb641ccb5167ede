"""The functional coverage's bin functions (tb/fcov.py) and its merge and verdict (cli/fcov_report.py), on
hand-made samples and databases; and make soak's refusal of bad settings."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from cli import fcov_report
from models.stereobm import BMConfig, block_match
from models.synthetic import random_dot_pair
from tb import fcov


def test_size_classes():
    assert fcov.size_class(6, 6, 128) == "smallest (BLOCK+1)"
    assert fcov.size_class(128, 6, 128) == "compiled maximum"
    assert fcov.size_class(64, 6, 128) == "power of two"
    assert fcov.size_class(37, 6, 128) == "odd"
    assert fcov.size_class(36, 6, 128) == "even, not a power of two"
    assert fcov.height_class(4095, 6, 12) == "largest (2^DIM_W-1)"


def test_positions_and_stall_lengths():
    assert fcov.positions(0, 0, 20, 10, 5) == {"first column", "first row", "line buffers filling (row < BLOCK)"}
    assert fcov.positions(19, 9, 20, 10, 5) == {"last column", "last row"}
    assert fcov.positions(7, 6, 20, 10, 5) == {"middle"}
    assert [fcov.stall_class(n, 32) for n in (1, 8, 32, 33)] == list(fcov.STALL_BINS)


def test_frame_gap_classes_follow_the_start_wait():
    """The core takes a frame's first beat 1 + START_WAIT clocks after the last one at the soonest."""
    assert fcov.frame_gap_class(1 + fcov.START_WAIT, 16) == fcov.B2B_BINS[0]
    assert fcov.frame_gap_class(2 + fcov.START_WAIT, 16) == fcov.B2B_BINS[1]
    assert fcov.frame_gap_class(17, 16) == fcov.B2B_BINS[2]


def test_input_gaps_by_position():
    """Two frames of 4 x 2 beats: a gap before (1, 1), and a long gap before the second frame's start."""
    users = [True] + [False] * 7
    lasts = [x == 3 for _ in range(2) for x in range(4)]
    seen = []
    fcov.sample_input_gap, saved = seen.append, fcov.sample_input_gap
    b2b, fcov.sample_back_to_back = fcov.sample_back_to_back, lambda gap, fw: seen.append(("b2b", gap))
    try:
        fcov.sample_sent(users, lasts, [10, 11, 12, 13, 14, 17, 18, 19], None, 4, 2, 5, 16)
        fcov.sample_sent(users, lasts, [40 + i for i in range(8)], 19, 4, 2, 5, 16)
    finally:
        fcov.sample_input_gap, fcov.sample_back_to_back = saved, b2b
    assert seen[0] == {"last row", "line buffers filling (row < BLOCK)"}      # before beat 5 = (1, 1)
    assert seen[1] == ("b2b", 21)
    assert seen[2] == {"frame boundary", "during a flush"}
    assert len(seen) == 3


def test_output_classes_see_borders_ties_and_texture():
    pair = random_dot_pair(40, 12, max_disp=15, seed=4, dot_levels=64)
    left, right = pair.left.copy(), pair.right.copy()
    left[:, 30:], right[:, 30:] = 90, 90                  # a flat patch: no texture there
    cfg = BMConfig(ndisp=16, block=5, texture=100, uniqueness=0)
    disp = block_match(left, right, cfg)
    classes = fcov.output_classes(left, right, cfg, disp, np.zeros_like(disp, dtype=np.uint32))
    assert {"valid", "invalid: border", "invalid: texture"} <= classes
    assert "invalid: uniqueness" not in classes           # uniqueness is off
    flat = np.zeros((12, 40), np.uint8)                   # every SAD equal: every disparity ties
    classes = fcov.output_classes(flat, flat, BMConfig(ndisp=16, block=5, texture=0, uniqueness=0),
                                  block_match(flat, flat, BMConfig(ndisp=16, block=5, texture=0, uniqueness=0)),
                                  np.zeros((12, 40), np.uint32))
    assert "argmin tie" in classes and "disparity NDISP-1 (high end, no refinement)" in classes


@pytest.mark.parametrize("min_disp,lr", [(-6, 1), (4, -1), (-3, -1)])
def test_output_classes_with_min_disparity_and_the_left_right_check(min_disp, lr):
    """A frame whose valid columns end before W - r (negative minDisparity), with and without the left-right
    check: the classes follow OpenCV's valid columns, and uniqueness is reported when it is on and only then."""
    pair = random_dot_pair(48, 14, max_disp=12, seed=7, dot_levels=64)
    cfg = BMConfig(ndisp=16, block=5, texture=0, uniqueness=0, min_disp=min_disp, lr_max_diff=lr)
    disp = block_match(pair.left, pair.right, cfg)
    classes = fcov.output_classes(pair.left, pair.right, cfg, disp, np.zeros_like(disp, dtype=np.uint32))
    assert {"valid", "invalid: border"} <= classes
    assert "invalid: uniqueness" not in classes           # uniqueness is off
    on = BMConfig(ndisp=16, block=5, texture=0, uniqueness=15, min_disp=min_disp, lr_max_diff=lr)
    classes = fcov.output_classes(pair.left, pair.right, on, block_match(pair.left, pair.right, on),
                                  np.zeros_like(disp, dtype=np.uint32))
    assert "invalid: uniqueness" in classes


def db(tmp_path, name, hits):
    p = tmp_path / name
    p.write_text(yaml.safe_dump({"sbm": {"size": 2}, "sbm.a": {"bins:_hits": hits}}))
    return p


def test_merge_sums_hits_over_runs(tmp_path):
    files = [db(tmp_path, "1.yml", {"x": 1, "y": 0}), db(tmp_path, "2.yml", {"x": 2, "y": 3})]
    assert fcov_report.merge(files) == {"sbm.a": {"x": 3, "y": 3}}
    lines, ok = fcov_report.write(files, tmp_path / "out", {})
    assert ok and lines[0].startswith("functional coverage: 2 of 2 bins")


def test_an_unhit_bin_fails_unless_argued_and_a_stale_argument_fails(tmp_path):
    files = [db(tmp_path, "1.yml", {"x": 1, "y": 0})]
    assert not fcov_report.write(files, tmp_path / "o1", {})[1]
    assert fcov_report.write(files, tmp_path / "o2", {"sbm.a: y": "no run can"})[1]
    assert not fcov_report.write(files, tmp_path / "o3", {"sbm.a: y": "r", "sbm.a: x": "r"})[1]
    assert not fcov_report.write(files, tmp_path / "o4", {"sbm.a: y": "r", "sbm.b: z": "gone"})[1]
    assert not fcov_report.write([], tmp_path / "o5", {})[1]


def test_make_soak_refuses_bad_settings(capsys):
    from cli import soak

    for args, word in ((["--seeds", "5-2"], "seeds"), (["--keep", "x"], "--keep"), (["--episodes", "many"], "episodes")):
        with pytest.raises(SystemExit) as e:
            soak.main(args)
        assert e.value.code == 2
        assert word in capsys.readouterr().err


def test_make_soak_writes_its_report_under_a_relative_out(tmp_path, monkeypatch):
    """OUT relative to the current folder: the report lands there (the simulator runs elsewhere)."""
    from cli import soak

    seen = {}

    def fake_run_soak(sim, seeds, episodes, b2b, keep, shrink, params, out):
        seen["out"] = out
        return {"passed": True, "stats": {k: 0 for k in ("episodes", "frames", "faulted_frames", "cut_frames",
                "resets", "err_clears", "output_beats", "clocks", "flags_seen")}, "seeds": [1], "failures": [],
                "wall_s": 0.0, "total_s": 0.0}

    monkeypatch.setattr(soak, "run_soak", fake_run_soak)
    monkeypatch.setattr(soak.runner, "check_simulator", lambda sim: None)
    monkeypatch.chdir(tmp_path)
    assert soak.main(["--out", "rel"]) == 0
    assert seen["out"] == tmp_path / "rel" / "verilator" and seen["out"].is_absolute()
