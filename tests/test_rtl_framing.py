"""Framing faults (short / long lines, start of frame inside a frame, orphan pixels, configuration out of
range) on both simulators: defined behaviour, right-sized output frames, clean frames after them exact."""
from __future__ import annotations

import pytest

from tb import runner

from .rtl_helpers import SIMS, need_sim


@pytest.mark.parametrize("sim", SIMS)
@pytest.mark.parametrize("prefilter,incremental", [(1, 0), (0, 0), (1, 1), (0, 1)],
                         ids=["xsobel", "none", "xsobel-incremental", "none-incremental"])
def test_framing_faults(sim, prefilter, incremental, tmp_path):
    """Also with the incremental cost, whose column sums live across rows and frames: a padded, cut or
    abandoned frame must leave no trace in the next one."""
    need_sim(sim)
    params = {"MAX_WIDTH": 64, "NDISP": 16, "BLOCK": 5, "PREFILTER": prefilter, "SUBPIXEL": 1,
              "INCREMENTAL": incremental}
    run = runner.run(sim, params, "tb.benches.framing", {}, test_dir=tmp_path, quick=True)
    assert run.passed, f"framing tests failed; log and results.xml in {tmp_path}"
