"""`make regress` (cli/regress.py): suites, shards, merging, the quality baseline, and the smoke suite end to
end with a planted wrong pixel, checked in the JUnit file, the summary and the HTML report."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from cli import regress, regress_merge
from cli import regress_report as report
from cli.regress_suite import SUITES_DIR, Entry, Suite, SuiteError, load_suite, parse_shard, shard

from .rtl_helpers import need_sim


def test_the_checked_in_suites_load_with_unique_entries():
    for name in ("smoke", "shared"):
        suite = load_suite(name)
        names = [e.name for e in suite.entries]
        assert names and len(names) == len(set(names)), names
        assert {e.sim for e in suite.entries} == {"verilator", "icarus"}, "at least one entry per simulator"


@pytest.mark.parametrize("text,message", [
    ("[[entry]]\nndisp = 16\n", "no 'pair'"),
    ("[[entry]]\npair = 'x'\nspeed = 3\n", "unknown keys ['speed']"),
    ("[[entry]\n", "not valid TOML"),
    ("colour = 1\n", "unknown keys ['colour']"),
])
def test_a_bad_suite_file_is_named(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(SuiteError, match=message.replace("[", r"\[").replace("]", r"\]")):
        load_suite(str(path))


def test_a_missing_suite_lists_the_checked_in_ones():
    with pytest.raises(SuiteError, match="smoke"):
        load_suite("nosuch")


def test_shards_partition_the_suite_balanced_by_cost():
    entries = [Entry(f"p{i}", {"ndisp": 16}) for i in range(13)]
    costs = {e.name: float((i * 37) % 11 + 1) for i, e in enumerate(entries)}
    for n in range(1, 6):
        parts = [shard(entries, costs, k, n) for k in range(1, n + 1)]
        names = [e.name for p in parts for e in p]
        assert sorted(names) == sorted(e.name for e in entries) and len(names) == len(set(names))
        loads = [sum(costs[e.name] for e in p) for p in parts]
        assert max(loads) - min(loads) <= max(costs.values())
        assert parts == [shard(entries, costs, k, n) for k in range(1, n + 1)]    # deterministic
    for bad in ("0/3", "4/3", "2", "a/b"):
        with pytest.raises(SuiteError):
            parse_shard(bad)


def fake_entry_folder(folder: Path, bad_1px: float | None, passed: bool = True) -> None:
    folder.mkdir(parents=True)
    rep = {"status": "complete", "passed": passed, "errors": [] if passed else ["output frame 0: first mismatch at "
                                                                                "(x=3, y=4): ..."],
           "mismatches_vs_model": 0 if passed else 1, "bad_1px": bad_1px, "density": 0.5, "pixels_per_clock": 1.0,
           "ndisp": 16}
    (folder / "report.json").write_text(json.dumps(rep))


def test_a_doctored_baseline_fails_the_entry_by_name(tmp_path):
    base = tmp_path / "b.json"
    base.write_text(json.dumps({"entries": {"a": {"bad_1px": 0.10}, "b": {"bad_1px": 0.20}, "c": {"bad_1px": 0.3}}}))
    suite = Suite("s", [], baseline=base, tolerance_bad_1px=0.005)
    rows = {}
    for name, bad in (("a", 0.104), ("b", 0.30), ("c", None)):
        fake_entry_folder(tmp_path / name, bad)
        rows[name] = report.entry_row(suite, Entry("x", name=name), tmp_path / name, {"rc": 0})
    assert rows["a"]["status"] == "pass" and rows["a"]["delta"]["bad_1px"] == pytest.approx(0.004)
    assert rows["b"]["status"] == "fail" and "worse than the baseline's 0.2000" in rows["b"]["reasons"][0]
    assert rows["c"]["status"] == "fail" and "lost its ground truth" in rows["c"]["reasons"][0]


def test_merging_shards_gives_the_unsharded_summary(tmp_path):
    names = [f"e{i}" for i in range(5)]
    suite = Suite("s", [Entry("x", name=n) for n in names])
    rows = {}
    for i, n in enumerate(names):
        fake_entry_folder(tmp_path / "entries" / n, 0.1 * i, passed=i != 3)
        rows[n] = report.entry_row(suite, suite.entries[i], tmp_path / "entries" / n, {"rc": 0})
    whole = report.write_all(tmp_path / "whole", suite, [rows[n] for n in names], None, {}, False, False)
    costs = {n: float(i) for i, n in enumerate(names)}
    dirs = []
    for k in (1, 2):
        part = shard(suite.entries, costs, k, 2)
        report.write_all(tmp_path / f"s{k}", suite, [rows[e.name] for e in part], f"{k}/2", costs, False, False)
        dirs.append(str(tmp_path / f"s{k}"))
    assert regress_merge.main(["--in", *dirs, "--out", str(tmp_path / "merged")]) == 1     # e3 fails
    merged = json.loads((tmp_path / "merged" / "summary.json").read_text())
    for key in ("entries", "passed", "failed", "failures"):
        assert merged[key] == whole[key], key
    assert [r["name"] for r in merged["rows"]] == names
    assert len(ET.parse(tmp_path / "merged" / "results.xml").getroot().iter("testcase").__next__().attrib) > 0
    assert regress_merge.main(["--in", dirs[0], dirs[0], "--out", str(tmp_path / "m2")]) == 2   # twice: refused


def junit_cases(out: Path) -> dict:
    root = ET.parse(out / "results.xml").getroot()
    return {tc.get("name"): tc for tc in root.iter("testcase")}


@pytest.mark.verilator
@pytest.mark.icarus
def test_the_smoke_suite_runs_and_reports(tmp_path):
    need_sim("verilator")
    need_sim("icarus")
    out = tmp_path / "out"
    assert regress.main(["--suite", "smoke", "--out", str(out), "--jobs", "2"]) == 0
    cases = junit_cases(out)
    suite = load_suite("smoke")
    assert sorted(cases) == sorted(e.name for e in suite.entries)
    for tc in cases.values():
        props = {p.get("name"): p.get("value") for p in tc.iter("property")}
        for key in ("mismatches_vs_model", "pixels_per_clock", "build_s", "sim_s", "seed", "sim_pixels_per_s"):
            assert key in props, key
        assert props["mismatches_vs_model"] == "0" and tc.find("failure") is None
    page = (out / "index.html").read_text()
    summary = json.loads((out / "summary.json").read_text())
    for row in summary["rows"]:
        assert {"left", "gt", "disparity", "difference"} <= set(row["thumbs"]), row["name"]
        for path in row["thumbs"].values():
            assert (out / path).is_file() and f'src="{path}"' in page
    assert "| " + suite.entries[0].name in (out / "summary.md").read_text()


@pytest.mark.verilator
@pytest.mark.icarus
def test_a_planted_wrong_pixel_fails_that_entry_only(tmp_path):
    need_sim("verilator")
    need_sim("icarus")
    suite = tmp_path / "planted.toml"
    suite.write_text('[defaults]\nndisp = 16\nblock = 5\n'
                     '[[entry]]\npair = "synthetic:7:64x24"\nname = "clean"\n'
                     '[[entry]]\npair = "synthetic:7:64x24"\nname = "planted"\ncorrupt_output = "0,40,9"\n'
                     '[[entry]]\npair = "synthetic:7:64x24"\nname = "refused"\nblock = 8\n'
                     '[[entry]]\npair = "synthetic:11:48x16:12"\nname = "icarus"\nsim = "icarus"\n')
    out = tmp_path / "out"
    assert regress.main(["--suite", str(suite), "--out", str(out)]) == 1
    cases = junit_cases(out)
    assert cases["clean"].find("failure") is None and cases["icarus"].find("failure") is None
    planted = cases["planted"].find("failure")
    assert planted is not None and "first mismatch at (x=40, y=9)" in planted.get("message")
    assert "frame 0" in planted.get("message") and "ns (clock" in planted.get("message")
    refused = cases["refused"].find("failure")
    assert refused is not None and "--block 8: the block must be odd" in refused.get("message")
    summary = json.loads((out / "summary.json").read_text())
    assert sorted(summary["failures"]) == ["planted", "refused"]


def test_the_suites_folder_holds_only_suites_and_baselines():
    for p in SUITES_DIR.iterdir():
        assert p.suffix in (".toml", ".json"), p


def test_the_history_is_appended_and_plotted(tmp_path):
    suite = Suite("s", [Entry("x", name="e0")])
    out = tmp_path / "out"
    for bad in (0.2, 0.25):
        fake = tmp_path / f"run{bad}" / "entries" / "e0"
        fake_entry_folder(fake, bad)
        row = report.entry_row(suite, suite.entries[0], fake, {"rc": 0})
        report.write_all(out, suite, [row], None, {}, False, True)
    runs = [json.loads(line) for line in (out / "history.jsonl").read_text().splitlines()]
    assert [r["mean_bad_1px"] for r in runs] == [0.2, 0.25]
    page = (out / "index.html").read_text()
    assert "<svg" in page and "20.00 % to 25.00 %" in page


@pytest.mark.icarus
@pytest.mark.full
def test_debug_1_puts_the_failing_pixels_story_into_junit(tmp_path):
    """make regress DEBUG=1: the entry with a planted HDL fault is re-run by make debug, its JUnit failure
    text carries the signal table (the corrupted beat's row, mismatch 1) and its folder the windowed dump;
    the clean entry is left alone. An Icarus run of make debug's own test (tests/test_debug.py): full tier."""
    need_sim("icarus")
    suite = tmp_path / "debug.toml"
    suite.write_text('[defaults]\nndisp = 16\nblock = 5\nsim = "icarus"\n'
                     '[[entry]]\npair = "synthetic:3:40x16"\nname = "clean"\n'
                     '[[entry]]\npair = "synthetic:3:40x16"\nname = "planted"\nfault = "0,25,8"\n')
    out = tmp_path / "out"
    assert regress.main(["--suite", str(suite), "--out", str(out), "--debug", "1"]) == 1
    cases = junit_cases(out)
    assert cases["clean"].find("failure") is None
    text = cases["planted"].find("failure").text
    assert "make debug:" in text and "pixel (25, 8) of frame 0" in text
    assert "mismatch" in text and (out / "entries" / "planted" / "debug" / "waves.gtkw").is_file()
    assert not (out / "entries" / "clean" / "debug").exists()


def test_an_entry_passes_its_waveform_settings_to_make_sim(tmp_path):
    """waves, wave_scope and fault are entry settings like the others: make sim gets them as options."""
    from cli.regress import sim_argv

    suite = tmp_path / "w.toml"
    suite.write_text('[[entry]]\npair = "synthetic:3:40x16"\nwaves = 1\nwave_scope = "all"\nfault = "0,20,8"\n')
    entry = load_suite(str(suite)).entries[0]
    argv = sim_argv(entry, "p", tmp_path / "e")
    assert {"--waves=1", "--wave-scope=all", "--fault=0,20,8"} <= set(argv), argv
