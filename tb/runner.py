"""Build and run the RTL under cocotb_tools.runner: one build directory per simulator and parameter set."""
from __future__ import annotations

import fcntl
import functools
import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from models.pairs import PROJECT_ROOT

RTL_DIR = PROJECT_ROOT / "rtl"
BUILD_ROOT = PROJECT_ROOT / "build" / "sim"
TOPLEVEL = "stereo_bm_core"
STREAM_TOPLEVEL = "stream_harness"        # simulation-only wrapper for the stream mode (tb/benches/stream.py)
STREAM_HARNESS = Path(__file__).with_name("hdl") / "stream_harness.v"
STREAM_AW = 21                             # the harness memory's address bits under Verilator
STREAM_MAX_BEATS = 1 << STREAM_AW
STREAM_CLK_HALF_NS = 5                      # the harness's own clock: 10 ns (its CLK_HALF_NS, set from here)
PROBE_TOPLEVEL = "core_probe"               # the beat mode's toplevel in debugging runs (tb/hdl/core_probe.v)
PROBE_SOURCES = [Path(__file__).with_name("hdl") / n for n in ("core_probe.v", "sbm_probe.v")]
SIMULATORS = ("icarus", "verilator")


class SimulatorMissing(RuntimeError):
    pass


def rtl_sources() -> list[Path]:
    return sorted(RTL_DIR.glob("*.v"))


def check_simulator(sim: str) -> None:
    """Raise SimulatorMissing with what to install."""
    if sim not in SIMULATORS:
        raise ValueError(f"unknown simulator {sim!r}; choose one of {SIMULATORS}")
    if sim == "icarus" and not shutil.which("iverilog"):
        raise SimulatorMissing("Icarus Verilog not found: install it with 'apt-get install iverilog'")
    if sim == "verilator":
        use_venv_verilator()
        if not shutil.which("verilator"):
            raise SimulatorMissing("verilator not found on PATH: run through 'make' (it installs the PyPI "
                                   "wheel and a shim into .venv/bin), or put .venv/bin first on PATH")
        found = verilator_version()
        if found < MIN_VERILATOR:
            raise SimulatorMissing(
                f"{shutil.which('verilator')} is Verilator {found[0]}.{found[1]:03d}; cocotb 2 needs "
                f"{MIN_VERILATOR[0]}.{MIN_VERILATOR[1]:03d} or newer: run through 'make' (the PyPI wheel "
                "and its shim in .venv/bin), or put .venv/bin first on PATH")


MIN_VERILATOR = (5, 36)


@functools.cache
def verilator_fst_supported() -> bool:
    """Whether the C++ compiler finds lz4.h, which the FST trace writer of Verilator 5.048 includes."""
    r = subprocess.run(["c++", "-E", "-x", "c++", "-"], input="#include <lz4.h>\n", capture_output=True,
                       text=True)
    return r.returncode == 0


def use_venv_verilator() -> None:
    """Put the directory of this Python's Verilator shim (.venv/bin) first on PATH, so that a script run
    as .venv/bin/python never picks an older Verilator of the machine."""
    venv_bin = Path(sys.executable).parent
    if (venv_bin / "verilator").exists():
        parts = os.environ.get("PATH", "").split(os.pathsep)
        if parts[:1] != [str(venv_bin)]:
            os.environ["PATH"] = os.pathsep.join([str(venv_bin), *parts])


@functools.cache
def verilator_version() -> tuple[int, int]:
    """(major, minor) that `verilator --version` prints; (0, 0) when it prints none."""
    out = subprocess.run(["verilator", "--version"], capture_output=True, text=True).stdout
    m = re.search(r"Verilator (\d+)\.(\d+)", out)
    return (int(m.group(1)), int(m.group(2))) if m else (0, 0)


@dataclass
class RunResult:
    passed: bool
    build_s: float
    sim_s: float
    build_dir: Path
    waves: Path | None


def build_dir_for(sim: str, params: dict, waves: bool) -> Path:
    key = json.dumps({"sim": sim, "params": params, "waves": waves}, sort_keys=True)
    tag = "-".join(f"{k}{v}" for k, v in sorted(params.items()))
    return BUILD_ROOT / f"{sim}-{tag}-{'w' if waves else 'n'}-{hashlib.sha1(key.encode()).hexdigest()[:6]}"


def _wave_format(sim: str, waves: bool) -> str | None:
    return ("fst" if verilator_fst_supported() else "vcd") if (waves and sim == "verilator") else None


# WAVE_SCOPES: "core" traces the wrappers, the probe, the core's own signals and those of the modules the
# save file shows (cli/waves.py: the input control, the window, the decision); the modules inside the
# datapath's lanes (the cost's lane groups, the argmin tree, the delay lines, the RAMs, the divider) are
# most of a dump's size (three quarters of the signal changes on a 16-disparity core) and are left out
# under Verilator (a control file of tracing_off per file); "all" traces everything. Icarus dumps all.
WAVE_SCOPES = ("core", "all")
UNTRACED_FILES = ("sbm_argmin.v", "sbm_cost_inc.v", "sbm_cost.v", "sbm_adder_tree.v", "sbm_lut_delay.v",
                  "sbm_delay.v", "sbm_divider.v", "sbm_sdp_ram.v", "sbm_rowhist.v", "sbm_uniq.v")

# verilated.mk puts $(OBJCACHE) before each compile: tb/objcache.py serves Verilator's and cocotb's runtime
# objects from build/sim/objcache (a user's own OBJCACHE, for example ccache, is left in place)
OBJCACHE_COMMAND = " ".join(shlex.quote(a) for a in (sys.executable, str(Path(__file__).with_name("objcache.py"))))

# verilated.mk's optimisation levels for a quick build (run(quick=True))
QUICK_CXX_OPT = "OPT_FAST=-O0 OPT_SLOW=-O0 OPT_GLOBAL=-O0"


# make coverage (cli/coverage.py) sets COVERAGE_ENV to a folder: Verilator builds then carry line, toggle and
# user coverage (COVERAGE_ARGS, a build of their own) and every run writes its counts there as a .dat file.
COVERAGE_ENV = "SBM_COVERAGE_DIR"
COVERAGE_ARGS = ["--coverage-line", "--coverage-toggle", "--coverage-user"]


def coverage_dir() -> Path | None:
    value = os.environ.get(COVERAGE_ENV)
    return Path(value).resolve() if value else None


def _build_dir(sim: str, params: dict, toplevel: str, timing: bool, waves: bool, quick: bool = False,
               wave_scope: str = "core") -> Path:
    wave_format = _wave_format(sim, waves)
    if waves and sim == "icarus":
        wave_format = "fst-window"      # the windowed dump module (_windowed_icarus) is part of the build
    elif wave_format:
        wave_format += f"-window-{wave_scope}"     # the patched main and the traced scope too
    extra_key = {**({"timing": 1} if timing else {}), **({"wave": wave_format} if wave_format else {}),
                 **({"opt": "quick"} if quick else {}),
                 **({"coverage": 1} if sim == "verilator" and coverage_dir() else {})}
    return build_dir_for(sim, {"top": toplevel, **params, **extra_key}, waves)


PUBLIC_PORTS_VLT = Path(__file__).with_name("public_ports.vlt")


def _lean_verilator(toplevel: str, wave_scope: str = "core"):
    """cocotb's Verilator runner with --public-flat-rw replaced by a control file that makes only the
    top-level ports public (the whole-design flag costs 12x in simulation speed on this core), and, in a
    waved build, cocotb's main (verilator.cpp) with a dump window (windowed_verilator_main)."""
    from cocotb_tools.runner import Verilator

    class LeanVerilator(Verilator):
        def _build_command(self):
            cmds = super()._build_command()
            vlt = self.build_dir / "public_ports.vlt"
            vlt.write_text(PUBLIC_PORTS_VLT.read_text().replace("stereo_bm_core", toplevel))
            cmds[0] = [c for c in cmds[0] if c != "--public-flat-rw"] + [str(vlt)]
            if self.waves:
                main = self.build_dir / "verilator_windowed.cpp"
                cmds[0] = [str(windowed_verilator_main(main)) if c.endswith("/verilator/verilator.cpp") else c
                           for c in cmds[0]]
                if wave_scope == "core":
                    off = self.build_dir / "trace_scope.vlt"
                    off.write_text("`verilator_config\n" + "".join(f'tracing_off -file "*/{n}"\n'
                                                                      for n in UNTRACED_FILES))
                    cmds[0].append(str(off))
            return cmds

    return LeanVerilator()


WAVE_FROM_ENV, WAVE_TO_ENV = "SBM_WAVE_FROM_PS", "SBM_WAVE_TO_PS"


def windowed_verilator_main(dest: Path) -> Path:
    """cocotb's Verilator main, written to dest with its trace dump limited to the simulation times
    [$SBM_WAVE_FROM_PS, $SBM_WAVE_TO_PS] (picoseconds; either may be absent). Verilator 5.048 ignores
    $dumpoff / $dumpon, so the window is kept in the loop that calls the trace's dump(); the first dump
    inside the window writes every signal's value."""
    import cocotb_tools.config

    text = (cocotb_tools.config.share_dir / "lib" / "verilator" / "verilator.cpp").read_text()
    edits = [
        ("static verilated_trace_t *tfp;",
         "static verilated_trace_t *tfp;\n"
         "static vluint64_t sbm_wave_from = 0, sbm_wave_to = ~static_cast<vluint64_t>(0);"),
        ("    Verilated::traceEverOn(true);\n",
         "    Verilated::traceEverOn(true);\n"
         f'    if (const char *s = std::getenv("{WAVE_FROM_ENV}")) sbm_wave_from = std::strtoull(s, nullptr, 10);\n'
         f'    if (const char *s = std::getenv("{WAVE_TO_ENV}")) sbm_wave_to = std::strtoull(s, nullptr, 10);\n'),
        ("        if (tfp) {\n            tfp->dump(main_time);",
         "        if (tfp && main_time >= sbm_wave_from && main_time <= sbm_wave_to) {\n"
         "            tfp->dump(main_time);"),
    ]
    for old, new in edits:
        if text.count(old) != 1:
            raise RuntimeError(f"cocotb's verilator.cpp has changed: cannot place the dump window at {old!r}")
        text = text.replace(old, new)
    text = "#include <cstdlib>\n" + text
    if not dest.exists() or dest.read_text() != text:
        dest.write_text(text)
    return dest


def _windowed_icarus():
    """cocotb's Icarus runner whose dump module opens the file named by +dumpfile_path and keeps the dump
    to the window +SBM_WAVE_FROM_PS .. +SBM_WAVE_TO_PS ($dumpoff / $dumpon, which Icarus 11 honours)."""
    from cocotb_tools.runner import Icarus

    class WindowedIcarus(Icarus):
        def _create_iverilog_dump_file(self) -> None:
            default = str(self.build_dir / f"{self.hdl_toplevel}.fst").replace("\\", "\\\\").replace('"', '\\"')
            self.iverilog_dump_file.write_text(f"""`timescale 1ps/1ps
module cocotb_iverilog_dump();
    reg [8*1024-1:0] path;
    reg [63:0] from_ps, to_ps;
    initial begin
        if (!$value$plusargs("dumpfile_path=%s", path)) path = "{default}";
        if (!$value$plusargs("{WAVE_FROM_ENV}=%d", from_ps)) from_ps = 0;
        if (!$value$plusargs("{WAVE_TO_ENV}=%d", to_ps)) to_ps = 64'hFFFF_FFFF_FFFF_FFFF;
        $dumpfile(path);
        $dumpvars(0, {self.hdl_toplevel});
        if (from_ps > 0) begin
            $dumpoff;
            #(from_ps) $dumpon;
        end
        if (to_ps != 64'hFFFF_FFFF_FFFF_FFFF) begin
            #(to_ps - from_ps) $dumpoff;
        end
    end
endmodule
""")

    return WindowedIcarus()


def run(sim: str, params: dict, test_module: str, env: dict, waves: bool = False,
        testcase: str | None = None, test_dir: Path | None = None, toplevel: str = TOPLEVEL,
        sources: list[Path] | None = None, timing: bool = False, on_phase=None, quick: bool = False,
        wave_window: tuple[int, int] | None = None, plusargs: list[str] | None = None,
        traced: bool | None = None, wave_scope: str = "core") -> RunResult:
    """Build (cached per parameter set) and run one cocotb test module; True when every test passed.
    The test module sees the HDL parameters as the JSON environment variable SBM_PARAMS.
    timing: the toplevel has delays of its own (a clock generator); Verilator builds it with --timing.
    on_phase: called with "build" and then "simulate" as each begins (for a command's progress lines).
    quick: Verilator's C++ compiled without optimisation (QUICK_CXX_OPT): about a third less build time, a
    slower model; for the small frames of most tests, where the build costs more than the simulation.
    wave_window: (from, to) in picoseconds of simulation time: the waveform holds that window only.
    plusargs: for the simulator (the probe's +SBM_EXPECTED, +SBM_FAULT_*).
    traced: build with the trace code (default: waves); a traced build runs without a dump when waves is
    False, so that the runs of one probe build with and without a waveform share it.
    wave_scope: WAVE_SCOPES, what a Verilator waveform holds."""
    from cocotb_tools.runner import get_runner

    check_simulator(sim)
    traced = waves if traced is None else (traced or waves)
    wave_format = _wave_format(sim, traced)
    quick = quick and sim == "verilator"
    if wave_scope not in WAVE_SCOPES:
        raise ValueError(f"unknown wave scope {wave_scope!r}; choose one of {WAVE_SCOPES}")
    bdir = _build_dir(sim, params, toplevel, timing, traced, quick, wave_scope)
    runner = _lean_verilator(toplevel, wave_scope) if sim == "verilator" else (_windowed_icarus() if traced else get_runner(sim))
    build_args = []
    if sim == "verilator":
        # -Werror-USERERROR: the RTL's parameter checks ($error at elaboration) stop the build despite -Wno-fatal
        build_args = ["-Wno-fatal", "-Werror-USERERROR", "-O3", "--x-assign", "fast", "--x-initial", "fast"]
        if timing:
            build_args += ["--timing"]
        if coverage_dir():
            build_args += COVERAGE_ARGS
        if traced:
            build_args += ["--trace-structs"] + (["--trace-fst"] if wave_format == "fst" else [])
            if wave_format == "vcd" and waves:
                print("note: Verilator's FST writer needs the lz4 headers (apt-get install liblz4-dev); "
                      "writing a VCD waveform (dump.vcd) instead", flush=True)
    fixes = verilator_make_fixes() if sim == "verilator" else ""
    if fixes and fixes not in os.environ.get("MAKEFLAGS", ""):
        os.environ["MAKEFLAGS"] = (os.environ.get("MAKEFLAGS", "") + " " + fixes).strip()
    t0 = time.time()
    if on_phase:
        on_phase("build")
    bdir.mkdir(parents=True, exist_ok=True)
    makeflags = os.environ.get("MAKEFLAGS", "")
    objcache = os.environ.get("OBJCACHE")
    if quick:
        os.environ["MAKEFLAGS"] = (makeflags + " " + QUICK_CXX_OPT).strip()
    if sim == "verilator" and objcache is None:
        os.environ["OBJCACHE"] = OBJCACHE_COMMAND   # the runtime compiled once per compile line
    try:
        with open(bdir.parent / f"{bdir.name}.lock", "w") as lock:   # parallel test workers share builds
            fcntl.flock(lock, fcntl.LOCK_EX)
            runner.build(
                sources=sources or rtl_sources(), includes=[RTL_DIR], hdl_toplevel=toplevel, parameters=params,
                build_dir=bdir, build_args=build_args, waves=traced, timescale=("1ns", "1ps"), always=False,
            )
    finally:
        os.environ["MAKEFLAGS"] = makeflags
        if objcache is None:
            os.environ.pop("OBJCACHE", None)
    build_s = time.time() - t0
    t1 = time.time()
    if on_phase:
        on_phase("simulate")
    xml = Path(test_dir or bdir).resolve() / "results.xml"
    plusargs = list(plusargs or [])
    env = dict(env)
    cov = coverage_dir()
    if cov is not None and sim == "verilator":
        cov.mkdir(parents=True, exist_ok=True)
        run_id = hashlib.sha1(f"{test_dir or bdir}:{testcase}:{time.time_ns()}:{os.getpid()}".encode()).hexdigest()[:12]
        plusargs.append(f"+verilator+coverage+file+{cov / f'{toplevel}-{run_id}.dat'}")
    if waves and sim == "icarus" and test_dir is not None:
        plusargs.append(f"+dumpfile_path={Path(test_dir).resolve() / 'dump.fst'}")
    if waves and wave_window is not None:
        lo, hi = (max(0, int(v)) for v in wave_window)
        if sim == "icarus":
            plusargs += [f"+{WAVE_FROM_ENV}={lo}", f"+{WAVE_TO_ENV}={hi}"]
        else:
            env.update({WAVE_FROM_ENV: str(lo), WAVE_TO_ENV: str(hi)})
    try:
        runner.test(
            test_module=test_module, hdl_toplevel=toplevel, build_dir=bdir, test_dir=test_dir or bdir,
            extra_env={"SBM_PARAMS": json.dumps(params), **env}, waves=waves, testcase=testcase, results_xml=str(xml),
            plusargs=plusargs,
        )
    except SystemExit:
        # Under pytest the cocotb runner exits on a failing test; the caller reports the scoreboard's
        # findings from the result file instead of a bare "SystemExit: 1".
        pass
    sim_s = time.time() - t1
    passed = xml.exists() and _all_passed(xml)
    wave = None
    if waves:
        for cand in [(test_dir or bdir) / "dump.fst", bdir / f"{toplevel}.fst", bdir / "dump.fst",
                     (test_dir or bdir) / "dump.vcd", bdir / "dump.vcd"]:
            if cand.exists():
                wave = cand
                break
        # Icarus (cocotb's dump module) writes into the build folder, which every run of the same build
        # shares: the dump belongs to this run's folder
        if wave is not None and test_dir is not None and wave.parent != Path(test_dir):
            moved = Path(test_dir) / f"dump{wave.suffix}"
            shutil.move(str(wave), moved)
            wave = moved
    return RunResult(passed, build_s, sim_s, bdir, wave)


MODES = ("beat", "stream")


def run_job(sim: str, params: dict, env: dict, mode: str = "beat", beats: int = 0, waves: bool = False,
            test_dir: Path | None = None, on_phase=None, quick: bool = False, probe: bool = False,
            wave_window: tuple[int, int] | None = None, plusargs: list[str] | None = None,
            wave_scope: str = "core") -> RunResult:
    """Run a job file (tb/job.py, named in env) through the core. mode "beat": tb.benches.core, every beat
    driven and sampled from Python; "stream": tb.benches.stream on the stream harness, which needs the job's
    total beat count for its memory. Icarus initialises every memory word (seconds for 2^21), so it gets
    just enough; Verilator keeps the largest, one build for every job.
    probe: the build holds tb/hdl/sbm_probe.v (waveform annotations, the test-only fault) and the trace code
    (one build for the runs with and without a waveform): the beat mode's toplevel is then
    tb/hdl/core_probe.v, the stream harness is built with PROBE = 1."""
    build = _job_build(sim, params, mode, beats, probe)
    return run(sim, build["params"], build["module"], env, waves=waves, test_dir=test_dir, toplevel=build["top"],
               sources=build["sources"], timing=build["timing"], on_phase=on_phase, quick=quick,
               wave_window=wave_window, plusargs=plusargs, traced=probe, wave_scope=wave_scope)


def _job_build(sim: str, params: dict, mode: str, beats: int, probe: bool = False) -> dict:
    """The test module, toplevel, HDL parameters, sources and timing flag of a job's build in this mode."""
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r}; choose one of {MODES}")
    aw = STREAM_AW if sim == "verilator" else max(10, (beats - 1).bit_length())
    if mode == "beat":
        if probe:
            return {"module": "tb.benches.core", "top": PROBE_TOPLEVEL, "params": {**params, "EXP_AW": aw},
                    "sources": [*rtl_sources(), *PROBE_SOURCES], "timing": False}
        return {"module": "tb.benches.core", "top": TOPLEVEL, "params": params, "sources": None, "timing": False}
    return {"module": "tb.benches.stream", "top": STREAM_TOPLEVEL,
            "params": {**params, "AW": aw, "CLK_HALF_NS": STREAM_CLK_HALF_NS, **({"PROBE": 1} if probe else {})},
            "sources": [*rtl_sources(), STREAM_HARNESS, *(PROBE_SOURCES[1:] if probe else [])], "timing": True}


def is_built(sim: str, params: dict, mode: str = "beat", waves: bool = False, beats: int = 0,
             probe: bool = False, wave_scope: str = "core") -> bool:
    """Whether run_job would find this job's simulator build already made (its executable exists)."""
    build = _job_build(sim, params, mode, beats, probe)
    bdir = _build_dir(sim, build["params"], build["top"], build["timing"], waves or probe, False, wave_scope)
    return (bdir / (build["top"] if sim == "verilator" else "sim.vvp")).exists()


def verilator_make_fixes() -> str:
    """Make variable overrides for the Verilator wheel's verilated.mk.

    The PyPI wheel ships a verilated.mk configured on its build host: CFG_CXXFLAGS_PCH_I is empty, so the
    precompiled header is passed to g++ as a linker input and the C++ build fails ("Vtop__pch.h.fast:
    linker input file not found"). CFG_CXXFLAGS_COROUTINES is empty too, which a --timing build needs
    ("the coroutine header requires -fcoroutines"). Passed through MAKEFLAGS, which make treats as
    command-line overrides.
    """
    exe = shutil.which("verilator")
    if not exe:
        return ""
    for mk in Path(exe).resolve().parent.parent.glob("lib/python3*/site-packages/verilator/include/verilated.mk"):
        text = mk.read_text()
        fixes = []
        if "\nCFG_CXXFLAGS_PCH_I = \n" in text:
            fixes.append("CFG_CXXFLAGS_PCH_I=-include")
        if "\nCFG_CXXFLAGS_COROUTINES = \n" in text:
            fixes.append("CFG_CXXFLAGS_COROUTINES=-fcoroutines")
        return " ".join(fixes)
    return ""


def _all_passed(xml_path: Path) -> bool:
    root = ET.parse(xml_path).getroot()
    cases = list(root.iter("testcase"))
    if not cases:
        return False
    return not any(c.find("failure") is not None or c.find("error") is not None for c in cases)
