"""Out of memory under a cap on the address space (ulimit -v): a clear error, exit code 1,
never a crash, and no output file, whole or partial.

RAYCODE_BIN names the raycode binary (not a sanitizer build: ASan reserves more address space
than any cap here allows, so such a binary is skipped).
"""
import os
import resource
import subprocess

import pytest

BIN = os.environ.get("RAYCODE_BIN", "build/release/bin/raycode")
# Far above what the binary needs to start and to build a small scene (about 100 MB of address
# space: the libraries, TBB's threads and their malloc arenas), far below what the builds below need.
CAP = 400 << 20


def capped():
    resource.setrlimit(resource.RLIMIT_AS, (CAP, CAP))


def run(*args, cap=True):
    return subprocess.run([BIN, *map(str, args)], capture_output=True, text=True,
                          preexec_fn=capped if cap else None)


@pytest.fixture(scope="module")
def rays(tmp_path_factory):
    d = tmp_path_factory.mktemp("memory")
    r = run("rays", "proc:soup:1000", "--kind", "primary", "--width", 8, "--height", 8,
            "--out", d / "rays.npy", cap=False)
    assert r.returncode == 0, r.stderr
    r = run("info", "proc:soup:1000")
    if r.returncode != 0:
        pytest.skip(f"the binary does not start under a {CAP >> 20} MB cap: {r.stderr.strip()}")
    return d / "rays.npy"


def expect_out_of_memory(r, what):
    assert r.returncode == 1, (r.returncode, r.stderr)
    assert "raycode: error: out of memory: " + what in r.stderr, r.stderr


@pytest.mark.parametrize("builder", ["sah", "sbvh"])
def test_a_build_past_the_cap_is_an_error_with_no_output(rays, tmp_path, builder):
    hits, stats = tmp_path / "hits.npy", tmp_path / "stats.json"
    r = run("trace", "--scene", "proc:soup:2000000", "--builder", builder, "--rays", rays,
            "--method", "stack-dist", "--out", hits, "--stats", stats)
    expect_out_of_memory(r, f"building the {builder} BVH of 2000000 triangles")
    assert list(tmp_path.iterdir()) == []


def test_every_layout_past_the_cap_is_an_error(rays):
    expect_out_of_memory(run("info", "proc:soup:1000000"), "building the sah BVH of 1000000 triangles")


def test_a_ray_set_past_the_cap_is_an_error_with_no_file(tmp_path):
    out = tmp_path / "rays.npy"
    r = run("rays", "proc:soup:1000", "--kind", "primary", "--width", 20000, "--height", 20000,
            "--out", out)
    expect_out_of_memory(r, "")
    assert list(tmp_path.iterdir()) == []


def test_a_small_run_fits_under_the_cap(rays, tmp_path):
    # The errors above come from the size of the scene, not from the cap alone.
    r = run("trace", "--scene", "proc:soup:2000", "--builder", "sbvh", "--rays", rays,
            "--method", "stack-dist", "--out", tmp_path / "hits.npy")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "hits.npy").exists()
