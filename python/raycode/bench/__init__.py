"""The study driver: `python -m raycode.bench` times configurations in interleaved rounds, writes
one JSON file per run with every raw sample, and prints the paired speed ratios of
raycode._ratio (docs/bench.md is the manual).

Modes: `cli` times the `raycode bench` subcommand (one or two binaries), `python` the Python
module against its peers in one process, `peers` the Open3D-style calls against Open3D,
embreex, fcpw, warp-lang and Mitsuba in one process, `show` re-prints the tables of a saved
run. The `cli` and `show` modes need only numpy, not the compiled extension.
"""
