"""The include layering of the public headers and of cuda/, checked on the #include lines.

include/raycode/ is layered core -> geom -> layout -> {build, traverse}: a header may include its
own layer and the layers below it; build and traverse do not include each other; the top-level
include/raycode/*.hpp may include any layer. A public header includes no private header (any
quoted include outside raycode/) and no header of a private dependency (assimp, zlib, Embree,
stb, ...), since an installed raycode offers neither. cuda/*.cu and cuda/*.hpp see only the
traverse, layout, geom and core headers (and each other).

Run by pytest, or alone: python3 tests/python/test_layering.py (exit 1 and one line per
violation when the layering is broken).
"""
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PUBLIC = ROOT / "include" / "raycode"
CUDA = ROOT / "cuda"

# What each layer of include/raycode/ may include; "" is the top level (include/raycode/*.hpp).
ALLOWED = {
    "core": {"core"},
    "geom": {"core", "geom"},
    "layout": {"core", "geom", "layout"},
    "build": {"core", "geom", "layout", "build"},
    "traverse": {"core", "geom", "layout", "traverse"},
    "": {"core", "geom", "layout", "build", "traverse", ""},
}
CUDA_ALLOWED = {"core", "geom", "layout", "traverse"}
# Headers of the private (link-only) dependencies and of the build-only tools.
PRIVATE_DEPS = ("assimp/", "zlib.h", "embree", "stb", "CLI/", "gtest/", "gmock/", "benchmark/")

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def includes(path):
    """(line number, '<' or '"', name) of every #include line of a file."""
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        m = INCLUDE.match(line)
        if m:
            yield n, m.group(1), m.group(2)


def raycode_layer(name):
    """The layer of "raycode/LAYER/x.hpp" ("" for "raycode/x.hpp"), or None for other names."""
    parts = name.split("/")
    if parts[0] != "raycode":
        return None
    return parts[1] if len(parts) > 2 else ""


def public_violations():
    out = []
    for path in sorted(PUBLIC.rglob("*")):
        if path.suffix not in (".hpp", ".h", ".cuh", ".inl"):
            continue
        rel = path.relative_to(ROOT)
        layer = path.parent.relative_to(PUBLIC).as_posix()
        layer = "" if layer == "." else layer
        allowed = ALLOWED.get(layer)
        if allowed is None:
            out.append(f"{rel}: is in include/raycode/{layer}/, which is not a layer")
            continue
        for n, kind, name in includes(path):
            target = raycode_layer(name)
            where = f"{rel}:{n}: includes {kind}{name}{'>' if kind == '<' else kind}"
            if target is None:
                if kind == '"':
                    out.append(f"{where}, a private header (not under include/raycode/)")
                elif name.startswith(PRIVATE_DEPS):
                    out.append(f"{where}, a header of a private dependency")
            elif not (PUBLIC.parent / name).is_file():
                out.append(f"{where}, which does not exist under include/")
            elif target not in allowed:
                out.append(f"{where}: layer '{layer or 'top'}' may not include layer '{target or 'top'}'")
    return out


def cuda_violations():
    out = []
    for path in sorted(list(CUDA.glob("*.cu")) + list(CUDA.glob("*.hpp")) + list(CUDA.glob("*.cuh"))):
        rel = path.relative_to(ROOT)
        for n, kind, name in includes(path):
            where = f"{rel}:{n}: includes {kind}{name}{'>' if kind == '<' else kind}"
            target = raycode_layer(name)
            if target is not None:
                if target not in CUDA_ALLOWED:
                    out.append(f"{where}: cuda/ may include only the {', '.join(sorted(CUDA_ALLOWED))} headers")
            elif kind == '"' and not (CUDA / name).is_file():
                out.append(f"{where}, a private header outside cuda/")
    return out


def test_public_headers_keep_the_layering():
    bad = public_violations()
    assert not bad, "layering violations:\n" + "\n".join(bad)


def test_cuda_sees_only_traverse_layout_geom_core():
    bad = cuda_violations()
    assert not bad, "layering violations:\n" + "\n".join(bad)


if __name__ == "__main__":
    bad = public_violations() + cuda_violations()
    print("\n".join(bad) if bad else "layering: ok")
    sys.exit(1 if bad else 0)
