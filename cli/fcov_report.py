"""The functional coverage part of `make coverage`: merges the cocotb-coverage databases that the runs
exported (tb/fcov.py, one YAML file per simulator process) and reports every cover point's bins.

A bin counts as hit when any run hit it. The report fails on a bin that no run hit and that tb/fcov.py's
UNREACHABLE does not argue, and on an UNREACHABLE entry that a run did hit (the argument is stale).
"""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import yaml

HITS = "bins:_hits"


def merge(files: list[Path]) -> dict[str, dict[str, int]]:
    """{cover point: {bin: hits}} summed over the files (the leaves of the coverage trie only)."""
    merged: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for f in files:
        db = yaml.safe_load(f.read_text()) or {}
        for name, item in db.items():
            if isinstance(item, dict) and HITS in item:
                for b, n in item[HITS].items():
                    merged[name][str(b)] += int(n)
    return {k: dict(v) for k, v in merged.items()}


def report(merged: dict[str, dict[str, int]], unreachable: dict[str, str]) -> tuple[list[str], bool]:
    """Lines for the terminal and the file, and whether the goal (every bin hit or argued) is met."""
    lines, ok = [], True
    total = hit = argued = 0
    for name in sorted(merged):
        bins = merged[name]
        n_hit = sum(1 for v in bins.values() if v > 0)
        total += len(bins)
        hit += n_hit
        lines.append(f"  {name}: {n_hit}/{len(bins)} bins")
        for b, v in bins.items():
            key = f"{name}: {b}"
            if v == 0 and key in unreachable:
                argued += 1
                lines.append(f"    unreachable (argued): {b}: {unreachable[key]}")
            elif v == 0:
                ok = False
                lines.append(f"    NOT HIT: {b}")
            elif key in unreachable:
                ok = False
                lines.append(f"    stale: {b} is argued unreachable but was hit {v} times")
    known = {f"{n}: {b}" for n, bins in merged.items() for b in bins}
    for key in sorted(set(unreachable) - known):
        ok = False
        lines.append(f"  stale: {key} is argued unreachable but is no bin of any cover point")
    head = (f"functional coverage: {hit} of {total} bins hit over {len(merged)} cover points"
            f" ({argued} argued unreachable)")
    return [head, *lines], ok


def write(files: list[Path], out: Path, unreachable: dict[str, str]) -> tuple[list[str], bool]:
    """Merge, write OUT/functional.yml and OUT/functional.txt; the report's lines and its verdict."""
    if not files:
        return ["functional coverage: no databases were written (no run sampled)"], False
    merged = merge(files)
    out.mkdir(parents=True, exist_ok=True)
    (out / "functional.yml").write_text(yaml.safe_dump(merged, sort_keys=True))
    lines, ok = report(merged, unreachable)
    lines.append(f"  from {len(files)} run(s); merged database: {out / 'functional.yml'}")
    (out / "functional.txt").write_text("\n".join(lines) + "\n")
    return lines, ok
