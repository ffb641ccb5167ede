"""`make soak`: the constrained-random protocol fuzzer (tb/benches/fuzz.py) over as many seeds as asked.

    python -m cli.soak [--sim verilator|icarus|both] [--seeds 1-100] [--episodes 10] [--b2b FRAMES]
                       [--keep I,J,..] [--shrink N] [--prefilter xsobel|normalized|none] [--incremental 0|1]
                       [--out build/soak]

Each seed draws its episodes (or, with --b2b, one run of that many back-to-back clean frames) and plays
them through stereo_bm_core, checked against the framing model and the image model. A failing seed is
shrunk to a short list of steps and printed with the command that replays it (--keep). Writes
OUT/<sim>/report.json and prints a summary per simulator; exits 1 when a seed fails.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from models.framing import err_text
from models.pairs import PROJECT_ROOT
from models.stereobm import BMConfig
from tb import runner
from tb.ports import prefilter_params

DEFAULT_OUT = PROJECT_ROOT / "build" / "soak"
FUZZ_PREFILTER_SIZE = 7    # the normalized prefilter's size in its builds: frames from 7 x 7
FUZZ_MAX_WIDTH = 128       # the framing tests' builds: frames up to 128 wide (and a few wider, dropped)
FUZZ_MIN_DISP_MAX = 16     # and minDisparity 0 .. 16, as the other tests build (a larger one: a configuration fault);
                           # the left-right check's builds have the border datapath: minDisparity -16 .. 16


def seed_list(text: str) -> str:
    """Check '1-100', '3,7' or a mix; returned as given."""
    try:
        for part in text.replace(" ", "").split(","):
            lo, _, hi = part.partition("-")
            if int(lo) < 0 or (hi and int(hi) < int(lo)):
                raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"seeds must look like 1-100 or 3,7,9, got {text!r}") from None
    return text


def positive(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = -1
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return v


def fuzz_params(prefilter: str, incremental: int, lr_check: int = 0) -> dict:
    cfg = BMConfig(ndisp=16, block=5, prefilter=prefilter, prefilter_size=FUZZ_PREFILTER_SIZE)
    params = {"MAX_WIDTH": FUZZ_MAX_WIDTH, "NDISP": cfg.ndisp, "BLOCK": cfg.block,
              **prefilter_params(prefilter, cfg.prefilter_size), "SUBPIXEL": 1, "INCREMENTAL": incremental,
              "MIN_DISP_MAX": FUZZ_MIN_DISP_MAX}
    if lr_check:
        params["LR_CHECK"] = 1
        params["MIN_DISP_MIN"] = -FUZZ_MIN_DISP_MAX
    return params


def run_soak(sim: str, seeds: str, episodes: int, b2b: int, keep: str, shrink: int, params: dict,
             out: Path) -> dict:
    """One simulator's soak; the fuzzer's report (with 'passed')."""
    out.mkdir(parents=True, exist_ok=True)
    report_path = out / "report.json"
    report_path.unlink(missing_ok=True)
    env = {"SBM_FUZZ_SEEDS": seeds, "SBM_FUZZ_EPISODES": str(episodes), "SBM_FUZZ_B2B": str(b2b),
           "SBM_FUZZ_KEEP": keep, "SBM_FUZZ_SHRINK": str(shrink), "SBM_FUZZ_REPORT": str(report_path)}
    t0 = time.time()
    run = runner.run(sim, params, "tb.benches.fuzz", env, test_dir=out, quick=True,
                     on_phase=lambda p: print(f"soak {sim}: {p}", flush=True))
    if not report_path.exists():
        return {"passed": False, "error": f"no report written; the simulator log is in {out}", "wall_s": time.time() - t0}
    report = json.loads(report_path.read_text())
    report["passed"] = run.passed and not report["failures"]
    report["total_s"] = time.time() - t0
    return report


def summary(sim: str, r: dict) -> str:
    if "stats" not in r:
        return f"soak {sim}: FAILED: {r['error']}"
    s = r["stats"]
    return (f"soak {sim}: {'passed' if r['passed'] else 'FAILED'}: {len(r['seeds'])} seed(s), {s['episodes']} "
            f"episode(s), {s['frames']} output frames ({s['faulted_frames']} with faults, {s['cut_frames']} cut "
            f"by a reset), {s['resets']} resets, {s['err_clears']} err_clear, {s['output_beats']} output beats, "
            f"{s['clocks']} clocks, {s.get('record_packets', 0)} obstacle record packets scored "
            f"({s.get('records_dropped', 0)} frames' records dropped by the core), "
            f"flags raised: {err_text(s['flags_seen'])}; {len(r['failures'])} failing "
            f"seed(s); {r['wall_s']:.0f} s simulated, {r['total_s']:.0f} s in all")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="make soak", description=__doc__.split("\n\n")[0])
    ap.add_argument("--sim", default="verilator", choices=["verilator", "icarus", "both"])
    ap.add_argument("--seeds", type=seed_list, default="1-100")
    ap.add_argument("--episodes", type=positive, default=10, help="episodes per seed")
    ap.add_argument("--b2b", type=positive, default=0, help="back-to-back clean frames per seed, instead of episodes")
    ap.add_argument("--keep", default="", help="replay only these step indices of the seed (from a failure report)")
    ap.add_argument("--shrink", type=positive, default=60, help="replays the shrinker may spend (0 = off)")
    ap.add_argument("--prefilter", default="xsobel", choices=["xsobel", "normalized", "none"])
    ap.add_argument("--incremental", type=int, default=1, choices=[0, 1])
    ap.add_argument("--lr-check", type=int, default=0, choices=[0, 1],
                    help="1 = the core built with the left-right check (LR_CHECK = 1, the incremental cost): the "
                         "episodes draw disp12MaxDiff too")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    a = ap.parse_args(argv)
    if a.keep and not all(p.strip().isdigit() for p in a.keep.split(",")):
        ap.error(f"--keep takes step indices such as 3,7,12, got {a.keep!r}")
    a.out = a.out.resolve()        # the simulator runs in its own folder: the report's path must be absolute
    sims = ["verilator", "icarus"] if a.sim == "both" else [a.sim]
    if a.lr_check and not a.incremental:
        ap.error("--lr-check 1 needs --incremental 1 (the left-right check is built on the incremental cost)")
    params = fuzz_params(a.prefilter, a.incremental, a.lr_check)
    ok = True
    lines = []
    for sim in sims:
        try:
            runner.check_simulator(sim)
        except runner.SimulatorMissing as e:
            print(f"soak {sim}: {e}", file=sys.stderr)
            return 2
        r = run_soak(sim, a.seeds, a.episodes, a.b2b, a.keep, a.shrink, params, a.out / sim)
        ok &= r["passed"]
        lines.append(summary(sim, r))
        for f in r.get("failures", []):
            lines.append(f"  seed {f['seed']}: {f['message']}\n    shrunk to: " + "\n      ".join(f["shrunk"]) +
                         f"\n    reproduce: {f['reproduce']}")
    print("\n".join(lines))
    print(f"reports: {a.out}/<sim>/report.json")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
