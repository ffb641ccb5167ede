"""`make diverge`: run one job on Icarus and on Verilator with the same stimulus; report where they differ.

    python -m cli.diverge [make sim options, without --sim]

Runs the job on both simulators (OUT/icarus, OUT/verilator), compares every output beat and the clock it
left at; at the first difference it re-runs both with a waveform of that pixel's window and reports the
first clock and the first signal of the annotated set (tb/hdl/sbm_probe.v's annotations and the core's
ports and stage signals, cli/waves.py GROUPS) whose values differ. Icarus carries X and Z where
Verilator (2-state) has 0 or 1: such a difference is reported as it is.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from . import record, sim
from .debug import strip_options

SIMS = ("icarus", "verilator")


def fail(msg: str) -> int:
    print(f"make diverge: error: {msg}", file=sys.stderr)
    return 2


def first_output_difference(a: Path, b: Path) -> tuple[dict | None, str]:
    """The first pixel (frame 0, raster order) whose disparity, depth or output clock differs between the
    runs in a and b, and what differs."""
    ra, rb = record.read_record(a / record.RECORD_FILE), record.read_record(b / record.RECORD_FILE)
    da, db = np.load(a / "disparity.npy"), np.load(b / "disparity.npy")
    za, zb = np.load(a / "depth.npy"), np.load(b / "depth.npy")
    checks = [("disparity", da, db), ("depth", za, zb)]
    for k in range(min(len(ra.out_clock), len(rb.out_clock))):
        checks.append((f"output clock of frame {k}", ra.out_clock[k], rb.out_clock[k]))
        checks.append((f"input clock of frame {k}", ra.in_clock[k], rb.in_clock[k]))
    best = None
    for what, u, v in checks:
        if u.shape != v.shape:
            return {"frame": 0, "x": 0, "y": 0}, f"{what}: shapes {u.shape} and {v.shape}"
        bad = np.argwhere(u != v)
        if len(bad):
            y, x = (int(t) for t in bad[0])
            frame = int(what.rsplit(" ", 1)[-1]) if what.startswith(("output", "input")) else 0
            key = (frame, y, x)
            if best is None or key < best[0]:
                best = (key, f"{what} at ({x}, {y}): icarus {u[y, x]}, verilator {v[y, x]}")
    if best is None:
        return None, ""
    (frame, y, x), text = best
    return {"frame": frame, "x": x, "y": y}, text


def first_signal_difference(dump_a: Path, dump_b: Path, period_ns: float, lo: int, hi: int) -> str | None:
    """The first clock in [lo, hi] and the first annotated signal at it whose values differ."""
    from .waves import GROUPS, Clocks, Dump

    da, db = Dump(dump_a), Dump(dump_b)
    ca, cb = Clocks(da, period_ns), Clocks(db, period_ns)
    pairs = []
    for _, signals in GROUPS:
        for end, _, _ in signals:
            va, vb = da.find(end), db.find(end)
            if va is not None and vb is not None and not end.endswith("clk"):
                pairs.append((end, va, vb))
    for n in range(lo, hi + 1):
        ta, tb = ca.edge_ps(n), cb.edge_ps(n)
        if ta is None or tb is None:
            continue
        for end, va, vb in pairs:
            x, y = da.value_at(va, ta), db.value_at(vb, tb)
            if x is None or y is None:
                continue
            if x != y:
                return f"clock {n}: {end}: icarus {x}, verilator {y}"
    return None


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = sim.parse_args(argv)
    except sim.UsageError as e:
        return fail(str(e))
    out = Path(args.out).resolve()
    base = strip_options(argv, ("--out", "--waves", "--wave-from", "--wave-to", "--sim"))
    folders = {s: out / s for s in SIMS}
    for s in SIMS:
        print(f"diverge   : {s} ...", flush=True)
        rc = sim.main([*base, f"--sim={s}", f"--out={folders[s]}"])
        if rc == 2:
            return fail(f"the {s} run did not start; see above")
    for s in SIMS:
        if json.loads((folders[s] / "report.json").read_text()).get("status") != "complete":
            return fail(f"the {s} run did not complete: {folders[s] / 'report.json'}")
    where, what = first_output_difference(folders["icarus"], folders["verilator"])
    if where is None:
        print("\ndiverge   : Icarus and Verilator agree on every output beat and on the clock of every input and "
              "output beat")
        return 0
    print(f"\ndiverge   : first output difference: {what}")
    rep = json.loads((folders["icarus"] / "report.json").read_text())
    rec = record.read_record(folders["icarus"] / record.RECORD_FILE)
    lo, hi = record.pixel_window(rec, where["frame"], where["x"], where["y"], rep["ndisp"], rep["block"])
    dumps = {}
    for s in SIMS:
        print(f"diverge   : {s} again with the waveform of clocks {lo}..{hi} ...", flush=True)
        sim.main([*base, f"--sim={s}", f"--out={folders[s]}", "--wave-from", str(lo), "--wave-to", str(hi)])
        dumps[s] = Path(json.loads((folders[s] / "report.json").read_text())["waves"])
    sig = first_signal_difference(dumps["icarus"], dumps["verilator"], rep["period_ns"], lo, hi)
    print(f"diverge   : first annotated signal that differs: {sig or 'none in the window'}")
    print(f"waveforms : {dumps['icarus']}  {dumps['verilator']}")
    return 1


if __name__ == "__main__":
    sys.exit(main())
