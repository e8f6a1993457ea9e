#!/usr/bin/env bash
# The wheel others can install (docs/python.md, "Installing the wheel"): scikit-build-core packs
# the module of BUILD_DIR (`make python`'s build folder and configuration, so an up-to-date build
# compiles nothing again), then `auditwheel repair` copies oneTBB, assimp and the libraries they
# load into the wheel (raycode.libs/), points the extension at them, and tags it with PLAT.
#   scripts/build_wheel.sh [OUT_DIR]        (default dist/; env: PYTHON, BUILD_DIR, PLAT)
# PLAT is the oldest manylinux policy that Debian 12 (glibc 2.36) allows: the extension calls
# hypot@GLIBC_2.35 and oneTBB links dlopen and pthread_*@GLIBC_2.34, so auditwheel refuses
# manylinux_2_34 ("too-recent versioned symbols"). Named rather than left to auditwheel, so that a
# change which needs a newer glibc fails here instead of silently narrowing who can install it.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${1:-$ROOT/dist}
PYTHON=${PYTHON:-$ROOT/.venv/bin/python}
BUILD_DIR=${BUILD_DIR:-$ROOT/build/python}
PLAT=${PLAT:-manylinux_2_35_x86_64}
# auditwheel runs patchelf, which scripts/requirements.txt puts beside PYTHON
export PATH="$(dirname "$PYTHON"):$PATH"

start=$(date +%s)
mkdir -p "$OUT"
raw=$(mktemp -d "$OUT/.raw.XXXXXX")
trap 'rm -rf "$raw"' EXIT
rm -f "$OUT"/raycode-*.whl
"$PYTHON" -m pip wheel -q --no-build-isolation --no-deps -Cbuild-dir="$BUILD_DIR" -w "$raw" "$ROOT"
"$PYTHON" -m auditwheel repair --plat "$PLAT" -w "$OUT" "$raw"/raycode-*.whl
"$PYTHON" -m auditwheel show "$OUT"/raycode-*.whl
echo "build_wheel.sh: $(ls "$OUT"/raycode-*.whl) in $(($(date +%s) - start)) s"
