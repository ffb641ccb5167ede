"""Constrained-random protocol fuzzer of stereo_bm_core: seeded episodes (tb/fuzz.py) of clean and faulty
frames, resets, err_clear pulses, idle gaps and stalls, checked against the framing model
(models/framing.py) and the image model: every output frame's size, tlast and teof positions and every
pixel, status_err and busy at the end of each episode. A failing seed is shrunk to a short list of steps.

Environment: SBM_PARAMS (the build's parameters), SBM_FUZZ_SEEDS ("1-20" or "3,7"), SBM_FUZZ_EPISODES
(per seed), SBM_FUZZ_B2B (frames: one back-to-back run of clean frames per seed instead of episodes),
SBM_FUZZ_KEEP (step indices: replay only those steps of the seed), SBM_FUZZ_SHRINK (replays the shrinker
may spend, 0 = off), SBM_FUZZ_REPORT (the JSON report written at the end)."""
from __future__ import annotations

import dataclasses
import json
import logging
import os
import random
import time
from dataclasses import dataclass, field
from pathlib import Path

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import ClockCycles, ReadOnly, RisingEdge, Timer

from models.depth import depth_from_disparity
from models.framing import ERR_NAMES, FramingModel, OutFrame, err_text
from models.obstacles import ObstacleConfig
from models.stereobm import BMConfig, block_match

from .. import fcov, pause, records
from ..axis_video import AxisVideoSink, AxisVideoSource, Beat, ReceivedFrame
from ..bench import drive_lr
from ..fuzz import (
    Drain,
    EpisodeDrawer,
    ErrClear,
    FuzzTarget,
    Idle,
    ResetDuring,
    Send,
    Stalls,
    Step,
    back_to_back,
    shrink,
)
from ..job import pack, unpack
from ..ports import port_value, prefilter_of

PARAMS = json.loads(os.environ.get("SBM_PARAMS", '{"NDISP": 16, "BLOCK": 5, "MAX_WIDTH": 128, "PREFILTER": 1}'))
# the obstacle settings of every frame: a too-close depth inside the range the episodes' f.B values give, a
# band blocked from two pixels, the query point inside the smallest frame
OBSTACLES = dict(near=4000, min_pixels=2, roi=None, query=(3, 2))
PREFILTER, PREFILTER_SIZE = prefilter_of(PARAMS)
TARGET = FuzzTarget(ndisp=PARAMS["NDISP"], block=PARAMS["BLOCK"], max_width=PARAMS["MAX_WIDTH"],
                    dim_w=PARAMS.get("DIM_W", 12), flush_wait=PARAMS.get("FLUSH_WAIT", 16),
                    fifo_depth=PARAMS.get("FIFO_DEPTH", 32), min_disp_max=PARAMS.get("MIN_DISP_MAX", 0),
                    prefilter_size=PREFILTER_SIZE if PREFILTER == "normalized" else 0,
                    lr_check=bool(PARAMS.get("LR_CHECK", 0)), min_disp_min=PARAMS.get("MIN_DISP_MIN", 0))
PERIOD_NS = 10


def parse_seeds(text: str) -> list[int]:
    """'1-20', '3,7,9' or a mix ('1-5,9')."""
    seeds: list[int] = []
    for part in text.replace(" ", "").split(","):
        if not part:
            continue
        lo, _, hi = part.partition("-")
        seeds += list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]
    return seeds


class Switch:
    """A pause generator whose pattern can be replaced while the source or sink runs."""

    def __init__(self) -> None:
        self.gen = pause.never()

    def __iter__(self):
        return self

    def __next__(self) -> bool:
        return next(self.gen)


def long_stalls(seed: int, fifo_depth: int):
    """Sink stalls of every length: 1 clock, short ones, and longer than the result FIFO, between runs."""
    rng = random.Random(seed)
    while True:
        for _ in range(rng.randrange(1, 300)):
            yield False
        n = rng.choice([1, rng.randrange(2, 9), rng.randrange(fifo_depth + 1, 8 * fifo_depth)])
        for _ in range(n):
            yield True


def sink_pattern(kind: str, seed: int):
    if kind == "long":
        return long_stalls(seed, TARGET.fifo_depth)
    return pause.make(kind, seed)


def source_beats(s: Send) -> list[Beat]:
    """A send's beats as the AXI4-Stream source takes them."""
    return [Beat(b.data, b.user, b.last) for b in s.beats]


@dataclass
class Stats:
    episodes: int = 0
    frames: int = 0
    faulted_frames: int = 0
    cut_frames: int = 0
    resets: int = 0
    err_clears: int = 0
    output_beats: int = 0
    clocks: int = 0
    flags_seen: int = 0
    record_packets: int = 0      # obstacle record packets scored
    records_dropped: int = 0     # whole frames whose records the core dropped (rec_drop)

    def add(self, other: Stats) -> None:
        for k in self.__dataclass_fields__:
            if k == "flags_seen":
                self.flags_seen |= other.flags_seen
            else:
                setattr(self, k, getattr(self, k) + getattr(other, k))


@dataclass
class Failure:
    step: int
    message: str


@dataclass
class FuzzBench:
    dut: object
    target: FuzzTarget
    log: logging.Logger = field(default_factory=lambda: logging.getLogger("cocotb.fuzz"))

    def __post_init__(self) -> None:
        d = self.dut
        self.cfg = BMConfig(ndisp=self.target.ndisp, block=self.target.block, prefilter=PREFILTER,
                            prefilter_size=PREFILTER_SIZE, subpixel=bool(PARAMS.get("SUBPIXEL", 1)))
        d.rst.value = 1
        d.err_clear.value = 0
        d.m_axis_tready.value = 0
        cocotb.start_soon(Clock(d.clk, PERIOD_NS, unit="ns").start())
        self.src_pause, self.snk_pause, self.rec_pause = Switch(), Switch(), Switch()
        records.drive_settings(d, **OBSTACLES)
        self.obstacles = ObstacleConfig(int(PARAMS.get("NBANDS", 8)), OBSTACLES["near"], OBSTACLES["min_pixels"],
                                        OBSTACLES["roi"], OBSTACLES["query"])
        self.records = records.RecordSink(d, d.clk, self.rec_pause)
        self.rec_base = 0            # complete output frames since the core's last reset (the record frame number)
        self.rec_drops = 0           # rec_drop pulses in the window
        self.source = AxisVideoSource(d, "s_axis", d.clk, self.src_pause)
        self.sink: AxisVideoSink | None = None
        self.received: list[ReceivedFrame] = []
        self._expected_cache: dict[int, np.ndarray] = {}
        self.busy_errors: list[str] = []
        cocotb.start_soon(self._watch_busy())
        cocotb.start_soon(self._count_drops())

    async def _watch_busy(self) -> None:
        """busy low must mean that a reset loses nothing: no beat may wait at the output port then."""
        d = self.dut
        edge = RisingEdge(d.clk)
        busy, tvalid, rst = d.busy, d.m_axis_tvalid, d.rst
        while True:
            await edge
            if tvalid.value == 1 and busy.value == 0 and rst.value == 0 and not self.busy_errors:
                self.busy_errors.append(f"busy low at {cocotb.utils.get_sim_time('ns'):.0f} ns while an output "
                                        "beat waits at the port")

    async def _count_drops(self) -> None:
        """rec_drop pulses (one clock each, frames apart): woken by the pulse, not polled every clock."""
        rise = RisingEdge(self.dut.rec_drop)
        while True:
            await rise
            self.rec_drops += 1

    # ---- the pieces the steps use
    async def hard_reset(self) -> None:
        d = self.dut
        d.rst.value = 1
        d.err_clear.value = 0
        await ClockCycles(d.clk, 4)
        d.rst.value = 0
        await ClockCycles(d.clk, 2)
        if self.sink is None:     # sample only once the outputs are out of reset (no X under Icarus)
            self.sink = AxisVideoSink(d, "m_axis", d.clk, self.snk_pause, callback=self.received.append,
                                      signed=False)
            cocotb.start_soon(self.records.run())
        self.sink.flush()
        self.received.clear()
        self.sink.orphans = 0
        self.records.packets.clear()
        self.records.current = []
        self.rec_base = self.rec_drops = 0

    def set_config(self, s) -> None:
        d = self.dut
        d.cfg_width.value, d.cfg_height.value, d.cfg_cap.value = s.width, s.height, s.cap
        d.cfg_texture.value, d.cfg_uniqueness.value, d.cfg_fb.value = s.texture, s.uniqueness, s.fb
        d.cfg_min_disp.value = port_value("min_disp", s.min_disp)
        drive_lr(d, s.lr_max_diff)

    def expected_beats(self, f: OutFrame) -> np.ndarray:
        key = id(f)
        if key not in self._expected_cache:
            s = f.settings
            cfg = dataclasses.replace(self.cfg, cap=s.cap, texture=s.texture, uniqueness=s.uniqueness,
                                      min_disp=s.min_disp, lr_max_diff=s.lr_max_diff)
            disp = block_match(f.left, f.right, cfg)
            self._expected_cache[key] = pack(disp, depth_from_disparity(disp, s.fb, invalid=cfg.invalid)).reshape(-1)
        return self._expected_cache[key]

    def compare(self, expected: list[OutFrame], cut: bool) -> str | None:
        """The received frames against the model's. cut: a reset ended the window, so its frames may stop
        early: every frame received is whole and exact, except the last, which may be a prefix of its own."""
        rec = self.received
        for k, got in enumerate(rec):
            if k >= len(expected):
                return f"output frame {k} of {len(got.data)} beats, but the model predicts {len(expected)} frame(s)"
            e = expected[k]
            w, n = e.settings.width, len(got.data)
            partial_ok = cut and k == len(rec) - 1
            if n != e.pixels and not (partial_ok and n < e.pixels):
                return f"output frame {k}: {n} beats, expected {w} x {e.settings.height} = {e.pixels}"
            want_lasts = list(range(w - 1, n, w))
            if got.lasts != want_lasts:
                return f"output frame {k}: tlast at beats {got.lasts[:6]}.., expected {want_lasts[:6]}.."
            want_eofs = [e.pixels - 1] if n == e.pixels else []
            if got.eofs is not None and got.eofs != want_eofs:
                return f"output frame {k}: teof at beats {got.eofs}, expected {want_eofs}"
            exp = self.expected_beats(e)[:n]
            if fcov.ENABLED and n == e.pixels:
                s = e.settings
                fcov.sample_model_frame(e.left, e.right, s.cap, s.texture, s.uniqueness, s.fb,
                                        exp.reshape(s.height, w), s.min_disp, s.lr_max_diff)
            bad = np.flatnonzero(np.array(got.data, dtype=np.int64) != exp)
            if len(bad):
                i = int(bad[0])
                return (f"output frame {k} ({'clean' if e.clean else 'faults ' + err_text(e.faults)}): "
                        f"{len(bad)} mismatching pixels, first at (x={i % w}, y={i // w}): expected "
                        f"{int(exp[i]):#010x}, received {int(got.data[i]):#010x}")
        if not cut and len(rec) < len(expected):
            return f"{len(rec)} output frame(s), the model predicts {len(expected)}"
        msg = self.compare_records(expected, cut)
        if msg:
            return msg
        if self.sink.orphans:
            return f"{self.sink.orphans} output beat(s) before any output start of frame"
        return None

    def complete_frames(self, expected: list[OutFrame]) -> list[int]:
        """The indices of the window's frames that were received whole."""
        return [k for k, got in enumerate(self.received) if k < len(expected) and len(got.data) == expected[k].pixels]

    def compare_records(self, expected: list[OutFrame], cut: bool) -> str | None:
        """Each record packet against the model's records of the frame its frame number names; a complete
        frame without a packet must be one whose records the core dropped (rec_drop), or, in a window a reset
        cut, one whose records the reset caught on their way."""
        whole = self.complete_frames(expected)
        seen = set()
        for packet in self.records.packets:
            _, fr = records.decode_packet(packet)
            k = (fr.frame - self.rec_base) if fr is not None else -1
            if k not in whole or k in seen:
                return (f"a record packet names output frame {fr.frame if fr else '?'} (window frame {k}); "
                        f"the window's whole frames are {[self.rec_base + i for i in whole]}")
            seen.add(k)
            e, got = expected[k], self.received[k]
            exp = self.expected_beats(e)
            disp, depth = unpack(exp)
            h, w = e.settings.height, e.settings.width
            flags = np.array(got.nears, dtype=np.int64).reshape(h, w) if got.nears is not None else None
            errs = records.check_frame(fr.frame, disp.reshape(h, w), depth.reshape(h, w), self.obstacles, flags,
                                       packet)
            if errs:
                return errs[0]
        self.stats.record_packets += len(seen)
        missing = len(whole) - len(seen)
        if missing > self.rec_drops and not cut:
            return f"{missing} whole output frame(s) without records, and rec_drop pulsed {self.rec_drops} time(s)"
        return None

    def input_state(self) -> int:
        """sbm_input_ctrl's state (public in the Verilator builds: tb/public_ports.vlt); -1 when unreadable."""
        try:
            return int(self.dut.u_in.state.value)
        except (AttributeError, ValueError):
            return -1

    async def wait_beats(self, total: int, timeout: int) -> bool:
        waited = 0
        while self.sink.beats < total:
            if waited >= timeout:
                return False
            await Timer(32 * PERIOD_NS, "ns")
            waited += 32
        return True

    # ---- one replay of a list of steps, from reset
    def close_window(self) -> None:
        """Start a new window of the comparison: the frames and beats from here on."""
        frames = self.model.frames[self.win_frame:]
        self.stats.frames += len(frames)
        self.stats.faulted_frames += sum(not f.clean for f in frames)
        self.stats.cut_frames += sum(not f.complete for f in frames)
        self.win_frame = len(self.model.frames)
        self.win_beats = self.sink.beats
        self.rec_base += len(self.complete_frames(frames))
        self.received.clear()
        self.sink.orphans = 0
        self.records.packets.clear()
        self.stats.records_dropped += self.rec_drops
        self.rec_drops = 0

    async def drain(self, final: bool) -> str | None:
        """Wait for every output beat the model predicts, then check frames, status_err and busy."""
        d, t, model = self.dut, self.target, self.model
        if model.in_frame and not final:
            return None              # the frame waits for pixels: checked at the next drain
        frames = model.frames[self.win_frame:]
        need = sum(f.pixels for f in frames if f.complete)
        timeout = 80 * need + 40 * (t.flush_wait + t.max_width) + 20_000
        ok = await self.wait_beats(self.win_beats + need, timeout)
        await ClockCycles(d.clk, t.flush_wait + 3 * t.max_width + 100)   # an extra beat would come by now
        waited = 0                   # the last frame's records (a stalled reader may hold them longer)
        whole = sum(f.complete for f in frames)
        while len(self.records.packets) + self.rec_drops < whole and waited < 20_000:
            await ClockCycles(d.clk, 64)
            waited += 64
        await ReadOnly()
        self.sink.flush()
        got = self.sink.beats - self.win_beats
        self.stats.output_beats += got
        msg = None if ok else f"hang: {got} of {need} output beats after {timeout} clocks"
        msg = msg or self.compare(frames, cut=model.in_frame)
        if msg is None and not model.in_frame and got != need:
            msg = f"{got} output beats, the model predicts {need}"
        err = int(d.status_err.value)
        self.stats.flags_seen |= err
        if msg is None and err != model.err:
            msg = f"status_err = {err_text(err)} ({err:#07b}), the model says {err_text(model.err)} ({model.err:#07b})"
        if msg is None and not model.in_frame and int(d.busy.value):
            msg = "busy high with every output beat delivered and no frame in progress"
        if msg is None and self.busy_errors:
            msg = self.busy_errors[0]
        self.close_window()
        await RisingEdge(d.clk)
        return msg

    async def send(self, s: Send) -> None:
        self.set_config(s.settings)
        await self.source.send(source_beats(s))
        for b in s.beats:
            self.model.feed(b, s.settings)

    async def reset_during(self, step: ResetDuring) -> str | None:
        """Reset while (or after) a send runs; the frames cut by it may stop early or be lost."""
        d, s, model = self.dut, step.send, self.model
        self.set_config(s.settings)
        base = len(self.source.accepted)
        sending = cocotb.start_soon(self.source.send(source_beats(s)))
        if step.at_end:
            await sending
        await ClockCycles(d.clk, step.after + 1)
        if fcov.ENABLED:
            fcov.sample_reset_state(self.input_state())
        d.rst.value = 1
        await ClockCycles(d.clk, step.hold)
        d.rst.value = 0
        await RisingEdge(d.clk)
        await ReadOnly()             # the core is in reset: no beat moves at either port now
        taken = len(self.source.accepted) - base
        for b in s.beats[:taken]:
            model.feed(b, s.settings)
        model.reset()
        self.records.current = []    # a packet the reset cut (no frame record) is not a frame's
        self.stats.resets += 1
        self.sink.flush()
        self.stats.output_beats += self.sink.beats - self.win_beats
        msg = self.compare(model.frames[self.win_frame:], cut=True)
        self.close_window()
        self.rec_base = 0            # the reset restarted the core's frame numbers
        if msg:
            return f"at the reset: {msg}"
        await RisingEdge(d.clk)
        await sending
        for b in s.beats[taken:]:
            model.feed(b, s.settings)
        return None

    async def play(self, steps: list[Step], stats: Stats | None = None) -> Failure | None:
        """Replay the steps from a reset, with a fresh framing model; the first failure, or None."""
        d = self.dut
        self.stats = stats if stats is not None else Stats()
        await self.hard_reset()
        self.src_pause.gen, self.snk_pause.gen, self.rec_pause.gen = pause.never(), pause.never(), pause.never()
        self.model = FramingModel(self.target.limits)
        if fcov.ENABLED:
            self.model.on_fault = lambda bit, where: fcov.sample_fault(ERR_NAMES[bit], where)
        self._expected_cache.clear()
        self.busy_errors.clear()
        self.win_frame, self.win_beats = 0, self.sink.beats
        t0_ns = cocotb.utils.get_sim_time("ns")
        try:
            for i, step in enumerate(steps):
                msg = None
                if isinstance(step, Stalls):
                    self.src_pause.gen = (pause.random_pauses(step.source_p, step.seed) if step.source_p
                                          else pause.never())
                    self.snk_pause.gen = sink_pattern(step.sink, step.seed + 1)
                    self.rec_pause.gen = sink_pattern(step.sink, step.seed + 2)
                elif isinstance(step, Idle):
                    await ClockCycles(d.clk, step.cycles)
                elif isinstance(step, ErrClear):
                    d.err_clear.value = 1
                    await RisingEdge(d.clk)
                    d.err_clear.value = 0
                    self.model.err_clear()
                    self.stats.err_clears += 1
                elif isinstance(step, Send):
                    await self.send(step)
                elif isinstance(step, ResetDuring):
                    msg = await self.reset_during(step)
                elif isinstance(step, Drain):
                    msg = await self.drain(final=False)
                if msg:
                    return Failure(i, msg)
            msg = await self.drain(final=True)
            return Failure(len(steps), msg) if msg else None
        finally:
            self.stats.clocks += round((cocotb.utils.get_sim_time("ns") - t0_ns) / PERIOD_NS)


def steps_of_seed(seed: int, episodes: int, b2b: int) -> tuple[list[Step], list[tuple[int, str]]]:
    """The seed's steps and, per episode, (first step index, kind)."""
    if b2b:
        return back_to_back(TARGET, seed, b2b), [(0, f"{b2b} back-to-back frames")]
    drawer = EpisodeDrawer(TARGET, seed)
    steps: list[Step] = []
    starts = []
    for _ in range(episodes):
        ep = drawer.draw()
        starts.append((len(steps), ep.kind))
        steps += ep.steps
    return steps, starts


@cocotb.test()
async def fuzz(dut):
    log = logging.getLogger("cocotb.fuzz")
    log.setLevel(logging.INFO)
    seeds = parse_seeds(os.environ.get("SBM_FUZZ_SEEDS", "1-3"))
    episodes = int(os.environ.get("SBM_FUZZ_EPISODES", "10"))
    b2b = int(os.environ.get("SBM_FUZZ_B2B", "0"))
    keep = [int(v) for v in os.environ.get("SBM_FUZZ_KEEP", "").split(",") if v.strip()]
    budget = int(os.environ.get("SBM_FUZZ_SHRINK", "60"))
    bench = FuzzBench(dut, TARGET)
    total = Stats()
    failures = []
    t_start = time.time()
    log.info("fuzz: seeds %s, %s per seed, target %s", os.environ.get("SBM_FUZZ_SEEDS", "1-3"),
             f"{b2b} back-to-back frames" if b2b else f"{episodes} episodes", TARGET)
    for seed in seeds:
        steps, starts = steps_of_seed(seed, episodes, b2b)
        if keep:
            steps = [steps[i] for i in keep if i < len(steps)]
        stats = Stats(episodes=len(starts))
        t0 = time.time()
        fail = await bench.play(steps, stats)
        total.add(stats)
        log.info("seed %d: %d episode(s), %d frames (%d with faults, %d cut by a reset), %d resets, %d clocks, "
                 "%s (%.1f s)", seed, stats.episodes, stats.frames, stats.faulted_frames, stats.cut_frames,
                 stats.resets, stats.clocks, "FAILED" if fail else "ok", time.time() - t0)
        if fail is None:
            continue
        kind = next((k for s0, k in reversed(starts) if s0 <= fail.step), "?") if not keep else "replay"
        log.error("seed %d FAILED at step %d (episode kind %s): %s", seed, fail.step, kind, fail.message)
        prefix = steps[: fail.step + 1]
        shrunk = list(range(len(prefix)))
        if budget and not keep:
            async def fails(sub: list[Step]) -> bool:
                return await bench.play(sub) is not None
            shrunk = await shrink(prefix, fails, budget, log.info)
        last = await bench.play([prefix[i] for i in shrunk])
        lines = [f"  [{i}] {prefix[i]}" for i in shrunk]
        repro = (f"make soak SEEDS={seed} EPISODES={episodes}" + (f" B2B={b2b}" if b2b else "") +
                 f" KEEP={','.join(str(keep[i] if keep else i) for i in shrunk)}")
        log.error("seed %d shrunk to %d step(s) (%s):\n%s\nreproduce: %s", seed, len(shrunk),
                  last.message if last else "no longer fails", "\n".join(lines), repro)
        failures.append({"seed": seed, "step": fail.step, "kind": kind, "message": fail.message,
                         "shrunk": [str(prefix[i]) for i in shrunk],
                         "shrunk_message": last.message if last else None, "reproduce": repro})
    wall = time.time() - t_start
    fcov.export()
    report = {"seeds": seeds, "episodes_per_seed": episodes, "back_to_back": b2b, "wall_s": wall,
              "stats": total.__dict__, "failures": failures, "params": PARAMS}
    log.info("fuzz total: %d episodes, %d frames (%d with faults, %d cut by a reset), %d resets, %d err_clear, "
             "%d output beats, %d clocks, flags seen %s, %d failure(s), %.0f s", total.episodes, total.frames,
             total.faulted_frames, total.cut_frames, total.resets, total.err_clears, total.output_beats,
             total.clocks, err_text(total.flags_seen), len(failures), wall)
    out = os.environ.get("SBM_FUZZ_REPORT")
    if out:
        Path(out).write_text(json.dumps(report, indent=1))
    assert not failures, f"{len(failures)} seed(s) failed: " + "; ".join(
        f"seed {f['seed']}: {f['message']} ({f['reproduce']})" for f in failures)
