"""cocotb tests of sbm_argmin against a brute-force Python argmin, with random stalls (en low).

For every input vector: the minimum and its index (ties to the largest index), the winner's neighbours,
and the far minimum (smallest value at least two indices from the winner) used by the uniqueness test.
N, W, IW (and LG, NEN: the enable's copies, all driven alike; HOP; FAR; SPLIT) come from the HDL parameters, passed in
SBM_PARAMS (JSON; tb/runner.py sets it from the build's parameters)."""
from __future__ import annotations

import json
import os
import random
from collections import deque

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge

P = json.loads(os.environ.get("SBM_PARAMS", '{"N": 8, "W": 6, "IW": 3}'))
N, W = P["N"], P["W"]
EN_ALL = (1 << P.get("NEN", 1)) - 1    # every copy of the enable
LEVELS = 1 if N <= 2 else (N - 1).bit_length()
# HOP: the levels above the groups of LG inputs (2**l > LG) take one more clock each
# SPLIT: the first level takes two
LAT = (LEVELS + (max(0, LEVELS - (P.get("LG", 8).bit_length() - 1)) if P.get("HOP") else 0)
       + (1 if P.get("SPLIT") else 0))
SEED = int(os.environ.get("SBM_SEED", "5"))
FAR = P.get("FAR", 1) != 0      # FAR = 0: no far minimum (far_none always set)

Result = tuple[int, int, int, int, int | None]   # min, index, prev, next, far (None: no such input)


def expected(v: list[int]) -> Result:
    """The specification, by brute force."""
    m = min(v)
    best = max(i for i, x in enumerate(v) if x == m)
    prev = v[best - 1] if best > 0 else v[best]
    nxt = v[best + 1] if best < N - 1 else v[best]
    far = [x for i, x in enumerate(v) if abs(i - best) >= 2] if FAR else []
    return m, best, prev, nxt, (min(far) if far else None)


def pack(v: list[int]) -> int:
    return sum(x << (i * W) for i, x in enumerate(v))


def vectors(rng: random.Random, count: int) -> list[list[int]]:
    """Corner patterns (minimum at every index, ties everywhere, extremes), then random vectors with
    values from narrow ranges (many ties, near-minima next to the winner) and from the full range."""
    top = (1 << W) - 1
    out: list[list[int]] = [[0] * N, [top] * N, list(range(N)), list(range(N))[::-1]]
    for k in range(N):
        out.append([0 if i == k else top for i in range(N)])
        out.append([1 if i == k else (0 if i in (k - 1, k + 1) else top) for i in range(N)])
        out.append([5 if i == k else (6 if abs(i - k) == 1 else (5 if abs(i - k) == 2 else top))
                    for i in range(N)])
    while len(out) < count:
        hi = rng.choice([1, 3, 7, top])
        out.append([rng.randint(0, min(hi, top)) for _ in range(N)])
    return out


@cocotb.test()
async def random_vectors_with_stalls(dut):
    """Every output against the brute-force model; 30 % of the clocks stalled, the input random then."""
    rng = random.Random(SEED)
    dut._log.info("seed=%d N=%d W=%d latency=%d (rerun: SBM_SEED=%d)", SEED, N, W, LAT, SEED)
    vecs = vectors(rng, 3000 if N <= 32 else 1000)
    garbage = [pack([rng.randrange(1 << W) for _ in range(N)]) for _ in range(16)]
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    edge = FallingEdge(dut.clk)      # inputs change and outputs are read between rising edges
    dut.en.value = 0
    dut["in"].value = 0
    await edge
    pending: deque[list[int]] = deque()
    errors: list[str] = []
    checked = 0
    i = 0
    while checked < len(vecs):
        en = rng.random() >= 0.3
        dut.en.value = EN_ALL if en else 0
        if en:
            v = vecs[i] if i < len(vecs) else [0] * N
            dut["in"].value = pack(v)
            pending.append(v)
            i += 1
        else:
            # garbage while stalled: the tree must sample its input only when enabled
            dut["in"].value = rng.choice(garbage)
        await edge
        if en and len(pending) == LAT:
            v = pending.popleft()
            want = expected(v)
            far_none = int(dut.far_none.value)
            got = (int(dut.min_val.value), int(dut.min_idx.value), int(dut.min_prev.value),
                   int(dut.min_next.value), None if far_none else int(dut.far_min.value))
            if got != want and len(errors) < 10:
                errors.append(f"in={v}: got (min, idx, prev, next, far) {got}, expected {want}")
            checked += 1
    assert not errors, "\n".join(errors)
    dut._log.info("%d vectors checked", checked)
