"""Reading a run's waveform (pywellen) and writing a GTKWave save file for it (pyvcd's GTKWSave).

The signals are found by their path below the toplevel, which differs between the simulators (Verilator
puts TOP. in front) and the modes (the core's wrapper core_probe in beat mode, stream_harness in stream
mode): every lookup goes through ``Dump.find``, by the path's end.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

UNIT_PS = {"fs": 1e-3, "ps": 1.0, "ns": 1e3, "us": 1e6, "ms": 1e9, "s": 1e12}

# the save file's groups, in pipeline order: (group, [(path end, display format, alias)]); "probe." names are
# the annotations of tb/hdl/sbm_probe.v, "dut." the core's own signals
GROUPS = [
    ("annotations", [("probe.mismatch", "bin", "mismatch"), ("probe.in_frame", "dec", "in_frame"),
                     ("probe.in_x", "dec", "in_x"), ("probe.in_y", "dec", "in_y"),
                     ("probe.out_frame", "dec", "out_frame"), ("probe.out_x", "dec", "out_x"),
                     ("probe.out_y", "dec", "out_y"), ("probe.exp_disp", "signed", "expected disparity (1/16 px)"),
                     ("probe.out_disp", "signed", "received disparity (1/16 px)"),
                     ("probe.exp_depth", "dec", "expected depth"), ("probe.out_depth", "dec", "received depth")]),
    ("input stream", [("dut.clk", "bin", None), ("dut.rst", "bin", None), ("dut.s_axis_tvalid", "bin", None),
                      ("dut.s_axis_tready", "bin", None), ("dut.s_axis_tuser", "bin", None),
                      ("dut.s_axis_tlast", "bin", None), ("dut.s_axis_tdata", "hex", None),
                      ("dut.cfg_width", "dec", None), ("dut.cfg_height", "dec", None)]),
    ("input control (step)", [("dut.st_step", "bin", None), ("dut.st_valid", "bin", None),
                              ("dut.st_start", "bin", None), ("dut.st_old", "bin", None),
                              ("dut.st_xi", "dec", None), ("probe.stage_step_x", "dec", "step centre x"),
                              ("probe.stage_step_y", "dec", "step centre y"), ("dut.status_err", "bin", None)]),
    ("window / prefilter", [("probe.stage_window_x", "dec", "window centre x"),
                            ("probe.stage_window_y", "dec", "window centre y"), ("dut.d_pix", "hex", None),
                            ("dut.d_xi", "dec", None)]),
    ("cost lanes", [("probe.stage_cost_x", "dec", "cost centre x"), ("probe.stage_cost_y", "dec", "cost centre y"),
                    ("probe.lane_d0", "dec", "lane 0 disparity"), ("probe.lane_sad0", "dec", "lane 0 SAD"),
                    ("probe.lane_d1", "dec", "lane 1 disparity"), ("probe.lane_sad1", "dec", "lane 1 SAD"),
                    ("probe.lane_d2", "dec", "lane 2 disparity"), ("probe.lane_sad2", "dec", "lane 2 SAD"),
                    ("probe.lane_d3", "dec", "lane 3 disparity"), ("probe.lane_sad3", "dec", "lane 3 SAD"),
                    ("dut.tex", "dec", "texture sum")]),
    ("argmin / uniqueness / decision", [("probe.stage_decide_x", "dec", "decision centre x"),
                                        ("probe.stage_decide_y", "dec", "decision centre y"),
                                        ("u_dec.uniqfail", "bin", None), ("u_dec.texfail2", "bin", None),
                                        ("u_dec.minsad_t", "dec", None), ("dut.disp", "signed", None),
                                        ("dut.valid_out", "bin", None)]),
    ("depth", [("probe.stage_depth_x", "dec", "depth centre x"), ("probe.stage_depth_y", "dec", "depth centre y"),
               ("dut.result", "hex", None), ("dut.push", "bin", None)]),
    ("result FIFO", [("dut.res_count", "dec", None), ("dut.res_full", "bin", None), ("dut.res_empty", "bin", None),
                     ("dut.space", "bin", None)]),
    ("output stream", [("dut.m_axis_tvalid", "bin", None), ("dut.m_axis_tready", "bin", None),
                       ("dut.m_axis_tuser", "bin", None), ("dut.m_axis_tlast", "bin", None),
                       ("dut.m_axis_tdata", "hex", "m_axis_tdata (core)"), ("probe.m_data", "hex",
                                                                          "m_data (to the testbench)"),
                       ("dut.busy", "bin", None)]),
]


@dataclass
class Var:
    name: str          # full path as the dump has it
    width: int
    handle: object

    @property
    def gtkw_name(self) -> str:
        return self.name if self.width == 1 else f"{self.name}[{self.width - 1}:0]"


class Dump:
    """One waveform file, its signals by path and their values at clock edges."""

    def __init__(self, path: Path):
        import pywellen

        self.path = Path(path)
        self.wave = pywellen.Waveform(str(path))
        ts = self.wave.timescale
        self.ps_per_unit = ts.factor * UNIT_PS[str(ts.unit).split(".")[-1].lower()]
        self.vars = [Var(v.full_name, v.bitwidth, v) for v in self.wave.all_vars()]
        self._changes: dict[str, list] = {}
        self._times: dict[str, list] = {}

    def find(self, end: str) -> Var | None:
        """The signal whose path ends with end (the shortest such path: the probe's or the core's own)."""
        pat = re.compile(r"(^|\.)" + re.escape(end) + "$")
        hits = [v for v in self.vars if pat.search(v.name)]
        return min(hits, key=lambda v: len(v.name)) if hits else None

    def span_ps(self) -> tuple[float, float]:
        clk = self.find("dut.clk") or self.find("clk")
        tv = self.changes(clk)
        return tv[0][0] * self.ps_per_unit, tv[-1][0] * self.ps_per_unit

    def changes(self, var: Var) -> list:
        if var.name not in self._changes:
            self._changes[var.name] = list(var.handle.tv)
            self._times[var.name] = [t for t, _ in self._changes[var.name]]
        return self._changes[var.name]

    def value_at(self, var: Var, t_ps: float):
        """The value just before time t_ps (what a flip-flop samples at an edge there); None before the
        dump's first value of it."""
        import bisect

        changes = self.changes(var)
        i = bisect.bisect_left(self._times[var.name], t_ps / self.ps_per_unit) - 1
        return changes[i][1] if i >= 0 else None


def signed(value, width: int):
    if isinstance(value, int) and value >> (width - 1):
        return value - (1 << width)
    return value


def write_gtkw(path: Path, dump: Dump, markers_ps: dict[str, float], title: str,
               view_ps: tuple[float, float] | None = None) -> list[str]:
    """A GTKWave save file beside the dump: the groups above (the signals the dump holds), values as
    numbers, the primary marker and named markers at the given times, the view on view_ps (default: the
    dump's span). Returns the signal names it lists (the same list is in path.with_suffix('.txt') for
    other viewers)."""
    from vcd.gtkw import GTKWSave

    listed = []
    t0, t1 = view_ps or dump.span_ps()
    with open(path, "w") as f:
        g = GTKWSave(f)
        g.comment(title)
        g.dumpfile(str(dump.path.resolve()))
        g.savefile(str(Path(path).resolve()))
        g.timestart(int(t0 / dump.ps_per_unit))
        g.size(1600, 900)
        marks = list(markers_ps.values())
        g.zoom_markers(zoom=-_zoom_for(t1 - t0, dump.ps_per_unit), marker=int(marks[0] / dump.ps_per_unit) if marks
                       else -1, **{k: int(v / dump.ps_per_unit) for k, v in zip("abcdefgh", marks[1:], strict=False)})
        g.signals_width(320)
        for group, signals in GROUPS:
            found = [(dump.find(end), fmt, alias) for end, fmt, alias in signals]
            found = [(v, fmt, alias) for v, fmt, alias in found if v is not None]
            if not found:
                continue
            with g.group(group):
                for v, fmt, alias in found:
                    g.trace(v.gtkw_name, alias=alias, datafmt=fmt if v.width > 1 else "bin",
                            highlight=alias == "mismatch")
                    listed.append(v.name)
    Path(path).with_suffix(".txt").write_text("\n".join(listed) + "\n")
    return listed


# GTKWave 3.3.118 shows 2^-zoom / 200 time units per pixel for a save file's zoom (measured on FST dumps of
# 1 ps resolution under Xvfb: zoom -20 showed 5.2 ns per pixel, -12.6 showed 32 ps)
GTKW_ZOOM_UNITS = 200.0


def _zoom_for(span_ps: float, ps_per_unit: float) -> float:
    """The magnitude of GTKWave's zoom level that fits span into the wave pane (about 1200 pixels)."""
    import math

    units_per_px = max(1.0, span_ps / ps_per_unit) / 1200
    return max(0.0, math.log2(units_per_px * GTKW_ZOOM_UNITS))


class Clocks:
    """The rising edges of the dump's clock: clock n of a run's record is the first edge at or after
    n x period (beat mode's edges are at n x period, the stream harness's half a period later)."""

    def __init__(self, dump: Dump, period_ns: float):
        clk = dump.find("dut.clk") or dump.find("clk")
        self.edges = [t * dump.ps_per_unit for t, v in dump.changes(clk) if v == 1]
        self.period_ps = period_ns * 1000

    def edge_ps(self, n: int) -> float | None:
        import bisect

        i = bisect.bisect_left(self.edges, n * self.period_ps)
        return self.edges[i] if i < len(self.edges) and self.edges[i] < (n + 1) * self.period_ps else None


def signal_table(dump: Dump, clocks: Clocks, rows: list[int], columns: list[tuple[str, str]]) -> str:
    """A text table of signals (path end, heading) sampled at the edges of the given clocks (the value a
    flip-flop takes there); '-' where the dump has no such signal or clock."""
    found = [(dump.find(end), head) for end, head in columns]
    heads = ["clock"] + [head for _, head in found]
    body = []
    for n in rows:
        t = clocks.edge_ps(n)
        cells = [str(n)]
        for v, _ in found:
            val = dump.value_at(v, t) if (v is not None and t is not None) else None
            if isinstance(val, int) and v.width >= 16 and val == (1 << v.width) - 1 and "stage" in v.name:
                cells.append("none")
            elif isinstance(val, int) and v.name.endswith(("exp_disp", "out_disp", "dut.disp")):
                cells.append(str(signed(val, v.width)))
            elif isinstance(val, int) and v.width > 16:
                cells.append(f"{val:#x}")
            else:
                cells.append("-" if val is None else str(val))
        body.append(cells)
    widths = [max(len(r[i]) for r in [heads, *body]) for i in range(len(heads))]
    fmt = "  ".join(f"{{:>{w}}}" for w in widths)
    return "\n".join(fmt.format(*r) for r in [heads, *body])


def clocks_where(dump: Dump, clocks: Clocks, x_end: str, y_end: str, x: int, y: int, lo: int, hi: int) -> list[int]:
    """The clocks in [lo, hi] at whose edge the signals x_end, y_end hold (x, y)."""
    vx, vy = dump.find(x_end), dump.find(y_end)
    if vx is None or vy is None:
        return []
    out = []
    for n in range(lo, hi + 1):
        t = clocks.edge_ps(n)
        if t is not None and dump.value_at(vx, t) == x and dump.value_at(vy, t) == y:
            out.append(n)
    return out
