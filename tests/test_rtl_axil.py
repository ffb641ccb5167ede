"""stereo_bm_axil, the AXI4-Lite top: its register interface, frames through it, the interrupt
(tb/benches/axil.py); the register map's generated files; the C header under cc -Wall -Werror."""
from __future__ import annotations

import shutil
import subprocess

import pytest

from cli import regmap
from tb import ports, runner

from .rtl_helpers import need_sim, unit_seed

PARAMS = {"MAX_WIDTH": 128, "NDISP": 16, "BLOCK": 5, "PREFILTER": 1, "INCREMENTAL": 1, "MIN_DISP_MAX": 16}


# the normalized prefilter's build: BUILD.PREFILTER_SIZE, and frames through the wrapper on that prefilter
NORMALIZED = {**PARAMS, "PREFILTER": 2, "PREFILTER_SIZE": 7}
# the left-right check's build with a negative minDisparity range: BUILD.LR_CHECK, BUILD_WIDTH.MIN_DISP_NEG,
# the LR_CHECK register changing between frames, a frame with MIN_DISP negative
LR = {**PARAMS, "LR_CHECK": 1, "MIN_DISP_MIN": -16}


@pytest.mark.parametrize("sim,params", [
    pytest.param("icarus", PARAMS, marks=pytest.mark.icarus, id="icarus"),
    pytest.param("verilator", PARAMS, marks=[pytest.mark.verilator, pytest.mark.full], id="verilator"),
    pytest.param("verilator", NORMALIZED, marks=[pytest.mark.verilator, pytest.mark.full], id="normalized-verilator"),
    pytest.param("verilator", LR, marks=pytest.mark.verilator, id="lr-check-verilator"),
])
def test_stereo_bm_axil(sim, params, tmp_path):
    """The wrapper's cocotb tests. The Verilator runs are builds of their own: the xsobel build for the same
    checks and the normalized build for BUILD.PREFILTER_SIZE and frames on that prefilter (full tier), the
    left-right check's for BUILD.LR_CHECK and frames whose LR_CHECK register differs."""
    need_sim(sim)
    seed = unit_seed()
    run = runner.run(sim, params, "tb.benches.axil", {"SBM_SEED": str(seed)}, test_dir=tmp_path,
                     toplevel="stereo_bm_axil", quick=True)
    assert run.passed, f"stereo_bm_axil tests failed (SBM_SEED={seed}); log and results.xml in {tmp_path}"


def test_the_generated_register_files_are_up_to_date():
    """rtl/stereo_bm_regs.vh, rtl/stereo_bm_regs.h, tb/regmap.py and the README's table are what
    make regmap writes from rtl/stereo_bm_regs.toml."""
    assert regmap.stale() == [], "run make regmap"


def test_the_settings_fields_are_as_wide_as_the_cores_ports():
    _, regs = regmap.load()
    by_name = {r.name: r for r in regs}
    for reg, port in (("CAP", "cap"), ("TEXTURE", "texture"), ("UNIQUENESS", "uniqueness"), ("FB", "fb")):
        assert by_name[reg].fields[0].width == ports.cfg_bits()[port], reg
    for reg in ("WIDTH", "HEIGHT"):
        assert by_name[reg].fields[0].width == ports.dim_bits(), reg


@pytest.mark.parametrize("text,message", [
    ('name = "x"\nprefix = "P"\nversion = [1, 0]\n[[register]]\nname = "A"\noffset = 2\naccess = "rw"\n'
     'fields = [{ name = "V", lsb = 0, width = 4 }]\n', "not a multiple of 4"),
    ('name = "x"\nprefix = "P"\nversion = [1, 0]\n[[register]]\nname = "A"\noffset = 0\naccess = "rw"\n'
     'fields = [{ name = "V", lsb = 0, width = 4 }, { name = "W", lsb = 3, width = 2 }]\n', "overlaps"),
    ('name = "x"\nprefix = "P"\nversion = [1, 0]\n[[register]]\nname = "A"\noffset = 0\naccess = "ro"\n'
     'fields = [{ name = "V", lsb = 0, width = 4, reset = 1 }]\n', "only rw fields"),
])
def test_a_bad_register_description_is_refused(tmp_path, text, message):
    path = tmp_path / "regs.toml"
    path.write_text(text)
    with pytest.raises(regmap.RegmapError, match=message):
        regmap.load(path)


def test_the_c_header_compiles_cleanly(tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler (cc) on PATH")
    src = tmp_path / "use.c"
    src.write_text('#include "stereo_bm_regs.h"\n#include <stdint.h>\n'
                   "uint32_t width_field(uint32_t v) {\n"
                   "  return (v & STEREO_BM_WIDTH_VALUE_MASK) >> STEREO_BM_WIDTH_VALUE_SHIFT;\n}\n"
                   "int main(void) { return (int)(STEREO_BM_FB_OFFSET + width_field(STEREO_BM_CAP_RESET)) - 0x24 - 31; }\n")
    r = subprocess.run([cc, "-Wall", "-Wextra", "-Werror", "-std=c99", f"-I{regmap.CH.parent}", str(src), "-o",
                        str(tmp_path / "use")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert subprocess.run([str(tmp_path / "use")]).returncode == 0
