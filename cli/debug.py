"""`make debug`: re-run a failing `make sim` run with a waveform of its first mismatching pixel only.

    python -m cli.debug --out RUN [--x X --y Y [--frame F]] [--margin CLOCKS]

Reads RUN/report.json (the run's command line, its first mismatch) and RUN/clocks.npz (when each pixel
entered and left the core), re-runs the same job with the same settings and seed into RUN/debug with the
dump limited to the window from the first input beat the pixel depends on to its output beat (plus a
margin), then writes RUN/debug/waves.gtkw (GTKWave save file, markers at the pixel's input and output
clocks), prints a table of the key signals around the pixel read back from the dump, and the model's SAD
of every disparity for that pixel beside the winner, the runner-up and the decision. All of it is also in
RUN/debug/debug.txt. --x/--y choose a pixel of a run that passed.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from models.stereobm import BMConfig, explain_pixel

from . import record, sim
from .run_folder import DEBUG_FOLDER

# options of the original command line that the re-run sets itself
RERUN_SETS = ("--out", "--waves", "--wave-from", "--wave-to", "--verbose")


def fail(msg: str) -> int:
    print(f"make debug: error: {msg}", file=sys.stderr)
    return 2


def strip_options(argv: list[str], names: tuple[str, ...]) -> list[str]:
    """A make sim command line without the named options (--name=value or --name value)."""
    kept, skip = [], False
    for a in argv:
        if skip:
            skip = False
            continue
        name = a.split("=", 1)[0]
        if name in names:
            skip = "=" not in a
            continue
        kept.append(a)
    return kept


def rerun_argv(argv: list[str], out: Path, window: tuple[int, int]) -> list[str]:
    """The run's command line with its output folder, waves and window replaced."""
    return [*strip_options(argv, RERUN_SETS), "--out", str(out), "--waves", "1", "--wave-from", str(window[0]),
            "--wave-to", str(window[1])]


def load_report(out: Path) -> dict:
    path = out / "report.json"
    if not path.exists():
        raise ValueError(f"no make sim run in {out} (no report.json)")
    try:
        rep = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise ValueError(f"{path} is not a readable report ({e})") from None
    if rep.get("status") != "complete":
        raise ValueError(f"the run in {out} did not produce a result to debug: {rep.get('reason', 'no reason given')}")
    if not rep.get("argv") and rep.get("argv") != []:
        raise ValueError(f"the run in {out} does not record its command line; run make sim again")
    return rep


def lanes_for(explain: dict, received: int | None, ndisp: int, min_disp: int = 0) -> list[int]:
    """Four cost lanes to show: the model's winner and the received disparity's integer part, and their
    neighbours (lane d evaluates disparity min_disp + d)."""
    best = (explain.get("best") or min_disp) - min_disp
    got = received // 16 - min_disp if received is not None and received >= 16 * min_disp else best
    picks = []
    near = sorted(range(ndisp), key=lambda d: (min(abs(d - best), abs(d - got)), d))
    for d in (best, got, *near):
        if d not in picks:
            picks.append(d)
    return picks[:4]


def sad_lines(explain: dict) -> list[str]:
    sad = explain.get("sad")
    if sad is None:
        return [f"model: pixel ({explain['x']}, {explain['y']}): {explain['reason']}"]
    m = explain.get("min_disp", 0)          # sad[i] is disparity m + i
    second = explain["second"]
    lines = [f"model: pixel ({explain['x']}, {explain['y']}): disparity {explain['disparity']} "
             f"({explain['disparity'] / 16:g} px); winner d={explain['best']} (SAD {sad[explain['best'] - m]}), "
             f"runner-up d={second} (SAD {sad[second - m] if second is not None else '-'}), "
             f"uniqueness threshold {explain['uniqueness_threshold']}, texture sum {explain['texture']}: "
             f"{explain['reason']}"]
    row = "  ".join(f"{m + i}:{v}{'*' if m + i == explain['best'] else ''}" for i, v in enumerate(sad))
    lines.append(f"model SAD by disparity (* winner): {row}")
    return lines


TABLE_COLUMNS = [("probe.out_x", "out_x"), ("probe.out_y", "out_y"), ("dut.m_axis_tvalid", "m_valid"),
                 ("dut.m_axis_tready", "m_ready"), ("dut.m_axis_tdata", "core tdata"),
                 ("probe.m_data", "to testbench"), ("probe.exp_disp", "exp_disp"), ("probe.out_disp", "out_disp"),
                 ("probe.mismatch", "mismatch")]
STAGE_COLUMNS = [("probe.stage_cost_x", "cost x"), ("probe.stage_cost_y", "cost y"),
                 ("probe.lane_sad0", "SAD lane0"), ("probe.lane_sad1", "SAD lane1"),
                 ("probe.lane_sad2", "SAD lane2"), ("probe.lane_sad3", "SAD lane3"),
                 ("probe.stage_decide_x", "decide x"), ("probe.stage_decide_y", "decide y"),
                 ("dut.disp", "decided disp")]


def story(dump_path: Path, rec: record.Record, frame: int, x: int, y: int, lanes: list[int], period_ns: float,
          ) -> list[str]:
    """The table of signals around the pixel, from the dump."""
    from .waves import Clocks, Dump, clocks_where, signal_table

    dump = Dump(dump_path)
    clocks = Clocks(dump, period_ns)
    t_in, t_out = rec.clocks(frame, x, y)
    lines = [f"pixel ({x}, {y}) of frame {frame}: input beat accepted at clock {t_in}, output beat left at "
             f"clock {t_out} (clock n = the edge at n x {period_ns:g} ns)"]
    if t_out >= 0:
        lines += ["", "output port around the pixel's beat:",
                  signal_table(dump, clocks, list(range(t_out - 3, t_out + 2)), TABLE_COLUMNS)]
    lo = int(clocks.edges[0] // clocks.period_ps) if clocks.edges else 0
    hi = t_out if t_out >= 0 else lo + len(clocks.edges)
    at_cost = clocks_where(dump, clocks, "probe.stage_cost_x", "probe.stage_cost_y", x, y, lo, hi)
    at_dec = clocks_where(dump, clocks, "probe.stage_decide_x", "probe.stage_decide_y", x, y, lo, hi)
    if at_cost or at_dec:
        lanes_txt = ", ".join(f"lane{k} = disparity {d}" for k, d in enumerate(lanes))
        lines += ["", f"datapath stages holding the pixel ({lanes_txt}):",
                  signal_table(dump, clocks, sorted(set(at_cost[:2] + at_dec[:2])), STAGE_COLUMNS)]
    return lines


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="make debug", description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/sim", help="the folder of the make sim run to debug")
    p.add_argument("--x", type=int, default=None, help="a pixel to debug instead of the first mismatch")
    p.add_argument("--y", type=int, default=None)
    p.add_argument("--frame", type=int, default=0)
    p.add_argument("--margin", type=int, default=record.MARGIN_CLOCKS, help="clocks before and after the window")
    a = p.parse_args(argv)
    out = Path(a.out).resolve()
    try:
        rep = load_report(out)
        if (a.x is None) != (a.y is None):
            raise ValueError("give both X= and Y=, or neither (the run's first mismatch)")
        if a.x is not None:
            frame, x, y = a.frame, a.x, a.y
        elif rep.get("first_mismatch"):
            fm = rep["first_mismatch"]
            frame, x, y = fm["frame"], fm["x"], fm["y"]
        else:
            raise ValueError(f"the run in {out} passed: nothing to debug (give X= Y= to see one pixel's window)")
        if not (out / record.RECORD_FILE).exists():
            raise ValueError(f"{out / record.RECORD_FILE} is missing: run make sim again (every run records it)")
        rec = record.read_record(out / record.RECORD_FILE)
        window = record.pixel_window(rec, frame, x, y, rep["ndisp"], rep["block"], a.margin)
    except ValueError as e:
        return fail(str(e))
    dbg = out / DEBUG_FOLDER
    print(f"debug     : frame {frame} pixel ({x}, {y}); dump of clocks {window[0]}..{window[1]} into {dbg}")
    cfg = BMConfig(ndisp=rep["ndisp"], block=rep["block"], prefilter=rep["prefilter"], cap=rep["cap"],
                   texture=rep["texture"], uniqueness=rep["uniqueness"], min_disp=rep.get("min_disp", 0))
    import cv2
    import numpy as np

    left, right = (cv2.imread(str(out / n), cv2.IMREAD_GRAYSCALE) for n in ("left_gray.png", "right_gray.png"))
    if left is None or right is None:
        return fail(f"the run's stimulus (left_gray.png, right_gray.png) is missing in {out}")
    explain = explain_pixel(left, right, cfg, x, y)
    fm = rep.get("first_mismatch") or {}
    received = fm.get("received_disparity") if (fm.get("x"), fm.get("y")) == (x, y) else None
    if received is None and (out / "disparity.npy").exists():
        received = int(np.load(out / "disparity.npy")[y, x])
    lanes = lanes_for(explain, received, cfg.ndisp, cfg.min_disp)
    args = rerun_argv(rep["argv"], dbg, window) + [f"--lanes={','.join(map(str, lanes))}"]
    rc = sim.main(args)
    if rc == 2 or not (dbg / "report.json").exists():
        return fail(f"the re-run did not complete (rc {rc}); its log is in {dbg / 'sim.log'}")
    drep = json.loads((dbg / "report.json").read_text())
    dump = Path(drep["waves"]) if drep.get("waves") else None
    lines = []
    same = (drep.get("first_mismatch") or {}).get("x") == fm.get("x") and \
        (drep.get("first_mismatch") or {}).get("y") == fm.get("y")
    if fm and not same:
        lines.append("warning: the re-run's first mismatch differs from the run's: "
                     f"{drep.get('first_mismatch')} vs {fm}")
    drec = record.read_record(dbg / record.RECORD_FILE)
    if dump is None or not dump.exists():
        return fail(f"the re-run wrote no waveform; its log is in {dbg / 'sim.log'}")
    from .waves import Dump, write_gtkw

    t_in, t_out = drec.clocks(frame, x, y)
    period = drep["period_ns"]
    gtkw = dbg / "waves.gtkw"
    marks = markers(t_in, t_out, period * 1000, edge_offset_ps(drep))
    write_gtkw(gtkw, Dump(dump), marks, f"make debug: frame {frame} pixel ({x}, {y}) of {rep['pair']}",
               view_ps=view_around(next(iter(marks.values())), period * 1000))
    lines += story(dump, drec, frame, x, y, lanes, period)
    lines += [""] + sad_lines(explain)
    size = dump.stat().st_size
    lines += ["", f"waveform : {dump} ({size / 1e6:.1f} MB, clocks {window[0]}..{window[1]})",
              f"save file: {gtkw}   (make wave OUT={out} opens it)"]
    text = "\n".join(lines)
    (dbg / "debug.txt").write_text(text + "\n")
    print(text)
    return 0


def markers(t_in: int, t_out: int, period_ps: float, offset_ps: float) -> dict[str, float]:
    """The save file's markers: the primary half a clock before the output beat's edge (GTKWave shows the
    values at the primary marker, so the beat on the bus), marker a at the input beat's edge, b at the
    output beat's; the input's alone when the output never came."""
    if t_out < 0:
        return {"in": t_in * period_ps + offset_ps}
    out = t_out * period_ps + offset_ps
    return {"cursor": out - period_ps / 2, "in": t_in * period_ps + offset_ps, "out": out}


VIEW_CLOCKS = (40, 24)      # clocks before and after the primary marker that the save file's view shows


def view_around(t_ps: float, period_ps: float) -> tuple[float, float]:
    return t_ps - VIEW_CLOCKS[0] * period_ps, t_ps + VIEW_CLOCKS[1] * period_ps


def edge_offset_ps(rep: dict) -> float:
    """Picoseconds from n x period to clock n's edge: half a period in stream mode (the harness's clock)."""
    return rep["period_ns"] * 500 if rep.get("mode") == "stream" else 0.0


if __name__ == "__main__":
    sys.exit(main())
