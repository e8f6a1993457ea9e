"""python -m raycode.report DIR [--jobs N]: the page of a `raycode report` folder. Bad input ends
with one line `raycode.report: error: ...` on stderr and exit 1, with nothing written."""
from __future__ import annotations

import argparse
import os
import sys

PROG = "raycode.report"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog=PROG, description="Write the page (index.html, plots/, findings.json) of a "
                                 "`raycode report` folder from its results.json, which it only reads.")
    ap.add_argument("dir", help="the folder of `raycode report --out` (holds results.json and img/)")
    ap.add_argument("--jobs", "-j", type=int, default=os.cpu_count() or 1, metavar="N",
                    help="processes that draw the plots (default: the cores, %(default)s here)")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        ap.error("--jobs must be at least 1")
    try:
        from .page import build
        from .schema import ReportError
    except ImportError as e:
        print(f"{PROG}: error: {e} (the page needs the extra: pip install 'raycode[report]', or "
              "scripts/requirements.txt)", file=sys.stderr)
        return 1

    try:
        page = build(args.dir, workers=args.jobs)
    except (ReportError, OSError) as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    print(page)
    return 0


if __name__ == "__main__":
    sys.exit(main())
