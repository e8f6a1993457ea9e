"""python -m raycode.bench {cli,python,peers,show,cost} ... (docs/bench.md).

  cli     `raycode bench` in interleaved rounds over scenes × builders × ISAs, optionally two
          binaries (--against OLD_BIN); writes run.json and prints the ratio tables
  python  the Python module against Open3D and trimesh (+ embreex) in one process, in rounds
  peers   raycode's Open3D-style calls (rays, hit counts, all hits, closest points, distances)
          against Open3D, embreex, fcpw, warp-lang (CPU) and Mitsuba (llvm), in rounds
  show    the tables of a saved run.json
  cost    the cost model of docs/wide.md fitted to a saved cli run.json
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import _record


def _common(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--rounds", type=int, default=5,
                   help="interleaved rounds, the pairs of every ratio (default 5, the fewest "
                   "that get a verdict)")
    p.add_argument("--name", default=name, help=f"the run's name (default {name})")
    p.add_argument("--out", type=Path,
                   help="the run's JSON file (default bench/results/NAME-YYYYMMDD/run.json)")
    p.add_argument("--commit", help="the raycode commit timed, when git cannot tell it")
    p.add_argument("--baseline", help="the method the others are compared with "
                   "(default stack-dist; python: raycode auto)")


def parser() -> argparse.ArgumentParser:
    from . import _cli, _peers, _python
    ap = argparse.ArgumentParser(prog="python -m raycode.bench", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="mode", required=True)
    cli = sub.add_parser("cli", help="time the raycode CLI's bench subcommand")
    _common(cli, "bench")
    _cli.add_arguments(cli)
    py = sub.add_parser("python", help="time the Python module against its peers")
    _common(py, "python")
    _python.add_arguments(py)
    peers = sub.add_parser("peers", help="raycode's Open3D-style calls against the peers")
    _common(peers, "peers")
    _peers.add_arguments(peers)
    show = sub.add_parser("show", help="print the tables of a saved run")
    show.add_argument("run", type=Path)
    show.add_argument("--baseline", help="compare the methods with this one instead")
    cost = sub.add_parser("cost", help="fit the cost model of docs/wide.md to a saved cli run")
    cost.add_argument("run", type=Path)
    cost.add_argument("--threads", type=int, default=1, help="the thread count fitted (1)")
    return ap


def main(argv: list[str] | None = None) -> int:
    from . import _tables
    args = parser().parse_args(argv)
    if args.mode == "cost":
        from . import _cost
        print(_cost.table(_record.read(args.run), args.threads), end="")
        return 0
    if args.mode == "show":
        print(_tables.tables(_record.read(args.run), args.baseline), end="")
        return 0
    if args.rounds < 1:
        raise SystemExit("--rounds must be at least 1")
    if args.mode == "cli":
        from ._cli import main as run_mode
    elif args.mode == "peers":
        from ._peers import main as run_mode
    else:
        from ._python import main as run_mode
    run = run_mode(args)
    if args.baseline:
        run["settings"]["baseline"] = args.baseline
    out = _record.write(run, args.out or _record.default_out(args.name))
    print(_tables.tables(run), end="")
    print(f"\nrun written to {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
