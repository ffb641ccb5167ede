"""Quality of the matcher's options on the shared pairs: the left-right check and the speckle filter.

    .venv/bin/python -m bench.bench_quality [--pairs teddy,cones] [--block 9] [--lr 1] [--speckle 100,32]
                                            [--prefilter xsobel|normalized] [--prefilter-size 9]

For every pair in ../shared/stereo (or those named), the model's output (bit-exact with cv2.StereoBM) with
the left-right check off and on (disp12MaxDiff), each with and without the speckle filter: the bad-pixel
rate at 1 px over the evaluated pixels (holes count as bad), the same among the valid pixels only, and the
density. Prints a Markdown table. Not a test: it asserts nothing.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from models.metrics import bad_among_valid, bad_pixel_rate, density
from models.pairs import resolve_pair, shared_pair_names
from models.speckle import Speckle, filter_speckles
from models.stereobm import BMConfig, block_match


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", default=None, help="comma-separated names (default: every shared pair)")
    ap.add_argument("--block", type=int, default=9)
    ap.add_argument("--lr", type=int, default=1, help="disp12MaxDiff of the checked variant")
    ap.add_argument("--speckle", default="100,32", help="window,range (1/16 px)")
    ap.add_argument("--prefilter", default="xsobel", choices=("xsobel", "normalized"))
    ap.add_argument("--prefilter-size", type=int, default=9, help="the normalized prefilter's preFilterSize")
    a = ap.parse_args()
    names = a.pairs.split(",") if a.pairs else shared_pair_names()
    if not names:
        raise SystemExit("no shared pairs: ../shared/stereo is missing (name pairs with --pairs)")
    sp = Speckle.parse(a.speckle)
    pf = dict(prefilter=a.prefilter, prefilter_size=a.prefilter_size)
    print(f"{a.prefilter}" + (f" {a.prefilter_size}" if a.prefilter == "normalized" else "") + f", block {a.block}, left-right check disp12MaxDiff={a.lr}, speckle {sp.window},{sp.range}; "
          "bad 1 px over the evaluated pixels (holes bad) / among the valid ones; density\n")
    print("| pair | ndisp | plain | LR | speckle | LR + speckle |")
    print("|---|---|---|---|---|---|")
    t0 = time.time()
    for name in names:
        pair = resolve_pair(name)
        if pair.gt is None:
            continue
        nd = int(np.ceil(pair.meta.get("suggested_num_disparities", 64) / 16) * 16)
        cells = []
        for lr in (-1, a.lr):
            cfg = BMConfig(ndisp=nd, block=a.block, lr_max_diff=lr, **pf)
            d = block_match(pair.left, pair.right, cfg)
            cells.append(d)
        plain = BMConfig(ndisp=nd, block=a.block, **pf)
        cells = [cells[0], cells[1], filter_speckles(cells[0], plain, sp), filter_speckles(cells[1], plain, sp)]
        text = []
        for d in cells:
            b = bad_pixel_rate(d, pair.gt, 1.0, pair.mask)
            v = bad_among_valid(d, pair.gt, 1.0, pair.mask)
            text.append(f"{100 * b:.1f} / {100 * v:.1f} / {100 * density(d):.1f} %")
        print(f"| {name} | {nd} | " + " | ".join(text) + " |", flush=True)
    print(f"\n{time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
