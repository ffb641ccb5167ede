"""Waveform debugging: the run's record of clocks, make debug's windowed re-run, its save file and signal
table, make point's and make wave's clocks, the probe's annotations against the model, and the
comparison of two simulators' runs.

A planted fault (make sim's test-only --fault F,X,Y: tb/hdl/sbm_probe.v flips bit 4 of one output beat's
disparity on its way to the testbench) gives a mismatch at a known pixel."""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from cli import debug, diverge, point, record, wave
from cli import sim as run_sim
from cli.waves import Clocks, Dump
from models.stereobm import BMConfig, block_match, explain_pixel

from .rtl_helpers import need_sim
from .test_make_sim import write_pair_folder

W, H, NDISP, BLOCK = 48, 24, 16, 5
FAULT = (0, 30, 15)          # frame, x, y: a valid pixel (columns 17..45, rows 2..21)


def job_args(folder: Path, out: Path, sim: str, *extra: str, mode: str = "beat") -> list[str]:
    return ["--pair", str(folder), "--ndisp", str(NDISP), "--block", str(BLOCK), "--out", str(out), "--sim", sim,
            "--mode", mode, *extra]


def gtkw_markers(path: Path) -> tuple[int, int, int]:
    """(primary marker, marker a, marker b) of a GTKWave save file."""
    line = next(ln for ln in path.read_text().splitlines() if ln.startswith("*"))
    fields = line[1:].split()
    return int(fields[1]), int(fields[2]), int(fields[3])


@pytest.mark.parametrize("sim,mode", [
    pytest.param("icarus", "beat", marks=pytest.mark.icarus),
    pytest.param("verilator", "stream", marks=[pytest.mark.verilator, pytest.mark.full]),
    pytest.param("verilator", "beat", marks=[pytest.mark.verilator, pytest.mark.full]),
])
def test_make_debug_takes_a_planted_fault_to_its_waveform(tmp_path, capfd, sim, mode):
    """From a failing run to the windowed dump of its failing pixel: the dump holds the pixel's clocks and
    is much smaller than the whole run's (under Icarus: its window is under half the run's clocks, and the
    dump starts at the window); the save file's markers are at the record's clocks; the table
    shows the corrupted beat; make point gives the same clocks. Icarus in make test; Verilator's probe
    builds (a minute each, the windowed main loop of tb/runner.py) in the full tier, beside
    tests/test_make_sim.py's waveform tests."""
    need_sim(sim)
    folder = tmp_path / "dots"
    write_pair_folder(folder, width=W, height=H)
    run = tmp_path / "run"
    f, x, y = FAULT
    assert run_sim.main(job_args(folder, run, sim, "--fault", f"{f},{x},{y}", mode=mode)) == 1
    rep = json.loads((run / "report.json").read_text())
    fm = rep["first_mismatch"]
    assert (fm["frame"], fm["x"], fm["y"]) == FAULT
    assert fm["received_disparity"] == fm["expected_disparity"] ^ 0x10
    assert 0 < fm["in_clock"] < fm["out_clock"]
    assert "make debug OUT=" in capfd.readouterr().out

    full_dump = None
    if sim != "icarus":      # the whole run's dump for comparison (under Icarus, the record's clocks below)
        full = tmp_path / "full"
        assert run_sim.main(job_args(folder, full, sim, "--fault", f"{f},{x},{y}", "--waves", "1", mode=mode)) == 1
        full_dump = Path(json.loads((full / "report.json").read_text())["waves"])

    capfd.readouterr()
    assert debug.main(["--out", str(run)]) == 0
    shown = capfd.readouterr().out
    drep = json.loads((run / "debug" / "report.json").read_text())
    dump = Path(drep["waves"])
    assert dump.parent == run / "debug"
    lo, hi = drep["wave_window_clocks"]
    assert lo <= fm["in_clock"] and fm["out_clock"] <= hi
    if full_dump is not None:
        assert dump.stat().st_size < 0.5 * full_dump.stat().st_size, (dump.stat().st_size, full_dump.stat().st_size)
    else:
        run_clocks = record.read_record(run / record.RECORD_FILE).last_clock()
        assert hi - lo < 0.5 * run_clocks, (lo, hi, run_clocks)
    d = Dump(dump)
    t0, t1 = d.span_ps()
    period_ps = rep["period_ns"] * 1000
    edge = period_ps / 2 if mode == "stream" else 0       # the stream harness's edges are half a clock late
    assert t0 <= fm["in_clock"] * period_ps + edge and fm["out_clock"] * period_ps + edge <= t1
    assert t0 >= (lo - 1) * period_ps                 # the dump starts at the window, not at time 0

    primary, a, b = gtkw_markers(run / "debug" / "waves.gtkw")
    assert (a, b) == (fm["in_clock"] * period_ps + edge, fm["out_clock"] * period_ps + edge)
    assert primary == b - period_ps / 2            # the output beat on the bus
    names = (run / "debug" / "waves.txt").read_text().split()
    assert any(n.endswith("probe.mismatch") for n in names) and any(n.endswith("dut.m_axis_tdata") for n in names)

    # the table: the output clock's row shows the corrupted beat after the probe and the mismatch flag
    text = (run / "debug" / "debug.txt").read_text()
    assert text in shown
    row = next(ln.split() for ln in text.splitlines() if ln.split()[:1] == [str(fm["out_clock"])])
    assert row[1:3] == [str(x), str(y)] and row[-1] == "1", row
    assert str(fm["expected_disparity"]) in row and str(fm["received_disparity"]) in row
    assert row[4] != row[5]                          # the core's tdata and what the testbench got
    # the model's SAD line names the winner the core's cost lanes hold
    assert re.search(r"winner d=\d+ \(SAD \d+\)", text)

    capfd.readouterr()
    assert point.main(["--out", str(run), "--x", str(x), "--y", str(y)]) == 0
    assert f"accepted at clock {fm['in_clock']}, output beat left at clock {fm['out_clock']}" in capfd.readouterr().out
    assert wave.main(["--out", str(run), "--print-only"]) == 0
    assert f"gtkwave {run / 'debug' / 'waves.gtkw'}" in capfd.readouterr().out


@pytest.mark.icarus
def test_the_annotations_follow_the_model_in_a_clean_run(tmp_path):
    """In a clean waved run: every output beat's out_x/out_y/out_frame is its raster position and exp_disp
    the model's; mismatch never rises; where the cost stage holds a pixel its lanes carry the model's SADs,
    where the decision stage holds it the core's decided disparity is the model's."""
    need_sim("icarus")
    folder = tmp_path / "dots"
    pair = write_pair_folder(folder, width=40, height=12)
    out = tmp_path / "run"
    probe = [(30, 8), (17, 2), (37, 9)]
    cfg = BMConfig(ndisp=NDISP, block=BLOCK)
    lanes = [7, 3, 12, 0]
    assert run_sim.main(job_args(folder, out, "icarus", "--waves", "1", "--frames", "2",
                                 "--lanes", ",".join(map(str, lanes)))) == 0
    rep = json.loads((out / "report.json").read_text())
    d = Dump(Path(rep["waves"]))
    clocks = Clocks(d, rep["period_ns"])
    exp = block_match(pair.left, pair.right, cfg)
    sig = {k: d.find(k) for k in ("dut.m_axis_tvalid", "dut.m_axis_tready", "probe.out_x", "probe.out_y",
                                  "probe.out_frame", "probe.exp_disp", "probe.mismatch", "probe.stage_cost_x",
                                  "probe.stage_cost_y", "probe.stage_decide_x", "probe.stage_decide_y", "dut.disp",
                                  *(f"probe.lane_sad{k}" for k in range(4)))}
    assert all(sig.values()), [k for k, v in sig.items() if v is None]
    seen, cost_hits, dec_hits = [], {}, {}
    for t in clocks.edges:
        val = {k: d.value_at(v, t) for k, v in sig.items()}
        if val["dut.m_axis_tvalid"] == 1 and val["dut.m_axis_tready"] == 1:
            seen.append((val["probe.out_frame"], val["probe.out_x"], val["probe.out_y"], val["probe.exp_disp"]))
        assert val["probe.mismatch"] in (0, None), t
        key = (val["probe.stage_cost_x"], val["probe.stage_cost_y"])
        if key in probe and key not in cost_hits:
            cost_hits[key] = [val[f"probe.lane_sad{k}"] for k in range(4)]
        key = (val["probe.stage_decide_x"], val["probe.stage_decide_y"])
        if key in probe and key not in dec_hits:
            dec_hits[key] = val["dut.disp"]
    want = [(f, x, y, int(exp[y, x]) & 0xFFFF) for f in range(2) for y in range(12) for x in range(40)]
    assert seen == want
    assert set(cost_hits) == set(probe) == set(dec_hits)
    for x, y in probe:
        model = explain_pixel(pair.left, pair.right, cfg, x, y)
        assert cost_hits[(x, y)] == [model["sad"][d] for d in lanes], (x, y)
        assert dec_hits[(x, y)] == int(exp[y, x]) & 0xFFFF, (x, y)


@pytest.mark.icarus
@pytest.mark.full
def test_diverge_finds_the_first_difference_between_two_runs(tmp_path):
    """The comparison make diverge makes, on two Icarus runs of which one carries the planted fault: the
    first output difference is the faulted pixel, and in the window's waveforms the first annotated signal
    that differs is the output data after the probe, at that pixel's output clock. Four Icarus runs of
    the comparison code alone (make diverge itself runs the same functions): full tier."""
    need_sim("icarus")
    folder = tmp_path / "dots"
    write_pair_folder(folder, width=48, height=16)
    a, b = tmp_path / "a", tmp_path / "b"
    assert run_sim.main(job_args(folder, a, "icarus")) == 0
    assert run_sim.main(job_args(folder, b, "icarus", "--fault", "0,30,8")) == 1
    assert diverge.first_output_difference(a, a) == (None, "")
    where, what = diverge.first_output_difference(a, b)
    assert where == {"frame": 0, "x": 30, "y": 8} and what.startswith("disparity at (30, 8)")
    rec = record.read_record(b / record.RECORD_FILE)
    lo, hi = record.pixel_window(rec, 0, 30, 8, NDISP, BLOCK)
    for folder_, extra in ((a, []), (b, ["--fault", "0,30,8"])):
        run_sim.main(job_args(folder, folder_, "icarus", *extra, "--wave-from", str(lo), "--wave-to", str(hi)))
    dumps = [Path(json.loads((f / "report.json").read_text())["waves"]) for f in (a, b)]
    found = diverge.first_signal_difference(*dumps, 10.0, lo, hi)
    out_clock = rec.clocks(0, 30, 8)[1]
    assert found is not None and found.startswith(f"clock {out_clock}: probe."), found


def test_the_record_and_the_window(tmp_path):
    """clocks.npz round trip; a pixel's window spans the first input beat it depends on to its output."""
    h, w = 8, 30
    t_in = (np.arange(h * w).reshape(h, w) * 10 + 50).astype(np.int64)
    t_out = t_in + 400
    t_out[7, 29] = -1
    record.write_record(tmp_path / "clocks.npz", [(t_in, t_out)], 10.0)
    rec = record.read_record(tmp_path / "clocks.npz")
    assert rec.clocks(0, 3, 2) == (2 * w + 3 + 5, 2 * w + 3 + 45)
    assert rec.clocks(0, 29, 7)[1] == -1
    lo, hi = record.pixel_window(rec, 0, 20, 5, ndisp=8, block=5, margin=4)
    assert lo == (5 - 3) * w + (20 - 2 - 8) + 5 - 4 and hi == 5 * w + 20 + 45 + 4
    assert record.pixel_window(rec, 0, 29, 7, 8, 5, 0)[1] == rec.last_clock()
    with pytest.raises(ValueError, match="outside"):
        rec.clocks(0, 30, 0)
    with pytest.raises(ValueError, match="frame 1"):
        rec.clocks(1, 0, 0)


def test_a_pixel_window_needs_an_earlier_run(tmp_path, capfd):
    folder = tmp_path / "dots"
    write_pair_folder(folder, width=40, height=12)
    out = tmp_path / "out"
    rc = run_sim.main(job_args(folder, out, "icarus", "--wave-from", "20,5"))
    assert rc == 2 and "needs the clocks of an earlier run" in capfd.readouterr().err
    assert run_sim.main(job_args(folder, out, "icarus", "--wave-from", "2x")) == 2
    assert "a clock number or a pixel" in capfd.readouterr().err
    assert run_sim.main(job_args(folder, out, "icarus", "--wave-from", "90", "--wave-to", "80")) == 2
    assert "is before" in capfd.readouterr().err
    assert run_sim.main(job_args(folder, out, "icarus", "--lanes", "3,99")) == 2
    assert debug.main(["--out", str(tmp_path / "none")]) == 2
    assert "no make sim run" in capfd.readouterr().err


def test_the_rerun_replaces_only_the_output_and_the_window():
    argv = ["--pair", "p", "--out", "o", "--waves=0", "--ndisp=16", "--wave-from", "3", "--fault", "0,1,2"]
    got = debug.rerun_argv(argv, Path("/d"), (10, 20))
    assert got == ["--pair", "p", "--ndisp=16", "--fault", "0,1,2", "--out", "/d", "--waves", "1",
                   "--wave-from", "10", "--wave-to", "20"]


def test_explain_pixel_agrees_with_the_block_matcher():
    """The per-pixel explanation make debug prints decides every pixel as the whole-image model does."""
    from models.synthetic import random_dot_pair

    pair = random_dot_pair(60, 20, max_disp=10, seed=3, dot_levels=64)
    for cfg in (BMConfig(ndisp=16, block=5), BMConfig(ndisp=16, block=7, uniqueness=40, texture=200)):
        exp = block_match(pair.left, pair.right, cfg)
        for y in range(0, 20, 2):
            for x in range(0, 60, 3):
                e = explain_pixel(pair.left, pair.right, cfg, x, y)
                assert e["disparity"] == exp[y, x]
                if e["sad"] is None:
                    assert exp[y, x] == -16
                    continue
                assert (e["reason"] == "valid") == (exp[y, x] != -16), (x, y, e)
                if exp[y, x] != -16:
                    assert exp[y, x] // 16 in (e["best"] - 1, e["best"]), (x, y, e)


def test_the_stream_harness_cycle_file_reads_back(tmp_path):
    """$writememh's 32-bit words, plain (the fast path) or with comments and addresses (line by line)."""
    from tb.benches.stream import read_cycles

    words = [0, 5, (1 << 32) - 1, 123]
    p = tmp_path / "at.hex"
    p.write_text("\n".join(f"{v:08x}" for v in words) + "\n")
    assert read_cycles(p).tolist() == words
    p.write_text("// 0x00000000\n0000000a\n@00000002\n0000000b\n")
    assert read_cycles(p).tolist() == [10, 11]
