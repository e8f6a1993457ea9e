"""`raycode report` as an installed program: the binary holds no path of the checkout it was built
in, and an installed copy, run from elsewhere, draws its page with the Python that
RAYCODE_PYTHON names (here the one running the tests, which can import raycode.report)."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from module_support import ROOT, import_raycode

import_raycode()
pytest.importorskip("raycode.report", reason="raycode.report is not installed (make python)")

BIN = os.environ.get("RAYCODE_BIN")
pytestmark = pytest.mark.skipif(not BIN, reason="RAYCODE_BIN (the raycode CLI) is not set")


def test_binary_names_no_source_path():
    data = Path(BIN).read_bytes()
    assert str(ROOT).encode() not in data, f"{BIN} has {ROOT} compiled in"


def test_installed_report_runs_without_the_checkout(tmp_path):
    build_dir = Path(BIN).resolve().parents[1]
    prefix = tmp_path / "prefix"
    r = subprocess.run(["cmake", "--install", str(build_dir), "--prefix", str(prefix),
                        "--component", "Unspecified"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    installed = prefix / "bin" / "raycode"
    assert installed.is_file()
    out = tmp_path / "report"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["RAYCODE_PYTHON"] = sys.executable
    env["RAYCODE_CACHE"] = "off"
    r = subprocess.run([str(installed), "report", "--quick", "--scene", "proc:soup:300",
                        "--builder", "sah", "--methods", "stack-dist,wide8-raycode", "--out",
                        str(out)], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (out / "index.html").is_file()
    results = json.loads((out / "results.json").read_text())
    assert results["methods"] == ["stack-dist", "wide8-raycode"]
    assert (out / "findings.json").is_file()


def test_python_without_the_page_is_named_with_the_fix(tmp_path):
    env = {**os.environ, "RAYCODE_PYTHON": str(tmp_path / "no-such-python")}
    r = subprocess.run([BIN, "report", "--quick", "--scene", "proc:soup:200", "--out",
                        str(tmp_path / "r")], capture_output=True, text=True, env=env)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot import raycode.report" in lines[0], r.stderr
    assert not (tmp_path / "r" / "results.json").exists()
