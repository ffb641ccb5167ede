"""Pause generators: infinite iterators of booleans, True = hold this cycle (idle on a source, tready low
on a sink). Every random generator is seeded; the seed is logged by the test that uses it."""
from __future__ import annotations

import itertools
import random
from collections.abc import Iterator

PauseGen = Iterator[bool]


def never() -> PauseGen:
    return itertools.repeat(False)


def random_pauses(probability: float, seed: int) -> PauseGen:
    """Each cycle paused with the given probability, independently."""
    rng = random.Random(seed)
    while True:
        yield rng.random() < probability


def bursts(on: int, off: int) -> PauseGen:
    """``on`` cycles running, then ``off`` cycles paused, repeated."""
    return itertools.cycle([False] * on + [True] * off)


def make(kind: str, seed: int) -> PauseGen:
    """By name: none, random (30 %), heavy (70 %), bursts."""
    if kind == "none":
        return never()
    if kind == "random":
        return random_pauses(0.3, seed)
    if kind == "heavy":
        return random_pauses(0.7, seed)
    if kind == "bursts":
        return bursts(37, 11)
    raise ValueError(f"unknown pause kind {kind!r}")
