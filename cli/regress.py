"""`make regress`: run a suite of stereo pairs x configurations x simulators through the RTL, in parallel,
and write a JUnit file, an HTML report with pictures, a Markdown and a JSON summary.

    python -m cli.regress [--suite smoke|shared|FILE] [--pairs FOLDER] [--sim S] [--jobs N] [--shard k/N]
                          [--out out/regress] [--update-baseline 1] [--history 1]

Each entry is one `make sim` run (python -m cli.sim) in OUT/entries/<entry>/, so it is validated, simulated
and scored exactly as `make sim` does it; entries with the same build parameters share one simulator build.
The exit status is 1 when any entry fails (a mismatch, a framing error, a refused setting, a quality
regression against the suite's baseline, or pixels per clock under 0.99 where the entry asks for throughput).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import cv2

from models.pairs import PROJECT_ROOT, resolve_pair
from models.synthetic import random_dot_pair

from . import regress_report as report
from .regress_suite import (
    SYNTHETIC,
    Entry,
    Suite,
    SuiteError,
    check_unique,
    entry_name,
    folder_suite,
    load_suite,
    parse_shard,
    shard,
)

PROGRESS_MARK = "simulate  : "


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="make regress", description=__doc__.splitlines()[0])
    p.add_argument("--suite", default="smoke", help="smoke, shared (regress/*.toml) or a suite file")
    p.add_argument("--pairs", default=None, help="a dataset folder: every pair in it is an entry (instead of --suite)")
    p.add_argument("--sim", default=None, help="run every entry on this simulator")
    for opt in ("ndisp", "block", "mode", "cost"):
        p.add_argument(f"--{opt}", default=None, help=f"with --pairs: every entry's {opt} (else make sim's default)")
    p.add_argument("--speckle", default=None, help="window,range: every entry also through OpenCV's speckle filter "
                   "after the RTL (make sim SPECKLE=); the report gives its quality beside the raw output's")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="entries run at once (default: cores)")
    p.add_argument("--shard", default=None, help="k/N: the k-th of N parts of the suite, balanced by expected cost")
    p.add_argument("--out", default="out/regress")
    p.add_argument("--update-baseline", type=int, default=0, choices=(0, 1),
                   help="1 = write this run's quality figures as the suite's baseline")
    p.add_argument("--history", type=int, default=0, choices=(0, 1),
                   help="1 = append this run's figures to OUT/history.jsonl (the report plots the history)")
    p.add_argument("--debug", type=int, default=0, choices=(0, 1),
                   help="1 = re-run each entry with a mismatch through make debug (a waveform of its first "
                        "mismatching pixel, the signal table in its JUnit failure text)")
    return p.parse_args(argv)


def fail(msg: str) -> int:
    print(f"make regress: error: {msg}", file=sys.stderr)
    return 2


def select(a: argparse.Namespace) -> Suite:
    defaults = {k: getattr(a, k) for k in ("sim", "ndisp", "block", "mode", "cost") if getattr(a, k)}
    if not a.pairs and set(defaults) - {"sim"}:
        raise SuiteError("NDISP, BLOCK, MODE and COST apply to PAIRS= folders; a suite file sets them per entry")
    suite = folder_suite(a.pairs, defaults) if a.pairs else load_suite(a.suite)
    if a.sim:   # a PAIRS= suite has it in its defaults already
        for e in suite.entries:
            if e.settings.get("sim") != a.sim:
                e.settings["sim"] = a.sim
                e.name = entry_name(e.pair, e.settings)
    if a.speckle:
        for e in suite.entries:
            e.settings["speckle"] = a.speckle
    check_unique(suite)
    return suite


def materialise(entry: Entry, pairs_dir: Path) -> str:
    """The pair spec cli.sim reads: a synthetic pair is written to a folder first (seeded, reproducible)."""
    m = SYNTHETIC.match(entry.pair)
    if not m:
        return entry.pair
    seed, w, h = int(m.group(1)), int(m.group(2)), int(m.group(3))
    max_disp = int(m.group(4) or min(w // 3, 15))
    pair = random_dot_pair(w, h, max_disp=max_disp, seed=seed, dot_levels=64)
    folder = pairs_dir / entry.pair.replace(":", "_")
    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / "left.png"), pair.left)
    cv2.imwrite(str(folder / "right.png"), pair.right)
    cv2.imwrite(str(folder / "gt_left.png"), (pair.gt * 4).astype("uint8"))
    (folder / "pair.json").write_text(json.dumps({"name": pair.name, "gt_scale": 4, "seed": seed,
                                                  "suggested_num_disparities": max_disp + 1}))
    return str(folder)


def entry_pixels(entry: Entry, spec: str) -> int:
    crop = entry.settings.get("crop")
    if crop:
        try:
            w, h = (int(v) for v in str(crop).lower().split("x"))
            return w * h
        except ValueError:
            return 0
    try:
        p = resolve_pair(spec)
        return p.width * p.height
    except (OSError, ValueError):
        return 0


def sim_argv(entry: Entry, spec: str, out: Path) -> list[str]:
    argv = [sys.executable, "-m", "cli.sim", f"--pair={spec}", f"--out={out}"]
    for key, val in entry.settings.items():
        argv.append(f"--{key.replace('_', '-')}={val}")
    return argv


class Progress:
    """One line for the suite: entries done, what runs now (its pixels), time left."""

    def __init__(self, total: int, expected_s: float, jobs: int):
        self.total, self.expected_s, self.jobs = total, expected_s, jobs
        self.done = self.failed = 0
        self.done_cost = 0.0
        self.running: dict[str, str] = {}
        self.t0 = time.time()
        self.lock = threading.Lock()
        self.tty = sys.stderr.isatty()
        self._last_line = 0.0

    def line(self) -> str:
        el = time.time() - self.t0
        remaining = max(0.0, self.expected_s - self.done_cost)
        # from the expected costs until an entry is done, then at the rate seen so far
        left = el * remaining / self.done_cost if self.done_cost > 0 else remaining / max(self.jobs, 1)
        now = ", ".join(f"{n}: {s}" for n, s in list(self.running.items())[:3])
        return (f"regress: {self.done}/{self.total} done ({self.failed} failed), {el:.0f} s, about {left:.0f} s left"
                + (f" | {now}" if now else ""))

    def show(self) -> None:
        with self.lock:
            if self.tty:
                sys.stderr.write("\r" + self.line()[:160].ljust(160))
                sys.stderr.flush()
            elif time.time() - self._last_line > 30:
                print(self.line(), flush=True)
                self._last_line = time.time()

    def say(self, msg: str) -> None:
        with self.lock:
            if self.tty:
                sys.stderr.write("\r" + " " * 160 + "\r")
            print(msg, flush=True)


def run_entry(entry: Entry, spec: str, folder: Path, progress: Progress) -> dict:
    """One entry through cli.sim; its console output in console.txt, its results in report.json."""
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    t0 = time.time()
    progress.running[entry.name] = "starting"
    env = {k: v for k, v in os.environ.items() if k != "SBM_CLI"}
    with open(folder / "console.txt", "w") as console:
        proc = subprocess.Popen(sim_argv(entry, spec, folder), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, env=env, cwd=PROJECT_ROOT)
        for line in proc.stdout:
            console.write(line)
            text = line.strip()
            if text.startswith(PROGRESS_MARK):
                progress.running[entry.name] = text[len(PROGRESS_MARK):].split(",")[0]
            elif text.startswith(("build     :", "model     :")):
                progress.running[entry.name] = text.split(":")[0].strip()
        rc = proc.wait()
    progress.running.pop(entry.name, None)
    return {"rc": rc, "wall_s": round(time.time() - t0, 2)}


def debug_failures(suite: Suite, entries: list[Entry], rows: dict, runs: dict, out: Path) -> None:
    """make debug on every entry whose run has a first mismatch; its row then carries the debug text."""
    from . import debug

    for e in entries:
        folder = out / "entries" / e.name
        if rows[e.name]["status"] == "pass" or not rows[e.name].get("first_mismatch"):
            continue
        print(f"regress: debugging {e.name} ...", flush=True)
        debug.main(["--out", str(folder)])
        rows[e.name] = report.entry_row(suite, e, folder, runs[e.name])


def main(argv: list[str] | None = None) -> int:
    a = parse_args(argv)
    if a.jobs < 1:
        return fail(f"JOBS={a.jobs}: at least 1")
    try:
        suite = select(a)
        out = Path(a.out).resolve()
        if out.exists() and not out.is_dir():
            return fail(f"OUT={out} is a file, not a folder")
        report.clear(out)
        specs = {e.name: materialise(e, out / "pairs") for e in suite.entries}
        costs = {e.name: e.expected_cost(entry_pixels(e, specs[e.name])) for e in suite.entries}
        entries = suite.entries
        shard_text = None
        if a.shard:
            k, n = parse_shard(a.shard)
            entries = shard(entries, costs, k, n)
            shard_text = f"{k}/{n}"
    except (SuiteError, OSError) as e:
        return fail(str(e))
    for note in suite.notes:
        print(f"note: {note}")
    if not entries:
        print(f"regress: suite {suite.name}{f' shard {shard_text}' if shard_text else ''} has no entries")
    print(f"regress: suite {suite.name}: {len(entries)} entries{f' (shard {shard_text})' if shard_text else ''}, "
          f"{min(a.jobs, max(len(entries), 1))} at a time; results in {out}", flush=True)
    progress = Progress(len(entries), sum(costs[e.name] for e in entries), a.jobs)
    rows: dict[str, dict] = {}
    runs: dict[str, dict] = {}
    stop = threading.Event()

    def ticker():
        while not stop.wait(1.0):
            progress.show()

    def one(e: Entry) -> None:
        run = runs[e.name] = run_entry(e, specs[e.name], out / "entries" / e.name, progress)
        row = rows[e.name] = report.entry_row(suite, e, out / "entries" / e.name, run)
        with progress.lock:
            progress.done += 1
            progress.done_cost += costs[e.name]
            progress.failed += row["status"] != "pass"
        progress.say(f"{'PASS' if row['status'] == 'pass' else 'FAIL'}  {e.name}  ({run['wall_s']:.1f} s)"
                     + ("" if row["status"] == "pass" else f"  {row['reasons'][0]}"))

    t = threading.Thread(target=ticker, daemon=True)
    t.start()
    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        list(pool.map(one, entries))
    stop.set()
    if a.debug:
        debug_failures(suite, entries, rows, runs, out)
    summary = report.write_all(out, suite, [rows[e.name] for e in entries], shard_text, costs,
                               update_baseline=bool(a.update_baseline), history=bool(a.history))
    progress.say(report.summary_line(summary))
    print(f"report: {out / 'index.html'}\nJUnit : {out / 'results.xml'}\nsummary: {out / 'summary.md'}")
    return 0 if summary["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
