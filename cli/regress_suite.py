"""Regression suites: the checked-in suite files (regress/*.toml), dataset folders as suites, shards.

A suite file is TOML::

    description = "..."
    baseline = "smoke.baseline.json"      # optional, relative to the suite file: quality baselines
    tolerance_bad_1px = 0.005             # optional: how much worse bad_1px may get than the baseline

    [defaults]                            # optional, for every entry
    sim = "verilator"

    [[entry]]
    pair = "tsukuba"                      # a shared pair's name, "motorcycle", a folder in any layout of
                                          # models/datasets.py, "<KITTI folder>#<id>", "shared:*" (every shared
                                          # pair), or "synthetic:<seed>:<W>x<H>[:<max disparity>]"
    ndisp = 16                            # optional (the pair's suggested range rounded up to 16)
    block = 9                             # and the other make sim settings: prefilter, cost, mode, sim, crop,
                                          # frames, cap, texture, uniqueness, min_disp, lr, max_width, waves (1: the
                                          # entry's waveform in its folder), wave_scope; fault = "F,X,Y"
                                          # plants the probe's test-only fault (tb/hdl/sbm_probe.v)
    throughput = true                     # optional: fail when the input takes < 0.99 pixels per clock
                                          # over the entry's back-to-back frames (use frames >= 2)
    name = "..."                          # optional: the entry's id (default: pair and settings)

Every entry becomes a `make sim` run (cli/sim.py), so an entry is checked exactly as `make sim` checks its
settings, and one bad entry fails alone with its reason.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import tomllib

from models.datasets import pairs_in
from models.images import PairError
from models.pairs import PROJECT_ROOT, shared_pair_names

SUITES_DIR = PROJECT_ROOT / "regress"
SETTINGS = ("ndisp", "block", "prefilter", "prefilter_size", "cost", "mode", "sim", "crop", "frames", "cap", "texture", "uniqueness",
            "min_disp", "lr", "max_width", "waves", "wave_scope", "corrupt_output", "fault", "speckle")
ENTRY_KEYS = {"pair", "name", "throughput", *SETTINGS}
SYNTHETIC = re.compile(r"synthetic:(\d+):(\d+)x(\d+)(?::(\d+))?$")
# simulated pixels per second, roughly, for a shard's balance (docs/performance.md has the measured rates)
RATE = {"verilator": {"stream": 150_000, "beat": 15_000}, "icarus": {"stream": 1_500, "beat": 1_000}}
BUILD_S = {"verilator": 60.0, "icarus": 5.0}


class SuiteError(ValueError):
    """A suite that cannot be read: a missing file, bad TOML, an unknown key."""


@dataclass
class Entry:
    """One pair x configuration x simulator of a suite."""
    pair: str
    settings: dict = field(default_factory=dict)
    throughput: bool = False
    name: str = ""

    def __post_init__(self) -> None:
        if not self.name:
            self.name = entry_name(self.pair, self.settings)

    @property
    def sim(self) -> str:
        return self.settings.get("sim", "verilator")

    def expected_cost(self, pixels: int) -> float:
        """Seconds this entry should take: a build and its pixels at the simulator's rate."""
        mode = self.settings.get("mode", "beat")
        frames = int(self.settings.get("frames", 1))
        return BUILD_S.get(self.sim, 30.0) + pixels * frames / RATE.get(self.sim, RATE["verilator"]).get(mode, 1000)


def entry_name(pair: str, settings: dict) -> str:
    base = Path(pair).name if ("/" in pair and "#" not in pair) else pair.replace("/", "_")
    base = base.replace(":", "-").replace("#", "-")
    parts = [base] + [f"{k}{settings[k]}" for k in ("ndisp", "block", "crop", "cost", "mode", "prefilter", "prefilter_size", "frames",
                                                     "cap", "texture", "uniqueness", "min_disp", "lr", "max_width")
                      if k in settings]
    parts.append(settings.get("sim", "verilator"))
    return re.sub(r"[^A-Za-z0-9._=-]+", "_", "-".join(str(p) for p in parts))


@dataclass
class Suite:
    name: str
    entries: list[Entry]
    description: str = ""
    baseline: Path | None = None
    tolerance_bad_1px: float = 0.005
    notes: list[str] = field(default_factory=list)   # e.g. the shared folder is absent
    _baseline: dict | None = field(default=None, repr=False)

    def baseline_entries(self) -> dict:
        """The baseline file's figures per entry name, read once (empty without a readable baseline)."""
        if self._baseline is None:
            self._baseline = {}
            if self.baseline is not None and self.baseline.is_file():
                try:
                    self._baseline = json.loads(self.baseline.read_text()).get("entries", {})
                except (OSError, ValueError, AttributeError):
                    pass
        return self._baseline


def suite_path(spec: str) -> Path:
    """A suite's file: a name in regress/ (smoke, shared) or a path."""
    p = Path(spec)
    if p.suffix == ".toml" or "/" in spec:
        return p
    return SUITES_DIR / f"{spec}.toml"


def load_suite(spec: str) -> Suite:
    path = suite_path(spec)
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in SUITES_DIR.glob("*.toml")))
        raise SuiteError(f"suite {spec!r} not found ({path}); the checked-in suites: {known}, or a .toml file")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise SuiteError(f"{path}: not valid TOML ({e})") from None
    unknown = set(data) - {"description", "baseline", "tolerance_bad_1px", "defaults", "entry"}
    if unknown:
        raise SuiteError(f"{path}: unknown keys {sorted(unknown)}")
    defaults = data.get("defaults", {})
    suite = Suite(path.stem, [], data.get("description", ""),
                  (path.parent / data["baseline"]) if "baseline" in data else None,
                  float(data.get("tolerance_bad_1px", 0.005)))
    for i, raw in enumerate(data.get("entry", [])):
        item = {**defaults, **raw}
        bad = set(item) - ENTRY_KEYS
        if bad or "pair" not in item:
            raise SuiteError(f"{path}: entry {i + 1}: " + (f"unknown keys {sorted(bad)}" if bad else "no 'pair'"))
        suite.entries += expand(item, suite)
    return suite


def expand(item: dict, suite: Suite) -> list[Entry]:
    """One suite item as entries: 'shared:*' becomes one entry per shared pair."""
    settings = {k: item[k] for k in SETTINGS if k in item}
    if item["pair"] == "shared:*":
        names = shared_pair_names()
        if not names:
            suite.notes.append("the shared stereo pairs are absent: their entries are not in this run")
        return [Entry(n, dict(settings), bool(item.get("throughput", False))) for n in names]
    return [Entry(str(item["pair"]), settings, bool(item.get("throughput", False)), str(item.get("name", "")))]


def folder_suite(folder: str, defaults: dict) -> Suite:
    """Every pair in a dataset folder (any layout of models/datasets.py) as an entry."""
    try:
        refs = pairs_in(folder)
    except PairError as e:
        raise SuiteError(str(e)) from None
    if not refs:
        raise SuiteError(f"no stereo pair in {folder} (left.png/right.png, im0.png/im1.png or a KITTI layout)")
    return Suite(Path(folder).name, [Entry(r.spec, dict(defaults), name=entry_name(r.name, defaults)) for r in refs],
                 f"every pair in {folder}")


def check_unique(suite: Suite) -> None:
    seen: dict[str, int] = {}
    for e in suite.entries:
        seen[e.name] = seen.get(e.name, 0) + 1
    dup = [n for n, c in seen.items() if c > 1]
    if dup:
        raise SuiteError(f"suite {suite.name}: entries with the same name {dup}; give them a 'name'")


def parse_shard(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"(\d+)/(\d+)", text.strip())
    if not m or not 1 <= int(m.group(1)) <= int(m.group(2)):
        raise SuiteError(f"SHARD={text}: expected k/N with 1 <= k <= N, e.g. 2/4")
    return int(m.group(1)), int(m.group(2))


def shard(entries: list[Entry], costs: dict[str, float], k: int, n: int) -> list[Entry]:
    """The k-th (1-based) of n parts, balanced by expected cost: the longest entries first, each to the
    part with the least cost so far (ties: the lower part), deterministic for a suite."""
    loads = [0.0] * n
    parts: list[list[Entry]] = [[] for _ in range(n)]
    for e in sorted(entries, key=lambda e: (-costs.get(e.name, 0.0), e.name)):
        i = min(range(n), key=lambda j: (loads[j], j))
        parts[i].append(e)
        loads[i] += costs.get(e.name, 0.0)
    chosen = {e.name for e in parts[k - 1]}
    return [e for e in entries if e.name in chosen]
