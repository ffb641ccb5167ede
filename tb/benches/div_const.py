"""cocotb tests of sbm_div_const against exact integer division, with random stalls (en low).

Widths come from the HDL parameters, passed in SBM_PARAMS (JSON: XW, QW, DIV; tb/runner.py sets it from the
build's parameters)."""
from __future__ import annotations

import json
import os
import random

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import RisingEdge

P = json.loads(os.environ.get("SBM_PARAMS", '{"XW": 14, "QW": 8, "DIV": 100}'))
XW, QW, DIV = P["XW"], P["QW"], P["DIV"]
LATENCY = 3


def expected(x: int) -> int:
    return (x // DIV) & ((1 << QW) - 1)


async def check(dut, xs: list[int], stall: float, seed: int) -> None:
    """Present xs one per enabled clock (stall: the chance of a clock with en low); compare each quotient
    LATENCY enabled clocks later."""
    dut._log.info("seed=%d stall=%.2f operands=%d", seed, stall, len(xs))
    rng = random.Random(seed)
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    edge = RisingEdge(dut.clk)
    dut.en.value = 0
    dut.x.value = 0
    await edge
    sent: list[int] = []          # the operands presented on enabled clocks, in order
    checked = 0
    errors: list[str] = []
    i = 0
    while checked < len(xs):
        en = rng.random() >= stall
        dut.en.value = int(en)
        if en:
            x = xs[i] if i < len(xs) else 0
            dut.x.value = x
            sent.append(x)
            i += 1
        await edge
        if en and len(sent) > LATENCY:
            # q now shows the operand presented LATENCY enabled clocks before this one
            x = sent[-1 - LATENCY]
            got = int(dut.q.value)
            if got != expected(x) and len(errors) < 10:
                errors.append(f"floor({x} / {DIV}): got {got}, expected {expected(x)}")
            checked += 1
    assert not errors, "\n".join(errors)


@cocotb.test()
async def exhaustive_or_random(dut):
    """Every dividend when XW <= 16, else 20 000 random ones; 30 % stalls."""
    if XW <= 16:
        xs = list(range(1 << XW))
    else:
        rng = random.Random(21)
        xs = [rng.getrandbits(XW) for _ in range(20000)]
    await check(dut, xs, 0.3, seed=22)


@cocotb.test()
async def corner_cases(dut):
    """The ends of the range and each side of the multiples of DIV near them, where a quotient steps."""
    top = (1 << XW) - 1
    xs = [0, 1, DIV - 1, DIV, DIV + 1, top, top - 1, 1 << (XW - 1)]
    for k in (top // DIV, top // DIV - 1, (1 << (XW - 1)) // DIV, 1, 2):
        xs += [k * DIV - 1, k * DIV, k * DIV + DIV - 1]
    await check(dut, [x for x in xs if 0 <= x <= top], 0.5, seed=23)
