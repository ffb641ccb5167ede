"""The obstacle records of stereo_bm_core (sbm_obstacles): their fields as the RTL defines them, the record
stream's sink, and the checker that scores every record and every too-close flag against models/obstacles.py.

The field positions are read from rtl/sbm_pipeline.vh (SBM_REC_*, the records' one definition).
"""
from __future__ import annotations

import functools
import re
from collections.abc import Iterable

import numpy as np
from cocotb.triggers import RisingEdge
from cocotb.utils import get_sim_time

from models import obstacles
from models.obstacles import NONE, BandRecord, FrameRecord

from . import fcov
from .pause import PauseGen, never
from .ports import pipeline_vh

NONE16 = 0xFFFF


@functools.cache
def fields() -> dict[str, tuple[int, int]]:
    """Field name (MIN, X, ..., KIND) -> (lsb, width)."""
    text = pipeline_vh()
    lo = {m.group(1): int(m.group(2)) for m in re.finditer(r"SBM_REC_(\w+)_LO\s*=\s*(\d+)", text)}
    w = {m.group(1): int(m.group(2)) for m in re.finditer(r"SBM_REC_(\w+)_W\s*=\s*(\d+)", text)}
    return {name: (lo[name], w[name]) for name in lo}


def field(word: int, name: str) -> int:
    lsb, width = fields()[name]
    return (word >> lsb) & ((1 << width) - 1)


def is_frame_record(word: int) -> bool:
    return field(word, "KIND") == 1


def decode_band(word: int) -> BandRecord:
    has = bool(field(word, "HAS"))
    return BandRecord(band=field(word, "BAND"), min_depth=field(word, "MIN"),
                      x=field(word, "X") if has else NONE, y=field(word, "Y") if has else NONE,
                      near_count=field(word, "NEAR"), blocked=bool(field(word, "BLOCKED")))


def decode_frame(word: int) -> FrameRecord:
    nearest = field(word, "NEAREST")
    qd = field(word, "QDISP")
    return FrameRecord(frame=field(word, "FRAME"), counted=field(word, "COUNTED"),
                       nearest_band=NONE if nearest == NONE16 else nearest,
                       query_disparity=qd - ((qd & 0x8000) << 1), query_depth=field(word, "QDEPTH"),
                       query_valid=bool(field(word, "QVALID")))


def decode_packet(words: list[int]) -> tuple[list[BandRecord], FrameRecord | None]:
    """One frame's beats: the band records, then the frame record (None when it is missing)."""
    bands = [decode_band(w) for w in words if not is_frame_record(w)]
    frames = [decode_frame(w) for w in words if is_frame_record(w)]
    return bands, frames[0] if frames else None


def port_values(roi: tuple[int, int, int, int] | None, dim_w: int = 12) -> tuple[int, int, int, int]:
    """The cfg_roi_* port values of a region (None: the whole frame)."""
    top = (1 << dim_w) - 1
    if roi is None:
        return 0, 0, top, top
    return tuple(min(max(int(v), 0), top) for v in roi)


def drive_settings(dut, near: int, min_pixels: int, roi, query, dim_w: int = 12) -> None:
    """Set the core's obstacle ports (as tb.bench.StereoCoreTB.set_config sets the others)."""
    x0, y0, x1, y1 = port_values(roi, dim_w)
    dut.cfg_near.value = near
    dut.cfg_min_pixels.value = min_pixels
    dut.cfg_roi_x0.value, dut.cfg_roi_y0.value, dut.cfg_roi_x1.value, dut.cfg_roi_y1.value = x0, y0, x1, y1
    dut.cfg_query_x.value, dut.cfg_query_y.value = query


class RecordSink:
    """Drives m_rec_tready from a pause generator and collects the record packets (split on tlast)."""

    last_frame: int | None = None

    def _sample_gap(self) -> None:
        """Functional coverage: a packet whose frame number skips one (the core dropped records)."""
        _, fr = decode_packet(self.packets[-1])
        if fr is not None and self.last_frame is not None and fr.frame > self.last_frame + 1:
            fcov.sample_obstacles({"records dropped (a frame number skipped)"})
        self.last_frame = fr.frame if fr is not None else self.last_frame

    def __init__(self, dut, clock, pause: PauseGen | None = None):
        self.dut, self.clock = dut, clock
        self.pause = pause if pause is not None else never()
        self.packets: list[list[int]] = []
        self.current: list[int] = []
        self.times_ns: list[float] = []      # the simulation time of every record beat taken
        dut.m_rec_tready.value = 0

    async def run(self) -> None:
        d = self.dut
        tdata, tvalid, tready, tlast = d.m_rec_tdata, d.m_rec_tvalid, d.m_rec_tready, d.m_rec_tlast
        edge = RisingEdge(self.clock)
        pause = self.pause
        ready = 0
        while True:
            r = 0 if next(pause) else 1
            if r != ready:
                tready.value = r
                ready = r
            await edge
            if ready and tvalid.value:
                self.current.append(tdata.value.to_unsigned())
                self.times_ns.append(get_sim_time("ns"))
                if tlast.value:
                    self.packets.append(self.current)
                    self.current = []
                    if fcov.ENABLED:
                        self._sample_gap()


def check_frame(k: int, expected_disp: np.ndarray, expected_depth: np.ndarray, cfg: obstacles.ObstacleConfig,
                flags: np.ndarray | None, packet: list[int] | None) -> list[str]:
    """The errors of output frame k: its too-close flags (H x W, None: not seen) and its record packet
    (None: missing) against the model."""
    errors = []
    if flags is not None:
        want = obstacles.too_close(expected_depth, cfg)
        bad = np.argwhere(flags.astype(bool) != want)
        if len(bad):
            y, x = (int(v) for v in bad[0])
            errors.append(f"obstacles frame {k}: {len(bad)} too-close flags differ from the model; first at "
                          f"(x={x}, y={y}): expected {int(want[y, x])}, received {int(flags[y, x])} "
                          f"(depth {int(expected_depth[y, x])}, near {cfg.near})")
    want_bands, want_frame = obstacles.records(expected_disp, expected_depth, cfg, frame=k)
    if fcov.ENABLED:
        h, w = expected_depth.shape
        fcov.sample_obstacles(fcov.obstacle_classes(want_bands, want_frame, w, h, cfg.roi, cfg.query))
    if packet is None:
        errors.append(f"obstacles frame {k}: no record packet")
        return errors
    bands, fr = decode_packet(packet)
    if len(packet) != cfg.nbands + 1 or fr is None or not is_frame_record(packet[-1]):
        errors.append(f"obstacles frame {k}: {len(packet)} records (expected {cfg.nbands} band records and "
                      f"the frame record last)")
        return errors
    for got, want in zip(bands, want_bands, strict=True):
        if got != want:
            errors.append(f"obstacles frame {k}: band record {want.band}: expected {want}, received {got}")
    if fr != want_frame:
        errors.append(f"obstacles frame {k}: frame record: expected {want_frame}, received {fr}")
    return errors


def as_dict(packet: list[int]) -> dict:
    """A record packet for report.json: the bands and the frame record."""
    bands, fr = decode_packet(packet)
    return {"bands": [b.__dict__ for b in bands], "frame": fr.__dict__ if fr is not None else None}


def check_job(frames: Iterable, nbands: int, flags: list[np.ndarray | None], packets: list[list[int]]) -> list[str]:
    """Every frame of a job (tb.job.FrameSpec) against its flags and record packet; more packets than
    frames is an error too."""
    errors = []
    frames = list(frames)
    for k, f in enumerate(frames):
        packet = packets[k] if k < len(packets) else None
        fl = flags[k] if k < len(flags) else None
        errors += check_frame(k, f.expected, f.expected_depth(), f.obstacle_config(nbands), fl,
                              packet)
    if len(packets) > len(frames):
        errors.append(f"obstacles: {len(packets)} record packets for {len(frames)} frames")
    return errors
