"""Seeded random episodes for the protocol fuzzer (tb/benches/fuzz.py), and the shrinker of a failing one.

An episode is a list of steps that the bench plays in order; any sub-list of steps is again a valid
stimulus (the framing model predicts every sequence of beats), which is what lets ``shrink`` drop steps
freely. Every episode ends with a ``Drain``: the bench waits for every predicted output beat and checks
frames, ``status_err`` and ``busy`` there.
"""
from __future__ import annotations

import random
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field, replace

import numpy as np

from models.framing import CoreLimits, FrameSettings, InBeat
from models.synthetic import random_dot_pair


@dataclass(frozen=True)
class FuzzTarget:
    """What the episodes are drawn for: the built core's parameters."""

    ndisp: int
    block: int
    max_width: int
    dim_w: int = 12
    flush_wait: int = 16
    fifo_depth: int = 32
    min_disp_max: int = 0
    prefilter_size: int = 0      # the normalized prefilter's size when it is built, else 0
    lr_check: bool = False       # the left-right check is built in
    min_disp_min: int = 0        # the smallest minDisparity (MIN_DISP_MIN)

    @property
    def limits(self) -> CoreLimits:
        return CoreLimits(self.block, self.max_width, self.min_disp_max, self.prefilter_size, self.lr_check,
                          self.min_disp_min)

    @property
    def min_dim(self) -> int:
        return self.limits.min_dim


@dataclass
class Send:
    """Beats sent back to back (the source's own idle cycles aside) under one configuration."""

    settings: FrameSettings
    beats: list[InBeat]
    label: str

    def __str__(self) -> str:
        s = self.settings
        return (f"send {len(self.beats)} beats [{self.label}] cfg {s.width}x{s.height} cap={s.cap} "
                f"tex={s.texture} uniq={s.uniqueness} fb={s.fb} min_disp={s.min_disp} lr={s.lr_max_diff}")


@dataclass
class Idle:
    cycles: int

    def __str__(self) -> str:
        return f"idle {self.cycles}"


@dataclass
class ErrClear:
    def __str__(self) -> str:
        return "err_clear pulse"


@dataclass
class ResetDuring:
    """``send`` starts; ``after`` clocks later (counted from its last accepted beat when ``at_end``) rst is
    raised for ``hold`` clocks; the rest of the send follows."""

    send: Send
    after: int
    hold: int
    at_end: bool = False

    def __str__(self) -> str:
        when = "after the end of" if self.at_end else "into"
        return f"reset for {self.hold} clock(s), {self.after} clocks {when}: {self.send}"


@dataclass
class Stalls:
    """The pause patterns from here on: source idle probability, sink stall kind and seed."""

    source_p: float
    sink: str            # "none", "random", "heavy", "long"
    seed: int

    def __str__(self) -> str:
        return f"stalls source_p={self.source_p} sink={self.sink} seed={self.seed}"


@dataclass
class Drain:
    def __str__(self) -> str:
        return "drain and check"


Step = Send | Idle | ErrClear | ResetDuring | Stalls | Drain


@dataclass
class Episode:
    kind: str
    steps: list[Step] = field(default_factory=list)


# ---- frames and beats


def frame_beats(left: np.ndarray, right: np.ndarray) -> list[InBeat]:
    h, w = left.shape
    return [InBeat(int(left[y, x]), int(right[y, x]), user=(x == 0 and y == 0), last=(x == w - 1))
            for y in range(h) for x in range(w)]


def lines_of(beats: list[InBeat], width: int) -> list[list[InBeat]]:
    return [beats[i:i + width] for i in range(0, len(beats), width)]


def flat(lines: list[list[InBeat]]) -> list[InBeat]:
    return [b for line in lines for b in line]


def junk(rng: random.Random, n: int, last_p: float = 0.2) -> list[InBeat]:
    """n beats without tuser, tlast at random (pixels outside any frame, a long line's rest)."""
    return [InBeat(rng.randrange(256), rng.randrange(256), last=rng.random() < last_p) for _ in range(n)]


class EpisodeDrawer:
    """Draws episodes from one seed: ``draw()`` returns the next one."""

    KINDS = {"clean": 20, "short": 10, "long": 10, "long_last": 10, "sof": 10, "orphan": 10, "cfg": 10,
             "reset": 14, "err_clear": 8, "tallest": 1}      # relative weights

    RESET_TARGETS = ("RUN", "PADL", "PADF", "DROP", "END", "FLUSH", "IDLE")   # sbm_input_ctrl's states

    def __init__(self, target: FuzzTarget, seed: int):
        self.t = target
        self.seed = seed
        self.rng = random.Random(seed)
        self.drawn = 0

    # settings
    def width(self) -> int:
        t, r = self.t, self.rng
        lo, hi = t.min_dim, t.max_width
        pick = r.random()
        if pick < 0.15:
            return lo
        if pick < 0.3:
            return hi
        if pick < 0.45:
            return min(hi, t.ndisp - 1 + t.block + r.randrange(1, 12))   # a few valid columns
        w = r.randrange(lo, hi + 1)
        return w | 1 if r.random() < 0.5 and (w | 1) <= hi else w

    def height(self) -> int:
        r = self.rng
        lo = self.t.min_dim
        return lo if r.random() < 0.25 else r.randrange(lo, lo + 9)

    def settings(self, width: int | None = None, height: int | None = None) -> FrameSettings:
        r = self.rng
        fb = r.choice([r.randrange(1, 2000), 160_000, r.randrange(1 << 20, 1 << 24), (1 << 24) - 1])
        s = FrameSettings(width or self.width(), height or self.height(), cap=r.choice([1, 63, r.randrange(1, 64)]),
                          texture=r.choice([0, 0, r.randrange(1, 200), r.randrange(200, 3000)]),
                          uniqueness=r.choice([0, 0, r.randrange(1, 40)]), fb=fb)
        m = self.t.min_disp_max
        if m > 0:   # drawn only for a core with a minDisparity range (the episodes of others stay as they were)
            s = replace(s, min_disp=r.choice([0, 0, m, r.randrange(1, m + 1)]))
        n = self.t.min_disp_min
        if n < 0 and r.random() < 0.5:   # and a negative one where it is built in: the smallest, or between
            s = replace(s, min_disp=r.choice([n, r.randrange(n, 0)]))
        if self.t.lr_check:   # the left-right check: off, 0, 1, a few pixels, the port's largest
            s = replace(s, lr_max_diff=r.choice([-1, 0, 1, r.randrange(2, 8), 255]))
        return s

    def image(self, s: FrameSettings) -> tuple[np.ndarray, np.ndarray]:
        seed = self.rng.randrange(1 << 30)
        max_disp = max(1, min(self.t.ndisp - 1, s.width - 1))
        pair = random_dot_pair(s.width, s.height, max_disp=max_disp, seed=seed, dot_levels=64)
        return pair.left, pair.right

    def clean_send(self, s: FrameSettings | None = None, label: str = "clean") -> Send:
        s = s or self.settings()
        left, right = self.image(s)
        return Send(s, frame_beats(left, right), label)

    def gap(self) -> Idle | None:
        """Between frames: none (back to back), below or above the flush wait."""
        r, fw = self.rng, self.t.flush_wait
        pick = r.random()
        if pick < 0.4:
            return None
        if pick < 0.7:
            return Idle(r.randrange(1, fw))
        return Idle(r.randrange(fw + 1, fw + 3 * self.t.max_width))

    def stalls(self) -> Stalls:
        r = self.rng
        return Stalls(r.choice([0.0, 0.0, 0.1, 0.3, 0.7]), r.choice(["none", "random", "heavy", "long"]),
                      r.randrange(1 << 30))

    # episodes
    def draw(self) -> Episode:
        """The next episode. A seed's first is a reset aimed at one state of the input controller, in turn
        by seed (any seven consecutive seeds reach all seven); the others are drawn by KINDS' weights."""
        first = self.drawn == 0
        self.drawn += 1
        kind = "reset" if first else self.rng.choices(list(self.KINDS), weights=list(self.KINDS.values()))[0]
        ep = Episode(kind, [self.stalls()])
        if first:
            self._ep_reset(ep.steps, self.RESET_TARGETS[self.seed % len(self.RESET_TARGETS)])
        else:
            getattr(self, f"_ep_{kind}")(ep.steps)
        ep.steps.append(Drain())
        return ep

    def _then_clean(self, steps: list[Step], n: int = 1) -> None:
        for _ in range(n):
            g = self.gap()
            if g:
                steps.append(g)
            steps.append(self.clean_send())

    def _ep_clean(self, steps: list[Step]) -> None:
        r = self.rng
        first = self.settings()
        steps.append(self.clean_send(first))
        for _ in range(r.randrange(0, 3)):
            g = self.gap()
            if g:
                steps.append(g)
            same = r.random() < 0.5     # the same width merges with the frame before
            steps.append(self.clean_send(self.settings(width=first.width if same else None)))

    def row(self, height: int, last: bool = True) -> int:
        """A fault's row: the first, one in the middle or (when last) the last, a third of the time each."""
        r = self.rng
        top = height - 1 if last else height - 2
        return r.choice([0, r.randrange(1, max(2, top)) if top > 1 else 0, top])

    def short_send(self, keep: int | None = None) -> Send:
        s = self.settings()
        left, right = self.image(s)
        lines = lines_of(frame_beats(left, right), s.width)
        row = self.row(s.height)
        keep = keep or self.rng.randrange(1, s.width)
        lines[row] = lines[row][:keep]
        b = lines[row][-1]
        lines[row][-1] = InBeat(b.left, b.right, b.user, True)
        return Send(s, flat(lines), f"short line {row} of {keep} pixels")

    def _ep_short(self, steps: list[Step]) -> None:
        steps.append(self.short_send())
        self._then_clean(steps, self.rng.randrange(0, 2))

    def _ep_long(self, steps: list[Step]) -> None:
        s = self.settings()
        left, right = self.image(s)
        lines = lines_of(frame_beats(left, right), s.width)
        row = self.row(s.height, last=False)       # the last line's case is _ep_long_last
        extra = self.rng.randrange(1, 7)
        b = lines[row][-1]
        lines[row][-1] = InBeat(b.left, b.right, b.user, False)
        rest = junk(self.rng, extra, last_p=0.0)
        rest[-1] = InBeat(rest[-1].left, rest[-1].right, last=True)
        lines[row] += rest
        steps.append(Send(s, flat(lines), f"long line {row}, {extra} extra"))
        self._then_clean(steps, self.rng.randrange(0, 2))

    def _ep_long_last(self, steps: list[Step]) -> None:
        """The last line longer: its rest at once, after a gap (the frame flushes meanwhile), or never
        (the next frame's start instead of the tlast)."""
        r = self.rng
        s = self.settings()
        left, right = self.image(s)
        beats = frame_beats(left, right)
        b = beats[-1]
        beats[-1] = InBeat(b.left, b.right, b.user, False)
        how = r.choice(["at once", "after a gap", "none"])
        extra = r.randrange(1, 2 * self.t.flush_wait + 4)
        rest = junk(r, extra, last_p=0.0)
        rest[-1] = InBeat(rest[-1].left, rest[-1].right, last=True)
        if how == "at once":
            steps.append(Send(s, beats + rest, f"long last line, {extra} extra at once"))
        elif how == "after a gap":
            steps.append(Send(s, beats, "long last line"))
            steps.append(Idle(r.choice([r.randrange(1, self.t.flush_wait + 2), self.t.flush_wait + 3 * s.width + 40])))
            steps.append(Send(s, rest, f"its rest, {extra} beats"))
        else:
            steps.append(Send(s, beats, "last line without tlast"))
        self._then_clean(steps)

    def cut_send(self) -> Send:
        s = self.settings()
        left, right = self.image(s)
        row = self.row(s.height)
        cut = max(1, row * s.width + self.rng.randrange(s.width))
        return Send(s, frame_beats(left, right)[:cut], f"frame cut after {cut} beats")

    def _ep_sof(self, steps: list[Step]) -> None:
        steps.append(self.cut_send())
        if self.rng.random() < 0.3:
            steps.append(Idle(self.rng.randrange(1, 3 * self.t.flush_wait)))
        steps.append(self.clean_send(label="clean, its start inside the frame before"))

    def _ep_orphan(self, steps: list[Step]) -> None:
        r = self.rng
        if r.random() < 0.5:
            steps.append(self.clean_send())
            g = self.gap()
            if g:
                steps.append(g)
        s = self.settings()
        steps.append(Send(s, junk(r, r.randrange(1, 30)), "pixels outside a frame"))
        steps.append(self.clean_send(s))

    def bad_send(self) -> Send:
        r, t = self.rng, self.t
        good = self.settings()
        bad_kind = r.choice(["wide", "narrow", "low", "cap0"] + (["min_disp"] if t.min_disp_max < 255 else [])
                            + (["min_disp_low"] if t.min_disp_min > -255 else [])
                            + ([] if t.lr_check else ["lr_on"]))
        if bad_kind == "wide":
            bad = FrameSettings(r.randrange(t.max_width + 1, min(1 << t.dim_w, t.max_width + 40)), good.height)
        elif bad_kind == "narrow":
            bad = FrameSettings(r.randrange(0, t.min_dim), good.height)
        elif bad_kind == "low":
            bad = FrameSettings(good.width, r.randrange(0, t.min_dim))
        elif bad_kind == "cap0":
            bad = FrameSettings(good.width, good.height, cap=0)
        elif bad_kind == "lr_on":
            bad = replace(good, lr_max_diff=r.randrange(0, 256))
        elif bad_kind == "min_disp_low":    # below the range (the port holds -256 .. 255)
            bad = replace(good, min_disp=r.randrange(-256, t.min_disp_min))
        else:
            bad = replace(good, min_disp=r.randrange(t.min_disp_max + 1, 256))
        bw, bh = max(1, min(bad.width, t.max_width + 40)), max(1, min(bad.height, 12))
        data = np.random.default_rng(r.randrange(1 << 30)).integers(0, 256, (2, bh, bw), dtype=np.uint8)
        return Send(bad, frame_beats(data[0], data[1]), f"configuration out of range ({bad_kind})")

    def _ep_cfg(self, steps: list[Step]) -> None:
        steps.append(self.bad_send())
        if self.rng.random() < 0.7:      # else the episode ends in the dropped frame (busy must be low there)
            self._then_clean(steps)

    def _ep_tallest(self, steps: list[Step]) -> None:
        """The tallest frame the size inputs allow (2^DIM_W - 1 rows), at the smallest width."""
        s = self.settings(width=self.t.min_dim, height=(1 << self.t.dim_w) - 1)
        steps.append(self.clean_send(s, label="the tallest frame"))

    def _ep_reset(self, steps: list[Step], target: str | None = None) -> None:
        """A reset aimed at one state of the input controller: while a frame is taken in (RUN), a short line
        is padded (PADL), a frame cut by a start is padded (PADF), a bad frame is dropped (DROP), in the
        wait for a next frame (END), in the flush (FLUSH), or idle after it (IDLE)."""
        r, fw = self.rng, self.t.flush_wait
        if r.random() < 0.4:
            steps.append(self.clean_send())
        target = target or r.choice(self.RESET_TARGETS)
        hold = r.choice([1, 1, 2, r.randrange(3, 10)])
        if target == "PADL":        # a frame up to a short line of one pixel; reset while it is padded
            st = self.settings()
            lines = lines_of(frame_beats(*self.image(st)), st.width)
            row = r.randrange(st.height)
            b = lines[row][0]
            send = Send(st, flat(lines[:row]) + [InBeat(b.left, b.right, b.user, True)],
                        f"frame up to its short line {row} of 1 pixel")
            step = ResetDuring(send, r.randrange(0, max(1, st.width // 2)), hold, at_end=True)
        elif target == "PADF":      # the start of the next frame pads this one out: reset meanwhile
            cut = self.cut_send()
            steps.append(cut)
            steps.append(Stalls(0.0, "none", r.randrange(1 << 30)))   # the start is offered at once
            step = ResetDuring(self.clean_send(label="a frame start inside the frame before"), r.randrange(2, 5),
                               hold)
        elif target == "DROP":
            send = self.bad_send()
            step = ResetDuring(send, r.randrange(1, len(send.beats) + 1), hold)
        elif target == "RUN":
            send = self.clean_send(label="frame cut by a reset")
            step = ResetDuring(send, r.randrange(0, len(send.beats)), hold)
        else:
            send = self.clean_send(label="frame, then a reset")
            w = send.settings.width
            after = {"END": r.randrange(0, fw), "FLUSH": fw + 3 + r.randrange(0, w),
                     "IDLE": fw + 3 * w + 200}[target]
            step = ResetDuring(send, after, hold, at_end=True)
        steps.append(step)
        self._then_clean(steps, r.randrange(0, 2))

    def _ep_err_clear(self, steps: list[Step]) -> None:
        getattr(self, f"_ep_{self.rng.choice(['short', 'orphan', 'sof'])}")(steps)
        steps.append(Drain())
        steps.append(ErrClear())
        self._then_clean(steps)


def back_to_back(target: FuzzTarget, seed: int, frames: int) -> list[Step]:
    """One run of clean frames of random sizes and settings with random stalls, no idle between them."""
    d = EpisodeDrawer(target, seed)
    steps: list[Step] = []
    for i in range(frames):
        if i % 20 == 0:
            steps.append(d.stalls())
        steps.append(d.clean_send(label=f"back-to-back frame {i}"))
    steps.append(Drain())
    return steps


# ---- shrinking


async def shrink(steps: list[Step], fails: Callable[[list[Step]], Awaitable[bool]], budget: int = 60,
                 log: Callable[[str], None] = print) -> list[int]:
    """The indices of a short sub-list of ``steps`` that still fails (delta debugging, ddmin), within
    ``budget`` replays. ``fails`` replays a sub-list from reset and says whether it still fails."""
    keep = list(range(len(steps)))
    n = 2
    tries = 0
    while len(keep) >= 2 and tries < budget:
        chunk = max(1, len(keep) // n)
        reduced = False
        for start in range(0, len(keep), chunk):
            candidate = keep[:start] + keep[start + chunk:]
            if not candidate:
                continue
            tries += 1
            if await fails([steps[i] for i in candidate]):
                log(f"shrink: {len(keep)} -> {len(candidate)} steps")
                keep = candidate
                n = max(n - 1, 2)
                reduced = True
                break
            if tries >= budget:
                break
        if not reduced:
            if chunk == 1:
                break
            n = min(len(keep), 2 * n)
    return keep
