"""Benchmark: what a windowed waveform costs, side by side in one run.

    .venv/bin/python -m bench.bench_waves [--size 1920x1080] [--ndisp 64] [--block 9] [--mode stream]
                                          [--sim verilator] [--x X --y Y]

On a synthetic random-dot pair of the given size: make sim without a waveform, then make debug of one pixel
(default: the frame's centre), which re-runs the same job with the dump limited to that pixel's window, then
make sim without a waveform again. Prints the simulation time of each (build excluded: each build is made
once, before its timed run), the windowed run's ratio to the mean of the two unwaved runs, and the dump's size.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from models.synthetic import random_dot_pair


def write_pair(folder: Path, w: int, h: int, max_disp: int) -> None:
    pair = random_dot_pair(w, h, max_disp=max_disp, seed=11, dot_levels=64)
    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / "left.png"), pair.left)
    cv2.imwrite(str(folder / "right.png"), pair.right)
    cv2.imwrite(str(folder / "gt_left.png"), np.clip(pair.gt * 4, 0, 255).astype(np.uint8))
    (folder / "pair.json").write_text(json.dumps({"name": f"dots{w}x{h}", "gt_scale": 4}))


def run(cmd: list[str]) -> float:
    t = time.time()
    r = subprocess.run([sys.executable, "-m", *cmd], capture_output=True, text=True)
    if r.returncode not in (0, 1):
        print(r.stdout[-2000:], r.stderr[-2000:], sep="\n")
        raise SystemExit(f"{' '.join(cmd)} failed ({r.returncode})")
    return time.time() - t


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", default="1920x1080")
    p.add_argument("--ndisp", type=int, default=64)
    p.add_argument("--block", type=int, default=9)
    p.add_argument("--mode", default="stream", choices=("beat", "stream"))
    p.add_argument("--sim", default="verilator", choices=("icarus", "verilator"))
    p.add_argument("--x", type=int, default=None)
    p.add_argument("--y", type=int, default=None)
    a = p.parse_args()
    w, h = (int(v) for v in a.size.lower().split("x"))
    x, y = a.x if a.x is not None else w // 2, a.y if a.y is not None else h // 2
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        write_pair(tmp / "pair", w, h, max_disp=a.ndisp // 2)
        out = tmp / "run"
        sim = ["cli.sim", "--pair", str(tmp / "pair"), "--ndisp", str(a.ndisp), "--block", str(a.block),
               "--mode", a.mode, "--sim", a.sim, "--out", str(out)]
        run(sim)                                            # builds the plain model, records the clocks
        run(["cli.debug", "--out", str(out), "--x", str(x), "--y", str(y)])   # builds the probe model
        rows = []
        for label, cmd, rep in (("unwaved", sim, out / "report.json"),
                                ("windowed (make debug)", ["cli.debug", "--out", str(out), "--x", str(x),
                                                           "--y", str(y)], out / "debug" / "report.json"),
                                ("unwaved again", sim, out / "report.json")):
            wall = run(cmd)
            r = json.loads(rep.read_text())
            dump = Path(r["waves"]) if r.get("waves") else None
            rows.append((label, r["sim_s"], wall, dump.stat().st_size / 1e6 if dump else None,
                         r.get("wave_window_clocks")))
    base = (rows[0][1] + rows[2][1]) / 2
    base_wall = (rows[0][2] + rows[2][2]) / 2
    print(f"{w} x {h}, ndisp {a.ndisp}, block {a.block}, {a.sim} {a.mode} mode, pixel ({x}, {y})")
    print(f"{'run':24s} {'simulation s':>12s} {'command s':>10s} {'dump MB':>8s}  window (clocks)")
    for label, sim_s, wall, mb, win in rows:
        size = "-" if mb is None else f"{mb:.1f}"
        print(f"{label:24s} {sim_s:12.2f} {wall:10.2f} {size:>8s}  {win or '-'}")
    print(f"windowed / unwaved: simulation {rows[1][1] / base:.2f}, whole command {rows[1][2] / base_wall:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
