"""A compiler wrapper that compiles Verilator's and cocotb's runtime sources once per compile line.

Every Verilator build compiles the same runtime (verilated.cpp, verilated_vpi.cpp, verilated_threads.cpp,
cocotb's verilator.cpp, ...) into its own folder again: about 40 % of a build's C++ time, for objects that
depend only on the compile line, never on the design. verilated.mk puts $(OBJCACHE) before every compile,
and tb/runner.py sets OBJCACHE to this script, so a compile line arrives here as

    python objcache.py c++ <flags> -c -o verilated.o /abs/path/verilated.cpp

A compile is served from the cache only when it is a runtime compile: one source given by an absolute path
(the design's own files are relative to the build folder), -c, -o <object> and -MMD (so the compiler writes
the dependency file that validates the entry). The key is the whole command line plus the compiler's path
and modification time; an entry is used only while every file its dependency file names is an absolute path
older than the entry, which is make's own rule. Everything else runs the compiler unchanged.

The cache lives in build/sim/objcache (make clean removes it); entries are written to a temporary name and
renamed, so two test workers compiling the same object at once both end with a whole file.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

CACHE_DIR = Path(__file__).resolve().parent.parent / "build" / "sim" / "objcache"
SOURCE_SUFFIXES = (".cpp", ".cc", ".c")


def runtime_compile(args: list[str]) -> tuple[str, str] | None:
    """(source, object) when args (without the compiler) compile one absolute-path source with -MMD."""
    if "-c" not in args or "-MMD" not in args or "-o" not in args:
        return None
    i = args.index("-o")
    if i + 1 >= len(args) or not args[i + 1].endswith(".o"):
        return None
    sources = [a for a in args if a.endswith(SOURCE_SUFFIXES) and not a.startswith("-")]
    if len(sources) != 1 or not os.path.isabs(sources[0]):
        return None
    return sources[0], args[i + 1]


def cache_key(compiler: str, args: list[str]) -> str:
    exe = shutil.which(compiler) or compiler
    try:
        stamp = f"{os.path.realpath(exe)}:{os.stat(exe).st_mtime_ns}"
    except OSError:
        stamp = exe
    return hashlib.sha256("\0".join([stamp, compiler, *args]).encode()).hexdigest()[:32]


def dependencies(dep_text: str) -> list[str]:
    """The prerequisites of a make dependency file written by -MMD (its first rule)."""
    body = dep_text.replace("\\\n", " ").split("\n", 1)[0]
    _, _, deps = body.partition(":")
    return deps.split()


def entry_valid(obj: Path, dep: Path) -> bool:
    if not (obj.exists() and dep.exists()):
        return False
    made = obj.stat().st_mtime_ns
    for d in dependencies(dep.read_text()):
        if not os.path.isabs(d):
            return False
        try:
            if os.stat(d).st_mtime_ns > made:
                return False
        except OSError:
            return False
    return True


def _install(src: Path, dst: Path) -> None:
    tmp = dst.with_name(f".{dst.name}.{os.getpid()}.tmp")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


def main(argv: list[str]) -> int:
    if not argv:
        print("usage: objcache.py <compiler> <arguments>", file=sys.stderr)
        return 2
    compiler, args = argv[0], argv[1:]
    found = runtime_compile(args)
    if found is None:
        return subprocess.call(argv)
    _, obj = found
    dep = os.path.splitext(obj)[0] + ".d"
    key = cache_key(compiler, args)
    cached_obj, cached_dep = CACHE_DIR / f"{key}.o", CACHE_DIR / f"{key}.d"
    if entry_valid(cached_obj, cached_dep):
        _install(cached_obj, Path(obj))
        _install(cached_dep, Path(dep))
        return 0
    rc = subprocess.call(argv)
    if rc == 0 and os.path.exists(dep) and all(os.path.isabs(d) for d in dependencies(Path(dep).read_text())):
        CACHE_DIR.mkdir(parents=True, exist_ok=True)
        _install(Path(dep), cached_dep)   # the dependency file first: an object without it is never used
        _install(Path(obj), cached_obj)
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
