"""`make wave`: open a run's waveform in GTKWave with the save file of its pixel.

    python -m cli.wave --out RUN [--x X --y Y [--frame F]] [--print-only]

The waveform is RUN/debug/dump.fst (written by make debug) or RUN/dump.fst (a run with WAVES=1). With X and Y
the save file's markers move to that pixel's input and output clocks (RUN's clocks.npz); without them it is
the save file make debug wrote, or one with the markers at the run's first mismatch. When GTKWave is not
installed, or with --print-only, the command to open it is printed instead.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

from . import record
from .run_folder import DEBUG_FOLDER

INSTALL_HINT = "GTKWave is not installed (Debian/Ubuntu: apt-get install gtkwave); open the save file with:"


def fail(msg: str) -> int:
    print(f"make wave: error: {msg}", file=sys.stderr)
    return 2


def waved_run(out: Path) -> Path:
    """The run folder that holds the waveform: make debug's re-run, else the run itself."""
    for folder in (out / DEBUG_FOLDER, out):
        rep = folder / "report.json"
        if rep.exists():
            r = json.loads(rep.read_text())
            if r.get("waves") and Path(r["waves"]).exists():
                return folder
    raise ValueError(f"no waveform for the run in {out}: run 'make debug OUT={out}' (a window around its first "
                     "mismatch) or make sim with WAVES=1")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="make wave", description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/sim")
    p.add_argument("--x", type=int, default=None)
    p.add_argument("--y", type=int, default=None)
    p.add_argument("--frame", type=int, default=0)
    p.add_argument("--print-only", action="store_true", help="print the command, do not start GTKWave")
    a = p.parse_args(argv)
    out = Path(a.out).resolve()
    try:
        if (a.x is None) != (a.y is None):
            raise ValueError("give both X= and Y=, or neither")
        folder = waved_run(out)
        rep = json.loads((folder / "report.json").read_text())
        gtkw = folder / "waves.gtkw"
        if a.x is not None or not gtkw.exists():
            gtkw = marked_save_file(folder, rep, a.frame, a.x, a.y)
    except (ValueError, OSError) as e:
        return fail(str(e))
    cmd = ["gtkwave", str(gtkw)]
    if a.print_only or not shutil.which("gtkwave"):
        if not a.print_only:
            print(INSTALL_HINT)
        print(" ".join(cmd))
        print("(the signal list, for another viewer such as Surfer, is in "
              f"{gtkw.with_suffix('.txt')})")
        return 0
    print(" ".join(cmd))
    subprocess.Popen(cmd, start_new_session=True)
    return 0


def marked_save_file(folder: Path, rep: dict, frame: int, x: int | None, y: int | None) -> Path:
    """waves.gtkw in folder with the markers at pixel (x, y)'s clocks (or at the run's first mismatch)."""
    from .waves import Dump, write_gtkw

    rec = record.read_record(folder / record.RECORD_FILE)
    if x is None:
        fm = rep.get("first_mismatch") or {}
        if "x" not in fm:
            raise ValueError("the run has no mismatch to mark: give X= Y=")
        frame, x, y = fm["frame"], fm["x"], fm["y"]
    t_in, t_out = rec.clocks(frame, x, y)
    dump = Dump(Path(rep["waves"]))
    lo, hi = dump.span_ps()
    period_ps = rep["period_ns"] * 1000
    from .debug import edge_offset_ps, markers, view_around

    marks = markers(t_in, t_out, period_ps, edge_offset_ps(rep))
    outside = [n for n, t in marks.items() if n != "cursor" and not lo <= t <= hi]
    if outside:
        print(f"note: the {' and '.join(outside)} clock of pixel ({x}, {y}) is outside the dump "
              f"({lo / period_ps:.0f}..{hi / period_ps:.0f} clocks); 'make debug OUT=.. X={x} Y={y}' dumps its window")
    gtkw = folder / "waves.gtkw"
    write_gtkw(gtkw, dump, marks, f"make wave: frame {frame} pixel ({x}, {y}) of {rep['pair']}",
               view_ps=view_around(next(iter(marks.values())), period_ps) if marks else None)
    return gtkw


if __name__ == "__main__":
    sys.exit(main())
