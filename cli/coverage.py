"""`make coverage`: code coverage of rtl/ over the suite's Verilator tests, with waivers.

    python -m cli.coverage [--out build/coverage] [--full] [--report-only] [--pytest-args ARGS] [--waivers F]

Runs the RTL tests of `make test` under Verilator and stereo_bm_axil's Verilator tests (`--full`: the whole
full tier's too) with builds that carry line,
branch, toggle and user coverage (tb/runner.py, SBM_COVERAGE_DIR), merges the counts of every run (over
instances and configurations: a point counts once, hit when any run hit it), and writes
- OUT/coverage.info, an lcov tracefile of the rtl/ files (DA per line, BRDA per branch), and OUT/html (lcov's
  genhtml, when it is installed);
- OUT/summary.txt and a line per RTL module on the terminal: lines (line and branch points) and toggles;
- OUT/uncovered.txt, every point no run reached, with the waiver that covers it, if any;
- OUT/functional.yml and OUT/functional.txt: the functional coverage (cocotb-coverage, tb/fcov.py) that the
  monitors and scoreboards sampled, merged over the runs (cli/fcov_report.py).
It exits 1 when the goals (rtl/: 95 % of line points, 90 % of toggles) are missed after waivers, when an
uncovered point has no waiver in tb/coverage_waivers.toml, or when a waiver matches no uncovered point (it is
stale: the point is covered now, or gone), or when a functional coverage bin is neither hit nor argued
unreachable in tb/fcov.py.
"""
from __future__ import annotations

import argparse
import functools
import os
import re
import shutil
import subprocess
import sys
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import tomllib

from models.pairs import PROJECT_ROOT
from tb.fcov import FCOV_ENV, UNREACHABLE
from tb.runner import COVERAGE_ENV

from . import fcov_report

RTL = PROJECT_ROOT / "rtl"
WAIVERS = PROJECT_ROOT / "tb" / "coverage_waivers.toml"
DEFAULT_OUT = PROJECT_ROOT / "build" / "coverage"
GOALS = {"line": 95.0, "toggle": 90.0}
KINDS = ("line", "toggle", "user")
RTL_TESTS = ["tests/test_rtl_core.py", "tests/test_rtl_framing.py", "tests/test_rtl_fuzz.py", "tests/test_rtl_obstacles.py",
             "tests/test_rtl_prefilter_norm.py", "tests/test_rtl_min_disp.py", "tests/test_rtl_argmin.py",
             "tests/test_rtl_uniq.py", "tests/test_rtl_divider.py", "tests/test_rtl_lr_check.py",
             "tests/test_rtl_left_right.py", "tests/test_rtl_div_const.py", "tests/test_rtl_prefilter_unit.py"]
# Verilator in the full tier only: stereo_bm_axil and the unit testbenches (their configurations, the far
# minimum of the argmin tree for one, are not all inside the core)
FULL_TIER_TOPS = ["tests/test_rtl_axil.py", "tests/test_rtl_argmin.py", "tests/test_rtl_uniq.py", "tests/test_rtl_divider.py",
                  "tests/test_rtl_lr_check.py", "tests/test_rtl_div_const.py", "tests/test_rtl_prefilter_unit.py"]


# The unit benches' seed under coverage (tests/rtl_helpers.py unit_seed picks a random one otherwise), so that
# a run's verdict is reproducible: SBM_SEED in the environment takes another.
COVERAGE_SEED = 1


class CoverageError(RuntimeError):
    pass


@dataclass(frozen=True)
class Point:
    """One coverage point, independent of the instance and the build that reached it."""

    kind: str          # "line" (line and branch points), "toggle" or "user" (cover property)
    file: str          # the file's name in rtl/
    line: int
    name: str          # toggles: "signal[bit]:0->1"; lines: "line N col C block|if|else|..."
    span: tuple[int, ...]       # the source lines it stands for


@dataclass
class Waiver:
    kind: str
    file: str
    reason: str
    signals: list[str] = field(default_factory=list)    # toggles: patterns on "signal[bit]:dir" (`*` any run)
    texts: list[str] = field(default_factory=list)      # lines: pieces of the source line
    functions: list[str] = field(default_factory=list)  # lines: every point inside these functions
    used: set[str] = field(default_factory=set)         # the entries that matched an uncovered point

    def unused(self) -> list[str]:
        """Entries that match no uncovered point: stale (the point is covered now, or gone)."""
        return [e for e in (*self.signals, *self.texts, *self.functions) if e not in self.used]


@dataclass
class Result:
    counts: dict[Point, int]
    waived: dict[Point, Waiver] = field(default_factory=dict)


def parse_dat(path: Path) -> list[tuple[dict[str, str], int]]:
    """The records of one Verilator coverage.dat (`C '<key>\\x02<value>\\x01...' count`)."""
    records = []
    for ln in path.read_text(errors="replace").splitlines():
        m = re.match(r"C '(.*)' (\d+)$", ln)
        if not m:
            continue
        fields = dict(kv.split("\x02", 1) for kv in m.group(1).split("\x01") if "\x02" in kv)
        records.append((fields, int(m.group(2))))
    return records


def parse_span(text: str, line: int) -> tuple[int, ...]:
    """The source lines a point stands for: Verilator's S field ("51-54", "30,34", "30-31,34"), or its line."""
    lines: list[int] = []
    for part in filter(None, text.split(",")):
        lo, _, hi = part.partition("-")
        if lo.isdigit() and (hi.isdigit() or not hi):
            lines.extend(range(int(lo), int(hi or lo) + 1))
    return tuple(lines) or (line,)


def toggle_name(comment: str) -> str:
    """A toggle point's name with the generate scopes' indices as [*] ("g_grp[*].t1[15]:0->1"), so the
    lanes of a generate loop count as one signal: hit when any lane toggled, in any configuration."""
    path, _, edge = comment.partition(":")
    parts = path.split(".")
    parts = [re.sub(r"\[\d+\]", "[*]", q) for q in parts[:-1]] + parts[-1:]
    return ".".join(parts) + (f":{edge}" if edge else "")


@functools.cache
def rtl_file(path: str) -> Path | None:
    """The file as a Path when it is in rtl/, else None (cached: a run's records name a few files)."""
    f = Path(path)
    try:
        f.resolve().relative_to(RTL.resolve())
    except ValueError:
        return None
    return f


def point_of(fields: dict[str, str]) -> Point | None:
    """The point a record counts, or None when it is outside rtl/ or of a kind not scored."""
    f = rtl_file(fields.get("f", ""))
    if f is None:
        return None
    kind = fields.get("t", "")
    line = int(fields.get("l", "0"))
    span = parse_span(fields.get("S", ""), line)
    if kind == "toggle":
        return Point("toggle", f.name, line, toggle_name(fields.get("o", "")), span)
    if fields.get("page", "").startswith("v_user") or kind == "user":
        return Point("user", f.name, line, f"cover line {line} {fields.get('o', '')}".strip(), span)
    if kind in ("line", "branch"):
        return Point("line", f.name, line, f"line {line} col {fields.get('n', '0')} {fields.get('o', '')}", span)
    return None


def merge(dats: list[Path]) -> dict[Point, int]:
    counts: dict[Point, int] = defaultdict(int)
    for dat in dats:
        for fields, n in parse_dat(dat):
            p = point_of(fields)
            if p is not None:
                counts[p] += n
    return dict(counts)


def load_waivers(path: Path = WAIVERS) -> list[Waiver]:
    if not path.exists():
        return []
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise CoverageError(f"{path}: {e}") from e
    out = []
    for i, w in enumerate(data.get("waiver", []), 1):
        kind, file, reason = w.get("kind"), w.get("file"), w.get("reason", "").strip()
        if kind not in ("line", "toggle", "user") or not file or not reason:
            raise CoverageError(f"{path}: waiver {i} needs kind = \"line\", \"toggle\" or \"user\", file and a reason")
        lists = {key: w.get(key, []) for key in ("signals", "texts", "functions")}
        if not all(isinstance(v, list) and all(isinstance(x, str) and x for x in v) for v in lists.values()):
            raise CoverageError(f"{path}: waiver {i}: signals, texts and functions are lists of strings")
        if kind == "toggle" and not lists["signals"]:
            raise CoverageError(f"{path}: waiver {i} (toggle) needs signals = [\"<pattern>\", ...]")
        if kind in ("line", "user") and not (lists["texts"] or lists["functions"]):
            raise CoverageError(f"{path}: waiver {i} ({kind}) needs texts = [...] or functions = [...]")
        out.append(Waiver(kind, file, reason, **lists))
    return out


@functools.cache
def rtl_lines(file: str) -> tuple[str, ...]:
    """The lines of rtl/<file> (read once per run), or none when it is gone."""
    path = RTL / file
    return tuple(path.read_text().splitlines()) if path.exists() else ()


def source_line(file: str, line: int) -> str:
    lines = rtl_lines(file)
    return lines[line - 1] if 0 < line <= len(lines) else ""


def glob_match(pattern: str, name: str) -> bool:
    """`*` matches any run of characters; everything else, brackets included, is literal."""
    return re.fullmatch(".*".join(re.escape(part) for part in pattern.split("*")), name) is not None


@functools.cache
def function_lines(file: str, name: str) -> frozenset[int]:
    """The lines of function ``name`` in rtl/<file>, from its header to its endfunction."""
    out: set[int] = set()
    start = None
    for i, ln in enumerate(rtl_lines(file), 1):
        if start is None and re.search(rf"\bfunction\b.*\b{re.escape(name)}\s*\(", ln):
            start = i
        if start is not None:
            out.add(i)
            if re.search(r"\bendfunction\b", ln):
                start = None
    return frozenset(out)


def waiver_for(p: Point, waivers: list[Waiver]) -> Waiver | None:
    """The first waiver that covers p (each of its matching entries is marked used)."""
    found = None
    for w in waivers:
        if w.kind != p.kind or w.file != p.file:
            continue
        if p.kind == "toggle":
            hits = [pat for pat in w.signals if glob_match(pat, p.name)]
        elif p.kind == "user":
            hits = [t for t in w.texts if t in source_line(p.file, p.line)]
        else:
            hits = [t for t in w.texts if any(t in source_line(p.file, ln) for ln in p.span)]
            hits += [f for f in w.functions if p.line in function_lines(p.file, f)]
        if hits:
            w.used.update(hits)
            found = found or w
    return found


def apply_waivers(counts: dict[Point, int], waivers: list[Waiver]) -> Result:
    res = Result(counts)
    for p, n in counts.items():
        if n == 0:
            w = waiver_for(p, waivers)
            if w is not None:
                res.waived[p] = w
    return res


def summary_rows(res: Result) -> list[tuple[str, dict[str, tuple[int, int, int]]]]:
    """Per file: kind -> (points, hit, waived)."""
    table: dict[str, dict[str, list[int]]] = defaultdict(lambda: {k: [0, 0, 0] for k in KINDS})
    for p, n in res.counts.items():
        row = table[p.file][p.kind]
        row[0] += 1
        row[1] += n > 0
        row[2] += p in res.waived
    total = {k: [0, 0, 0] for k in KINDS}
    for f in table.values():
        for k in total:
            total[k] = [a + b for a, b in zip(total[k], f[k], strict=True)]
    rows = [(name, {k: tuple(v) for k, v in table[name].items()}) for name in sorted(table)]
    rows.append(("rtl/ (all)", {k: tuple(v) for k, v in total.items()}))
    return rows


def pct(hit: int, total: int) -> float:
    return 100.0 * hit / total if total else 100.0


def format_summary(res: Result) -> list[str]:
    """A line per file: line points, toggles and cover points hit of all, and the waived rest."""
    out = [f"{'module file':<20} {'line points: hit / all, waived':>34} {'toggles: hit / all, waived':>36}"
           f" {'covers':>14}"]
    for name, k in summary_rows(res):
        cells = []
        for kind in ("line", "toggle"):
            n, hit, waived = k[kind]
            cells.append(f"{hit:>6} / {n:<6} {pct(hit, n):5.1f} %, {waived:>5} waived")
        n, hit, waived = k["user"]
        cells.append(f"{hit:>3} / {n:<3}" + (f" +{waived}w" if waived else "     ") if n else "")
        out.append(f"{name:<20} {cells[0]:>34} {cells[1]:>36} {cells[2]:>14}")
    return out


def write_info(res: Result, path: Path) -> None:
    """An lcov tracefile: DA per source line (the smallest count of the points on it, so a line with an
    unreached branch is not covered), BRDA per branch point."""
    by_file: dict[str, list[tuple[Point, int]]] = defaultdict(list)
    for p, n in res.counts.items():
        if p.kind == "line":
            by_file[p.file].append((p, n))
    lines = []
    for file in sorted(by_file):
        lines.append(f"SF:{RTL / file}")
        da: dict[int, int] = {}
        for p, n in by_file[file]:
            da[p.line] = min(da.get(p.line, n), n)
        for ln in sorted(da):
            lines.append(f"DA:{ln},{da[ln]}")
        branches = sorted((p for p, _ in by_file[file] if p.name.endswith((" if", " else", " case", " default"))),
                          key=lambda p: (p.line, p.name))
        for i, p in enumerate(branches):
            n = res.counts[p]
            lines.append(f"BRDA:{p.line},0,{i},{n if n else '-'}")
        lines.append(f"LF:{len(da)}")
        lines.append(f"LH:{sum(1 for v in da.values() if v > 0)}")
        lines.append("end_of_record")
    path.write_text("\n".join(lines) + "\n")


def run_tests(dat_dir: Path, full: bool, pytest_args: list[str]) -> int:
    if dat_dir.exists():
        shutil.rmtree(dat_dir)
    dat_dir.mkdir(parents=True)
    fcov_dir = dat_dir.parent / "fcov"
    if fcov_dir.exists():
        shutil.rmtree(fcov_dir)
    env = {"SBM_SEED": str(COVERAGE_SEED), **os.environ, COVERAGE_ENV: str(dat_dir), FCOV_ENV: str(fcov_dir)}
    print(f"coverage: SBM_SEED={env['SBM_SEED']} (the unit benches' stalls and operands)", flush=True)
    runs = [[*(["--full"] if full else []), *RTL_TESTS]]
    if not full:
        runs.append(["--full", *FULL_TIER_TOPS])   # tops that make test simulates under Icarus only
    rc = 0
    for tests in runs:
        cmd = [sys.executable, "-m", "pytest", "-q", "-m", "verilator", "-n", "2", "--durations=5",
               *pytest_args, *tests]
        print("coverage: " + " ".join(cmd[2:]), flush=True)
        rc = rc or subprocess.run(cmd, cwd=PROJECT_ROOT, env=env).returncode
    return rc


def genhtml(info: Path, html: Path) -> bool:
    exe = shutil.which("genhtml")
    if exe is None:
        print("coverage: genhtml is not installed (apt-get install lcov): no HTML report")
        return False
    r = subprocess.run([exe, "-q", "--branch-coverage", "-o", str(html), str(info)], capture_output=True, text=True)
    if r.returncode != 0:
        print(f"coverage: genhtml failed: {r.stderr.strip()[-500:]}")
        return False
    return True


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="make coverage", description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--full", action="store_true", help="also the full tier's Verilator tests")
    ap.add_argument("--report-only", action="store_true", help="report the counts of the last run again")
    ap.add_argument("--pytest-args", default="", help="more pytest options (quoted)")
    ap.add_argument("--waivers", type=Path, default=WAIVERS, help="the waiver file (default %(default)s)")
    args = ap.parse_args(argv)
    dat_dir = args.out / "dat"
    t0 = time.monotonic()
    if not args.report_only:
        rc = run_tests(dat_dir, args.full, args.pytest_args.split())
        if rc != 0:
            print(f"coverage: the tests failed (pytest exit {rc}); the counts below are of the runs that ended")
    dats = sorted(dat_dir.glob("*.dat")) if dat_dir.exists() else []
    if not dats:
        print(f"error: no coverage data in {dat_dir}: run make coverage without --report-only", file=sys.stderr)
        return 2
    try:
        waivers = load_waivers(args.waivers)
    except CoverageError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    res = apply_waivers(merge(dats), waivers)
    args.out.mkdir(parents=True, exist_ok=True)
    info = args.out / "coverage.info"
    write_info(res, info)
    html = genhtml(info, args.out / "html")
    summary = format_summary(res)
    unwaived = sorted((p for p, n in res.counts.items() if n == 0 and p not in res.waived),
                      key=lambda p: (p.file, p.kind, p.line, p.name))
    stale = [(w, e) for w in waivers for e in w.unused()]
    with open(args.out / "uncovered.txt", "w") as f:
        for p in sorted((p for p, n in res.counts.items() if n == 0), key=lambda p: (p.file, p.kind, p.line, p.name)):
            w = res.waived.get(p)
            f.write(f"{p.file}:{p.line} {p.kind} {p.name}" + (f"  [waived: {w.reason}]" if w else "") + "\n")
    total = summary_rows(res)[-1][1]
    missed = []
    for kind, goal in GOALS.items():
        n, hit, waived = total[kind]
        if pct(hit, n - waived) < goal:
            missed.append(f"{kind} points {pct(hit, n - waived):.1f} % of the unwaived < {goal:.0f} %")
    lines = summary + [""]
    lines += [f"{len(dats)} runs merged; {len(unwaived)} uncovered points without a waiver; {len(stale)} stale waiver entries"]
    for p in unwaived[:60]:
        lines.append(f"  not waived: {p.file}:{p.line} {p.kind} {p.name}")
    if len(unwaived) > 60:
        lines.append(f"  ... and {len(unwaived) - 60} more in {args.out / 'uncovered.txt'}")
    for w, entry in stale:
        lines.append(f"  stale waiver: {w.kind} {w.file} {entry!r} matches no uncovered point ({w.reason})")
    lines += [f"  goal missed: {m}" for m in missed]
    lines.append(f"lcov: {info}" + (f"; HTML: {args.out / 'html' / 'index.html'}" if html else ""))
    fcov_dir = args.out / "fcov"
    flines, fok = fcov_report.write(sorted(fcov_dir.glob("*.yml")) if fcov_dir.exists() else [], args.out,
                                    UNREACHABLE)
    lines += [""] + flines
    lines.append(f"coverage: {time.monotonic() - t0:.0f} s")
    (args.out / "summary.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 1 if (unwaived or stale or missed or not fok) else 0


if __name__ == "__main__":
    sys.exit(main())
