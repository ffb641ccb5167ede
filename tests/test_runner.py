"""The runner's simulator checks: an older Verilator that happens to be on PATH is refused with a clear
message instead of failing later inside cocotb's build."""
from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from tb import runner


def fake_verilator(folder: Path, version_line: str) -> None:
    exe = folder / "verilator"
    exe.write_text(f"#!/bin/sh\necho '{version_line}'\n")
    exe.chmod(0o755)


@pytest.fixture
def only_fake_on_path(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setattr(sys, "executable", str(tmp_path / "no-venv" / "python"))   # no shim beside Python
    runner.verilator_version.cache_clear()
    yield tmp_path
    runner.verilator_version.cache_clear()


def test_old_verilator_is_refused(only_fake_on_path):
    fake_verilator(only_fake_on_path, "Verilator 5.006 2023-01-22 rev (Debian 5.006-3)")
    with pytest.raises(runner.SimulatorMissing, match=r"Verilator 5\.006; cocotb 2 needs 5\.036"):
        runner.check_simulator("verilator")


def test_verilator_without_a_version_is_refused(only_fake_on_path):
    fake_verilator(only_fake_on_path, "Verilator")
    with pytest.raises(runner.SimulatorMissing, match="needs 5.036 or newer"):
        runner.check_simulator("verilator")


def test_new_enough_verilator_is_accepted(only_fake_on_path):
    fake_verilator(only_fake_on_path, "Verilator 5.048 2026-01-01")
    runner.check_simulator("verilator")
    assert runner.verilator_version() == (5, 48)


def test_the_venv_shim_comes_first(tmp_path, monkeypatch):
    venv_bin = tmp_path / "venv-bin"
    venv_bin.mkdir()
    fake_verilator(venv_bin, "Verilator 5.048")
    monkeypatch.setattr(sys, "executable", str(venv_bin / "python"))
    monkeypatch.setenv("PATH", "/usr/bin:/bin")
    runner.use_venv_verilator()
    assert os.environ["PATH"].split(os.pathsep)[0] == str(venv_bin)
