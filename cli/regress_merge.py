"""`make regress-merge IN="dir1 dir2 .."`: shard outputs of `make regress SHARD=k/N` merged into one JUnit
file, one summary and one HTML report (each entry exactly once).

    python -m cli.regress_merge --in DIR [DIR ...] [--out out/regress-merged]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .regress_report import merge, summary_line


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="make regress-merge", description=__doc__.splitlines()[0])
    p.add_argument("--in", dest="dirs", nargs="+", required=True, help="the shards' OUT folders")
    p.add_argument("--out", default="out/regress-merged")
    a = p.parse_args(argv)
    try:
        summary = merge([Path(d) for d in a.dirs], Path(a.out).resolve())
    except (OSError, ValueError) as e:
        print(f"make regress-merge: error: {e}", file=sys.stderr)
        return 2
    print(summary_line(summary))
    print(f"report: {Path(a.out).resolve() / 'index.html'}")
    return 0 if summary["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
