"""Helpers for the RTL tests: build a job from pairs and configurations, run it, return what came back."""
from __future__ import annotations

import os
import random
import shutil
from pathlib import Path

import pytest

from models.images import StereoPair
from models.stereobm import BMConfig, block_match
from tb import runner
from tb.job import DEFAULT_FB, FrameSpec, JobSettings, read_result, write_job
from tb.ports import nbands_default, prefilter_params

# jobs smaller than this are simulated on a quick (unoptimised) Verilator build: its build costs more than
# its simulation; so is every beat-mode job, whose pace Python sets (it drives and samples every clock)
QUICK_BUILD_BEATS = 60_000

SIMS = [pytest.param("icarus", marks=pytest.mark.icarus), pytest.param("verilator", marks=pytest.mark.verilator)]
# both simulators, the Icarus case in the full tier: for cases whose Icarus run repeats the Verilator one at
# many times its cost (the event-driven simulator pays for every adder on every clock)
SIMS_ICARUS_FULL = [pytest.param("icarus", marks=[pytest.mark.icarus, pytest.mark.full]),
                    pytest.param("verilator", marks=pytest.mark.verilator)]
# both simulators, the Verilator case in the full tier: for cases whose Verilator run is mostly a build of a
# configuration no other test of make test builds, and whose Icarus run checks the same
SIMS_VERILATOR_FULL = [pytest.param("icarus", marks=pytest.mark.icarus),
                       pytest.param("verilator", marks=[pytest.mark.verilator, pytest.mark.full])]


def icarus_subset_cases(cases: dict[str, tuple], icarus_default: set[str]) -> list:
    """pytest params of (sim, *case) for named cases: every case under Verilator in make test, under Icarus
    only those named in icarus_default, the others in the full tier (they repeat Verilator's run of the case
    on the other simulator at many times its cost)."""
    out = []
    for name, case in cases.items():
        for sim in ("icarus", "verilator"):
            marks = [getattr(pytest.mark, sim)]
            if sim == "icarus" and name not in icarus_default:
                marks.append(pytest.mark.full)
            out.append(pytest.param(sim, *case, marks=marks, id=f"{name}-{sim}"))
    return out


def unit_cases(cases: list, ids: list[str], verilator_default: set[int]) -> list:
    """pytest params of (sim, case) for a unit testbench: every case under Icarus, and under Verilator
    the cases whose index is in verilator_default; the other Verilator cases repeat an Icarus case on the
    other simulator and run in the full tier (--full)."""
    out = []
    for i, (case, name) in enumerate(zip(cases, ids, strict=True)):
        out.append(pytest.param("icarus", case, marks=pytest.mark.icarus, id=f"{name}-icarus"))
        marks = [pytest.mark.verilator] + ([] if i in verilator_default else [pytest.mark.full])
        out.append(pytest.param("verilator", case, marks=marks, id=f"{name}-verilator"))
    return out


def unit_seed() -> int:
    """A unit bench's seed: SBM_SEED from the environment (to rerun a failure), else a random one; printed."""
    seed = int(os.environ["SBM_SEED"]) if os.environ.get("SBM_SEED") else random.SystemRandom().randrange(1 << 16)
    print(f"SBM_SEED={seed}")
    return seed


def need_sim(sim: str) -> None:
    try:
        runner.check_simulator(sim)
    except runner.SimulatorMissing as e:
        if sim == "icarus" and not shutil.which("iverilog"):
            pytest.skip(str(e))
        raise


# The tests build the core with this minDisparity range, so that every test runs the minDisparity shift
# (sbm_mind_shift) and the tests of minDisparity share the other tests' builds.
TEST_MIN_DISP_MAX = 16


def core_params(cfg: BMConfig, max_width: int = 128, subpixel: bool = True, incremental: bool = False) -> dict:
    """HDL parameters of stereo_bm_core; incremental selects the block-RAM column-sum cost (sbm_cost_inc)."""
    params = {"MAX_WIDTH": max_width, "NDISP": cfg.ndisp, "BLOCK": cfg.block,
              **prefilter_params(cfg.prefilter, cfg.prefilter_size), "SUBPIXEL": int(subpixel),
              "INCREMENTAL": int(incremental), "MIN_DISP_MAX": max(TEST_MIN_DISP_MAX, cfg.min_disp)}
    if cfg.min_disp < 0:    # a negative minDisparity is built in only where a test asks for one
        params["MIN_DISP_MIN"] = min(-TEST_MIN_DISP_MAX, cfg.min_disp)
    return params


def frame(pair: StereoPair, cfg: BMConfig, fb: int = DEFAULT_FB) -> FrameSpec:
    return FrameSpec(pair.left, pair.right, block_match(pair.left, pair.right, cfg), cfg.cap, cfg.texture,
                     cfg.uniqueness, fb, min_disp=cfg.min_disp, lr_max_diff=cfg.lr_max_diff)


def run_frames(sim: str, params: dict, frames: list[FrameSpec], tmp_path: Path,
               source_pause: str = "none", sink_pause: str = "none", seed: int = 1, mode: str = "beat",
               env: dict[str, str] | None = None) -> dict:
    """Stream the frames back to back through the RTL; fail with the scoreboard's report on a mismatch.
    mode "beat": every beat driven from Python (tb.benches.core); "stream": the HDL stream harness
    (tb.benches.stream, same scoring, no Python on each clock)."""
    need_sim(sim)
    print(f"seed={seed} source_pause={source_pause} sink_pause={sink_pause} mode={mode} params={params}")
    job, result = tmp_path / "job.npz", tmp_path / "result.npz"
    write_job(job, frames, JobSettings(source_pause=source_pause, sink_pause=sink_pause, seed=seed,
                                       extra={"nbands": params.get("NBANDS", nbands_default())}))
    beats = sum(f.left.size for f in frames)
    waves = os.environ.get("SBM_TEST_WAVES") == "1"       # pytest --waves (tests/conftest.py)
    run = runner.run_job(sim, params, {"SBM_JOB": str(job), "SBM_RESULT": str(result), **(env or {})}, mode,
                         beats=beats,
                         test_dir=tmp_path, quick=mode == "beat" or beats < QUICK_BUILD_BEATS, waves=waves)
    if run.waves:
        print(f"waveform: {run.waves}")
    assert result.exists(), f"no result written; simulator log in {tmp_path}"
    disparity, depth, stats = read_result(result)
    assert run.passed, "RTL test failed: " + "; ".join(stats["errors"][:3] or ["see the log"])
    assert len(disparity) == len(frames)
    for got, z, f in zip(disparity, depth, frames, strict=True):
        assert (got == f.expected).all()
        assert (z == f.expected_depth()).all()
    return stats
