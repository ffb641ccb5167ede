"""The protocol fuzzer (tb/benches/fuzz.py) on fixed seeds: random clean and faulty frames, resets,
err_clear pulses, gaps and stalls, every output frame checked against the framing and image models, and
status_err and busy after every episode. make soak runs as many seeds as asked."""
from __future__ import annotations

import json

import pytest

from cli.soak import fuzz_params
from models.framing import ERR_CFG, ERR_LONG, ERR_ORPHAN, ERR_SHORT, ERR_SOF
from tb import runner

from .rtl_helpers import need_sim

ALL_FLAGS = ERR_CFG | ERR_SHORT | ERR_LONG | ERR_SOF | ERR_ORPHAN

# (simulator, prefilter, incremental, seeds, episodes per seed[, left-right check]); the builds are the
# framing tests' own
CASES = [
    pytest.param("verilator", "xsobel", 1, "1-5", 10, marks=pytest.mark.verilator, id="xsobel-incremental-verilator"),
    pytest.param("verilator", "none", 0, "101-104", 10, marks=pytest.mark.verilator, id="none-verilator"),
    pytest.param("icarus", "none", 1, "201-202", 4, marks=pytest.mark.icarus, id="none-incremental-icarus"),
    pytest.param("verilator", "normalized", 1, "401-405", 10, marks=pytest.mark.verilator,
                 id="normalized-incremental-verilator"),
    pytest.param("icarus", "xsobel", 1, "301-305", 10, marks=[pytest.mark.icarus, pytest.mark.full],
                 id="xsobel-incremental-icarus"),
    pytest.param("verilator", "xsobel", 1, "501-504", 10, 1, marks=pytest.mark.verilator,
                 id="xsobel-lr-check-verilator"),
    pytest.param("icarus", "none", 1, "601-602", 4, 1, marks=pytest.mark.icarus, id="none-lr-check-icarus"),
    pytest.param("verilator", "normalized", 1, "701-702", 10, 1, marks=pytest.mark.verilator,
                 id="normalized-lr-check-verilator"),
]


@pytest.mark.parametrize("sim,prefilter,incremental,seeds,episodes,lr_check",
                         [c if len(c.values) == 6 else pytest.param(*c.values, 0, marks=c.marks, id=c.id)
                          for c in CASES])
def test_fuzz_seeds(sim, prefilter, incremental, seeds, episodes, lr_check, tmp_path):
    need_sim(sim)
    report_path = tmp_path / "report.json"
    print(f"fuzz seeds={seeds} episodes={episodes} (reproduce: make soak SIM={sim} SEEDS={seeds} EPISODES={episodes})")
    run = runner.run(sim, fuzz_params(prefilter, incremental, lr_check), "tb.benches.fuzz",
                     {"SBM_FUZZ_SEEDS": seeds, "SBM_FUZZ_EPISODES": str(episodes),
                      "SBM_FUZZ_REPORT": str(report_path)}, test_dir=tmp_path, quick=True)
    assert report_path.exists(), f"no fuzz report; log in {tmp_path}"
    report = json.loads(report_path.read_text())
    for f in report["failures"]:
        print(f"seed {f['seed']}: {f['message']}\n  " + "\n  ".join(f["shrunk"]) + f"\n  {f['reproduce']}")
    assert run.passed and not report["failures"], f"fuzz failures; log in {tmp_path}"
    s = report["stats"]
    assert s["frames"] > 0 and s["output_beats"] > 0
    if len(report["seeds"]) * episodes >= 50:      # enough episodes to reach every fault class
        assert s["flags_seen"] == ALL_FLAGS and s["resets"] > 0 and s["faulted_frames"] > 0
