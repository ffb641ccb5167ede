"""The framing model (models/framing.py) on hand-built beat sequences: each expectation is written from the
README's framing table, not from the model's output; and the fuzzer's shrinker (tb/fuzz.py)."""
from __future__ import annotations

import asyncio
import random

import numpy as np
import pytest

from models.framing import (
    ERR_CFG,
    ERR_LONG,
    ERR_ORPHAN,
    ERR_SHORT,
    ERR_SOF,
    CoreLimits,
    FrameSettings,
    FramingModel,
    InBeat,
    err_text,
)
from tb.fuzz import EpisodeDrawer, FuzzTarget, Send, shrink

LIM = CoreLimits(block=5, max_width=16)
S = FrameSettings(6, 6)


def frame(w: int = 6, h: int = 6, base: int = 1) -> list[list[InBeat]]:
    """Lines of beats; pixel value base + raster index (mod 250), the right view its complement."""
    return [[InBeat((base + y * w + x) % 250, 255 - (base + y * w + x) % 250, user=(x == 0 and y == 0),
                    last=(x == w - 1)) for x in range(w)] for y in range(h)]


def values(lines) -> np.ndarray:
    return np.array([[b.left for b in line] for line in lines], dtype=np.uint8)


def run(beats, settings=S) -> FramingModel:
    m = FramingModel(LIM)
    for b in beats:
        m.feed(b, settings)
    return m


def flat(lines):
    return [b for line in lines for b in line]


def with_last(b: InBeat, last: bool) -> InBeat:
    return InBeat(b.left, b.right, b.user, last)


def test_clean_frame_is_taken_as_it_is():
    lines = frame()
    m = run(flat(lines))
    assert m.err == 0 and len(m.frames) == 1
    f = m.frames[0]
    assert f.complete and f.clean and not m.in_frame
    assert (f.left == values(lines)).all()
    assert (f.right == 255 - values(lines)).all()


def test_short_line_is_padded_with_zeros():
    lines = frame()
    lines[2] = lines[2][:3]
    lines[2][-1] = with_last(lines[2][-1], True)
    m = run(flat(lines))
    f = m.frames[0]
    assert m.err == ERR_SHORT and f.faults == ERR_SHORT and f.complete
    want = values(frame())
    want[2, 3:] = 0
    assert (f.left == want).all()


def test_long_line_rest_is_dropped_up_to_its_tlast():
    lines = frame()
    lines[1][-1] = with_last(lines[1][-1], False)
    lines[1] += [InBeat(200, 200), InBeat(201, 201, last=True)]
    m = run(flat(lines))
    assert m.err == ERR_LONG and m.frames[0].complete
    assert (m.frames[0].left == values(frame())).all()


def test_long_last_line_then_a_frame_start():
    a = frame()
    a[-1][-1] = with_last(a[-1][-1], False)
    m = run(flat(a) + flat(frame(base=50)))
    assert m.err == ERR_LONG and len(m.frames) == 2 and m.frames[1].clean
    assert (m.frames[1].left == values(frame(base=50))).all()


def test_long_last_line_rest_later_is_long_only_and_a_pixel_after_it_is_an_orphan():
    a = frame()
    a[-1][-1] = with_last(a[-1][-1], False)
    m = run(flat(a) + [InBeat(1, 1), InBeat(2, 2, last=True)])
    assert m.err == ERR_LONG
    m.feed(InBeat(3, 3), S)
    assert m.err == ERR_LONG | ERR_ORPHAN


def test_start_of_frame_inside_a_frame_pads_the_frame_out():
    cut = flat(frame())[:10]
    m = run(cut + flat(frame(base=80)))
    assert m.err == ERR_SOF and len(m.frames) == 2
    first = m.frames[0]
    assert first.complete and first.faults == ERR_SOF
    want = values(frame()).reshape(-1).copy()
    want[10:] = 0
    assert (first.left.reshape(-1) == want).all()
    assert m.frames[1].clean and (m.frames[1].left == values(frame(base=80))).all()


def test_pixels_before_a_frame_are_orphans():
    m = run([InBeat(1, 1), InBeat(2, 2, last=True)] + flat(frame()))
    assert m.err == ERR_ORPHAN and m.frames[0].clean


@pytest.mark.parametrize("bad", [FrameSettings(17, 6), FrameSettings(5, 6), FrameSettings(6, 5),
                                 FrameSettings(6, 6, cap=0)])
def test_configuration_out_of_range_drops_up_to_the_next_start(bad):
    m = FramingModel(LIM)
    for b in flat(frame(8, 3)):
        m.feed(b, bad)
    assert m.err == ERR_CFG and not m.frames       # the beats after the start are dropped, not orphans
    for b in flat(frame()):
        m.feed(b, S)
    assert m.err == ERR_CFG and len(m.frames) == 1 and m.frames[0].clean


def test_limits_at_their_edges():
    assert LIM.accepts(FrameSettings(6, 6)) and LIM.accepts(FrameSettings(16, 4000))
    assert not LIM.accepts(FrameSettings(5, 6)) and not LIM.accepts(FrameSettings(17, 6))
    assert not LIM.accepts(FrameSettings(6, 5)) and not LIM.accepts(FrameSettings(6, 6, cap=0))


def test_reset_cuts_the_frame_and_clears_the_flags():
    m = run([InBeat(9, 9)] + flat(frame())[:8])
    assert m.err == ERR_ORPHAN and m.in_frame
    m.reset()
    assert m.err == 0 and not m.in_frame and not m.frames[0].complete
    m.feed(InBeat(4, 4), S)
    assert m.err == ERR_ORPHAN


def test_err_clear():
    m = run([InBeat(9, 9)])
    m.err_clear()
    assert m.err == 0
    assert err_text(ERR_LONG | ERR_ORPHAN) == "long|orphan" and err_text(0) == "none"


def test_episodes_are_reproducible_from_their_seed():
    t = FuzzTarget(ndisp=16, block=5, max_width=64)
    a, b = EpisodeDrawer(t, 7), EpisodeDrawer(t, 7)
    for _ in range(20):
        ea, eb = a.draw(), b.draw()
        assert [str(s) for s in ea.steps] == [str(s) for s in eb.steps]
        for sa, sb in zip(ea.steps, eb.steps, strict=True):
            if isinstance(sa, Send):
                assert sa.beats == sb.beats


def test_shrink_finds_the_two_steps_that_fail_together():
    steps = list(range(40))

    async def fails(sub):
        return 13 in sub and 29 in sub

    keep = asyncio.run(shrink(steps, fails, budget=200, log=lambda s: None))
    assert [steps[i] for i in keep] == [13, 29]


def test_shrink_keeps_a_failure_within_its_budget():
    rng = random.Random(3)
    needed = set(rng.sample(range(60), 4))

    async def fails(sub):
        return needed <= set(sub)

    keep = asyncio.run(shrink(list(range(60)), fails, budget=15, log=lambda s: None))
    assert needed <= set(keep)     # whatever it could remove, the failing steps stay
