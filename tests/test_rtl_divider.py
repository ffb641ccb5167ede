"""The pipelined divider alone: exhaustive for a small width set, random and corner cases at the depth
stage's widths, random stalls, on both simulators."""
from __future__ import annotations

import pytest

from tb import runner

from .rtl_helpers import need_sim, unit_cases

WIDTHS = [{"NW": 8, "DW": 4, "QW": 4, "TW": 20}, {"NW": 7, "DW": 6, "QW": 7, "TW": 20},
          {"NW": 30, "DW": 17, "QW": 16, "TW": 20}]


# under Verilator by default: the depth stage's widths
# every width under Icarus; under Verilator in the full tier: the core's own divider (n30-d17-q16) is in every
# core build of make test's Verilator tests
@pytest.mark.parametrize("sim,widths", unit_cases(WIDTHS, [f"n{w['NW']}-d{w['DW']}-q{w['QW']}" for w in WIDTHS], set()))
def test_divider(sim, widths, tmp_path):
    need_sim(sim)
    run = runner.run(sim, widths, "tb.benches.divider", {}, test_dir=tmp_path, quick=True,
                     toplevel="sbm_divider", sources=[runner.RTL_DIR / "sbm_divider.v"])
    assert run.passed, f"divider tests failed; log and results.xml in {tmp_path}"
