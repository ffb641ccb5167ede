"""sbm_prefilter_norm alone against the model's normalized prefilter, with random stalls: frames with their
flush rows and merged frames, the smallest, OpenCV's default and the largest size (tb/benches/prefilter_norm.py),
on both simulators."""
from __future__ import annotations

import pytest

from tb import runner

from .rtl_helpers import need_sim, unit_cases, unit_seed

SIZES = [{"MAX_WIDTH": 40, "XW": 6, "SIZE": s} for s in (5, 9, 21)]


@pytest.mark.parametrize("sim,params", unit_cases(SIZES, [f"size{p['SIZE']}" for p in SIZES], {1}))
def test_prefilter_norm(sim, params, tmp_path):
    need_sim(sim)
    seed = unit_seed()
    sources = [runner.RTL_DIR / f for f in ("sbm_prefilter_norm.v", "sbm_adder_tree.v", "sbm_const_mul.v", "sbm_delay.v", "sbm_sdp_ram.v")]
    run = runner.run(sim, params, "tb.benches.prefilter_norm", {"SBM_SEED": str(seed)}, test_dir=tmp_path, quick=True,
                     toplevel="sbm_prefilter_norm", sources=sources)
    assert run.passed, f"sbm_prefilter_norm tests failed (SBM_SEED={seed}); log and results.xml in {tmp_path}"
