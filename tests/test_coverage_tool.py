"""make coverage's merging, waivers and verdict (cli/coverage.py) on hand-written coverage.dat records."""
from __future__ import annotations

from pathlib import Path

from cli import coverage
from models.pairs import PROJECT_ROOT

SKID = PROJECT_ROOT / "rtl" / "sbm_skid.v"
# the sample's lines: a branch on the line that loads m_valid (the waiver text below), a block five lines up
BR = next(i for i, t in enumerate(SKID.read_text().splitlines(), 1) if "m_valid    <= in_beat" in t)
BL, TG = BR - 5, BR - 10


def record(file: Path, line: int, kind: str, comment: str, count: int, hier: str = "top", span: str = "") -> str:
    page = {"toggle": "v_toggle", "line": "v_line", "branch": "v_branch"}[kind]
    fields = [("f", str(file)), ("l", str(line)), ("n", "3"), ("t", kind), ("page", f"{page}/x"),
              ("o", comment), *([("S", span)] if span else []), ("h", hier)]
    return "C '" + "".join(f"\x01{k}\x02{v}" for k, v in fields)[1:] + f"' {count}"


def write_dat(path: Path, records: list[str]) -> Path:
    path.write_text("# SystemC::Coverage-3\n" + "\n".join(records) + "\n")
    return path


def sample(tmp_path: Path) -> Path:
    dat = tmp_path / "out" / "dat"
    dat.mkdir(parents=True)
    write_dat(dat / "a.dat", [
        record(SKID, BL, "line", "block", 5, span=f"{BL}-{BL + 2}"),
        record(SKID, BR, "branch", "if", 3),
        record(SKID, BR, "branch", "else", 0),                       # never taken
        record(SKID, TG, "toggle", "g_l[0].skid_data[3]:0->1", 0, hier="top.a"),
        record(PROJECT_ROOT / "tb" / "hdl" / "core_probe.v", 10, "line", "block", 0),   # not rtl/
    ])
    write_dat(dat / "b.dat", [
        record(SKID, TG, "toggle", "g_l[1].skid_data[3]:0->1", 2, hier="top.b"),     # another lane: hit
        record(SKID, TG, "toggle", "skid_data[4]:1->0", 0),
    ])
    fcov = tmp_path / "out" / "fcov"        # a functional coverage database with its one bin hit
    fcov.mkdir()
    (fcov / "run.yml").write_text("sbm.a:\n  bins:_hits:\n    x: 1\n")
    return tmp_path / "out"


def test_runs_merge_over_lanes_and_files_outside_rtl_are_left_out(tmp_path):
    out = sample(tmp_path)
    counts = coverage.merge(sorted((out / "dat").glob("*.dat")))
    assert {p.file for p in counts} == {"sbm_skid.v"}
    toggles = {p.name: n for p, n in counts.items() if p.kind == "toggle"}
    assert toggles == {"g_l[*].skid_data[3]:0->1": 2, "skid_data[4]:1->0": 0}
    lines = sorted((p.line, p.name.split()[-1], n) for p, n in counts.items() if p.kind == "line")
    assert lines == [(BL, "block", 5), (BR, "else", 0), (BR, "if", 3)]


def test_unwaived_points_fail_and_waivers_pass(tmp_path, capsys):
    out = sample(tmp_path)
    none = tmp_path / "none.toml"
    none.write_text("")
    assert coverage.main(["--out", str(out), "--report-only", "--waivers", str(none)]) == 1
    text = capsys.readouterr().out
    assert f"not waived: sbm_skid.v:{BR} line" in text and "skid_data[4]:1->0" in text
    good = tmp_path / "good.toml"
    good.write_text('[[waiver]]\nkind = "toggle"\nfile = "sbm_skid.v"\nsignals = ["skid_data[4]:*"]\nreason = "r"\n'
                    '[[waiver]]\nkind = "line"\nfile = "sbm_skid.v"\ntexts = ["m_valid    <= in_beat"]\nreason = "r"\n')
    assert coverage.main(["--out", str(out), "--report-only", "--waivers", str(good)]) == 0
    info = (out / "coverage.info").read_text()
    assert f"SF:{SKID}" in info and f"DA:{BR},0" in info and f"DA:{BL},5" in info


def test_a_waiver_that_matches_nothing_uncovered_is_stale(tmp_path, capsys):
    out = sample(tmp_path)
    stale = tmp_path / "stale.toml"
    stale.write_text('[[waiver]]\nkind = "toggle"\nfile = "sbm_skid.v"\nsignals = ["*"]\nreason = "all"\n'
                     '[[waiver]]\nkind = "line"\nfile = "sbm_skid.v"\ntexts = ["m_valid    <= in_beat"]\nreason = "r"\n'
                     '[[waiver]]\nkind = "toggle"\nfile = "sbm_fifo.v"\nsignals = ["count*"]\nreason = "gone"\n')
    assert coverage.main(["--out", str(out), "--report-only", "--waivers", str(stale)]) == 1
    assert "stale waiver: toggle sbm_fifo.v 'count*' matches no uncovered point" in capsys.readouterr().out


def test_a_waiver_without_a_reason_is_refused(tmp_path, capsys):
    out = sample(tmp_path)
    bad = tmp_path / "bad.toml"
    bad.write_text('[[waiver]]\nkind = "toggle"\nfile = "sbm_skid.v"\nsignals = ["*"]\n')
    assert coverage.main(["--out", str(out), "--report-only", "--waivers", str(bad)]) == 2
    assert "needs kind" in capsys.readouterr().err


def test_no_data_is_an_error(tmp_path, capsys):
    assert coverage.main(["--out", str(tmp_path / "empty"), "--report-only"]) == 2
    assert "no coverage data" in capsys.readouterr().err


def test_a_function_waiver_covers_the_lines_of_that_function_only(tmp_path):
    window = PROJECT_ROOT / "rtl" / "sbm_window.v"
    lines = window.read_text().splitlines()
    inside = next(i for i, ln in enumerate(lines, 1) if "sobel = $signed" in ln)
    outside = next(i for i, ln in enumerate(lines, 1) if "g_n = {2*BLOCK*12{1'b0}};" in ln)
    dat = write_dat(tmp_path / "w.dat", [record(window, inside, "line", "block", 0),
                                         record(window, outside, "line", "block", 0)])
    waiver = coverage.Waiver("line", "sbm_window.v", "r", functions=["sobel"])
    res = coverage.apply_waivers(coverage.merge([dat]), [waiver])
    assert sorted(p.line for p in res.waived) == [inside]
    assert waiver.unused() == []


def test_cover_points_are_scored_and_waived_by_their_source_text(tmp_path):
    fifo = PROJECT_ROOT / "rtl" / "sbm_fifo.v"
    lines = fifo.read_text().splitlines()
    full = next(i for i, ln in enumerate(lines, 1) if "cover property" in ln and "&& full);" in ln)
    both = next(i for i, ln in enumerate(lines, 1) if "cover property" in ln and "do_wr && do_rd" in ln)
    rec = [record(fifo, full, "line", "cover", 0), record(fifo, both, "line", "cover", 7)]
    rec = [r.replace("\x01t\x02line\x01page\x02v_line/x", "\x01t\x02user\x01page\x02v_user/x") for r in rec]
    dat = write_dat(tmp_path / "u.dat", rec)
    counts = coverage.merge([dat])
    assert sorted((p.kind, p.line, n) for p, n in counts.items()) == [("user", full, 0), ("user", both, 7)]
    waiver = coverage.Waiver("user", "sbm_fifo.v", "r", texts=["&& full);"])
    res = coverage.apply_waivers(counts, [waiver])
    assert [p.line for p in res.waived] == [full] and waiver.unused() == []
