"""Benchmark: the reference model against cv2.StereoBM on the same frame, side by side in one run.

    .venv/bin/python -m bench.bench_model [--pair teddy] [--ndisp 64] [--block 9] [--repeat 7]

Prints the median wall time of each and their ratio (model / OpenCV). Interleaved runs, so that machine
noise hits both alike. Not a test: it asserts nothing (the model's correctness is tested elsewhere).
"""
from __future__ import annotations

import argparse
import statistics
import time

from models.pairs import resolve_pair
from models.stereobm import BMConfig, block_match, opencv_block_match


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pair", default="teddy")
    ap.add_argument("--ndisp", type=int, default=64)
    ap.add_argument("--block", type=int, default=9)
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args()
    pair = resolve_pair(a.pair)
    cfg = BMConfig(ndisp=a.ndisp, block=a.block)
    block_match(pair.left, pair.right, cfg)          # warm-up (imports, allocations)
    opencv_block_match(pair.left, pair.right, cfg)
    tm, to = [], []
    for _ in range(a.repeat):
        t = time.perf_counter()
        block_match(pair.left, pair.right, cfg)
        tm.append(time.perf_counter() - t)
        t = time.perf_counter()
        opencv_block_match(pair.left, pair.right, cfg)
        to.append(time.perf_counter() - t)
    m, o = statistics.median(tm), statistics.median(to)
    print(f"frame {pair.name} {pair.width}x{pair.height}, ndisp {cfg.ndisp}, block {cfg.block}, {a.repeat} runs")
    print(f"model      median {1e3 * m:8.2f} ms")
    print(f"cv2.StereoBM median {1e3 * o:6.2f} ms")
    print(f"ratio model / OpenCV: {m / o:.1f}x")


if __name__ == "__main__":
    main()
