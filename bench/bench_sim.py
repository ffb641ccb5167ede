"""Benchmark: simulated pixels per second, side by side on the same frame in one run:
the cocotb testbench under Icarus and under Verilator, and a plain Verilator C++ harness
(bench/harness.cpp, no Python in the loop) streaming the same frame through the same RTL.

    .venv/bin/python -m bench.bench_sim [--pair teddy] [--crop 160x48] [--ndisp 64] [--block 9] [--no-icarus]

The crop keeps the Icarus run short; the Verilator runs also take the full frame. Build times are
reported apart and excluded from the rates. Every output is also compared with the model.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from models.pairs import resolve_pair
from models.stereobm import BMConfig, block_match
from tb import runner
from tb.job import FrameSpec, JobSettings, read_result, write_job

HARNESS = Path(__file__).with_name("harness.cpp")


def build_harness(params: dict, out: Path) -> tuple[Path, float]:
    runner.check_simulator("verilator")
    exe = out / "harness"
    cmd = ["verilator", "--cc", "--exe", "--build", f"-I{runner.RTL_DIR}", "-O3", "--x-assign", "fast", "--x-initial", "fast",
           "-Wno-fatal", "-Wno-lint", f"-I{runner.RTL_DIR}", "--top-module", runner.TOPLEVEL, "-Mdir", str(out),
           "-o", "harness"]   # the C++ flags of the cocotb builds (verilated.mk's -Os), for a fair ratio
    fixes = runner.verilator_make_fixes()
    if fixes:
        cmd += ["-MAKEFLAGS", fixes]
    cmd += [f"-G{k}={v}" for k, v in params.items()] + [str(p) for p in runner.rtl_sources()] + [str(HARNESS)]
    t = time.time()
    subprocess.run(cmd, check=True, capture_output=True)
    return exe, time.time() - t


def run_harness(exe: Path, left: np.ndarray, right: np.ndarray, tmp: Path) -> tuple[float, np.ndarray]:
    beats = ((right.astype(np.uint16) << 8) | left).astype("<u2")
    frame, out = tmp / "frame.bin", tmp / "out.bin"
    beats.tofile(frame)
    h, w = left.shape
    r = subprocess.run([str(exe), str(frame), str(w), str(h), "1", str(out)], check=True, capture_output=True,
                       text=True)
    rate = float(r.stdout.split("pixels_per_s")[1].split()[0])
    return rate, np.fromfile(out, dtype="<i2").reshape(h, w)


def run_cocotb(sim: str, params: dict, spec: FrameSpec, tmp: Path, mode: str = "beat") -> tuple[float, float, bool]:
    job, res = tmp / f"{sim}-{mode}.npz", tmp / f"{sim}-{mode}_res.npz"
    write_job(job, [spec], JobSettings())
    r = runner.run_job(sim, params, {"SBM_JOB": str(job), "SBM_RESULT": str(res)}, mode, beats=spec.left.size,
                       test_dir=tmp)
    disp, _, stats = read_result(res)
    exact = bool(disp) and np.array_equal(disp[0], spec.expected)
    return stats["sim_pixels_per_s"], r.build_s, exact and r.passed


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pair", default="teddy")
    ap.add_argument("--crop", default="160x48")
    ap.add_argument("--ndisp", type=int, default=64)
    ap.add_argument("--block", type=int, default=9)
    ap.add_argument("--no-icarus", action="store_true")
    ap.add_argument("--cost", default="incremental", choices=("incremental", "trees"))
    a = ap.parse_args()
    pair = resolve_pair(a.pair)
    cw, ch = (int(v) for v in a.crop.split("x"))
    crop = pair.crop(cw, ch, x=(pair.width - cw) // 2, y=(pair.height - ch) // 2)
    cfg = BMConfig(ndisp=a.ndisp, block=a.block)
    params = {"MAX_WIDTH": 1024, "NDISP": cfg.ndisp, "BLOCK": cfg.block, "PREFILTER": 1, "SUBPIXEL": 1,
              "INCREMENTAL": int(a.cost == "incremental")}
    rows = []
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        exe, hb = build_harness(params, tmp / "harness_build")
        print(f"plain harness build {hb:.1f} s", flush=True)
        for label, p in ((f"crop {cw}x{ch}", crop), (f"full {pair.width}x{pair.height}", pair)):
            spec = FrameSpec(p.left, p.right, block_match(p.left, p.right, cfg), cfg.cap, cfg.texture,
                             cfg.uniqueness)
            h_rate, h_out = run_harness(exe, p.left, p.right, tmp)
            rows.append((label, "plain Verilator C++ harness", h_rate, None, np.array_equal(h_out, spec.expected)))
            v_rate, v_build, v_ok = run_cocotb("verilator", params, spec, tmp)
            rows.append((label, "cocotb beat mode + Verilator", v_rate, v_build, v_ok))
            s_rate, s_build, s_ok = run_cocotb("verilator", params, spec, tmp, "stream")
            rows.append((label, "cocotb stream mode + Verilator", s_rate, s_build, s_ok))
            if not a.no_icarus and p is crop:
                for mode in ("beat", "stream"):
                    i_rate, i_build, i_ok = run_cocotb("icarus", params, spec, tmp, mode)
                    rows.append((label, f"cocotb {mode} mode + Icarus", i_rate, i_build, i_ok))
            print(f"{label}: cocotb/plain under Verilator: beat mode {v_rate / h_rate:.3f}, "
                  f"stream mode {s_rate / h_rate:.3f}", flush=True)
    print(f"\n{pair.name}, ndisp {cfg.ndisp}, block {cfg.block}, cost {a.cost}; machine: {os.cpu_count()} cores")
    print(f"{'frame':18} {'simulation':32} {'px/s':>10} {'build s':>8} {'bit-exact':>9}")
    for label, what, rate, build, ok in rows:
        b = "-" if build is None else f"{build:.1f}"
        print(f"{label:18} {what:32} {rate:10.0f} {b:>8} {str(ok):>9}")


if __name__ == "__main__":
    main()
