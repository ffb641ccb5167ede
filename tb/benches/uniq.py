"""cocotb tests of sbm_uniq (the uniqueness test after the winner is known) against brute force, with
random stalls (en low).

For every vector, winner index and threshold: fail = some input at least two indices from the winner is
<= the threshold. The index comes one enabled clock before the vector and the threshold, as in
sbm_decide. The threshold comes as NT copies, lane group g reading copy g * NT / NG; the random cases
give each copy its own value, so a lane reading the wrong copy is seen. N, W, TW, IW, LG, NT come from the
HDL parameters, passed in SBM_PARAMS (JSON; tb/runner.py sets it from the build's parameters)."""
from __future__ import annotations

import json
import os
import random
from collections import deque

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge

P = json.loads(os.environ.get("SBM_PARAMS", '{"N": 8, "W": 6, "TW": 8, "IW": 3}'))
N, W, TW = P["N"], P["W"], P["TW"]
LG, NT = P.get("LG", 8), P.get("NT", 1)
NG = (N + LG - 1) // LG
EN_ALL = (1 << (NG + 1)) - 1         # every copy of the enable
LAT = 4                              # from the vector and threshold to fail
SEED = int(os.environ.get("SBM_SEED", "5"))

Case = tuple[list[int], int, list[int]]    # vector, winner index, the threshold's NT copies


def copy_of(lane: int) -> int:
    """The threshold copy a lane reads (its group's)."""
    return (lane // LG) * NT // NG


def expected(case: Case) -> int:
    """The specification, by brute force."""
    v, best, thr = case
    return int(any(x <= thr[copy_of(i)] for i, x in enumerate(v) if abs(i - best) >= 2))


def pack(v: list[int]) -> int:
    return sum(x << (i * W) for i, x in enumerate(v))


def cases(rng: random.Random, count: int) -> list[Case]:
    """For every index as the winner: one value at, just above and just below the threshold at each
    distance up to 3 from it (the neighbours are exempt, distance 2 is not), at both ends and at one
    random index, the other lanes at the top value and the other threshold copies below it; then random
    vectors and thresholds, some beyond the values' range."""
    top = (1 << W) - 1
    out: list[Case] = []
    for best in range(N):
        near = {k for k in range(best - 3, best + 4) if 0 <= k < N}
        for k in sorted(near | {0, N - 1, rng.randrange(N)}):
            for delta in (-1, 0, 1):
                thr = rng.randint(1, top - 1)
                v = [top] * N
                v[k] = thr + delta
                # the other copies below every other lane's value: only lane k's copy decides
                thrs = [rng.randint(0, top - 1) for _ in range(NT)]
                thrs[copy_of(k)] = thr
                out.append((v, best, thrs))
    while len(out) < count:
        v = [rng.randint(0, rng.choice([3, top])) for _ in range(N)]
        out.append((v, rng.randrange(N), [rng.randint(0, min((1 << TW) - 1, 2 * top)) for _ in range(NT)]))
    return out


@cocotb.test()
async def random_cases_with_stalls(dut):
    """Every result against the brute-force model; 30 % of the clocks stalled."""
    rng = random.Random(SEED)
    dut._log.info("seed=%d N=%d W=%d TW=%d NT=%d (rerun: SBM_SEED=%d)", SEED, N, W, TW, NT, SEED)
    todo = cases(rng, 3000 + 30 * N)
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    edge = FallingEdge(dut.clk)      # inputs change and outputs are read between rising edges
    dut.en.value = 0
    dut["in"].value = 0
    dut.thr.value = 0
    await edge
    dut.en.value = EN_ALL            # one enabled clock ahead: the first case's winner into U0
    dut.idx.value = todo[0][1]
    await edge
    pending: deque[Case] = deque()
    errors: list[str] = []
    checked = i = 0
    while checked < len(todo):
        en = rng.random() >= 0.3
        dut.en.value = EN_ALL if en else 0
        if en:
            case = todo[i] if i < len(todo) else ([0] * N, 0, [0] * NT)
            dut["in"].value = pack(case[0])
            dut.thr.value = sum(t << (c * TW) for c, t in enumerate(case[2]))
            nxt = todo[i + 1] if i + 1 < len(todo) else case
            dut.idx.value = nxt[1]            # one enabled clock ahead
            pending.append(case)
            i += 1
        await edge
        if en and len(pending) == LAT:
            case = pending.popleft()
            got, want = int(dut.fail.value), expected(case)
            if got != want and len(errors) < 10:
                errors.append(f"in={case[0]} idx={case[1]} thr={case[2]}: got fail={got}, expected {want}")
            checked += 1
    assert not errors, "\n".join(errors)
    dut._log.info("%d cases checked", checked)
