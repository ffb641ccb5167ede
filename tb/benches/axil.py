"""cocotb tests of stereo_bm_axil (rtl/stereo_bm_axil.v): the register interface through cocotbext-axi's
AxiLiteMaster, the video through the project's AXI4-Stream source and sink with random stalls, every frame
scored against the model.

Core parameters come from SBM_PARAMS (tb/runner.py); SBM_SEED (logged) seeds the frames, the stalls and the
register traffic. The expected register values come from the map (tb/regmap.py, generated from
rtl/stereo_bm_regs.toml) and the build parameters, never from the RTL.
"""
from __future__ import annotations

import json
import logging
import os
import random

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import ClockCycles, Event, RisingEdge
from cocotbext.axi import AxiLiteBus, AxiLiteMaster

from models import obstacles
from models.depth import depth_from_disparity
from models.stereobm import BMConfig, block_match
from models.synthetic import random_dot_pair

from .. import pause, records
from ..axis_video import AxisVideoSink, AxisVideoSource, Beat
from ..bench import pack_pair
from ..checker import FrameChecker
from ..job import pack
from ..ports import lr_ports, port_value, prefilter_of
from ..regmap import REGISTERS, VERSION

PARAMS = json.loads(os.environ.get("SBM_PARAMS", '{"NDISP": 16, "BLOCK": 5, "MAX_WIDTH": 128, "PREFILTER": 1}'))
PREFILTER = prefilter_of(PARAMS)    # (name, size) of the build's prefilter
SEED = int(os.environ.get("SBM_SEED", "1"))
FAULT_BITS = REGISTERS["FAULTS"].fields


def reg(name: str) -> int:
    return REGISTERS[name].offset


def field(name: str, fld: str, value: int) -> int:
    return (value >> REGISTERS[name].fields[fld].lsb) & ((1 << REGISTERS[name].fields[fld].width) - 1)


class AxilTB:
    """Clock, reset, the AXI4-Lite master, the video source, sink and scoreboard of stereo_bm_axil."""

    def __init__(self, dut, expected: list[np.ndarray], stalls: bool = True):
        self.dut = dut
        self.log = logging.getLogger("cocotb.tb")
        self.log.setLevel(logging.INFO)
        self.log.info("seed=%d params=%s", SEED, PARAMS)
        cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
        self.axil = AxiLiteMaster(AxiLiteBus.from_prefix(dut, "s_axil"), dut.clk, dut.rst)
        self.checker = FrameChecker(expected, 10.0, self.log)
        self.source = AxisVideoSource(dut, "s_axis", dut.clk, pause.make("random" if stalls else "none", SEED))
        self._sink_pause = pause.make("random" if stalls else "none", SEED + 1)
        self.sink: AxisVideoSink | None = None
        dut.m_axis_tready.value = 0
        self.records = records.RecordSink(dut, dut.clk, pause.make("random" if stalls else "none", SEED + 2))

    async def reset(self) -> None:
        self.dut.rst.value = 1
        await ClockCycles(self.dut.clk, 4)
        self.dut.rst.value = 0
        await ClockCycles(self.dut.clk, 2)
        if self.sink is None:
            self.sink = AxisVideoSink(self.dut, "m_axis", self.dut.clk, self._sink_pause,
                                      callback=self.checker.on_frame, signed=False)
            cocotb.start_soon(self.records.run())

    async def read(self, name: str) -> int:
        return int.from_bytes((await self.axil.read(reg(name), 4)).data, "little")

    async def write(self, name: str, value: int) -> None:
        await self.axil.write_dword(reg(name), value, byteorder="little")

    async def settings(self, w: int, h: int, cfg: BMConfig, fb: int) -> None:
        for name, value in (("WIDTH", w), ("HEIGHT", h), ("CAP", cfg.cap), ("TEXTURE", cfg.texture),
                            ("UNIQUENESS", cfg.uniqueness), ("FB", fb),
                            ("MIN_DISP", port_value("min_disp", cfg.min_disp)),
                            ("LR_CHECK", lr_register(cfg.lr_max_diff))):
            await self.write(name, value)


def lr_register(lr_max_diff: int) -> int:
    """The LR_CHECK register's value for OpenCV's disp12MaxDiff (-1 = off)."""
    f = REGISTERS["LR_CHECK"].fields
    on, limit = lr_ports(lr_max_diff)
    return (on << f["ON"].lsb) | (limit << f["MAX_DIFF"].lsb)


def frame(seed: int, w: int, h: int, cfg: BMConfig, fb: int):
    p = random_dot_pair(w, h, max_disp=cfg.max_disp, seed=seed, dot_levels=64)
    disp = block_match(p.left, p.right, cfg)
    return p.left, p.right, pack(disp, depth_from_disparity(disp, fb, invalid=cfg.invalid))


def base_cfg(**kw) -> BMConfig:
    return BMConfig(ndisp=PARAMS["NDISP"], block=PARAMS["BLOCK"], prefilter=PREFILTER[0], prefilter_size=PREFILTER[1],
                    **kw)


@cocotb.test()
async def registers_reset_access_and_strobes(dut):
    """Every register's reset value and access type; identification from the build parameters; WSTRB;
    unmapped addresses read 0."""
    tb = AxilTB(dut, [], stalls=False)
    await tb.reset()
    ident = await tb.read("ID")
    assert field("ID", "MAGIC", ident) == 0x5342, hex(ident)
    assert (field("ID", "MAJOR", ident), field("ID", "MINOR", ident)) == VERSION, hex(ident)
    build = await tb.read("BUILD")
    want = {"NDISP": PARAMS["NDISP"], "BLOCK": PARAMS["BLOCK"], "PREFILTER": int(PREFILTER[0] != "none"),
            "SUBPIXEL": PARAMS.get("SUBPIXEL", 1), "INCREMENTAL": PARAMS.get("INCREMENTAL", 1),
            "NBANDS": PARAMS.get("NBANDS", 8), "PREFILTER_SIZE": PREFILTER[1] if PREFILTER[0] == "normalized" else 0,
            "LR_CHECK": PARAMS.get("LR_CHECK", 0)}
    assert {k: field("BUILD", k, build) for k in want} == want, hex(build)
    build_width = await tb.read("BUILD_WIDTH")
    assert field("BUILD_WIDTH", "MAX_WIDTH", build_width) == PARAMS["MAX_WIDTH"]
    assert field("BUILD_WIDTH", "MIN_DISP_MAX", build_width) == PARAMS.get("MIN_DISP_MAX", 0)
    assert field("BUILD_WIDTH", "MIN_DISP_NEG", build_width) == -PARAMS.get("MIN_DISP_MIN", 0)
    for name, r in REGISTERS.items():
        if r.access == "rw":
            assert await tb.read(name) == r.reset, name
    for name in ("STATUS", "FAULTS", "IRQ_STATUS", "FRAME_COUNT", "LAST_SIZE", "LAST_PIXELS"):
        assert await tb.read(name) == 0, name
    # all ones into every register: rw keeps its fields' bits, ro and w1c (nothing set) keep their values
    before = {name: await tb.read(name) for name in REGISTERS}
    for name in REGISTERS:
        await tb.write(name, 0xFFFF_FFFF)
    for name, r in REGISTERS.items():
        mask = sum(f.mask for f in r.fields.values())
        got = await tb.read(name)
        assert got == (mask if r.access == "rw" else before[name]), (name, hex(got))
    # WSTRB: one byte at a time into FB
    await tb.write("FB", 0)
    await tb.axil.write(reg("FB") + 1, bytes([0xA5]))
    assert await tb.read("FB") == 0xA500
    await tb.axil.write(reg("FB") + 2, bytes([0x3C]))
    assert await tb.read("FB") == 0x3CA500
    # unmapped addresses: read 0, a write changes nothing, both OKAY
    used = {r.offset for r in REGISTERS.values()}
    for addr in (a for a in range(0, 0x60, 4) if a not in used):
        await tb.axil.write_dword(addr, 0x1234_5678)
        assert int.from_bytes((await tb.axil.read(addr, 4)).data, "little") == 0, hex(addr)
    assert await tb.read("CAP") == REGISTERS["CAP"].fields["VALUE"].mask


@cocotb.test()
async def frames_with_register_traffic_and_the_interrupt(dut):
    """Back-to-back frames of different sizes and settings, random stalls on both streams: each frame's
    settings are written while the frame before streams (so they must land on the next frame only), STATUS
    and FRAME_COUNT are read at random meanwhile, every frame is bit-exact. The frame interrupt is high from
    the second clock edge after the one that transfers the frame's last beat; IRQ_STATUS clears by writing
    1; FRAME_COUNT, LAST_SIZE and
    LAST_PIXELS describe the last frame."""
    rng = random.Random(SEED)
    r = PARAMS["BLOCK"] // 2
    w0 = PARAMS["NDISP"] + 2 * r + 6
    lr = PARAMS.get("LR_CHECK", 0) != 0         # a build with the left-right check: its setting changes too
    # (a build with a negative minDisparity range: the second frame's is negative)
    plan = [(w0 + 9, PARAMS["BLOCK"] + 4, base_cfg(lr_max_diff=1 if lr else -1), 160_000),
            (w0, PARAMS["BLOCK"] + 2, base_cfg(cap=17, texture=0, uniqueness=40,
                                               min_disp=max(-5, PARAMS.get("MIN_DISP_MIN", 0))), 90_000),
            (w0 + 4, PARAMS["BLOCK"] + 3,
             base_cfg(cap=63, texture=300, uniqueness=0, min_disp=min(5, PARAMS.get("MIN_DISP_MAX", 0)),
                      lr_max_diff=0 if lr else -1), 1_000_000)]
    frames = [frame(SEED + i, w, h, cfg, fb) for i, (w, h, cfg, fb) in enumerate(plan)]
    tb = AxilTB(dut, [f[2] for f in frames])
    await tb.reset()
    await tb.write("IRQ_ENABLE", 1 << REGISTERS["IRQ_ENABLE"].fields["FRAME"].lsb)
    await tb.settings(plan[0][0], plan[0][1], plan[0][2], plan[0][3])

    irq_edges: list[int] = []
    teof_edges: list[int] = []
    cycle = [0]

    async def watch():
        prev = 0
        while True:
            await RisingEdge(dut.clk)
            cycle[0] += 1
            if int(dut.m_axis_tvalid.value) and int(dut.m_axis_tready.value) and int(dut.m_axis_teof.value):
                teof_edges.append(cycle[0])
            now = int(dut.irq.value)
            if now and not prev:
                irq_edges.append(cycle[0])
            prev = now

    cocotb.start_soon(watch())
    written = Event()

    async def next_settings(i: int, started: int):
        while len(tb.source.accepted) <= started:                       # frame i's first beat is in
            await RisingEdge(dut.clk)
        await ClockCycles(dut.clk, rng.randint(1, plan[i][0] * 2))      # then, during frame i
        await tb.settings(*plan[i + 1])
        written.set()

    for i, (left, right, _) in enumerate(frames):
        written.clear()
        if i + 1 < len(frames):
            cocotb.start_soon(next_settings(i, len(tb.source.accepted)))
        await tb.source.send(pack_pair(left, right))
        if i + 1 < len(frames):
            await written.wait()
        for _ in range(rng.randint(0, 2)):                              # register reads while streaming
            await tb.read(rng.choice(["STATUS", "FRAME_COUNT", "FAULTS"]))
    total = sum(f[2].size for f in frames)
    for _ in range(400):
        if tb.sink.beats >= total and len(irq_edges) >= 1:
            break
        await ClockCycles(dut.clk, 64)
    await ClockCycles(dut.clk, 16)
    tb.sink.flush()
    assert not tb.checker.errors, tb.checker.errors
    assert len(tb.checker.reports) == len(frames) and all(rep.mismatches == 0 for rep in tb.checker.reports)
    assert await tb.read("FRAME_COUNT") == len(frames)
    w, h = plan[-1][0], plan[-1][1]
    size = await tb.read("LAST_SIZE")
    assert (field("LAST_SIZE", "WIDTH", size), field("LAST_SIZE", "HEIGHT", size)) == (w, h)
    assert await tb.read("LAST_PIXELS") == w * h
    assert len(teof_edges) == len(frames)
    # the first frame's interrupt: frame_done, IRQ_STATUS and irq are registered, so irq is high from the
    # second edge after the edge that transfers the frame's last beat; sampled at edges, it reads high at
    # the third
    assert irq_edges[0] == teof_edges[0] + 3, (irq_edges, teof_edges)
    assert field("IRQ_STATUS", "FRAME", await tb.read("IRQ_STATUS")) == 1 and int(dut.irq.value) == 1
    # the records of every frame were latched too (that cause is not enabled: irq ignores it)
    assert field("IRQ_STATUS", "RECORDS", await tb.read("IRQ_STATUS")) == 1
    await tb.write("IRQ_STATUS", 1 << REGISTERS["IRQ_STATUS"].fields["FRAME"].lsb)
    await ClockCycles(dut.clk, 2)
    assert int(dut.irq.value) == 0 and field("IRQ_STATUS", "FRAME", await tb.read("IRQ_STATUS")) == 0
    await tb.write("IRQ_STATUS", 1 << REGISTERS["IRQ_STATUS"].fields["RECORDS"].lsb)
    assert await tb.read("IRQ_STATUS") == 0
    assert await tb.read("FAULTS") == 0


@cocotb.test()
async def faults_clear_bit_by_bit(dut):
    """A short line and a frame with its settings out of range set FAULTS.SHORT and FAULTS.CFG (and the
    fault interrupt, when enabled); writing 1 to one bit clears that bit only; a clean frame after them is
    bit-exact."""
    r = PARAMS["BLOCK"] // 2
    w, h = PARAMS["NDISP"] + 2 * r + 4, PARAMS["BLOCK"] + 2
    cfg = base_cfg()
    left, right, exp = frame(SEED, w, h, cfg, 160_000)
    tb = AxilTB(dut, [np.zeros((h, w), np.int64), exp], stalls=False)
    tb.checker.size_only = {0}                       # the padded frame: its size and framing only
    await tb.reset()
    await tb.write("IRQ_ENABLE", 1 << REGISTERS["IRQ_ENABLE"].fields["FAULT"].lsb)
    await tb.settings(w, h, cfg, 160_000)
    beats = pack_pair(left, right)
    short = []
    for y in range(h):
        n = w - 3 if y == 2 else w                   # line 2 three beats short
        short += [Beat(int(beats[y, x]), user=(x == 0 and y == 0), last=(x == n - 1)) for x in range(n)]
    await tb.source.send(short)
    await ClockCycles(dut.clk, 20)
    faults = await tb.read("FAULTS")
    assert faults == 1 << FAULT_BITS["SHORT"].lsb, hex(faults)
    assert int(dut.irq.value) == 1
    await tb.write("WIDTH", 0)                       # out of range: the next frame is dropped
    await tb.source.send(pack_pair(left, right))
    await ClockCycles(dut.clk, 20)
    assert await tb.read("FAULTS") == (1 << FAULT_BITS["SHORT"].lsb) | (1 << FAULT_BITS["CFG"].lsb)
    await tb.write("FAULTS", 1 << FAULT_BITS["SHORT"].lsb)
    assert await tb.read("FAULTS") == 1 << FAULT_BITS["CFG"].lsb
    await tb.write("FAULTS", 1 << FAULT_BITS["CFG"].lsb)
    assert await tb.read("FAULTS") == 0
    await tb.write("IRQ_STATUS", 1 << REGISTERS["IRQ_STATUS"].fields["FAULT"].lsb)
    await ClockCycles(dut.clk, 2)
    assert int(dut.irq.value) == 0
    await tb.write("WIDTH", w)
    await tb.source.send(pack_pair(left, right))
    for _ in range(200):
        if tb.sink.beats >= 2 * w * h:
            break
        await ClockCycles(dut.clk, 64)
    await ClockCycles(dut.clk, 16)
    tb.sink.flush()
    assert not tb.checker.errors, tb.checker.errors
    assert [rep.mismatches for rep in tb.checker.reports] == [0, 0]
    assert await tb.read("FRAME_COUNT") == 2 and await tb.read("FAULTS") == 0


async def read_obstacles(tb: AxilTB, nbands: int) -> tuple[list[obstacles.BandRecord], obstacles.FrameRecord]:
    """The latched records as the OBS_* registers show them (each band through OBS_BAND_SEL)."""
    bands = []
    for b in range(nbands):
        await tb.write("OBS_BAND_SEL", b)
        v, pos, near = await tb.read("OBS_BAND"), await tb.read("OBS_BAND_POS"), await tb.read("OBS_BAND_NEAR")
        has = field("OBS_BAND", "HAS", v)
        bands.append(obstacles.BandRecord(
            b, field("OBS_BAND", "MIN_DEPTH", v), field("OBS_BAND_POS", "X", pos) if has else obstacles.NONE,
            field("OBS_BAND_POS", "Y", pos) if has else obstacles.NONE, near, bool(field("OBS_BAND", "BLOCKED", v))))
    summary, q = await tb.read("OBS_SUMMARY"), await tb.read("OBS_QUERY")
    nearest = field("OBS_SUMMARY", "NEAREST", summary)
    qd = field("OBS_QUERY", "DISPARITY", q)
    fr = obstacles.FrameRecord(await tb.read("OBS_FRAME"), await tb.read("OBS_COUNTED"),
                               obstacles.NONE if nearest == 0xFFFF else nearest, qd - ((qd & 0x8000) << 1),
                               field("OBS_QUERY", "DEPTH", q), bool(field("OBS_SUMMARY", "QUERY_VALID", summary)))
    return bands, fr


@cocotb.test()
async def obstacle_settings_and_latched_records(dut):
    """Frames with different obstacle settings (written while the frame before streams): after each frame's
    RECORDS interrupt the OBS_* registers hold exactly the model's records of that frame, and the record
    stream carried the same; IRQ_STATUS.RECORDS clears by writing 1."""
    nbands = PARAMS.get("NBANDS", 8)
    r = PARAMS["BLOCK"] // 2
    w0 = PARAMS["NDISP"] + 2 * r + 10
    h0 = PARAMS["BLOCK"] + 6
    fb = 3000
    plan = [dict(near=400, min_pixels=3, roi=None, query=(w0 - 3, h0 // 2)),
            dict(near=250, min_pixels=1, roi=(PARAMS["NDISP"], 1, w0 - 2, h0 - 1), query=(w0 + 5, 0)),
            dict(near=0, min_pixels=0, roi=(0, 0, 3, h0), query=(0, 0))]
    cfg = base_cfg()
    # fixed frames (not SBM_SEED's): the latched values, and so make coverage's toggles, do not depend on the
    # seed; the query of frame 0 is a pixel with a depth, so QUERY_VALID rises and falls in every run
    frames = [frame(1010 + i, w0, h0, cfg, fb) for i in range(len(plan))]
    z0 = (frames[0][2] >> 16) & 0xFFFF
    ys, xs = np.nonzero(z0 > 0)
    plan[0]["query"] = (int(xs[-1]), int(ys[-1]))
    plan[0]["near"] = int(np.median(z0[z0 > 0])) + 1          # about half the valid pixels too close
    tb = AxilTB(dut, [f[2] for f in frames])
    await tb.reset()
    rec_bit = REGISTERS["IRQ_STATUS"].fields["RECORDS"].lsb
    await tb.write("IRQ_ENABLE", 1 << REGISTERS["IRQ_ENABLE"].fields["RECORDS"].lsb)
    await tb.settings(w0, h0, cfg, fb)

    async def write_obstacles(o: dict) -> None:
        x0, y0, x1, y1 = records.port_values(o["roi"])
        await tb.write("NEAR", o["near"])
        await tb.write("MIN_PIXELS", o["min_pixels"])
        await tb.write("ROI_X", x0 | (x1 << 16))
        await tb.write("ROI_Y", y0 | (y1 << 16))
        await tb.write("QUERY", o["query"][0] | (o["query"][1] << 16))

    await write_obstacles(plan[0])
    for i, (left, right, beats) in enumerate(frames):
        sending = cocotb.start_soon(tb.source.send(pack_pair(left, right)))
        await ClockCycles(dut.clk, 8)
        if i + 1 < len(plan):            # the next frame's settings, while this one streams
            await write_obstacles(plan[i + 1])
        await sending
        for _ in range(20000):
            if int(dut.irq.value):
                break
            await RisingEdge(dut.clk)
        assert int(dut.irq.value), f"frame {i}: no RECORDS interrupt"
        o = plan[i]
        ocfg = obstacles.ObstacleConfig(nbands, o["near"], o["min_pixels"], o["roi"], o["query"])
        disp = (beats & 0xFFFF).astype(np.uint16).view(np.int16)
        depth = ((beats >> 16) & 0xFFFF).astype(np.uint16)
        want = obstacles.records(disp, depth, ocfg, frame=i)
        got = await read_obstacles(tb, nbands)
        assert got == want, f"frame {i}: the registers hold {got}, the model says {want}"
        assert records.decode_packet(tb.records.packets[i]) == want, f"frame {i}: the record stream differs"
        while tb.sink.beats < (i + 1) * w0 * h0:                 # the frame's last pixels, then hand it over
            await RisingEdge(dut.clk)
        tb.sink.flush()
        errs = records.check_frame(i, disp, depth, ocfg, tb.checker.flags[i], tb.records.packets[i])
        assert not errs, errs                                   # the too-close flags through the top too
        tb.log.info("frame %d: nearest band %d, %d pixels counted, query depth %d: registers = model = stream",
                    i, want[1].nearest_band, want[1].counted, want[1].query_depth)
        await tb.write("IRQ_STATUS", 1 << rec_bit)
        await ClockCycles(dut.clk, 3)
        assert not field("IRQ_STATUS", "RECORDS", await tb.read("IRQ_STATUS"))
    assert await tb.read("OBS_DROPPED") == 0
    tb.sink.flush()
    assert not tb.checker.errors, tb.checker.errors
