"""The uniqueness test alone (sbm_uniq: some input two or more indices from the winner at or below the
threshold) against brute force, for sizes with a partial last group, on both simulators."""
from __future__ import annotations

import pytest

from tb import runner

from .rtl_helpers import need_sim, unit_cases

SIZES = [{"N": 1, "W": 4, "TW": 6, "IW": 1}, {"N": 5, "W": 5, "TW": 7, "IW": 3, "LG": 2},
         {"N": 22, "W": 6, "TW": 8, "IW": 5, "LG": 8},
         {"N": 128, "W": 14, "TW": 16, "IW": 7, "LG": 8},
         # the threshold as copies (NT): configuration B's (4 copies for 16 groups), 3 for 3 groups
         {"N": 128, "W": 14, "TW": 16, "IW": 7, "LG": 8, "NT": 4},
         {"N": 22, "W": 6, "TW": 8, "IW": 5, "LG": 8, "NT": 3}]


# every size under Icarus; under Verilator in the full tier: configuration B's (NT = 4) is simulated inside
# the core under Verilator by make test's reference-configuration test B
@pytest.mark.parametrize("sim,size", unit_cases(
    SIZES, [f"n{s['N']}-w{s['W']}" + (f"-nt{s['NT']}" if "NT" in s else "") for s in SIZES], set()))
def test_uniq(sim, size, tmp_path):
    need_sim(sim)
    run = runner.run(sim, size, "tb.benches.uniq", {}, test_dir=tmp_path, quick=True,
                     toplevel="sbm_uniq", sources=[runner.RTL_DIR / "sbm_uniq.v"])
    assert run.passed, f"uniqueness tests failed; log and results.xml in {tmp_path}"
