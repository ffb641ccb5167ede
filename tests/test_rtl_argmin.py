"""The argmin tree alone (winner, neighbours, far minimum for the uniqueness test) against brute force,
for tree sizes with and without pass-through nodes, on both simulators."""
from __future__ import annotations

import pytest

from tb import runner

from .rtl_helpers import need_sim, unit_cases

SIZES = [{"N": 1, "W": 4, "IW": 1}, {"N": 2, "W": 4, "IW": 1}, {"N": 3, "W": 4, "IW": 2},
         {"N": 5, "W": 5, "IW": 3}, {"N": 7, "W": 6, "IW": 3}, {"N": 16, "W": 8, "IW": 4},
         {"N": 64, "W": 14, "IW": 6},
         # the enable as copies, the nodes above the groups with their own (NEN = 2 * ceil(N / LG)),
         # with pass-through nodes above the groups
         {"N": 22, "W": 6, "IW": 5, "LG": 2, "NEN": 22},
         # the nodes above the groups registered twice (HOP): configuration A's tree, and the one above
         {"N": 64, "W": 14, "IW": 6, "LG": 8, "NEN": 16, "HOP": 1},
         {"N": 22, "W": 6, "IW": 5, "LG": 2, "NEN": 22, "HOP": 1},
         # without the far minimum (FAR = 0, the core's tree: sbm_uniq tests uniqueness): B's tree, and
         # one with pass-through nodes
         {"N": 128, "W": 14, "IW": 7, "LG": 8, "NEN": 32, "HOP": 1, "FAR": 0},
         {"N": 22, "W": 6, "IW": 5, "LG": 2, "NEN": 22, "HOP": 1, "FAR": 0},
         # the first level in two clocks (SPLIT): the core's tree for B, one with the far minimum and
         # pass-through nodes, one of a single input
         {"N": 128, "W": 14, "IW": 7, "LG": 8, "NEN": 32, "HOP": 1, "FAR": 0, "SPLIT": 1},
         {"N": 22, "W": 6, "IW": 5, "LG": 2, "NEN": 22, "HOP": 1, "SPLIT": 1},
         {"N": 1, "W": 4, "IW": 1, "SPLIT": 1}]


def size_id(size: dict) -> str:
    return (f"n{size['N']}-w{size['W']}" + (f"-en{size['NEN']}" if "NEN" in size else "")
            + ("-hop" if size.get("HOP") else "") + ("-nofar" if size.get("FAR") == 0 else "")
            + ("-split" if size.get("SPLIT") else ""))


# every size under Icarus; under Verilator in the full tier: the trees the core builds (configuration A's and
# B's, SPLIT) are simulated inside the core under Verilator by make test's reference-configuration tests
@pytest.mark.parametrize("sim,size", unit_cases(SIZES, [size_id(s) for s in SIZES], set()))
def test_argmin(sim, size, tmp_path):
    need_sim(sim)
    run = runner.run(sim, size, "tb.benches.argmin", {}, test_dir=tmp_path, quick=True,
                     toplevel="sbm_argmin", sources=[runner.RTL_DIR / "sbm_argmin.v", runner.RTL_DIR / "sbm_delay.v"])
    assert run.passed, f"argmin tests failed; log and results.xml in {tmp_path}"
