"""The formal proofs (tb/formal/*.sby, `make formal`): each passes on the RTL as it is, and each fails on a
copy of the RTL with a planted bug, so a proof that passes is one that could have failed."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from cli import formal
from models.pairs import PROJECT_ROOT


def need_tools() -> None:
    try:
        formal.check_tools()
    except formal.FormalError as e:
        pytest.skip(str(e))


def run(name: str, out: Path, root: Path = PROJECT_ROOT, only: list[str] | None = None) -> dict[str, formal.TaskResult]:
    return {r.task: r for r in formal.run_proof(root / "tb" / "formal" / f"{name}.sby", out, only)}


def planted(tmp_path: Path, module: str, old: str, new: str) -> Path:
    """A copy of rtl/ and tb/formal/ under tmp_path with ``old`` replaced by ``new`` in rtl/<module>.v."""
    shutil.copytree(PROJECT_ROOT / "rtl", tmp_path / "rtl")
    shutil.copytree(PROJECT_ROOT / "tb" / "formal", tmp_path / "tb" / "formal")
    src = tmp_path / "rtl" / f"{module}.v"
    text = src.read_text()
    assert text.count(old) == 1, f"the planted bug's anchor is not unique in {module}.v: {old!r}"
    src.write_text(text.replace(old, new))
    return tmp_path


@pytest.mark.parametrize("name,tasks", [
    ("sbm_skid", {"prove", "cover"}),
    ("sbm_fifo", {"prove", "cover"}),
    ("sbm_output", {"prove", "cover"}),
    ("sbm_const_mul", {"prove_box9", "prove_cross9", "prove_box5", "cover"}),
    # a bounded check of several minutes: full tier
    pytest.param("sbm_input_ctrl", {"bmc", "cover"}, marks=pytest.mark.full),
    pytest.param("sbm_input_ctrl_pf", {"bmc", "cover"}, marks=pytest.mark.full),
])
def test_proof_passes(name, tasks, tmp_path):
    need_tools()
    results = run(name, tmp_path)
    assert set(results) == tasks
    for r in results.values():
        assert r.status == "PASS", f"{name}/{r.task}: {r.status} {r.findings}"


PLANTED = [
    # the skid register's beat is dropped: the output takes the new beat when both are there
    pytest.param("sbm_skid", "prove", "if (load_out) m_data <= skid_valid ? skid_data : s_data;",
                 "if (load_out) m_data <= s_data;", id="sbm_skid"),
    # the accept's copy loaded every clock: it falls while the output is busy and the skid register empty
    pytest.param("sbm_skid", "prove", "else if (out_free || in_beat) rdy <= out_free;", "else rdy <= out_free;",
                 id="sbm_skid-rdy"),
    # a write into a full FIFO overwrites the oldest entry
    pytest.param("sbm_fifo", "prove", "wire do_wr = wr_en && !full;", "wire do_wr = wr_en;", id="sbm_fifo"),
    # teof on every line's last beat
    pytest.param("sbm_output", "prove", "first, last_x, last_x && last_y}", "first, last_x, last_x}",
                 id="sbm_output"),
    # a frame of one row never ends: the raster stays active after its last beat
    pytest.param("sbm_output", "prove", "if (last_y) active <= 1'b0;", "if (last_y && yo != 0) active <= 1'b0;",
                 id="sbm_output-one-row"),
    # the descriptor's stored bounds swapped: H - 2 where W - 2 belongs
    pytest.param("sbm_output", "prove", "h_e - TWO_E, w_e - TWO_E,", "w_e - TWO_E, h_e - TWO_E,",
                 id="sbm_output-desc-bounds"),
    # a negative digit of the constant added, not subtracted
    pytest.param("sbm_const_mul", "prove_box9", "(DG % 2 != 0) ? {OUT_W{1'b0}} - sh : sh;",
                 "(DG % 2 != 0) ? sh : sh;", id="sbm_const_mul"),
    # the fault flags not sticky: each clock's new faults replace the old ones
    pytest.param("sbm_input_ctrl", "bmc", "else err <= err | {", "else err <= {", id="sbm_input_ctrl"),
]


@pytest.mark.parametrize("name,task,old,new", PLANTED)
def test_a_planted_bug_fails_the_proof(name, task, old, new, tmp_path):
    need_tools()
    root = planted(tmp_path / "tree", name, old, new)
    results = run(name, tmp_path / "out", root, only=[task])
    assert set(results) == {task}
    r = results[task]
    assert r.status == "FAIL", f"{name}/{task} did not catch the planted bug: {r.status}"
    assert any(f.startswith("failed assertion") for f in r.findings), r.findings
    assert r.traces and Path(r.traces[0]).exists()


def test_cli_names_an_unknown_proof(capsys):
    assert formal.main(["no_such_block"]) == 2
    assert "no proof named no_such_block" in capsys.readouterr().err


def test_tasks_are_read_from_the_sby_file():
    tasks = formal.tasks_of(PROJECT_ROOT / "tb" / "formal" / "sbm_output.sby")
    assert [t for t in tasks] == [("prove", "prove", 16), ("cover", "cover", 24)]
    assert formal.tasks_of(PROJECT_ROOT / "tb" / "formal" / "sbm_input_ctrl.sby")[0][:2] == ("bmc", "bmc")
