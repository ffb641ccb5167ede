"""The simulators' and compilers' output to a log file, with the simulation's progress lines echoed.

While active, file descriptors 1 and 2 (this process's and every child's: the Verilator build, the simulator)
go to the log; `say` writes to the terminal. A thread follows the log and prints the testbench's progress
lines ("progress: ...") on the terminal as they come. verbose=True leaves the output where it is.
"""
from __future__ import annotations

import os
import sys
import threading
from pathlib import Path

PROGRESS_MARK = "progress: "


class ToolOutput:
    def __init__(self, log: Path, verbose: bool = False, tail_lines: int = 30):
        self.log, self.verbose, self.tail_lines = log, verbose, tail_lines
        self._saved: tuple[int, int] | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def __enter__(self) -> ToolOutput:
        if self.verbose:
            return self
        sys.stdout.flush()
        sys.stderr.flush()
        self._saved = (os.dup(1), os.dup(2))
        fd = os.open(self.log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)
        self._thread = threading.Thread(target=self._follow, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        if self._saved is None:
            return
        sys.stdout.flush()
        sys.stderr.flush()
        self._stop.set()
        if self._thread:
            self._thread.join(timeout=5)
        os.dup2(self._saved[0], 1)
        os.dup2(self._saved[1], 2)
        for fd in self._saved:
            os.close(fd)
        self._saved = None

    def say(self, msg: str) -> None:
        """A line on the terminal, whether or not the output is redirected."""
        if self._saved is None:
            print(msg, flush=True)
        else:
            os.write(self._saved[0], (msg + "\n").encode())

    def tail(self) -> str:
        """The log's last lines, for a failed build or run."""
        if self.verbose or not self.log.exists():
            return ""
        lines = self.log.read_text(errors="replace").splitlines()[-self.tail_lines:]
        return f"---- last {len(lines)} lines of {self.log} ----\n" + "\n".join(lines)

    def _follow(self) -> None:
        with open(self.log, errors="replace") as f:
            while True:
                line = f.readline()
                if line:
                    i = line.find(PROGRESS_MARK)
                    if i >= 0:
                        self.say("simulate  : " + line[i + len(PROGRESS_MARK):].rstrip())
                    continue
                if self._stop.wait(0.5):
                    return
