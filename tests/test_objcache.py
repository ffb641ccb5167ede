"""tb/objcache.py: runtime objects served from the cache only while their compile line and dependencies hold.

A fake compiler (a shell script) counts its calls and writes an object and a -MMD dependency file naming the
source and the headers the test chooses, so each rule is seen without a real C++ build.
"""
from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from tb import objcache

FAKE_CC = """#!/bin/sh
# fake compiler: -o <obj> ... <source>; writes <obj> (the source's text) and <obj>.d naming $DEPS
echo x >> "$CALLS"
out=""; prev=""
for a in "$@"; do [ "$prev" = "-o" ] && out="$a"; prev="$a"; src="$a"; done
[ -n "$FAIL" ] && exit 1
cat "$src" > "$out"
printf '%s: %s %s\\n' "$out" "$src" "$DEPS" > "${out%.o}.d"
"""


@pytest.fixture
def fake(tmp_path, monkeypatch):
    cc = tmp_path / "fakecc"
    cc.write_text(FAKE_CC)
    cc.chmod(0o755)
    src = tmp_path / "lib" / "runtime.cpp"
    header = tmp_path / "lib" / "runtime.h"
    src.parent.mkdir()
    src.write_text("runtime v1\n")
    header.write_text("header\n")
    work = tmp_path / "build"
    work.mkdir()
    calls = tmp_path / "calls"
    monkeypatch.setattr(objcache, "CACHE_DIR", tmp_path / "cache")
    monkeypatch.setenv("CALLS", str(calls))
    monkeypatch.setenv("DEPS", str(header))
    monkeypatch.chdir(work)

    def compile_(source: str | Path = src, flags=("-O2",)) -> int:
        return objcache.main([str(cc), *flags, "-MMD", "-c", "-o", "runtime.o", str(source)])

    def n_calls() -> int:
        return len(calls.read_text().split()) if calls.exists() else 0

    return {"compile": compile_, "calls": n_calls, "src": src, "header": header, "work": work}


def test_a_second_identical_compile_comes_from_the_cache(fake):
    assert fake["compile"]() == 0
    (fake["work"] / "runtime.o").unlink()
    assert fake["compile"]() == 0
    assert fake["calls"]() == 1
    assert (fake["work"] / "runtime.o").read_text() == "runtime v1\n"
    assert (fake["work"] / "runtime.d").exists()


def test_another_compile_line_is_another_entry(fake):
    fake["compile"](flags=("-O2",))
    fake["compile"](flags=("-O0",))
    assert fake["calls"]() == 2


def test_a_newer_dependency_invalidates_the_entry(fake):
    fake["compile"]()
    time.sleep(0.01)
    fake["src"].write_text("runtime v2\n")
    later = time.time() + 5
    os.utime(fake["header"], (later, later))
    fake["compile"]()
    assert fake["calls"]() == 2
    assert (fake["work"] / "runtime.o").read_text() == "runtime v2\n"


def test_a_relative_source_always_runs_the_compiler(fake):
    Path("design.cpp").write_text("design\n")
    fake["compile"]("design.cpp")
    fake["compile"]("design.cpp")
    assert fake["calls"]() == 2
    assert not list(objcache.CACHE_DIR.glob("*.o"))


def test_a_source_that_reads_a_design_header_is_not_stored(fake, monkeypatch):
    monkeypatch.setenv("DEPS", "Vtop.h")      # relative: a header of this build folder
    fake["compile"]()
    fake["compile"]()
    assert fake["calls"]() == 2


def test_a_failing_compile_returns_its_code_and_stores_nothing(fake, monkeypatch):
    monkeypatch.setenv("FAIL", "1")
    assert fake["compile"]() == 1
    monkeypatch.delenv("FAIL")
    assert fake["compile"]() == 0
    assert fake["calls"]() == 2


def test_dependency_file_parsing():
    text = "verilated.o: /a/verilated.cpp \\\n /a/verilated.h \\\n /a/b.h\n/a/verilated.h:\n"
    assert objcache.dependencies(text) == ["/a/verilated.cpp", "/a/verilated.h", "/a/b.h"]
