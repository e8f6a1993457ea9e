#!/usr/bin/env python3
"""Compares two snapshots of scripts/snapshot.sh: hits files byte for byte, and every field of
the info and stats JSON except timings and peak memory. Prints each difference; exit 1 if any.
    scripts/snapshot_diff.py OLD NEW"""
import json
import sys
from pathlib import Path

IGNORED = {"build_ms", "seconds", "rays_per_s", "peak_bytes", "device", "threads", "repeats"}


def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in IGNORED}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v


def main(old: Path, new: Path) -> int:
    diffs = 0
    names = sorted({p.name for p in old.iterdir()} | {p.name for p in new.iterdir()})
    for name in names:
        a, b = old / name, new / name
        if not a.exists() or not b.exists():
            print(f"only in {'new' if b.exists() else 'old'}: {name}")
            diffs += 1
        elif name.endswith(".json"):
            ja, jb = strip(json.loads(a.read_text())), strip(json.loads(b.read_text()))
            if ja != jb:
                print(f"differs: {name}")
                diffs += 1
        elif a.read_bytes() != b.read_bytes():
            print(f"differs: {name}")
            diffs += 1
    print(f"{len(names)} files compared, {diffs} differ")
    return 1 if diffs else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(Path(sys.argv[1]), Path(sys.argv[2])))
