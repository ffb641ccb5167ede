"""The constant divider alone (sbm_div_const, the uniqueness threshold's floor(x / 100)): exhaustive for
small widths, random and corner cases at the core's widths and above, random stalls, on both simulators."""
from __future__ import annotations

import pytest

from tb import runner

from .rtl_helpers import need_sim, unit_cases

# XW 22: the core at SW = 14 (configuration A: block 9, a prefilter); 25: SW = 17, where the multiplier's
# digits no longer fit one adder per group; DIV 7 and 96: other odd parts and powers of two
CASES = [{"XW": 16, "QW": 10, "DIV": 100}, {"XW": 22, "QW": 16, "DIV": 100}, {"XW": 25, "QW": 19, "DIV": 100},
         {"XW": 13, "QW": 11, "DIV": 7}, {"XW": 20, "QW": 14, "DIV": 96}]


@pytest.mark.parametrize("sim,params", unit_cases(CASES, [f"x{c['XW']}-q{c['QW']}-d{c['DIV']}" for c in CASES], {1}))
def test_div_const(sim, params, tmp_path):
    need_sim(sim)
    run = runner.run(sim, params, "tb.benches.div_const", {}, test_dir=tmp_path, quick=True,
                     toplevel="sbm_div_const", sources=[runner.RTL_DIR / "sbm_div_const.v"])
    assert run.passed, f"constant divider tests failed; log and results.xml in {tmp_path}"
