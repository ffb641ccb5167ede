"""Which registers a routed design misses its clock at: the latest arrivals of a detailed nextpnr report.

    python -m synth.flow --config B --detailed       # writes build/synth/B.pnr.json with net timings
    python -m synth.slow_nets [--config B] [--min-ns 3] [--top 25]

nextpnr reports one critical path per clock. With `--detailed-timing-report` its JSON report also holds,
for every timing endpoint (a register or block-RAM input), the latest arrival of a signal after the clock
edge, through the net that drives it. This prints the endpoints whose arrival is at least --min-ns (at
148.5 MHz a period is 6.73 ns; setup and clock skew come on top), grouped by the register they belong to
(the cell name up to nextpnr's `_TRELLIS_FF` / `_DP16KD` suffix, so the bits of a bus count as one row), then
the single latest endpoints with the net into them and its fanout. A table by module comes first (the
instance path to --depth levels, generate indices folded: `u_core.g_inc.u_cost` for every lane group's
registers), so the part of the design that owns most late endpoints is seen at once; the clock's critical
path follows, with each routed hop's length in tiles between its cells' (x, y) sites.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from collections import defaultdict
from pathlib import Path

from models.pairs import PROJECT_ROOT

OUT_DIR = PROJECT_ROOT / "build" / "synth"


def load_report(report: Path) -> dict:
    """The nextpnr JSON report; a clear error if it is missing."""
    if not report.exists():
        raise SystemExit(f"{report} not found: run python -m synth.flow --config <name> --detailed first")
    return json.loads(report.read_text())


def load_nets(report: Path, data: dict | None = None) -> list[dict]:
    """The report's per-net timing entries (from `data` if already read); a clear error if the report is
    missing or not detailed."""
    nets = (data if data is not None else load_report(report)).get("detailed_net_timings")
    if nets is None:
        raise SystemExit(f"{report} has no net timings: rerun synth.flow with --detailed")
    if not nets:
        raise SystemExit(f"{report} has an empty list of net timings: nextpnr fills it only after routing "
                         "(this was a --no-route run?)")
    return nets


def arrival(ep: dict) -> float:
    """An endpoint's latest arrival (ns after the launching clock edge)."""
    return max(ep.get("delay", [0.0]))


def worst_route(net: dict) -> tuple[float, dict | None]:
    """The latest arrival at one of the net's endpoints, and that endpoint."""
    eps = net.get("endpoints", [])
    sink = max(eps, key=arrival, default=None)
    return (arrival(sink) if sink else 0.0), sink


SUFFIXES = ("_TRELLIS_FF", "_DP16KD", "_MULT18X18D", "_TRELLIS_DPR16X4", "$")


def register_name(cell: str) -> str:
    """A packed cell's register: its name up to the first suffix that nextpnr or Yosys appended."""
    cut = min((i for i in (cell.find(s) for s in SUFFIXES) if i > 0), default=len(cell))
    return cell[:cut]


def module_name(cell: str, depth: int = 3) -> str:
    """The instance a packed cell belongs to, to `depth` levels, with generate indices folded ([3] -> [])."""
    parts = register_name(cell).split(".")[:-1] or ["(top)"]
    return ".".join(re.sub(r"\[\d+\]", "[]", p) for p in parts[:depth])


def by_module(nets: list[dict], min_ns: float, depth: int, top: int) -> list[str]:
    """Rows of late endpoints per module: count, share of all late endpoints, worst arrival."""
    groups: dict[str, list[float]] = defaultdict(list)
    for net in nets:
        for ep in net.get("endpoints", []):
            d = arrival(ep)
            if d >= min_ns:
                groups[module_name(ep["cell"], depth)].append(d)
    total = sum(len(v) for v in groups.values()) or 1
    lines = [f"{'module':48} {'endpoints':>9} {'share':>6} {'worst ns':>9}"]
    for mod, ds in sorted(groups.items(), key=lambda kv: -len(kv[1]))[:top]:
        lines.append(f"{mod[:48]:48} {len(ds):>9} {100 * len(ds) / total:>5.0f}% {max(ds):>9.2f}")
    return lines


def critical_path(report: dict) -> list[str]:
    """The clock-to-clock critical path of the report: its routed hops with their sites and lengths."""
    paths = [p for p in report.get("critical_paths", [])
             if "posedge" in str(p.get("from", "")) and "posedge" in str(p.get("to", ""))]
    if not paths:
        return []
    steps = paths[0].get("path", [])
    total = sum(st.get("delay", 0.0) for st in steps)
    lines = [f"critical path ({total:.2f} ns; routing hops with their sites, tiles = |dx| + |dy|):"]
    for st in steps:
        if st.get("type") != "routing" or st.get("delay", 0.0) < 0.05:
            continue
        a, b = st.get("from", {}), st.get("to", {})
        la, lb = a.get("loc") or [0, 0], b.get("loc") or [0, 0]
        tiles = abs(la[0] - lb[0]) + abs(la[1] - lb[1])
        lines.append(f"  {st['delay']:5.2f} ns {tiles:4d} tiles  {register_name(a.get('cell', ''))[-50:]} "
                     f"{tuple(la)} -> {register_name(b.get('cell', ''))[-50:]} {tuple(lb)}")
    return lines


def summarise(nets: list[dict], min_ns: float, top: int, depth: int = 3, report: dict | None = None) -> str:
    slow = []
    for net in nets:
        d, sink = worst_route(net)
        if d >= min_ns:
            slow.append((d, net, sink))
    slow.sort(key=lambda t: -t[0])
    by_reg: dict[str, list[float]] = defaultdict(list)
    for net in nets:
        for ep in net.get("endpoints", []):
            d = arrival(ep)
            if d >= min_ns:
                by_reg[register_name(ep["cell"])].append(d)
    n_ep = sum(len(v) for v in by_reg.values())
    lines = [f"{len(nets)} nets; {n_ep} endpoints in {len(by_reg)} registers with an arrival of >= {min_ns} ns", ""]
    lines += by_module(nets, min_ns, depth, top) + [""]
    if report is not None and (cp := critical_path(report)):
        lines += cp + [""]
    lines += [f"{'register':64} {'bits':>5} {'worst ns':>9} {'mean ns':>8}"]
    for reg, ds in sorted(by_reg.items(), key=lambda kv: -max(kv[1]))[:top]:
        lines.append(f"{reg[:64]:64} {len(ds):>5} {max(ds):>9.2f} {sum(ds) / len(ds):>8.2f}")
    lines += ["", f"{'ns':>6} {'fanout':>6}  net -> latest endpoint"]
    for d, net, sink in slow[:top]:
        lines.append(f"{d:>6.2f} {len(net.get('endpoints', [])):>6}  {net['net'][:70]} -> "
                     f"{sink['cell'][:60]}.{sink['port']}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m synth.slow_nets", description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="A", help="the configuration whose build/synth/<config>.pnr.json to read")
    ap.add_argument("--report", type=Path, default=None, help="a report path instead of --config's")
    ap.add_argument("--min-ns", type=float, default=3.0, help="list endpoints whose arrival is at least this (ns)")
    ap.add_argument("--top", type=int, default=25, help="rows per table")
    ap.add_argument("--depth", type=int, default=3, help="instance levels of the table by module")
    a = ap.parse_args(argv)
    path = a.report or OUT_DIR / f"{a.config}.pnr.json"
    report = load_report(path)
    print(summarise(load_nets(path, report), a.min_ns, a.top, a.depth, report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
