"""AXI4-Stream video source and sink (cocotb-bus BusDriver / BusMonitor).

A frame is a 2-D array of integer beat values; tuser marks the first beat, tlast the last beat of each
line. The hot per-clock loops touch only pre-fetched handles and plain ints.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from cocotb.triggers import RisingEdge
from cocotb.utils import get_sim_time
from cocotb_bus.drivers import BusDriver
from cocotb_bus.monitors import BusMonitor

from . import fcov
from .pause import PauseGen, never


@dataclass
class Beat:
    """One raw beat, for streams that break the framing on purpose."""

    data: int
    user: bool = False
    last: bool = False


class AxisVideoSource(BusDriver):
    """Drives ``<name>_tdata/tvalid/tuser/tlast``, honours ``<name>_tready``.

    ``send`` takes a frame (2-D array: tuser on [0, 0], tlast at each line end) or a list of ``Beat``.
    """

    _signals = ["tdata", "tvalid", "tready", "tuser", "tlast"]

    def __init__(self, entity, name: str, clock, pause: PauseGen | None = None):
        super().__init__(entity, name, clock)
        self.pause = pause if pause is not None else never()
        self.beats_sent = 0
        self.first_cycle: int | None = None   # cycle counter values at the first / last accepted beat
        self.last_cycle: int | None = None
        self.first_ns: float | None = None    # the simulation time of the first accepted beat
        self.accepted: list[int] = []          # the cycle counter at every accepted beat (the run's record)
        self.cycle = 0
        self.bus.tvalid.value = 0
        self.bus.tuser.value = 0
        self.bus.tlast.value = 0
        self.bus.tdata.value = 0

    async def _driver_send(self, transaction, sync: bool = True) -> None:
        if isinstance(transaction, np.ndarray):
            h, w = transaction.shape
            flat = [int(v) for v in transaction.reshape(-1)]
            users = [i == 0 for i in range(h * w)]
            lasts = [(i % w) == w - 1 for i in range(h * w)]
        else:
            flat = [b.data for b in transaction]
            users = [b.user for b in transaction]
            lasts = [b.last for b in transaction]
        n0 = len(self.accepted)
        prev = self.accepted[-1] if self.accepted else None
        size = fcov.frame_size(self.entity) if fcov.ENABLED else None
        await self._stream(flat, users, lasts)
        if size is not None:      # input gaps by position (the frame size from the core's cfg_* inputs)
            fcov.sample_sent(users, lasts, self.accepted[n0:], prev, *size, fcov.PARAMS["BLOCK"],
                             fcov.PARAMS.get("FLUSH_WAIT", 16))

    async def _stream(self, flat: list[int], users: list[bool], lasts: list[bool]) -> None:
        tdata, tvalid, tready = self.bus.tdata, self.bus.tvalid, self.bus.tready
        tuser, tlast = self.bus.tuser, self.bus.tlast
        edge = RisingEdge(self.clock)
        pause = self.pause
        cycle = self.cycle
        prev_user = prev_last = False
        valid = False
        accepted = self.accepted
        for i, v in enumerate(flat):
            while next(pause):
                if valid:
                    tvalid.value = 0
                    valid = False
                await edge
                cycle += 1
            tdata.value = v
            u, la = users[i], lasts[i]
            if u != prev_user:
                tuser.value = u
                prev_user = u
            if la != prev_last:
                tlast.value = la
                prev_last = la
            if not valid:
                tvalid.value = 1
                valid = True
            await edge
            cycle += 1
            while not tready.value:
                await edge
                cycle += 1
            if self.first_cycle is None:
                self.first_cycle = cycle
                self.first_ns = get_sim_time("ns")
            self.last_cycle = cycle
            accepted.append(cycle)
        tvalid.value = 0
        tuser.value = 0
        tlast.value = 0
        self.cycle = cycle
        self.beats_sent += len(flat)


@dataclass
class ReceivedFrame:
    """Beats of one output frame as the sink saw them."""

    data: list[int] = field(default_factory=list)
    cycles: list[int] = field(default_factory=list)   # clock count at each beat
    lasts: list[int] = field(default_factory=list)     # indices of beats with tlast
    eofs: list[int] | None = None                      # indices of beats with teof (None: the port has none)
    nears: list[int] | None = None                     # tnear of every beat (None: the port has none)


class AxisVideoSink(BusMonitor):
    """Drives ``<name>_tready`` from a pause generator and collects frames (split on tuser).

    Each finished frame goes to the callback (the scoreboard) when the next start of frame or
    ``flush()`` arrives; ``beats`` counts everything received.
    """

    _signals = ["tdata", "tvalid", "tready", "tuser", "tlast"]
    _optional_signals = ["teof", "tnear"]  # stereo_bm_core's end-of-frame (read on tlast beats) and too-close
                                           # side-bands

    def __init__(self, entity, name: str, clock, pause: PauseGen | None = None,
                 callback: Callable[[ReceivedFrame], None] | None = None, signed: bool = True):
        self.pause = pause if pause is not None else never()
        self.stalls = None
        if fcov.ENABLED:        # output stalls by position and length, sampled per received frame
            self.pause = self.stalls = fcov.StallRecorder(self.pause)
        self.signed = signed
        self.current: ReceivedFrame | None = None
        self.beats = 0
        self.orphans = 0            # beats before any start of frame
        self.cycle = 0
        self.last_cycle: int | None = None
        self.first_cycle: int | None = None    # the cycle counter and simulation time of the first beat
        self.first_ns: float | None = None
        super().__init__(entity, name, clock, callback=callback)

    async def _monitor_recv(self) -> None:
        tdata, tvalid, tready = self.bus.tdata, self.bus.tvalid, self.bus.tready
        tuser, tlast = self.bus.tuser, self.bus.tlast
        teof = getattr(self.bus, "teof", None)
        tnear = getattr(self.bus, "tnear", None)
        edge = RisingEdge(self.clock)
        pause = self.pause
        ready = 0
        tready.value = 0
        cycle = 0
        while True:
            r = 0 if next(pause) else 1
            if r != ready:
                tready.value = r
                ready = r
            await edge
            cycle += 1
            self.cycle = cycle
            if ready and tvalid.value:
                v = tdata.value.to_unsigned() if not self.signed else tdata.value.to_signed()
                if tuser.value:
                    if self.current is not None:
                        self._recv(self.current)
                    self.current = ReceivedFrame(eofs=[] if teof is not None else None,
                                                 nears=[] if tnear is not None else None)
                cur = self.current
                self.beats += 1
                self.last_cycle = cycle
                if self.first_cycle is None:
                    self.first_cycle, self.first_ns = cycle, get_sim_time("ns")
                if cur is None:
                    self.orphans += 1
                    continue
                cur.data.append(v)
                cur.cycles.append(cycle)
                if tnear is not None:
                    cur.nears.append(int(tnear.value))
                if tlast.value:
                    cur.lasts.append(len(cur.data) - 1)
                    if teof is not None and teof.value:
                        cur.eofs.append(len(cur.data) - 1)

    def _recv(self, frame: ReceivedFrame) -> None:
        if self.stalls is not None and frame.lasts:
            w = frame.lasts[0] + 1
            runs = self.stalls.runs
            fcov.sample_frame_stalls(frame.cycles, w, len(frame.data) // w, fcov.PARAMS["BLOCK"],
                                     fcov.PARAMS.get("FIFO_DEPTH", 32), runs)
            end = frame.cycles[-1] if frame.cycles else 0
            self.stalls.runs = [r for r in runs if r[0] + 1 > end]     # the later frames' stalls only
        super()._recv(frame)

    def flush(self) -> None:
        """Hand over the frame in progress (call at the end of a test)."""
        if self.current is not None:
            self._recv(self.current)
            self.current = None
