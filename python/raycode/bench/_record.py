"""The run record: the machine, the commit, the rotation of the rounds, and the one JSON file a
run writes (its settings and every raw sample, from which `show` re-prints the tables)."""
from __future__ import annotations

import datetime
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any, Iterable, Sequence

#: Bumped when a field of run.json changes meaning; `show` refuses other versions.
SCHEMA = 1
#: The fields that name a series, in table order. Two series are paired when they come from
#: the same run: sample r of each ran in round r.
KEY_FIELDS = ("binary", "scene", "builder", "isa", "kind", "threads", "method")


def rotated(items: Sequence[Any], round_index: int) -> list[Any]:
    """The order of round r: the list rotated left by r, so that over len(items) rounds every
    item runs once in every position (no item always first after a pause, or always last)."""
    if not items:
        return []
    k = round_index % len(items)
    return list(items[k:]) + list(items[:k])


def machine() -> dict:
    """CPU model and cores (from /proc/cpuinfo where there is one) and the load average."""
    model = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = list(os.getloadavg())
    except OSError:
        load = None
    return {"cpu": model, "cores": os.cpu_count(), "load_average": load,
            "python": sys.version.split()[0]}


def git_commit(where: Path | None = None) -> str | None:
    """The commit of the checkout `where` is in (default: the one this file is in), with
    "-dirty" when its tracked files differ; None outside a checkout."""
    where = where or Path(__file__).resolve().parent
    try:
        run = lambda *a: subprocess.run(["git", "-C", str(where), *a], capture_output=True,
                                        text=True, check=True).stdout.strip()
        commit = run("rev-parse", "HEAD")
        dirty = run("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.CalledProcessError):
        return None
    return commit + ("-dirty" if dirty else "")


def new_run(mode: str, name: str, settings: dict, commit: str | None) -> dict:
    return {"schema": SCHEMA, "mode": mode, "name": name,
            "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "command": sys.argv[1:], "settings": settings, "machine": machine(),
            "raycode": {"commit": commit if commit is not None else git_commit()},
            "rounds": [], "series": []}


class Series:
    """The samples of every series of a run, each appended in its round."""

    def __init__(self) -> None:
        self._by_key: dict[tuple, dict] = {}

    def add(self, round_index: int, key: dict, seconds: float, **extra: Any) -> None:
        k = tuple(key[f] for f in KEY_FIELDS)
        s = self._by_key.get(k)
        if s is None:
            if round_index != 0:
                raise RuntimeError(f"series {key} first appeared in round {round_index}: "
                                   "every round must run every configuration")
            s = self._by_key[k] = {**{f: key[f] for f in KEY_FIELDS}, **extra, "seconds": []}
        if len(s["seconds"]) != round_index:
            raise RuntimeError(f"series {key}: sample {round_index} after "
                               f"{len(s['seconds'])} samples (a round ran it twice or skipped it)")
        s["seconds"].append(float(seconds))

    def check_complete(self, rounds: int) -> None:
        short = [s for s in self._by_key.values() if len(s["seconds"]) != rounds]
        if short:
            raise RuntimeError(f"{len(short)} series lack samples, e.g. {short[0]}")

    def as_list(self) -> list[dict]:
        return list(self._by_key.values())


def default_out(name: str) -> Path:
    """bench/results/NAME-YYYYMMDD/run.json of the checkout when run in one, else of the
    current folder."""
    root = Path(__file__).resolve().parents[3]
    base = root if (root / "bench" / "results").is_dir() else Path.cwd()
    return base / "bench" / "results" / f"{name}-{datetime.date.today():%Y%m%d}" / "run.json"


def write(run: dict, out: Path) -> Path:
    run["machine"]["load_average_end"] = machine()["load_average"]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(run, indent=1) + "\n")
    return out


def read(path: Path) -> dict:
    try:
        run = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        raise SystemExit(f"{path}: cannot read a run.json ({e})")
    if not isinstance(run, dict) or run.get("schema") != SCHEMA:
        found = run.get("schema") if isinstance(run, dict) else None
        raise SystemExit(f"{path}: not a run.json of this driver (schema {found!r}, "
                         f"this driver reads {SCHEMA})")
    return run


def values(series: Iterable[dict], field: str) -> list:
    """The distinct values of a key field in first-seen order."""
    out: list = []
    for s in series:
        if s[field] not in out:
            out.append(s[field])
    return out
