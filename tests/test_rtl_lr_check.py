"""The left-right check alone (sbm_lr_check: OpenCV's two passes over the winning costs) against the model's
lr_check, centre for centre, with random stalls: the smallest NDISP, partial and whole groups of final slots,
configuration A's 64 (tb/benches/lr_check.py), on both simulators."""
from __future__ import annotations

import pytest

from tb import runner

from .rtl_helpers import need_sim, unit_cases, unit_seed

SIZES = [{"NDISP": n, "IW": max(1, (n - 1).bit_length())} for n in (2, 5, 16, 21, 64)]


@pytest.mark.parametrize("sim,params", unit_cases(SIZES, [f"nd{p['NDISP']}" for p in SIZES], {3}))
def test_lr_check(sim, params, tmp_path):
    need_sim(sim)
    seed = unit_seed()
    sources = [runner.RTL_DIR / f for f in ("sbm_lr_check.v", "sbm_lut_delay.v", "sbm_delay.v")]
    run = runner.run(sim, params, "tb.benches.lr_check", {"SBM_SEED": str(seed)}, test_dir=tmp_path, quick=True,
                     toplevel="sbm_lr_check", sources=sources)
    assert run.passed, f"sbm_lr_check tests failed (SBM_SEED={seed}); log and results.xml in {tmp_path}"
