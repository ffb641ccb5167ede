"""Framing faults (short / long lines, start of frame inside a frame, orphan pixels, configuration out of
range) on both simulators: defined behaviour, right-sized output frames, clean frames after them exact."""
from __future__ import annotations

import pytest

from models.stereobm import BMConfig
from tb import runner

from .rtl_helpers import core_params, icarus_subset_cases, need_sim

# (prefilter, incremental) variants, all four under Verilator in make test; under Icarus (four-state, 70-150 s
# each) in the full tier: they repeat Verilator's run of the same variant, and make test's Icarus fuzz cases
# (tests/test_rtl_fuzz.py) send every one of these faults to an Icarus build
VARIANTS = {"xsobel": (1, 0), "none": (0, 0), "xsobel-incremental": (1, 1), "none-incremental": (0, 1)}
ICARUS_VARIANTS: set[str] = set()


@pytest.mark.parametrize("sim,prefilter,incremental", icarus_subset_cases(VARIANTS, ICARUS_VARIANTS))
def test_framing_faults(sim, prefilter, incremental, tmp_path):
    """Also with the incremental cost, whose column sums live across rows and frames: a padded, cut or
    abandoned frame must leave no trace in the next one. MAX_WIDTH 128 as in the core tests' builds (the
    framing logic reads MAX_WIDTH only as the widest accepted line; the out-of-range case sends MAX_WIDTH + 5),
    so these share their simulator builds."""
    need_sim(sim)
    params = core_params(BMConfig(ndisp=16, block=5, prefilter="xsobel" if prefilter else "none"),
                         incremental=bool(incremental))
    run = runner.run(sim, params, "tb.benches.framing", {}, test_dir=tmp_path, quick=True)
    assert run.passed, f"framing tests failed; log and results.xml in {tmp_path}"
