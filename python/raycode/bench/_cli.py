"""The `cli` mode: `raycode bench` over scenes × builders × ISAs (× two binaries with
--against), in rounds. A configuration is one `raycode bench` call (one scene, builder, ISA and
binary: every method, ray kind and thread count of the run); round r calls every configuration
once, in the order rotated by r, and the methods of --methods rotated by r too ("all" becomes
the list the first call ran).
Sample r of every series is the call of round r, so all series of a run pair by round."""
from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from . import _record
from ._record import Series, rotated

#: `raycode bench` options taken as they are from the driver's own (the camera belongs to a
#: --scene, since it differs per scene).
PASSED = ("kinds", "width", "height", "threads_list", "repeat", "seed")


@dataclass(frozen=True)
class Config:
    binary: str  # "new" (--raycode) or "old" (--against)
    scene: str  # the scene path or proc: spec
    scene_args: tuple[str, ...]  # its own `raycode bench` options (camera)
    builder: str
    isa: str

    def label(self) -> str:
        return f"{self.binary} {Path(self.scene).name} {self.builder} {self.isa}"


def find_binary(given: str | None) -> str:
    """--raycode PATH, else $RAYCODE_BIN, else `raycode` on PATH."""
    path = given or os.environ.get("RAYCODE_BIN") or shutil.which("raycode")
    if not path or not Path(path).is_file():
        raise SystemExit(f"raycode bench: no raycode binary ({path or 'none on PATH'}); "
                         "give --raycode PATH or set RAYCODE_BIN")
    return str(Path(path).resolve())


def add_arguments(p) -> None:
    p.add_argument("--raycode", help="the raycode CLI (default $RAYCODE_BIN, else raycode on PATH)")
    p.add_argument("--against", metavar="OLD_BIN",
                   help="a second raycode CLI, timed in the same rounds: the tables add new × old")
    p.add_argument("--scene", action="append", required=True,
                   help="a scene and its own bench options, e.g. 'sponza.obj.gz --eye -14,3,0 "
                   "--at 0,4.5,0' (repeat for more scenes)")
    p.add_argument("--builders", default="sah", help="comma-separated (default sah)")
    p.add_argument("--isas", default="auto", help="comma-separated instruction sets of the wide "
                   "methods (default auto)")
    p.add_argument("--methods", default="all", help="method ids, comma-separated, or all")
    p.add_argument("--kinds", default="primary,diffuse")
    p.add_argument("--width", type=int, default=256)
    p.add_argument("--height", type=int, default=256)
    p.add_argument("--threads-list", default="1", help="as `raycode bench` (default 1)")
    p.add_argument("--repeat", type=int, default=1,
                   help="timed traces per call after a warm-up, the best counts (default 1: "
                   "the rounds give the spread)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--octant-dirs", action="store_true", help="also the 8 diagonal dir sets")
    p.add_argument("--no-embree", action="store_true", help="leave out the Embree rows")


def configs(args, binaries: dict[str, str]) -> list[Config]:
    out = []
    scenes = [shlex.split(spec)[0] for spec in args.scene]
    if len(set(scenes)) != len(scenes):  # a series is named by its scene, not by its options
        raise SystemExit("raycode.bench: a scene is given twice (--scene)")
    for spec in args.scene:
        words = shlex.split(spec)
        for b in binaries:
            for builder in args.builders.split(","):
                for isa in args.isas.split(","):
                    out.append(Config(b, words[0], tuple(words[1:]), builder, isa))
    return out


def command(binary: str, c: Config, args, methods: str, json_path: Path) -> list[str]:
    cmd = [binary, "bench", c.scene, *c.scene_args, "--builder", c.builder, "--isa", c.isa,
           "--methods", methods, "--json", str(json_path)]
    for opt in PASSED:
        cmd += ["--" + opt.replace("_", "-"), str(getattr(args, opt))]
    if args.octant_dirs:
        cmd.append("--octant-dirs")
    if args.no_embree:
        cmd.append("--no-embree")
    return cmd


def round_methods(methods: list[str] | None, round_index: int) -> str:
    """The --methods of round r: the list rotated by r; "all" until the list is known."""
    return "all" if methods is None else ",".join(rotated(methods, round_index))


def run_rounds(run: dict, args, binaries: dict[str, str], rounds: int) -> None:
    """Calls every configuration once per round and files each result row as sample r."""
    series = Series()
    cfgs = configs(args, binaries)
    embree = {}
    # "all" is the binary's list: the first call tells it, and the later rounds rotate it.
    methods_list = None if args.methods == "all" else args.methods.split(",")
    with tempfile.TemporaryDirectory(prefix="raycode-bench-") as tmp:
        out = Path(tmp) / "bench.json"
        for r in range(rounds):
            order = rotated(cfgs, r)
            methods = round_methods(methods_list, r)
            run["rounds"].append({"order": [c.label() for c in order], "methods": methods})
            for i, c in enumerate(order):
                print(f"round {r + 1}/{rounds}, {i + 1}/{len(order)}: {c.label()}",
                      file=sys.stderr, flush=True)
                cmd = command(binaries[c.binary], c, args, methods, out)
                done = subprocess.run(cmd, capture_output=True, text=True)
                if done.returncode != 0:
                    raise SystemExit(f"raycode bench failed ({done.returncode}): "
                                     f"{shlex.join(cmd)}\n{done.stdout}{done.stderr}")
                doc = json.loads(out.read_text())
                embree[c.binary] = doc.get("embree")
                if methods_list is None:
                    peers = doc.get("embree") or []
                    methods_list = list(dict.fromkeys(row["method"] for row in doc["results"]
                                                      if row["method"] not in peers))
                    methods = round_methods(methods_list, r)
                for row in doc["results"]:
                    key = {"binary": c.binary, "scene": c.scene, "builder": c.builder,
                           "isa": c.isa, "kind": row["kind"], "threads": row["threads"],
                           "method": row["method"]}
                    series.add(r, key, row["seconds"], rays=row["rays"],
                               triangles=row.get("triangles"), device=row.get("device"),
                               bytes=row.get("bytes"), triangle_bytes=row.get("triangle_bytes"),
                               counters=row.get("counters"), row_isa=row.get("isa"))
            run["rounds"][-1]["methods"] = methods
    series.check_complete(rounds)
    run["series"] = series.as_list()
    run["embree"] = embree


def main(args) -> dict:
    binaries = {"new": find_binary(args.raycode)}
    if args.against:
        binaries["old"] = find_binary(args.against)
    settings = {k: v for k, v in vars(args).items() if k not in ("func", "out", "commit")}
    settings["binaries"] = binaries
    if args.against:
        settings["reference"] = {"binary": "old"}
    # The commit of the checkout the binary was built in, when it is in one.
    commits = {b: _record.git_commit(Path(path).parent) for b, path in binaries.items()}
    run = _record.new_run("cli", args.name, settings, args.commit or commits["new"])
    run["raycode"]["binaries"] = {b: {"path": binaries[b], "commit": commits[b]} for b in binaries}
    run_rounds(run, args, binaries, args.rounds)
    return run
