"""How far the obstacle stage's nearest point is from the ground truth, on the shared pairs.

    .venv/bin/python -m bench.bench_obstacles [--pairs cones,teddy] [--bands 8]

For every pair in ../shared/stereo (or those named) and two matcher settings (the defaults, and a strict one:
block 15, texture 200, uniqueness 40), the nearest band's pixel from models/obstacles.py on the model's output
(bit-exact with the RTL, which the tests check), its depth, the ground truth's depth at that pixel (f.B over
the ground-truth disparity) and the relative difference; then how many bands of all pairs have their nearest
pixel within 3 % of the ground truth. Prints a Markdown table. Not a test: it asserts nothing.
"""
from __future__ import annotations

import argparse

from models.depth import depth_from_disparity
from models.obstacles import ObstacleConfig, records
from models.pairs import resolve_pair, shared_pair_names
from models.stereobm import BMConfig, block_match

FB = 160_000
SETTINGS = {"default (block 9, texture 10, uniqueness 15)": (9, 10, 15),
            "strict (block 15, texture 200, uniqueness 40)": (15, 200, 40)}


def nearest_vs_gt(pair, block: int, texture: int, uniqueness: int, nbands: int):
    """(nearest band's (x, y, depth, ground-truth depth) or None, [relative difference of every band])."""
    ndisp = max(16, -(-int(pair.meta.get("suggested_num_disparities", 64)) // 16) * 16)
    cfg = BMConfig(ndisp=ndisp, block=block, texture=texture, uniqueness=uniqueness)
    disp = block_match(pair.left, pair.right, cfg)
    bands, fr = records(disp, depth_from_disparity(disp, FB), ObstacleConfig(nbands, near=1))
    diffs, nearest = [], None
    for b in bands:
        if b.x < 0 or pair.gt[b.y, b.x] <= 0:
            continue
        gz = FB / float(pair.gt[b.y, b.x])
        diffs.append((b.min_depth - gz) / gz)
        if b.band == fr.nearest_band:
            nearest = (b.x, b.y, b.min_depth, gz)
    return nearest, diffs


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", default=None, help="comma-separated names (default: every shared pair)")
    ap.add_argument("--bands", type=int, default=8)
    a = ap.parse_args()
    names = a.pairs.split(",") if a.pairs else shared_pair_names()
    if not names:
        raise SystemExit("no shared pairs: ../shared/stereo is missing (name pairs with --pairs)")
    pairs = [p for p in (resolve_pair(n) for n in names) if p.gt is not None]
    for label, (block, texture, uniqueness) in SETTINGS.items():
        print(f"\n{label}, {a.bands} bands, f.B = {FB}\n")
        print("| pair | nearest pixel | depth | ground truth | difference |")
        print("|---|---|---|---|---|")
        within, total, pairs_within = 0, 0, 0
        for p in pairs:
            nearest, diffs = nearest_vs_gt(p, block, texture, uniqueness, a.bands)
            within += sum(abs(d) < 0.03 for d in diffs)
            total += len(diffs)
            if nearest is None:
                print(f"| {p.name} | none | | | |")
                continue
            x, y, z, gz = nearest
            pairs_within += abs(z - gz) / gz < 0.03
            print(f"| {p.name} | ({x}, {y}) | {z} | {gz:.0f} | {100 * (z - gz) / gz:+.1f} % |")
        print(f"\nnearest band within 3 %: {pairs_within} of {len(pairs)} pairs; every band's nearest pixel "
              f"within 3 %: {within} of {total} ({100 * within / max(total, 1):.0f} %)")


if __name__ == "__main__":
    main()
