"""cocotb tests of sbm_divider against exact integer division, with random stalls (en low).

Widths come from the HDL parameters, passed in SBM_PARAMS (JSON: NW, DW, QW; tb/runner.py sets it from the build's parameters)."""
from __future__ import annotations

import itertools
import json
import os
import random

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import RisingEdge

P = json.loads(os.environ.get("SBM_PARAMS", '{"NW": 8, "DW": 4, "QW": 4, "TW": 20}'))
NW, DW, QW, TW = P["NW"], P["DW"], P["QW"], P["TW"]


def expected(num: int, den: int) -> int:
    if den == 0:
        return (1 << QW) - 1
    return min(num // den, (1 << QW) - 1)


async def check(dut, pairs: list[tuple[int, int]], stall: float, seed: int) -> None:
    dut._log.info("seed=%d stall=%.2f operands=%d", seed, stall, len(pairs))
    rng = random.Random(seed)
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    edge = RisingEdge(dut.clk)
    dut.en.value = 1
    dut.num.value = 0
    dut.den.value = 0
    dut.tag_in.value = 0
    for _ in range(QW + 2):          # fill the pipeline with known (tag 0) items
        await edge
    got = 0
    i = 0
    errors: list[str] = []
    limit = 10 * len(pairs) + 100 * (QW + 2)
    for _ in range(limit):
        en = rng.random() >= stall
        dut.en.value = int(en)
        if en:
            if i < len(pairs):
                dut.num.value, dut.den.value = pairs[i]
                dut.tag_in.value = (i << 1) | 1
                i += 1
            else:
                dut.tag_in.value = 0
        await edge
        if en:
            tag = int(dut.tag_out.value)
            if tag & 1:
                k = tag >> 1
                q = int(dut.quo.value)
                n, d = pairs[k]
                if q != expected(n, d) and len(errors) < 10:
                    errors.append(f"{n} / {d}: got {q}, expected {expected(n, d)}")
                got += 1
        if got == len(pairs):
            break
    assert not errors, "\n".join(errors)
    assert got == len(pairs), f"{got} of {len(pairs)} quotients came out"


@cocotb.test()
async def exhaustive_or_random(dut):
    """Every operand pair when the widths are small, else 20 000 random pairs; 30 % stalls."""
    if NW + DW <= 14:
        pairs = list(itertools.product(range(1 << NW), range(1 << DW)))
    else:
        rng = random.Random(11)
        pairs = [(rng.getrandbits(NW), rng.getrandbits(DW)) for _ in range(20000)]
    await check(dut, pairs, 0.3, seed=12)


@cocotb.test()
async def corner_cases(dut):
    top_n, top_d = (1 << NW) - 1, (1 << DW) - 1
    vals_n = [0, 1, 2, 3, top_n, top_n - 1, 1 << (NW - 1), (1 << QW) - 1, 1 << QW]
    vals_d = [0, 1, 2, 3, top_d, top_d - 1, 1 << (DW - 1)]
    pairs = [(n & top_n, d) for n in vals_n for d in vals_d]
    pairs += [(d - 1, d) for d in vals_d if d > 0]                      # divisor > dividend
    pairs += [(d * ((1 << QW) - 1), d) for d in vals_d if d * ((1 << QW) - 1) <= top_n]   # largest quotient
    pairs += [(d << QW, d) for d in vals_d if 0 < (d << QW) <= top_n]   # just saturating
    await check(dut, pairs, 0.5, seed=13)
