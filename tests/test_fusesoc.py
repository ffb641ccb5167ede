"""The FuseSoC package (stereo_bm.core): FuseSoC's own lint target (Verilator -Wall through Edalize) and
its smoke simulation (Icarus, tb/hdl/axil_smoke_tb.v), run as a user of the package runs them."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from models.pairs import PROJECT_ROOT

from .rtl_helpers import need_sim


def fusesoc(target: str, build_root: Path) -> subprocess.CompletedProcess:
    exe = Path(sys.executable).with_name("fusesoc")
    if not exe.exists():
        pytest.skip("fusesoc is not installed in this environment (pyproject.toml pins it)")
    env = {**os.environ, "PATH": f"{exe.parent}{os.pathsep}{os.environ.get('PATH', '')}"}   # the Verilator shim
    return subprocess.run([str(exe), "--cores-root", str(PROJECT_ROOT), "run", "--build-root", str(build_root),
                           "--target", target, "::stereo_bm"], capture_output=True, text=True, env=env, timeout=600)


@pytest.mark.verilator
def test_the_fusesoc_lint_target_passes(tmp_path):
    need_sim("verilator")
    r = fusesoc("lint", tmp_path)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "Running" in r.stdout + r.stderr


@pytest.mark.icarus
def test_the_fusesoc_smoke_simulation_passes(tmp_path):
    need_sim("icarus")
    if not shutil.which("iverilog"):
        pytest.skip("Icarus Verilog is not installed")
    r = fusesoc("sim", tmp_path)
    assert r.returncode == 0 and "PASS" in r.stdout and "FAIL" not in r.stdout, r.stdout[-3000:] + r.stderr[-3000:]
