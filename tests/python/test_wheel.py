"""The repaired wheel (make wheel: scripts/build_wheel.sh) as a user installs it: a fresh venv with
the wheel and its extra `report` from pip, outside the checkout. The extension loads the oneTBB
and assimp that the wheel bundles (ldd, and the process's own map), never the system's; the
quickstart runs; `python -m raycode.report` is in it; the wide methods' code is still chosen by
the CPU at run time although the wheel is not built for the host CPU.

`make test` builds the wheel first and sets RAYCODE_PYTHON_MODULE=required, so that a missing
wheel fails there; anywhere else it is a skip (make wheel). RAYCODE_WHEEL_DIR names the folder
(default dist/).
"""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from module_support import ROOT

WHEEL_DIR = Path(os.environ.get("RAYCODE_WHEEL_DIR", ROOT / "dist"))
# The libraries the wheel must carry: oneTBB and assimp, under the names their sonames start with.
BUNDLED = ("libtbb", "libassimp")


def repaired_wheel():
    wheels = sorted(WHEEL_DIR.glob("raycode-*manylinux*.whl"))
    if len(wheels) == 1:
        return wheels[0]
    why = f"{WHEEL_DIR} holds {len(wheels)} manylinux raycode wheels, not one (make wheel)"
    if os.environ.get("RAYCODE_PYTHON_MODULE") == "required":
        pytest.fail(why)
    pytest.skip(why)


def clean_env():
    """The environment without the checkout: nothing points Python at python/ or build/."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}


@pytest.fixture(scope="module")
def wheel():
    return repaired_wheel()


@pytest.fixture(scope="module")
def venv_python(wheel, tmp_path_factory):
    """A fresh venv (this Python's version, which the wheel was built for) with the wheel installed
    by pip, numpy and the report extra from the registry. The venv gets no pip of its own and no
    bytecode (this Python's pip installs into it): seconds less, the same files."""
    home = tmp_path_factory.mktemp("wheel_venv")
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(home / "venv")], check=True,
                   env=clean_env())
    py = home / "venv" / "bin" / "python"
    r = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q",
                        "--no-compile", "--disable-pip-version-check", f"{wheel}[report]"],
                       capture_output=True, text=True, env=clean_env())
    assert r.returncode == 0, r.stdout + r.stderr
    return py


def run_py(py, *args, cwd):
    return subprocess.run([str(py), *args], capture_output=True, text=True, cwd=cwd,
                          env=clean_env(), timeout=300)


def installed_extension(py, tmp_path):
    r = run_py(py, "-c", "import raycode._raycode as m; print(m.__file__)", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    ext = Path(r.stdout.strip())
    assert ext.is_relative_to(py.parents[1]) and ext.parent.parent.name == "site-packages", ext
    return ext


def test_wheel_names_its_manylinux_policy(wheel):
    tag = re.search(r"-(manylinux_\d+_\d+_x86_64)\.whl$", wheel.name)
    assert tag, wheel.name
    pytest.importorskip("auditwheel", reason="auditwheel is not installed (scripts/requirements.txt)")
    r = subprocess.run([sys.executable, "-m", "auditwheel", "show", str(wheel)], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f'"{tag.group(1)}"' in " ".join(r.stdout.split()), r.stdout


def test_extension_loads_the_bundled_oneTBB_and_assimp(venv_python, tmp_path):
    ext = installed_extension(venv_python, tmp_path)
    r = subprocess.run(["ldd", str(ext)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    resolved = {}
    for line in r.stdout.splitlines():
        m = re.match(r"\s*(\S+) => (.*?) \(0x", line)
        if m:
            resolved[m.group(1)] = m.group(2)
    assert "not found" not in r.stdout, r.stdout
    libs_dir = Path(os.path.realpath(ext.parent.parent / "raycode.libs"))
    for name in BUNDLED:
        found = {so: path for so, path in resolved.items() if so.startswith(name)}
        assert found, f"ldd names no {name}:\n{r.stdout}"
        for so, path in found.items():
            real = Path(os.path.realpath(path))
            assert real.parent == libs_dir, f"{so} resolves to {real}, not into {libs_dir}"
    # What ld.so maps when Python imports the module: every oneTBB and assimp from the wheel.
    maps = run_py(venv_python, "-c", "import raycode; print(open('/proc/self/maps').read())",
                  cwd=tmp_path)
    assert maps.returncode == 0, maps.stderr
    loaded = {line.split()[-1] for line in maps.stdout.splitlines() if "/lib" in line}
    ours = [Path(os.path.realpath(p)) for p in loaded if Path(p).name.startswith(BUNDLED)]
    assert ours and all(p.parent == libs_dir for p in ours), sorted(ours)


def test_quickstart_runs_from_the_wheel(venv_python, tmp_path):
    r = run_py(venv_python, str(ROOT / "examples" / "quickstart.py"), "proc:atrium:3000", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    hit = re.search(r"(\d+) primary rays: ([\d.]+)% hit", r.stdout)
    assert hit and int(hit.group(1)) == 640 * 480 and float(hit.group(2)) > 0, r.stdout
    assert "cast_rays:" in r.stdout, r.stdout


def test_report_module_is_in_the_wheel(venv_python, tmp_path):
    r = run_py(venv_python, "-m", "raycode.report", "--help", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("usage: raycode.report"), r.stdout
    r = run_py(venv_python, "-m", "raycode.report", str(tmp_path / "no-such-folder"), cwd=tmp_path)
    assert r.returncode == 1 and "raycode.report: error:" in r.stderr, r.stdout + r.stderr


def cpu_flags():
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


def test_wide_code_is_chosen_by_the_cpu_at_run_time(venv_python, tmp_path):
    # The wheel is built without -march=native; its AVX2 and AVX-512 units still run where the
    # CPU has them, and auto's rule (src/trace/choose_method.cpp) names the row it took.
    code = ("import raycode; s = raycode.Scene.load('proc:soup:200'); a = raycode.build(s); "
            "print(a.auto_method); print(a.auto_reason)")
    r = run_py(venv_python, "-c", code, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    method, reason = r.stdout.strip().split("\n", 1)
    assert method == "wide8-stack", r.stdout
    flags = cpu_flags()
    if {"avx512f", "avx512vl", "avx512bw", "avx512dq", "avx2", "fma", "bmi1", "bmi2"} <= flags:
        assert "AVX-512" in reason, reason
    elif {"avx2", "fma", "bmi1", "bmi2"} <= flags:
        assert "AVX2 instruction stream" in reason, reason
    else:
        assert "without SIMD" in reason, reason
